// ---------------------------------------------------------------------------
// tpps's method: Newton's method on each face with the exact Jacobian
// [dM/da, dM/db, -dir] from the symbolic derivatives, started from a grid of
// points over the face, keeping the nearest solution in range. Normals are
// exact: dM/da x dM/db at the hit.

struct FaceEval {
    point: vec3<f32>,
    d_a: vec3<f32>,
    d_b: vec3<f32>,
}

// Generated: the template of M on one surface (a face: its fixed
// parameter substituted) and its partials. The compiler makes one function
// from it per surface of the plan, `face_k`, in its place.
fn face_eval(a: f32, b: f32) -> FaceEval { return FaceEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0)); }

// Generated: one case per surface, `case k: { return face_k(a, b); }`, the
// last one the default; made from the template case here.
fn eval_face(face: u32, a: f32, b: f32) -> FaceEval {
    switch face {
        default: { return face_eval(a, b); }
    }
}

// The method's tuning, baked by the compiler from the same constants the CPU
// renderer uses (src/shader/mod.rs, `exact_method`).
override MAX_STEPS: u32;
// Newton gives up on a cell after this many steps in a row that want to
// leave it (the widened cell): its root, if any, is a neighbour's.
override PATIENCE: u32;
// Newton stays in its cell, widened by this fraction of the cell on each
// side, so a root on a cell border is found from either side.
override CELL_MARGIN: f32;
// A ray meets a face edge-on when |n · d| < GRAZING |n| (sin 22.5°: the
// normal turns by up to 45° across a cell). A cell met so at its centre or
// at its root is searched again in its four quarters.
override GRAZING: f32;
// A cell inside the solid (sections) holds points within CELL_REACH ·
// (|dM/du| du + |dM/dv| dv + |dM/dw| dw) of its centre: 0.5 for an affine
// cell, more for curvature. (Face cells have sampled bounds, `Surface::reach`.)
override CELL_REACH: f32;
// A hit's free parameters may exceed their range by this fraction of its
// width, so a ray through an edge shared by two faces finds one of them.
override EDGE_TOLERANCE: f32;
// Converged when |M(a, b) - ray(t)| < CONVERGENCE * RADIUS.
override CONVERGENCE: f32;
// A face Jacobian with |det| below this is singular: that start is dropped.
override SINGULAR: f32;
// A hit whose |dM/da x dM/db| times the face's parameter area is below
// SINGULAR_NORMAL * RADIUS^2 is at a singular point (a pole, an apex): its
// normal is taken NUDGE of the way to the face's centre.
override SINGULAR_NORMAL: f32;
override NUDGE: f32;

// Generated: how each surface is intersected, decided by the compiler from
// its symbolic derivatives (`plan::FaceKind`).
override KIND_PLANE: u32;
override KIND_BILINEAR: u32;
override KIND_CURVED: u32;
// One of two coinciding faces (a full turn of an angle): not boundary.
override KIND_SEAM: u32;
// No area (an edge, an apex, an axis): never hit.
override KIND_DEGENERATE: u32;
// In one plane, not affine: one ray–plane division, then Newton for the
// parameters of that point.
override KIND_FLAT: u32;
// Newton cells per side of a block (`plan::BLOCK_CELLS`).
override BLOCK_CELLS: u32;

// Solutions of one face: up to two (a bilinear patch), x y: a b, z: t,
// w: 1 when present.
struct FaceRoots {
    first: vec4<f32>,
    second: vec4<f32>,
    steps: u32,
    solves: u32,
}

