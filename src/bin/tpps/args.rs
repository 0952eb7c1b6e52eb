//! The flags several commands share, and the parsers of their values.

use clap::ValueEnum;
use std::path::Path;
use tpps::geom::DVec3;
use tpps::render::camera::View;
use tpps::render::section::Plane;
use tpps::render::{self, RenderOptions, ShadeMode, Style};
use tpps::{Method, Stage, Target, Variant};

#[derive(clap::Args, Clone, Copy)]
pub(crate) struct SizeArgs {
    /// Picture width in pixels.
    #[arg(long, default_value_t = render::camera::DEFAULT_SIZE.0,
          value_parser = parse_side, allow_hyphen_values = true)]
    pub(crate) width: u32,
    /// Picture height in pixels.
    #[arg(long, default_value_t = render::camera::DEFAULT_SIZE.1,
          value_parser = parse_side, allow_hyphen_values = true)]
    pub(crate) height: u32,
}

/// How a picture looks: method, shading, colours, supersampling, camera.
#[derive(clap::Args, Clone)]
pub(crate) struct LookArgs {
    #[arg(long, value_enum, default_value = "exact")]
    pub(crate) method: MethodArg,
    #[arg(long, value_enum, default_value = "lambert")]
    pub(crate) shade: ShadeArg,
    /// Supersampling: N gives N×N samples per pixel.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub(crate) samples: u32,
    /// Background colour: R,G,B (each in 0..1, as a file's colours),
    /// #rrggbb or a name (copper, black, white, grey, silver, red, orange,
    /// yellow, green, blue, purple).
    #[arg(long, value_parser = tpps::color::parse, default_value = "#cccccc")]
    pub(crate) background: [f64; 3],
    /// Colour of the solid, as --background takes it.
    #[arg(long, value_parser = tpps::color::parse, default_value = "copper")]
    pub(crate) color: [f64; 3],
    /// Eye position X,Y,Z (default: on the orbit around the look-at point).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub(crate) eye: Option<DVec3>,
    /// The point X,Y,Z looked at, seen at the image's centre (default: the
    /// point that centres the solid).
    #[arg(long, alias = "target", value_parser = parse_point, allow_hyphen_values = true)]
    pub(crate) look_at: Option<DVec3>,
    /// The world's vertical X,Y,Z: the orbit turns about it and the image
    /// shows it upright.
    #[arg(long, value_parser = parse_direction, default_value = "0,0,1", allow_hyphen_values = true)]
    pub(crate) up: DVec3,
    /// Orbit angle around the vertical, degrees from the front (−y when z
    /// is up) towards the right (+x) (default: 45 or −45, whichever shows
    /// more faces, else from behind).
    #[arg(long, value_parser = parse_finite, allow_hyphen_values = true)]
    pub(crate) theta: Option<f64>,
    /// Orbit angle down from the vertical, degrees.
    #[arg(long, default_value_t = render::camera::DEFAULT_PHI_DEG,
          value_parser = parse_finite, allow_hyphen_values = true)]
    pub(crate) phi: f64,
    /// Orbit radius (default: the one at which the solid fills most of the
    /// image).
    #[arg(long, value_parser = parse_positive)]
    pub(crate) distance: Option<f64>,
    /// Vertical field of view in degrees, in 0.1..179 (default: the
    /// paper's 2·atan(1/2) ≈ 53.13°).
    #[arg(long, value_parser = parse_fov)]
    pub(crate) fov: Option<f64>,
    /// The direction X,Y,Z towards the key light, in the solid's
    /// coordinates (default: above and to the left of the viewer; a weaker
    /// fill light comes from the lower right).
    #[arg(long, value_parser = parse_direction, allow_hyphen_values = true)]
    pub(crate) light: Option<DVec3>,
    /// Cut the solid by the plane "a*x + b*y + c*z = d", keeping the side
    /// where a*x + b*y + c*z <= d; the cut face shows each point's (u, v, w)
    /// as RGB. Exact method only.
    #[arg(long, value_parser = Plane::parse, allow_hyphen_values = true)]
    pub(crate) section: Option<Plane>,
    /// With --shade iterations: the Newton steps shown in the hottest
    /// colour (default: the most any pixel took; the scale is printed).
    #[arg(long, value_name = "STEPS", value_parser = clap::value_parser!(u32).range(1..))]
    pub(crate) scale: Option<u32>,
    /// Draw face borders and silhouettes as thin lines (render only).
    #[arg(long)]
    pub(crate) edges: bool,
}

