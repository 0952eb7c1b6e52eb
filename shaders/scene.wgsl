// ---------------------------------------------------------------------------
// A scene's standalone shader (`tpps compile SCENE --target shadertoy`):
// parsed after the skeleton for that shader alone, once per shape, each
// shape's copy tracing that shape; the linked module keeps the last
// shape's entry point, whose `trace_shape` calls every shape's `trace`.

// Generated: each solid's shape, the affine map from the world to that
// shape's coordinates (its columns: the images of x, y, z and of the
// origin), and the solid's colour.
struct Placed {
    shape: u32,
    to_shape: mat4x3<f32>,
    color: vec3<f32>,
}
const PLACED = array<Placed, 1>(Placed(0u, mat4x3<f32>(), vec3<f32>(0.0)));
const PLACED_COUNT: u32 = 1u;

// Generated: a case per shape, calling that shape's `trace`.
fn trace_shape(shape: u32, origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    switch shape {
        default: {
            return trace(origin, dir);
        }
    }
}

// A scene's picture at `frag` (pixel coordinates, row 0 at the top): each
// sample's ray traced through every solid in its shape's coordinates (each
// trace starts by the shape's bounding sphere), and the nearest hit shaded
// in the world in that solid's colour.
fn scene_image(frag: vec2<f32>, resolution: vec2<f32>, mouse: vec4<f32>) -> vec4<f32> {
    camera = mouse_camera(resolution, mouse);
    let n = camera.mode.y;
    var sum = vec3<f32>(0.0);
    var s = 0u;
    loop {
        let dir = ray_direction(frag + sample_offset(s, n));
        var nearest = no_hit();
        // The nearest solid's colour (a miss shows the background).
        var color = vec3<f32>(0.0);
        for (var k = 0u; k < PLACED_COUNT; k += 1u) {
            let placed = PLACED[k];
            let linear = mat3x3<f32>(placed.to_shape[0], placed.to_shape[1], placed.to_shape[2]);
            // `trace` takes a unit direction: distances along it are the
            // world's times `stretch`.
            let along = linear * dir;
            let stretch = length(along);
            let origin = linear * camera.eye.xyz + placed.to_shape[3];
            var hit = trace_shape(placed.shape, origin, along / stretch);
            hit.t /= stretch;
            if hit.face >= 0 && hit.t < nearest.t {
                // Normals go to the world by the inverse transpose of the
                // shape's placement, the transpose of `linear`.
                hit.normal = normalize(transpose(linear) * hit.normal);
                nearest = hit;
                color = placed.color;
            }
        }
        // What `shade` lights.
        camera.color = vec4<f32>(color, 1.0);
        sum += shade(nearest, dir);
        s += 1u;
        if s >= n * n {
            break;
        }
    }
    return vec4<f32>(sum / f32(n * n), 1.0);
}

@fragment
fn fs_shadertoy_scene(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return scene_image(frag.xy, shadertoy.resolution.xy, shadertoy.mouse);
}
