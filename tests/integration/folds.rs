//! Folded solids: the image's boundary includes the fold surface det J = 0,
//! which no face traces. Both renderers draw what a reference that knows
//! nothing of faces or folds sees: M at a dense grid of parameter points,
//! projected into the image, the nearest per pixel.

use crate::common;
use tpps::geom::DVec3;
use tpps::render::accuracy::views;
use tpps::render::camera::Camera;
use tpps::render::shading::{DEPTH_LOG2_SPAN, FOLD_FACE};
use tpps::render::Draw;
use tpps::render::{Backend, Progress, RenderOptions, Renderer, ShadeMode};

/// Parameter samples per side of the reference's grid.
const SAMPLES: usize = 120;

/// The nearest distance from the eye of the samples that project into each
/// pixel (row by row), None where none does.
fn sampled_depths(solid: &tpps::solid::Solid, camera: &Camera) -> Vec<Option<f64>> {
    let tape = solid.point_tape();
    let ranges = solid.ranges();
    let (w, h) = (camera.width as usize, camera.height as usize);
    let mut depth: Vec<Option<f64>> = vec![None; w * h];
    let mut scratch = Vec::new();
    let mut out = [0.0; 3];
    let n = SAMPLES;
    for i in 0..n * n * n {
        let at = [i % n, (i / n) % n, i / (n * n)];
        let params = std::array::from_fn(|k| ranges[k].lerp(at[k] as f64 / (n - 1) as f64));
        tape.eval_into(params, &mut scratch, &mut out);
        let p = DVec3::from(out);
        let Some((x, y)) = camera.project(p) else {
            continue;
        };
        if x < 0.0 || y < 0.0 || x >= w as f64 || y >= h as f64 {
            continue;
        }
        let cell = &mut depth[y as usize * w + x as usize];
        let d = (p - camera.eye).length();
        *cell = Some(cell.map_or(d, |e: f64| e.min(d)));
    }
    depth
}

/// Face (None on a miss) and distance from the eye of each pixel of a
/// `ShadeMode::Ids` image.
fn decoded(image: &tpps::render::Image) -> Vec<Option<(u8, f64)>> {
    image
        .rgba
        .chunks(4)
        .map(|p| {
            let code = ((p[1] as u32) << 8 | p[2] as u32) as f64 / 65535.0;
            let t = (code * 2.0 * DEPTH_LOG2_SPAN - DEPTH_LOG2_SPAN).exp2();
            (p[0] > 0).then(|| (p[0] - 1, t))
        })
        .collect()
}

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
            let reference = sampled_depths(solid, &camera);
            let around = |c: u32, r: u32| {
                let (c0, r0) = (c.saturating_sub(1), r.saturating_sub(1));
                let (c1, r1) = ((c + 1).min(w - 1), (r + 1).min(h - 1));
                (r0..=r1).flat_map(move |y| (c0..=c1).map(move |x| (y * w + x) as usize))
            };
            for (k, (which, renderer)) in [("gpu", &gpu), ("cpu", &cpu)].into_iter().enumerate() {
                let image = renderer
                    .render(&camera, &options, &Progress::hidden())
                    .unwrap();
                let seen = decoded(&image);
                let normal = renderer
                    .render(&camera, &normals, &Progress::hidden())
                    .unwrap();
                let depth = renderer.depth(&camera, &options).unwrap();
                let frame = camera.frame();
                let mut wrong = Vec::new();
                for r in 0..h {
                    for c in 0..w {
                        let near: Vec<Option<f64>> = around(c, r).map(|k| reference[k]).collect();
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
                        match here {
                            // A hit where no sample is near: a speck.
                            Some(_) if near.iter().all(Option::is_none) => {
                                wrong.push((c, r, "speck"))
                            }
                            // A miss inside the sampled image: a hole.
                            None if near.iter().all(Option::is_some) => wrong.push((c, r, "hole")),
                            // Inside, the distance of the nearest samples
                            // around, within their spread: a face seen in
                            // place of the fold behind which it lies is
                            // farther by far.
                            Some((_, t)) if near.iter().all(Option::is_some) => {
                                let depths = near.iter().flatten();
                                let lo = depths.clone().copied().fold(f64::MAX, f64::min);
                                let hi = depths.copied().fold(f64::MIN, f64::max);
                                if t < lo - 0.02 * radius || t > hi + 0.02 * radius {
                                    wrong.push((c, r, "depth"));
                                }
                            }
                            _ => {}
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
