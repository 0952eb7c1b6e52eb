//! Checked solid → a validated naga IR module of the whole ray caster.
//!
//! The fixed parts are hand-written WGSL, the skeleton in `shaders/` (eight
//! files joined in the order of `SKELETON`), parsed by naga's WGSL front
//! end. It holds both methods. The compiler makes one function per surface
//! of the boundary plan from the chosen method's template, with a body built
//! as IR from the expression graph, and the dispatchers' cases and calls per
//! surface (`edit`); writes the plan's surface table and the constants whose
//! source is Rust (`generated`); points the `trace` dispatcher at the
//! method; bakes the solid's ranges, bounds and the method's tuning (the
//! skeleton's overrides, none with a default) into constants with naga's
//! pipeline-constant pass; and drops with naga's compaction everything the
//! entry points no longer reach.

mod edit;
use edit::Value;
mod generated;
pub(crate) mod link;
mod lower;
pub mod tree;

pub use lower::{FunctionStats, MAX_INLINE_DEPTH};

use crate::diagnostic::{Code, Diagnostic};
use crate::expr::NodeId;
use crate::geom::DVec3;
use crate::look::{self, ShadeMode};
use crate::plan::{BoundaryPlan, FaceKind};
use crate::solid::Solid;
use naga::valid::{Capabilities, ModuleInfo, ValidationFlags, Validator};

/// The skeleton: its files joined in this order, each using what the
/// earlier ones declare. A scene's standalone shader adds [`SCENE_PART`].
pub(crate) const SKELETON: &str = concat!(
    include_str!("../../shaders/common.wgsl"),
    include_str!("../../shaders/exact.wgsl"),
    include_str!("../../shaders/section.wgsl"),
    include_str!("../../shaders/paper.wgsl"),
    include_str!("../../shaders/entry.wgsl"),
    include_str!("../../shaders/proxy.wgsl"),
    include_str!("../../shaders/embed.wgsl"),
    include_str!("../../shaders/standalone.wgsl"),
);

/// What a scene's standalone shader adds to the skeleton (left out of every
/// other module, which would carry its table unused: compaction keeps
/// named constants).
const SCENE_PART: &str = include_str!("../../shaders/scene.wgsl");

/// Expression nodes a solid may have once its six faces and their
/// derivatives are built (a bound on the shader's size and compile time).
pub const MAX_COMPILED_NODES: usize = 8 * crate::limits::MAX_GRAPH_NODES;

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
    /// The ray–face method.
    pub method: Method,
    /// Whether the module can cut the solid by the section plane.
    pub section: bool,
}

/// A variant that cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum VariantError {
    /// A section was asked of the paper's method.
    #[error("a section needs the exact method; the paper's cannot cut")]
    SectionNeedsExact,
}

impl Variant {
    /// `method`, with sections where `section`: the paper's method has
    /// none.
    pub fn new(method: Method, section: bool) -> Result<Variant, VariantError> {
        match (method, section) {
            (Method::Paper, true) => Err(VariantError::SectionNeedsExact),
            _ => Ok(Variant { method, section }),
        }
    }

    /// The skeleton function that traces a ray.
    fn trace_function(self) -> Result<&'static str, Diagnostic> {
        Variant::new(self.method, self.section).map_err(|e| internal(e.to_string()))?;
        Ok(match (self.method, self.section) {
            (Method::Exact, false) => "trace_exact",
            (Method::Exact, true) => "trace_section",
            (Method::Paper, _) => "trace_paper",
        })
    }
}

impl Method {
    /// The skeleton function the method's surface functions are made from.
    fn template(self) -> &'static str {
        match self {
            Method::Exact => "face_eval",
            Method::Paper => "face_point",
        }
    }

    /// The function made for surface `k`.
    fn surface_function(self, k: usize) -> String {
        match self {
            Method::Exact => format!("face_{k}"),
            Method::Paper => format!("face_point_{k}"),
        }
    }

    /// The skeleton function that dispatches to the surface functions.
    fn dispatcher(self) -> &'static str {
        match self {
            Method::Exact => "eval_face",
            Method::Paper => "eval_face_point",
        }
    }
}

