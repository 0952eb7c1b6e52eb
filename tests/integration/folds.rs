//! Folded solids: the image's boundary includes the fold surface det J = 0,
//! which no face traces. Both renderers draw what a reference that knows
//! nothing of faces or folds sees (`common::face_free`).

use crate::common;
use crate::common::face_free;
use tpps::geom::DVec3;
use tpps::render::accuracy::views;
use tpps::render::shading::FOLD_FACE;
use tpps::render::Draw;
use tpps::render::{Backend, Progress, RenderOptions, Renderer, ShadeMode};

/// The normal a `ShadeMode::Normals` pixel shows.
fn decoded_normal(p: [u8; 4]) -> DVec3 {
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) / 255.0 * 2.0 - 1.0
}

/// The fold's normal at a point of each folded example: the tube's side
/// is radial, the sheet's far end faces x.
fn fold_normal(name: &str, p: DVec3) -> DVec3 {
    match name {
        "overshooting-tube" => DVec3::new(p.x, p.y, 0.0).normalize(),
        _ => DVec3::X,
    }
}

#[test]
fn folded_examples_render_what_a_face_free_reference_sees() {
    let options = RenderOptions {
        shade: ShadeMode::Ids,
        ..RenderOptions::default()
    };
    let normals = RenderOptions {
        shade: ShadeMode::Normals,
        ..RenderOptions::default()
    };
    let (w, h) = (48u32, 36u32);
    for name in ["overshooting-tube", "folded-sheet"] {
        let source =
            std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
        let compiled = tpps::compile(&source).unwrap();
        let solid = &compiled.solid;
        assert!(compiled.plan().fold.is_some(), "{name} folds");
        let radius = solid.bounds().radius;
        let gpu = Renderer::on_gpu(common::gpu(), &compiled).unwrap();
        let cpu = Renderer::new(&compiled, Backend::Cpu).unwrap();
        let mut fold_pixels = [0, 0];
        for view in views(&solid.bounds()).into_iter().step_by(2) {
            let camera = view.camera(&[solid], w, h);
            let reference = face_free::reference(solid, &camera);
            for (k, (which, renderer)) in [("gpu", &gpu), ("cpu", &cpu)].into_iter().enumerate() {
                let image = renderer
                    .render(&camera, &options, &Progress::hidden())
                    .unwrap();
                let seen = face_free::decoded(&image);
                let normal = renderer
                    .render(&camera, &normals, &Progress::hidden())
                    .unwrap();
                let depth = renderer.depth(&camera, &options).unwrap();
                let frame = camera.frame();
                let mut wrong = face_free::wrong_pixels(&reference, &seen, radius, 1);
                for r in 0..h {
                    for c in 0..w {
                        let here = seen[(r * w + c) as usize];
                        if here.is_some_and(|(face, _)| face as usize == FOLD_FACE) {
                            fold_pixels[k] += 1;
                            // The fold's normal there, either way round.
                            let dir = camera.direction(&frame, c as f64 + 0.5, r as f64 + 0.5);
                            let point = camera.eye + dir * depth.at(c, r) as f64;
                            let truth = fold_normal(name, point);
                            let n = decoded_normal(normal.pixel(c, r));
                            let off = n.angle_between(truth).min(n.angle_between(-truth));
                            if off.to_degrees() > 2.0 {
                                wrong.push((c, r, "normal"));
                            }
                        }
                    }
                }
                assert!(
                    wrong.is_empty(),
                    "{name} {which} from {view:?}: {} wrong pixels, the first {:?}",
                    wrong.len(),
                    &wrong[..wrong.len().min(8)]
                );
            }
        }
        assert!(
            fold_pixels.iter().all(|&n| n > 100),
            "{name}: pixels on the fold (GPU, CPU): {fold_pixels:?}"
        );
    }
}
