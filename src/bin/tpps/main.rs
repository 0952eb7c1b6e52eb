//! The `tpps` command line: it only wires the library's stages together.

// First: its `outln!` is for the commands' modules.
#[macro_use]
mod output;
mod args;
mod check;
mod compile;
mod export;
mod intersect;
mod measure;
mod render;
mod report;
mod serve;
mod view;

use args::{
    parse_direction, parse_fps, parse_point, LookArgs, MethodArg, PipelineArg, SizeArgs, StageArg,
    TargetArg,
};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use tpps::geom::DVec3;
use tpps::render::section::Plane;
use tpps::render::{Backend, Pipeline};
use tpps::stderr_line;

/// What stops a command: said as `error: …`, exit code 1.
type Failure = Box<dyn std::error::Error>;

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
        /// For GLSL, which stage to write (one stage per file; by default
        /// the one the output's extension names, .vert or .frag, else the
        /// fragment stage). The other targets hold both.
        #[arg(long, value_enum)]
        stage: Option<StageArg>,
        /// Output file (stdout when absent; SPIR-V needs one).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Also write what the shader's `tree` storage buffer holds (the
        /// enclosure trees its search walks, as its header lays them out)
        /// to this file, for binding it elsewhere (not for shadertoy and
        /// html, which hold them).
        #[arg(long, value_name = "FILE")]
        trees: Option<PathBuf>,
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
        } => check::check(&files, deny_warnings, stats),
        Command::Intersect {
            file,
            solid,
            from,
            to,
            json,
        } => intersect::intersect((&file, solid.as_deref()), from, to, json),
        Command::Measure { file, solid, json } => measure::measure((&file, solid.as_deref()), json),
        Command::Compile {
            file,
            solid,
            target,
            method,
            stage,
            output,
            trees,
            stats,
            up,
            section,
        } => compile::compile(
            (&file, solid.as_deref()),
            target,
            method.into(),
            stage,
            (output.as_deref(), trees.as_deref()),
            stats,
            (up, section),
        ),
        Command::Serve {
            file,
            solid,
            port,
            up,
            section,
        } => serve::serve((file, solid), port, (up, section)),
        Command::Export {
            file,
            solid,
            output,
            resolution,
            preview,
            size,
        } => export::export(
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
        } => render::render(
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
                        Some(_) => Pipeline::Proxies,
                        None => Pipeline::STILL,
                    },
                    Pipeline::from,
                ),
            ),
            turntable.map(|frames| render::Turntable { frames, fps }),
        ),
        Command::View {
            file,
            solid,
            size,
            look,
            screenshot,
            frames,
            pipeline,
        } => view::view(
            (file, solid),
            (size.width, size.height),
            &look,
            (screenshot, frames),
            pipeline.map(Pipeline::from),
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
