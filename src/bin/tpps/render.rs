//! `tpps render`.

use crate::args::{LookArgs, SizeArgs};
use crate::output::{writable, Bar};
use crate::report::{compile_solids, load, picked, report_errors, Report, Source};
use crate::Failure;
use std::path::Path;
use std::process::ExitCode;
use tpps::render::animation::AnimationFormat;
use tpps::render::{self, Backend, Camera, RenderOptions, Renderer, ShadeMode};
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
    let SizeArgs { width, height } = size;
    if width == 0 || height == 0 {
        return Err(format!("the image must have pixels, not {width}×{height}").into());
    }
    let max = render::MAX_IMAGE_SIDE;
    if width > max || height > max {
        return Err(format!("{width}×{height} is larger than tpps renders ({max}×{max})").into());
    }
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
    let mut solids = picked(&source, scene, pick)?;
    if solids.len() > 1 {
        let written = match animation {
            Some(turntable) => Written::Turntable(turntable),
            None => Written::Still(still.expect("a still's format was checked"), depth),
        };
        return render_scene(&source, solids, (output, written), size, look, backend);
    }
    // One solid, whether the file's `M`, a scene's only solid or the one
    // picked, is drawn alike: its limits, legend and warnings are one
    // path's, in the colour its block gives.
    let named = solids.remove(0);
    let checked = tpps::Checked {
        solid: named.solid,
        warnings: Default::default(),
    };
    let compiled = match tpps::compile_checked(checked, variant) {
        Ok(compiled) => compiled,
        Err(diagnostics) => {
            report_errors(&source, &diagnostics, &mut Report::Terminal);
            return Ok(ExitCode::FAILURE);
        }
    };
    view.validate_for(&compiled.solid.bounds())?;
    let renderer = Renderer::new_with(&compiled, backend, pipeline)?;
    let why = fallback_note(renderer.fallback());
    stderr_line!(
        "{}: {width}×{height}, {} method, on {}{why}",
        output.display(),
        look.method.name(),
        renderer.device()
    );
    let solid = &compiled.solid;
    let mut options = look.options();
    if let Some(color) = named.color {
        options.style.color = color;
    }
    let Some((turntable, format)) = animation else {
        let camera = view.camera(solid, width, height);
        if options.shade == ShadeMode::Iterations && options.heat_scale.is_none() {
            let scale = renderer.heat_scale(&camera, &options)?;
            options.heat_scale = Some(scale);
        }
        legend(&compiled, &options);
        let bar = Bar::new("rows");
        let image = renderer.render(&camera, &options, &bar.progress(height as u64))?;
        bar.finish();
        warn_if_empty(&compiled, &options, &[&image]);
        let format = still.expect("a still's format was checked");
        image.save(output, format)?;
        if let Some(path) = depth {
            save_depth(path, renderer.depth(&camera, &options))?;
        }
        return Ok(ExitCode::SUCCESS);
    };
    let views = render::turntable(&view, &[solid], turntable.frames, width, height);
    if options.shade == ShadeMode::Iterations && options.heat_scale.is_none() {
        let mut scale = 1;
        for view in &views {
            let camera = view.camera(solid, width, height);
            let most = renderer.heat_scale(&camera, &options);
            scale = scale.max(most?);
        }
        options.heat_scale = Some(scale);
    }
    legend(&compiled, &options);
    let bar = Bar::new("frames");
    let progress = bar.progress(turntable.frames as u64);
    let mut frames = Vec::with_capacity(turntable.frames as usize);
    for view in &views {
        let camera = view.camera(solid, width, height);
        let frame = renderer.render(&camera, &options, &render::Progress::hidden());
        frames.push(frame?);
        progress.advance(1);
    }
    bar.finish();
    warn_if_empty(&compiled, &options, &frames.iter().collect::<Vec<_>>());
    save_animation(output, &frames, (turntable, format))?;
    Ok(ExitCode::SUCCESS)
}

/// What `render` writes: a still (and the depths, where asked), or a
/// turntable.
enum Written<'a> {
    Still(render::StillFormat, Option<&'a Path>),
    Turntable((Turntable, AnimationFormat)),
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

/// `tpps render` of a scene's solids (all, or the one picked), each in
/// its colour, one hiding another by depth.
fn render_scene(
    source: &Source,
    solids: Vec<tpps::NamedSolid>,
    (output, written): (&Path, Written),
    SizeArgs { width, height }: SizeArgs,
    look: &LookArgs,
    backend: Backend,
) -> Result<ExitCode, Failure> {
    let view = look.view();
    let variant = look.variant()?;
    let names: Vec<String> = solids.iter().map(|s| s.name.clone()).collect();
    let Some(compiled) = compile_solids(source, solids, variant, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    let all: Vec<&tpps::solid::Solid> = compiled.iter().map(|(c, _)| &c.solid).collect();
    view.validate_for(&render::camera::framing(&all).1)?;
    let renderer = render::scene::SceneRenderer::new(&compiled, backend)?;
    let why = fallback_note(renderer.fallback());
    stderr_line!(
        "{}: {width}×{height}, {} solid{}, {} method, on {}{why}",
        output.display(),
        names.len(),
        if names.len() == 1 { "" } else { "s" },
        look.method.name(),
        renderer.device()
    );
    let options = look.options();
    if options.shade == ShadeMode::Faces {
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
    let (still, depth) = match written {
        Written::Still(still, depth) => (still, depth),
        Written::Turntable(turntable) => {
            let views = render::turntable(&view, &all, turntable.0.frames, width, height);
            let cameras: Vec<Camera> = views
                .iter()
                .map(|v| v.camera_of(&all, width, height))
                .collect();
            let mut options = options;
            if options.shade == ShadeMode::Iterations && options.heat_scale.is_none() {
                let mut scale = 1;
                for camera in &cameras {
                    let most = renderer.heat_scale(camera, &options);
                    scale = scale.max(most?);
                }
                options.heat_scale = Some(scale);
            }
            let bar = Bar::new("frames");
            let progress = bar.progress(cameras.len() as u64);
            let mut frames = Vec::with_capacity(cameras.len());
            for camera in &cameras {
                let frame = renderer.render(camera, &options, &render::Progress::hidden());
                frames.push(frame?);
                progress.advance(1);
            }
            bar.finish();
            save_animation(output, &frames, turntable)?;
            return Ok(ExitCode::SUCCESS);
        }
    };
    let camera = view.camera_of(&all, width, height);
    let bar = Bar::new("solids");
    let image = renderer.render(&camera, &options, &bar.progress(names.len() as u64))?;
    bar.finish();
    image.save(output, still)?;
    if let Some(path) = depth {
        save_depth(path, renderer.depth(&camera, &options))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Says what the colours of a heat map or a face picture mean.
fn legend(compiled: &tpps::Compiled, options: &RenderOptions) {
    match options.shade {
        ShadeMode::Iterations => {
            let scale = options.heat_scale.unwrap_or(render::shading::HEAT_MAX);
            stderr_line!(
                "heat map: black 0 to white {scale} Newton steps a pixel (--scale sets it)"
            );
        }
        ShadeMode::Faces => {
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
        _ => {}
    }
}

/// Warns when no pixel of the images shows the solid, with the likely
/// reason.
fn warn_if_empty(compiled: &tpps::Compiled, options: &RenderOptions, images: &[&render::Image]) {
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
    let samples = compiled.solid.samples();
    let why = match options.section {
        Some(plane) if samples.iter().all(|p| plane.side(*p) > 0.0) => {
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
