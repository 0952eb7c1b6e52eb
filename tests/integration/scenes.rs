//! Scenes: several solids of one file checked, drawn together (each hiding
//! the others by depth, GPU and CPU alike) and exported one object each.

use crate::common;
use tpps::render::camera::View;
use tpps::render::scene::SceneRenderer;
use tpps::render::Draw;
use tpps::render::{Backend, Progress, RenderOptions};

const SLAB_AND_COLUMN: &str = "
h = 2
solid slab color (0.5, 0.5, 0.5) {
    M = (4*u, 4*v, 0.3*w)
}
solid column color (0.9, 0.2, 0.1) {
    param w in [0.3, h]
    M = (2 + 0.4*u*cos(2*pi*v), 2 + 0.4*u*sin(2*pi*v), w)
}
";

fn compiled_scene(source: &str) -> Vec<(tpps::Compiled, Option<[f64; 3]>)> {
    compiled_scene_for(source, tpps::Variant::default())
}

fn compiled_scene_for(
    source: &str,
    variant: tpps::Variant,
) -> Vec<(tpps::Compiled, Option<[f64; 3]>)> {
    common::compiled_solids(&tpps::check_scene(source).unwrap(), variant)
}

#[test]
fn blocks_are_solids_with_their_names_colours_and_shared_names() {
    let scene = tpps::check_scene(SLAB_AND_COLUMN).unwrap();
    assert_eq!(scene.names(), ["slab", "column"]);
    assert_eq!(scene.solids[1].color, Some([0.9, 0.2, 0.1]));
    // The column sees the top-level `h`: it reaches z = 2.
    let bounds = scene.solids[1].solid.bounds();
    assert!((bounds.max.z - 2.0).abs() < 1e-9, "{bounds:?}");
    // Asked for one solid, the library points at the second.
    let e = tpps::check_source(SLAB_AND_COLUMN).unwrap_err();
    assert_eq!(e.0[0].code, tpps::diagnostic::Code::SceneNotSolid);
    // A plain file is a scene of one solid, `M`.
    let one = tpps::check_scene("M = (u, v, w)").unwrap();
    assert!(!one.has_blocks());
    assert_eq!(one.names(), ["M"]);
}

#[test]
fn nearer_solids_hide_farther_ones_on_gpu_and_cpu_alike() {
    let solids = compiled_scene(SLAB_AND_COLUMN);
    let all: Vec<&tpps::solid::Solid> = solids.iter().map(|(c, _)| &c.solid).collect();
    let camera = View::default().camera(&all, 160, 120);
    let options = RenderOptions::default();
    let draw = |backend| {
        let renderer = SceneRenderer::new(&solids, backend).unwrap();
        let image = renderer
            .render(&camera, &options, &Progress::hidden())
            .unwrap();
        let depth = renderer.depth(&camera, &options).unwrap();
        (image, depth)
    };
    let (cpu, cpu_depth) = draw(Backend::Cpu);
    let (gpu, gpu_depth) = draw(Backend::Gpu);
    // The column's axis halfway up lies in front of the slab: the pixel
    // there is the column's red, at the column's near side.
    let (x, y) = camera
        .project(tpps::geom::DVec3::new(2.0, 2.0, 1.2))
        .unwrap();
    let (c, r) = (x as u32, y as u32);
    for (image, depth) in [(&cpu, &cpu_depth), (&gpu, &gpu_depth)] {
        let [red, green, blue, _] = image.pixel(c, r);
        assert!(red > 2 * green && red > 2 * blue, "{:?}", image.pixel(c, r));
        let to_axis = (camera.eye - tpps::geom::DVec3::new(2.0, 2.0, 1.2)).length();
        let t = depth.at(c, r) as f64;
        assert!(t < to_axis && t > to_axis - 0.5, "{t} against {to_axis}");
    }
    // The slab's near corner shows grey.
    let (x, y) = camera
        .project(tpps::geom::DVec3::new(3.9, 0.1, 0.3))
        .unwrap();
    let [red, green, blue, _] = cpu.pixel(x as u32, y as u32);
    assert!(
        red.abs_diff(green) < 8 && green.abs_diff(blue) < 8,
        "{red} {green} {blue}"
    );
    // GPU and CPU agree but for a few silhouette pixels.
    let background = options.style.background.map(tpps::render::to_byte);
    let differ = common::end_to_end::mask_differences(&cpu, &gpu, background);
    assert!(differ <= 160 * 120 / 100, "{differ} pixels differ in mask");
    let apart = cpu_depth
        .depth
        .iter()
        .zip(&gpu_depth.depth)
        .filter(|(a, b)| (*a - *b).abs() > 1e-3 * a.abs().max(1.0) && a.is_finite())
        .count();
    assert!(apart <= 160 * 120 / 100, "{apart} depths differ");
}

