//! The `tpps` command line: it only wires the library's stages together.

use clap::{Parser, Subcommand, ValueEnum};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tpps::diagnostic::{Diagnostics, Sources};
use tpps::geom::DVec3;
use tpps::intersect::Intersector;
use tpps::mesh::Mesh;
use tpps::render::animation::AnimationFormat;
use tpps::render::camera::View;
use tpps::render::section::Plane;
use tpps::render::{self, Backend, Camera, RenderOptions, Renderer, ShadeMode, Style};
use tpps::solid::FaceId;
use tpps::{stderr_line, stderr_text};
use tpps::{Method, Stage, Variant};

#[derive(Parser)]
#[command(
    name = "tpps",
    version,
    about = "Point-calculus solids to GPU shaders and pictures"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a solid file and print its diagnostics.
    Check {
        /// The solids' .tpps files, checked one after another.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Fail (exit 1) on warnings too.
        #[arg(long)]
        deny_warnings: bool,
        /// Print expression-graph node counts (M, M with derivatives, faces).
        #[arg(long)]
        stats: bool,
    },
    /// Intersect the segment FROM→TO with the solid (the paper's experiment).
    Intersect {
        /// The solid's .tpps file.
        file: PathBuf,
        /// In a scene, the solid to work on, by its name.
        #[arg(long, value_name = "NAME")]
        solid: Option<String>,
        /// Segment start P, as X,Y,Z.
        #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
        from: DVec3,
        /// Segment end Q, as X,Y,Z.
        #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
        to: DVec3,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Measure the solid by quadrature with the exact Jacobian: volume,
    /// boundary area, centroid, inertia tensor about the centroid (unit
    /// density) and bounding box, each with an error estimate.
    Measure {
        /// The solid's .tpps file.
        file: PathBuf,
        /// In a scene, the solid to work on, by its name.
        #[arg(long, value_name = "NAME")]
        solid: Option<String>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Compile a solid to a ray-casting shader.
    Compile {
        /// The solid's .tpps file.
        file: PathBuf,
        /// In a scene, the solid to work on, by its name.
        #[arg(long, value_name = "NAME")]
        solid: Option<String>,
        /// What to write; by default what the output's extension names
        /// (.wgsl, .spv, .glsl/.frag/.vert, .metal/.msl, .hlsl, .html),
        /// else WGSL.
        #[arg(long, value_enum)]
        target: Option<TargetArg>,
        #[arg(long, value_enum, default_value = "exact")]
        method: MethodArg,
        /// For GLSL, which stage to write (one stage per file; the fragment
        /// stage by default). The other targets hold both.
        #[arg(long, value_enum)]
        stage: Option<StageArg>,
        /// Output file (stdout when absent; SPIR-V needs one).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print node counts before and after sharing, and IR sizes, per
        /// generated function (to stderr).
        #[arg(long)]
        stats: bool,
        /// For ShaderToy and the HTML page, the world's vertical X,Y,Z the
        /// mouse orbits about (z by default).
        #[arg(long, value_parser = parse_direction, allow_hyphen_values = true)]
        up: Option<DVec3>,
        /// For the HTML page: cut the solid by the plane "a*x + b*y + c*z =
        /// d", as `render --section` does ([ and ] move it in the page).
        #[arg(long, value_parser = Plane::parse, allow_hyphen_values = true)]
        section: Option<Plane>,
    },
    /// Serve the solid's page (as `compile --target html` writes it) on
    /// 127.0.0.1, redrawn in the browser on every save of the file, or
    /// showing its diagnostics.
    Serve {
        /// The solid's .tpps file.
        file: PathBuf,
        /// In a scene, the solid to work on, by its name.
        #[arg(long, value_name = "NAME")]
        solid: Option<String>,
        /// The port (0: any free one; the address is printed).
        #[arg(long, default_value_t = 8040)]
        port: u16,
        /// The world's vertical X,Y,Z the page orbits about.
        #[arg(long, value_parser = parse_direction, allow_hyphen_values = true)]
        up: Option<DVec3>,
        /// Cut the solid by the plane "a*x + b*y + c*z = d", as `render
        /// --section` does.
        #[arg(long, value_parser = Plane::parse, allow_hyphen_values = true)]
        section: Option<Plane>,
    },
    /// Write the solid's boundary as a closed triangle mesh (STL, OBJ or
    /// 3MF, by the output's extension; a scene one object per solid).
    Export {
        /// The solid's .tpps file.
        file: PathBuf,
        /// In a scene, export only this solid, by its name (all by default, one
        /// object each).
        #[arg(long, value_name = "NAME")]
        solid: Option<String>,
        /// The mesh to write: *.stl (binary), *.obj (with normals; a scene's
        /// materials in *.mtl beside it) or *.3mf (named, coloured objects).
        #[arg(short, long)]
        output: PathBuf,
        /// Segments along a parameter whose faces turn a full circle (fewer
        /// where they turn less, one where they are flat).
        #[arg(long, default_value_t = tpps::mesh::DEFAULT_RESOLUTION,
              value_parser = clap::value_parser!(u32).range(1..=tpps::mesh::MAX_SEGMENTS as i64))]
        resolution: u32,
        /// Also draw the mesh, triangle edges shown, from the default view
        /// into this PNG.
        #[arg(long)]
        preview: Option<PathBuf>,
        #[command(flatten)]
        size: SizeArgs,
    },
    /// Render a solid to an image (PNG or JPEG), or a turntable animation.
    Render {
        /// The solid's .tpps file.
        file: PathBuf,
        /// In a scene, draw only this solid, by its name (all by default).
        #[arg(long, value_name = "NAME")]
        solid: Option<String>,
        /// The image to write: *.png or *.jpg (with --turntable: *.gif,
        /// *.png or *.apng).
        #[arg(short, long)]
        output: PathBuf,
        #[command(flatten)]
        size: SizeArgs,
        #[command(flatten)]
        look: LookArgs,
        /// Render on the CPU (the exact method in f64). By default tpps
        /// renders on the GPU, or on the CPU where the only adapter is a
        /// software rasteriser (faster there) or there is none.
        #[arg(long, conflicts_with = "gpu")]
        cpu: bool,
        /// Render on the GPU even where it is a software rasteriser.
        #[arg(long)]
        gpu: bool,
        /// How the GPU draws the exact method (of one solid: a scene's
        /// solids are searched each within its bounds, in one pass).
        /// Default: fullscreen for a still (the proxies' shaders take longer
        /// to compile than they save on one picture), proxies for a
        /// turntable. Given, the render is on the GPU (as with --gpu).
        #[arg(long, value_enum, conflicts_with = "cpu")]
        pipeline: Option<PipelineArg>,
        /// Render N frames of a full turn around the vertical axis, from
        /// --theta on, into an animation (by the output's extension: *.gif,
        /// or APNG for *.png and *.apng).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=3600))]
        turntable: Option<u32>,
        /// Frames per second of the turntable.
        #[arg(long, default_value_t = 25.0, requires = "turntable", value_parser = parse_fps)]
        fps: f64,
        /// Also write the distance from the eye along each pixel's ray to
        /// the solid (+inf where it misses) as a NumPy float32 array of
        /// shape (height, width), rows from the top: *.npy.
        #[arg(long, value_name = "FILE.npy", conflicts_with = "turntable")]
        depth: Option<PathBuf>,
    },
    /// Open the solid (or a scene's solids) in a window: drag to orbit,
    /// scroll to zoom; the file is reloaded on every save.
    View {
        /// The solid's .tpps file.
        file: PathBuf,
        /// In a scene, the solid to work on, by its name.
        #[arg(long, value_name = "NAME")]
        solid: Option<String>,
        #[command(flatten)]
        size: SizeArgs,
        #[command(flatten)]
        look: LookArgs,
        /// Save the picture to this PNG after the last frame, then quit.
        #[arg(long)]
        screenshot: Option<PathBuf>,
        /// Quit after this many frames.
        #[arg(long)]
        frames: Option<u32>,
        /// How the GPU draws the exact method. Default: proxies, built on a
        /// thread while the first frames are drawn by the full-screen
        /// search; a --screenshot is drawn as `tpps render` draws a still.
        #[arg(long, value_enum)]
        pipeline: Option<PipelineArg>,
    },
}