// Cramer's rule on [c0, c1, c2] x = f; w is 0 when singular.
fn solve3(c0: vec3<f32>, c1: vec3<f32>, c2: vec3<f32>, f: vec3<f32>) -> vec4<f32> {
    let c12 = cross(c1, c2);
    let det = dot(c0, c12);
    if abs(det) < SINGULAR {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(dot(f, c12), dot(c0, cross(f, c2)), dot(c0, cross(c1, f)), det * det) / vec4<f32>(det, det, det, det * det);
}

// Whether `x` in the plane with normal `n` is inside the edge from `p` to
// `q` (the edge `edge` moved out by the edge tolerance) when the polygon
// winds anticlockwise about `n`. A collapsed edge (an apex) has every point
// inside: moved out, it would turn round.
fn inside_edge(edge: vec3<f32>, p: vec3<f32>, q: vec3<f32>, n: vec3<f32>, x: vec3<f32>) -> bool {
    return length(edge) <= 1e-6 * RADIUS || dot(x - p, cross(n, q - p)) >= 0.0;
}

// A convex polygon: the ray meets its plane in one division, and the point
// is on the face when it is inside every edge. Each edge is the line where
// the parameter across it exceeds its range by EDGE_TOLERANCE (straight on
// a bilinear face), so this keeps what the other paths' parameter test
// keeps. With the face known the corners are constants: per pixel there
// are only the dot products.
fn polygon_hit(best: ptr<function, Hit>, face: u32, box_: FaceBox, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    let p = box_points(face, box_, 12u);
    let n = cross(p[2] - p[0], p[3] - p[1]);
    let t = dot(n, p[0] - origin) / dot(n, dir);
    let x = origin + dir * t;
    let inside = inside_edge(p[1] - p[0], p[4], p[5], n, x)
        && inside_edge(p[2] - p[1], p[6], p[7], n, x)
        && inside_edge(p[3] - p[2], p[8], p[9], n, x)
        && inside_edge(p[0] - p[3], p[10], p[11], n, x);
    if inside && t >= t_near && t < (*best).t {
        hit_at(best, face, t, n, dir);
    }
}

// Spelled out: a local array left to its zero value becomes
// `(float3[12])0` in HLSL, which glslang's HLSL front end refuses.
const NO_BOX_POINTS = array<vec3<f32>, 12>(
    vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0),
    vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0),
    vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0),
);

// The points of a face's box that the closed forms read, the first `count`
// of BOX_POINTS, from one call of eval_face in a loop: a driver that inlines
// eval_face (lavapipe does) copies the solid once here, not once a point.
fn box_points(face: u32, box_: FaceBox, count: u32) -> array<vec3<f32>, 12> {
    var points = NO_BOX_POINTS;
    let out = EDGE_TOLERANCE * (box_.hi - box_.lo);
    for (var i = 0u; i < count; i++) {
        let at = BOX_POINTS[i];
        let ab = mix(box_.lo, box_.hi, at.xy) + out * at.zw;
        points[i] = eval_face(face, ab.x, ab.y).point;
    }
    return points;
}

// BOX_POINTS[i].xy picks lo (0) or hi (1) of each parameter, .zw moves the
// point by EDGE_TOLERANCE of the widths: the corners in winding order
// (lo, lo), (hi, lo), (hi, hi), (lo, hi), then for each edge in that order
// its two ends moved out of the box across it.
const BOX_POINTS = array<vec4<f32>, 12>(
    vec4<f32>(0.0, 0.0, 0.0, 0.0), vec4<f32>(1.0, 0.0, 0.0, 0.0),
    vec4<f32>(1.0, 1.0, 0.0, 0.0), vec4<f32>(0.0, 1.0, 0.0, 0.0),
    vec4<f32>(0.0, 0.0, 0.0, -1.0), vec4<f32>(1.0, 0.0, 0.0, -1.0),
    vec4<f32>(1.0, 0.0, 1.0, 0.0), vec4<f32>(1.0, 1.0, 1.0, 0.0),
    vec4<f32>(1.0, 1.0, 0.0, 1.0), vec4<f32>(0.0, 1.0, 0.0, 1.0),
    vec4<f32>(0.0, 1.0, -1.0, 0.0), vec4<f32>(0.0, 0.0, -1.0, 0.0),
);

