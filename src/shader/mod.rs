//! Checked solid → a validated naga IR module of the whole ray caster.
//!
//! The fixed parts are hand-written WGSL, `shaders/raycast.wgsl`, parsed by
//! naga's WGSL front end. It holds both methods; the chosen method's stub
//! functions get bodies built as IR from the expression graph, the `trace`
//! dispatcher's call is pointed at that method, the parameter ranges, the
//! bounding sphere and the method's tuning (declared as overrides) are baked
//! into constants by naga's pipeline-constant pass, and naga's compaction
//! drops everything the entry points no longer reach.

mod lower;

pub use lower::{FunctionStats, MAX_INLINE_DEPTH};

use crate::diagnostic::{Code, Diagnostic};
use crate::expr::NodeId;
use crate::solid::{FaceId, FaceKind, Solid, BLOCK_CELLS};
use naga::valid::{Capabilities, ModuleInfo, ValidationFlags, Validator};

pub(crate) const SKELETON: &str = include_str!("../../shaders/raycast.wgsl");

/// The exact method's tuning. The compiler bakes these into the shader and
/// the CPU renderer reads them, so both run one algorithm.
pub mod exact_method {
    pub const MAX_STEPS: u32 = 12;
    /// Newton gives up on a cell after this many steps in a row that want
    /// to leave it: its root, if any, is a neighbour's. (Two lost roots on
    /// the torus sector's 45° cells; three lose none.)
    pub const PATIENCE: u32 = 3;
    /// Newton stays in its cell widened by this fraction on each side.
    pub const CELL_MARGIN: f64 = 0.1;
    /// A ray meets a face edge-on when |n̂ · d| is below this, sin 22.5°:
    /// the normal turns by up to 45° across a cell, so a ray this close to
    /// edge-on at a cell's centre may touch the cell. Such a cell, or one
    /// whose root is met edge-on, is searched again in its four quarters:
    /// the ray may cross it twice, and Newton from a centre turned away from
    /// the ray finds one of the roots, or none (wrong faces on the
    /// silhouettes of the cylinders and the twisted prism without it).
    pub const GRAZING: f64 = 0.382_683_432_365_089_8;
    /// A cell inside the solid (sections) holds points within this times
    /// (|∂M/∂u| Δu + |∂M/∂v| Δv + |∂M/∂w| Δw) of its centre: 0.5 for an
    /// affine cell, more for curvature; farther points skip the cell. Face
    /// cells are culled by their sampled reach (`Face::cell_reach`).
    pub const CELL_REACH: f64 = 0.75;
    /// How far past its range (a fraction of the width) a hit's free
    /// parameter may lie, so shared edges leave no cracks.
    pub const EDGE_TOLERANCE: f64 = 1e-4;
    /// Converged when the residual is below this times the bounding radius.
    pub const CONVERGENCE: f64 = 1e-5;
    /// A face Jacobian whose determinant is below this is singular.
    pub const SINGULAR: f64 = 1e-20;
}

/// Expression nodes a solid may have once its six faces and their
/// derivatives are built (a bound on the shader's size and compile time).
pub const MAX_COMPILED_NODES: usize = 8 * crate::check::MAX_GRAPH_NODES;

/// The ray–face algorithm a shader uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// Newton with the exact Jacobian from many starts, exact normals.
    #[default]
    Exact,
    /// The paper's: central differences, one start at 0, normals from three
    /// extra rays. Kept as the baseline.
    Paper,
}

/// What a module is built for: its ray–face method, and whether it can cut
/// the solid by the section plane of the camera uniform (the exact method
/// only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Variant {
    pub method: Method,
    pub section: bool,
}

impl Variant {
    /// The skeleton function that traces a ray.
    fn trace_function(self) -> Result<&'static str, Diagnostic> {
        match (self.method, self.section) {
            (Method::Exact, false) => Ok("trace_exact"),
            (Method::Exact, true) => Ok("trace_section"),
            (Method::Paper, false) => Ok("trace_paper"),
            (Method::Paper, true) => Err(internal(
                "sections need the exact method; the paper's has none".to_string(),
            )),
        }
    }
}

impl Method {
    /// The stub filled in for face `k`.
    fn stub_name(self, face: usize) -> String {
        match self {
            Method::Exact => format!("face_{face}"),
            Method::Paper => format!("face_point_{face}"),
        }
    }
}

/// Which entry points a module keeps, and so what it reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interface {
    /// `vs_main` and `fs_main`, reading the camera and style from the
    /// uniform the renderers write.
    Pipeline,
    /// `fs_shadertoy` alone: the camera from the mouse, the look baked in
    /// (the source of `--target shadertoy`).
    Standalone(StandaloneLook),
}

/// What a standalone shader bakes in: the orbit it starts from (the paper's
/// angles, radians) and the look.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandaloneLook {
    pub theta: f64,
    pub phi: f64,
    /// From the centre of the bounding sphere.
    pub distance: f64,
    pub focal: f64,
    pub ambient: f64,
    pub color: [f64; 3],
    pub background: [f64; 3],
    /// Samples per pixel side.
    pub samples: u32,
}

