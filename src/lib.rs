//! tpps compiles solids written as point-calculus equations into GPU
//! ray-casting shaders, and renders them.
//!
//! The stages: [`syntax`] (source → syntax tree), the check (syntax tree →
//! [`solid::Solid`] in the [`expr`] graph: [`check_source`]), [`plan`]
//! (solid → the boundary as a list of surfaces), [`shader`] (plan → validated
//! naga IR module), the backends (IR → WGSL, SPIR-V, GLSL, MSL, HLSL, on
//! [`Compiled`]), and from a compiled solid [`render`] (GPU and CPU
//! renderers of one algorithm), [`mesh`] (watertight triangle mesh, STL and
//! OBJ) and [`intersect`] (exact segment intersection on the CPU). [`geom`]
//! is the geometry they share, [`diagnostic`] what every stage reports.
//!
//! ```
//! let source = "A = (0,0,0); B = (1,0,0); C = (0,1,0); D = (0,0,1)
//! M = A*u*v*~w + B*~v*~w + C*~u*v*~w + D*w";
//! let compiled = tpps::compile(source).expect("a valid solid");
//! assert!(compiled.wgsl().unwrap().contains("fn face_0"));
//! ```

#![warn(missing_docs)]

/// Writes a line to standard error as `eprintln!` does, but where that
/// stream is closed or full (a pipe into `head`, `2>/dev/full`) the line is
/// lost instead of the command panicking: what a command does (the file it
/// writes, its exit code) matters more than what it says.
#[macro_export]
macro_rules! stderr_line {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// [`stderr_line!`] without the line's end (`eprint!`).
#[macro_export]
macro_rules! stderr_text {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

mod backend;
mod check;
pub mod color;
pub mod diagnostic;
pub mod expr;
pub mod folds;
pub mod geom;
pub mod intersect;
pub mod limits;
pub mod load;
pub mod look;
pub mod measure;
pub mod mesh;
pub mod plan;
pub mod preimage;
pub mod render;
pub mod search;
pub mod shader;
pub mod shapes;
pub mod solid;
pub mod syntax;
pub mod tuning;

use diagnostic::Diagnostics;

/// A solid that passed every check, with the warnings it produced.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The solid.
    pub solid: solid::Solid,
    /// What the check warned of.
    pub warnings: Diagnostics,
}

pub use check::NamedSolid;
pub use load::{load, LoadError, Loaded, PickError};

/// The solids of a file that passed every check (one, `M`, for a file
/// without `solid` blocks), with the warnings they produced.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The solids, in the order of the file.
    pub solids: Vec<NamedSolid>,
    /// What the check warned of.
    pub warnings: Diagnostics,
    /// Whether the file was written in `solid` blocks.
    blocks: bool,
}

/// Parses and checks a file of one solid or of several (a scene). Errors
/// (and any warnings found with them) come back as diagnostics; a file with
/// errors yields no solid.
pub fn check_scene(source: &str) -> Result<Scene, Diagnostics> {
    check_scene_in(source, None).0
}

/// [`check_scene`] of the file at `path`, whose text is `source`: its
/// imports are read relative to it. With the result come the sources its
/// diagnostics point into: the file's and those it imports
/// ([`Diagnostics::render_sources`]).
pub fn check_scene_at(
    source: &str,
    path: &std::path::Path,
) -> (Result<Scene, Diagnostics>, diagnostic::Sources) {
    check_scene_in(source, Some(path))
}

fn check_scene_in(
    source: &str,
    path: Option<&std::path::Path>,
) -> (Result<Scene, Diagnostics>, diagnostic::Sources) {
    let name = path.map_or("source".to_string(), |p| p.display().to_string());
    let mut sources = diagnostic::Sources::one(&name, source);
    let mut file = match syntax::parse(source) {
        Ok(file) => file,
        Err(d) => return (Err(Diagnostics(vec![d])), sources),
    };
    let mut imports = syntax::import::Imports::new(&mut sources, path);
    imports.resolve(&mut file, path.and_then(std::path::Path::parent));
    // What an import lacks, every use of it would report again.
    if imports.diagnostics.has_errors() {
        let diagnostics = imports.diagnostics;
        return (Err(diagnostics), sources);
    }
    (checked_scene(&file), sources)
}

fn checked_scene(file: &syntax::ast::File) -> Result<Scene, Diagnostics> {
    match check::check(file) {
        (Some(solids), warnings) => Ok(Scene {
            solids,
            warnings,
            blocks: file.statements.iter().any(syntax::ast::Statement::is_solid),
        }),
        (None, diagnostics) => Err(diagnostics),
    }
}

