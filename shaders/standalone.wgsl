// ---------------------------------------------------------------------------
// A standalone shader (`tpps compile --target shadertoy`): the camera is the
// paper's orbit driven by the mouse, and the look is baked in.
override ST_THETA: f32;
override ST_PHI: f32;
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