impl Interface {
    fn entry_points(&self) -> &'static [&'static str] {
        match self {
            Interface::Pipeline => &["vs_main", "fs_main"],
            Interface::Standalone(_) => &["fs_shadertoy"],
        }
    }
}

/// A validated module with overrides baked in, and the sizes of what was
/// generated.
#[derive(Clone, Debug)]
pub struct ShaderModule {
    pub module: naga::Module,
    pub info: ModuleInfo,
    pub functions: Vec<FunctionStats>,
    /// How the exact method intersects each face, in the paper's order.
    pub face_kinds: [FaceKind; 6],
}

/// Builds and validates the ray-casting module for `solid`. A failure here is
/// a compiler bug, reported as an internal error.
pub fn build(
    solid: &Solid,
    variant: Variant,
    interface: Interface,
) -> Result<ShaderModule, Diagnostic> {
    let method = variant.method;
    let mut solid = solid.clone();
    let mut module = naga::front::wgsl::parse_str(SKELETON)
        .map_err(|e| internal(format!("the shader skeleton does not parse: {e}")))?;
    select_trace(&mut module, variant.trace_function()?)?;
    // Before baking: the pass drops overrides nothing reachable uses, and
    // the constants it makes of the others stay (named constants do).
    let keep = interface.entry_points();
    module
        .entry_points
        .retain(|e| keep.contains(&e.name.as_str()));
    let mut functions = Vec::new();
    let mut constants = baked_constants(&solid);
    if let Interface::Standalone(look) = interface {
        bake_look(&mut constants, &look);
    }
    let face_kinds = solid.face_kinds();
    for (k, &id) in FaceId::ALL.iter().enumerate() {
        let face = solid.face(id);
        let sphere = face.bounds(&solid.graph, &solid.ranges);
        let cells = face.cells(&solid.graph, &solid.ranges);
        let plane = match face_kinds[k] {
            FaceKind::Flat => face.plane(&solid.graph, &solid.ranges),
            _ => None,
        }
        .unwrap_or(([0.0; 3], 0.0));
        for (suffix, value) in [
            ("NA", cells[0] as f64),
            ("NB", cells[1] as f64),
            ("KIND", face_kinds[k] as u32 as f64),
            ("X", sphere.center[0]),
            ("Y", sphere.center[1]),
            ("Z", sphere.center[2]),
            ("R", sphere.radius),
            ("REACH", face.reach(&solid.graph, &solid.ranges, cells, 1)),
            (
                "BLOCK_REACH",
                face.reach(&solid.graph, &solid.ranges, cells, BLOCK_CELLS),
            ),
            // A cell's quarters are the cells of a grid twice as fine.
            (
                "QUARTER_REACH",
                face.reach(&solid.graph, &solid.ranges, cells.map(|c| 2 * c), 1),
            ),
            ("PX", plane.0[0]),
            ("PY", plane.0[1]),
            ("PZ", plane.0[2]),
            ("PD", plane.1),
        ] {
            constants.insert(format!("FACE_{k}_{suffix}"), value);
        }
        let outputs: Vec<NodeId> = match method {
            Method::Exact => face.outputs().to_vec(),
            Method::Paper => face.point.to_vec(),
        };
        let stub = find_function(&module, &method.stub_name(k))?;
        functions.push(lower::lower(
            &solid.graph,
            &outputs,
            &id.free(),
            &mut module.functions[stub],
            &module.types,
        ));
    }
    if variant.section {
        let jacobian = solid.jacobian();
        let mut outputs = solid.point.to_vec();
        outputs.extend(jacobian.iter().flatten());
        let stub = find_function(&module, "solid_eval")?;
        functions.push(lower::lower(
            &solid.graph,
            &outputs,
            &crate::expr::Param::ALL,
            &mut module.functions[stub],
            &module.types,
        ));
        for (name, n) in ["SECTION_NU", "SECTION_NV", "SECTION_NW"]
            .into_iter()
            .zip(solid.interior_cells())
        {
            constants.insert(name.to_string(), n as f64);
        }
    }
    if solid.graph.len() > MAX_COMPILED_NODES {
        return Err(Diagnostic::new(
            Code::GraphTooLarge,
            format!(
                "with its faces and derivatives the solid has {} expression nodes, more than {MAX_COMPILED_NODES}",
                solid.graph.len()
            ),
        )
        .with_primary(0..0, "in this solid")
        .with_help("simplify the solid; shared parts count once, so name repeated pieces"));
    }
    // The check samples M where the bounds are sampled; a cell's reach is
    // sampled between those points, and a pole there can still leave f32.
    let mut beyond_f32: Vec<_> = constants
        .iter()
        .filter(|(_, v)| !v.is_finite() || v.abs() > f32::MAX as f64)
        .collect();
    beyond_f32.sort_by(|a, b| a.0.cmp(b.0));
    if let Some((name, value)) = beyond_f32.first() {
        return Err(Diagnostic::new(
            Code::F32Range,
            "the solid's values leave the range of 32-bit floats",
        )
        .with_primary(0..0, format!("in this solid, its {name} is {value:e}"))
        .with_help("scale the solid's units down, or keep its values away from poles"));
    }
    let info = validate(&module)?;
    let (baked, _) =
        naga::back::pipeline_constants::process_overrides(&module, &info, None, &constants)
            .map_err(|e| internal(format!("baking the constants failed: {e}")))?;
    // The pass leaves the override declarations behind, unused, and the
    // other method's and interface's functions are unreachable: drop them.
    // Validated again: the module written out is the baked one.
    let mut module = baked.into_owned();
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    let info = validate(&module)?;
    Ok(ShaderModule {
        module,
        info,
        functions,
        face_kinds,
    })
}