/// Which entry points a module keeps, and so what it reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Interface {
    /// `vs_main`, `fs_main` and `fs_embed`, reading the camera and style
    /// from the uniform the renderers write (and `fs_embed` the caller's
    /// matrices from the embedding uniform).
    Pipeline,
    /// `fs_shadertoy` alone: the camera from the mouse, the look baked in
    /// (the source of `--target shadertoy`).
    Standalone(StandaloneLook),
    /// `fs_shadertoy_scene` alone: one shape of a scene's standalone
    /// shader ([`build_scene_standalone`]).
    StandaloneScene(StandaloneLook),
    /// The proxy pipeline's stages (`render::proxy`): `vs_polygon` with
    /// `fs_polygon`, `vs_shell` with `fs_shell`, `vs_proxy` with `fs_box`,
    /// and `vs_tile` (the marked tiles, also under the search's `fs_main`)
    /// with `fs_mark`, reading the camera uniform and the proxy pass's
    /// marks and marked tiles; every frame shaded in this mode (`SHADE_FIXED`),
    /// and where a surface is given, the shells' and boxes' fragments
    /// solving that surface alone (a software rasteriser runs every
    /// surface's branch otherwise).
    Proxies(ShadeMode, Option<u32>),
}

/// What a standalone shader bakes in: the orbit it starts from (angles in
/// radians, as `render::camera::OrbitAxes` measures them) and the look.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandaloneLook {
    /// The eye's angle around the vertical from `front`, in radians.
    pub theta: f64,
    /// The eye's angle from the vertical, in radians.
    pub phi: f64,
    /// The point the orbit turns about and the eye looks at.
    pub target: DVec3,
    /// The vertical, unit.
    pub up: DVec3,
    /// The horizontal, unit, where the eye is at theta = 0.
    pub front: DVec3,
    /// From the target to the eye.
    pub distance: f64,
    /// The focal length, in image heights.
    pub focal: f64,
    /// The ambient light: the brightness of a face turned away from the
    /// light, in [0, 1].
    pub ambient: f64,
    /// The solid's colour, rgb in [0, 1].
    pub color: [f64; 3],
    /// The background's colour, rgb in [0, 1].
    pub background: [f64; 3],
    /// Samples per pixel side.
    pub samples: u32,
}

impl Interface {
    fn entry_points(&self) -> &'static [&'static str] {
        match self {
            Interface::Pipeline => &["vs_main", "fs_main", "fs_embed"],
            Interface::Standalone(_) => &["fs_shadertoy"],
            Interface::StandaloneScene(_) => &["fs_shadertoy_scene"],
            Interface::Proxies(..) => &[
                "vs_proxy",
                "vs_polygon",
                "vs_shell",
                "fs_polygon",
                "fs_shell",
                "fs_box",
                "vs_tile",
                "fs_mark",
            ],
        }
    }
}

/// A validated module with overrides baked in, and the sizes of what was
/// generated.
#[derive(Clone, Debug)]
pub(crate) struct ShaderModule {
    pub module: naga::Module,
    pub info: ModuleInfo,
    pub functions: Vec<FunctionStats>,
    /// How the exact method intersects each surface of the plan.
    pub face_kinds: Vec<FaceKind>,
    /// In a scene's module, what its files say of it after the uniforms:
    /// its entry points, shapes and solids (comment lines).
    pub scene: Option<String>,
    /// What its `tree` storage buffer holds (empty where the module has
    /// none: no surface is searched, or the trees are baked in).
    pub tree: Vec<tree::TreeNode>,
}