// A bilinear patch M = P + s A + r B + s r C over s, r in [0, 1]: projected
// on two axes across the ray it is a quadratic in s.
fn bilinear_roots(face: u32, box_: FaceBox, origin: vec3<f32>, dir: vec3<f32>) -> FaceRoots {
    let corners = box_points(face, box_, 4u);
    let p00 = corners[0];
    let p10 = corners[1];
    let p11 = corners[2];
    let p01 = corners[3];
    let a = p10 - p00;
    let b = p01 - p00;
    let c = p11 - p10 - p01 + p00;
    let helper = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(dir.x) > 0.7);
    let e1 = normalize(cross(dir, helper));
    let e2 = cross(dir, e1);
    let o = p00 - origin;
    let k = vec4<f32>(dot(e1, o), dot(e1, a), dot(e1, b), dot(e1, c));
    let l = vec4<f32>(dot(e2, o), dot(e2, a), dot(e2, b), dot(e2, c));
    // (k0 + k1 s)(l2 + l3 s) - (l0 + l1 s)(k2 + k3 s) = 0
    let q2 = k.y * l.w - l.y * k.w;
    let q1 = k.x * l.w + k.y * l.z - l.x * k.w - l.y * k.z;
    let q0 = k.x * l.z - l.x * k.z;
    var s = vec2<f32>(0.0);
    var count = 0u;
    let scale = max(max(abs(q0), abs(q1)), abs(q2));
    if abs(q2) <= 1e-6 * scale {
        if abs(q1) > 0.0 {
            s.x = -q0 / q1;
            count = 1u;
        }
    } else {
        let disc = q1 * q1 - 4.0 * q2 * q0;
        if disc >= 0.0 {
            // The stable pair of roots.
            let q = -0.5 * (q1 + select(-sqrt(disc), sqrt(disc), q1 >= 0.0));
            s = vec2<f32>(q / q2, select(q0 / q, s.x, q == 0.0));
            count = select(2u, 1u, q == 0.0);
        }
    }
    var roots = FaceRoots(vec4<f32>(0.0), vec4<f32>(0.0), 1u, 1u);
    for (var i = 0u; i < count; i++) {
        let si = s[i];
        // r from the better-conditioned of the two equations.
        let dk = k.z + k.w * si;
        let dl = l.z + l.w * si;
        let r = select(-(l.x + l.y * si) / dl, -(k.x + k.y * si) / dk, abs(dk) >= abs(dl));
        let point = p00 + a * si + b * r + c * (si * r);
        let root = vec4<f32>(box_.lo + vec2<f32>(si, r) * (box_.hi - box_.lo), dot(point - origin, dir), 1.0);
        if i == 0u {
            roots.first = root;
        } else {
            roots.second = root;
        }
    }
    return roots;
}

// Whether `root` is on the face, in front and nearer than the best.
fn improves(best: ptr<function, Hit>, box_: FaceBox, root: vec4<f32>, t_near: f32) -> bool {
    let slack = EDGE_TOLERANCE * (box_.hi - box_.lo);
    let inside = all(root.xy >= box_.lo - slack) && all(root.xy <= box_.hi + slack);
    return root.w > 0.0 && inside && root.z >= t_near && root.z < (*best).t;
}

// Makes the point at `t` on `face`, with normal `n`, the best hit.
fn hit_at(best: ptr<function, Hit>, face: u32, t: f32, n: vec3<f32>, dir: vec3<f32>) {
    let len = length(n);
    // A degenerate point (an apex, a collapsed edge) has no tangent plane:
    // light it as if it faced the viewer.
    let unit = select(-dir, n / len, len > 1e-12);
    (*best).t = t;
    (*best).face = i32(face);
    (*best).normal = select(unit, -unit, dot(unit, dir) > 0.0);
}

// Whether `n`, ∂M/∂a × ∂M/∂b of `face` at a point, is small enough to be
// a singular point's of the parametrisation (a pole, an apex: the normal
// vanishes).
fn singular(face: u32, n: vec3<f32>) -> bool {
    let box_ = face_box(face);
    let area = (box_.hi.x - box_.lo.x) * (box_.hi.y - box_.lo.y);
    return !(length(n) * area >= SINGULAR_NORMAL * RADIUS * RADIUS);
}

// Makes `root` the best hit, with the exact normal there; at a singular
// point the normal NUDGE of the way to the face's centre, the limit of
// those around it. One eval_face call in a loop (a driver inlines each
// call site).
fn take(best: ptr<function, Hit>, face: u32, root: vec4<f32>, dir: vec3<f32>) {
    let box_ = face_box(face);
    var ab = root.xy;
    var n = vec3<f32>(0.0);
    for (var attempt = 0; attempt < 2; attempt++) {
        let e = eval_face(face, ab.x, ab.y);
        n = cross(e.d_a, e.d_b);
        if !singular(face, n) {
            break;
        }
        ab = mix(root.xy, 0.5 * (box_.lo + box_.hi), NUDGE);
    }
    hit_at(best, face, root.z, n, dir);
}