fn find_function(
    module: &naga::Module,
    name: &str,
) -> Result<naga::Handle<naga::Function>, Diagnostic> {
    module
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some(name))
        .map(|(h, _)| h)
        .ok_or_else(|| internal(format!("the skeleton has no function `{name}`")))
}

/// Points the skeleton's `trace` dispatcher at the variant's trace function.
fn select_trace(module: &mut naga::Module, trace_function: &str) -> Result<(), Diagnostic> {
    let target = find_function(module, trace_function)?;
    let trace = find_function(module, "trace")?;
    let trace = &mut module.functions[trace];
    let mut retargeted = false;
    for statement in trace.body.iter_mut() {
        if let naga::Statement::Call { function, .. } = statement {
            *function = target;
            retargeted = true;
        }
    }
    for (_, expression) in trace.expressions.iter_mut() {
        if let naga::Expression::CallResult(function) = expression {
            *function = target;
        }
    }
    if retargeted {
        Ok(())
    } else {
        Err(internal(
            "the skeleton's `trace` calls no method".to_string(),
        ))
    }
}

fn validate(module: &naga::Module) -> Result<ModuleInfo, Diagnostic> {
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(module)
        .map_err(|e| {
            internal(format!(
                "the generated shader fails validation: {}",
                e.as_inner()
            ))
        })
}

/// Values of the skeleton's solid-wide overrides (the per-face ones are
/// added as the faces are built).
fn baked_constants(solid: &Solid) -> naga::back::PipelineConstants {
    use exact_method::*;
    let bounds = solid.bounds();
    let mut constants = naga::back::PipelineConstants::default();
    for (name, value) in [
        ("CELL_MARGIN", CELL_MARGIN),
        ("BLOCK_CELLS", BLOCK_CELLS as f64),
        ("CELL_REACH", CELL_REACH),
        ("MAX_STEPS", MAX_STEPS as f64),
        ("PATIENCE", PATIENCE as f64),
        ("GRAZING", GRAZING),
        ("EDGE_TOLERANCE", EDGE_TOLERANCE),
        ("CONVERGENCE", CONVERGENCE),
        ("SINGULAR", SINGULAR),
        ("U_LO", solid.ranges[0].lo),
        ("U_HI", solid.ranges[0].hi),
        ("V_LO", solid.ranges[1].lo),
        ("V_HI", solid.ranges[1].hi),
        ("W_LO", solid.ranges[2].lo),
        ("W_HI", solid.ranges[2].hi),
        ("CENTER_X", bounds.center[0]),
        ("CENTER_Y", bounds.center[1]),
        ("CENTER_Z", bounds.center[2]),
        ("RADIUS", bounds.radius),
    ] {
        constants.insert(name.to_string(), value);
    }
    constants
}

/// The standalone shader's camera start and look.
fn bake_look(constants: &mut naga::back::PipelineConstants, look: &StandaloneLook) {
    let [r, g, b] = look.color;
    let [br, bg, bb] = look.background;
    for (name, value) in [
        ("ST_THETA", look.theta),
        ("ST_PHI", look.phi),
        ("ST_DISTANCE", look.distance),
        ("ST_FOCAL", look.focal),
        ("ST_AMBIENT", look.ambient),
        ("ST_COLOR_R", r),
        ("ST_COLOR_G", g),
        ("ST_COLOR_B", b),
        ("ST_BACKGROUND_R", br),
        ("ST_BACKGROUND_G", bg),
        ("ST_BACKGROUND_B", bb),
        ("ST_SAMPLES", look.samples.max(1) as f64),
    ] {
        constants.insert(name.to_string(), value);
    }
}

fn internal(message: String) -> Diagnostic {
    Diagnostic::new(
        Code::InternalError,
        format!("internal compiler error: {message}"),
    )
    .with_primary(0..0, "while compiling this solid")
    .with_help("this is a bug in tpps: please report it together with this file")
}
