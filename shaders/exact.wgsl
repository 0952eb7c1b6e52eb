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
// Generated: the largest magnitude of a tree's bounds
// (`shader::tree::BOUND_LIMIT`).
override BOUND_LIMIT: f32;

// Solutions of one face: up to two (a bilinear patch), x y: a b, z: t,
// w: 1 when present.
struct FaceRoots {
    first: vec4<f32>,
    second: vec4<f32>,
    steps: u32,
    solves: u32,
}

// Two unit directions across the unit ray direction `dir` (the columns),
// as `geom::across`: the ray as the two planes through it that they are
// the normals of.
fn across(dir: vec3<f32>) -> mat2x3<f32> {
    let helper = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(dir.x) > 0.7);
    let e1 = normalize(cross(dir, helper));
    return mat2x3<f32>(e1, cross(dir, e1));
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
    let planes = across(dir);
    let e1 = planes[0];
    let e2 = planes[1];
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

// The certified search over a surface's enclosure tree (`crate::search` is
// its f64 oracle; `shader::tree` packs the trees). The ray is two planes
// across it, e1 and e2, so a root is a zero of G(a, b) = (e1 · (M - o),
// e2 · (M - o)). The tree is walked depth first by its nodes' bounds, the
// nearer half first, and a node the ray enters only beyond the best hit is
// passed over. In a leaf the Krawczyk test with the leaf's interval
// partials decides: no root in it (culled), exactly one (Newton kept in
// the box reaches it), at most one (G is one-to-one there: Newton from the
// middle, the leaf halved where it fails), or undecided: then the leaf is
// halved for this ray, each half's bounds the mean-value form about its
// middle with the leaf's partials (they hold on every part of the leaf),
// down to RAY_LEVELS halvings; past them, or where the leaf's bounds are
// not finite (a pole, a part where M is undefined), Newton runs from the
// box's middle, unproven. Every bound and residual is widened by F32_SLACK
// of its magnitudes, so f32 rounding culls no box that holds a root.

// One node of a tree (`shader::tree::TreeNode`).
struct TreeNode {
    // The box of (a, b) the bounds hold over.
    lo: vec2<f32>,
    hi: vec2<f32>,
    // M over the box; `first`: the index of its first half (the second
    // follows), 0 for a leaf.
    bounds_lo: vec3<f32>,
    first: u32,
    bounds_hi: vec3<f32>,
    // 1 where the bounds are finite and M is defined over the whole box.
    sound: u32,
    // M at the box's middle; `face`: the surface's index.
    point: vec3<f32>,
    face: u32,
    // dM/da and dM/db over the box.
    d_a_lo: vec3<f32>,
    d_a_hi: vec3<f32>,
    d_b_lo: vec3<f32>,
    d_b_hi: vec3<f32>,
}

// Every searched surface's tree, one after another; each surface's root is
// at its `Surface::tree`.
@group(0) @binding(2) var<storage, read> tree: array<TreeNode>;

// Generated: tuning's SHADER_RAY_LEVELS, the halvings a leaf takes for a
// ray, at most.
override RAY_LEVELS: u32;
// Newton steps of a VERDICT_UNIQUE box, at most.
override UNIQUE_STEPS: u32;
override F32_SLACK: f32;

// The search keeps two small stacks, for an array a shader indexes by a
// variable costs in proportion to its size on some GPUs (a ladder of
// selects over every element): the nodes waiting, each as its index and
// the bits of the t where the ray enters its bounds (no root in it is
// nearer); and the parts of one leaf its ray halving left waiting, each as
// its halvings and place along a and b (`part_box`). Their sizes: the
// roots of five surfaces waiting (six at most are searched, one taken),
// and a farther half waiting for each level of the path down the tree
// (the nearer is taken at once); a waiting half for each of a leaf's halvings,
// and the one taken (`shader::tree`'s tests check them against
// enclosure::MAX_LEVEL and the tuning's ray levels).
const NODE_STACK: u32 = 21u;
const PART_STACK: u32 = 9u;