// Keeps `root` when it is on the face, in front and nearer than the best.
fn consider(best: ptr<function, Hit>, face: u32, box_: FaceBox, root: vec4<f32>, t_near: f32, dir: vec3<f32>) {
    if improves(best, box_, root, t_near) {
        take(best, face, root, dir);
    }
}

// Whether a face with normal n is within GRAZING of edge-on to the ray. A
// normal that is not a number (the face undefined or singular there) counts
// as edge-on: a cell's quarters are searched when its centre is no start.
fn edge_on(n: vec3<f32>, dir: vec3<f32>) -> bool {
    let c = dot(n, dir);
    return !(c * c >= GRAZING * GRAZING * dot(n, n));
}

// The cells of a surface a search visits: those in [first, last) of a grid
// of `cells` over the face, passing over `skip` (outside the range for
// none), with the largest reach of a cell, a block and a quarter of that
// grid.
struct CellGrid {
    cells: vec2<u32>,
    first: vec2<u32>,
    last: vec2<u32>,
    skip: vec2<u32>,
    reach: vec3<f32>,
}

// The whole grid of a surface's Newton cells.
fn newton_cells(surface: Surface) -> CellGrid {
    return CellGrid(surface.cells, vec2<u32>(0u), surface.cells, surface.cells, surface.reach);
}

// The stages of `curved_hit`'s search: what a pass does with its one face
// evaluation.
const STAGE_BLOCK: u32 = 0u;
const STAGE_CELL: u32 = 1u;
const STAGE_NEWTON: u32 = 2u;

