// ---------------------------------------------------------------------------
// A standalone shader (`tpps compile --target shadertoy`): the camera is the
// paper's orbit driven by the mouse, and the look is baked in.
override ST_THETA: f32;
override ST_PHI: f32;
// The orbit's centre, its vertical and the horizontal where theta = 0.
override ST_TARGET_X: f32;
override ST_TARGET_Y: f32;
override ST_TARGET_Z: f32;
override ST_UP_X: f32;
override ST_UP_Y: f32;
override ST_UP_Z: f32;
override ST_FRONT_X: f32;
override ST_FRONT_Y: f32;
override ST_FRONT_Z: f32;
override ST_DISTANCE: f32;
override ST_FOCAL: f32;
override ST_AMBIENT: f32;
override ST_COLOR_R: f32;
override ST_COLOR_G: f32;
override ST_COLOR_B: f32;
override ST_BACKGROUND_R: f32;
override ST_BACKGROUND_G: f32;
override ST_BACKGROUND_B: f32;
override ST_SAMPLES: u32;
// Generated: the key and the fill light's directions in the camera's frame
// (right, up, back towards the eye).
const KEY_LIGHT = vec3<f32>(0.0);
const FILL_LIGHT = vec3<f32>(0.0);

// A direction given in the frame's (right, up, back) components, unit.
fn in_frame(components: vec3<f32>, right: vec3<f32>, up: vec3<f32>, forward: vec3<f32>) -> vec3<f32> {
    return normalize(right * components.x + up * components.y - forward * components.z);
}

// The eye at ST_DISTANCE from the target, at angles theta around the
// vertical and phi from it: the baked view until the mouse is first
// pressed, then the mouse position (x: a full turn, y: top to bottom).
fn mouse_camera(resolution: vec2<f32>, mouse: vec4<f32>) -> Camera {
    var theta = ST_THETA;
    var phi = ST_PHI;
    if mouse.x > 0.0 || mouse.y > 0.0 {
        theta = 6.2831853 * mouse.x / resolution.x;
        phi = clamp(3.1415927 * (1.0 - mouse.y / resolution.y), 0.01, 3.1315927);
    }
    let look_at = vec3<f32>(ST_TARGET_X, ST_TARGET_Y, ST_TARGET_Z);
    let vertical = vec3<f32>(ST_UP_X, ST_UP_Y, ST_UP_Z);
    let front = vec3<f32>(ST_FRONT_X, ST_FRONT_Y, ST_FRONT_Z);
    let side = cross(vertical, front);
    let back = sin(phi) * (cos(theta) * front + sin(theta) * side) + cos(phi) * vertical;
    let eye = look_at + ST_DISTANCE * back;
    let forward = -back;
    var right = cross(forward, vertical);
    if length(right) < 1e-6 {
        right = side;
    }
    right = normalize(right);
    let up = cross(right, forward);
    return Camera(
        vec4<f32>(eye, ST_FOCAL),
        vec4<f32>(right, resolution.x),
        vec4<f32>(up, resolution.y),
        vec4<f32>(forward, ST_AMBIENT),
        vec4<f32>(ST_COLOR_R, ST_COLOR_G, ST_COLOR_B, 1.0),
        vec4<f32>(ST_BACKGROUND_R, ST_BACKGROUND_G, ST_BACKGROUND_B, 1.0),
        vec4<f32>(0.0),
        vec4<u32>(SHADE_LAMBERT, ST_SAMPLES, 0u, 1u),
        vec4<f32>(in_frame(KEY_LIGHT, right, up, forward), 0.0),
        vec4<f32>(in_frame(FILL_LIGHT, right, up, forward), 0.0),
    );
}

// The standalone picture at `frag` (pixel coordinates, row 0 at the top).
fn shadertoy_image(frag: vec2<f32>, resolution: vec2<f32>, mouse: vec4<f32>) -> vec4<f32> {
    camera = mouse_camera(resolution, mouse);
    return pixel(frag);
}

// Only for the GLSL writer: what this entry point (and a scene's,
// `scene.wgsl`) reaches is the standalone shader; its interface is then
// replaced by ShaderToy's `mainImage`.
struct ShaderToyInputs {
    resolution: vec4<f32>,
    mouse: vec4<f32>,
}

@group(0) @binding(1) var<uniform> shadertoy: ShaderToyInputs;

@fragment
fn fs_shadertoy(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shadertoy_image(frag.xy, shadertoy.resolution.xy, shadertoy.mouse);
}
