// ---------------------------------------------------------------------------
// The method the compiler chose: it retargets this call to `trace_paper` for
// `--method paper`. This and the entry point that calls it come last, so that
// both methods precede `trace` in naga's function arena, as callees must.
fn trace(origin: vec3<f32>, dir: vec3<f32>) -> Hit {
    return trace_exact(origin, dir);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    camera = view_at(frag.x);
    return pixel(frag.xy);
}

// Sample s of a pixel's n×n: where it lies from the pixel's centre.
fn sample_offset(s: u32, n: u32) -> vec2<f32> {
    return (vec2<f32>(f32(s % n), f32(s / n)) + 0.5) / f32(n) - 0.5;
}

// The colour at a position in pixel coordinates (row 0 at the top). The
// ray is traced at one place (an inlining compiler copies the search into
// each), for depth at the pixel's centre.
fn pixel(frag: vec2<f32>) -> vec4<f32> {
    let depth = shade_mode() == SHADE_DEPTH;
    let n = select(max(camera.mode.y, 1u), 1u, depth);
    var sum = vec3<f32>(0.0);
    // n×n samples, as a loop that tests at its end: software rasterisers
    // run the one-sample case as fast as straight-line code this way.
    var s = 0u;
    loop {
        let dir = ray_direction(frag + sample_offset(s, n));
        let hit = trace(camera.eye.xyz, dir);
        if depth {
            return depth_bytes(hit);
        }
        sum += shade(hit, dir);
        s += 1u;
        if s >= n * n {
            break;
        }
    }
    return vec4<f32>(sum / f32(n * n), 1.0);
}