/// Parses and checks a file of one solid: [`check_scene`], and a file of
/// several solids is an error (E0037) at its second.
pub fn check_source(source: &str) -> Result<Checked, Diagnostics> {
    check_scene(source)?.into_only()
}

impl Scene {
    /// The names of its solids, in order.
    pub fn names(&self) -> Vec<&str> {
        self.solids.iter().map(|s| s.name.as_str()).collect()
    }

    /// Its distinct shapes: solids that are one solid placed by an affine
    /// map share one ([`shapes::distinct`]).
    pub fn shapes(&self) -> Vec<shapes::Shape> {
        let solids: Vec<&solid::Solid> = self.solids.iter().map(|s| &s.solid).collect();
        shapes::distinct(&solids)
    }

    /// Whether the file was written as a scene (`solid` blocks), not as
    /// one `M`.
    pub fn has_blocks(&self) -> bool {
        self.blocks
    }

    /// Its one solid; a scene of several is an error (E0037) at its
    /// second.
    pub fn into_only(self) -> Result<Checked, Diagnostics> {
        let Scene {
            mut solids,
            warnings,
            ..
        } = self;
        if solids.len() > 1 {
            let names: Vec<&str> = solids.iter().map(|s| s.name.as_str()).collect();
            let d = diagnostic::Diagnostic::new(
                diagnostic::Code::SceneNotSolid,
                format!("one solid was asked for; the file holds {}", solids.len()),
            )
            .with_primary(solids[1].span.clone(), "a second solid")
            .with_secondary(solids[0].span.clone(), "the first")
            .with_help(format!(
                "name one of {} (`tpps` commands: --solid NAME; the library: check_scene)",
                names.join(", ")
            ));
            return Err(Diagnostics(vec![d]));
        }
        let solid = solids.remove(0).solid;
        Ok(Checked { solid, warnings })
    }
}

pub use backend::{BackendError, BackendFailure, Stage, Target};

/// Why a compiled solid or scene could not be written as a standalone
/// (ShaderToy) shader.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The solid cannot take this form, and says why as the check would
    /// (E0024: its values leave f32 where the look puts the eye).
    #[error("{0}")]
    Refused(Diagnostics),
    /// A back end failed: a compiler bug.
    #[error(transparent)]
    Backend(#[from] BackendError),
}
pub use shader::{Method, Variant, VariantError};

/// A solid compiled to a validated ray-casting shader module.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The solid compiled.
    pub solid: solid::Solid,
    /// What the check warned of.
    pub warnings: Diagnostics,
    /// The ray–surface method of the module.
    pub method: Method,
    /// Whether the module can cut the solid by a section plane.
    pub section: bool,
    plan: plan::BoundaryPlan,
    shader: shader::ShaderModule,
}

/// Checks and compiles a solid with the default (exact) method.
pub fn compile(source: &str) -> Result<Compiled, Diagnostics> {
    compile_with(source, Method::Exact)
}

/// Checks and compiles a solid with the given ray–face method.
pub fn compile_with(source: &str, method: Method) -> Result<Compiled, Diagnostics> {
    compile_variant(
        source,
        Variant {
            method,
            section: false,
        },
    )
}

/// Checks and compiles a solid for a method, with or without sections.
pub fn compile_variant(source: &str, variant: Variant) -> Result<Compiled, Diagnostics> {
    compile_checked(check_source(source)?, variant)
}

/// Compiles a checked solid (one of a scene's, say) for a method, with or
/// without sections.
pub fn compile_checked(checked: Checked, variant: Variant) -> Result<Compiled, Diagnostics> {
    let Checked { solid, warnings } = checked;
    let plan = plan::BoundaryPlan::of(&solid);
    let shader = shader::build(&solid, &plan, variant, shader::Interface::Pipeline, 0)
        .map_err(|d| Diagnostics(vec![d]))?;
    Ok(Compiled {
        solid,
        warnings,
        method: variant.method,
        section: variant.section,
        plan,
        shader,
    })
}

impl Compiled {
    /// The solid's boundary plan, the one its module was built from.
    pub fn plan(&self) -> &plan::BoundaryPlan {
        &self.plan
    }

    /// The validated naga module (overrides baked into constants).
    pub fn naga_module(&self) -> &naga::Module {
        &self.shader.module
    }

    /// The validation info of [`Compiled::naga_module`].
    pub fn naga_info(&self) -> &naga::valid::ModuleInfo {
        &self.shader.info
    }