/// The module of a scene's shapes, each built for `variant` and drawn
/// through its `fs_embed` (`fs_main`, which knows no placement, left
/// out), linked, trimmed of what no entry point reaches, and validated;
/// `describe` is what its files say of it. With it come the names of the
/// shapes' `fs_embed` in it (suffixed `_a`, `_b`, … where there are
/// several: [`shape_suffix`]).
pub(crate) fn build_scene(
    solids: &[&Solid],
    variant: Variant,
    describe: impl Fn(&[String]) -> String,
) -> Result<(ShaderModule, Vec<String>), Diagnostic> {
    // The shapes' trees, one after another in one buffer.
    let mut built: Vec<ShaderModule> = Vec::with_capacity(solids.len());
    let mut base = 0;
    for solid in solids {
        let shape = build(
            solid,
            &BoundaryPlan::of(solid),
            variant,
            Interface::Pipeline,
            base,
        )?;
        base += shape.tree.len() as u32;
        built.push(shape);
    }
    for shape in &mut built {
        shape.module.entry_points.retain(|e| e.name != "fs_main");
    }
    let linked = link_shapes(&built)?;
    let embed = built[0]
        .module
        .entry_points
        .iter()
        .position(|e| e.name == "fs_embed")
        .ok_or_else(|| internal("the skeleton has no fs_embed".to_string()))?;
    let entries: Vec<String> = linked
        .entry_points
        .iter()
        .map(|names| names[embed].clone())
        .collect();
    let mut shader = finish_scene(linked.module, describe(&entries))?;
    shader.tree = built.into_iter().flat_map(|shape| shape.tree).collect();
    Ok((shader, entries))
}

/// A solid of a scene's standalone shader: the index of the shape it
/// places, where (the shape's coordinates to the world's), and its colour.
pub(crate) struct Placement {
    pub shape: usize,
    pub to_world: glam::DAffine3,
    pub color: [f64; 3],
}

/// The standalone (ShaderToy) module of a scene: `shapes` built for
/// `method` and linked, `solids` in the table `PLACED`, and one entry
/// point, `fs_shadertoy_scene`, that traces every solid in its shape's
/// coordinates and shades the nearest; `describe` is what its file says
/// of it.
pub(crate) fn build_scene_standalone(
    shapes: &[&Solid],
    solids: &[Placement],
    look: StandaloneLook,
    method: Method,
    describe: String,
) -> Result<ShaderModule, Diagnostic> {
    let variant = Variant {
        method,
        section: false,
    };
    let built: Vec<ShaderModule> = shapes
        .iter()
        .map(|solid| {
            let plan = BoundaryPlan::of(solid);
            build(solid, &plan, variant, Interface::StandaloneScene(look), 0)
        })
        .collect::<Result<_, _>>()?;
    let linked = link_shapes(&built)?;
    let linked_function = |k: usize, name: &str| {
        find_function(&built[k].module, name).map(|f| linked.functions[k][f.index()])
    };
    // The last shape's entry point and dispatcher follow every shape's
    // `trace` in the arena, as a caller must follow its callees.
    let last = built.len() - 1;
    let traces: Vec<_> = (0..built.len())
        .map(|k| linked_function(k, "trace"))
        .collect::<Result<_, _>>()?;
    let dispatcher = linked_function(last, "trace_shape")?;
    let entry = linked.entry_points[last][0].clone();
    let mut module = linked.module;
    module.entry_points.retain(|e| e.name == entry);
    module.entry_points[0].name = "fs_shadertoy_scene".to_string();
    let cases: Vec<_> = (0..).zip(traces).collect();
    edit::dispatch(&mut module, dispatcher, &cases).map_err(internal)?;
    // The shapes' tables were alike, so the linker kept one (`set_constant`
    // refuses a name held twice).
    let table: Vec<Value> = solids
        .iter()
        .map(|s| {
            let to_shape = s.to_world.inverse();
            let columns = [
                to_shape.matrix3.x_axis,
                to_shape.matrix3.y_axis,
                to_shape.matrix3.z_axis,
                to_shape.translation,
            ];
            Value::Struct(vec![
                ("shape", Value::Number(s.shape as f64)),
                (
                    "to_shape",
                    Value::Columns(columns.iter().map(|c| c.to_array().to_vec()).collect()),
                ),
                ("color", Value::Vector(s.color.to_vec())),
            ])
        })
        .collect();
    edit::set_constant(&mut module, "PLACED", &Value::Array(table)).map_err(internal)?;
    edit::set_constant(
        &mut module,
        "PLACED_COUNT",
        &Value::Number(solids.len() as f64),
    )
    .map_err(internal)?;
    finish_scene(module, describe)
}

