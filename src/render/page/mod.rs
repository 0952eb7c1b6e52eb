//! Compiled solid → a self-contained WebGPU page: one HTML file that draws
//! the solid in a browser, offline, with nothing to install.
//!
//! The page holds the compiled module's WGSL (the same text `--target wgsl`
//! writes, drawn by its `vs_main` and `fs_main`: the full-screen pipeline),
//! the solid's first orbit and look as data (a JSON block, [`SolidData`]),
//! and a small hand-written harness (`harness.js`) that writes the camera
//! uniform as `render::gpu::CameraUniform` lays it out, orbits by drag,
//! zooms by wheel and pinch, steps through the shading modes and moves the
//! section plane, as the native viewer does. The numbers it needs (the
//! uniform's offsets, the orbit's controls, the lights, the modes) come
//! from the Rust definitions here, so there is one source for each.
//!
//! A scene's page holds its one module ([`crate::CompiledScene`]) and
//! each solid's shape entry point, placement, colour and bounds: the
//! harness draws them as `render::scene` does natively.
//!
//! For tests the page reports to the browser console: `tpps: frame …` with
//! the canvas size when it has drawn a solid's first frame, `tpps: error:
//! …` for any WebGPU or shader error, and with `?readback` in its address
//! the pixels it drew (`tpps: pixels W H BASE64`, RGBA rows from the top).
//! [`serve`] serves the same page with live reload.

pub mod serve;
pub mod terminal;

use super::camera::Camera;
use super::camera::OrbitAxes;
use super::camera::{
    View, ORBIT_DEGREES_PER_PIXEL, ORBIT_PHI_RANGE_DEG, SECTION_STEP, WHEEL_PIXELS_PER_STEP,
    ZOOM_PER_STEP,
};
use super::embed::EmbeddingUniform;
use super::gpu::CameraUniform;
use super::shading::{FILL_LIGHT, HEAT_MAX, KEY_LIGHT};
use super::{RenderOptions, ShadeMode};
use crate::backend::BackendError;
use crate::geom::DMat4;
use crate::geom::DVec3;
use crate::look::{CAMERA_FIELDS, EMBEDDING_FIELDS};
use crate::shader::tree::TreeNode;
use crate::{Compiled, CompiledScene};
use serde_json::{json, Value};

/// The page's frame: its styles and the elements the harness draws into.
const TEMPLATE: &str = include_str!("page.html");
/// The page's script.
const HARNESS: &str = include_str!("harness.js");

/// What a page shows besides its solid.
#[derive(Clone, Debug, PartialEq)]
pub struct PageOptions {
    /// The solid's name, shown in the overlay and the title.
    pub name: String,
    /// The first view (R returns to it).
    pub view: View,
    /// The shading, colours, samples and section plane to start with.
    pub render: RenderOptions,
    /// The canvas size the first view is framed for; a canvas of another
    /// shape keeps the framing, moved back where it is narrower.
    pub size: (u32, u32),
}

/// The trees' storage buffer as the harness makes it: its bytes in
/// base64, and the entry points whose pipelines bind it.
struct Trees {
    bytes: String,
    entries: Vec<String>,
}

impl Trees {
    fn of(module: &naga::Module, info: &naga::valid::ModuleInfo, nodes: &[TreeNode]) -> Trees {
        use base64::Engine;
        Trees {
            bytes: base64::engine::general_purpose::STANDARD.encode(bytemuck::cast_slice(nodes)),
            entries: super::gpu::entries_reading_trees(module, info),
        }
    }
}

/// A page's solid as the harness reads it: the JSON the page holds, and
/// what [`serve`] sends on each save.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidData(pub Value);

impl SolidData {
    /// `compiled` as `options` show it; a failure is the WGSL backend's.
    pub fn new(compiled: &Compiled, options: &PageOptions) -> Result<SolidData, BackendError> {
        let trees = Trees::of(
            compiled.naga_module(),
            compiled.naga_info(),
            compiled.tree(),
        );
        Ok(SolidData::of(
            &[&compiled.solid],
            (compiled.wgsl()?, trees),
            options,
        ))
    }

