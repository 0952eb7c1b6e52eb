// The skeleton of every tpps ray-casting shader, in eight files joined in
// this order (`shader::SKELETON`): common.wgsl (the camera, the uniform,
// shading), exact.wgsl (tpps's method), section.wgsl (sections),
// paper.wgsl (the paper's method), entry.wgsl (the method's dispatcher and
// the entry points), proxy.wgsl (the exact method drawn through boxes
// around its cells), embed.wgsl (the entry point that writes depth, for
// drawing into a caller's pass), standalone.wgsl (the ShaderToy form).
// The compiler fills in the solid-specific stubs of one method, writes the
// generated constants and the surface table, points `trace` at the method,
// bakes the overrides (every one set by the compiler; none has a default)
// and drops what is left unused.

// Parameter ranges of u, v, w.
override U_LO: f32;
override U_HI: f32;
override V_LO: f32;
override V_HI: f32;
override W_LO: f32;
override W_HI: f32;
// Bounding sphere of the solid, sampled from M.
override CENTER_X: f32;
override CENTER_Y: f32;
override CENTER_Z: f32;
override RADIUS: f32;

// Generated: the compiler gives the overrides and constants marked so
// their values from the Rust definitions (`shader::generated`); scalars are
// overrides (baked with the others, so no expression here folds a
// placeholder), tables constants whose placeholder it replaces. The shading
// modes (`shader::look::ShadeMode`).
override SHADE_LAMBERT: u32;
override SHADE_NORMALS: u32;
override SHADE_ITERATIONS: u32;
override SHADE_FACES: u32;
// For benchmarks: Newton steps in red and green (low, high byte), face
// solves in blue, exactly (no supersampling).
override SHADE_COUNTS: u32;
// For edge lines: the face hit plus one in red (0 on a miss), log2 of the
// ray's distance in green and blue (high, low byte), exactly.
override SHADE_IDS: u32;
// The distance along the ray to the hit (+inf on a miss) as the bytes of
// an f32 in red, green, blue and alpha (low byte first), exactly; one
// sample at the pixel's centre (`pixel`).
override SHADE_DEPTH: u32;
// Generated: the ids' log2 distances span [-DEPTH_LOG2_SPAN, DEPTH_LOG2_SPAN].
override DEPTH_LOG2_SPAN: f32;
// Generated: the gamma of Lambert shading.
override GAMMA: f32;
// Generated: the shares of the diffuse light the key and the fill give.
override KEY_WEIGHT: f32;
override FILL_WEIGHT: f32;
// Generated: the colour of each surface in `SHADE_FACES`.
const FACE_COLORS = array<vec3<f32>, 1>(vec3<f32>(0.0));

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
    // cut the solid by the section plane; w: the Newton steps the heat map
    // shows in its hottest colour.
    mode: vec4<u32>,
    // xyz: towards the key light, unit (w unused).
    key_light: vec4<f32>,
    // xyz: towards the fill light, unit (w unused).
    fill_light: vec4<f32>,
}

// The camera and style as the renderer sets them.
@group(0) @binding(0) var<uniform> view: Camera;
// What everything below reads: a copy of `view` in the renderer's pipeline
// (`view_at`), or the camera a standalone shader makes for itself
// (`shadertoy_image`).
var<private> camera: Camera;

// Generated: the shading mode of every frame where the module is built for
// one (the proxies' fragments), else SHADE_ANY (no mode's value): the
// uniform's `mode.x` picks. A software rasteriser (lavapipe) runs both
// sides of a branch under a mask, so every mode's code on every fragment;
// with the mode fixed, the others' fold away.
override SHADE_FIXED: u32;
override SHADE_ANY: u32;

// The shading mode of this frame.
fn shade_mode() -> u32 {
    return select(camera.mode.x, SHADE_FIXED, SHADE_FIXED != SHADE_ANY);
}