// The stacks' start, spelled out as NO_BOX_POINTS is (HLSL's zero value
// of a local array is refused by glslang).
const NO_NODES = array<vec2<u32>, NODE_STACK>(
    vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u),
    vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u),
    vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u),
    vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u),
);
const NO_PARTS = array<vec2<u32>, PART_STACK>(
    vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u),
    vec2<u32>(0u), vec2<u32>(0u), vec2<u32>(0u),
);

// A part of a leaf: along a (x) and b (y), its halvings times 65536 plus
// its place among the 2^halvings parts.
fn part_levels(part: vec2<u32>) -> vec2<u32> {
    return part >> vec2<u32>(16u);
}

// The part's box in the leaf's box [lo, hi]: exact where the leaf's
// widths are (power-of-two fractions), and the same edge for two parts
// side by side, so that the parts cover the leaf.
fn part_box(part: vec2<u32>, lo: vec2<f32>, hi: vec2<f32>) -> vec4<f32> {
    let steps = vec2<f32>(vec2<u32>(1u) << part_levels(part));
    let place = vec2<f32>(part & vec2<u32>(0xffffu));
    let width = (hi - lo) / steps;
    return vec4<f32>(lo + width * place, lo + width * (place + 1.0));
}

// What the Krawczyk test says of a box.
const VERDICT_NONE: u32 = 0u;
const VERDICT_ONE: u32 = 1u;
const VERDICT_UNKNOWN: u32 = 2u;
// At most one root (G is one-to-one on the box), not proven to be reached.
const VERDICT_UNIQUE: u32 = 3u;

// An interval vector as its middle and radius.
struct Spread {
    mid: vec3<f32>,
    rad: vec3<f32>,
}

fn spread(lo: vec3<f32>, hi: vec3<f32>) -> Spread {
    return Spread(0.5 * (lo + hi), 0.5 * (hi - lo));
}

// p · x for an interval vector x, as a middle and radius (the radius
// widened by the rounding of the middle's sum).
fn spread_dot(p: vec3<f32>, x: Spread) -> vec2<f32> {
    let mid = dot(p, x.mid);
    return vec2<f32>(mid, dot(abs(p), x.rad) + F32_SLACK * dot(abs(p), abs(x.mid)));
}

// Where the ray enters and leaves the box [lo, hi] (`inv`: 1 / dir, each
// component at least 1 / BOUND_LIMIT); x > y on a miss.
fn box_span(lo: vec3<f32>, hi: vec3<f32>, origin: vec3<f32>, inv: vec3<f32>) -> vec2<f32> {
    let t0 = (lo - origin) * inv;
    let t1 = (hi - origin) * inv;
    let near = min(t0, t1);
    let far = max(t0, t1);
    return vec2<f32>(max(max(near.x, near.y), near.z), min(min(far.x, far.y), far.z));
}