/// Copies of two parts, moved, scaled, mirrored and turned about z: two
/// shapes for seven solids (the beams at three heights: coplanar faces of
/// two solids are a tie the GPU's f32 depth breaks pixel by pixel).
const PLACED_COPIES: &str = "
part post(x, y, s) {
    M = (x + s*0.3*u*cos(2*pi*v), y + 0.3*u*sin(2*pi*v), 2*s*w)
}
part beam(x, t, h) {
    M = (x + (3*u - 1.5)*cos(t) - (0.4*v - 0.2)*sin(t), (3*u - 1.5)*sin(t) + (0.4*v - 0.2)*cos(t), h + 0.3*w)
}
solid a = post(0, 0, 1) color (0.9, 0.3, 0.2)
solid b = post(1.5, 0, 0.8) color (0.2, 0.8, 0.3)
solid c = post(0, 1.5, -1.2) color (0.2, 0.3, 0.9)
solid d = post(1.5, 1.5, 1.1) color (0.9, 0.8, 0.2)
solid e = beam(0.75, 0, 2) color (0.6, 0.6, 0.6)
solid f = beam(0.75, 1.2, 2.2) color (0.8, 0.4, 0.8)
solid g = beam(0.75, -0.6, 2.4) color (0.4, 0.8, 0.8)
";

#[test]
fn placed_shapes_on_the_gpu_match_each_solid_on_the_cpu() {
    let scene = tpps::check_scene(PLACED_COPIES).unwrap();
    let shapes = scene.shapes();
    assert_eq!(shapes.len(), 2, "{shapes:?}");
    assert_eq!(shapes[0].instances.len(), 4);
    let variant = tpps::Variant {
        section: true,
        ..Default::default()
    };
    let solids = compiled_scene_for(PLACED_COPIES, variant);
    let all: Vec<&tpps::solid::Solid> = solids.iter().map(|(c, _)| &c.solid).collect();
    let camera = View::default().camera(&all, 160, 120);
    let background = RenderOptions::default()
        .style
        .background
        .map(tpps::render::to_byte);
    let cut = tpps::geom::Plane::new(tpps::geom::DVec3::new(1.0, 1.0, 0.5), 2.0).unwrap();
    let (cpu, gpu) = (
        SceneRenderer::new(&solids, Backend::Cpu).unwrap(),
        SceneRenderer::new(&solids, Backend::Gpu).unwrap(),
    );
    for section in [None, Some(cut)] {
        let options = RenderOptions {
            section,
            ..RenderOptions::default()
        };
        let [c, g] =
            [&cpu, &gpu].map(|r| r.render(&camera, &options, &Progress::hidden()).unwrap());
        let differ = common::end_to_end::mask_differences(&c, &g, background);
        // Colours: the solid seen and its light, but for silhouettes.
        let shaded = c
            .rgba
            .chunks(4)
            .zip(g.rgba.chunks(4))
            .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 6))
            .count();
        assert!(
            differ <= 160 * 120 / 1000,
            "{section:?}: {differ} pixels differ in mask"
        );
        assert!(
            shaded <= 160 * 120 / 200,
            "{section:?}: {shaded} pixels differ in colour"
        );
        let [dc, dg] = [&cpu, &gpu].map(|r| r.depth(&camera, &options).unwrap());
        let apart = dc
            .depth
            .iter()
            .zip(&dg.depth)
            .filter(|(a, b)| a.is_finite() && (*a - *b).abs() > 1e-3 * a.abs())
            .count();
        assert!(
            apart <= 160 * 120 / 1000,
            "{section:?}: {apart} depths differ"
        );
    }
}