// Newton in each cell of `grid` over the face, started at the cell's centre
// and kept inside the (widened) cell: every converged root is considered.
// Blocks of cells come first (unless the range is one block): a ray that passes clear of a block (by the
// block's sampled reach) skips its cells, one that passes clear of a cell
// skips its Newton. Newton gives up on a cell after PATIENCE steps in a row
// that want to leave it. A cell that the ray meets nearly edge-on (at its
// centre, or at the root found) is searched again in its four quarters,
// each from its own centre and kept inside it: near a tangency the ray may
// cross the cell twice, and Newton from a centre turned away from the ray
// finds one of the roots, or none.
// A flat face first meets the ray at its plane: then only the point's
// parameters are solved for (the plane's normal in place of the ray's
// direction), and a face whose plane is met behind the best hit is skipped.
//
// The search is one loop of passes, each with one face evaluation that
// tests a block, tests a cell or takes a Newton step. Software rasterisers
// run neighbouring pixels in lock-step: with nested loops a group pays for
// every cell where any of its pixels runs Newton, here only for its longest
// pixel. Like the other loops here it tests at its end, which software
// rasterisers also run faster.
fn curved_hit(best: ptr<function, Hit>, face: u32, box_: FaceBox, grid: CellGrid, t_near: f32, origin: vec3<f32>, dir: vec3<f32>, flat: bool) -> vec2<u32> {
    let tolerance = CONVERGENCE * RADIUS;
    let plane = SURFACES[face].plane;
    let span = grid.last - grid.first;
    let t_plane = (plane.w - dot(plane.xyz, origin)) / dot(plane.xyz, dir);
    if flat && !(t_plane >= t_near && t_plane < (*best).t) {
        return vec2<u32>(0u, span.x * span.y);
    }
    let x = origin + dir * t_plane;
    let third = select(-dir, plane.xyz, flat);
    let reach = grid.reach;
    let size = (box_.hi - box_.lo) / vec2<f32>(grid.cells);
    let blocks = (span + BLOCK_CELLS - 1u) / BLOCK_CELLS;
    // One block: its test would repeat the face's.
    let one_block = blocks.x * blocks.y == 1u;
    var stage = select(STAGE_BLOCK, STAGE_CELL, one_block);
    var b = 0u;
    var first = grid.first;
    var last = grid.last;
    var cell = grid.first;
    var ab = vec2<f32>(0.0);
    var cell_lo = vec2<f32>(0.0);
    var cell_hi = vec2<f32>(0.0);
    var t = 0.0;
    var k = 0u;
    var outward = 0u;
    var steps = 0u;
    var nearest = vec4<f32>(0.0);
    // Whether the cell's quarters are searched after it, and which is (0:
    // the cell itself; 1 to 4: a quarter), with its corner and size.
    var again = false;
    var quarter = 0u;
    var region_lo = vec2<f32>(0.0);
    var region_size = size;
    loop {
        if stage == STAGE_BLOCK {
            first = grid.first + vec2<u32>(b % blocks.x, b / blocks.x) * BLOCK_CELLS;
            last = min(first + BLOCK_CELLS, grid.last);
            ab = box_.lo + 0.5 * vec2<f32>(first + last) * size;
        } else if stage == STAGE_CELL {
            // The cell, or its quarter `quarter` - 1.
            let q = max(quarter, 1u) - 1u;
            let scale = select(1.0, 0.5, quarter > 0u);
            region_size = scale * size;
            region_lo = box_.lo + vec2<f32>(cell) * size + select(vec2<f32>(0.0), vec2<f32>(f32(q % 2u), f32(q / 2u)), quarter > 0u) * region_size;
            ab = region_lo + 0.5 * region_size;
        }
        let e = eval_face(face, ab.x, ab.y);
        var cell_done = false;
        if stage == STAGE_NEWTON {
            if length(e.point - (origin + dir * t)) < tolerance {
                // The normal waits for the end: one evaluation for the face.
                let root = vec4<f32>(ab, t, 1.0);
                if improves(best, box_, root, t_near) {
                    (*best).t = t;
                    nearest = root;
                }
                again = again || (!flat && edge_on(cross(e.d_a, e.d_b), dir));
                cell_done = true;
            } else {
                cell_done = k >= MAX_STEPS;
            }
        } else {
            // Whether the ray passes within reach of the point, in front of
            // the best hit; on a flat face, whether its point on the plane
            // does.
            let r = select(select(reach.x, reach.z, quarter > 0u), reach.y, stage == STAGE_BLOCK);
            let along = dot(e.point - origin, dir);
            let miss = select(length(e.point - (origin + dir * along)), length(e.point - x), flat);
            let near = miss <= r && (flat || along - r < (*best).t) && !(stage == STAGE_CELL && quarter == 0u && all(cell == grid.skip));
            if stage == STAGE_BLOCK {
                if near {
                    stage = STAGE_CELL;
                    cell = first;
                } else {
                    b += 1u;
                }
            } else if near {
                stage = STAGE_NEWTON;
                cell_lo = region_lo - CELL_MARGIN * region_size;
                cell_hi = region_lo + (1.0 + CELL_MARGIN) * region_size;
                t = select(along, t_plane, flat);
                k = 0u;
                outward = 0u;
                again = again || (!flat && edge_on(cross(e.d_a, e.d_b), dir));
            } else {
                cell_done = true;
            }
        }
        if stage == STAGE_NEWTON && !cell_done {
            steps += 1u;
            k += 1u;
            let step = solve3(e.d_a, e.d_b, third, e.point - (origin + dir * t));
            let wanted = ab - step.xy;
            let kept = clamp(wanted, cell_lo, cell_hi);
            let outside = any(wanted != kept);
            outward = select(0u, outward + 1u, outside);
            cell_done = step.w == 0.0 || outward >= PATIENCE;
            ab = kept;
            t = select(t - step.z, t_plane, flat);
        }
        if cell_done && again && quarter < 4u {
            // The next quarter's test.
            stage = STAGE_CELL;
            quarter += 1u;
        } else if cell_done {
            stage = STAGE_CELL;
            quarter = 0u;
            again = false;
            cell.x += 1u;
            if cell.x >= last.x {
                cell = vec2<u32>(first.x, cell.y + 1u);
                if cell.y >= last.y {
                    stage = STAGE_BLOCK;
                    b = select(b + 1u, blocks.x * blocks.y, one_block);
                }
            }
        }
        continuing {
            // A flat face has one point where the plane meets the ray: once
            // it is the best hit, the face is done.
            break if (stage == STAGE_BLOCK && b >= blocks.x * blocks.y) || (flat && (*best).t <= t_plane);
        }
    }
    if nearest.w > 0.0 {
        take(best, face, nearest, dir);
    }
    return vec2<u32>(steps, span.x * span.y);
}