// The Krawczyk test of G over a box of half-widths `h` about its middle,
// where G is `g` (within `r`) and J_G's columns have rows `ja` and `jb`
// (middle, radius each): VERDICT_NONE where G's mean-value bounds or K
// leave out 0 or the box, VERDICT_ONE where K lies strictly inside (one
// root, and the simplified Newton map x - Y G(x) keeps to the box), else
// VERDICT_UNIQUE where J_G's interval determinant leaves out 0 (no matrix
// of the box's J_G is singular, so G is one-to-one on the box), else
// VERDICT_UNKNOWN. `y` gets Y, the inverse of J_G's middle.
fn krawczyk(g: vec2<f32>, r: f32, ja: array<vec2<f32>, 2>, jb: array<vec2<f32>, 2>, h: vec2<f32>, y: ptr<function, mat2x2<f32>>) -> u32 {
    for (var i = 0; i < 2; i++) {
        let reach = (abs(ja[i].x) + ja[i].y) * h.x + (abs(jb[i].x) + jb[i].y) * h.y;
        if abs(g[i]) - r > reach {
            return VERDICT_NONE;
        }
    }
    let m = mat2x2<f32>(ja[0].x, ja[1].x, jb[0].x, jb[1].x);
    let det = determinant(m);
    // det over the box as a middle and a radius: ja0 jb1 - jb0 ja1.
    let products = abs(ja[0].x) * jb[1].y + ja[0].y * (abs(jb[1].x) + jb[1].y) + abs(jb[0].x) * ja[1].y + jb[0].y * (abs(ja[1].x) + ja[1].y);
    let det_rad = products + F32_SLACK * (abs(ja[0].x * jb[1].x) + abs(jb[0].x * ja[1].x));
    let undecided = select(VERDICT_UNKNOWN, VERDICT_UNIQUE, abs(det) > det_rad);
    let scale = max(max(abs(ja[0].x), abs(ja[1].x)), max(abs(jb[0].x), abs(jb[1].x)));
    if !(abs(det) > 1e-6 * scale * scale) {
        return undecided;
    }
    *y = mat2x2<f32>(m[1].y, -m[0].y, -m[1].x, m[0].x) * (1.0 / det);
    let yr = transpose(*y);
    var proven = true;
    for (var i = 0; i < 2; i++) {
        // Row i of Y, and K - m's component i as a middle and a radius.
        let row = yr[i];
        let centre = -dot(row, g);
        var rad = (abs(row.x) + abs(row.y)) * r;
        let a = vec2<f32>(ja[0].x, ja[1].x);
        let b = vec2<f32>(jb[0].x, jb[1].x);
        let a_rad = vec2<f32>(ja[0].y, ja[1].y);
        let b_rad = vec2<f32>(jb[0].y, jb[1].y);
        let identity = vec2<f32>(f32(i == 0), f32(i == 1));
        rad += (abs(identity.x - dot(row, a)) + dot(abs(row), a_rad)) * h.x;
        rad += (abs(identity.y - dot(row, b)) + dot(abs(row), b_rad)) * h.y;
        rad += F32_SLACK * (abs(centre) + h[i]);
        if centre - rad > h[i] || centre + rad < -h[i] {
            return VERDICT_NONE;
        }
        proven = proven && abs(centre) + rad < h[i];
    }
    return select(undecided, VERDICT_ONE, proven);
}

// Pushes node `index` where the ray's `span` in its bounds meets
// [t_near, t_far).
fn push_node(stack: ptr<function, array<vec2<u32>, NODE_STACK>>, top: ptr<function, u32>, index: u32, span: vec2<f32>, t_far: f32, t_near: f32) {
    if span.x <= span.y && span.x < t_far && span.y >= t_near && *top < NODE_STACK {
        (*stack)[*top] = vec2<u32>(index, bitcast<u32>(span.x));
        *top += 1u;
    }
}

// Pushes `part`'s halves along a (`along_a`) or b, the lower on top where
// `lower_first`.
fn halve(stack: ptr<function, array<vec2<u32>, PART_STACK>>, top: ptr<function, u32>, part: vec2<u32>, along_a: bool, lower_first: bool) {
    // One more halving along the axis, the place doubled: the lower half.
    let axis = vec2<u32>(u32(along_a), u32(!along_a));
    let lower = part + axis * ((part & vec2<u32>(0xffffu)) + vec2<u32>(65536u));
    let upper = lower + axis;
    (*stack)[*top] = select(lower, upper, lower_first);
    (*stack)[*top + 1u] = select(upper, lower, lower_first);
    *top += 2u;
}

// What the test of a box says, and how the box is halved if it is.
struct Decision {
    verdict: u32,
    // Y where the verdict is VERDICT_ONE.
    y: mat2x2<f32>,
    // Whether the box may be halved for the ray (sound, above the floor),
    // along a or b, the lower half first.
    halvable: bool,
    along_a: bool,
    lower_first: bool,
}

