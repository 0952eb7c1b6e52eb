// ---------------------------------------------------------------------------
// Sections: the exact method on the part of the solid where
// n · p <= d (camera.section), and the cut face, whose points are found by
// solving M(u, v, w) = p with the exact 3×3 Jacobian.

struct SolidEval {
    point: vec3<f32>,
    d_u: vec3<f32>,
    d_v: vec3<f32>,
    d_w: vec3<f32>,
}

// Generated (for sections): M and its partials along u, v, w.
fn solid_eval(u: f32, v: f32, w: f32) -> SolidEval { return SolidEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }

// Newton cells along u, v, w for points inside the solid.
override SECTION_NU: u32;
override SECTION_NV: u32;
override SECTION_NW: u32;

// Parameters (xyz, scaled to [0, 1]) of a point of the solid at `p`, w: 1
// when there is one; the Newton steps in `steps`. As `curved_hit`, in 3D:
// Newton from the centre of each cell of a grid over the parameter box,
// kept in the widened cell, cells too far from `p` skipped.
fn solid_params(p: vec3<f32>, steps: ptr<function, u32>) -> vec4<f32> {
    let lo = vec3<f32>(U_LO, V_LO, W_LO);
    let hi = vec3<f32>(U_HI, V_HI, W_HI);
    let cells = vec3<u32>(SECTION_NU, SECTION_NV, SECTION_NW);
    let size = (hi - lo) / vec3<f32>(cells);
    let slack = EDGE_TOLERANCE * (hi - lo);
    let tolerance = CONVERGENCE * RADIUS;
    var c = 0u;
    loop {
        let cell = vec3<f32>(f32(c % cells.x), f32((c / cells.x) % cells.y), f32(c / (cells.x * cells.y)));
        let cell_lo = lo + (cell - CELL_MARGIN) * size;
        let cell_hi = lo + (cell + 1.0 + CELL_MARGIN) * size;
        var x = lo + (cell + 0.5) * size;
        var e = solid_eval(x.x, x.y, x.z);
        let reach = CELL_REACH * (length(e.d_u) * size.x + length(e.d_v) * size.y + length(e.d_w) * size.z);
        if length(e.point - p) <= reach {
            var k = 0u;
            loop {
                *steps += 1u;
                let step = solve3(e.d_u, e.d_v, e.d_w, e.point - p);
                if step.w == 0.0 {
                    break;
                }
                x = clamp(x - step.xyz, cell_lo, cell_hi);
                e = solid_eval(x.x, x.y, x.z);
                if length(e.point - p) < tolerance {
                    if all(x >= lo - slack) && all(x <= hi + slack) {
                        return vec4<f32>(clamp((x - lo) / (hi - lo), vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
                    }
                    break;
                }
                continuing {
                    k += 1u;
                    break if k >= MAX_STEPS;
                }
            }
        }
        continuing {
            c += 1u;
            break if c >= cells.x * cells.y * cells.z;
        }
    }
    return vec4<f32>(0.0);
}

// The cut face at t, when the solid holds the point there.
fn cut_face(best: ptr<function, Hit>, origin: vec3<f32>, dir: vec3<f32>, t: f32) {
    var steps = 0u;
    let found = solid_params(origin + dir * t, &steps);
    (*best).iterations += steps;
    (*best).solves += 1u;
    if found.w > 0.0 {
        let n = camera.section.xyz;
        (*best).t = t;
        (*best).face = SECTION_FACE;
        (*best).normal = select(n, -n, dot(n, dir) > 0.0);
        (*best).params = found.xyz;
    }
}

fn trace_section(origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    // The span of the ray on the kept side, searched by one call (each call
    // is a copy of the whole search where a compiler inlines).
    var t_lo = 0.0;
    var t_hi = 1e30;
    var t_plane = 0.0;
    var before = no_hit();
    var cut_after = false;
    if camera.mode.z != 0u {
        let n = camera.section.xyz;
        // Positive: the eye is on the side cut away.
        let side = dot(n, origin) - camera.section.w;
        let rate = dot(n, dir);
        t_plane = -side / rate;
        if side > 0.0 {
            // Nothing before the ray enters the kept side; there, the cut
            // face if the solid holds that point, else the boundary beyond.
            if rate >= 0.0 {
                return no_hit();
            }
            cut_face(&before, origin, dir, t_plane);
            if before.face == SECTION_FACE {
                return before;
            }
            t_lo = t_plane;
        } else if rate > 0.0 {
            // The boundary before the ray leaves the kept side, else the
            // cut face where it leaves.
            t_hi = t_plane;
            cut_after = true;
        }
    }
    var hit = trace_between(origin, dir, t_lo, t_hi);
    hit.iterations += before.iterations;
    hit.solves += before.solves;
    if hit.face < 0 && cut_after {
        cut_face(&hit, origin, dir, t_plane);
    }
    return hit;
}