// Whether a ray may meet surface `face` before the best hit: it meets its
// sphere, and enters it before the best hit.
fn reaches(best: ptr<function, Hit>, face: u32, origin: vec3<f32>, dir: vec3<f32>) -> bool {
    let sphere = SURFACES[face].sphere;
    let near = sphere_span(origin, dir, sphere.xyz, sphere.w);
    return near.x <= near.y && near.x < (*best).t;
}

// A plane face by its closed form.
fn plane_hit(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    polygon_hit(best, face, face_box(face), t_near, origin, dir);
    *work += vec2<u32>(1u);
}

// A bilinear face by its closed form.
fn bilinear_hit(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    let box_ = face_box(face);
    let roots = bilinear_roots(face, box_, origin, dir);
    *work += vec2<u32>(roots.steps, roots.solves);
    consider(best, face, box_, roots.first, t_near, dir);
    consider(best, face, box_, roots.second, t_near, dir);
}

// A curved or flat face by the search over the cells of `grid`.
fn search_hit(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, grid: CellGrid, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    *work += curved_hit(best, face, face_box(face), grid, t_near, origin, dir, SURFACES[face].kind == KIND_FLAT);
}

// A boundary face by its path, whichever it is (the proxies' resolve asks
// at an index that varies).
fn face_hit(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, grid: CellGrid, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    let kind = SURFACES[face].kind;
    if kind == KIND_CURVED || kind == KIND_FLAT {
        search_hit(best, work, face, grid, t_near, origin, dir);
    } else if kind == KIND_PLANE {
        plane_hit(best, work, face, t_near, origin, dir);
    } else {
        bilinear_hit(best, work, face, t_near, origin, dir);
    }
}

// The full search's face of each path, where the ray may reach it.
fn trace_plane(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    if reaches(best, face, origin, dir) {
        plane_hit(best, work, face, t_near, origin, dir);
    }
}

fn trace_bilinear(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    if reaches(best, face, origin, dir) {
        bilinear_hit(best, work, face, t_near, origin, dir);
    }
}

fn trace_search(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    if reaches(best, face, origin, dir) {
        search_hit(best, work, face, newton_cells(SURFACES[face]), t_near, origin, dir);
    }
}

// The boundary surfaces, those with closed forms (plane, bilinear) first:
// their hit culls the searches (curved, flat). Generated: the template
// calls here become one call per boundary surface, to its path's function
// with its own index in place of the 0u, in that order; a path no surface
// takes is called nowhere, and compaction drops it. (Calling one function
// that branches on the kind left every path in every call until a driver
// folded it: an inlining compiler, SwiftShader's, took minutes.)
fn trace_faces(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    trace_plane(best, work, 0u, t_near, origin, dir);
    trace_bilinear(best, work, 0u, t_near, origin, dir);
    trace_search(best, work, 0u, t_near, origin, dir);
}

// ---------------------------------------------------------------------------
// The fold surface of a folded map (`plan::fold`): where det J = 0 inside
// the parameter box the image turns back on itself, and its boundary there
// is no face. A ray meets the fold where M(x) = E + t d and det J(x) = 0;
// with t eliminated (the ray as two planes across it, t the point's
// distance along it) Newton solves three equations in u, v, w with the
// exact gradient of det J, from the centre of each cell of a grid over the
// region where the analysis found the fold. Every M(x) is a point of the
// image, so the nearest root on the faces and the fold is where the ray
// enters the image: nothing is trimmed.

struct FoldEval {
    point: vec3<f32>,
    d_u: vec3<f32>,
    d_v: vec3<f32>,
    d_w: vec3<f32>,
    // xyz: the gradient of det J along u, v, w; w: det J.
    det: vec4<f32>,
}