/// The shapes' modules linked, each one's differing entry points named with
/// its [`shape_suffix`].
fn link_shapes(built: &[ShaderModule]) -> Result<link::Linked, Diagnostic> {
    let modules: Vec<&naga::Module> = built.iter().map(|b| &b.module).collect();
    let suffixes: Vec<String> = (0..built.len()).map(shape_suffix).collect();
    link::link(&modules, &suffixes)
        .map_err(|e| internal(format!("the shapes' modules do not link: {}", e.0)))
}

/// A scene's linked module trimmed of what no entry point reaches, and
/// validated.
fn finish_scene(mut module: naga::Module, describe: String) -> Result<ShaderModule, Diagnostic> {
    // Compaction wants a valid module.
    validate(&module)?;
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    let info = validate(&module)?;
    Ok(ShaderModule {
        module,
        info,
        functions: Vec::new(),
        face_kinds: Vec::new(),
        scene: Some(describe),
        tree: Vec::new(),
    })
}

/// The suffix of shape k's entry point in a scene's module: `_a` to `_z`,
/// then `_ba`, … (letters, as back ends append `_` to a name ending in a
/// digit).
pub(crate) fn shape_suffix(k: usize) -> String {
    let mut letters = Vec::new();
    let mut n = k;
    loop {
        letters.push(b'a' + (n % 26) as u8);
        n /= 26;
        if n == 0 {
            break;
        }
    }
    letters.reverse();
    format!("_{}", String::from_utf8(letters).expect("ASCII letters"))
}

