// The anchor of the render bench: a solid's exported mesh, rasterised by
// a plain pipeline (positions and normals, one light, a depth test).

struct Scene {
    clip: mat4x4<f32>,
    // xyz: towards the light, unit.
    light: vec4<f32>,
}
@group(0) @binding(0) var<uniform> scene: Scene;

struct Vertex {
    @builtin(position) position: vec4<f32>,
    @location(0) normal: vec3<f32>,
}

@vertex
fn vs(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> Vertex {
    return Vertex(scene.clip * vec4<f32>(position, 1.0), normal);
}

@fragment
fn fs(v: Vertex) -> @location(0) vec4<f32> {
    let lit = 0.1 + 0.9 * abs(dot(normalize(v.normal), scene.light.xyz));
    return vec4<f32>(vec3<f32>(0.80, 0.50, 0.20) * pow(lit, 0.45), 1.0);
}
