// The skeleton of every tpps ray-casting shader: the full-screen triangle,
// the camera, supersampling and shading, and the two ray-face methods. The
// compiler fills in the solid-specific stubs of one method, points `trace` at
// it, bakes the overrides into constants, and drops what is left unused.

// Parameter ranges of u, v, w.
override U_LO: f32 = 0.0;
override U_HI: f32 = 1.0;
override V_LO: f32 = 0.0;
override V_HI: f32 = 1.0;
override W_LO: f32 = 0.0;
override W_HI: f32 = 1.0;
// Bounding sphere of the solid, sampled from M.
override CENTER_X: f32 = 0.0;
override CENTER_Y: f32 = 0.0;
override CENTER_Z: f32 = 0.0;
override RADIUS: f32 = 1.0;

const SHADE_LAMBERT: u32 = 0u;
const SHADE_NORMALS: u32 = 1u;
const SHADE_ITERATIONS: u32 = 2u;
const SHADE_FACES: u32 = 3u;
// For benchmarks: Newton steps in red and green (low, high byte), face
// solves in blue, exactly (no supersampling).
const SHADE_COUNTS: u32 = 4u;
const GAMMA: f32 = 0.45;
// Iteration counts at or above this are the hottest colour of the heat map.
const HEAT_MAX: f32 = 200.0;

struct Camera {
    // xyz: eye E; w: focal length f.
    eye: vec4<f32>,
    // xyz: i (right); w: image width in pixels.
    right: vec4<f32>,
    // xyz: j (up); w: image height in pixels.
    up: vec4<f32>,
    // xyz: k (forward); w: ambient light.
    forward: vec4<f32>,
    // rgb of the solid, in [0, 1].
    color: vec4<f32>,
    background: vec4<f32>,
    // The section plane: xyz · p = w with |xyz| = 1; the solid is kept
    // where xyz · p <= w.
    section: vec4<f32>,
    // x: shading mode; y: samples per pixel side (supersampling); z: 1 to
    // cut the solid by the section plane.
    mode: vec4<u32>,
}

// The camera and style as the renderer sets them.
@group(0) @binding(0) var<uniform> view: Camera;
// What everything below reads: a copy of `view` in the renderer's pipeline,
// or the camera a standalone shader makes for itself (`shadertoy_image`).
var<private> camera: Camera;

// What a ray found: `face` is -1 on a miss, SECTION_FACE on the cut face
// of a section, whose `params` are u, v, w scaled to [0, 1]. `iterations`
// counts the Newton steps (a closed-form solve counts one) of the `solves`
// systems tried.
struct Hit {
    t: f32,
    face: i32,
    normal: vec3<f32>,
    params: vec3<f32>,
    iterations: u32,
    solves: u32,
}

const SECTION_FACE: i32 = 6;

fn no_hit() -> Hit {
    return Hit(1e30, -1, vec3<f32>(0.0), vec3<f32>(0.0), 0u, 0u);
}

// The full-screen triangle.
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

fn param_lo(p: u32) -> f32 {
    return select(select(W_LO, V_LO, p == 1u), U_LO, p == 0u);
}

fn param_hi(p: u32) -> f32 {
    return select(select(W_HI, V_HI, p == 1u), U_HI, p == 0u);
}

// The two parameters that stay free on a face (face / 2 is the fixed one).
fn free_params(face: u32) -> vec2<u32> {
    let fixed = face / 2u;
    return vec2<u32>(select(0u, 1u, fixed == 0u), select(2u, 1u, fixed == 2u));
}

// The ray through a pixel position (frag coordinates: row 0 at the top).
fn ray_direction(pixel: vec2<f32>) -> vec3<f32> {
    let width = camera.right.w;
    let height = camera.up.w;
    let x = (pixel.x - 0.5 * width) / height;
    let y = (0.5 * height - pixel.y) / height;
    return normalize(camera.right.xyz * x + camera.up.xyz * y + camera.forward.xyz * camera.eye.w);
}

// Where the ray enters and leaves a sphere; x > y on a miss.
fn sphere_span(origin: vec3<f32>, dir: vec3<f32>, center: vec3<f32>, radius: f32) -> vec2<f32> {
    let oc = origin - center;
    let b = dot(oc, dir);
    let c = dot(oc, oc) - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return vec2<f32>(1.0, 0.0);
    }
    let s = sqrt(disc);
    return vec2<f32>(max(-b - s, 0.0), -b + s);
}

