// ---------------------------------------------------------------------------
// The paper's method as its authors' shader does it, kept as the baseline:
// the Jacobian by central differences with DELTA, Newton from sigma0 = 0
// (the identity matrix when the first Jacobian is singular), stop when the
// step is shorter than DELTA or after 100 steps, keep solutions strictly
// inside (lo, hi) and t in (0, 1), and the normal from three extra distance
// evaluations with the eye moved by DELTA along the camera axes.

// Generated: the template of M on one surface, for the paper's
// Newton and for culling the exact method's cells.
fn face_point(a: f32, b: f32) -> vec3<f32> { return vec3<f32>(0.0); }

fn eval_face_point(face: u32, a: f32, b: f32) -> vec3<f32> {
    switch face {
        default: { return face_point(a, b); }
    }
}

// Overrides rather than consts so that the exact method's module, which
// never uses them, loses them in compaction.
override DELTA: f32;
override PAPER_MAX_STEPS: u32;

// F(sigma) = M(a, b) - (P (1 - t) + Q t), sigma = (a, b, t).
fn residual(face: u32, s: vec3<f32>, p: vec3<f32>, q: vec3<f32>) -> vec3<f32> {
    return eval_face_point(face, s.x, s.y) - (p * (1.0 - s.z) + q * s.z);
}

// The nearest solution of the six systems on the segment P->Q: x is t
// (1e30 on a miss), y the face, z the Newton steps taken.
fn segment_distance(p: vec3<f32>, q: vec3<f32>) -> vec3<f32> {
    var best = vec3<f32>(1e30, -1.0, 0.0);
    // Loops that test at their end, as in `curved_hit`, so that both methods
    // are measured with the same loop shape.
    var face = 0u;
    loop {
        var s = vec3<f32>(0.0);
        var k = 0u;
        loop {
            best.z += 1.0;
            let f = residual(face, s, p, q);
            let dx = vec3<f32>(DELTA, 0.0, 0.0);
            let dy = vec3<f32>(0.0, DELTA, 0.0);
            let dz = vec3<f32>(0.0, 0.0, DELTA);
            var j = mat3x3<f32>(
                (residual(face, s + dx, p, q) - residual(face, s - dx, p, q)) / (2.0 * DELTA),
                (residual(face, s + dy, p, q) - residual(face, s - dy, p, q)) / (2.0 * DELTA),
                (residual(face, s + dz, p, q) - residual(face, s - dz, p, q)) / (2.0 * DELTA),
            );
            if k == 0u && determinant(j) == 0.0 {
                j = mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
            }
            let step = inverse3(j) * f;
            s -= step;
            if length(step) < DELTA || any(s != s) {
                break;
            }
            continuing {
                k += 1u;
                break if k >= PAPER_MAX_STEPS;
            }
        }
        let box_ = face_box(face);
        let inside = all(s.xy > box_.lo) && all(s.xy < box_.hi)
            && s.z > 0.0 && s.z < 1.0;
        if inside && s.z < best.x {
            best.x = s.z;
            best.y = f32(face);
        }
        continuing {
            face += 1u;
            break if face >= SURFACE_COUNT;
        }
    }
    return best;
}

fn inverse3(m: mat3x3<f32>) -> mat3x3<f32> {
    let det = determinant(m);
    let a = m[0];
    let b = m[1];
    let c = m[2];
    let inv = transpose(mat3x3<f32>(cross(b, c), cross(c, a), cross(a, b)));
    return inv * (1.0 / det);
}

fn trace_paper(origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    var hit = no_hit();
    // The segment's far end: past the bounding sphere.
    let d_max = length(origin - vec3<f32>(CENTER_X, CENTER_Y, CENTER_Z)) + RADIUS;
    let q = origin + dir * d_max;
    let here = segment_distance(origin, q);
    hit.iterations = u32(here.z);
    hit.solves = SURFACE_COUNT;
    if here.y < 0.0 {
        return hit;
    }
    let delta = here.x * d_max;
    let di = segment_distance(origin + camera.right.xyz * DELTA, q);
    let dj = segment_distance(origin + camera.up.xyz * DELTA, q);
    let dk = segment_distance(origin + camera.forward.xyz * DELTA, q);
    hit.iterations += u32(di.z + dj.z + dk.z);
    hit.solves += 3u * SURFACE_COUNT;
    let d = vec3<f32>(di.x * d_max - delta, dj.x * d_max - delta, dk.x * d_max - delta);
    let world = -(camera.right.xyz * d.x + camera.up.xyz * d.y + camera.forward.xyz * d.z);
    var n = normalize(world);
    n = select(n, -n, dot(n, dir) > 0.0);
    hit.t = delta;
    hit.face = i32(here.y);
    hit.normal = select(n, -dir, any(n != n));
    return hit;
}

