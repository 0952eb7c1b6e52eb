//! Exact ray–solid intersection on the CPU, in f64.
//!
//! A segment N(t) = P + t (Q − P) meets the solid's boundary where one
//! parameter sits at an end of its range. For each of the six faces, Newton's
//! method solves M(a, b) − N(t) = 0 for the two free parameters and t, with
//! the exact Jacobian [∂M/∂a, ∂M/∂b, −(Q−P)] from the symbolic derivatives.

use crate::expr::{Param, Tape};
use crate::solid::{FaceId, Range, Solid};

pub type V3 = [f64; 3];

/// Free parameters may exceed their range by this fraction of its width and
/// still count as on the face, so that a ray through a shared edge is found
/// by both faces and no crack opens between them.
pub const EDGE_TOLERANCE: f64 = 1e-9;
/// Newton starts per free parameter: an n×n grid over the face finds the
/// several roots a curved face may have.
const START_GRID: usize = 3;
const MAX_STEPS: usize = 60;

/// One solution of a face system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    pub face: FaceId,
    /// u, v, w at the solution (the fixed one at its end).
    pub params: V3,
    /// Position along the segment: P at 0, Q at 1.
    pub t: f64,
    /// Whether the free parameters lie in their ranges.
    pub in_range: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Intersection {
    /// Every distinct solution, per face in the paper's order, nearest first.
    pub roots: Vec<Root>,
    /// Parts of the segment (t in [0, 1]) inside the solid, as [t_in, t_out].
    pub inside: Vec<[f64; 2]>,
}

impl Intersection {
    /// The solutions on the solid's boundary.
    pub fn hits(&self) -> impl Iterator<Item = &Root> {
        self.roots.iter().filter(|r| r.in_range)
    }
}

struct FaceTape {
    id: FaceId,
    value: f64,
    /// point, ∂/∂a, ∂/∂b: nine outputs.
    tape: Tape,
}

/// A solid prepared for repeated intersection: one tape per face, and one
/// for M with its full Jacobian (for point-inclusion tests).
pub struct Intersector {
    faces: Vec<FaceTape>,
    volume: Tape,
    ranges: [Range; 3],
}

impl Intersector {
    pub fn new(solid: &Solid) -> Intersector {
        let mut solid = solid.clone();
        let faces = solid
            .faces()
            .into_iter()
            .map(|f| FaceTape {
                id: f.id,
                value: f.value,
                tape: Tape::new(&solid.graph, &f.outputs()),
            })
            .collect();
        let jac = solid.jacobian();
        let mut outputs = solid.point.to_vec();
        outputs.extend(jac.iter().flatten());
        Intersector {
            faces,
            volume: Tape::new(&solid.graph, &outputs),
            ranges: solid.ranges,
        }
    }

    pub fn ranges(&self) -> [Range; 3] {
        self.ranges
    }

    fn in_range(&self, p: Param, x: f64) -> bool {
        let r = self.ranges[p as usize];
        let slack = EDGE_TOLERANCE * r.width();
        x >= r.lo - slack && x <= r.hi + slack
    }

    /// Solves all six face systems for the segment P→Q.
    pub fn intersect(&self, p: V3, q: V3) -> Intersection {
        let mut roots = Vec::new();
        for face in &self.faces {
            let mut found = self.face_roots(face, p, q);
            found.sort_by(|a, b| a.t.total_cmp(&b.t));
            roots.extend(found);
        }
        let inside = self.inside_intervals(&roots, p, q);
        Intersection { roots, inside }
    }

    fn face_roots(&self, face: &FaceTape, p: V3, q: V3) -> Vec<Root> {
        let d = sub(q, p);
        let [pa, pb] = face.id.free();
        let (ra, rb) = (self.ranges[pa as usize], self.ranges[pb as usize]);
        let scale = 1.0 + norm(p).max(norm(q));
        let mut scratch = Vec::new();
        let mut out = [0.0; 9];
        let mut eval = |a: f64, b: f64, out: &mut [f64; 9]| {
            let mut params = [0.0; 3];
            params[face.id.fixed as usize] = face.value;
            params[pa as usize] = a;
            params[pb as usize] = b;
            face.tape.eval_into(params, &mut scratch, out);
            params
        };
        let mut roots: Vec<Root> = Vec::new();
        for i in 0..START_GRID {
            for j in 0..START_GRID {
                let mut a = ra.lerp((i as f64 + 0.5) / START_GRID as f64);
                let mut b = rb.lerp((j as f64 + 0.5) / START_GRID as f64);
                eval(a, b, &mut out);
                // Start t at the point of the line nearest to M(a, b).
                let mut t =
                    dot(sub([out[0], out[1], out[2]], p), d) / dot(d, d).max(f64::MIN_POSITIVE);
                let mut converged = false;
                for _ in 0..MAX_STEPS {
                    eval(a, b, &mut out);
                    let f = [0, 1, 2].map(|k| out[k] - p[k] - t * d[k]);
                    let cols = [[out[3], out[4], out[5]], [out[6], out[7], out[8]], neg(d)];
                    let Some(step) = solve3(cols, neg(f)) else {
                        break;
                    };
                    if !step.iter().all(|s| s.is_finite()) {
                        break;
                    }
                    a += step[0];
                    b += step[1];
                    t += step[2];
                    if norm(step) <= 1e-14 * scale {
                        converged = true;
                        break;
                    }
                    if norm(f) <= 1e-13 * scale {
                        converged = true;
                    }
                }
                let params = eval(a, b, &mut out);
                let residual = norm([0, 1, 2].map(|k| out[k] - p[k] - t * d[k]));
                if !(converged || residual <= 1e-10 * scale) || !residual.is_finite() {
                    continue;
                }
                let duplicate = roots.iter().any(|r| {
                    (r.params[pa as usize] - a).abs() <= 1e-7 * ra.width()
                        && (r.params[pb as usize] - b).abs() <= 1e-7 * rb.width()
                        && (r.t - t).abs() <= 1e-9
                });
                if !duplicate {
                    roots.push(Root {
                        face: face.id,
                        params,
                        t,
                        in_range: self.in_range(pa, a) && self.in_range(pb, b),
                    });
                }
            }
        }
        roots
    }