    /// A compiled scene as `options` show it, framed on `solids` (the
    /// scene's, in its order): its module's WGSL, and each solid as the
    /// harness draws it (its shape's `fs_embed`, placement, colour and
    /// bounds, as [`crate::render::scene`] draws it natively).
    pub fn scene(
        scene: &CompiledScene,
        solids: &[&crate::solid::Solid],
        options: &PageOptions,
    ) -> Result<SolidData, BackendError> {
        let mut placed_solids: Vec<(usize, Value)> = Vec::new();
        for shape in &scene.shapes {
            let sphere = shape.template.bounds().sphere();
            for placed in &shape.solids {
                let to_world = DMat4::from(placed.placement).as_mat4();
                let normals = placed.placement.matrix3.inverse().transpose().as_mat3();
                let reach = DVec3::splat(sphere.radius);
                let normals = [normals.x_axis, normals.y_axis, normals.z_axis]
                    .map(|c| c.extend(0.0).to_array());
                placed_solids.push((
                    placed.index,
                    json!({
                        "entry": shape.entry_point,
                        "placement": to_world.to_cols_array(),
                        "normals": normals.concat(),
                        "color": placed.color,
                        "faceColor": super::scene::solid_color(placed.index),
                        "cube": [(sphere.center - reach).to_array(), (sphere.center + reach).to_array()],
                    }),
                ));
            }
        }
        placed_solids.sort_by_key(|(index, _)| *index);
        let trees = Trees::of(scene.naga_module(), scene.naga_info(), scene.tree());
        let mut data = SolidData::of(solids, (scene.wgsl()?, trees), options).0;
        let offsets: serde_json::Map<String, Value> = EMBEDDING_FIELDS
            .iter()
            .zip(EmbeddingUniform::FIELD_OFFSETS)
            .map(|(&(name, _), offset)| (name.to_string(), Value::from(offset)))
            .collect();
        let misses: Vec<Value> = ShadeMode::INTERACTIVE
            .iter()
            .map(|&(mode, _)| {
                let look = RenderOptions {
                    shade: mode,
                    ..options.render
                };
                let camera = Camera::default_for(&scene.shapes[0].template, 1, 1);
                let c = super::proxy::miss_color(&camera, &look);
                json!([mode as u32, [c.r, c.g, c.b]])
            })
            .collect();
        data["scene"] = json!({
            "solids": placed_solids.into_iter().map(|(_, s)| s).collect::<Vec<_>>(),
            "embedding": {
                "bytes": std::mem::size_of::<EmbeddingUniform>(),
                "offsets": offsets,
            },
            "misses": misses,
            "faces": ShadeMode::Faces as u32,
            "lambert": ShadeMode::Lambert as u32,
            "nearestNear": super::scene::NEAREST_NEAR,
        });
        Ok(SolidData(data))
    }

    /// The data of `solids` (one, or a scene's seen together) drawn by
    /// `wgsl` with its trees.
    fn of(
        solids: &[&crate::solid::Solid],
        (wgsl, trees): (String, Trees),
        options: &PageOptions,
    ) -> SolidData {
        let (width, height) = options.size;
        let orbit = options.view.orbiting(solids, width, height);
        let axes = OrbitAxes::new(options.view.up);
        let bounds = super::camera::framing(solids).1;
        let style = &options.render.style;
        let v = |p: DVec3| json!([p.x, p.y, p.z]);
        let offsets: serde_json::Map<String, Value> = CAMERA_FIELDS
            .iter()
            .zip(CameraUniform::FIELD_OFFSETS)
            .map(|(&(name, _), offset)| (name.to_string(), Value::from(offset)))
            .collect();
        SolidData(json!({
            "name": options.name,
            "wgsl": wgsl,
            "tree": {
                "bytes": trees.bytes,
                "entries": trees.entries,
            },
            "uniform": {
                "bytes": std::mem::size_of::<CameraUniform>(),
                "offsets": offsets,
            },
            "orbit": {
                "theta": orbit.theta_deg,
                "phi": orbit.phi_deg,
                "target": orbit.target.map(v),
                "distance": orbit.distance,
                "focal": orbit.focal,
                "up": v(axes.up),
                "front": v(axes.front),
                "side": v(axes.side),
                "aspect": width as f64 / height.max(1) as f64,
            },
            "bounds": {"center": v(bounds.center), "radius": bounds.radius},
            "controls": {
                "degreesPerPixel": ORBIT_DEGREES_PER_PIXEL,
                "phiRange": [ORBIT_PHI_RANGE_DEG.0, ORBIT_PHI_RANGE_DEG.1],
                "zoomPerStep": ZOOM_PER_STEP,
                "wheelPixelsPerStep": WHEEL_PIXELS_PER_STEP,
                "sectionStep": SECTION_STEP * bounds.radius,
            },
            "look": {
                "color": style.color,
                "background": style.background,
                "ambient": style.ambient,
                "light": style.light.map(|l| v(l.normalize())),
                "keyLight": KEY_LIGHT,
                "fillLight": FILL_LIGHT,
                "samples": options.render.samples.max(1),
                "heatMax": options.render.heat_scale.unwrap_or(HEAT_MAX).max(1),
            },
            "shade": options.render.shade as u32,
            "shades": ShadeMode::INTERACTIVE
                .iter()
                .map(|&(mode, name)| json!([name, mode as u32]))
                .collect::<Vec<_>>(),
            "section": options.render.section.map(|p| json!({
                "normal": v(p.normal),
                "offset": p.offset,
            })),
        }))
    }