/// The picture's size in pixels.
#[derive(clap::Args, Clone, Copy)]
struct SizeArgs {
    /// Picture width in pixels.
    #[arg(long, default_value_t = render::camera::DEFAULT_SIZE.0)]
    width: u32,
    /// Picture height in pixels.
    #[arg(long, default_value_t = render::camera::DEFAULT_SIZE.1)]
    height: u32,
}

/// How a picture looks: method, shading, colours, supersampling, camera.
#[derive(clap::Args, Clone)]
struct LookArgs {
    #[arg(long, value_enum, default_value = "exact")]
    method: MethodArg,
    #[arg(long, value_enum, default_value = "lambert")]
    shade: ShadeArg,
    /// Supersampling: N gives N×N samples per pixel.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=16))]
    samples: u32,
    /// Background colour: R,G,B (whole numbers 0..255), #rrggbb or a name
    /// (copper, black, white, grey, silver, red, orange, yellow, green,
    /// blue, purple).
    #[arg(long, value_parser = parse_color, default_value = "204,204,204")]
    background: [f64; 3],
    /// Colour of the solid, as --background takes it.
    #[arg(long, value_parser = parse_color, default_value = "copper")]
    color: [f64; 3],
    /// Eye position X,Y,Z (default: on the orbit around the look-at point).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    eye: Option<DVec3>,
    /// The point X,Y,Z looked at, seen at the image's centre (default: the
    /// point that centres the solid).
    #[arg(long, alias = "target", value_parser = parse_point, allow_hyphen_values = true)]
    look_at: Option<DVec3>,
    /// The world's vertical X,Y,Z: the orbit turns about it and the image
    /// shows it upright.
    #[arg(long, value_parser = parse_direction, default_value = "0,0,1", allow_hyphen_values = true)]
    up: DVec3,
    /// Orbit angle around the vertical, degrees from the front (−y when z
    /// is up) towards the right (+x) (default: 45 or −45, whichever shows
    /// more faces, else from behind).
    #[arg(long, value_parser = parse_finite, allow_hyphen_values = true)]
    theta: Option<f64>,
    /// Orbit angle down from the vertical, degrees.
    #[arg(long, default_value_t = render::camera::DEFAULT_PHI_DEG,
          value_parser = parse_finite, allow_hyphen_values = true)]
    phi: f64,
    /// Orbit radius (default: the one at which the solid fills most of the
    /// image).
    #[arg(long, value_parser = parse_positive)]
    distance: Option<f64>,
    /// Vertical field of view in degrees, in 0.1..179 (default: the
    /// paper's 2·atan(1/2) ≈ 53.13°).
    #[arg(long, value_parser = parse_fov)]
    fov: Option<f64>,
    /// The direction X,Y,Z towards the key light, in the solid's
    /// coordinates (default: above and to the left of the viewer; a weaker
    /// fill light comes from the lower right).
    #[arg(long, value_parser = parse_direction, allow_hyphen_values = true)]
    light: Option<DVec3>,
    /// Cut the solid by the plane "a*x + b*y + c*z = d", keeping the side
    /// where a*x + b*y + c*z <= d; the cut face shows each point's (u, v, w)
    /// as RGB. Exact method only.
    #[arg(long, value_parser = Plane::parse, allow_hyphen_values = true)]
    section: Option<Plane>,
    /// With --shade iterations: the Newton steps shown in the hottest
    /// colour (default: the most any pixel took; the scale is printed).
    #[arg(long, value_name = "STEPS", value_parser = clap::value_parser!(u32).range(1..))]
    scale: Option<u32>,
    /// Draw face borders and silhouettes as thin lines (render only).
    #[arg(long)]
    edges: bool,
}

impl LookArgs {
    fn view(&self) -> View {
        View {
            eye: self.eye,
            target: self.look_at,
            up: self.up,
            theta_deg: self.theta,
            phi_deg: self.phi,
            distance: self.distance,
            focal: self
                .fov
                .map_or(render::camera::DEFAULT_FOCAL, render::camera::focal_for_fov),
        }
    }

    fn options(&self) -> RenderOptions {
        RenderOptions {
            shade: self.shade.into(),
            samples: self.samples,
            style: Style {
                color: self.color,
                background: self.background,
                light: self.light,
                ..Style::default()
            },
            section: self.section,
            heat_scale: self.scale,
            edges: self.edges,
        }
    }

