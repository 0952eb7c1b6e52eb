//! `--target shadertoy`: the file pastes into ShaderToy as it is. Wrapped in
//! ShaderToy's prelude it passes glslangValidator for every example, and
//! rendered through a Vulkan form of that prelude (glslang → SPIR-V → wgpu)
//! it draws what `tpps render` draws, for the baked view and for a mouse
//! position.

use crate::common;
use tpps::render::Draw;

use tpps::render::camera::View;
use tpps::render::gpu::{GpuRenderer, FORMAT};
use tpps::render::{Image, Progress, RenderOptions};
use tpps::shader::StandaloneLook;
use tpps::Method;

/// The look `tpps compile --target shadertoy` bakes: the default view of
/// `solids` (one, or a scene's), framed for a 16:9 canvas.
fn look(solids: &[&tpps::solid::Solid]) -> StandaloneLook {
    View::default()
        .standalone(&RenderOptions::default(), solids, 16, 9)
        .unwrap()
}

fn shadertoy(compiled: &tpps::Compiled) -> String {
    compiled.shadertoy(&look(&[&compiled.solid])).unwrap()
}

/// The scene of `examples/scenes/{name}.tpps`.
fn example_scene(name: &str) -> tpps::Scene {
    let path = common::root().join(format!("examples/scenes/{name}.tpps"));
    let (scene, _) = tpps::check_scene_at(&std::fs::read_to_string(&path).unwrap(), &path);
    scene.unwrap()
}