// The test of the box [lo, hi], a part of `node`'s made by `depth`
// halvings, with `point` M at its middle: its bounds are its middle's
// point and the leaf's partials (the mean-value form), and it is culled
// where the ray meets them only outside [t_near, t_far).
fn decide(node: TreeNode, lo: vec2<f32>, hi: vec2<f32>, depth: u32, point: vec3<f32>, planes: mat2x3<f32>, origin: vec3<f32>, inv: vec3<f32>, t_near: f32, t_far: f32) -> Decision {
    var d = Decision(VERDICT_UNKNOWN, mat2x2<f32>(), false, false, false);
    let h = 0.5 * (hi - lo);
    let d_a = spread(node.d_a_lo, node.d_a_hi);
    let d_b = spread(node.d_b_lo, node.d_b_hi);
    let sound = node.sound != 0u;
    let reach = (abs(d_a.mid) + d_a.rad) * h.x + (abs(d_b.mid) + d_b.rad) * h.y + F32_SLACK * (abs(point) + RADIUS);
    let span = box_span(point - reach, point + reach, origin, inv);
    if sound && !(span.x <= span.y && span.x < t_far && span.y >= t_near) {
        d.verdict = VERDICT_NONE;
        return d;
    }
    let gap = point - origin;
    let g = vec2<f32>(dot(planes[0], gap), dot(planes[1], gap));
    let r = F32_SLACK * (length(origin) + RADIUS + length(point));
    let ja = array<vec2<f32>, 2>(spread_dot(planes[0], d_a), spread_dot(planes[1], d_a));
    let jb = array<vec2<f32>, 2>(spread_dot(planes[0], d_b), spread_dot(planes[1], d_b));
    var y = mat2x2<f32>();
    if sound {
        d.verdict = krawczyk(g, r, ja, jb, h, &y);
    }
    d.y = y;
    // Halved along the parameter its bounds stretch along; the half nearer
    // the ray's point on the box on top (the lower where the step towards
    // G = 0 goes down G's slope along the axis).
    d.halvable = sound && depth < RAY_LEVELS;
    d.along_a = (length(d_a.mid) + length(d_a.rad)) * h.x >= (length(d_b.mid) + length(d_b.rad)) * h.y;
    let slope = select(vec2<f32>(ja[0].x, ja[1].x), vec2<f32>(jb[0].x, jb[1].x), !d.along_a);
    d.lower_first = !(dot(slope, g) > 0.0);
    return d;
}