    /// The JSON on one line, safe inside a `<script>` element and an
    /// event stream's `data:` line: every `<` escaped, so no `</script>`
    /// or `<!--` can close or open anything.
    pub fn to_json(&self) -> String {
        script_json(&self.0)
    }
}

/// The page of a solid or a scene, whole: HTML with the harness and the
/// model's data ([`SolidData::new`] of a solid, [`SolidData::scene`] of a
/// scene) inline, named as `options` say.
pub fn page(data: &SolidData, options: &PageOptions) -> String {
    html(&options.name, Some(data), None)
}

/// `value` as JSON on one line with every `<` escaped, so no `</script>`
/// or `<!--` in it can close or open anything.
fn script_json(value: &Value) -> String {
    value.to_string().replace('<', "\\u003c")
}

/// The page's HTML around `solid` (none: the page waits for one) and
/// `live`, the address of the event stream that brings each new solid or
/// its diagnostics ([`serve`]).
fn html(name: &str, solid: Option<&SolidData>, live: Option<&str>) -> String {
    let live = live.map_or(Value::Null, Value::from);
    let values = [
        ("TITLE", escape_html(name)),
        (
            "SOLID",
            solid.map_or("null".to_string(), SolidData::to_json),
        ),
        ("LIVE", script_json(&live)),
        ("HARNESS", HARNESS.to_string()),
    ];
    // One pass over the template: a value holding `{{…}}` stays as it is.
    let mut page =
        String::with_capacity(TEMPLATE.len() + values.iter().map(|(_, v)| v.len()).sum::<usize>());
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        let end = start
            + rest[start..]
                .find("}}")
                .expect("the template closes its placeholders");
        let key = &rest[start + 2..end];
        let (_, value) = values
            .iter()
            .find(|(k, _)| *k == key)
            .expect("the template's placeholders are these");
        page += &rest[..start];
        page += value;
        rest = &rest[end + 2..];
    }
    page + rest
}

/// Text as HTML shows it literally.
fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> Compiled {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tetrahedron.tpps");
        crate::compile(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    fn options() -> PageOptions {
        PageOptions {
            name: "a <b> & \"c\"".to_string(),
            view: View::default(),
            render: RenderOptions::default(),
            size: (800, 600),
        }
    }

    /// The page loads nothing: no address of another resource, and the
    /// WGSL and the harness inline; no text of the solid closes its
    /// script early.
    #[test]
    fn the_page_is_self_contained() {
        let compiled = tetrahedron();
        let page = page(&SolidData::new(&compiled, &options()).unwrap(), &options());
        for outside in [
            "src=", "href=", "http:", "https:", "import ", "@import", "url(",
        ] {
            assert!(!page.contains(outside), "the page holds `{outside}`");
        }
        assert!(page.contains("a &lt;b&gt; &amp; &quot;c&quot;"));
        assert_eq!(page.matches("</script>").count(), 3);
        let start = page.find("id=\"tpps-solid\">").unwrap() + "id=\"tpps-solid\">".len();
        let end = start + page[start..].find("</script>").unwrap();
        let data: Value = serde_json::from_str(&page[start..end]).unwrap();
        assert_eq!(data["wgsl"].as_str().unwrap(), compiled.wgsl().unwrap());
        assert_eq!(data["name"], "a <b> & \"c\"");
    }

    /// The page's first orbit is the camera `tpps render` takes at the
    /// framed size: the same eye, target and focal length.
    #[test]
    fn the_first_orbit_is_the_renderers_camera() {
        let compiled = tetrahedron();
        let options = options();
        let data = SolidData::new(&compiled, &options).unwrap().0;
        let camera = options.view.camera(&[&compiled.solid], 800, 600);
        let o = &data["orbit"];
        let p = |value: &Value| {
            let a: Vec<f64> = serde_json::from_value(value.clone()).unwrap();
            DVec3::new(a[0], a[1], a[2])
        };
        let axes = OrbitAxes {
            up: p(&o["up"]),
            front: p(&o["front"]),
            side: p(&o["side"]),
        };
        let back = axes.direction(o["theta"].as_f64().unwrap(), o["phi"].as_f64().unwrap());
        let eye = p(&o["target"]) + o["distance"].as_f64().unwrap() * back;
        assert!(
            (eye - camera.eye).length() < 1e-9,
            "{eye} against {}",
            camera.eye
        );
        assert!((p(&o["target"]) - camera.target).length() < 1e-9);
        assert_eq!(o["focal"].as_f64().unwrap(), camera.focal);
    }
}
