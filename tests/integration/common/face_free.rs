//! A reference picture that knows nothing of faces, folds or trees: M over
//! its whole parameter box, sampled finely enough that no sample step moves
//! more than a quarter of a pixel, projected into the image, the nearest
//! near each pixel's centre.
//! What a renderer draws is checked against it (`wrong_pixels`).

use tpps::geom::DVec3;
use tpps::render::camera::Camera;
use tpps::render::shading::DEPTH_LOG2_SPAN;
use tpps::render::Image;

/// The most a sure cell spans, in pixels: the samples are this close, so
/// that some land within `NEAR_CENTRE` of each pixel's centre that the
/// solid covers.
const STEP: f64 = 0.25;
/// How far from a pixel's centre, in pixels, a sample counts for it.
const NEAR_CENTRE: f64 = 0.3;
/// Cells a side of the first grid over the parameter box.
const START: usize = 16;
/// Halvings of a first cell, at most (one parameter at a time): past them
/// a cell that still spans more than `STEP` (a steep or infinite
/// derivative) leaves the pixels it covers unchecked.
const MAX_LEVEL: u32 = 24;
/// Halvings, at most, of a cell where M is nowhere defined at its corners
/// (it may be defined inside; each halves all three parameters).
const MAX_UNDEFINED_LEVEL: u32 = 3;

/// The reference: per pixel (row by row) the nearest sample's distance from
/// the eye, None where no sample lands, and whether the pixel is unsure
/// (a cell too steep to sample finely enough covers it).
pub struct Reference {
    pub width: u32,
    pub height: u32,
    pub depth: Vec<Option<f64>>,
    pub unsure: Vec<bool>,
}

/// Samples `solid` for `camera`: cells of its parameter box halved until
/// their corners lie within `STEP` of one another, in the image and in
/// depth, each sure cell's corners and middle then taken as samples.
pub fn reference(solid: &tpps::solid::Solid, camera: &Camera) -> Reference {
    let tape = solid.point_tape();
    let ranges = solid.ranges();
    let frame = camera.frame();
    let (w, h) = (camera.width as usize, camera.height as usize);
    let mut out = Reference {
        width: camera.width,
        height: camera.height,
        depth: vec![None; w * h],
        unsure: vec![false; w * h],
    };
    let mut scratch = Vec::new();
    let mut value = [0.0; 3];
    let mut at = |p: [f64; 3], scratch: &mut Vec<f64>| {
        tape.eval_into(p, scratch, &mut value);
        DVec3::from(value)
    };
    // A pixel's width at the distance of `p` along the view.
    let pixel = |p: DVec3| (p - camera.eye).dot(frame.forward) / (camera.focal * h as f64);
    let record = |out: &mut Reference, p: DVec3| {
        let Some((x, y)) = camera.project_in(&frame, p) else {
            return;
        };
        if x < 0.0 || y < 0.0 || x >= w as f64 || y >= h as f64 {
            return;
        }
        // Near the pixel's centre only: what its centre's ray sees, not
        // what passes through a corner of it (an edge in front of a gap).
        if (x.fract() - 0.5).hypot(y.fract() - 0.5) > NEAR_CENTRE {
            return;
        }
        let cell = &mut out.depth[y as usize * w + x as usize];
        let d = (p - camera.eye).length();
        *cell = Some(cell.map_or(d, |e: f64| e.min(d)));
    };
    let mut cells: Vec<([f64; 3], [f64; 3], u32)> = Vec::new();
    for i in 0..START * START * START {
        let index = [i % START, (i / START) % START, i / (START * START)];
        let lo = std::array::from_fn(|k| ranges[k].lerp(index[k] as f64 / START as f64));
        let hi = std::array::from_fn(|k| ranges[k].lerp((index[k] + 1) as f64 / START as f64));
        cells.push((lo, hi, 0));
    }
    while let Some((lo, hi, level)) = cells.pop() {
        let corners: Vec<DVec3> = (0..8)
            .map(|c| {
                let p = std::array::from_fn(|k| if c >> k & 1 == 1 { hi[k] } else { lo[k] });
                at(p, &mut scratch)
            })
            .collect();
        let defined: Vec<DVec3> = corners.iter().copied().filter(|p| p.is_finite()).collect();
        let (min, max) = defined
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), p| {
                (a.min(*p), b.max(*p))
            });
        let fine = defined.len() == 8
            && defined
                .iter()
                .all(|p| (max - min).length() <= STEP * pixel(*p).max(0.0));
        let limit = match defined.is_empty() {
            true => MAX_UNDEFINED_LEVEL,
            false => MAX_LEVEL,
        };
        if !fine && level < limit {
            // Halved across the parameter that moves M the most (its four
            // edges' longest), all three where M is undefined at a corner.
            let reach = |k: usize| {
                (0..8)
                    .filter(|c| c >> k & 1 == 0)
                    .map(|c| corners[c].distance(corners[c | 1 << k]))
                    .fold(0.0, f64::max)
            };
            let axes: Vec<usize> = match defined.len() == 8 {
                true => vec![(0..3)
                    .max_by(|&a, &b| reach(a).total_cmp(&reach(b)))
                    .unwrap()],
                false => vec![0, 1, 2],
            };
            let mut parts = vec![(lo, hi)];
            for &k in &axes {
                parts = parts
                    .into_iter()
                    .flat_map(|(l, u)| {
                        let mid = 0.5 * (l[k] + u[k]);
                        let (mut low_hi, mut high_lo) = (u, l);
                        low_hi[k] = mid;
                        high_lo[k] = mid;
                        [(l, low_hi), (high_lo, u)]
                    })
                    .collect();
            }
            cells.extend(parts.into_iter().map(|(l, u)| (l, u, level + 1)));
            continue;
        }
        for p in &defined {
            record(&mut out, *p);
        }
        let middle = at(std::array::from_fn(|k| 0.5 * (lo[k] + hi[k])), &mut scratch);
        if middle.is_finite() {
            record(&mut out, middle);
        }
        if !fine && !defined.is_empty() {
            // Too steep to sample: the pixels its corners span (and one
            // around) are not checked.
            let spots: Vec<(f64, f64)> = defined
                .iter()
                .filter_map(|p| camera.project_in(&frame, *p))
                .collect();
            if spots.len() < defined.len() {
                continue;
            }
            let (x0, y0, x1, y1) = spots.iter().fold(
                (
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                ),
                |(a, b, c, d), &(x, y)| (a.min(x), b.min(y), c.max(x), d.max(y)),
            );
            let clip = |v: f64, n: usize| v.clamp(0.0, n as f64 - 1.0) as usize;
            for y in clip(y0 - 1.0, h)..=clip(y1 + 1.0, h) {
                for x in clip(x0 - 1.0, w)..=clip(x1 + 1.0, w) {
                    out.unsure[y * w + x] = true;
                }
            }
        }
    }
    out
}