fn heat(x: f32) -> vec3<f32> {
    let s = clamp(x, 0.0, 1.0);
    return clamp(vec3<f32>(3.0 * s, 3.0 * s - 1.0, 3.0 * s - 2.0), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn face_color(face: i32) -> vec3<f32> {
    var colors = array<vec3<f32>, 6>(
        vec3<f32>(0.90, 0.30, 0.25), vec3<f32>(0.95, 0.65, 0.20),
        vec3<f32>(0.30, 0.70, 0.35), vec3<f32>(0.25, 0.65, 0.85),
        vec3<f32>(0.45, 0.35, 0.85), vec3<f32>(0.85, 0.40, 0.75),
    );
    return colors[face];
}

fn shade(hit: Hit, dir: vec3<f32>) -> vec3<f32> {
    let mode = camera.mode.x;
    if mode == SHADE_ITERATIONS {
        return heat(f32(hit.iterations) / HEAT_MAX);
    }
    if mode == SHADE_COUNTS {
        let steps = min(hit.iterations, 65535u);
        return vec3<f32>(f32(steps & 255u), f32(steps >> 8u), f32(min(hit.solves, 255u))) / 255.0;
    }
    if hit.face < 0 {
        return camera.background.rgb;
    }
    // The cut face shows the parameters of its points, unlit.
    if hit.face == SECTION_FACE && mode != SHADE_NORMALS {
        return hit.params;
    }
    if mode == SHADE_NORMALS {
        return hit.normal * 0.5 + 0.5;
    }
    if mode == SHADE_FACES {
        return face_color(hit.face);
    }
    // A light above and to the left of the viewer.
    let light = normalize(camera.up.xyz * 0.6 - camera.right.xyz * 0.4 - camera.forward.xyz);
    let ambient = camera.forward.w;
    let intensity = ambient + (1.0 - ambient) * max(dot(hit.normal, light), 0.0);
    return camera.color.rgb * pow(intensity, GAMMA);
}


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
override MAX_STEPS: u32 = 12u;
// Newton gives up on a cell after this many steps in a row that want to
// leave it (the widened cell): its root, if any, is a neighbour's.
override PATIENCE: u32 = 3u;
// Newton stays in its cell, widened by this fraction of the cell on each
// side, so a root on a cell border is found from either side.
override CELL_MARGIN: f32 = 0.1;
// A ray meets a face edge-on when |n · d| < GRAZING |n| (sin 22.5°: the
// normal turns by up to 45° across a cell). A cell met so at its centre or
// at its root is searched again in its four quarters.
override GRAZING: f32 = 0.38268343;
// A cell inside the solid (sections) holds points within CELL_REACH ·
// (|dM/du| du + |dM/dv| dv + |dM/dw| dw) of its centre: 0.5 for an affine
// cell, more for curvature. (Face cells have sampled bounds, FACE_k_REACH.)
override CELL_REACH: f32 = 0.75;
// A hit's free parameters may exceed their range by this fraction of its
// width, so a ray through an edge shared by two faces finds one of them.
override EDGE_TOLERANCE: f32 = 1e-4;
// Converged when |M(a, b) - ray(t)| < CONVERGENCE * RADIUS.
override CONVERGENCE: f32 = 1e-5;
// A face Jacobian with |det| below this is singular: that start is dropped.
override SINGULAR: f32 = 1e-20;

// How each face is intersected, decided by the compiler from the face's
// symbolic derivatives (src/solid.rs, `FaceKind`).
const KIND_PLANE: u32 = 0u;
const KIND_BILINEAR: u32 = 1u;
const KIND_CURVED: u32 = 2u;
// One of two coinciding faces (a full turn of an angle): not boundary.
const KIND_SEAM: u32 = 3u;
// No area (an edge, an apex, an axis): never hit.
const KIND_DEGENERATE: u32 = 4u;
// In one plane, not affine: one ray–plane division, then Newton for the
// parameters of that point.
const KIND_FLAT: u32 = 5u;
override FACE_0_KIND: u32 = 2u;
override FACE_1_KIND: u32 = 2u;
override FACE_2_KIND: u32 = 2u;
override FACE_3_KIND: u32 = 2u;
override FACE_4_KIND: u32 = 2u;
override FACE_5_KIND: u32 = 2u;
// Newton cells of each curved face along its two free parameters.
override FACE_0_NA: u32 = 2u;
override FACE_0_NB: u32 = 2u;
override FACE_1_NA: u32 = 2u;
override FACE_1_NB: u32 = 2u;
override FACE_2_NA: u32 = 2u;
override FACE_2_NB: u32 = 2u;
override FACE_3_NA: u32 = 2u;
override FACE_3_NB: u32 = 2u;
override FACE_4_NA: u32 = 2u;
override FACE_4_NB: u32 = 2u;
override FACE_5_NA: u32 = 2u;
override FACE_5_NB: u32 = 2u;
// The bounding sphere of each face: centre and radius.
override FACE_0_X: f32 = 0.0;
override FACE_0_Y: f32 = 0.0;
override FACE_0_Z: f32 = 0.0;
override FACE_0_R: f32 = 1e30;
override FACE_1_X: f32 = 0.0;
override FACE_1_Y: f32 = 0.0;
override FACE_1_Z: f32 = 0.0;
override FACE_1_R: f32 = 1e30;
override FACE_2_X: f32 = 0.0;
override FACE_2_Y: f32 = 0.0;
override FACE_2_Z: f32 = 0.0;
override FACE_2_R: f32 = 1e30;
override FACE_3_X: f32 = 0.0;
override FACE_3_Y: f32 = 0.0;
override FACE_3_Z: f32 = 0.0;
override FACE_3_R: f32 = 1e30;
override FACE_4_X: f32 = 0.0;
override FACE_4_Y: f32 = 0.0;
override FACE_4_Z: f32 = 0.0;
override FACE_4_R: f32 = 1e30;
override FACE_5_X: f32 = 0.0;
override FACE_5_Y: f32 = 0.0;
override FACE_5_Z: f32 = 0.0;
override FACE_5_R: f32 = 1e30;

// How far the points of a face's cells (x) and of its blocks of
// BLOCK_CELLS × BLOCK_CELLS cells (y) lie from their centres at most.
override FACE_0_REACH: f32 = 1e30;
override FACE_1_REACH: f32 = 1e30;
override FACE_2_REACH: f32 = 1e30;
override FACE_3_REACH: f32 = 1e30;
override FACE_4_REACH: f32 = 1e30;
override FACE_5_REACH: f32 = 1e30;
override FACE_0_BLOCK_REACH: f32 = 1e30;
override FACE_1_BLOCK_REACH: f32 = 1e30;
override FACE_2_BLOCK_REACH: f32 = 1e30;
override FACE_3_BLOCK_REACH: f32 = 1e30;
override FACE_4_BLOCK_REACH: f32 = 1e30;
override FACE_5_BLOCK_REACH: f32 = 1e30;
override FACE_0_QUARTER_REACH: f32 = 1e30;
override FACE_1_QUARTER_REACH: f32 = 1e30;
override FACE_2_QUARTER_REACH: f32 = 1e30;
override FACE_3_QUARTER_REACH: f32 = 1e30;
override FACE_4_QUARTER_REACH: f32 = 1e30;
override FACE_5_QUARTER_REACH: f32 = 1e30;
override BLOCK_CELLS: u32 = 4u;

// The plane of a flat face: xyz · p = w.
override FACE_0_PX: f32 = 0.0;
override FACE_0_PY: f32 = 0.0;
override FACE_0_PZ: f32 = 0.0;
override FACE_0_PD: f32 = 0.0;
override FACE_1_PX: f32 = 0.0;
override FACE_1_PY: f32 = 0.0;
override FACE_1_PZ: f32 = 0.0;
override FACE_1_PD: f32 = 0.0;
override FACE_2_PX: f32 = 0.0;
override FACE_2_PY: f32 = 0.0;
override FACE_2_PZ: f32 = 0.0;
override FACE_2_PD: f32 = 0.0;
override FACE_3_PX: f32 = 0.0;
override FACE_3_PY: f32 = 0.0;
override FACE_3_PZ: f32 = 0.0;
override FACE_3_PD: f32 = 0.0;
override FACE_4_PX: f32 = 0.0;
override FACE_4_PY: f32 = 0.0;
override FACE_4_PZ: f32 = 0.0;
override FACE_4_PD: f32 = 0.0;
override FACE_5_PX: f32 = 0.0;
override FACE_5_PY: f32 = 0.0;
override FACE_5_PZ: f32 = 0.0;
override FACE_5_PD: f32 = 0.0;

fn face_plane(face: u32) -> vec4<f32> {
    var planes = array<vec4<f32>, 6>(
        vec4<f32>(FACE_0_PX, FACE_0_PY, FACE_0_PZ, FACE_0_PD), vec4<f32>(FACE_1_PX, FACE_1_PY, FACE_1_PZ, FACE_1_PD),
        vec4<f32>(FACE_2_PX, FACE_2_PY, FACE_2_PZ, FACE_2_PD), vec4<f32>(FACE_3_PX, FACE_3_PY, FACE_3_PZ, FACE_3_PD),
        vec4<f32>(FACE_4_PX, FACE_4_PY, FACE_4_PZ, FACE_4_PD), vec4<f32>(FACE_5_PX, FACE_5_PY, FACE_5_PZ, FACE_5_PD),
    );
    return planes[face];
}

// A face's reach of its cells, blocks and quarters of cells.
fn face_reach(face: u32) -> vec3<f32> {
    var reach = array<vec3<f32>, 6>(
        vec3<f32>(FACE_0_REACH, FACE_0_BLOCK_REACH, FACE_0_QUARTER_REACH),
        vec3<f32>(FACE_1_REACH, FACE_1_BLOCK_REACH, FACE_1_QUARTER_REACH),
        vec3<f32>(FACE_2_REACH, FACE_2_BLOCK_REACH, FACE_2_QUARTER_REACH),
        vec3<f32>(FACE_3_REACH, FACE_3_BLOCK_REACH, FACE_3_QUARTER_REACH),
        vec3<f32>(FACE_4_REACH, FACE_4_BLOCK_REACH, FACE_4_QUARTER_REACH),
        vec3<f32>(FACE_5_REACH, FACE_5_BLOCK_REACH, FACE_5_QUARTER_REACH),
    );
    return reach[face];
}

fn face_cells(face: u32) -> vec2<u32> {
    var cells = array<vec2<u32>, 6>(
        vec2<u32>(FACE_0_NA, FACE_0_NB), vec2<u32>(FACE_1_NA, FACE_1_NB), vec2<u32>(FACE_2_NA, FACE_2_NB),
        vec2<u32>(FACE_3_NA, FACE_3_NB), vec2<u32>(FACE_4_NA, FACE_4_NB), vec2<u32>(FACE_5_NA, FACE_5_NB),
    );
    return cells[face];
}

// A face's parameter box: lo, hi of the two free parameters.
struct FaceBox {
    lo: vec2<f32>,
    hi: vec2<f32>,
}

fn face_box(face: u32) -> FaceBox {
    let free = free_params(face);
    return FaceBox(
        vec2<f32>(param_lo(free.x), param_lo(free.y)),
        vec2<f32>(param_hi(free.x), param_hi(free.y)),
    );
}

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

// The points of a face's box that the closed forms read, the first `count`
// of BOX_POINTS, from one call of eval_face in a loop: a driver that inlines
// eval_face (lavapipe does) copies the solid once here, not once a point.
fn box_points(face: u32, box_: FaceBox, count: u32) -> array<vec3<f32>, 12> {
    var points: array<vec3<f32>, 12>;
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

// Makes `root` the best hit, with the exact normal there.
fn take(best: ptr<function, Hit>, face: u32, root: vec4<f32>, dir: vec3<f32>) {
    let e = eval_face(face, root.x, root.y);
    hit_at(best, face, root.z, cross(e.d_a, e.d_b), dir);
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

// The stages of `curved_hit`'s search: what a pass does with its one face
// evaluation.
const STAGE_BLOCK: u32 = 0u;
const STAGE_CELL: u32 = 1u;
const STAGE_NEWTON: u32 = 2u;

// Newton in each cell of a grid over the face, started at the cell's centre
// and kept inside the (widened) cell: every converged root is considered.
// Blocks of cells come first: a ray that passes clear of a block (by the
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
fn curved_hit(best: ptr<function, Hit>, face: u32, box_: FaceBox, t_near: f32, origin: vec3<f32>, dir: vec3<f32>, flat: bool) -> vec2<u32> {
    let tolerance = CONVERGENCE * RADIUS;
    let cells = face_cells(face);
    let plane = face_plane(face);
    let t_plane = (plane.w - dot(plane.xyz, origin)) / dot(plane.xyz, dir);
    if flat && !(t_plane >= t_near && t_plane < (*best).t) {
        return vec2<u32>(0u, cells.x * cells.y);
    }
    let x = origin + dir * t_plane;
    let third = select(-dir, plane.xyz, flat);
    let reach = face_reach(face);
    let size = (box_.hi - box_.lo) / vec2<f32>(cells);
    let blocks = (cells + BLOCK_CELLS - 1u) / BLOCK_CELLS;
    var stage = STAGE_BLOCK;
    var b = 0u;
    var first = vec2<u32>(0u);
    var last = vec2<u32>(0u);
    var cell = vec2<u32>(0u);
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
            first = vec2<u32>(b % blocks.x, b / blocks.x) * BLOCK_CELLS;
            last = min(first + BLOCK_CELLS, cells);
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
            let near = miss <= r && (flat || along - r < (*best).t);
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
                    b += 1u;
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
    return vec2<u32>(steps, cells.x * cells.y);
}

// One face: skipped when the ray misses its sphere or enters it behind the
// best hit (no nearer hit can be on it) or when it is a seam or has no
// area, or when its path is not of the sweep asked for (`closed_form`),
// else intersected by its path. `face`, `kind` and `closed_form` are
// constants at every call, so once inlined only that face's own path and
// function remain.
fn trace_face(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, closed_form: bool, face: u32, kind: u32, sphere: vec4<f32>, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    let near = sphere_span(origin, dir, sphere.xyz, sphere.w);
    let solved = kind == KIND_PLANE || kind == KIND_BILINEAR;
    if solved != closed_form || kind == KIND_SEAM || kind == KIND_DEGENERATE || near.x > near.y || near.x >= (*best).t {
        return;
    }
    let box_ = face_box(face);
    if kind == KIND_CURVED || kind == KIND_FLAT {
        *work += curved_hit(best, face, box_, t_near, origin, dir, kind == KIND_FLAT);
        return;
    }
    if kind == KIND_PLANE {
        polygon_hit(best, face, box_, t_near, origin, dir);
        *work += vec2<u32>(1u);
        return;
    }
    let roots = bilinear_roots(face, box_, origin, dir);
    *work += vec2<u32>(roots.steps, roots.solves);
    consider(best, face, box_, roots.first, t_near, dir);
    consider(best, face, box_, roots.second, t_near, dir);
}

// The six faces whose path is a closed form (plane, bilinear) or, without
// `closed_form`, those whose path is a search (curved, flat).
fn trace_faces(best: ptr<function, Hit>, work: ptr<function, vec2<u32>>, closed_form: bool, t_near: f32, origin: vec3<f32>, dir: vec3<f32>) {
    trace_face(best, work, closed_form, 0u, FACE_0_KIND, vec4<f32>(FACE_0_X, FACE_0_Y, FACE_0_Z, FACE_0_R), t_near, origin, dir);
    trace_face(best, work, closed_form, 1u, FACE_1_KIND, vec4<f32>(FACE_1_X, FACE_1_Y, FACE_1_Z, FACE_1_R), t_near, origin, dir);
    trace_face(best, work, closed_form, 2u, FACE_2_KIND, vec4<f32>(FACE_2_X, FACE_2_Y, FACE_2_Z, FACE_2_R), t_near, origin, dir);
    trace_face(best, work, closed_form, 3u, FACE_3_KIND, vec4<f32>(FACE_3_X, FACE_3_Y, FACE_3_Z, FACE_3_R), t_near, origin, dir);
    trace_face(best, work, closed_form, 4u, FACE_4_KIND, vec4<f32>(FACE_4_X, FACE_4_Y, FACE_4_Z, FACE_4_R), t_near, origin, dir);
    trace_face(best, work, closed_form, 5u, FACE_5_KIND, vec4<f32>(FACE_5_X, FACE_5_Y, FACE_5_Z, FACE_5_R), t_near, origin, dir);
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
    // The faces with closed forms first: their hit culls the searches.
    trace_faces(&best, &work, true, span.x, origin, dir);
    trace_faces(&best, &work, false, span.x, origin, dir);
    best.iterations = work.x;
    best.solves = work.y;
    return best;
}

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
override SECTION_NU: u32 = 2u;
override SECTION_NV: u32 = 2u;
override SECTION_NW: u32 = 2u;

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
    if camera.mode.z == 0u {
        return trace_exact(origin, dir);
    }
    let n = camera.section.xyz;
    // Positive: the eye is on the side cut away.
    let side = dot(n, origin) - camera.section.w;
    let rate = dot(n, dir);
    let t_plane = -side / rate;
    if side > 0.0 {
        // Nothing before the ray enters the kept side; there, the cut face
        // if the solid holds that point, else the boundary beyond.
        if rate >= 0.0 {
            return no_hit();
        }
        var cut = no_hit();
        cut_face(&cut, origin, dir, t_plane);
        if cut.face == SECTION_FACE {
            return cut;
        }
        var hit = trace_between(origin, dir, t_plane, 1e30);
        hit.iterations += cut.iterations;
        hit.solves += cut.solves;
        return hit;
    }
    // The boundary before the ray leaves the kept side, else the cut face
    // where it leaves.
    let t_leave = select(1e30, t_plane, rate > 0.0);
    var hit = trace_between(origin, dir, 0.0, t_leave);
    if hit.face < 0 && rate > 0.0 {
        cut_face(&hit, origin, dir, t_plane);
    }
    return hit;
}

// ---------------------------------------------------------------------------
// The paper's method as its authors' shader does it, kept as the baseline:
// the Jacobian by central differences with DELTA, Newton from sigma0 = 0
// (the identity matrix when the first Jacobian is singular), stop when the
// step is shorter than DELTA or after 100 steps, keep solutions strictly
// inside (lo, hi) and t in (0, 1), and the normal from three extra distance
// evaluations with the eye moved by DELTA along the camera axes.

// Generated: M on face k (fixed parameter substituted), for the paper's
// Newton and for culling the exact method's cells.
fn face_point_0(a: f32, b: f32) -> vec3<f32> { return vec3<f32>(0.0); }
fn face_point_1(a: f32, b: f32) -> vec3<f32> { return vec3<f32>(0.0); }
fn face_point_2(a: f32, b: f32) -> vec3<f32> { return vec3<f32>(0.0); }
fn face_point_3(a: f32, b: f32) -> vec3<f32> { return vec3<f32>(0.0); }
fn face_point_4(a: f32, b: f32) -> vec3<f32> { return vec3<f32>(0.0); }
fn face_point_5(a: f32, b: f32) -> vec3<f32> { return vec3<f32>(0.0); }

fn eval_face_point(face: u32, a: f32, b: f32) -> vec3<f32> {
    switch face {
        case 0u: { return face_point_0(a, b); }
        case 1u: { return face_point_1(a, b); }
        case 2u: { return face_point_2(a, b); }
        case 3u: { return face_point_3(a, b); }
        case 4u: { return face_point_4(a, b); }
        default: { return face_point_5(a, b); }
    }
}

// Overrides rather than consts so that the exact method's module, which
// never uses them, loses them in compaction.
override DELTA: f32 = 1e-3;
override PAPER_MAX_STEPS: u32 = 100u;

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
        let free = free_params(face);
        let inside = s.x > param_lo(free.x) && s.x < param_hi(free.x)
            && s.y > param_lo(free.y) && s.y < param_hi(free.y)
            && s.z > 0.0 && s.z < 1.0;
        if inside && s.z < best.x {
            best.x = s.z;
            best.y = f32(face);
        }
        continuing {
            face += 1u;
            break if face >= 6u;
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
    hit.solves = 6u;
    if here.y < 0.0 {
        return hit;
    }
    let delta = here.x * d_max;
    let di = segment_distance(origin + camera.right.xyz * DELTA, q);
    let dj = segment_distance(origin + camera.up.xyz * DELTA, q);
    let dk = segment_distance(origin + camera.forward.xyz * DELTA, q);
    hit.iterations += u32(di.z + dj.z + dk.z);
    hit.solves += 18u;
    let d = vec3<f32>(di.x * d_max - delta, dj.x * d_max - delta, dk.x * d_max - delta);
    let world = -(camera.right.xyz * d.x + camera.up.xyz * d.y + camera.forward.xyz * d.z);
    var n = normalize(world);
    n = select(n, -n, dot(n, dir) > 0.0);
    hit.t = delta;
    hit.face = i32(here.y);
    hit.normal = select(n, -dir, any(n != n));
    return hit;
}

// ---------------------------------------------------------------------------
// The method the compiler chose: it retargets this call to `trace_paper` for
// `--method paper`. This and the entry point that calls it come last, so that
// both methods precede `trace` in naga's function arena, as callees must.
fn trace(origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    return trace_exact(origin, dir);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    camera = view;
    return pixel(frag.xy);
}

// The colour at a position in pixel coordinates (row 0 at the top).
fn pixel(frag: vec2<f32>) -> vec4<f32> {
    let n = max(camera.mode.y, 1u);
    var sum = vec3<f32>(0.0);
    // n×n samples, as a loop that tests at its end: software rasterisers
    // run the one-sample case as fast as straight-line code this way.
    var s = 0u;
    loop {
        let offset = (vec2<f32>(f32(s % n), f32(s / n)) + 0.5) / f32(n) - 0.5;
        let dir = ray_direction(frag + offset);
        sum += shade(trace(camera.eye.xyz, dir), dir);
        s += 1u;
        if s >= n * n {
            break;
        }
    }
    return vec4<f32>(sum / f32(n * n), 1.0);
}

// ---------------------------------------------------------------------------
// A standalone shader (`tpps compile --target shadertoy`): the camera is the
// paper's orbit driven by the mouse, and the look is baked in.
override ST_THETA: f32 = 0.7853982;
override ST_PHI: f32 = 1.0471976;
override ST_DISTANCE: f32 = 2.5;
override ST_FOCAL: f32 = 1.0;
override ST_AMBIENT: f32 = 0.1;
override ST_COLOR_R: f32 = 0.8;
override ST_COLOR_G: f32 = 0.5;
override ST_COLOR_B: f32 = 0.2;
override ST_BACKGROUND_R: f32 = 0.8;
override ST_BACKGROUND_G: f32 = 0.8;
override ST_BACKGROUND_B: f32 = 0.8;
override ST_SAMPLES: u32 = 1u;

// The eye at ST_DISTANCE from the centre, at angles theta around the
// vertical and phi from it: the baked view until the mouse is first
// pressed, then the mouse position (x: a full turn, y: top to bottom).
fn mouse_camera(resolution: vec2<f32>, mouse: vec4<f32>) -> Camera {
    var theta = ST_THETA;
    var phi = ST_PHI;
    if mouse.x > 0.0 || mouse.y > 0.0 {
        theta = 6.2831853 * mouse.x / resolution.x;
        phi = clamp(3.1415927 * (1.0 - mouse.y / resolution.y), 0.01, 3.1315927);
    }
    let center = vec3<f32>(CENTER_X, CENTER_Y, CENTER_Z);
    let eye = center + ST_DISTANCE * vec3<f32>(sin(theta) * sin(phi), cos(phi), cos(theta) * sin(phi));
    let forward = normalize(center - eye);
    var right = cross(forward, vec3<f32>(0.0, 1.0, 0.0));
    if length(right) < 1e-6 {
        right = vec3<f32>(1.0, 0.0, 0.0);
    }
    right = normalize(right);
    return Camera(
        vec4<f32>(eye, ST_FOCAL),
        vec4<f32>(right, resolution.x),
        vec4<f32>(cross(right, forward), resolution.y),
        vec4<f32>(forward, ST_AMBIENT),
        vec4<f32>(ST_COLOR_R, ST_COLOR_G, ST_COLOR_B, 1.0),
        vec4<f32>(ST_BACKGROUND_R, ST_BACKGROUND_G, ST_BACKGROUND_B, 1.0),
        vec4<f32>(0.0),
        vec4<u32>(SHADE_LAMBERT, ST_SAMPLES, 0u, 0u),
    );
}

// The standalone picture at `frag` (pixel coordinates, row 0 at the top).
fn shadertoy_image(frag: vec2<f32>, resolution: vec2<f32>, mouse: vec4<f32>) -> vec4<f32> {
    camera = mouse_camera(resolution, mouse);
    return pixel(frag);
}

// Only for the GLSL writer: what this entry point reaches is the standalone
// shader; its interface is then replaced by ShaderToy's `mainImage`.
struct ShaderToyInputs {
    resolution: vec4<f32>,
    mouse: vec4<f32>,
}

@group(0) @binding(1) var<uniform> shadertoy: ShaderToyInputs;

@fragment
fn fs_shadertoy(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shadertoy_image(frag.xy, shadertoy.resolution.xy, shadertoy.mouse);
}
