//! The values the compiler writes into the skeleton's constants: those whose
//! source is Rust (the shading modes, the surface kinds, gamma, the heat
//! map's scale, the surface colours, the cut face's index) and the plan's
//! surface table.

use super::edit::{set_constant, Value};
use super::look::{ShadeMode, FACE_COLORS, GAMMA, HEAT_MAX, SECTION_FACE};
use crate::plan::{largest, BoundaryPlan, FaceKind, Surface};

/// Writes every generated constant into `module`.
pub fn write(module: &mut naga::Module, plan: &BoundaryPlan) -> Result<(), String> {
    for (mode, name) in ShadeMode::ALL {
        set_constant(module, name, &Value::Number(mode as u32 as f64))?;
    }
    for kind in FaceKind::ALL {
        set_constant(
            module,
            kind.constant_name(),
            &Value::Number(kind as u32 as f64),
        )?;
    }
    set_constant(module, "GAMMA", &Value::Number(GAMMA))?;
    set_constant(module, "HEAT_MAX", &Value::Number(HEAT_MAX))?;
    let colors = FACE_COLORS
        .iter()
        .map(|c| Value::Vector(c.to_vec()))
        .collect();
    set_constant(module, "FACE_COLORS", &Value::Array(colors))?;
    set_constant(module, "SECTION_FACE", &Value::Number(SECTION_FACE as f64))?;
    let count = plan.surfaces.len() as f64;
    set_constant(module, "SURFACE_COUNT", &Value::Number(count))?;
    let table = plan
        .surfaces
        .iter()
        .map(|s| Value::Struct(entry(s)))
        .collect();
    set_constant(module, "SURFACES", &Value::Array(table))
}

/// A surface's entry of the table, field by field (the skeleton's
/// `Surface`).
fn entry(surface: &Surface) -> Vec<(&'static str, Value)> {
    let sphere = surface.sphere;
    let (normal, offset) = surface
        .plane
        .map_or((Default::default(), 0.0), |p| (p.normal, p.offset));
    let reach = &surface.reach;
    let [ra, rb] = surface.map.ranges;
    vec![
        (
            "sphere",
            Value::Vector(sphere.center.extend(sphere.radius).to_array().to_vec()),
        ),
        (
            "plane",
            Value::Vector(normal.extend(offset).to_array().to_vec()),
        ),
        (
            "reach",
            Value::Vector(vec![
                largest(&reach.cells),
                largest(&reach.blocks),
                largest(&reach.quarters),
            ]),
        ),
        ("kind", Value::Number(surface.kind as u32 as f64)),
        (
            "cells",
            Value::Vector(surface.cells.map(f64::from).to_vec()),
        ),
        ("lo", Value::Vector(vec![ra.lo, rb.lo])),
        ("hi", Value::Vector(vec![ra.hi, rb.hi])),
    ]
}

/// The first value of the table past f32 (named for a message), if any.
pub fn beyond_f32(plan: &BoundaryPlan) -> Option<(String, f64)> {
    plan.surfaces.iter().enumerate().find_map(|(k, surface)| {
        entry(surface).into_iter().find_map(|(field, value)| {
            let numbers = match value {
                Value::Number(x) => vec![x],
                Value::Vector(xs) => xs,
                _ => vec![],
            };
            numbers
                .into_iter()
                .find(|x| !x.is_finite() || x.abs() > f32::MAX as f64)
                .map(|x| (format!("surface {k}'s {field}"), x))
        })
    })
}