#[test]
fn commands_take_the_scene_or_one_solid() {
    let dir = std::env::temp_dir().join(format!("tpps-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.tpps");
    std::fs::write(&scene, SLAB_AND_COLUMN).unwrap();
    let scene = scene.to_str().unwrap();
    let out = common::tpps(&["check", scene, "--stats"]);
    common::assert_succeeded(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("solids: 2\nshapes: 2 ") && text.contains("\nsolid slab:\n"),
        "{text}"
    );
    assert!(text.contains("solid column:"), "{text}");
    // One OBJ object a solid, its colour in the MTL beside it.
    let obj = dir.join("scene.obj");
    common::assert_succeeded(&common::tpps(&[
        "export",
        scene,
        "-o",
        obj.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&obj).unwrap();
    assert!(
        text.contains("mtllib scene.mtl\no slab\nusemtl slab\n"),
        "{text:.200}"
    );
    assert_eq!(text.matches("\no ").count(), 2);
    let mtl = std::fs::read_to_string(dir.join("scene.mtl")).unwrap();
    assert!(mtl.contains("newmtl column\nKd 0.9 0.2 0.1"), "{mtl}");
    // 3MF: an object a solid, named, coloured by a base material.
    let package = dir.join("scene.3mf");
    common::assert_succeeded(&common::tpps(&[
        "export",
        scene,
        "-o",
        package.to_str().unwrap(),
    ]));
    let model = lib3mf::Model::from_reader(std::fs::File::open(&package).unwrap()).unwrap();
    let objects = &model.resources.objects;
    let names: Vec<_> = objects.iter().map(|o| o.name.clone().unwrap()).collect();
    assert_eq!(names, ["slab", "column"]);
    let materials = &model.resources.base_material_groups[0].materials;
    let column = &materials[objects[1].pindex.unwrap()];
    assert_eq!(column.displaycolor, (230, 51, 26, 255));
    assert_eq!(model.build.items.len(), 2);
    assert!(objects
        .iter()
        .all(|o| o.mesh.as_ref().unwrap().triangles.len() >= 12));
    // An STL holds one body.
    let stl = dir.join("scene.stl");
    let out = common::tpps(&["export", scene, "-o", stl.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--solid NAME"));
    // --solid picks one; a name the file lacks is an error naming those it has.
    let png = dir.join("column.png");
    let png = png.to_str().unwrap();
    let args = [
        "render", scene, "--solid", "column", "-o", png, "--cpu", "--width", "64", "--height", "48",
    ];
    common::assert_succeeded(&common::tpps(&args));
    let out = common::tpps(&["compile", scene, "--solid", "colum"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no solid `colum` (did you mean `column`?); it holds slab, column"),
        "{err}"
    );
    // Intersect reports each solid: a vertical line through the column's
    // axis is inside the slab, then inside the column.
    let out = common::tpps(&[
        "intersect",
        scene,
        "--from",
        "2,2,-1",
        "--to",
        "2,2,3",
        "--json",
    ]);
    common::assert_succeeded(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let solids = json["solids"].as_array().unwrap();
    assert_eq!(solids.len(), 2);
    assert_eq!(solids[1]["solid"], "column");
    let inside = |k: usize| solids[k]["inside"][0].as_array().unwrap().clone();
    let z = |t: &serde_json::Value| -1.0 + 4.0 * t.as_f64().unwrap();
    let (slab, column) = (inside(0), inside(1));
    assert!((z(&slab[0]) - 0.0).abs() < 1e-6 && (z(&slab[1]) - 0.3).abs() < 1e-6);
    assert!((z(&column[0]) - 0.3).abs() < 1e-6 && (z(&column[1]) - 2.0).abs() < 1e-6);
    // Measure gives each solid and the total volume.
    let out = common::tpps(&["measure", scene, "--json"]);
    common::assert_succeeded(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let total = json["total_volume"]["value"].as_f64().unwrap();
    let column = std::f64::consts::PI * 0.4 * 0.4 * 1.7;
    assert!((total - (4.8 + column)).abs() < 1e-6, "{total}");
    assert_eq!(json["solids"][0]["solid"], "slab");
    // A turntable of the scene.
    let gif = dir.join("scene.gif");
    let args = [
        "render",
        scene,
        "--turntable",
        "3",
        "-o",
        gif.to_str().unwrap(),
        "--cpu",
        "--width",
        "40",
        "--height",
        "30",
    ];
    common::assert_succeeded(&common::tpps(&args));
    assert!(std::fs::read(&gif).unwrap().starts_with(b"GIF89a"));
    // The whole scene compiles to one module, its shapes' entry points
    // named; a target of one entry point a file asks for one solid.
    let out = common::tpps(&["compile", scene]);
    common::assert_succeeded(&out);
    let wgsl = String::from_utf8_lossy(&out.stdout);
    assert!(
        wgsl.contains("fn fs_embed_a(") && wgsl.contains("fn fs_embed_b("),
        "{wgsl}"
    );
    let out = common::tpps(&["compile", scene, "--target", "glsl"]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(
        text.contains("--solid NAME") && text.contains("slab, column"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The stair of `examples/` with `steps` steps.
fn stair(steps: usize) -> String {
    let path = common::root().join("examples/scenes/stair.tpps");
    let source = std::fs::read_to_string(path).unwrap();
    assert!(source.contains("for i in [0, 11]"));
    source.replace("for i in [0, 11]", &format!("for i in [0, {}]", steps - 1))
}

#[test]
fn a_scene_compiles_to_one_module_that_grows_with_its_shapes_not_its_solids() {
    let compile = |source: &str| {
        let scene = tpps::check_scene(source).unwrap();
        tpps::compile_scene(&scene, tpps::Variant::default()).unwrap()
    };
    let (three, twelve) = (compile(&stair(3)), compile(&stair(12)));
    assert_eq!(twelve.shapes.len(), 2);
    assert_eq!(twelve.shapes[0].solids.len(), 12);
    // The module of twelve steps is the module of three: only the comment
    // listing the solids is longer.
    let code = |c: &tpps::CompiledScene| {
        let wgsl = c.wgsl().unwrap();
        wgsl.lines()
            .filter(|l| !l.starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(code(&three), code(&twelve));
    let entries: Vec<&str> = twelve
        .naga_module()
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(entries, ["vs_main", "fs_embed_a", "fs_embed_b"]);
    // What the shapes share is there once: fewer functions than two
    // solids' modules hold.
    let one = tpps::compile("M = (u, v, w)").unwrap();
    let functions = twelve.naga_module().functions.len();
    assert!(
        functions < 2 * one.naga_module().functions.len(),
        "{functions} functions"
    );
    // Every consumer takes it: naga reads its WGSL back, spirv-val passes
    // its SPIR-V, and the MSL and HLSL writers write it.
    let wgsl = twelve.wgsl().unwrap();
    let module = naga::front::wgsl::parse_str(&wgsl).unwrap();
    naga::valid::Validator::new(Default::default(), Default::default())
        .validate(&module)
        .unwrap();
    let spv = common::end_to_end::scratch_file("spv");
    let words = twelve.spirv().unwrap();
    std::fs::write(
        &spv,
        words
            .iter()
            .flat_map(|w| w.to_le_bytes())
            .collect::<Vec<u8>>(),
    )
    .unwrap();
    let out = common::run_tool("spirv-val", &[spv.as_os_str()]);
    std::fs::remove_file(&spv).unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(twelve.msl().unwrap().contains("fs_embed_b"));
    assert!(twelve.hlsl().unwrap().contains("fs_embed_b"));
}

#[test]
fn the_example_scenes_check_and_render() {
    let scenes = std::fs::read_dir(common::root().join("examples/scenes")).unwrap();
    let files = scenes.map(|e| e.unwrap().path());
    for path in files.filter(|p| p.extension().is_some_and(|e| e == "tpps")) {
        let source = std::fs::read_to_string(&path).unwrap();
        let (scene, sources) = tpps::check_scene_at(&source, &path);
        let scene = scene.unwrap_or_else(|d| panic!("{}", d.render_sources(&sources, false)));
        assert!(scene.warnings.is_empty(), "{}", path.display());
        assert!(scene.has_blocks());
    }
    let path = common::root().join("examples/scenes/hall.tpps");
    let hall = tpps::check_scene_at(&std::fs::read_to_string(&path).unwrap(), &path);
    let hall = hall.0.unwrap();
    assert!(
        hall.solids.len() >= 50,
        "the building has {}",
        hall.solids.len()
    );
    let path = common::root().join("examples/scenes/pavilion.tpps");
    let source = std::fs::read_to_string(path).unwrap();
    let scene = tpps::check_scene(&source).unwrap();
    assert_eq!(scene.solids.len(), 6);
    assert!(scene.warnings.is_empty());
    let solids = compiled_scene(&source);
    let all: Vec<&tpps::solid::Solid> = solids.iter().map(|(c, _)| &c.solid).collect();
    let camera = View::default().camera(&all, 96, 72);
    let renderer = SceneRenderer::new(&solids, Backend::Cpu).unwrap();
    let image = renderer
        .render(&camera, &RenderOptions::default(), &Progress::hidden())
        .unwrap();
    // Every solid shows somewhere: each colour of the file is seen.
    let seen = |rgb: [f64; 3]| {
        let lit = |c: f64| c * 0.3..=c * 1.05;
        image.rgba.chunks(4).any(|p| {
            (0..3).all(|k| lit(rgb[k] * 255.0).contains(&(p[k] as f64)))
                && (p[0] as f64 / 255.0 / rgb[0] - p[2] as f64 / 255.0 / rgb[2]).abs() < 0.1
        })
    };
    for named in &scene.solids {
        assert!(seen(named.color.unwrap()), "{} not seen", named.name);
    }
}

/// Each solid of a checked scene as text: its name, colour, ranges and the
/// coordinates of its M.
fn describe(scene: &tpps::Scene) -> String {
    let mut out = String::new();
    for named in &scene.solids {
        let solid = &named.solid;
        let ranges: Vec<String> = solid
            .ranges()
            .iter()
            .map(|r| format!("[{}, {}]", r.lo, r.hi))
            .collect();
        let xyz: Vec<String> = solid
            .point()
            .iter()
            .map(|&c| solid.graph().display(c))
            .collect();
        out += &format!(
            "{} {:?} u v w in {}\n  M = ({})\n",
            named.name,
            named.color,
            ranges.join(" "),
            xyz.join(", ")
        );
    }
    out
}

#[test]
fn parts_and_repeats_expand_as_written() {
    let path = common::root().join("examples/scenes/stair.tpps");
    let source = std::fs::read_to_string(path).unwrap();
    let scene = tpps::check_scene(&source).unwrap();
    assert_eq!(scene.solids.len(), 13);
    assert_eq!(scene.names()[..3], ["step[0]", "step[1]", "step[2]"]);
    // The k-th step stands k runs along and k+1 rises high.
    let top = scene.solids[11].solid.bounds().max;
    assert!((top.y - 12.0 * 0.28).abs() < 1e-9 && (top.z - 12.0 * 0.18).abs() < 1e-9);
    insta::assert_snapshot!("stair-expanded", describe(&scene));
}

#[test]
fn a_mistake_inside_a_part_shows_the_call_once() {
    let source = "part p(a) {\n    M = (u, v, w/a)\n}\nsolid x = p(0)\nsolid y = p(2)\n\
                  for i in [1, 3] {\n    solid z[i] = p(0)\n}\n";
    let d = tpps::check_scene(source).unwrap_err();
    let text = d.render("scene.tpps", source, false);
    assert_eq!(d.0.len(), 1, "{text}");
    assert_eq!(d.0[0].code, tpps::diagnostic::Code::DivisionByZero);
    assert!(text.contains("in this call of `p`"), "{text}");
    // A count past the scene's limit is refused before any solid is made.
    let d = tpps::check_scene(
        "part p(k) {\n M = (u, v + k, w)\n}\nfor i in [1, 5000] {\n solid s[i] = p(i)\n}\n",
    )
    .unwrap_err();
    assert_eq!(d.0[0].code, tpps::diagnostic::Code::RepeatRange);
    // A solid a `for` repeats without its counter is named twice: once
    // said, with the name to write.
    let source = "part p(k) {\n M = (u + k, v, w)\n}\nfor i in [0, 3] {\n solid s = p(i)\n}\n";
    let d = tpps::check_scene(source).unwrap_err();
    let text = d.render("scene.tpps", source, false);
    assert_eq!(d.0.len(), 1, "{text}");
    assert_eq!(d.0[0].code, tpps::diagnostic::Code::DuplicateDefinition);
    assert!(text.contains("`solid s[i]`"), "{text}");
}

#[test]
fn touching_pieces_draw_as_the_solid_they_make() {
    // Two half cylinders, and the cylinder they make, supersampled: the
    // halves meet in a plane through the axis.
    let half = |name: &str, from: &str, to: &str| {
        format!("solid {name} {{\n param v in [{from}, {to}]\n M = (u*cos(v), u*sin(v), w)\n}}\n")
    };
    let pieces = half("a", "0", "pi") + &half("b", "pi", "2*pi");
    let whole = half("ab", "0", "2*pi");
    let options = RenderOptions {
        samples: 2,
        ..RenderOptions::default()
    };
    let draw = |source: &str, camera: &tpps::render::Camera| {
        SceneRenderer::new(&compiled_scene(source), Backend::Cpu)
            .unwrap()
            .render(camera, &options, &Progress::hidden())
            .unwrap()
    };
    let solids = compiled_scene(&whole);
    let camera = View::default().camera(&[&solids[0].0.solid], 120, 90);
    let (a, b) = (draw(&pieces, &camera), draw(&whole, &camera));
    let apart = a
        .rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > 12))
        .count();
    // The joint's face inside the box is never what shows.
    assert!(apart <= 3, "{apart} pixels differ");
}

#[test]
fn imports_bring_parts_and_point_into_their_files() {
    let dir = std::env::temp_dir().join(format!("tpps-import-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    let parts = "r = 0.25\npart column(x, h) {\n    M = (x + r*u*cos(2*pi*v), r*u*sin(2*pi*v), h*w/(h - 3))\n}\n";
    std::fs::write(dir.join("lib/parts.tpps"), parts).unwrap();
    let scene = "import \"lib/parts.tpps\"\nsolid a = column(0, 2)\nsolid b = column(1, 3)\n";
    let path = dir.join("scene.tpps");
    let (checked, sources) = tpps::check_scene_at(scene, &path);
    let d = checked.unwrap_err();
    // The mistake stands in the imported file; the call in the scene.
    let text = d.render_sources(&sources, false);
    assert_eq!(d.0.len(), 1, "{text}");
    assert!(text.contains("parts.tpps:3:"), "{text}");
    assert!(text.contains("scene.tpps:3:11"), "{text}");
    // Fixed, the scene's solids are the imported part's.
    let scene = scene.replace("column(1, 3)", "column(1, 2)");
    let checked = tpps::check_scene_at(&scene, &path).0.unwrap();
    assert_eq!(checked.names(), ["a", "b"]);
    assert!((checked.solids[1].solid.bounds().center.x - 1.0).abs() < 1e-9);
    // Without a file to read it from, an import is an error at it.
    let e = tpps::check_scene(&scene).unwrap_err();
    assert_eq!(e.0[0].code, tpps::diagnostic::Code::ImportFailed);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn parts_do_not_recurse_and_take_the_top_level_ranges() {
    use tpps::diagnostic::Code;
    // A part that calls itself (or one below it) is an error, not a stack
    // overflow.
    let source = "part f(x) {\n    M = f(x)\n}\nsolid s = f(1)\n";
    let d = tpps::check_scene(source).unwrap_err();
    assert_eq!(d.0[0].code, Code::UnknownFunction);
    // Two parts calling each other: the first cannot reach the second.
    let source = "part a(x) {\n    M = b(x)\n}\npart b(x) {\n    M = a(x)\n}\nsolid s = b(1)\n";
    assert!(tpps::check_scene(source).is_err());
    // A part-call solid keeps the top-level ranges its part does not set.
    let source = "param v in [0, 2]\npart p(x) {\n    param u in [0, 3]\n    M = (x + u, v, w)\n}\nsolid s = p(1)\n";
    let scene = tpps::check_scene(source).unwrap();
    let ranges = scene.solids[0].solid.ranges();
    assert_eq!((ranges[0].hi, ranges[1].hi, ranges[2].hi), (3.0, 2.0, 1.0));
}

#[test]
fn supersampling_a_scene_past_the_largest_image_is_refused() {
    let solids = compiled_scene(SLAB_AND_COLUMN);
    let all: Vec<&tpps::solid::Solid> = solids.iter().map(|(c, _)| &c.solid).collect();
    let camera = View::default().camera(&all, 9000, 10);
    let options = RenderOptions {
        samples: 2,
        ..RenderOptions::default()
    };
    let renderer = SceneRenderer::new(&solids, Backend::Cpu).unwrap();
    let e = renderer
        .render(&camera, &options, &Progress::hidden())
        .unwrap_err();
    assert!(e.to_string().contains("fewer --samples"), "{e}");
}

/// A solid is a model of one: the same solid written as `M` and as the one
/// solid of a scene (in the colour the command line gives the first) draws
/// the same picture, byte for byte, with the same words, on the CPU and the
/// GPU.
#[test]
fn a_one_solid_scene_renders_as_the_solid() {
    let dir = std::env::temp_dir().join(format!("tpps-one-solid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let body = "param v in [0, 2*pi]\nM = ((1 + u)*cos(v), (1 + u)*sin(v), 2*w)\n";
    let plain = dir.join("plain.tpps");
    let scene = dir.join("scene.tpps");
    std::fs::write(&plain, body).unwrap();
    std::fs::write(&scene, format!("solid tube {{\n{body}}}\n")).unwrap();
    for device in ["--cpu", "--gpu"] {
        let draw = |file: &std::path::Path, name: &str| {
            let png = dir.join(format!("{name}{device}.png"));
            let out = common::tpps(&[
                "render",
                file.to_str().unwrap(),
                "-o",
                png.to_str().unwrap(),
                device,
                "--shade",
                "faces",
                "--width",
                "96",
                "--height",
                "72",
            ]);
            common::assert_succeeded(&out);
            let words = String::from_utf8_lossy(&out.stderr).replace(name, "FILE");
            (std::fs::read(&png).unwrap(), words)
        };
        let (a, said_a) = draw(&plain, "plain");
        let (b, said_b) = draw(&scene, "scene");
        assert!(a == b, "{device}: the pictures differ");
        assert_eq!(said_a, said_b, "{device}");
        assert!(said_a.contains("faces: "), "{device}: no legend: {said_a}");
    }
}
