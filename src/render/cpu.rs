//! The CPU renderer: the exact method of `shaders/exact.wgsl`, step for step,
//! in f64 over the symbolic core's tapes, one rayon task per image row. It
//! is the oracle the GPU is tested against, and the fallback without one.

use super::camera::{cross, Camera};
use super::shading::{shade, Hit};
use super::{Image, Progress, RenderOptions};
use crate::expr::Tape;
use crate::intersect::{dot, norm, sub, V3};
use crate::shader::exact_method::*;
use crate::solid::{Bounds, FaceId, Range, Solid};
use rayon::prelude::*;

struct FaceTape {
    id: FaceId,
    value: f64,
    tape: Tape,
}

/// A solid prepared for ray casting on the CPU.
pub struct CpuRenderer {
    faces: Vec<FaceTape>,
    ranges: [Range; 3],
    bounds: Bounds,
}

struct FaceEval {
    point: V3,
    d_a: V3,
    d_b: V3,
}

impl CpuRenderer {
    pub fn new(solid: &Solid) -> CpuRenderer {
        let mut solid = solid.clone();
        let faces = FaceId::ALL
            .iter()
            .map(|&id| {
                let face = solid.face(id);
                FaceTape {
                    id,
                    value: face.value,
                    tape: Tape::new(&solid.graph, &face.outputs()),
                }
            })
            .collect();
        CpuRenderer {
            faces,
            ranges: solid.ranges,
            bounds: solid.bounds(),
        }
    }

    pub fn render(&self, camera: &Camera, options: &RenderOptions, progress: &Progress) -> Image {
        let frame = camera.frame();
        let (w, h) = (camera.width as usize, camera.height as usize);
        let n = options.samples.max(1);
        let rows: Vec<Vec<u8>> = (0..h)
            .into_par_iter()
            .map(|r| {
                let mut scratch = Vec::new();
                let mut row = Vec::with_capacity(4 * w);
                for c in 0..w {
                    let mut sum = [0.0; 3];
                    for sy in 0..n {
                        for sx in 0..n {
                            let ox = (sx as f64 + 0.5) / n as f64 - 0.5;
                            let oy = (sy as f64 + 0.5) / n as f64 - 0.5;
                            let dir =
                                camera.direction(&frame, c as f64 + 0.5 + ox, r as f64 + 0.5 + oy);
                            let hit = self.trace(camera.eye, dir, &mut scratch);
                            let rgb = shade(&hit, &frame, options.shade, &options.style);
                            for k in 0..3 {
                                sum[k] += rgb[k];
                            }
                        }
                    }
                    let count = (n * n) as f64;
                    row.extend(sum.map(|s| super::to_byte(s / count)));
                    row.push(255);
                }
                progress.advance(1);
                row
            })
            .collect();
        Image {
            width: camera.width,
            height: camera.height,
            rgba: rows.concat(),
        }
    }

    fn eval(&self, face: &FaceTape, a: f64, b: f64, scratch: &mut Vec<f64>) -> FaceEval {
        let [pa, pb] = face.id.free();
        let mut params = [0.0; 3];
        params[face.id.fixed as usize] = face.value;
        params[pa as usize] = a;
        params[pb as usize] = b;
        let mut out = [0.0; 9];
        face.tape.eval_into(params, scratch, &mut out);
        FaceEval {
            point: [out[0], out[1], out[2]],
            d_a: [out[3], out[4], out[5]],
            d_b: [out[6], out[7], out[8]],
        }
    }

    /// Where the ray enters and leaves the bounding sphere.
    fn sphere_span(&self, origin: V3, dir: V3) -> Option<(f64, f64)> {
        let oc = sub(origin, self.bounds.center);
        let b = dot(oc, dir);
        let c = dot(oc, oc) - self.bounds.radius * self.bounds.radius;
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        Some(((-b - s).max(0.0), -b + s))
    }

    /// The nearest hit along the ray: as `trace` in `shaders/exact.wgsl`.
    pub fn trace(&self, origin: V3, dir: V3, scratch: &mut Vec<f64>) -> Hit {
        let mut best = Hit::MISS;
        let Some((t_near, _)) = self.sphere_span(origin, dir) else {
            return best;
        };
        let tolerance = CONVERGENCE * self.bounds.radius;
        let grid = START_GRID as usize;
        let neg_dir = dir.map(|c| -c);
        let mut iterations = 0;
        for (index, face) in self.faces.iter().enumerate() {
            let [pa, pb] = face.id.free();
            let (ra, rb) = (self.ranges[pa as usize], self.ranges[pb as usize]);
            for s in 0..grid * grid {
                let (ca, cb) = ((s % grid) as f64, (s / grid) as f64);
                let mut a = ra.lerp((ca + 0.5) / grid as f64);
                let mut b = rb.lerp((cb + 0.5) / grid as f64);
                let mut e = self.eval(face, a, b, scratch);
                let mut t = dot(sub(e.point, origin), dir);
                let mut converged = false;
                for _ in 0..MAX_STEPS {
                    iterations += 1;
                    let f = sub(e.point, ray_at(origin, dir, t));
                    let c12 = cross(e.d_b, neg_dir);
                    let det = dot(e.d_a, c12);
                    if det.abs() < SINGULAR || det.is_nan() {
                        break;
                    }
                    a -= dot(f, c12) / det;
                    b -= dot(e.d_a, cross(f, neg_dir)) / det;
                    t -= dot(e.d_a, cross(e.d_b, f)) / det;
                    e = self.eval(face, a, b, scratch);
                    if norm(sub(e.point, ray_at(origin, dir, t))) < tolerance {
                        converged = true;
                        break;
                    }
                }
                let within = |x: f64, r: Range| {
                    let slack = EDGE_TOLERANCE * r.width();
                    x >= r.lo - slack && x <= r.hi + slack
                };
                if converged && within(a, ra) && within(b, rb) && t >= t_near && t < best.t {
                    best.t = t;
                    best.face = Some(index);
                    best.normal = facing_normal(e.d_a, e.d_b, dir);
                }
            }
        }
        best.iterations = iterations;
        best
    }

    /// The bounding sphere the renderer clips rays to.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }
}

fn ray_at(origin: V3, dir: V3, t: f64) -> V3 {
    [0, 1, 2].map(|k| origin[k] + dir[k] * t)
}

/// ∂M/∂a × ∂M/∂b, unit length, turned toward the viewer; a degenerate point
/// (an apex, a collapsed edge) is lit as if it faced the viewer.
fn facing_normal(d_a: V3, d_b: V3, dir: V3) -> V3 {
    let n = cross(d_a, d_b);
    let len = norm(n);
    if len.is_nan() || len <= 1e-12 {
        return dir.map(|c| -c);
    }
    let n = n.map(|c| c / len);
    if dot(n, dir) > 0.0 {
        n.map(|c| -c)
    } else {
        n
    }
}