// Generated: M, its Jacobian, and det J with its gradient, from the solid's
// second derivatives.
fn fold_eval(u: f32, v: f32, w: f32) -> FoldEval { return FoldEval(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec4<f32>(0.0)); }

// A Newton cell of the fold: its part of the parameter box, and the sphere
// around its image (xyz: centre, w: radius).
struct FoldCell {
    lo: vec3<f32>,
    hi: vec3<f32>,
    sphere: vec4<f32>,
}

// Generated: `case k` returns the fold's cell k, the last case the default
// (the template case here).
fn fold_cell(k: u32) -> FoldCell {
    switch k {
        default: { return FoldCell(vec3<f32>(0.0), vec3<f32>(0.0), vec4<f32>(0.0)); }
    }
}

// Generated: how many cells the fold has.
override FOLD_CELL_COUNT: u32;

// The fold's normal: J's left null vector, the longest row of J's
// adjugate (the cross products of J's columns, all parallel to it where J
// has rank 2).
fn fold_normal(e: FoldEval) -> vec3<f32> {
    let a = cross(e.d_v, e.d_w);
    let b = cross(e.d_w, e.d_u);
    let c = cross(e.d_u, e.d_v);
    let ab = select(b, a, dot(a, a) >= dot(b, b));
    return select(c, ab, dot(ab, ab) >= dot(c, c));
}

// What Newton found in a region of the fold: `found` when it converged,
// with u, v, w in xyz and t in w of `root` and the fold's normal there;
// `edge_on_centre` when the ray meets the fold nearly edge-on at the
// region's centre (J's near-null direction there).
struct FoldRoot {
    root: vec4<f32>,
    normal: vec3<f32>,
    found: bool,
    edge_on_centre: bool,
}

// Newton from the centre of the region [lo, hi], kept inside the widened
// region; e1 and e2 are unit directions across the ray. Converged when M
// is within the tolerance of the ray and det J within CONVERGENCE of its
// change across the parameter box from 0 (across the region it would be
// near one f32 step of a parameter). The det J row is scaled to the
// length of the other two (the step is the same; the singular test then
// does not depend on the solid's size). One fold_eval call, in the loop.
fn fold_newton(lo: vec3<f32>, hi: vec3<f32>, origin: vec3<f32>, dir: vec3<f32>, e1: vec3<f32>, e2: vec3<f32>, steps: ptr<function, u32>) -> FoldRoot {
    let size = hi - lo;
    let cell_lo = lo - CELL_MARGIN * size;
    let cell_hi = hi + CELL_MARGIN * size;
    let widths = vec3<f32>(U_HI - U_LO, V_HI - V_LO, W_HI - W_LO);
    let tolerance = CONVERGENCE * RADIUS;
    var result = FoldRoot(vec4<f32>(0.0), vec3<f32>(0.0), false, false);
    var x = 0.5 * (lo + hi);
    var outward = 0u;
    for (var k = 0u; k <= MAX_STEPS; k++) {
        let e = fold_eval(x.x, x.y, x.z);
        let t = dot(e.point - origin, dir);
        if k == 0u {
            result.edge_on_centre = edge_on(fold_normal(e), dir);
        } else if length(e.point - (origin + dir * t)) < tolerance && abs(e.det.w) <= CONVERGENCE * dot(abs(e.det.xyz), widths) {
            result.root = vec4<f32>(x, t);
            result.normal = fold_normal(e);
            result.found = true;
            break;
        }
        if k == MAX_STEPS {
            break;
        }
        *steps += 1u;
        let gap = e.point - origin;
        let r1 = vec3<f32>(dot(e1, e.d_u), dot(e1, e.d_v), dot(e1, e.d_w));
        let r2 = vec3<f32>(dot(e2, e.d_u), dot(e2, e.d_v), dot(e2, e.d_w));
        let gradient = length(e.det.xyz);
        let scale = select(0.0, (length(r1) + length(r2)) / gradient, gradient > 0.0);
        let r3 = e.det.xyz * scale;
        let step = solve3(vec3<f32>(r1.x, r2.x, r3.x), vec3<f32>(r1.y, r2.y, r3.y), vec3<f32>(r1.z, r2.z, r3.z), vec3<f32>(dot(e1, gap), dot(e2, gap), e.det.w * scale));
        // A step that is not a number (M undefined there) ends the search,
        // as on the CPU.
        let finite = all(step.xyz == step.xyz) && all(abs(step.xyz) <= vec3<f32>(3.4e38));
        let wanted = x - step.xyz;
        let kept = clamp(wanted, cell_lo, cell_hi);
        outward = select(0u, outward + 1u, any(wanted != kept));
        if step.w == 0.0 || !finite || outward >= PATIENCE {
            break;
        }
        x = kept;
    }
    return result;
}