    /// Sizes of the generated functions.
    pub fn function_stats(&self) -> &[shader::FunctionStats] {
        &self.shader.functions
    }

    /// How the exact method intersects each face (the paper's method always
    /// runs Newton).
    pub fn face_kinds(&self) -> &[plan::FaceKind] {
        &self.shader.face_kinds
    }

    /// WGSL, both stages.
    pub fn wgsl(&self) -> Result<String, BackendError> {
        backend::wgsl(&self.shader)
    }

    /// SPIR-V words, both stages.
    pub fn spirv(&self) -> Result<Vec<u32>, BackendError> {
        backend::spirv(&self.shader)
    }

    /// GLSL 4.50 (or GLSL ES when `es`: 3.00, 3.10 where the shader reads the
    /// trees' storage buffer), one stage.
    pub fn glsl(&self, stage: Stage, es: bool) -> Result<String, BackendError> {
        backend::glsl(&self.shader, stage, es)
    }

    /// Metal Shading Language, both stages.
    pub fn msl(&self) -> Result<String, BackendError> {
        backend::msl(&self.shader)
    }

    /// One GLSL ES 3.00 file that pastes into ShaderToy as it is: naga's GLSL
    /// of the standalone module (camera from `iMouse`, `look` baked in)
    /// behind a `mainImage`.
    pub fn shadertoy(&self, look: &shader::StandaloneLook) -> Result<String, ExportError> {
        // ShaderToy has no way to set a section plane.
        let variant = Variant {
            method: self.method,
            section: false,
        };
        let module = shader::build(
            &self.solid,
            &self.plan,
            variant,
            shader::Interface::Standalone(*look),
            0,
        )
        .map_err(|d| ExportError::Refused(Diagnostics(vec![d])))?;
        Ok(backend::shadertoy(&module)?)
    }

    /// The module of the proxy pipeline's stages (`render::proxy`), for
    /// the exact method: the same solid, tables and tuning as
    /// [`Compiled::naga_module`], with the proxy pass's entry points, its
    /// fragments shading every frame in `shade` (the uniform's mode unread)
    /// and, where `surface` is given, its shells' and boxes' fragments
    /// solving that surface of the plan alone.
    pub fn proxy_module(
        &self,
        shade: look::ShadeMode,
        surface: Option<u32>,
    ) -> Result<naga::Module, Diagnostics> {
        let variant = Variant {
            method: self.method,
            section: self.section,
        };
        shader::build(
            &self.solid,
            &self.plan,
            variant,
            shader::Interface::Proxies(shade, surface),
            0,
        )
        .map(|built| built.module)
        .map_err(|d| Diagnostics(vec![d]))
    }

    /// HLSL, both stages.
    pub fn hlsl(&self) -> Result<String, BackendError> {
        backend::hlsl(&self.shader)
    }

    /// What the module's `tree` storage buffer (group 0, binding 2) holds:
    /// the enclosure trees of its searched surfaces; empty where it has no
    /// such buffer.
    pub fn tree(&self) -> &[shader::tree::TreeNode] {
        &self.shader.tree
    }
}

/// A scene compiled to one validated module: each distinct shape's
/// `fs_embed` (`fs_embed_a`, `fs_embed_b`, … where there are several;
/// `vs_main` shared) over what the shapes share once, and where each solid places
/// its shape. The
/// module grows with the shapes, not the solids: twelve steps of one part
/// are one shape, drawn twelve times with their placements as data (the
/// `Embedding` uniform's `placement` and `normals`, as `render::embed`
/// writes them).
#[derive(Clone, Debug)]
pub struct CompiledScene {
    /// The shapes, in the order of their first solid.
    pub shapes: Vec<SceneShape>,
    /// What the check warned of.
    pub warnings: Diagnostics,
    /// The ray–face method the shapes are traced with.
    pub method: Method,
    shader: shader::ShaderModule,
}

/// One shape of a compiled scene: the solids that place it.
#[derive(Clone, Debug)]
pub struct SceneShape {
    /// The solid the shape is (placed by the identity).
    pub template: solid::Solid,
    /// Its fragment entry point, `fs_embed` of one solid.
    pub entry_point: String,
    /// Each solid that places it, the template first.
    pub solids: Vec<PlacedSolid>,
}

/// A solid of a compiled scene: which, and where it puts its shape.
#[derive(Clone, Debug)]
pub struct PlacedSolid {
    /// Its index among the scene's solids.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// Its colour, where the scene gives one.
    pub color: Option<[f64; 3]>,
    /// The shape's coordinates to the solid's.
    pub placement: glam::DAffine3,
}

