// The analytic limit for the tetrahedron benchmark: the paper's tetrahedron
// ABCD written by hand as four triangles, intersected in closed form
// (Möller–Trumbore), with the camera uniform and Lambert shading of
// shaders/common.wgsl. Not generated: the bound tpps's output is held to.

struct Camera {
    eye: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    forward: vec4<f32>,
    color: vec4<f32>,
    background: vec4<f32>,
    section: vec4<f32>,
    mode: vec4<u32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

const A = vec3<f32>(0.0, 0.0, 0.0);
const B = vec3<f32>(3.0, 5.0, 0.0);
const C = vec3<f32>(8.0, 3.0, 0.0);
const D = vec3<f32>(4.0, 2.0, 7.0);

// t of the hit with triangle (p0, p1, p2), or 1e30.
fn triangle(origin: vec3<f32>, dir: vec3<f32>, p0: vec3<f32>, p1: vec3<f32>, p2: vec3<f32>) -> f32 {
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let h = cross(dir, e2);
    let det = dot(e1, h);
    if abs(det) < 1e-12 {
        return 1e30;
    }
    let s = origin - p0;
    let u = dot(s, h) / det;
    let q = cross(s, e1);
    let v = dot(dir, q) / det;
    let t = dot(e2, q) / det;
    if u < 0.0 || v < 0.0 || u + v > 1.0 || t <= 0.0 {
        return 1e30;
    }
    return t;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let width = camera.right.w;
    let height = camera.up.w;
    let x = (frag.x - 0.5 * width) / height;
    let y = (0.5 * height - frag.y) / height;
    let dir = normalize(camera.right.xyz * x + camera.up.xyz * y + camera.forward.xyz * camera.eye.w);
    let origin = camera.eye.xyz;
    var corners = array<vec3<f32>, 12>(A, B, C, A, B, D, B, C, D, C, A, D);
    var best = 1e30;
    var normal = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let p0 = corners[3u * k];
        let p1 = corners[3u * k + 1u];
        let p2 = corners[3u * k + 2u];
        let t = triangle(origin, dir, p0, p1, p2);
        if t < best {
            best = t;
            normal = normalize(cross(p1 - p0, p2 - p0));
        }
    }
    if best >= 1e30 {
        return vec4<f32>(camera.background.rgb, 1.0);
    }
    normal = select(normal, -normal, dot(normal, dir) > 0.0);
    let light = normalize(camera.up.xyz * 0.6 - camera.right.xyz * 0.4 - camera.forward.xyz);
    let ambient = camera.forward.w;
    let intensity = ambient + (1.0 - ambient) * max(dot(normal, light), 0.0);
    return vec4<f32>(camera.color.rgb * pow(intensity, 0.45), 1.0);
}