/// Face (None on a miss) and distance from the eye of each pixel of a
/// `ShadeMode::Ids` image.
pub fn decoded(image: &Image) -> Vec<Option<(u8, f64)>> {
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

/// The pixels where `seen` (`decoded`) disagrees with the reference, away
/// from a band of `band` pixels around the reference's silhouettes and its
/// unsure pixels: a hit where no sample lands within the band (a speck), a
/// miss where samples land all round it (a hole), and a hit whose distance
/// lies outside the nearest samples' around it by more than 2% of the
/// radius and their spread (a face seen in place of the one before it).
pub fn wrong_pixels(
    reference: &Reference,
    seen: &[Option<(u8, f64)>],
    radius: f64,
    band: u32,
) -> Vec<(u32, u32, &'static str)> {
    let (w, h) = (reference.width, reference.height);
    let around = |c: u32, r: u32, b: u32| {
        let (c0, r0) = (c.saturating_sub(b), r.saturating_sub(b));
        let (c1, r1) = ((c + b).min(w - 1), (r + b).min(h - 1));
        (r0..=r1).flat_map(move |y| (c0..=c1).map(move |x| (y * w + x) as usize))
    };
    let mut wrong = Vec::new();
    for r in 0..h {
        for c in 0..w {
            if around(c, r, band).any(|k| reference.unsure[k]) {
                continue;
            }
            let wide: Vec<Option<f64>> = around(c, r, band).map(|k| reference.depth[k]).collect();
            let near: Vec<Option<f64>> = around(c, r, 1).map(|k| reference.depth[k]).collect();
            match seen[(r * w + c) as usize] {
                Some(_) if wide.iter().all(Option::is_none) => wrong.push((c, r, "speck")),
                None if wide.iter().all(Option::is_some) => wrong.push((c, r, "hole")),
                Some((_, t)) if near.iter().all(Option::is_some) => {
                    // A pixel's nearest sample need not be on its centre's
                    // ray: where the depth varies across the pixels around
                    // (waves seen edge-on), it varies as much within one.
                    let depths = near.iter().flatten();
                    let lo = depths.clone().copied().fold(f64::MAX, f64::min);
                    let hi = depths.copied().fold(f64::MIN, f64::max);
                    let slack = 0.02 * radius + (hi - lo);
                    if t < lo - slack || t > hi + slack {
                        wrong.push((c, r, "depth"));
                    }
                }
                _ => {}
            }
        }
    }
    wrong
}