/// Asserts that `code` pastes into ShaderToy: a `mainImage`, nothing
/// ShaderToy provides itself, and glslangValidator's pass in ShaderToy's
/// prelude (the file `{name}.frag`).
fn assert_pastes(name: &str, code: &str) {
    assert!(code.contains("void mainImage(out vec4 fragColor, in vec2 fragCoord)"));
    for own in ["#version", "uniform", "layout(", "void main("] {
        assert!(
            !code.contains(own),
            "{name}: ShaderToy provides `{own}` itself"
        );
    }
    let path = temp(&format!("{name}.frag"));
    std::fs::write(&path, webgl_prelude(code)).unwrap();
    let out = common::run_tool("glslangValidator", &[path.as_os_str()]);
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

/// What ShaderToy puts around the Image tab's code (WebGL 2).
fn webgl_prelude(code: &str) -> String {
    format!(
        "#version 300 es\nprecision highp float;\nprecision highp int;\n\
         uniform vec3 iResolution;\nuniform float iTime;\nuniform float iTimeDelta;\n\
         uniform int iFrame;\nuniform vec4 iMouse;\nuniform vec4 iDate;\n\
         uniform sampler2D iChannel0;\nout vec4 shadertoy_out;\n{code}\n\
         void main() {{ mainImage(shadertoy_out, gl_FragCoord.xy); }}\n"
    )
}

/// The same for Vulkan: the inputs in a block, and fragCoord counted from
/// the bottom as in WebGL.
fn vulkan_prelude(code: &str) -> String {
    format!(
        "#version 310 es\nprecision highp float;\nprecision highp int;\n\
         layout(std140, set = 0, binding = 0) uniform ShaderToy {{ vec3 iResolution; float iTime; vec4 iMouse; }};\n\
         layout(location = 0) out vec4 shadertoy_out;\n{code}\n\
         void main() {{ mainImage(shadertoy_out, vec2(gl_FragCoord.x, iResolution.y - gl_FragCoord.y)); }}\n"
    )
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tpps-shadertoy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn every_example_pastes_into_shadertoy() {
    for (name, source) in common::examples() {
        for method in [Method::Exact, Method::Paper] {
            let compiled = tpps::compile_with(&source, method).unwrap();
            assert_pastes(&format!("{name}-{method:?}"), &shadertoy(&compiled));
        }
    }
}

/// Renders an exported shader, `code`, through the Vulkan prelude, after
/// the full-screen triangle of `vertex` (a module of tpps's skeleton).
fn render_exported(
    gpu: &GpuRenderer,
    (code, vertex): (&str, &naga::Module),
    size: (u32, u32),
    mouse: [f32; 2],
) -> Image {
    // Named for the code: tests run side by side.
    let stem = format!("vulkan-{:016x}", {
        use std::hash::{Hash, Hasher};
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        code.hash(&mut hasher);
        hasher.finish()
    });
    let frag = temp(&format!("{stem}.frag"));
    let spv = temp(&format!("{stem}.spv"));
    std::fs::write(&frag, vulkan_prelude(code)).unwrap();
    let out = common::run_tool(
        "glslangValidator",
        &[
            "-V".as_ref(),
            "-S".as_ref(),
            "frag".as_ref(),
            frag.as_os_str(),
            "-o".as_ref(),
            spv.as_os_str(),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let words = std::fs::read(&spv).unwrap();
    let module = naga::front::spv::parse_u8_slice(&words, &naga::front::spv::Options::default())
        .expect("naga reads glslang's SPIR-V");
    // The full-screen triangle is the ray caster's own vertex stage.
    let pipeline = gpu
        .pipeline_from((vertex, "vs_main"), (&module, "main"), &[], FORMAT, 32)
        .unwrap();
    let floats = [
        size.0 as f32,
        size.1 as f32,
        1.0,
        0.0,
        mouse[0],
        mouse[1],
        0.0,
        0.0,
    ];
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    gpu.write_uniforms(&pipeline, &bytes);
    gpu.draw_image(&pipeline, size.0, size.1, &Progress::hidden())
        .unwrap()
}

/// Asserts that the exported shader drew `expected` (`what`: which view):
/// something is in the picture, and at most 1 pixel in 1000 differs by
/// more than a rounding step. The camera is computed in f32 in the shader,
/// in f64 for `tpps render`: silhouette pixels may flip, nothing more.
fn assert_draws(what: &str, expected: &Image, exported: &Image) {
    let hits = expected
        .rgba
        .chunks(4)
        .filter(|p| p[..3] != [204, 204, 204])
        .count();
    assert!(hits > 200, "{what}: nothing in the picture");
    let differ = expected
        .rgba
        .chunks(4)
        .zip(exported.rgba.chunks(4))
        .filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > 2))
        .count();
    assert!(
        differ <= expected.rgba.len() / 4 / 1000,
        "{what}: {differ} pixels differ"
    );
}

/// The view a standalone shader shows at `mouse` on a canvas of `size`:
/// the baked one until the mouse is pressed; then x is a full turn and y
/// runs from phi = 180° at the bottom to 0° at the top, about the baked
/// target.
fn mouse_view(baked: &StandaloneLook, mouse: [f32; 2], size: (u32, u32)) -> View {
    let (theta, phi) = match mouse {
        [0.0, 0.0] => (baked.theta.to_degrees(), baked.phi.to_degrees()),
        [x, y] => (
            360.0 * x as f64 / size.0 as f64,
            180.0 * (1.0 - y as f64 / size.1 as f64),
        ),
    };
    View {
        theta_deg: Some(theta),
        phi_deg: phi,
        target: Some(baked.target),
        distance: Some(baked.distance),
        ..View::default()
    }
}

#[test]
fn the_exported_shader_draws_what_tpps_render_draws() {
    let gpu = common::gpu();
    let size = (96, 72);
    for name in ["tetrahedron", "ball", "torus-sector"] {
        let source =
            std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
        let compiled = tpps::compile(&source).unwrap();
        let baked = look(&[&compiled.solid]);
        for mouse in [[0.0, 0.0], [24.0, 36.0], [80.0, 54.0]] {
            let camera = mouse_view(&baked, mouse, size).camera(&[&compiled.solid], size.0, size.1);
            let expected = gpu
                .render(
                    &compiled,
                    &camera,
                    &RenderOptions::default(),
                    &Progress::hidden(),
                )
                .unwrap();
            let code = shadertoy(&compiled);
            let exported = render_exported(gpu, (&code, compiled.naga_module()), size, mouse);
            assert_draws(&format!("{name} at {mouse:?}"), &expected, &exported);
        }
    }
}

#[test]
fn the_cli_writes_the_same_file() {
    let out = common::tpps(&["compile", "examples/cone.tpps", "--target", "shadertoy"]);
    common::assert_succeeded(&out);
    let source = std::fs::read_to_string(common::root().join("examples/cone.tpps")).unwrap();
    let compiled = tpps::compile(&source).unwrap();
    assert_eq!(String::from_utf8(out.stdout).unwrap(), shadertoy(&compiled));
    // A scene's, framed about all its solids.
    let out = common::tpps(&[
        "compile",
        "examples/scenes/stair.tpps",
        "--target",
        "shadertoy",
    ]);
    common::assert_succeeded(&out);
    let scene = example_scene("stair");
    let solids: Vec<&tpps::solid::Solid> = scene.solids.iter().map(|s| &s.solid).collect();
    let compiled = tpps::compile_scene(&scene, tpps::Variant::default()).unwrap();
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        compiled.shadertoy(&look(&solids)).unwrap()
    );
}

#[test]
fn a_scenes_shader_pastes_and_draws_what_the_scene_renderer_draws() {
    let gpu = common::gpu();
    let size = (96, 72);
    // A curved part and its mirror image: one shape, placed with det < 0.
    let mirrored = tpps::check_scene(
        "part horn(x, m) {\n    M = (x + m*0.5*u*cos(pi*v), 0.5*u*sin(pi*v), w*(0.3 + 0.2*u))\n}\n\
         solid left = horn(0, 1) color (0.9, 0.3, 0.2)\n\
         solid right = horn(1.2, -1) color (0.2, 0.5, 0.9)\n",
    )
    .unwrap();
    assert_eq!(mirrored.shapes().len(), 1);
    // A folded solid (its fold drawn as boundary) beside a box.
    let folded = tpps::check_scene(
        "solid sheet color (0.8, 0.5, 0.2) {\n    M = (2*sin(pi*u), 3*v, w + u)\n}\n\
         solid block {\n    M = (3 + u, v, w)\n}\n",
    )
    .unwrap();
    let scenes = [
        ("stair", example_scene("stair")),
        ("pavilion", example_scene("pavilion")),
        ("mirrored", mirrored),
        ("folded", folded),
    ];
    for (name, scene) in scenes {
        let compiled = tpps::compile_scene(&scene, tpps::Variant::default()).unwrap();
        let solids: Vec<&tpps::solid::Solid> = scene.solids.iter().map(|s| &s.solid).collect();
        let baked = look(&solids);
        let code = compiled.shadertoy(&baked).unwrap();
        assert!(
            code.contains(&format!("const uint PLACED_COUNT = {}u;", solids.len())),
            "{name}: a row a solid"
        );
        assert_pastes(&format!("{name}-scene"), &code);
        let renderer = tpps::render::scene::SceneRenderer::new(
            &common::compiled_solids(&scene, tpps::Variant::default()),
            tpps::render::Backend::Cpu,
        )
        .unwrap();
        for mouse in [[0.0, 0.0], [72.0, 30.0]] {
            let camera = mouse_view(&baked, mouse, size).camera(&solids, size.0, size.1);
            let expected = renderer
                .render(&camera, &RenderOptions::default(), &Progress::hidden())
                .unwrap();
            let exported = render_exported(gpu, (&code, compiled.naga_module()), size, mouse);
            assert_draws(&format!("{name} at {mouse:?}"), &expected, &exported);
        }
    }
}

/// A look the solid cannot take (its eye beyond the range of f32) is the
/// user's to fix: the check's diagnostic (E0024) comes through as it is,
/// not as an internal compiler error.
#[test]
fn a_look_beyond_f32_is_refused_with_the_diagnostic() {
    let source = std::fs::read_to_string(common::root().join("examples/ball.tpps")).unwrap();
    let compiled = common::compiled("ball", &source, Method::Exact);
    let far = View {
        distance: Some(1e39),
        ..View::default()
    };
    let look = far
        .standalone(&RenderOptions::default(), &[&compiled.solid], 16, 9)
        .unwrap();
    match compiled.shadertoy(&look) {
        Err(tpps::ExportError::Refused(d)) => {
            assert_eq!(d.0[0].code, tpps::diagnostic::Code::F32Range, "{d}")
        }
        other => panic!("expected E0024, got {other:?}"),
    }
}