impl LookArgs {
    pub(crate) fn view(&self) -> View {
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

    pub(crate) fn options(&self) -> RenderOptions {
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
    pub(crate) fn variant(&self) -> Result<Variant, String> {
        Variant::new(self.method.into(), self.section.is_some())
            .map_err(|e| format!("--section: {e}"))
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum PipelineArg {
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
pub(crate) enum ShadeArg {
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
pub(crate) enum TargetArg {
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

impl From<TargetArg> for Target {
    fn from(t: TargetArg) -> Target {
        match t {
            TargetArg::Wgsl => Target::Wgsl,
            TargetArg::Spirv => Target::Spirv,
            TargetArg::Glsl => Target::Glsl,
            TargetArg::GlslEs => Target::GlslEs,
            TargetArg::Shadertoy => Target::ShaderToy,
            TargetArg::Html => Target::Html,
            TargetArg::Msl => Target::Msl,
            TargetArg::Hlsl => Target::Hlsl,
        }
    }
}

impl TargetArg {
    /// The target `--target` names, or else `output`'s extension (WGSL
    /// where neither says); an error where the two disagree (an `.spv`
    /// file of GLSL text).
    pub(crate) fn resolve(
        target: Option<TargetArg>,
        output: Option<&Path>,
    ) -> Result<Target, String> {
        let named = output.and_then(|o| Some((o, Target::from_path(o)?)));
        match (target, named) {
            (Some(arg), Some((output, fits))) if !fits.contains(&arg.into()) => Err(format!(
                "`{}` names a {} file, but --target {} writes {}: name the file for its target, or leave --target out",
                output.display(),
                fits[0].words(),
                arg.to_possible_value().expect("no variant is skipped").get_name(),
                Target::from(arg).words()
            )),
            (Some(arg), _) => Ok(arg.into()),
            (None, Some((_, fits))) => Ok(fits[0]),
            (None, None) => Ok(Target::Wgsl),
        }
    }
}

impl From<StageArg> for Stage {
    fn from(s: StageArg) -> Stage {
        match s {
            StageArg::Vertex => Stage::Vertex,
            StageArg::Fragment => Stage::Fragment,
            StageArg::Embed => Stage::Embedded,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum MethodArg {
    /// Exact Jacobian from the symbolic derivatives, several starts, exact normals.
    Exact,
    /// The paper's method (central differences, one start), as the baseline.
    Paper,
}

impl MethodArg {
    pub(crate) fn name(self) -> &'static str {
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
pub(crate) enum StageArg {
    /// vs_main: the full-screen triangle.
    Vertex,
    /// fs_main: the picture's colour.
    Fragment,
    /// fs_embed: the colour and the hit's depth, for drawing into a scene.
    Embed,
}

/// Parses a picture's side in pixels: a whole number in
/// 1..=`MAX_IMAGE_SIDE` (a negative one is told so, not taken for a flag).
pub(crate) fn parse_side(s: &str) -> Result<u32, String> {
    let max = render::MAX_IMAGE_SIDE;
    match s.trim().parse::<i64>() {
        Ok(n) if (1..=max as i64).contains(&n) => Ok(n as u32),
        _ => Err(format!(
            "a picture's side is a whole number of pixels in 1..{max}, got `{s}`"
        )),
    }
}

/// Parses a finite number (angles: `nan` and `inf` point nowhere).
pub(crate) fn parse_finite(s: &str) -> Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("expected a finite number, got `{s}`"))
}

/// Parses a finite number above zero.
pub(crate) fn parse_positive(s: &str) -> Result<f64, String> {
    parse_finite(s)?;
    s.parse::<f64>()
        .ok()
        .filter(|x| *x > 0.0)
        .ok_or_else(|| format!("expected a number above 0, got `{s}`"))
}

/// Parses a field of view in degrees, open enough to see and not wrapping
/// behind the eye.
pub(crate) fn parse_fov(s: &str) -> Result<f64, String> {
    let (lo, hi) = render::camera::FOV_RANGE_DEG;
    match parse_finite(s)? {
        fov if (lo..=hi).contains(&fov) => Ok(fov),
        _ => Err(format!(
            "the field of view must lie in {lo}..{hi} degrees, got `{s}`"
        )),
    }
}

/// Parses a direction `X,Y,Z` (not zero).
pub(crate) fn parse_direction(s: &str) -> Result<DVec3, String> {
    let d = parse_point(s)?;
    if d.length() < 1e-12 {
        return Err(format!("a direction must not be zero, got `{s}`"));
    }
    Ok(d)
}

pub(crate) fn parse_fps(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(fps) if (0.1..=100.0).contains(&fps) => Ok(fps),
        _ => Err(format!(
            "frames per second must be a number in 0.1..100, got `{s}`"
        )),
    }
}

/// Parses a point `X,Y,Z`.
pub(crate) fn parse_point(s: &str) -> Result<DVec3, String> {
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
