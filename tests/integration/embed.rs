//! A solid drawn into the caller's render pass (`render::embed`): a plane
//! rasterised through the cylinder's middle hides the solid's lower half
//! and is hidden by its upper half, pixel for pixel where the CPU's exact
//! distances and the plane's say so. The plane is drawn before the solid
//! and again after it (so the solid's depth writes are tested too), and
//! the solid's pixels have the colours `tpps render` gives them.

use crate::common;
use tpps::render::camera::View;
use tpps::render::embed::{self, EmbeddedSolid, EmbeddedView};
use tpps::render::Draw;
use tpps::render::{Backend, RenderOptions, Renderer};

/// The plane z = HEIGHT, a square of side 2 × HALF about the z axis.
const HEIGHT: f32 = 1.5;
const HALF: f32 = 4.0;
/// The plane's colour, and the target's clear colour.
const PLANE: [u8; 4] = [20, 40, 200, 255];
const CLEAR: [u8; 4] = [204, 204, 204, 255];

/// The caller's own geometry: the square at z = HEIGHT, by `clip`.
const PLANE_SHADER: &str = "
@group(0) @binding(0) var<uniform> clip: mat4x4<f32>;
@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let corners = array<vec2<f32>, 6>(vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
                                      vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0));
    return clip * vec4<f32>(corners[i] * HALF, HEIGHT, 1.0);
}
@fragment
fn fs() -> @location(0) vec4<f32> {
    return vec4<f32>(20.0, 40.0, 200.0, 255.0) / 255.0;
}
";

#[test]
fn a_plane_and_the_solid_hide_each_other_by_depth() {
    use wgpu::util::DeviceExt;
    let gpu = common::gpu();
    let device = &gpu.device;
    let source = std::fs::read_to_string(common::root().join("examples/cylinder.tpps")).unwrap();
    let compiled = tpps::compile(&source).unwrap();
    let (w, h) = (96u32, 72u32);
    let camera = View {
        theta_deg: Some(30.0),
        phi_deg: 70.0,
        ..View::default()
    }
    .camera(&[&compiled.solid], w, h);
    let view = EmbeddedView::of(&camera, 0.1, 100.0);
    let color_format = wgpu::TextureFormat::Rgba8Unorm;
    let depth_format = wgpu::TextureFormat::Depth32Float;
    let solid = EmbeddedSolid::new(device, &compiled, color_format, depth_format).unwrap();
    let options = RenderOptions::default();
    solid.set_view(&gpu.queue, &view, &options);

    // The caller's pipeline for its plane.
    let shader = PLANE_SHADER
        .replace("HALF", &format!("{HALF:.1}"))
        .replace("HEIGHT", &format!("{HEIGHT:.1}"));
    // tpps builds wgpu for naga IR alone: naga reads the WGSL.
    let plane = embed::scene_pipeline(
        device,
        &naga::front::wgsl::parse_str(&shader).unwrap(),
        &[],
        color_format,
        depth_format,
    );
    let clip = (view.projection * view.view).as_mat4().to_cols_array();
    let clip = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&clip),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let plane_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &plane.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: clip.as_entire_binding(),
        }],
    });

    let color = embed::target(device, (w, h), color_format);
    let depth = embed::target(device, (w, h), depth_format);
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let clear = CLEAR.map(|c| c as f64 / 255.0);
        let clear = wgpu::Color {
            r: clear[0],
            g: clear[1],
            b: clear[2],
            a: 1.0,
        };
        let (color_view, depth_view) = (
            color.create_view(&Default::default()),
            depth.create_view(&Default::default()),
        );
        let mut pass = embed::scene_pass(&mut encoder, &color_view, &depth_view, clear);
        pass.set_pipeline(&plane);
        pass.set_bind_group(0, &plane_group, &[]);
        pass.draw(0..6, 0..1);
        solid.draw(&mut pass);
        // Again: only the solid's own depth keeps it in front now.
        pass.set_pipeline(&plane);
        pass.set_bind_group(0, &plane_group, &[]);
        pass.draw(0..6, 0..1);
    }
    gpu.queue.submit([encoder.finish()]);
    let image = gpu.read_image(&color).unwrap();

    // What each pixel must show, from the CPU's exact distances and the
    // plane's: 0 background, 1 plane, 2 solid; how far apart the two are,
    // and whether the pixel sees both.
    let cpu = Renderer::new(&compiled, Backend::Cpu).unwrap();
    let solid_depth = cpu.depth(&camera, &options).unwrap();
    let frame = camera.frame();
    let radius = compiled.solid.bounds().radius;
    let mut expected = vec![(0u8, f64::INFINITY, false); (w * h) as usize];
    for r in 0..h {
        for c in 0..w {
            let dir = camera.direction(&frame, c as f64 + 0.5, r as f64 + 0.5);
            let t_plane = (HEIGHT as f64 - camera.eye.z) / dir.z;
            let at = camera.eye + dir * t_plane;
            let on_plane = t_plane > 0.0 && at.x.abs() < HALF as f64 && at.y.abs() < HALF as f64;
            let t_plane = if on_plane { t_plane } else { f64::INFINITY };
            let t_solid = solid_depth.at(c, r) as f64;
            let class = match (t_solid.is_finite(), on_plane) {
                (false, false) => 0,
                _ if t_solid < t_plane => 2,
                _ => 1,
            };
            let both = on_plane && t_solid.is_finite();
            expected[(r * w + c) as usize] = (class, (t_solid - t_plane).abs(), both);
        }
    }
    // The solid as `tpps render` draws it from the same camera.
    let alone = Renderer::on_gpu(gpu, &compiled)
        .unwrap()
        .render(&camera, &options, &tpps::render::Progress::hidden())
        .unwrap();
    let seen = |p: [u8; 4]| match p {
        CLEAR => 0u8,
        PLANE => 1,
        _ => 2,
    };
    let (mut solid_in_front, mut plane_in_front, mut wrong) = (0, 0, Vec::new());
    for r in 1..h - 1 {
        for c in 1..w - 1 {
            let k = (r * w + c) as usize;
            let (class, gap, both) = expected[k];
            // Not where the two are within a sliver of each other, nor on a
            // border between what pixels show.
            let near = [k - 1, k + 1, k - w as usize, k + w as usize];
            if gap < 0.01 * radius || near.iter().any(|&n| expected[n].0 != class) {
                continue;
            }
            match class {
                2 if both => solid_in_front += 1,
                1 if both => plane_in_front += 1,
                _ => {}
            }
            let pixel = image.pixel(c, r);
            let recoloured =
                class == 2 && (0..3).any(|k| pixel[k].abs_diff(alone.pixel(c, r)[k]) > 2);
            if seen(pixel) != class || recoloured {
                wrong.push((c, r, class, pixel));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{} pixels show the wrong one, the first {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(6)]
    );
    assert!(
        solid_in_front > 200 && plane_in_front > 200,
        "both ways: the solid before the plane at {solid_in_front} pixels, the plane before the solid at {plane_in_front}"
    );
}