    /// What to compile for this look: its method, with sections when cut.
    fn variant(&self) -> Result<Variant, String> {
        Variant::new(self.method.into(), self.section.is_some())
            .map_err(|e| format!("--section: {e}"))
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum PipelineArg {
    /// Boxes around the parts of the boundary, rasterised, tell each pixel
    /// which part to search: the cost follows the pixels the solid covers.
    Proxies,
    /// Every pixel searches the whole boundary, as the exported shaders do.
    Fullscreen,
}

impl From<PipelineArg> for render::Pipeline {
    fn from(p: PipelineArg) -> render::Pipeline {
        match p {
            PipelineArg::Proxies => render::Pipeline::Proxies,
            PipelineArg::Fullscreen => render::Pipeline::Fullscreen,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum ShadeArg {
    /// The solid's colour lit by a key and a fill light.
    Lambert,
    /// The unit normal's x, y, z as red, green, blue.
    Normals,
    /// Newton steps per pixel as a heat map, black (none) to white (the
    /// scale, see --scale).
    Iterations,
    /// A colour per boundary face (the legend is printed).
    Faces,
}

impl From<ShadeArg> for ShadeMode {
    fn from(s: ShadeArg) -> ShadeMode {
        match s {
            ShadeArg::Lambert => ShadeMode::Lambert,
            ShadeArg::Normals => ShadeMode::Normals,
            ShadeArg::Iterations => ShadeMode::Iterations,
            ShadeArg::Faces => ShadeMode::Faces,
        }
    }
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum TargetArg {
    Wgsl,
    Spirv,
    Glsl,
    GlslEs,
    /// GLSL ES 3.00 that pastes into ShaderToy (camera from the mouse).
    Shadertoy,
    /// One self-contained HTML page that draws the solid with WebGPU:
    /// open it in a browser (drag, wheel or pinch; S: shading).
    Html,
    Msl,
    Hlsl,
}

impl TargetArg {
    /// The targets whose files end in `output`'s extension, the one an
    /// output of that name gets first; None for another extension.
    fn of_extension(output: &Path) -> Option<&'static [TargetArg]> {
        let extension = output.extension()?.to_str()?.to_ascii_lowercase();
        Some(match extension.as_str() {
            "wgsl" => &[TargetArg::Wgsl],
            "spv" => &[TargetArg::Spirv],
            "glsl" | "frag" | "vert" => &[TargetArg::Glsl, TargetArg::GlslEs, TargetArg::Shadertoy],
            "metal" | "msl" => &[TargetArg::Msl],
            "hlsl" => &[TargetArg::Hlsl],
            "html" | "htm" => &[TargetArg::Html],
            _ => return None,
        })
    }

    /// The target `--target` names, or else `output`'s extension (WGSL
    /// where neither says); an error where the two disagree (an `.spv`
    /// file of GLSL text).
    fn resolve(target: Option<TargetArg>, output: Option<&Path>) -> Result<TargetArg, String> {
        let named = output.and_then(|o| Some((o, TargetArg::of_extension(o)?)));
        match (target, named) {
            (Some(target), Some((output, fits))) if !fits.contains(&target) => Err(format!(
                "`{}` names a {} file, but --target {} writes {}: name the file for its target, or leave --target out",
                output.display(),
                fits[0].words(),
                target.to_possible_value().expect("no variant is skipped").get_name(),
                target.words()
            )),
            (Some(target), _) => Ok(target),
            (None, Some((_, fits))) => Ok(fits[0]),
            (None, None) => Ok(TargetArg::Wgsl),
        }
    }

    /// What a file of the target holds, in words.
    fn words(self) -> &'static str {
        match self {
            TargetArg::Wgsl => "WGSL",
            TargetArg::Spirv => "SPIR-V",
            TargetArg::Glsl | TargetArg::GlslEs | TargetArg::Shadertoy => "GLSL",
            TargetArg::Html => "HTML",
            TargetArg::Msl => "MSL",
            TargetArg::Hlsl => "HLSL",
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// Exact Jacobian from the symbolic derivatives, several starts, exact normals.
    Exact,
    /// The paper's method (central differences, one start), as the baseline.
    Paper,
}

impl MethodArg {
    fn name(self) -> &'static str {
        match self {
            MethodArg::Exact => "exact",
            MethodArg::Paper => "the paper's",
        }
    }
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Exact => Method::Exact,
            MethodArg::Paper => Method::Paper,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum StageArg {
    /// vs_main: the full-screen triangle.
    Vertex,
    /// fs_main: the picture's colour.
    Fragment,
    /// fs_embed: the colour and the hit's depth, for drawing into a scene.
    Embed,
}

/// Colours by name, in 0..255.
const COLOR_NAMES: [(&str, [u8; 3]); 12] = [
    ("copper", [205, 127, 50]),
    ("black", [0, 0, 0]),
    ("white", [255, 255, 255]),
    ("grey", [128, 128, 128]),
    ("gray", [128, 128, 128]),
    ("silver", [192, 192, 192]),
    ("red", [220, 50, 47]),
    ("orange", [240, 140, 30]),
    ("yellow", [235, 200, 40]),
    ("green", [60, 160, 70]),
    ("blue", [40, 100, 200]),
    ("purple", [130, 70, 170]),
];

/// Parses a colour: `R,G,B` with whole numbers in 0..255, `#rrggbb` or a
/// name, into [0, 1] components.
fn parse_color(s: &str) -> Result<[f64; 3], String> {
    let t = s.trim();
    if let Some((_, rgb)) = COLOR_NAMES.iter().find(|(n, _)| n.eq_ignore_ascii_case(t)) {
        return Ok(rgb.map(|c| c as f64 / 255.0));
    }
    if let Some(hex) = t.strip_prefix('#') {
        let byte = |k: usize| {
            hex.get(2 * k..2 * k + 2)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        };
        return match (hex.len(), byte(0), byte(1), byte(2)) {
            (6, Some(r), Some(g), Some(b)) => Ok([r, g, b].map(|c| c as f64 / 255.0)),
            _ => Err(format!(
                "`{s}` is not a colour `#rrggbb` with six hex digits"
            )),
        };
    }
    let c = parse_vec3(t).map_err(|_| {
        let names: Vec<&str> = COLOR_NAMES.iter().map(|(n, _)| *n).collect();
        format!(
            "`{s}` is not a colour: write R,G,B (whole numbers 0..255), #rrggbb, or one of {}",
            names.join(", ")
        )
    })?;
    if c.iter()
        .any(|x| !(0.0..=255.0).contains(x) || x.fract() != 0.0)
    {
        return Err(format!(
            "colour components are whole numbers in 0..255, got `{s}` (for a fraction f of full, write round(255·f): 0.5 is 128)"
        ));
    }
    Ok(c.map(|x| x / 255.0))
}

/// Parses a finite number (angles: `nan` and `inf` point nowhere).
fn parse_finite(s: &str) -> Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("expected a finite number, got `{s}`"))
}

/// Parses a finite number above zero.
fn parse_positive(s: &str) -> Result<f64, String> {
    parse_finite(s)?;
    s.parse::<f64>()
        .ok()
        .filter(|x| *x > 0.0)
        .ok_or_else(|| format!("expected a number above 0, got `{s}`"))
}

/// Parses a field of view in degrees, open enough to see and not wrapping
/// behind the eye.
fn parse_fov(s: &str) -> Result<f64, String> {
    let (lo, hi) = render::camera::FOV_RANGE_DEG;
    match parse_finite(s)? {
        fov if (lo..=hi).contains(&fov) => Ok(fov),
        _ => Err(format!(
            "the field of view must lie in {lo}..{hi} degrees, got `{s}`"
        )),
    }
}

/// Parses a direction `X,Y,Z` (not zero).
fn parse_direction(s: &str) -> Result<DVec3, String> {
    let d = parse_point(s)?;
    if d.length() < 1e-12 {
        return Err(format!("a direction must not be zero, got `{s}`"));
    }
    Ok(d)
}

fn parse_fps(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(fps) if (0.1..=100.0).contains(&fps) => Ok(fps),
        _ => Err(format!(
            "frames per second must be a number in 0.1..100, got `{s}`"
        )),
    }
}

/// Parses a point `X,Y,Z`.
fn parse_point(s: &str) -> Result<DVec3, String> {
    parse_vec3(s).map(DVec3::from)
}

/// Parses `X,Y,Z` (components may be negative).
fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(format!("expected X,Y,Z with three numbers, got `{s}`"));
    };
    let num = |t: &str| {
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{t}` is not a finite number"))
    };
    Ok([num(x)?, num(y)?, num(z)?])
}

fn main() -> ExitCode {
    // Mesa's Vulkan device-select layer asks Wayland for the display's GPU,
    // and libwayland prints an error where there is no display; tpps picks
    // its adapter itself. Set before any thread starts.
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check {
            files,
            deny_warnings,
            stats,
        } => check(&files, deny_warnings, stats),
        Command::Intersect {
            file,
            solid,
            from,
            to,
            json,
        } => intersect((&file, solid.as_deref()), from, to, json),
        Command::Measure { file, solid, json } => measure((&file, solid.as_deref()), json),
        Command::Compile {
            file,
            solid,
            target,
            method,
            stage,
            output,
            stats,
            up,
            section,
        } => compile(
            (&file, solid.as_deref()),
            target,
            method.into(),
            stage,
            output.as_deref(),
            stats,
            (up, section),
        ),
        Command::Serve {
            file,
            solid,
            port,
            up,
            section,
        } => serve((file, solid), port, (up, section)),
        Command::Export {
            file,
            solid,
            output,
            resolution,
            preview,
            size,
        } => export(
            (&file, solid.as_deref()),
            &output,
            resolution,
            preview.as_deref(),
            size,
        ),
        Command::Render {
            file,
            solid,
            output,
            size,
            look,
            cpu,
            gpu,
            pipeline,
            turntable,
            fps,
            depth,
        } => render(
            (&file, solid.as_deref()),
            (&output, depth.as_deref()),
            size,
            &look,
            (
                match (cpu, gpu || pipeline.is_some()) {
                    (true, _) => Backend::Cpu,
                    (_, true) => Backend::Gpu,
                    _ => Backend::Auto,
                },
                pipeline.map_or(
                    match turntable {
                        Some(_) => render::Pipeline::Proxies,
                        None => render::Pipeline::STILL,
                    },
                    render::Pipeline::from,
                ),
            ),
            turntable.map(|frames| Turntable { frames, fps }),
        ),
        Command::View {
            file,
            solid,
            size,
            look,
            screenshot,
            frames,
            pipeline,
        } => view(
            (file, solid),
            (size.width, size.height),
            &look,
            (screenshot, frames),
            pipeline.map(render::Pipeline::from),
        ),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            stderr_line!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// A source file that was read, for diagnostics to point into.
struct Source {
    name: String,
    text: String,
    /// Where it was read from: its imports are read relative to it.
    path: PathBuf,
}

/// Reads a source file. Text that is not UTF-8 gets its diagnostic, shown
/// against the text as far as it can be read.
fn read(path: &Path) -> Result<Source, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let name = path.display().to_string();
    match tpps::syntax::decode(&bytes) {
        Ok(text) => Ok(Source {
            name,
            text: text.to_string(),
            path: path.to_path_buf(),
        }),
        Err(diagnostic) => {
            let shown = Source {
                name,
                text: String::from_utf8_lossy(&bytes).into_owned(),
                path: path.to_path_buf(),
            };
            print_diagnostics(&shown, &Diagnostics(vec![diagnostic]));
            Err(format!("{}: 1 error, not compiled", shown.name))
        }
    }
}

/// Writes to stdout. A reader that left early (a closed pipe, `| head`)
/// ends the command quietly and successfully, as Unix tools do; any other
/// failure is an error.
fn write_stdout(bytes: &[u8]) -> Result<(), String> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        result => result.map_err(|e| format!("cannot write to stdout: {e}")),
    }
}

/// `println!` through [`write_stdout`].
macro_rules! outln {
    ($($arg:tt)*) => {
        write_stdout(format!("{}\n", format_args!($($arg)*)).as_bytes())
    };
}

fn print_diagnostics(source: &Source, diagnostics: &Diagnostics) {
    Report::Terminal.diagnostics(&Sources::one(&source.name, &source.text), diagnostics);
}

/// Where a command's diagnostics go: the terminal, or a text for a page to
/// show (`tpps serve`), as a terminal shows it, colours and all.
enum Report {
    Terminal,
    Text(String),
}

impl Report {
    /// Diagnostics against the files they point into.
    fn diagnostics(&mut self, sources: &Sources, diagnostics: &Diagnostics) {
        if diagnostics.is_empty() {
            return;
        }
        match self {
            Report::Terminal => {
                stderr_text!(
                    "{}",
                    diagnostics.render_sources(sources, colour_on_stderr())
                );
            }
            Report::Text(text) => *text += &diagnostics.render_sources(sources, true),
        }
    }

    /// A line of its own.
    fn line(&mut self, line: &str) {
        match self {
            Report::Terminal => stderr_line!("{line}"),
            Report::Text(text) => *text += &format!("{line}\n"),
        }
    }
}

/// Whether stderr takes colours: a terminal, and no NO_COLOR
/// (https://no-color.org: set and not empty turns colour off).
fn colour_on_stderr() -> bool {
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    std::io::stderr().is_terminal() && !no_color
}

/// Reports a file's diagnostics and says how many errors stopped it.
fn report_errors(source: &Source, diagnostics: &Diagnostics, report: &mut Report) {
    report_errors_in(
        source,
        &Sources::one(&source.name, &source.text),
        diagnostics,
        report,
    );
}

/// [`report_errors`], the diagnostics pointing into `sources` (the file
/// and its imports).
fn report_errors_in(
    source: &Source,
    sources: &Sources,
    diagnostics: &Diagnostics,
    report: &mut Report,
) {
    report.diagnostics(sources, diagnostics);
    let n = diagnostics.error_count();
    report.line(&format!(
        "{}: {n} error{}, not compiled",
        source.name,
        if n == 1 { "" } else { "s" }
    ));
}

/// Checks a file of one solid or a scene, reporting its diagnostics; the
/// scene only when it has no errors.
fn load_scene(source: &Source, report: &mut Report) -> Option<tpps::Scene> {
    load_scene_reading(source, report, &mut Vec::new())
}

/// [`load_scene`], putting the files it read in `read`: the file's
/// imports (the file itself is the caller's).
fn load_scene_reading(
    source: &Source,
    report: &mut Report,
    read: &mut Vec<PathBuf>,
) -> Option<tpps::Scene> {
    let (scene, sources) = tpps::check_scene_at(&source.text, &source.path);
    read.extend(sources.files.iter().skip(1).map(|f| PathBuf::from(&f.name)));
    match scene {
        Ok(scene) => {
            report.diagnostics(&sources, &scene.warnings);
            Some(scene)
        }
        Err(diagnostics) => {
            report_errors_in(source, &sources, &diagnostics, report);
            None
        }
    }
}

/// Refuses to `what` (measure, mesh) a scene whose check found a solid
/// unbounded (W0003): no integral or mesh holds what reaches infinity,
/// and the numbers would look like a solid's.
fn refuse_unbounded(source: &Source, scene: &tpps::Scene, what: &str) -> Result<(), String> {
    let unbounded = scene
        .warnings
        .0
        .iter()
        .any(|d| d.code == tpps::diagnostic::Code::Unbounded);
    match unbounded {
        true => Err(format!(
            "cannot {what} `{}`: the solid is unbounded (W0003 above)",
            source.name
        )),
        false => Ok(()),
    }
}

/// The solid of a checked `scene` a command works on: the one named
/// `pick` (an error where the file has none of that name), or the file's
/// only one (a scene of several is E0037); printing the diagnostics. None
/// when they hold errors.
fn only(
    source: &Source,
    scene: tpps::Scene,
    pick: Option<&str>,
    report: &mut Report,
) -> Result<Option<tpps::Checked>, String> {
    if pick.is_none() {
        return Ok(scene
            .into_only()
            .map_err(|d| report_errors(source, &d, report))
            .ok());
    }
    let warnings = scene.warnings.clone();
    let named = picked(source, scene, pick)?.remove(0);
    Ok(Some(tpps::Checked {
        solid: named.solid,
        warnings,
    }))
}

/// Compiles each of `solids` (of `source`), with its colour; None (the
/// errors reported) where one fails.
fn compile_solids(
    source: &Source,
    solids: Vec<tpps::NamedSolid>,
    variant: Variant,
    report: &mut Report,
) -> Option<Vec<(tpps::Compiled, Option<[f64; 3]>)>> {
    let mut compiled = Vec::with_capacity(solids.len());
    for named in solids {
        let checked = tpps::Checked {
            solid: named.solid,
            warnings: Diagnostics::default(),
        };
        match tpps::compile_checked(checked, variant) {
            Ok(c) => compiled.push((c, named.color)),
            Err(diagnostics) => {
                report_errors(source, &diagnostics, report);
                return None;
            }
        }
    }
    Some(compiled)
}

/// Compiles what `view` shows of a file: the solid `pick` names, or every
/// solid (a scene's, or a plain file's one).
fn compile_file(
    source: &Source,
    (variant, pick): (Variant, Option<&str>),
    report: &mut Report,
    read: &mut Vec<PathBuf>,
) -> Result<Option<render::window::Loadable>, String> {
    let Some(scene) = load_scene_reading(source, report, read) else {
        return Ok(None);
    };
    let blocks = scene.has_blocks();
    let solids = picked(source, scene, pick)?;
    Ok(
        compile_solids(source, solids, variant, report).map(|solids| render::window::Loadable {
            solids,
            scene: blocks,
        }),
    )
}

/// Checks every file; fails if any has errors (or, denied, warnings). A
/// file that cannot be read is said and the others still checked.
fn check(paths: &[PathBuf], deny_warnings: bool, stats: bool) -> Result<ExitCode, String> {
    let mut failed = false;
    for path in paths {
        match check_one(path, deny_warnings, stats) {
            Ok(code) => failed |= code != ExitCode::SUCCESS,
            Err(message) => {
                stderr_line!("error: {message}");
                failed = true;
            }
        }
    }
    Ok(if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn check_one(path: &Path, deny_warnings: bool, stats: bool) -> Result<ExitCode, String> {
    let source = read(path)?;
    let Some(scene) = load_scene(&source, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    let warnings = scene.warnings.warning_count();
    let counted = format!("{warnings} warning{}", if warnings == 1 { "" } else { "s" });
    let denied = deny_warnings && warnings > 0;
    if denied {
        outln!(
            "{}: failed, {counted} (denied by --deny-warnings)",
            source.name
        )?;
    } else {
        outln!("{}: ok, {counted}", source.name)?;
    }
    if stats {
        outln!("solids: {}", scene.solids.len())?;
        let shapes = scene.shapes();
        let shape_of: std::collections::HashMap<usize, &tpps::shapes::Shape> = shapes
            .iter()
            .flat_map(|shape| shape.instances.iter().map(move |i| (i.solid, shape)))
            .collect();
        if scene.has_blocks() {
            outln!(
                "shapes: {} (solids that are one solid moved, turned or scaled share one)",
                shapes.len()
            )?;
        }
        for (k, named) in scene.solids.iter().enumerate() {
            if scene.has_blocks() {
                let template = shape_of[&k].template;
                match template == k {
                    true => outln!("solid {}:", named.name)?,
                    false => outln!(
                        "solid {}: the shape of {}, placed",
                        named.name,
                        scene.solids[template].name
                    )?,
                }
            }
            print_stats(&named.solid)?;
        }
    }
    Ok(if denied {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// What `check --stats` says of one solid: node counts, det J.
fn print_stats(solid: &tpps::solid::Solid) -> Result<(), String> {
    let s = solid.stats();
    outln!(
        "nodes: M {}, M with ∂/∂u ∂/∂v ∂/∂w {}",
        s.m_nodes,
        s.with_derivatives
    )?;
    for (face, n) in FaceId::ALL.iter().zip(&s.face_nodes) {
        let name = solid.face_name(*face);
        outln!("nodes: face {name} with both partials {n}")?;
    }
    let folds = solid.folds();
    let sampled = folds
        .sampled
        .map_or("no finite sample".to_string(), |(lo, hi)| {
            format!("[{lo:.6e}, {hi:.6e}] at the samples")
        });
    outln!(
        "det J: {sampled}, within [{:.6e}, {:.6e}] (intervals); sign undecided on {:.2}% of the box; {}",
        folds.bound.lo,
        folds.bound.hi,
        100.0 * folds.undecided,
        if folds.fold.is_some() { "folds" } else { "no fold found" }
    )?;
    Ok(())
}

fn intersect(
    (path, pick): (&Path, Option<&str>),
    from: DVec3,
    to: DVec3,
    json: bool,
) -> Result<ExitCode, String> {
    let source = read(path)?;
    let Some(scene) = load_scene(&source, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    refuse_unbounded(&source, &scene, "measure")?;
    let blocks = scene.has_blocks();
    let solids = picked(&source, scene, pick)?;
    let mut objects = Vec::with_capacity(solids.len());
    for named in &solids {
        let result = Intersector::new(&named.solid).intersect(from, to);
        if json {
            let mut object = intersection_json(&named.solid, &result);
            if blocks {
                object["solid"] = serde_json::json!(named.name);
            }
            objects.push(object);
            continue;
        }
        if blocks {
            outln!("solid {}:", named.name)?;
        }
        print_intersection(&named.solid, &result)?;
    }
    if json {
        let out = match blocks {
            true => serde_json::json!({ "solids": objects }),
            false => objects.remove(0),
        };
        outln!("{out}")?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A solid's intersection with the segment as JSON: its hits and inside
/// intervals.
fn intersection_json(
    solid: &tpps::solid::Solid,
    result: &tpps::intersect::Intersection,
) -> serde_json::Value {
    let face_name = |id: FaceId| solid.face_name(id);
    let hits: Vec<_> = result
        .hits()
        .map(|r| {
            serde_json::json!({
                "face": face_name(r.face),
                "u": r.params[0], "v": r.params[1], "w": r.params[2], "t": r.t,
            })
        })
        .chain(result.folds.iter().map(|f| {
            serde_json::json!({
                "face": "fold",
                "u": f.params[0], "v": f.params[1], "w": f.params[2], "t": f.t,
            })
        }))
        .collect();
    serde_json::json!({ "hits": hits, "inside": result.inside })
}

/// A solid's intersection with the segment as a table: each face's
/// solutions, then the inside intervals.
fn print_intersection(
    solid: &tpps::solid::Solid,
    result: &tpps::intersect::Intersection,
) -> Result<(), String> {
    let face_name = |id: FaceId| solid.face_name(id);
    outln!(
        "{:<8} {:>12} {:>12} {:>12} {:>12}",
        "face",
        "u",
        "v",
        "w",
        "t"
    )?;
    for face in FaceId::ALL {
        let name = face_name(face);
        let mut any = false;
        for r in result.roots.iter().filter(|r| r.face == face) {
            any = true;
            let [u, v, w] = r.params;
            let status = if r.in_range {
                "hit"
            } else {
                "outside the ranges"
            };
            outln!(
                "{name:<8} {u:>12.6} {v:>12.6} {w:>12.6} {:>12.6}  {status}",
                r.t
            )?;
        }
        if !any {
            outln!("{name:<8} no solution")?;
        }
    }
    for f in &result.folds {
        let [u, v, w] = f.params;
        outln!(
            "{:<8} {u:>12.6} {v:>12.6} {w:>12.6} {:>12.6}  hit (det J = 0)",
            "fold",
            f.t
        )?;
    }
    if result.inside.is_empty() {
        let touches = result.hits().any(|r| (0.0..=1.0).contains(&r.t)) || !result.folds.is_empty();
        let why = if touches {
            "the segment touches the boundary only"
        } else {
            "the segment misses the solid"
        };
        outln!("inside: none ({why})")?;
    }
    for [a, b] in &result.inside {
        outln!("inside: t in [{a:.6}, {b:.6}]")?;
    }
    Ok(())
}

fn measure((path, pick): (&Path, Option<&str>), json: bool) -> Result<ExitCode, String> {
    use tpps::measure::Estimate;
    let source = read(path)?;
    let Some(scene) = load_scene(&source, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    refuse_unbounded(&source, &scene, "measure")?;
    let blocks = scene.has_blocks();
    let solids = picked(&source, scene, pick)?;
    let measures: Vec<tpps::measure::Measures> = solids
        .iter()
        .map(|s| tpps::measure::Measures::of(&s.solid))
        .collect();
    // The solids' volumes add (where they do not overlap), and so do their
    // error bounds.
    let total = Estimate {
        value: measures.iter().map(|m| m.volume.value).sum(),
        error: measures.iter().map(|m| m.volume.error).sum(),
    };
    if json {
        let e = |e: &Estimate| serde_json::json!({ "value": e.value, "error": e.error });
        let v = |v: &[Estimate; 3]| v.iter().map(e).collect::<Vec<_>>();
        let mut objects: Vec<serde_json::Value> = solids
            .iter()
            .zip(&measures)
            .map(|(named, m)| {
                let mut object = serde_json::json!({
                    "volume": e(&m.volume),
                    "image_volume": m.image_volume.as_ref().map(e),
                    "signed_volume": e(&m.signed_volume),
                    "area": e(&m.area),
                    "centroid": v(&m.centroid),
                    "inertia": m.inertia.iter().map(v).collect::<Vec<_>>(),
                    "bounds": { "min": v(&m.bounds[0]), "max": v(&m.bounds[1]) },
                    "folds": m.folds,
                });
                if blocks {
                    object["solid"] = serde_json::json!(named.name);
                }
                object
            })
            .collect();
        let out = match blocks {
            true => serde_json::json!({ "solids": objects, "total_volume": e(&total) }),
            false => objects.remove(0),
        };
        outln!("{out}")?;
        return Ok(ExitCode::SUCCESS);
    }
    let e = |e: &Estimate| format!("{:.6} ± {:.1e}", e.value, e.error);
    let v = |v: &[Estimate; 3]| v.iter().map(e).collect::<Vec<_>>().join(", ");
    for (named, m) in solids.iter().zip(&measures) {
        if blocks {
            outln!("solid {}:", named.name)?;
        }
        outln!(
            "volume      {}  (∫|det J|; ∫det J = {})",
            e(&m.volume),
            e(&m.signed_volume)
        )?;
        if let Some(image) = &m.image_volume {
            outln!(
                "image       {}  (the volume of the image it folds into)",
                e(image)
            )?;
        }
        outln!("area        {}", e(&m.area))?;
        outln!("centroid    ({})", v(&m.centroid))?;
        for (k, row) in m.inertia.iter().enumerate() {
            let label = if k == 0 { "inertia" } else { "" };
            outln!("{label:<11} [{}]", v(row))?;
        }
        outln!("bounds min  ({})", v(&m.bounds[0]))?;
        outln!("bounds max  ({})", v(&m.bounds[1]))?;
        if m.folds {
            stderr_line!("warning: the solid folds (W0002): `image` is the volume of what it covers; the integrals count points it covers twice, and the area its faces inside the image");
        }
    }
    if blocks {
        outln!(
            "total volume {}  (the solids' sum, counting overlaps twice)",
            e(&total)
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

fn compile(
    (path, pick): (&Path, Option<&str>),
    target: Option<TargetArg>,
    method: Method,
    stage: Option<StageArg>,
    output: Option<&Path>,
    stats: bool,
    (up, section): (Option<DVec3>, Option<Plane>),
) -> Result<ExitCode, String> {
    let target = TargetArg::resolve(target, output)?;
    if let Some(output) = output {
        writable(output)?;
    }
    let glsl = matches!(target, TargetArg::Glsl | TargetArg::GlslEs);
    if stage.is_some() && !glsl {
        return Err(
            "--stage picks the GLSL stage (one per file); this target holds both".to_string(),
        );
    }
    let orbits = matches!(target, TargetArg::Shadertoy | TargetArg::Html);
    if up.is_some() && !orbits {
        return Err(
            "--up sets the orbit of --target shadertoy and html; the other targets take the camera from the uniform".to_string(),
        );
    }
    if section.is_some() && !matches!(target, TargetArg::Html) {
        return Err(
            "--section sets the cut of --target html; the other targets are compiled without sections".to_string(),
        );
    }
    let source = read(path)?;
    let variant = Variant::new(method, section.is_some()).map_err(|e| format!("--section: {e}"))?;
    let report = &mut Report::Terminal;
    let Some(scene) = load_scene(&source, report) else {
        return Ok(ExitCode::FAILURE);
    };
    if scene.has_blocks() && pick.is_none() {
        let page = page_options(path, None, up, section);
        return compile_scene(&source, scene, (target, variant, page), (output, stats));
    }
    let Some(checked) = only(&source, scene, pick, report)? else {
        return Ok(ExitCode::FAILURE);
    };
    let Ok(compiled) =
        tpps::compile_checked(checked, variant).map_err(|d| report_errors(&source, &d, report))
    else {
        return Ok(ExitCode::FAILURE);
    };
    let stage = match stage {
        Some(StageArg::Vertex) => Stage::Vertex,
        Some(StageArg::Fragment) | None => Stage::Fragment,
        Some(StageArg::Embed) => Stage::Embedded,
    };
    let bytes: Vec<u8> = match target {
        TargetArg::Wgsl => compiled.wgsl().map(String::into_bytes),
        TargetArg::Spirv => compiled
            .spirv()
            .map(|words| words.iter().flat_map(|w| w.to_le_bytes()).collect()),
        TargetArg::Glsl => compiled.glsl(stage, false).map(String::into_bytes),
        TargetArg::GlslEs => compiled.glsl(stage, true).map(String::into_bytes),
        TargetArg::Shadertoy => compiled
            .shadertoy(&shadertoy_look(&orbit_view(up), &[&compiled.solid])?)
            .map(String::into_bytes),
        TargetArg::Html => {
            let options = page_options(path, pick, up, section);
            render::page::page(&compiled, &options).map(String::into_bytes)
        }
        TargetArg::Msl => compiled.msl().map(String::into_bytes),
        TargetArg::Hlsl => compiled.hlsl().map(String::into_bytes),
    }
    .map_err(|e| e.to_string())?;
    if stats {
        stderr_line!(
            "{:<14} {:<22} {:>12} {:>12} {:>14}",
            "function",
            "face, path",
            "tree nodes",
            "graph nodes",
            "IR expressions"
        );
        for ((f, id), kind) in compiled
            .function_stats()
            .iter()
            .zip(FaceId::ALL)
            .zip(compiled.face_kinds())
        {
            let path = match method {
                Method::Exact => kind.name(),
                Method::Paper => "paper newton",
            };
            let face = format!("{}, {path}", compiled.solid.face_name(id));
            stderr_line!(
                "{:<14} {:<22} {:>12} {:>12} {:>14}",
                f.name,
                face,
                f.tree_nodes,
                f.graph_nodes,
                f.ir_expressions
            );
        }
        // After the faces' functions: the fold's and the inside's.
        for f in compiled.function_stats().iter().skip(FaceId::ALL.len()) {
            let what = match &compiled.solid.plan().fold {
                Some(fold) if f.name == "fold_eval" => format!("fold, {} cells", fold.cells.len()),
                _ => "inside, sections".to_string(),
            };
            stderr_line!(
                "{:<14} {:<22} {:>12} {:>12} {:>14}",
                f.name,
                what,
                f.tree_nodes,
                f.graph_nodes,
                f.ir_expressions
            );
        }
    }
    write_output(output, &bytes, matches!(target, TargetArg::Spirv))
}

/// `tpps compile` of a whole scene: one module of its shapes.
fn compile_scene(
    source: &Source,
    scene: tpps::Scene,
    (target, variant, page): (TargetArg, Variant, render::page::PageOptions),
    (output, stats): (Option<&Path>, bool),
) -> Result<ExitCode, String> {
    if matches!(target, TargetArg::Glsl | TargetArg::GlslEs) {
        return Err(format!(
            "GLSL holds one entry point a file: pick a solid of the scene with --solid NAME (it holds {}), or compile the whole scene to wgsl, spirv, msl, hlsl, shadertoy or html",
            scene.names().join(", ")
        ));
    }
    let compiled = match tpps::compile_scene(&scene, variant) {
        Ok(c) => c,
        Err(d) => {
            report_errors(source, &d, &mut Report::Terminal);
            return Ok(ExitCode::FAILURE);
        }
    };
    let solids: Vec<&tpps::solid::Solid> = scene.solids.iter().map(|s| &s.solid).collect();
    let bytes: Vec<u8> = match target {
        TargetArg::Spirv => compiled
            .spirv()
            .map(|words| words.iter().flat_map(|w| w.to_le_bytes()).collect()),
        TargetArg::Msl => compiled.msl().map(String::into_bytes),
        TargetArg::Hlsl => compiled.hlsl().map(String::into_bytes),
        TargetArg::Html => {
            render::page::scene_page(&compiled, &solids, &page).map(String::into_bytes)
        }
        TargetArg::Shadertoy => compiled
            .shadertoy(&shadertoy_look(&page.view, &solids)?)
            .map(String::into_bytes),
        _ => compiled.wgsl().map(String::into_bytes),
    }
    .map_err(|e| e.to_string())?;
    if stats {
        let module = compiled.naga_module();
        stderr_line!(
            "{} solids, {} shapes: {} functions, {} entry points, {} constants",
            compiled
                .shapes
                .iter()
                .map(|s| s.solids.len())
                .sum::<usize>(),
            compiled.shapes.len(),
            module.functions.len(),
            module.entry_points.len(),
            module.constants.len()
        );
        for (k, shape) in compiled.shapes.iter().enumerate() {
            let names: Vec<&str> = shape.solids.iter().map(|s| s.name.as_str()).collect();
            stderr_line!("shape {k}: {}", names.join(", "));
        }
    }
    write_output(output, &bytes, matches!(target, TargetArg::Spirv))
}

/// What the render line says of a GPU passed over for the CPU, if any.
fn fallback_note(fallback: Option<&render::Fallback>) -> String {
    match fallback {
        Some(software @ render::Fallback::Software(_)) => format!("; {software} (--gpu uses it)"),
        Some(other) => format!("; {other}"),
        None => String::new(),
    }
}

/// The look `--target shadertoy` bakes: `view` about `solids`, framed for
/// ShaderToy's 16:9 canvas.
fn shadertoy_look(
    view: &View,
    solids: &[&tpps::solid::Solid],
) -> Result<tpps::shader::StandaloneLook, String> {
    view.standalone(&RenderOptions::default(), solids, 16, 9)
}

/// Writes a compiled file to `output`, or to stdout (not binary to a
/// terminal).
fn write_output(output: Option<&Path>, bytes: &[u8], binary: bool) -> Result<ExitCode, String> {
    match output {
        Some(out) => std::fs::write(out, bytes)
            .map_err(|e| format!("cannot write `{}`: {e}", out.display()))?,
        None if binary && std::io::stdout().is_terminal() => {
            return Err("SPIR-V is binary: give an output file with -o, or pipe stdout".to_string())
        }
        None => write_stdout(bytes)?,
    }
    Ok(ExitCode::SUCCESS)
}

fn export(
    (path, pick): (&Path, Option<&str>),
    output: &Path,
    resolution: u32,
    preview: Option<&Path>,
    size: SizeArgs,
) -> Result<ExitCode, String> {
    let format = tpps::mesh::Format::from_path(output)?;
    writable(output)?;
    if let Some(preview) = preview {
        writable(preview)?;
    }
    let source = read(path)?;
    let Some(scene) = load_scene(&source, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    refuse_unbounded(&source, &scene, "export")?;
    let solids = picked(&source, scene, pick)?;
    if solids.len() > 1 && format == tpps::mesh::Format::Stl {
        return Err(format!(
            "`{}` holds {} solids; an STL file holds one body: write *.3mf or *.obj (one object per solid), or pick one with --solid NAME",
            source.name,
            solids.len()
        ));
    }
    if solids.len() > 1 && preview.is_some() {
        return Err("--preview draws one solid's mesh: pick it with --solid NAME".to_string());
    }
    let mut meshes = Vec::with_capacity(solids.len());
    for named in &solids {
        let label = match solids.len() {
            1 => source.name.clone(),
            _ => format!("{}: solid `{}`", source.name, named.name),
        };
        meshes.push(mesh_of(&label, &named.solid, resolution)?);
    }
    let named: Vec<tpps::mesh::NamedMesh> = solids
        .iter()
        .zip(&meshes)
        .map(|(s, mesh)| tpps::mesh::NamedMesh {
            name: &s.name,
            color: s.color.unwrap_or(Style::default().color),
            mesh,
        })
        .collect();
    let bytes = match (named.len(), format) {
        (1, _) => format.write(&named[0])?,
        (_, tpps::mesh::Format::ThreeMf) => tpps::mesh::write_3mf(&named)?,
        _ => {
            let mtl = output.with_extension("mtl");
            let mtl_name = mtl.file_name().expect("a file name").to_string_lossy();
            let (obj, materials) = tpps::mesh::write_obj_scene(&named, &mtl_name);
            std::fs::write(&mtl, materials)
                .map_err(|e| format!("cannot write `{}`: {e}", mtl.display()))?;
            obj.into_bytes()
        }
    };
    std::fs::write(output, bytes)
        .map_err(|e| format!("cannot write `{}`: {e}", output.display()))?;
    if let Some(png) = preview {
        let camera = Camera::default_for(&solids[0].solid, size.width, size.height);
        render::mesh::rasterize(&meshes[0], &camera, &Style::default(), true)
            .save_png(png)
            .map_err(|e| e.to_string())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The solids a command on the whole scene works on: the one named
/// `pick`, or all.
fn picked(
    source: &Source,
    scene: tpps::Scene,
    pick: Option<&str>,
) -> Result<Vec<tpps::NamedSolid>, String> {
    let Some(name) = pick else {
        return Ok(scene.solids);
    };
    if !scene.has_blocks() {
        return Err(format!(
            "`{}` is one solid (`M = …`, no `solid` blocks): --solid picks a solid of a scene; leave it out",
            source.name
        ));
    }
    let scene_names: Vec<String> = scene.names().into_iter().map(String::from).collect();
    let names = scene_names.join(", ");
    let one: Vec<tpps::NamedSolid> = scene
        .solids
        .into_iter()
        .filter(|s| s.name == name)
        .collect();
    if one.is_empty() {
        let suggestion =
            tpps::diagnostic::did_you_mean(name, scene_names.iter().map(String::as_str))
                .map_or(String::new(), |s| format!(" (did you mean `{s}`?)"));
        return Err(format!(
            "`{}` holds no solid `{name}`{suggestion}; it holds {names}",
            source.name
        ));
    }
    Ok(one)
}

/// Meshes a solid, saying (under `label`) what came out: the counts, the
/// volume against the solid's, whether it is closed.
fn mesh_of(label: &str, solid: &tpps::solid::Solid, resolution: u32) -> Result<Mesh, String> {
    let (mesh, report) =
        tpps::mesh::tessellate(solid, resolution).map_err(|e| format!("{label}: {e}"))?;
    if mesh.triangles.is_empty() {
        let faces = solid.plan().boundary().count();
        return Err(if faces == 0 {
            format!("{label}: the solid has no boundary face with area to mesh")
        } else {
            format!(
                "{label}: at --resolution {resolution} every triangle of its {faces} boundary faces collapsed: give a higher --resolution"
            )
        });
    }
    let [su, sv, sw] = report.segments;
    stderr_line!(
        "{label}: {} triangles, {} vertices (segments u {su}, v {sv}, w {sw})",
        mesh.triangles.len(),
        mesh.positions.len()
    );
    let volume = tpps::measure::volume(solid);
    stderr_line!(
        "volume {:.6} (the solid's: {volume:.6}, {:+.3}%)",
        report.volume,
        100.0 * (report.volume - volume) / volume
    );
    if report.open_edges > 0 || report.flipped_edges > 0 {
        stderr_line!(
            "warning: the mesh is not closed: {} edges not shared by two triangles, {} walked the same way by both",
            report.open_edges, report.flipped_edges
        );
    } else {
        stderr_line!("watertight: every edge is shared by two triangles, all facing out");
    }
    Ok(mesh)
}

/// `tpps render`: `outputs` are the image and, where asked, the depths.
fn render(
    (path, pick): (&Path, Option<&str>),
    (output, depth): (&Path, Option<&Path>),
    size: SizeArgs,
    look: &LookArgs,
    (backend, pipeline): (Backend, render::Pipeline),
    turntable: Option<Turntable>,
) -> Result<ExitCode, String> {
    let SizeArgs { width, height } = size;
    if width == 0 || height == 0 {
        return Err(format!("the image must have pixels, not {width}×{height}"));
    }
    let max = render::MAX_IMAGE_SIDE;
    if width > max || height > max {
        return Err(format!(
            "{width}×{height} is larger than tpps renders ({max}×{max})"
        ));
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
            ));
        }
        writable(depth)?;
    }
    let still = render::StillFormat::from_path(output);
    if turntable.is_none() && still.is_none() {
        return Err(format!(
            "`{}`: a still image is written as PNG or JPEG: name it *.png, *.jpg or *.jpeg (*.gif and *.apng are turntables, with --turntable)",
            output.display()
        ));
    }
    let animation = match turntable {
        Some(_) if look.eye.is_some() => return Err(
            "--turntable orbits the eye: place it with --theta, --phi and --distance, not --eye"
                .to_string(),
        ),
        Some(t) => Some((t, AnimationFormat::from_path(output)?)),
        None => None,
    };
    let view = look.view();
    view.validate().map_err(|e| e.to_string())?;
    let variant = look.variant()?;
    let source = read(path)?;
    let Some(scene) = load_scene(&source, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    if scene.has_blocks() || pick.is_some() {
        let solids = picked(&source, scene, pick)?;
        let written = match animation {
            Some(turntable) => Written::Turntable(turntable),
            None => Written::Still(still.expect("a still's format was checked"), depth),
        };
        return render_scene(&source, solids, (output, written), size, look, backend);
    }
    let checked = scene
        .into_only()
        .expect("a file without blocks holds one solid");
    let compiled = match tpps::compile_checked(checked, variant) {
        Ok(compiled) => compiled,
        Err(diagnostics) => {
            report_errors(&source, &diagnostics, &mut Report::Terminal);
            return Ok(ExitCode::FAILURE);
        }
    };
    view.validate_for(&compiled.solid.bounds())
        .map_err(|e| e.to_string())?;
    let renderer = Renderer::new_with(&compiled, backend, pipeline).map_err(|e| e.to_string())?;
    let why = fallback_note(renderer.fallback());
    stderr_line!(
        "{}: {width}×{height}, {} method, on {}{why}",
        output.display(),
        look.method.name(),
        renderer.device()
    );
    let solid = &compiled.solid;
    let mut options = look.options();
    let Some((turntable, format)) = animation else {
        let camera = view.camera(solid, width, height);
        if options.shade == ShadeMode::Iterations && options.heat_scale.is_none() {
            let scale = renderer
                .heat_scale(&camera, &options)
                .map_err(|e| e.to_string())?;
            options.heat_scale = Some(scale);
        }
        legend(&compiled, &options);
        let bar = Bar::new("rows");
        let image = renderer
            .render(&camera, &options, &bar.progress(height as u64))
            .map_err(|e| e.to_string())?;
        bar.finish();
        warn_if_empty(&compiled, &options, &[&image]);
        let format = still.expect("a still's format was checked");
        image.save(output, format).map_err(|e| e.to_string())?;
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
            scale = scale.max(most.map_err(|e| e.to_string())?);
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
        frames.push(frame.map_err(|e| e.to_string())?);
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
) -> Result<(), String> {
    let delay_ms = (1000.0 / turntable.fps).round().clamp(1.0, u16::MAX as f64) as u16;
    let bytes = render::animation::encode(frames, delay_ms, format).map_err(|e| e.to_string())?;
    std::fs::write(output, bytes).map_err(|e| format!("cannot write `{}`: {e}", output.display()))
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
) -> Result<ExitCode, String> {
    let view = look.view();
    let variant = look.variant()?;
    let names: Vec<String> = solids.iter().map(|s| s.name.clone()).collect();
    let Some(compiled) = compile_solids(source, solids, variant, &mut Report::Terminal) else {
        return Ok(ExitCode::FAILURE);
    };
    let all: Vec<&tpps::solid::Solid> = compiled.iter().map(|(c, _)| &c.solid).collect();
    view.validate_for(&render::camera::framing(&all).1)
        .map_err(|e| e.to_string())?;
    let renderer =
        render::scene::SceneRenderer::new(&compiled, backend).map_err(|e| e.to_string())?;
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
                    scale = scale.max(most.map_err(|e| e.to_string())?);
                }
                options.heat_scale = Some(scale);
            }
            let bar = Bar::new("frames");
            let progress = bar.progress(cameras.len() as u64);
            let mut frames = Vec::with_capacity(cameras.len());
            for camera in &cameras {
                let frame = renderer.render(camera, &options, &render::Progress::hidden());
                frames.push(frame.map_err(|e| e.to_string())?);
                progress.advance(1);
            }
            bar.finish();
            save_animation(output, &frames, turntable)?;
            return Ok(ExitCode::SUCCESS);
        }
    };
    let camera = view.camera_of(&all, width, height);
    let bar = Bar::new("solids");
    let image = renderer
        .render(&camera, &options, &bar.progress(names.len() as u64))
        .map_err(|e| e.to_string())?;
    bar.finish();
    image.save(output, still).map_err(|e| e.to_string())?;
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
            if compiled.solid.plan().fold.is_some() {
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
) -> Result<(), String> {
    let depths = depths.map_err(|e| e.to_string())?;
    let bytes = depths.encode_npy().map_err(|e| e.to_string())?;
    std::fs::write(path, bytes).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// Refuses an output whose folder does not exist, or that is a folder,
/// before any work is done (the write would fail after the render).
fn writable(output: &Path) -> Result<(), String> {
    match output.parent() {
        _ if output.is_dir() => Err(format!(
            "cannot write `{}`: it is a folder",
            output.display()
        )),
        Some(folder) if !folder.as_os_str().is_empty() && !folder.is_dir() => Err(format!(
            "cannot write `{}`: the folder `{}` does not exist",
            output.display(),
            folder.display()
        )),
        _ => Ok(()),
    }
}

/// A progress bar on stderr for a long render: drawn on a terminal once the
/// render has taken a second, never elsewhere.
struct Bar {
    bar: std::sync::Arc<std::sync::Mutex<Option<indicatif::ProgressBar>>>,
    unit: &'static str,
}

impl Bar {
    fn new(unit: &'static str) -> Bar {
        Bar {
            bar: Default::default(),
            unit,
        }
    }

    /// The render's progress, `total` steps, reported to this bar.
    fn progress(&self, total: u64) -> render::Progress {
        let (bar, unit) = (self.bar.clone(), self.unit);
        let start = std::time::Instant::now();
        let terminal = std::io::stderr().is_terminal();
        render::Progress::new(total, move |done, total| {
            if !terminal || start.elapsed() < std::time::Duration::from_secs(1) {
                return;
            }
            let mut bar = bar.lock().unwrap_or_else(|e| e.into_inner());
            let bar = bar.get_or_insert_with(|| {
                let style = indicatif::ProgressStyle::with_template(&format!(
                    "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{eta}} left"
                ))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> ");
                indicatif::ProgressBar::new(total).with_style(style)
            });
            bar.set_position(done);
        })
    }

    /// Clears the bar, if one was drawn.
    fn finish(&self) {
        if let Some(bar) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            bar.finish_and_clear();
        }
    }
}

/// A full turn of the eye around the vertical axis.
#[derive(Clone, Copy)]
struct Turntable {
    frames: u32,
    fps: f64,
}

/// How a page shows the solid: `tpps render`'s default view and look at
/// its default size, about `up`, cut by `section`; named for the solid
/// picked or the file.
/// The default view about the vertical `--up` gives (z where none): what
/// the page and ShaderToy orbit from.
fn orbit_view(up: Option<DVec3>) -> View {
    View {
        up: up.unwrap_or(render::camera::DEFAULT_UP),
        ..View::default()
    }
}

fn page_options(
    path: &Path,
    pick: Option<&str>,
    up: Option<DVec3>,
    section: Option<Plane>,
) -> render::page::PageOptions {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    render::page::PageOptions {
        name: pick.map_or_else(|| stem.into_owned(), str::to_string),
        view: orbit_view(up),
        render: RenderOptions {
            section,
            ..RenderOptions::default()
        },
        size: render::camera::DEFAULT_SIZE,
    }
}

/// The page's data of a file: its whole scene (a file of `solid` blocks,
/// none picked), or its one solid; None where it has errors (reported).
fn page_data(
    source: &Source,
    (variant, pick): (Variant, Option<&str>),
    options: &render::page::PageOptions,
    (report, read): (&mut Report, &mut Vec<PathBuf>),
) -> Result<Option<render::page::SolidData>, String> {
    let Some(scene) = load_scene_reading(source, report, read) else {
        return Ok(None);
    };
    let data = if scene.has_blocks() && pick.is_none() {
        let Ok(compiled) =
            tpps::compile_scene(&scene, variant).map_err(|d| report_errors(source, &d, report))
        else {
            return Ok(None);
        };
        let solids: Vec<&tpps::solid::Solid> = scene.solids.iter().map(|s| &s.solid).collect();
        render::page::SolidData::scene(&compiled, &solids, options)
    } else {
        let Some(checked) = only(source, scene, pick, report)? else {
            return Ok(None);
        };
        let Ok(compiled) =
            tpps::compile_checked(checked, variant).map_err(|d| report_errors(source, &d, report))
        else {
            return Ok(None);
        };
        render::page::SolidData::new(&compiled, options)
    };
    data.map(Some).map_err(|e| e.to_string())
}

fn serve(
    (path, pick): (PathBuf, Option<String>),
    port: u16,
    (up, section): (Option<DVec3>, Option<Plane>),
) -> Result<ExitCode, String> {
    let variant =
        Variant::new(Method::Exact, section.is_some()).map_err(|e| format!("--section: {e}"))?;
    let options = page_options(&path, pick.as_deref(), up, section);
    let server = render::page::serve::Server::bind(port)
        .map_err(|e| format!("cannot listen on 127.0.0.1:{port}: {e}"))?;
    let watched = path.clone();
    // Each save's diagnostics go to the page and to the terminal.
    let build: render::page::serve::Build = Box::new(move |options| {
        let mut report = Report::Text(String::new());
        let mut files = vec![watched.clone()];
        let compiled = read(&watched).and_then(|source| {
            let state = (&mut report, &mut files);
            page_data(&source, (variant, pick.as_deref()), options, state)
        });
        let text = match report {
            Report::Text(text) => text,
            Report::Terminal => String::new(),
        };
        if colour_on_stderr() {
            stderr_text!("{text}");
        } else {
            stderr_text!("{}", render::page::terminal::plain(&text));
        }
        let data = match compiled {
            Ok(Some(compiled)) => {
                stderr_line!("{}: compiled", watched.display());
                Ok(compiled)
            }
            Ok(None) => Err(text),
            Err(e) => {
                stderr_line!("error: {e}");
                Err(format!("{text}error: {e}\n"))
            }
        };
        render::page::serve::Built { data, files }
    });
    stderr_line!(
        "serving {} at http://{}/ (Ctrl-C stops)",
        path.display(),
        server.address()
    );
    server
        .run(&path, options, build)
        .map_err(|e| format!("the server failed: {e}"))?;
    Ok(ExitCode::SUCCESS)
}

fn view(
    (path, pick): (PathBuf, Option<String>),
    (width, height): (u32, u32),
    look: &LookArgs,
    (screenshot, frames): (Option<PathBuf>, Option<u32>),
    pipeline: Option<render::Pipeline>,
) -> Result<ExitCode, String> {
    look.view().validate().map_err(|e| e.to_string())?;
    let method = look.variant()?.method;
    let section = look.section.is_some();
    let reload_path = path.clone();
    let (mut loaded, mut tried) = (false, false);
    let mut reload = move |method: Method| -> render::window::Reloaded {
        let variant = Variant { method, section };
        let mut files = Vec::new();
        let source = match read(&reload_path) {
            Ok(s) => s,
            Err(e) => {
                stderr_line!("error: {e}; keeping the last good solid");
                return render::window::Reloaded {
                    file: None,
                    read: files,
                };
            }
        };
        let report = &mut Report::Terminal;
        let compiled = match compile_file(&source, (variant, pick.as_deref()), report, &mut files) {
            Ok(compiled) => compiled,
            Err(e) => {
                stderr_line!("error: {e}");
                None
            }
        };
        let message = match (&compiled, loaded) {
            (None, true) => "not reloaded; keeping the last good solid",
            (None, false) => "not compiled yet; the window waits for a save that compiles",
            (Some(_), true) => "reloaded",
            (Some(_), false) if tried => "compiled",
            (Some(_), false) => "",
        };
        loaded |= compiled.is_some();
        tried = true;
        if !message.is_empty() {
            stderr_line!("{}: {message}", source.name);
        }
        render::window::Reloaded {
            file: compiled,
            read: files,
        }
    };
    // A file with errors opens too: the window waits for a save that
    // compiles. One that cannot be read is an error.
    read(&path)?;
    let first = reload(method);
    let options = render::window::ViewerOptions {
        path,
        view: look.view(),
        render: look.options(),
        method,
        pipeline,
        width,
        height,
        screenshot,
        frames,
    };
    render::window::run(options, first, Box::new(reload))?;
    Ok(ExitCode::SUCCESS)
}
