//! The values the compiler gives the skeleton besides the solid's own:
//! those whose source is Rust (the shading modes, the surface kinds, gamma,
//! the lights, the surface colours, the cut face's index) and the
//! plan's surface table and its length. Scalars are overrides, baked with
//! the rest; the tables are constants written into the IR.

use super::edit::{set_constant, switch_on_values, EditError, Value};
use crate::folds::ParamBox;
use crate::look::{
    ShadeMode, DEPTH_LOG2_SPAN, FACE_COLORS, FILL_LIGHT, FILL_WEIGHT, FOLD_FACE, GAMMA, KEY_LIGHT,
    KEY_WEIGHT, SECTION_FACE,
};
use crate::plan::fold::{Fold, FoldCell};
use crate::plan::{BoundaryPlan, FaceKind, Surface};

/// Writes the generated tables into `module` and the generated scalars
/// into the overrides to bake, `overrides`: the plan's surfaces (each
/// searched one's tree at its index of `roots`), and the cells of `fold`
/// where the module traces it.
pub fn write(
    module: &mut naga::Module,
    plan: &BoundaryPlan,
    roots: &[u32],
    fold: Option<&Fold>,
    overrides: &mut naga::back::PipelineConstants,
) -> Result<(), EditError> {
    let mut scalar = |name: &str, value: f64| overrides.insert(name.to_string(), value);
    for (mode, name) in ShadeMode::ALL {
        scalar(name, mode as u32 as f64);
    }
    scalar("SHADE_ANY", ShadeMode::ANY as f64);
    for kind in FaceKind::ALL {
        scalar(kind.constant_name(), kind as u32 as f64);
    }
    scalar("GAMMA", GAMMA);
    scalar("DEPTH_LOG2_SPAN", DEPTH_LOG2_SPAN);
    scalar("KEY_WEIGHT", KEY_WEIGHT);
    scalar("FILL_WEIGHT", FILL_WEIGHT);
    scalar("SECTION_FACE", SECTION_FACE as f64);
    scalar("FOLD_FACE", FOLD_FACE as f64);
    for (name, value) in crate::plan::proxy::IDS {
        scalar(name, value as f64);
    }
    scalar("PROXY_NEAR", crate::plan::proxy::NEAR);
    scalar("BOUND_LIMIT", f64::from(super::tree::BOUND_LIMIT));
    scalar("SURFACE_COUNT", plan.surfaces.len() as f64);
    let colors = FACE_COLORS
        .iter()
        .map(|c| Value::Vector(c.to_vec()))
        .collect();
    set_constant(module, "FACE_COLORS", &Value::Array(colors))?;
    set_constant(module, "KEY_LIGHT", &Value::Vector(KEY_LIGHT.to_vec()))?;
    set_constant(module, "FILL_LIGHT", &Value::Vector(FILL_LIGHT.to_vec()))?;
    let table: Vec<Value> = plan
        .surfaces
        .iter()
        .zip(roots)
        .map(|(s, &root)| Value::Struct(entry(s, root)))
        .collect();
    switch_on_values(module, "surface_at", "SURFACE", &table)?;
    let boxes = plan
        .surfaces
        .iter()
        .map(|s| {
            let [ra, rb] = s.map.ranges;
            Value::Struct(vec![
                ("lo", Value::Vector(vec![ra.lo, rb.lo])),
                ("hi", Value::Vector(vec![ra.hi, rb.hi])),
            ])
        })
        .collect::<Vec<_>>();
    switch_on_values(module, "face_box", "FACE_BOX", &boxes)?;
    let cells = fold.map_or(&[][..], |fold| &fold.cells[..]);
    scalar("FOLD_CELL_COUNT", cells.len() as f64);
    if cells.is_empty() {
        return Ok(());
    }
    let cells: Vec<Value> = cells.iter().map(|c| Value::Struct(fold_entry(c))).collect();
    switch_on_values(module, "fold_cell", "FOLD_CELL", &cells)
}

/// A fold cell's case of `fold_cell`, field by field (the skeleton's
/// `FoldCell`).
fn fold_entry(cell: &FoldCell) -> Vec<(&'static str, Value)> {
    let ParamBox(ranges) = cell.params;
    let sphere = cell.sphere;
    vec![
        ("lo", Value::Vector(ranges.map(|r| r.lo).to_vec())),
        ("hi", Value::Vector(ranges.map(|r| r.hi).to_vec())),
        (
            "sphere",
            Value::Vector(sphere.center.extend(sphere.radius).to_array().to_vec()),
        ),
    ]
}

/// A surface's entry of the table, its tree's root at `root`, field by
/// field (the skeleton's `Surface`).
fn entry(surface: &Surface, root: u32) -> Vec<(&'static str, Value)> {
    let sphere = surface.sphere;
    let (normal, offset) = surface
        .plane
        .map_or((Default::default(), 0.0), |p| (p.normal, p.offset));
    vec![
        (
            "sphere",
            Value::Vector(sphere.center.extend(sphere.radius).to_array().to_vec()),
        ),
        (
            "plane",
            Value::Vector(normal.extend(offset).to_array().to_vec()),
        ),
        ("kind", Value::Number(surface.kind as u32 as f64)),
        ("tree", Value::Number(f64::from(root))),
    ]
}

/// The first value of the tables (the plan's surfaces, `fold`'s cells)
/// past f32, named for a message, if any.
pub fn beyond_f32(plan: &BoundaryPlan, fold: Option<&Fold>) -> Option<(String, f64)> {
    let surfaces = plan
        .surfaces
        .iter()
        .enumerate()
        .map(|(k, surface)| (format!("surface {k}"), entry(surface, 0)));
    let cells = fold.iter().flat_map(|fold| &fold.cells);
    let cells = cells
        .enumerate()
        .map(|(k, cell)| (format!("fold cell {k}"), fold_entry(cell)));
    surfaces.chain(cells).find_map(|(owner, fields)| {
        fields.into_iter().find_map(|(field, value)| {
            let numbers = match value {
                Value::Number(x) => vec![x],
                Value::Vector(xs) => xs,
                _ => vec![],
            };
            numbers
                .into_iter()
                .find(|x| !x.is_finite() || x.abs() > f32::MAX as f64)
                .map(|x| (format!("{owner}'s {field}"), x))
        })
    })
}
