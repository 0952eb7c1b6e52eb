//! `tpps render`.

use crate::args::{LookArgs, SizeArgs};
use crate::output::{writable, Bar};
use crate::report::{compile_solids, load, picked, Report};
use crate::Failure;
use std::path::Path;
use std::process::ExitCode;
use tpps::render::animation::AnimationFormat;
use tpps::render::{self, Backend, Camera, Draw, RenderOptions, Renderer, ShadeMode};
use tpps::solid::FaceId;
use tpps::stderr_line;

/// `tpps render`: `outputs` are the image and, where asked, the depths.
pub(crate) fn render(
    (path, pick): (&Path, Option<&str>),
    (output, depth): (&Path, Option<&Path>),
    size: SizeArgs,
    look: &LookArgs,
    (backend, pipeline): (Backend, render::Pipeline),
    turntable: Option<Turntable>,
) -> Result<ExitCode, Failure> {
    // The flags' parser holds each side to 1..=MAX_IMAGE_SIDE.
    let SizeArgs { width, height } = size;
    writable(output)?;
    if let Some(depth) = depth {
        if depth
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("npy"))
        {
            return Err(format!(
                "`{}`: depths are written as NumPy arrays: name it *.npy",
                depth.display()
            )
            .into());
        }
        writable(depth)?;
    }
    let still = render::StillFormat::from_path(output);
    if turntable.is_none() && still.is_none() {
        return Err(format!(
            "`{}`: a still image is written as PNG or JPEG: name it *.png, *.jpg or *.jpeg (*.gif and *.apng are turntables, with --turntable)",
            output.display()
        ).into());
    }
    let animation = match turntable {
        Some(_) if look.eye.is_some() => return Err(
            "--turntable orbits the eye: place it with --theta, --phi and --distance, not --eye"
                .to_string()
                .into(),
        ),
        Some(t) => Some((t, AnimationFormat::from_path(output)?)),
        None => None,
    };
    let view = look.view();
    view.validate()?;
    let variant = look.variant()?;
    let Some((source, scene)) = load(path)? else {
        return Ok(ExitCode::FAILURE);
    };
    let solids = picked(&source, scene, pick)?;
    let names: Vec<String> = solids.iter().map(|s| s.name.clone()).collect();
    let Some(compiled) = compile_solids(&source, solids, variant, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    let all: Vec<&tpps::solid::Solid> = compiled.iter().map(|(c, _)| &c.solid).collect();
    view.validate_for(&render::camera::framing(&all).1)?;
    let mut options = look.options();
    // One solid, whether the file's `M`, a scene's only solid or the one
    // picked, is drawn by a solid's renderer (with the pipeline asked for),
    // in the colour its block gives; several by a scene's. Everything after
    // is one path.
    let drawer: Box<dyn Draw> = match &compiled[..] {
        [(one, color)] => {
            if let Some(color) = color {
                options.style.color = *color;
            }
            Box::new(Renderer::new_with(one, backend, pipeline)?)
        }
        _ => Box::new(render::scene::SceneRenderer::new(&compiled, backend)?),
    };
    let why = fallback_note(drawer.fallback());
    let counted = match names.len() {
        1 => String::new(),
        n => format!("{n} solids, "),
    };
    stderr_line!(
        "{}: {width}×{height}, {counted}{} method, on {}{why}",
        output.display(),
        look.method.name(),
        drawer.device()
    );
    let cameras: Vec<Camera> = match animation {
        Some((turntable, _)) => render::turntable(&view, &all, turntable.frames, width, height)
            .iter()
            .map(|v| v.camera(&all, width, height))
            .collect(),
        None => vec![view.camera(&all, width, height)],
    };
    let options = render::with_heat_scale(drawer.as_ref(), &cameras, &options)?;
    legend(&compiled, &names, &options);
    let Some((turntable, format)) = animation else {
        let (unit, total) = drawer.work(&cameras[0]);
        let bar = Bar::new(unit);
        let image = drawer.render(&cameras[0], &options, &bar.progress(total))?;
        bar.finish();
        warn_if_empty(&all, &options, &[&image]);
        image.save(output, still.expect("a still's format was checked"))?;
        if let Some(path) = depth {
            save_depth(path, drawer.depth(&cameras[0], &options))?;
        }
        return Ok(ExitCode::SUCCESS);
    };
    let bar = Bar::new("frames");
    let frames = render::frames(
        drawer.as_ref(),
        &cameras,
        &options,
        &bar.progress(cameras.len() as u64),
    )?;
    bar.finish();
    warn_if_empty(&all, &options, &frames.iter().collect::<Vec<_>>());
    save_animation(output, &frames, (turntable, format))?;
    Ok(ExitCode::SUCCESS)
}