// The nearest root of the searched surfaces before `end` in front of the
// best hit, over their trees: it becomes the best hit. Its Newton steps
// and boxes.
//
// A round takes the next box: down the trees, by the nodes' bounds alone,
// to the next leaf the ray enters before the best hit, or the next part
// of a leaf the ray's halving left waiting. The box is tested (`decide`),
// from M at its middle: excluded; or halved for the ray where undecided
// (the leaf's partials hold over the halves, so no half is proven where
// the leaf is not: halving narrows down where a root may be, to Newton at
// RAY_LEVELS halvings); or solved by Newton from its middle, proven, or
// where G is one-to-one (VERDICT_UNIQUE) halved if Newton fails. Every
// surface's tree is walked in the one loop, and the loops are small and
// apart: a GPU that runs neighbouring pixels in step (a software one runs
// every branch, and a loop's body at least once) pays for few evaluations
// of M, and for one search a ray, not one a surface.
fn tree_hit(best: ptr<function, Hit>, end: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) -> vec2<u32> {
    let planes = across(dir);
    let tiny = 1.0 / BOUND_LIMIT;
    let inv = 1.0 / select(max(dir, vec3<f32>(tiny)), min(dir, vec3<f32>(-tiny)), dir < vec3<f32>(0.0));
    let tolerance = CONVERGENCE * RADIUS;
    var nodes = NO_NODES;
    var node_top = 0u;
    var parts = NO_PARTS;
    var part_top = 0u;
    // The roots of the surfaces the ray may reach, the first on top. A
    // flat face's t is where the ray meets its plane, exact (Newton's, off
    // the plane by up to the tolerance, would tie with a curved face at the
    // rim it shares): one the ray meets outside [t_near, t) is passed over.
    for (var k = 0u; k < end; k++) {
        let surface = surface_at(end - 1u - k);
        let t_plane = flat_t(surface, origin, dir);
        let searched = surface.kind == KIND_CURVED || (surface.kind == KIND_FLAT && t_plane >= t_near && t_plane < (*best).t);
        if searched && reaches(best, surface.sphere, origin, dir) {
            let span = box_span(tree[surface.tree].bounds_lo, tree[surface.tree].bounds_hi, origin, inv);
            push_node(&nodes, &node_top, surface.tree, span, (*best).t, t_near);
        }
    }
    // The leaf whose parts are waiting, and where the ray enters it.
    var leaf = 0u;
    var leaf_enter = 0.0;
    var steps = 0u;
    var boxes = 0u;
    // The best root so far, (a, b, t, 1), and its surface.
    var nearest = vec4<f32>(0.0);
    var nearest_face = 0u;
    loop {
        var part = vec2<u32>(0u);
        var wanted = false;
        if part_top > 0u && leaf_enter < (*best).t {
            part_top -= 1u;
            part = parts[part_top];
            wanted = true;
        } else {
            part_top = 0u;
            // The node taken: the nearer half of the last one, else the
            // top of the stack.
            var taken = vec2<u32>(0u);
            var has_taken = false;
            loop {
                if !has_taken {
                    if node_top == 0u {
                        break;
                    }
                    node_top -= 1u;
                    taken = nodes[node_top];
                }
                has_taken = false;
                let enter = bitcast<f32>(taken.y);
                if !(enter < (*best).t) {
                    continue;
                }
                boxes += 1u;
                let first = tree[taken.x].first;
                if first == 0u {
                    leaf = taken.x;
                    leaf_enter = enter;
                    wanted = true;
                    break;
                }
                // The farther half waits; the nearer is taken next.
                let low = box_span(tree[first].bounds_lo, tree[first].bounds_hi, origin, inv);
                let high = box_span(tree[first + 1u].bounds_lo, tree[first + 1u].bounds_hi, origin, inv);
                let low_near = low.x <= high.x;
                let near = select(high, low, low_near);
                push_node(&nodes, &node_top, first + u32(low_near), select(low, high, low_near), (*best).t, t_near);
                if near.x <= near.y && near.x < (*best).t && near.y >= t_near {
                    taken = vec2<u32>(first + u32(!low_near), bitcast<u32>(near.x));
                    has_taken = true;
                }
            }
        }
        if !wanted {
            break;
        }
        let node = tree[leaf];
        let face = node.face;
        let surface = surface_at(face);
        let flat = surface.kind == KIND_FLAT;
        let t_plane = flat_t(surface, origin, dir);
        let bounds = part_box(part, node.lo, node.hi);
        let lo = bounds.xy;
        let hi = bounds.zw;
        let levels = part_levels(part);
        var ab = 0.5 * (lo + hi);
        var e = eval_face(face, ab.x, ab.y);
        let decision = decide(node, lo, hi, levels.x + levels.y, e.point, planes, origin, inv, t_near, (*best).t);
        let proven = decision.verdict == VERDICT_ONE;
        let unique = decision.verdict == VERDICT_UNIQUE;
        // A box with one root at most where this face's best root lies: its
        // root (the leaves' margins overlap).
        let known = (proven || unique) && nearest.w > 0.0 && nearest_face == face && all(nearest.xy >= lo) && all(nearest.xy <= hi);
        var split = decision.verdict == VERDICT_UNKNOWN && decision.halvable;
        if decision.verdict != VERDICT_NONE && !split && !known {
            // Newton from the middle, kept in the box: the full step where
            // it stays, else the simplified one with Y where the box is
            // proven (it stays), clamped (half way, undecided). A VERDICT_UNIQUE box's Newton
            // gives up after UNIQUE_STEPS, or where it wants to leave the
            // box twice running, and the box is halved.
            let limit = select(MAX_STEPS, UNIQUE_STEPS, unique);
            var pushed = false;
            var solved = false;
            var t = 0.0;
            for (var k = 0u; ; k++) {
                let gap = e.point - origin;
                let g = vec2<f32>(dot(planes[0], gap), dot(planes[1], gap));
                if length(g) < tolerance {
                    solved = true;
                    t = select(dot(gap, dir), t_plane, flat);
                    break;
                }
                if k >= limit {
                    break;
                }
                steps += 1u;
                let j = mat2x2<f32>(dot(planes[0], e.d_a), dot(planes[1], e.d_a), dot(planes[0], e.d_b), dot(planes[1], e.d_b));
                let det = determinant(j);
                let full = ab - vec2<f32>(j[1].y * g.x - j[1].x * g.y, j[0].x * g.y - j[0].y * g.x) / det;
                var next = full;
                let outside = !(all(full >= lo) && all(full <= hi));
                if outside {
                    if pushed && unique {
                        break;
                    }
                    next = select(full, ab - decision.y * g, proven);
                    next = clamp(next, lo, hi);
                    // Undecided (a floor box, bounds not finite): half way
                    // to the edge, where M may stop being defined or its
                    // slope be infinite (sqrt(u) at u = 0).
                    next = select(next, 0.5 * (ab + next), !proven && !unique);
                }
                pushed = outside;
                if !all(next == next) {
                    break;
                }
                ab = next;
                e = eval_face(face, ab.x, ab.y);
            }
            let root = vec4<f32>(ab, t, 1.0);
            if solved && improves(best, face_box(face), root, t_near) {
                (*best).t = t;
                nearest = root;
                nearest_face = face;
            }
            split = !solved && unique && decision.halvable;
        }
        if split {
            halve(&parts, &part_top, part, decision.along_a, decision.lower_first);
        }
    }
    if nearest.w > 0.0 {
        take(best, nearest_face, nearest, dir);
    }
    return vec2<u32>(steps, boxes);
}