// The fold, whose hits are face `face`: each cell whose sphere the ray
// enters before the best hit is searched from its centre, and again in its
// eighths when the ray meets the fold nearly edge-on (at the centre or at
// the root), as a face cell's quarters are. A root counts when it is in the
// parameter box (within the edge tolerance), in front and nearer than the
// best. Generated: called only where the solid folds.
fn trace_folds(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    var steps = 0u;
    for (var k = 0u; k < FOLD_CELL_COUNT; k++) {
        let cell = fold_cell(k);
        let near = sphere_span(origin, dir, cell.sphere.xyz, cell.sphere.w);
        if near.x > near.y || near.x >= (*best).t || near.y < t_near {
            continue;
        }
        fold_cell_hit(best, face, cell, t_near, origin, dir, &steps);
    }
    *work += vec2<u32>(steps, FOLD_CELL_COUNT);
}

// One cell of the fold: Newton from its centre, and again in its eighths
// when the ray meets the fold nearly edge-on (at the centre or at the
// root); a root counts when it is in the parameter box (within the edge
// tolerance), in front and nearer than the best.
fn fold_cell_hit(best: ptr<function, Hit>, face: u32, cell: FoldCell, t_near: f32, origin: vec3<f32>, dir: vec3<f32>, steps: ptr<function, u32>) {
    let helper = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(dir.x) > 0.7);
    let e1 = normalize(cross(dir, helper));
    let e2 = cross(dir, e1);
    let box_lo = vec3<f32>(U_LO, V_LO, W_LO);
    let box_hi = vec3<f32>(U_HI, V_HI, W_HI);
    let slack = EDGE_TOLERANCE * (box_hi - box_lo);
    // The cell (part 0), then its eighths.
    for (var part = 0u; part < 9u; part++) {
        var lo = cell.lo;
        var hi = cell.hi;
        if part > 0u {
            let q = part - 1u;
            let half = 0.5 * (cell.hi - cell.lo);
            lo = cell.lo + vec3<f32>(f32(q & 1u), f32((q >> 1u) & 1u), f32(q >> 2u)) * half;
            hi = lo + half;
        }
        let found = fold_newton(lo, hi, origin, dir, e1, e2, steps);
        let root = found.root;
        let inside = all(root.xyz >= box_lo - slack) && all(root.xyz <= box_hi + slack);
        if found.found && inside && root.w >= t_near && root.w < (*best).t {
            hit_at(best, face, root.w, found.normal, dir);
        }
        let again = found.edge_on_centre || (found.found && edge_on(found.normal, dir));
        if part == 0u && !again {
            break;
        }
    }
}

fn trace_exact(origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    return trace_between(origin, dir, 0.0, 1e30);
}

// The nearest hit with t in [t_lo, t_hi).
fn trace_between(origin: vec3<f32>, dir: vec3<f32>, t_lo: f32, t_hi: f32) -> Hit {
    var best = no_hit();
    best.t = t_hi;
    let sphere = sphere_span(origin, dir, vec3<f32>(CENTER_X, CENTER_Y, CENTER_Z), RADIUS);
    let span = vec2<f32>(max(sphere.x, t_lo), sphere.y);
    if span.x > span.y || span.x >= t_hi {
        return no_hit();
    }
    // Steps and solves.
    var work = vec2<u32>(0u);
    trace_faces(&best, &work, span.x, origin, dir);
    trace_folds(&best, &work, 0u, span.x, origin, dir);
    best.iterations = work.x;
    best.solves = work.y;
    return best;
}

