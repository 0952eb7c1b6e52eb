// The fixed part of every tpps ray-casting shader: the full-screen triangle,
// the camera, supersampling and shading. A method file (exact.wgsl or
// paper.wgsl) follows this one and defines `trace`; the compiler fills in the
// solid-specific stubs and bakes the overrides below into constants.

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
    // x: shading mode; y: samples per pixel side (supersampling).
    mode: vec4<u32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;

// What a ray found: `face` is -1 on a miss.
struct Hit {
    t: f32,
    face: i32,
    normal: vec3<f32>,
    iterations: u32,
}

fn no_hit() -> Hit {
    return Hit(1e30, -1, vec3<f32>(0.0), 0u);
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

// Where the ray enters and leaves the bounding sphere; x > y on a miss.
fn sphere_span(origin: vec3<f32>, dir: vec3<f32>) -> vec2<f32> {
    let oc = origin - vec3<f32>(CENTER_X, CENTER_Y, CENTER_Z);
    let b = dot(oc, dir);
    let c = dot(oc, oc) - RADIUS * RADIUS;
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
    if hit.face < 0 {
        return camera.background.rgb;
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

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let n = max(camera.mode.y, 1u);
    var sum = vec3<f32>(0.0);
    for (var sy = 0u; sy < n; sy++) {
        for (var sx = 0u; sx < n; sx++) {
            let offset = (vec2<f32>(f32(sx), f32(sy)) + 0.5) / f32(n) - 0.5;
            let dir = ray_direction(frag.xy + offset);
            sum += shade(trace(camera.eye.xyz, dir), dir);
        }
    }
    return vec4<f32>(sum / f32(n * n), 1.0);
}