/// Compiles every solid of a scene into one module ([`CompiledScene`]):
/// each distinct shape ([`Scene::shapes`]) built once, for `variant`.
pub fn compile_scene(scene: &Scene, variant: Variant) -> Result<CompiledScene, Diagnostics> {
    CompiledScene::new(&scene.solids, scene.warnings.clone(), variant)
}

/// A scene module's comment after the uniforms: its entry points, then each
/// shape's solids with their placements (rows of the 3×4 matrix, in f32 as
/// the uniform takes them).
fn describe_scene(shapes: &[SceneShape], entries: &[String]) -> String {
    let solids: usize = shapes.iter().map(|s| s.solids.len()).sum();
    let mut out = format!(
        "// {solids} solids, {} shapes. Entry points: vs_main (vertex: 3 vertices, no buffers,\n\
         // the full-screen triangle) and a fragment one a shape: fs_embed of one solid, tracing\n\
         // the shape where `embedding.placement` puts it (`embedding.normals` its inverse\n\
         // transpose; the section in the shape's coordinates). A solid is one draw of its shape:\n",
        shapes.len()
    );
    for (shape, entry) in shapes.iter().zip(entries) {
        out += &format!("// {entry}:\n");
        for PlacedSolid {
            name,
            color,
            placement,
            ..
        } in &shape.solids
        {
            let m = glam::DMat4::from(*placement).as_mat4();
            let rows: Vec<String> = (0..3)
                .map(|r| {
                    let row = m.row(r);
                    format!("{} {} {} {}", row.x, row.y, row.z, row.w)
                })
                .collect();
            let color = color.map_or(String::new(), |[r, g, b]| {
                format!(", color ({r}, {g}, {b})")
            });
            out += &format!("//   {name}: placement [{}]{color}\n", rows.join("; "));
        }
    }
    out
}

impl CompiledScene {
    /// Compiles `solids` (a scene's, each with its name and colour) into
    /// one module for `variant`, each distinct shape once.
    pub fn new(
        solids: &[NamedSolid],
        warnings: Diagnostics,
        variant: Variant,
    ) -> Result<CompiledScene, Diagnostics> {
        if solids.is_empty() {
            let d =
                diagnostic::Diagnostic::new(diagnostic::Code::MissingSolid, "a scene of no solids")
                    .with_help("a scene compiles from one solid or more");
            return Err(Diagnostics(vec![d]));
        }
        let all: Vec<&solid::Solid> = solids.iter().map(|s| &s.solid).collect();
        let mut shapes: Vec<SceneShape> = shapes::distinct(&all)
            .into_iter()
            .map(|shape| SceneShape {
                template: solids[shape.template].solid.clone(),
                entry_point: String::new(),
                solids: shape
                    .instances
                    .iter()
                    .map(|i| PlacedSolid {
                        index: i.solid,
                        name: solids[i.solid].name.clone(),
                        color: solids[i.solid].color,
                        placement: i.placement,
                    })
                    .collect(),
            })
            .collect();
        // A copy is its shape's values through its placement, which the
        // uniform takes in f32.
        for shape in &shapes {
            for placed in &shape.solids {
                let m = glam::DMat4::from(placed.placement);
                if let Some(x) = m
                    .to_cols_array()
                    .into_iter()
                    .find(|x| x.abs() > f32::MAX as f64)
                {
                    let d = diagnostic::Diagnostic::new(
                        diagnostic::Code::F32Range,
                        "the solid's values leave the range of 32-bit floats",
                    )
                    .with_primary(
                        solids[placed.index].span.clone(),
                        format!("this solid places its shape with a factor of {x:e}"),
                    )
                    .with_help("scale the scene's units down");
                    return Err(Diagnostics(vec![d]));
                }
            }
        }
        let templates: Vec<&solid::Solid> = shapes.iter().map(|s| &s.template).collect();
        let (shader, entries) = shader::build_scene(&templates, variant, |entries| {
            describe_scene(&shapes, entries)
        })
        .map_err(|d| Diagnostics(vec![d]))?;
        for (shape, entry) in shapes.iter_mut().zip(entries) {
            shape.entry_point = entry;
        }
        Ok(CompiledScene {
            shapes,
            warnings,
            method: variant.method,
            shader,
        })
    }

    /// The validated naga module.
    pub fn naga_module(&self) -> &naga::Module {
        &self.shader.module
    }

    /// The validation info of [`CompiledScene::naga_module`].
    pub fn naga_info(&self) -> &naga::valid::ModuleInfo {
        &self.shader.info
    }

