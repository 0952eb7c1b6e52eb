//! Solids that sampled Newton drew wrong with no word (issue 34's table):
//! each renderer draws what the face-free reference sees
//! (`common::face_free`: M over its whole box, sampled to half a pixel).

use crate::common;
use crate::common::face_free;
use tpps::render::accuracy::views;
use tpps::render::Draw;
use tpps::render::{Backend, Pipeline, Progress, RenderOptions, Renderer, ShadeMode};

/// The solids, each with what makes it hard.
fn hard_solids() -> Vec<(&'static str, String)> {
    let series: Vec<String> = (1..=153).map(|k| format!("u^{k}/{k}")).collect();
    vec![
        (
            "undefined just beyond the range",
            "M = (u, v, 0.5*sqrt(w + 0.02))".to_string(),
        ),
        (
            "infinite derivative at an end",
            "M = (u^0.5, v, w)".to_string(),
        ),
        (
            "steep parametrisation",
            format!("M = (u + 0.1*({}), v, w)", series.join(" + ")),
        ),
        (
            "high frequency",
            "param v in [0, 2*pi]\nparam w in [0, 2*pi]\nr = 0.5*u*(1 + 0.2*sin(20*v))\n\
             M = ((2 + r*cos(w))*cos(v), (2 + r*cos(w))*sin(v), r*sin(w))"
                .to_string(),
        ),
        (
            "overlap (a radius through zero)",
            "param u in [-1, 1]\nparam v in [0, 2*pi]\nM = (u*cos(v), u*sin(v), w)".to_string(),
        ),
    ]
}

/// What it guarantees: on the CPU, the GPU's full-screen search and the
/// proxies, from four views, no pixel away from a 2-pixel band round the
/// reference's silhouettes is a speck, a hole or a face seen in place of
/// the one before it — against a reference that knows nothing of faces or
/// trees, so a root the certified search misses shows.
#[test]
fn hard_solids_render_what_a_face_free_reference_sees() {
    let options = RenderOptions {
        shade: ShadeMode::Ids,
        ..RenderOptions::default()
    };
    let (w, h) = (48u32, 36u32);
    for (what, source) in hard_solids() {
        let compiled = tpps::compile(&source).unwrap_or_else(|e| panic!("{what}: {e:?}"));
        let solid = &compiled.solid;
        let radius = solid.bounds().radius;
        let renderers = [
            ("cpu", Renderer::new(&compiled, Backend::Cpu).unwrap()),
            (
                "full-screen",
                Renderer::on_gpu_with(common::gpu(), &compiled, Pipeline::Fullscreen).unwrap(),
            ),
            (
                "proxies",
                Renderer::on_gpu_with(common::gpu(), &compiled, Pipeline::Proxies).unwrap(),
            ),
        ];
        let mut drawn = 0;
        for view in views(&solid.bounds()).into_iter().step_by(2) {
            let camera = view.camera(&[solid], w, h);
            let reference = face_free::reference(solid, &camera);
            for (which, renderer) in &renderers {
                let image = renderer
                    .render(&camera, &options, &Progress::hidden())
                    .unwrap();
                let seen = face_free::decoded(&image);
                drawn += seen.iter().flatten().count();
                let wrong = face_free::wrong_pixels(&reference, &seen, radius, 2);
                assert!(
                    wrong.is_empty(),
                    "{what}, {which}, from {view:?}: {} wrong pixels, the first {:?}",
                    wrong.len(),
                    &wrong[..wrong.len().min(8)]
                );
            }
        }
        assert!(drawn > 1000, "{what}: only {drawn} pixels drawn");
    }
}