/// Builds and validates the ray-casting module for `solid`. A failure here is
/// a compiler bug, reported as an internal error.
pub(crate) fn build(
    solid: &Solid,
    plan: &BoundaryPlan,
    variant: Variant,
    interface: Interface,
    tree_base: u32,
) -> Result<ShaderModule, Diagnostic> {
    let method = variant.method;
    let graph = solid.graph();
    let source = match interface {
        Interface::StandaloneScene(_) => std::borrow::Cow::Owned(format!("{SKELETON}{SCENE_PART}")),
        _ => std::borrow::Cow::Borrowed(SKELETON),
    };
    let mut module = naga::front::wgsl::parse_str(&source)
        .map_err(|e| internal(format!("the shader skeleton does not parse: {e}")))?;
    select_trace(&mut module, variant.trace_function()?)?;
    // Before baking: the pass drops overrides nothing reachable uses, and
    // the constants it makes of the others stay (named constants do).
    let keep = interface.entry_points();
    module
        .entry_points
        .retain(|e| keep.contains(&e.name.as_str()));
    let mut constants = baked_constants(solid);
    if let Interface::Standalone(look) | Interface::StandaloneScene(look) = interface {
        bake_look(&mut constants, &look);
        constants.insert(
            "RAY_LEVELS".to_string(),
            crate::tuning::exact_method::STANDALONE_RAY_LEVELS as f64,
        );
    }
    let fixed = match interface {
        Interface::Proxies(mode, _) => mode as u32,
        _ => ShadeMode::ANY,
    };
    constants.insert("SHADE_FIXED".to_string(), fixed as f64);
    // The fold is the exact method's: the paper's traces the faces alone.
    let fold = plan.fold.as_ref().filter(|_| method == Method::Exact);
    // The trees: in the `tree` buffer from `tree_base` on, or baked into a
    // standalone shader, which has no buffers.
    let standalone = matches!(
        interface,
        Interface::Standalone(_) | Interface::StandaloneScene(_)
    );
    let searched = plan.surfaces.iter().filter(|s| tree::searched(s)).count();
    let limit = standalone.then(|| tree::STANDALONE_NODES / searched.max(1));
    let (mut tree_nodes, roots) = tree::pack(plan, tree_base, limit);
    if standalone {
        let baked = tree_nodes
            .iter()
            .map(|n| Value::Struct(tree::fields(n)))
            .collect();
        // A module with no searched surface drops the buffer unread.
        let baked = if tree_nodes.is_empty() {
            vec![Value::Struct(tree::fields(&tree::TreeNode::default()))]
        } else {
            baked
        };
        edit::bake_buffer(&mut module, "tree", &Value::Array(baked)).map_err(internal)?;
        tree_nodes.clear();
    }
    generated::write(&mut module, plan, &roots, fold, &mut constants).map_err(internal)?;
    // One function per surface from the method's template, in its place.
    let mut functions = Vec::new();
    let template = find_function(&module, method.template())?;
    let mut generated = Vec::with_capacity(plan.surfaces.len());
    for (k, surface) in plan.surfaces.iter().enumerate() {
        let face = solid.face(surface.face);
        let outputs: Vec<NodeId> = match method {
            Method::Exact => face.outputs().to_vec(),
            Method::Paper => face.point.to_vec(),
        };
        let mut function = module.functions[template].clone();
        function.name = Some(method.surface_function(k));
        functions.push(lower::lower(
            graph,
            &outputs,
            &surface.map.free,
            &mut function,
            &module.types,
        ));
        generated.push(function);
    }
    let handles = edit::insert_functions(&mut module, template, generated);
    let dispatcher = find_function(&module, method.dispatcher())?;
    // The exact method evaluates only the surfaces a ray meets; a software
    // GPU runs every case of a switch it cannot prove uniform, so seams and
    // faces without area are left out of it. (The paper's method solves
    // all six.)
    let mut cases: Vec<(u32, _)> = (0..).zip(handles).collect();
    if cases
        .iter()
        .any(|&(k, _)| plan.surfaces[k as usize].kind.is_boundary())
    {
        cases.retain(|&(k, _)| {
            method == Method::Paper || plan.surfaces[k as usize].kind.is_boundary()
        });
    }
    edit::dispatch(&mut module, dispatcher, &cases).map_err(internal)?;
    let boundary: Vec<u32> = (0..plan.surfaces.len() as u32)
        .filter(|&k| plan.surfaces[k as usize].kind.is_boundary())
        .collect();
    // The full search: the closed forms first, each surface by its path,
    // then the searched surfaces in one loop, to the last of them.
    let path = |k: u32| match plan.surfaces[k as usize].kind {
        FaceKind::Plane => "trace_plane",
        _ => "trace_bilinear",
    };
    let closed: Vec<(&str, u32)> = boundary
        .iter()
        .copied()
        .filter(|&k| plan.surfaces[k as usize].kind.is_closed_form())
        .map(|k| (path(k), k))
        .collect();
    edit::call_each(
        &mut module,
        "trace_faces",
        &["trace_plane", "trace_bilinear"],
        &closed,
    )
    .map_err(internal)?;
    let searched_end = boundary
        .iter()
        .rfind(|&&k| tree::searched(&plan.surfaces[k as usize]))
        .map(|&k| k + 1);
    edit::repeat_call(
        &mut module,
        "trace_faces",
        "trace_searched",
        searched_end.as_slice(),
    )
    .map_err(internal)?;
    // The proxies' fragments: each surface of a kind its own path.
    let only = match interface {
        Interface::Proxies(_, surface) => surface,
        _ => None,
    };
    let of_kind = |kinds: &[FaceKind]| -> Vec<u32> {
        boundary
            .iter()
            .copied()
            .filter(|&k| kinds.contains(&plan.surfaces[k as usize].kind))
            .filter(|&k| only.is_none_or(|s| s == k))
            .collect()
    };
    let shelled = of_kind(&[FaceKind::Curved, FaceKind::Flat]);
    edit::repeat_call(&mut module, "shell_faces", "shell_face", &shelled).map_err(internal)?;
    let boxed = of_kind(&[FaceKind::Bilinear]);
    edit::repeat_call(&mut module, "box_faces", "box_face", &boxed).map_err(internal)?;
    // The fold's function, where the solid folds; elsewhere its call goes
    // and compaction drops the rest.
    let fold_face = match fold {
        Some(fold) => {
            let stub = find_function(&module, "fold_eval")?;
            functions.push(lower::lower(
                &fold.graph,
                &fold.outputs,
                &crate::expr::Param::ALL,
                &mut module.functions[stub],
                &module.types,
            ));
            vec![look::FOLD_FACE as u32]
        }
        None => vec![],
    };
    edit::repeat_call(&mut module, "trace_between", "trace_folds", &fold_face).map_err(internal)?;
    if variant.section {
        let stub = find_function(&module, "solid_eval")?;
        functions.push(lower::lower(
            graph,
            &solid.point_and_jacobian(),
            &crate::expr::Param::ALL,
            &mut module.functions[stub],
            &module.types,
        ));
        for (name, n) in ["SECTION_NU", "SECTION_NV", "SECTION_NW"]
            .into_iter()
            .zip(plan.interior_cells)
        {
            constants.insert(name.to_string(), n as f64);
        }
    }
    let (nodes, parts) = match fold {
        Some(fold) => (fold.graph.len(), "faces, derivatives and fold"),
        None => (graph.len(), "faces and derivatives"),
    };
    if nodes > MAX_COMPILED_NODES {
        return Err(Diagnostic::new(
            Code::GraphTooLarge,
            format!(
                "with its {parts} the solid has {nodes} expression nodes, more than {MAX_COMPILED_NODES}"
            ),
        )
        .with_primary(0..0, "in this solid")
        .with_help("simplify the solid; shared parts count once, so name repeated pieces"));
    }
    // The check samples M where the bounds are sampled; a cell's reach is
    // sampled between those points, and a pole there can still leave f32.
    let beyond_f32 = generated::beyond_f32(plan, fold).or_else(|| {
        let mut beyond: Vec<_> = constants
            .iter()
            .filter(|(_, v)| !v.is_finite() || v.abs() > f32::MAX as f64)
            .map(|(name, value)| (name.clone(), *value))
            .collect();
        beyond.sort_by(|a, b| a.0.cmp(&b.0));
        beyond.into_iter().next()
    });
    if let Some((name, value)) = beyond_f32 {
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
            .map_err(|e| internal(format!("baking the constants failed: {}", chain(&e))))?;
    // The pass leaves the override declarations behind, unused, and the
    // other method's and interface's functions are unreachable: drop them.
    // Validated again: the module written out is the baked one.
    let mut module = baked.into_owned();
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    let info = validate(&module)?;
    let buffered = module.global_variables.iter().any(|(_, g)| {
        g.name.as_deref() == Some("tree")
            && g.space
                == naga::AddressSpace::Storage {
                    access: naga::StorageAccess::LOAD,
                }
    });
    if !buffered {
        tree_nodes.clear();
    }
    Ok(ShaderModule {
        module,
        info,
        functions,
        face_kinds: plan.kinds(),
        scene: None,
        tree: tree_nodes,
    })
}

fn find_function(
    module: &naga::Module,
    name: &str,
) -> Result<naga::Handle<naga::Function>, Diagnostic> {
    edit::find_function(module, name).map_err(internal)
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

/// Validates `module`. Early depth tests are allowed: only the proxies'
/// stages ask for them, which `render::proxy` drops where the device has
/// no such feature.
fn validate(module: &naga::Module) -> Result<ModuleInfo, Diagnostic> {
    Validator::new(ValidationFlags::all(), Capabilities::EARLY_DEPTH_TEST)
        .validate(module)
        .map_err(|e| {
            internal(format!(
                "the generated shader fails validation: {}",
                chain(e.as_inner())
            ))
        })
}

/// An error with its causes: naga's inner errors say which expression.
fn chain(e: &dyn std::error::Error) -> String {
    let mut message = e.to_string();
    let mut source = e.source();
    while let Some(cause) = source {
        message = format!("{message}: {cause}");
        source = cause.source();
    }
    message
}

/// Values of the skeleton's overrides for a solid (sections add their
/// cells, a standalone shader its look).
fn baked_constants(solid: &Solid) -> naga::back::PipelineConstants {
    use crate::tuning::exact_method::*;
    let bounds = solid.bounds();
    let mut constants = naga::back::PipelineConstants::default();
    for (name, value) in [
        ("CELL_MARGIN", CELL_MARGIN),
        ("RAY_LEVELS", SHADER_RAY_LEVELS as f64),
        ("F32_SLACK", F32_SLACK),
        ("UNIQUE_STEPS", UNIQUE_STEPS as f64),
        ("CELL_REACH", CELL_REACH),
        ("MAX_STEPS", MAX_STEPS as f64),
        ("PATIENCE", PATIENCE as f64),
        ("GRAZING", GRAZING),
        ("EDGE_TOLERANCE", EDGE_TOLERANCE),
        ("CONVERGENCE", CONVERGENCE),
        ("SINGULAR", SINGULAR),
        ("SINGULAR_NORMAL", SINGULAR_NORMAL),
        ("NUDGE", NUDGE),
        ("DELTA", crate::tuning::paper_method::DELTA),
        (
            "PAPER_MAX_STEPS",
            crate::tuning::paper_method::MAX_STEPS as f64,
        ),
        ("U_LO", solid.ranges()[0].lo),
        ("U_HI", solid.ranges()[0].hi),
        ("V_LO", solid.ranges()[1].lo),
        ("V_HI", solid.ranges()[1].hi),
        ("W_LO", solid.ranges()[2].lo),
        ("W_HI", solid.ranges()[2].hi),
        ("CENTER_X", bounds.center.x),
        ("CENTER_Y", bounds.center.y),
        ("CENTER_Z", bounds.center.z),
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
        ("ST_TARGET_X", look.target.x),
        ("ST_TARGET_Y", look.target.y),
        ("ST_TARGET_Z", look.target.z),
        ("ST_UP_X", look.up.x),
        ("ST_UP_Y", look.up.y),
        ("ST_UP_Z", look.up.z),
        ("ST_FRONT_X", look.front.x),
        ("ST_FRONT_Y", look.front.y),
        ("ST_FRONT_Z", look.front.z),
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

/// A struct of the skeleton as naga lays it out for a uniform: its size,
/// and each member's name and offset (what the Rust forms of the uniforms
/// are tested against).
#[cfg(test)]
pub(crate) fn skeleton_layout(name: &str) -> (usize, Vec<(String, usize)>) {
    let module = naga::front::wgsl::parse_str(SKELETON).unwrap();
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("the skeleton declares `{name}`"));
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        panic!("`{name}` is a struct");
    };
    let members = members
        .iter()
        .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
        .collect();
    (layouter[handle].size as usize, members)
}

fn internal(message: impl std::fmt::Display) -> Diagnostic {
    Diagnostic::new(
        Code::InternalError,
        format!("internal compiler error: {message}"),
    )
    .with_primary(0..0, "while compiling this solid")
    .with_help("this is a bug in tpps: please report it together with this file")
}

#[cfg(test)]
mod tests {
    #[test]
    fn shape_suffixes_are_letters_each_its_own() {
        let suffixes: Vec<String> = (0..700).map(super::shape_suffix).collect();
        assert_eq!(suffixes[..3], ["_a", "_b", "_c"]);
        assert_eq!(
            (suffixes[25].as_str(), suffixes[26].as_str()),
            ("_z", "_ba")
        );
        let distinct: std::collections::HashSet<&String> = suffixes.iter().collect();
        assert_eq!(distinct.len(), suffixes.len());
        assert!(suffixes
            .iter()
            .all(|s| s[1..].bytes().all(|b| b.is_ascii_lowercase())));
    }
}