    /// What the module's `tree` storage buffer holds (as
    /// [`Compiled::tree`]): every shape's trees, one after another.
    pub fn tree(&self) -> &[shader::tree::TreeNode] {
        &self.shader.tree
    }

    /// WGSL, every entry point.
    pub fn wgsl(&self) -> Result<String, BackendError> {
        backend::wgsl(&self.shader)
    }

    /// SPIR-V words, every entry point.
    pub fn spirv(&self) -> Result<Vec<u32>, BackendError> {
        backend::spirv(&self.shader)
    }

    /// Metal Shading Language, every entry point.
    pub fn msl(&self) -> Result<String, BackendError> {
        backend::msl(&self.shader)
    }

    /// HLSL, every entry point.
    pub fn hlsl(&self) -> Result<String, BackendError> {
        backend::hlsl(&self.shader)
    }

    /// One GLSL ES 3.00 file that pastes into ShaderToy as it is, as
    /// [`Compiled::shadertoy`] for a solid: each shape once, every solid a
    /// row of a table (its shape, the world to the shape's coordinates, its
    /// colour, else `look`'s), each pixel's ray traced through every solid
    /// and the nearest kept.
    pub fn shadertoy(&self, look: &shader::StandaloneLook) -> Result<String, ExportError> {
        let templates: Vec<&solid::Solid> = self.shapes.iter().map(|s| &s.template).collect();
        let mut placed: Vec<(&PlacedSolid, usize)> = self
            .shapes
            .iter()
            .enumerate()
            .flat_map(|(k, shape)| shape.solids.iter().map(move |p| (p, k)))
            .collect();
        // In the scene's order.
        placed.sort_by_key(|(p, _)| p.index);
        let solids: Vec<shader::Placement> = placed
            .iter()
            .map(|(p, k)| shader::Placement {
                shape: *k,
                to_world: p.placement,
                color: p.color.unwrap_or(look.color),
            })
            .collect();
        let mut describe = format!(
            "// {} solids, {} shapes: PLACED holds each solid's shape, the map from the world to\n\
             // the shape's coordinates (columns) and its colour, in the scene's order:\n",
            solids.len(),
            templates.len()
        );
        for (row, (p, k)) in placed.iter().enumerate() {
            describe += &format!("//   PLACED[{row}]: {}, shape {k}\n", p.name);
        }
        let module =
            shader::build_scene_standalone(&templates, &solids, *look, self.method, describe)
                .map_err(|d| ExportError::Refused(Diagnostics(vec![d])))?;
        Ok(backend::shadertoy(&module)?)
    }
}

/// The solids of `examples/`, each with its path (for the unit tests that
/// run over every example).
#[cfg(test)]
pub(crate) fn example_solids() -> Vec<(std::path::PathBuf, solid::Solid)> {
    let examples = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/examples"));
    let mut solids: Vec<_> = examples
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "tpps"))
        .map(|path| {
            let source = std::fs::read_to_string(&path).unwrap();
            (path, check_source(&source).unwrap().solid)
        })
        .collect();
    solids.sort_by(|a, b| a.0.cmp(&b.0));
    solids
}

/// Solids the outside trial found drawn wrong by sampled Newton, each with
/// what makes it hard (for the certified search's unit tests, beside the
/// examples).
#[cfg(test)]
pub(crate) fn hard_solids() -> Vec<(&'static str, solid::Solid)> {
    [
        ("steep at an end", "M = (u, v, sqrt(w + 0.02))"),
        ("infinite derivative at an end", "M = (u^0.5, v, w)"),
        (
            "undefined beyond part of the range",
            "M = (u, v, w + sqrt(u - 0.5))",
        ),
        ("a pole inside the range", "M = (u, v, 0.1*tan(3*w))"),
        (
            "a wave between samples",
            "param v in [0, 2*pi]\nparam w in [0, 2*pi]\nR = 2 + 0.3*sin(8*v)\nr = 0.5*u\n\
             M = ((R + r*cos(w))*cos(v), (R + r*cos(w))*sin(v), r*sin(w))",
        ),
        (
            "far from the origin",
            "param w in [0, 2*pi]\nM = (1000 + u, 1000 + (1 + v)*cos(w), 1000 + (1 + v)*sin(w))",
        ),
    ]
    .into_iter()
    .map(|(what, source)| match check_source(source) {
        Ok(checked) => (what, checked.solid),
        Err(e) => panic!("{what}: {source} does not check: {e:?}"),
    })
    .collect()
}
