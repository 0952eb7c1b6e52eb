// ---------------------------------------------------------------------------
// Drawing the solid into a render pass that holds other geometry
// (`render::embed`): the caller's camera is its view-projection matrix, and
// the fragment writes the hit's exact depth, so the depth test sorts the
// solid against everything else both ways. Each pixel's ray starts on the
// near plane and runs through the pixel, its direction from the point
// halfway in depth (so a far plane at infinity does too), both unprojected
// by the matrix's inverse; a pixel that misses the solid is discarded.

// The caller's camera: `clip` takes the solid's coordinates to clip space
// (wgpu's: x, y in [-1, 1], depth z / w in [0, 1], 0 at the near plane),
// `unclip` is its inverse, and `viewport` the part of the target the pass
// draws into (xy: its top-left corner, zw: its size, in pixels). Where the
// solid is a shape placed in a scene, `placement` takes its coordinates to
// the world's (the camera's eye, lights and section are the world's: the
// section as the shape's coordinates see it) and `normals` its normals (the
// inverse transpose); both are the identity for a solid drawn as it is.
struct Embedding {
    clip: mat4x4<f32>,
    unclip: mat4x4<f32>,
    viewport: vec4<f32>,
    placement: mat4x4<f32>,
    normals: mat3x3<f32>,
}

@group(0) @binding(1) var<uniform> embedding: Embedding;

struct EmbeddedFragment {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

@fragment
fn fs_embed(@builtin(position) frag: vec4<f32>) -> EmbeddedFragment {
    camera = view_at(frag.x);
    let at = (frag.xy - embedding.viewport.xy) / embedding.viewport.zw;
    let ndc = vec2<f32>(2.0 * at.x - 1.0, 1.0 - 2.0 * at.y);
    let near = embedding.unclip * vec4<f32>(ndc, 0.0, 1.0);
    let beyond = embedding.unclip * vec4<f32>(ndc, 0.5, 1.0);
    let origin = near.xyz / near.w;
    let dir = normalize(beyond.xyz / beyond.w - origin);
    let hit = trace(origin, dir);
    if hit.face < 0 {
        discard;
    }
    let local = vec4<f32>(origin + dir * hit.t, 1.0);
    let clip = embedding.clip * local;
    // Shaded in the world: its normal, and its distance from the eye.
    var seen = hit;
    seen.normal = normalize(embedding.normals * hit.normal);
    seen.t = distance((embedding.placement * local).xyz, camera.eye.xyz);
    var color = vec4<f32>(shade(seen, dir), 1.0);
    if shade_mode() == SHADE_DEPTH {
        color = depth_bytes(seen);
    }
    return EmbeddedFragment(color, clip.z / clip.w);
}

