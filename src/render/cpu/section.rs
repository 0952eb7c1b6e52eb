//! Sections on the CPU, as `trace_section` in the shader: the exact method
//! on the part of the solid where `plane.side(p) <= 0`, and the cut face,
//! whose points are found by solving M(u, v, w) = p.

use super::tracer::{Scratch, Tracer};
use super::CpuRenderer;
use crate::geom::{solve3, DVec3, Plane, Ray};
use crate::render::shading::{Hit, SECTION_FACE};
use crate::tuning::exact_method::{CELL_MARGIN, CELL_REACH, CONVERGENCE, EDGE_TOLERANCE};

impl CpuRenderer {
    /// The nearest hit on the part of the solid where `plane.side(p) <= 0`,
    /// or on its cut face.
    pub(super) fn trace_cut(&self, ray: &Ray, plane: &Plane, scratch: &mut Scratch) -> Hit {
        let side = plane.side(ray.origin);
        let rate = plane.normal.dot(ray.dir);
        let t_plane = -side / rate;
        if side > 0.0 {
            if rate >= 0.0 {
                return Hit::MISS;
            }
            let mut cut = Hit::MISS;
            self.cut_face(&mut cut, plane, ray, t_plane, scratch);
            if cut.face == Some(SECTION_FACE) {
                return cut;
            }
            let mut hit = Tracer::trace_between(self, ray, (t_plane, 1e30), scratch);
            hit.iterations += cut.iterations;
            hit.solves += cut.solves;
            return hit;
        }
        let t_leave = if rate > 0.0 { t_plane } else { 1e30 };
        let mut hit = Tracer::trace_between(self, ray, (0.0, t_leave), scratch);
        if hit.face.is_none() && rate > 0.0 {
            self.cut_face(&mut hit, plane, ray, t_plane, scratch);
        }
        hit
    }

    /// The cut face at t, when the solid holds the point there.
    fn cut_face(&self, best: &mut Hit, plane: &Plane, ray: &Ray, t: f64, scratch: &mut Scratch) {
        let (found, steps) = self.interior_params(ray.at(t), scratch.values());
        best.iterations += steps;
        best.solves += 1;
        if let Some(params) = found {
            let n = plane.normal;
            best.t = t;
            best.face = Some(SECTION_FACE);
            best.normal = if n.dot(ray.dir) > 0.0 { -n } else { n };
            best.params = params;
        }
    }

    /// The parameters (scaled to [0, 1]) of a point of the solid at `p`, and
    /// the Newton steps taken: as `solid_params` in the shader.
    fn interior_params(&self, p: DVec3, scratch: &mut Vec<f64>) -> (Option<DVec3>, u32) {
        let lo = DVec3::from(self.ranges.map(|r| r.lo));
        let hi = DVec3::from(self.ranges.map(|r| r.hi));
        let n = self.interior_cells.map(|c| c as usize);
        let size = (hi - lo) / DVec3::from(n.map(|c| c as f64));
        let tolerance = CONVERGENCE * self.bounds.radius;
        let mut out = [0.0; 12];
        let mut eval = |x: DVec3, scratch: &mut Vec<f64>| {
            self.interior.eval_into(x.to_array(), scratch, &mut out);
            [0, 1, 2, 3].map(|k| DVec3::from_slice(&out[3 * k..3 * k + 3]))
        };
        let mut steps = 0;
        for c in 0..n[0] * n[1] * n[2] {
            let cell =
                DVec3::from([c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])].map(|i| i as f64));
            let cell_lo = lo + (cell - CELL_MARGIN) * size;
            let cell_hi = lo + (cell + 1.0 + CELL_MARGIN) * size;
            let mut x = lo + (cell + 0.5) * size;
            let [mut point, mut d_u, mut d_v, mut d_w] = eval(x, scratch);
            let reach = CELL_REACH
                * (d_u.length() * size.x + d_v.length() * size.y + d_w.length() * size.z);
            let miss = (point - p).length();
            if miss.is_nan() || miss > reach {
                continue;
            }
            for _ in 0..self.search.max_steps {
                steps += 1;
                let Some(step) = solve3([d_u, d_v, d_w], point - p) else {
                    break;
                };
                x = (x - step).clamp(cell_lo, cell_hi);
                [point, d_u, d_v, d_w] = eval(x, scratch);
                if (point - p).length() < tolerance {
                    let slack = EDGE_TOLERANCE * (hi - lo);
                    if x.cmpge(lo - slack).all() && x.cmple(hi + slack).all() {
                        let scaled = ((x - lo) / (hi - lo)).clamp(DVec3::ZERO, DVec3::ONE);
                        return (Some(scaled), steps);
                    }
                    break;
                }
            }
        }
        (None, steps)
    }
}