// Whether a ray may meet a surface within `sphere` before the best hit: it
// meets the sphere, and enters it before the best hit.
fn reaches(best: ptr<function, Hit>, sphere: vec4<f32>, origin: vec3<f32>, dir: vec3<f32>) -> bool {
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

// The full search's closed forms, each where the ray may reach its face.
fn trace_plane(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    if reaches(best, surface_at(face).sphere, origin, dir) {
        plane_hit(best, work, face, t_near, origin, dir);
    }
}

fn trace_bilinear(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, face: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    if reaches(best, surface_at(face).sphere, origin, dir) {
        bilinear_hit(best, work, face, t_near, origin, dir);
    }
}

// The curved and flat faces among the surfaces before `end`, by the
// certified search over their trees, all in one (`tree_hit`): the search is
// in the shader once (each face's copy, as the closed forms have, made the
// shader many times slower to compile), the face's evaluation a switch on
// it.
fn trace_searched(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, end: u32, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    *work += tree_hit(best, end, t_near, origin, dir);
}

// Where the ray meets the plane of `surface` (a flat face's).
fn flat_t(surface: Surface, origin: vec3<f32>, dir: vec3<f32>) -> f32 {
    return (surface.plane.w - dot(surface.plane.xyz, origin)) / dot(surface.plane.xyz, dir);
}

// The boundary surfaces, those with closed forms (plane, bilinear) first:
// their hit culls the searches (curved, flat). Generated: the template
// calls of the closed forms here become one call per such surface, to its
// path's function with its own index in place of the 0u, in that order; a
// path no surface takes is called nowhere, and compaction drops it.
// (Calling one function that branches on the kind left every path in
// every call until a driver folded it: an inlining compiler, SwiftShader's,
// took minutes.) The searches' call, there where a surface is searched,
// has the last such surface's index plus one in place of its 0u.
fn trace_faces(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    trace_plane(best, work, 0u, t_near, origin, dir);
    trace_bilinear(best, work, 0u, t_near, origin, dir);
    trace_searched(best, work, 0u, t_near, origin, dir);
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
    let planes = across(dir);
    let e1 = planes[0];
    let e2 = planes[1];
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