/// Writes a turntable's frames as an animation.
fn save_animation(
    output: &Path,
    frames: &[render::Image],
    (turntable, format): (Turntable, AnimationFormat),
) -> Result<(), Failure> {
    let delay_ms = (1000.0 / turntable.fps).round().clamp(1.0, u16::MAX as f64) as u16;
    let bytes = render::animation::encode(frames, delay_ms, format)?;
    std::fs::write(output, bytes)
        .map_err(|e| format!("cannot write `{}`: {e}", output.display()).into())
}

/// Says what the colours of a heat map or a face picture mean: a solid's
/// faces, or a scene's solids (`names`, in order).
fn legend(
    compiled: &[(tpps::Compiled, Option<[f64; 3]>)],
    names: &[String],
    options: &RenderOptions,
) {
    match (options.shade, compiled) {
        (ShadeMode::Iterations, _) => {
            let scale = options.heat_scale.unwrap_or(render::shading::HEAT_MAX);
            stderr_line!(
                "heat map: black 0 to white {scale} Newton steps a pixel (--scale sets it)"
            );
        }
        (ShadeMode::Faces, [(compiled, _)]) => {
            let mut faces: Vec<String> = FaceId::ALL
                .iter()
                .zip(compiled.face_kinds())
                .enumerate()
                .filter(|(_, (_, kind))| kind.is_boundary())
                .map(|(k, (face, _))| {
                    let name = render::shading::FACE_COLOR_NAMES[k];
                    format!("{} {name}", compiled.solid.face_name(*face))
                })
                .collect();
            if compiled.plan().fold.is_some() {
                let name = render::shading::FACE_COLOR_NAMES[render::shading::FOLD_FACE];
                faces.push(format!("fold {name}"));
            }
            stderr_line!("faces: {}", faces.join(", "));
        }
        (ShadeMode::Faces, _) => {
            let colors: Vec<String> = names
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    let [r, g, b] = render::scene::solid_color(k).map(render::to_byte);
                    format!("{name} #{r:02x}{g:02x}{b:02x}")
                })
                .collect();
            stderr_line!("solids: {}", colors.join(", "));
        }
        _ => {}
    }
}

/// Warns when no pixel of the images shows the solids, with the likely
/// reason.
fn warn_if_empty(
    solids: &[&tpps::solid::Solid],
    options: &RenderOptions,
    images: &[&render::Image],
) {
    // A heat map colours the misses too.
    if options.shade == ShadeMode::Iterations {
        return;
    }
    let background = options.style.background.map(render::to_byte);
    let shown = images
        .iter()
        .any(|image| image.rgba.chunks_exact(4).any(|p| p[..3] != background[..]));
    if shown {
        return;
    }
    let mut samples = solids.iter().flat_map(|s| s.samples());
    let why = match options.section {
        Some(plane) if samples.all(|p| plane.side(*p) > 0.0) => {
            "the section keeps none of it (the solid lies wholly on the side it cuts away)"
        }
        _ => "the camera does not see it (look at it with --look-at, or move the eye)",
    };
    stderr_line!("warning: the image shows nothing of the solid: {why}");
}

/// Writes the depths a renderer gave (`--depth`) as a NumPy array.
fn save_depth(
    path: &Path,
    depths: Result<render::DepthImage, render::RenderError>,
) -> Result<(), Failure> {
    let depths = depths?;
    let bytes = depths.encode_npy()?;
    std::fs::write(path, bytes)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()).into())
}

/// What the render line says of a GPU passed over for the CPU, if any.
fn fallback_note(fallback: Option<&render::Fallback>) -> String {
    match fallback {
        Some(software @ render::Fallback::Software(_)) => format!("; {software} (--gpu uses it)"),
        Some(other) => format!("; {other}"),
        None => String::new(),
    }
}

/// A full turn of the eye around the vertical axis.
#[derive(Clone, Copy)]
pub(crate) struct Turntable {
    pub(crate) frames: u32,
    pub(crate) fps: f64,
}