    /// Splits [0, 1] at the boundary hits and keeps the pieces whose midpoint
    /// lies in the solid.
    fn inside_intervals(&self, roots: &[Root], p: V3, q: V3) -> Vec<[f64; 2]> {
        let mut cuts: Vec<f64> = roots
            .iter()
            .filter(|r| r.in_range && r.t > 0.0 && r.t < 1.0)
            .map(|r| r.t)
            .collect();
        cuts.push(0.0);
        cuts.push(1.0);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
        let mut inside: Vec<[f64; 2]> = Vec::new();
        for w in cuts.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            if !self.contains(lerp3(p, q, mid)) {
                continue;
            }
            match inside.last_mut() {
                Some(last) if last[1] == w[0] => last[1] = w[1],
                _ => inside.push([w[0], w[1]]),
            }
        }
        inside
    }

    /// Whether M(u, v, w) = x for some parameters in range.
    pub fn contains(&self, x: V3) -> bool {
        self.preimage(x).is_some()
    }

    /// Parameters in range with M(u, v, w) = x, if there are any: Newton
    /// from a grid of starts, each step kept inside the parameter box and shortened
    /// until the residual falls, so that no iterate leaves the domain the
    /// solid is defined on (acos(w) past w = 1). Membership is the residual
    /// |M − x| alone, relative to the size of x, whatever the ranges' widths.
    pub fn preimage(&self, x: V3) -> Option<V3> {
        let mut scratch = Vec::new();
        let mut out = [0.0; 12];
        let tolerance = 1e-10 * (1.0 + norm(x));
        let n = CONTAINS_GRID;
        let clamp =
            |params: V3| [0, 1, 2].map(|k| params[k].clamp(self.ranges[k].lo, self.ranges[k].hi));
        for s in 0..n * n * n {
            let idx = [s % n, (s / n) % n, s / (n * n)];
            let mut params =
                [0, 1, 2].map(|k| self.ranges[k].lerp((idx[k] as f64 + 0.5) / n as f64));
            self.volume.eval_into(params, &mut scratch, &mut out);
            let mut residual = norm([0, 1, 2].map(|k| out[k] - x[k]));
            for _ in 0..MAX_STEPS {
                if residual <= tolerance {
                    return Some(params);
                }
                let f = [0, 1, 2].map(|k| out[k] - x[k]);
                let cols = [
                    [out[3], out[4], out[5]],
                    [out[6], out[7], out[8]],
                    [out[9], out[10], out[11]],
                ];
                let Some(step) = solve3(cols, neg(f)).filter(|s| s.iter().all(|c| c.is_finite()))
                else {
                    break;
                };
                // Halve the step until the residual falls (or give up).
                let mut scale = 1.0;
                let improved = loop {
                    let next = clamp([0, 1, 2].map(|k| params[k] + scale * step[k]));
                    self.volume.eval_into(next, &mut scratch, &mut out);
                    let r = norm([0, 1, 2].map(|k| out[k] - x[k]));
                    if r < residual {
                        break Some((next, r));
                    }
                    scale *= 0.5;
                    if scale < 1e-6 {
                        break None;
                    }
                };
                let Some((next, r)) = improved else { break };
                params = next;
                residual = r;
            }
        }
        None
    }
}

/// Newton starts per parameter for [`Intersector::contains`].
const CONTAINS_GRID: usize = 4;

/// Solves [c0 c1 c2] x = rhs by Gaussian elimination with partial pivoting;
/// None when the matrix is singular to working precision.
pub fn solve3(cols: [V3; 3], rhs: V3) -> Option<V3> {
    let mut m = [[0.0; 4]; 3];
    for r in 0..3 {
        m[r] = [cols[0][r], cols[1][r], cols[2][r], rhs[r]];
    }
    let size = m
        .iter()
        .flat_map(|r| r[..3].iter())
        .fold(0.0f64, |a, &b| a.max(b.abs()));
    if size == 0.0 || size.is_nan() {
        return None;
    }
    for c in 0..3 {
        let pivot = (c..3).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[pivot][c].abs() <= 1e-12 * size {
            return None;
        }
        m.swap(c, pivot);
        let pivot_row = m[c];
        for row in m.iter_mut().skip(c + 1) {
            let f = row[c] / pivot_row[c];
            for (x, p) in row.iter_mut().zip(pivot_row).skip(c) {
                *x -= f * p;
            }
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|k| m[r][k] * x[k]).sum();
        x[r] = (m[r][3] - s) / m[r][r];
    }
    Some(x)
}

pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn neg(a: V3) -> V3 {
    [-a[0], -a[1], -a[2]]
}
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
pub fn lerp3(a: V3, b: V3, t: f64) -> V3 {
    [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]))
}
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn normalize(a: V3) -> V3 {
    // One division, not three: the renderers normalise per pixel.
    let inverse = 1.0 / norm(a);
    a.map(|c| c * inverse)
}