// `view` as read at a fragment whose pixel x is `x`: the same values, but
// the fields that branches test (the eye, the section, the modes) through an
// OR with a zero no compiler can prove zero. lavapipe (Mesa 22) compiles a
// fragment shader again for the values of the uniforms its branches test,
// on every new command buffer: every frame of the viewer (~150 ms a frame
// for the tetrahedron's outlines, ~1 s for the pillow's proxies).
fn view_at(x: f32) -> Camera {
    let zero = vec4<u32>(u32(x < 0.0));
    var c = view;
    c.eye = bitcast<vec4<f32>>(bitcast<vec4<u32>>(view.eye) | zero);
    c.section = bitcast<vec4<f32>>(bitcast<vec4<u32>>(view.section) | zero);
    c.mode = view.mode | zero;
    return c;
}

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

// Generated.
override SECTION_FACE: i32;

fn no_hit() -> Hit {
    return Hit(1e30, -1, vec3<f32>(0.0), vec3<f32>(0.0), 0u, 0u);
}

// The full-screen triangle.
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

// One surface of the boundary, as the compiler's plan has it
// (`plan::Surface`).
struct Surface {
    // xyz: the centre, w: the radius of the sphere around the surface.
    sphere: vec4<f32>,
    // xyz · p = w: the plane of a flat face.
    plane: vec4<f32>,
    // How the surface is intersected (KIND_*).
    kind: u32,
    // The index of its enclosure tree's root in `tree` (a curved or flat
    // face's).
    tree: u32,
}

// Generated: `case k` returns the plan's surface k, the last case the
// default (the template case here): a switch, as `face_box`, since the
// searches loop over the surfaces.
fn surface_at(face: u32) -> Surface {
    switch face {
        default: { return Surface(vec4<f32>(0.0), vec4<f32>(0.0), 0u, 0u); }
    }
}

// Generated: how many surfaces the plan has.
override SURFACE_COUNT: u32;

// A surface's parameter box: lo, hi of the two free parameters.
struct FaceBox {
    lo: vec2<f32>,
    hi: vec2<f32>,
}

const UNIT_BOX = FaceBox(vec2<f32>(0.0), vec2<f32>(1.0));

// Generated: `case k` returns surface k's box, the last case the default
// (the template case here). A switch, not a constant array: the paper's
// loop asks at a varying index, and reading a constant array so copies it
// first (that made the paper's method half as slow again on lavapipe).
fn face_box(face: u32) -> FaceBox {
    switch face {
        default: { return UNIT_BOX; }
    }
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
    return FACE_COLORS[face];
}

// The bytes of the hit's distance as an f32 (+inf on a miss), low first,
// each scaled to [0, 1] for a unorm target, which stores them exactly.
fn depth_bytes(hit: Hit) -> vec4<f32> {
    // +inf by its bits: a constant infinity is not valid WGSL.
    let bits = select(0x7f800000u, bitcast<u32>(hit.t), hit.face >= 0);
    return vec4<f32>(vec4<u32>(bits, bits >> 8u, bits >> 16u, bits >> 24u) & vec4<u32>(255u)) / 255.0;
}

fn shade(hit: Hit, dir: vec3<f32>) -> vec3<f32> {
    let mode = shade_mode();
    if mode == SHADE_ITERATIONS {
        return heat(f32(hit.iterations) / f32(camera.mode.w));
    }
    if mode == SHADE_COUNTS {
        let steps = min(hit.iterations, 65535u);
        return vec3<f32>(f32(steps & 255u), f32(steps >> 8u), f32(min(hit.solves, 255u))) / 255.0;
    }
    if mode == SHADE_IDS {
        let depth = (log2(max(hit.t, 1e-30)) + DEPTH_LOG2_SPAN) / (2.0 * DEPTH_LOG2_SPAN);
        let code = u32(round(clamp(depth, 0.0, 1.0) * 65535.0));
        return vec3<f32>(f32(hit.face + 1), f32(code >> 8u), f32(code & 255u)) / 255.0;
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
    let diffuse = KEY_WEIGHT * max(dot(hit.normal, camera.key_light.xyz), 0.0)
        + FILL_WEIGHT * max(dot(hit.normal, camera.fill_light.xyz), 0.0);
    let ambient = camera.forward.w;
    let intensity = ambient + (1.0 - ambient) * min(diffuse, 1.0);
    return camera.color.rgb * pow(intensity, GAMMA);
}


