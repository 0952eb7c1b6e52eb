// tpps's method: Newton's method on each face with the exact Jacobian
// [dM/da, dM/db, -dir] from the symbolic derivatives, started from a grid of
// points over the face, keeping the nearest solution in range. Normals are
// exact: dM/da x dM/db at the hit.

struct FaceEval {
    point: vec3<f32>,
    d_a: vec3<f32>,
    d_b: vec3<f32>,
}

// Generated: M on face k (fixed parameter substituted) and its partials.
fn face_0(a: f32, b: f32) -> FaceEval { return FaceEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }
fn face_1(a: f32, b: f32) -> FaceEval { return FaceEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }
fn face_2(a: f32, b: f32) -> FaceEval { return FaceEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }
fn face_3(a: f32, b: f32) -> FaceEval { return FaceEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }
fn face_4(a: f32, b: f32) -> FaceEval { return FaceEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }
fn face_5(a: f32, b: f32) -> FaceEval { return FaceEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }

fn eval_face(face: u32, a: f32, b: f32) -> FaceEval {
    switch face {
        case 0u: { return face_0(a, b); }
        case 1u: { return face_1(a, b); }
        case 2u: { return face_2(a, b); }
        case 3u: { return face_3(a, b); }
        case 4u: { return face_4(a, b); }
        default: { return face_5(a, b); }
    }
}

// The method's tuning, baked by the compiler from the same constants the CPU
// renderer uses (src/shader/mod.rs, `exact_method`).
// Newton starts per free parameter.
override START_GRID: u32 = 3u;
override MAX_STEPS: u32 = 12u;
// A hit's free parameters may exceed their range by this fraction of its
// width, so a ray through an edge shared by two faces finds one of them.
override EDGE_TOLERANCE: f32 = 1e-4;
// Converged when |M(a, b) - ray(t)| < CONVERGENCE * RADIUS.
override CONVERGENCE: f32 = 1e-5;
// A face Jacobian with |det| below this is singular: that start is dropped.
override SINGULAR: f32 = 1e-20;

fn trace(origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    var best = no_hit();
    let span = sphere_span(origin, dir);
    if span.x > span.y {
        return best;
    }
    let tolerance = CONVERGENCE * RADIUS;
    var iterations = 0u;
    for (var face = 0u; face < 6u; face++) {
        let free = free_params(face);
        let lo = vec2<f32>(param_lo(free.x), param_lo(free.y));
        let hi = vec2<f32>(param_hi(free.x), param_hi(free.y));
        let slack = EDGE_TOLERANCE * (hi - lo);
        for (var s = 0u; s < START_GRID * START_GRID; s++) {
            let cell = vec2<f32>(f32(s % START_GRID), f32(s / START_GRID));
            var ab = lo + (cell + 0.5) / f32(START_GRID) * (hi - lo);
            var e = eval_face(face, ab.x, ab.y);
            var t = dot(e.point - origin, dir);
            var converged = false;
            for (var k = 0u; k < MAX_STEPS; k++) {
                iterations += 1u;
                let f = e.point - (origin + dir * t);
                // Cramer's rule on [d_a, d_b, -dir] x = f.
                let c12 = cross(e.d_b, -dir);
                let det = dot(e.d_a, c12);
                if abs(det) < SINGULAR {
                    break;
                }
                let step = vec3<f32>(
                    dot(f, c12),
                    dot(e.d_a, cross(f, -dir)),
                    dot(e.d_a, cross(e.d_b, f)),
                ) / det;
                ab -= step.xy;
                t -= step.z;
                e = eval_face(face, ab.x, ab.y);
                if length(e.point - (origin + dir * t)) < tolerance {
                    converged = true;
                    break;
                }
            }
            let inside = all(ab >= lo - slack) && all(ab <= hi + slack);
            if converged && inside && t >= span.x && t < best.t {
                var n = cross(e.d_a, e.d_b);
                let len = length(n);
                // A degenerate point (an apex, a collapsed edge) has no
                // tangent plane: light it as if it faced the viewer.
                n = select(-dir, n / len, len > 1e-12);
                best.t = t;
                best.face = i32(face);
                best.normal = select(n, -n, dot(n, dir) > 0.0);
            }
        }
    }
    best.iterations = iterations;
    return best;
}
