//! Mesh export: the STL and OBJ files of every example, read back here
//! independently of the exporter, are closed, consistently oriented
//! outward, and enclose the solid's volume.

use crate::common;

use std::collections::HashMap;

type P = [f64; 3];

/// Triangles of a binary STL, corners as read.
fn read_stl(bytes: &[u8]) -> Vec<[P; 3]> {
    let count = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 84 + 50 * count, "STL size matches its count");
    let f = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as f64;
    (0..count)
        .map(|t| {
            let base = 84 + 50 * t + 12;
            [0, 1, 2].map(|c| [0, 1, 2].map(|k| f(base + 12 * c + 4 * k)))
        })
        .collect()
}

/// Positions, normals and triangles (position and normal indices) of an OBJ.
#[allow(clippy::type_complexity)]
fn read_obj(text: &str) -> (Vec<P>, Vec<P>, Vec<[(usize, usize); 3]>) {
    let (mut v, mut vn, mut f) = (Vec::new(), Vec::new(), Vec::new());
    let num = |s: &str| s.parse::<f64>().expect("a number");
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first() {
            Some(&"v") => v.push([num(words[1]), num(words[2]), num(words[3])]),
            Some(&"vn") => vn.push([num(words[1]), num(words[2]), num(words[3])]),
            Some(&"f") => {
                assert_eq!(words.len(), 4, "triangles only: {line}");
                f.push([1, 2, 3].map(|k| {
                    let (a, b) = words[k].split_once("//").expect("v//vn");
                    (
                        a.parse::<usize>().unwrap() - 1,
                        b.parse::<usize>().unwrap() - 1,
                    )
                }));
            }
            _ => {}
        }
    }
    (v, vn, f)
}

/// Edges used other than exactly once in each direction (0 for a closed,
/// consistently oriented manifold), and the signed volume.
fn check_closed<K: Eq + std::hash::Hash + Copy>(
    triangles: &[[K; 3]],
    at: impl Fn(K) -> P,
) -> (usize, f64) {
    let mut directed: HashMap<(K, K), i32> = HashMap::new();
    let mut volume = 0.0;
    for t in triangles {
        for e in 0..3 {
            *directed.entry((t[e], t[(e + 1) % 3])).or_default() += 1;
        }
        let [a, b, c] = t.map(&at);
        volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))
            / 6.0;
    }
    let bad = directed
        .iter()
        .filter(|(&(a, b), &n)| n != 1 || directed.get(&(b, a)) != Some(&1))
        .count();
    (bad, volume)
}

fn export(source: &str, name: &str) -> (Vec<u8>, String) {
    let solid = common::solid(source);
    let (mesh, report) = tpps::mesh::tessellate(&solid, tpps::mesh::DEFAULT_RESOLUTION).unwrap();
    assert!(!mesh.triangles.is_empty(), "{name}: a mesh");
    assert_eq!(
        (report.open_edges, report.flipped_edges),
        (0, 0),
        "{name}: the exporter's own check"
    );
    (tpps::mesh::write_stl(&mesh), tpps::mesh::write_obj(&mesh))
}

#[test]
fn every_example_exports_a_closed_outward_mesh_of_its_volume() {
    for (name, source) in common::examples() {
        let solid = common::solid(&source);
        if solid.folds().fold.is_some() {
            // Its faces do not bound its image: refused, not meshed.
            let refused = tpps::mesh::tessellate(&solid, tpps::mesh::DEFAULT_RESOLUTION);
            assert!(
                matches!(refused, Err(tpps::mesh::MeshError::Folds { .. })),
                "{name}"
            );
            continue;
        }
        let volume = tpps::measure::volume(&common::solid(&source));
        let (stl, obj) = export(&source, &name);

        // STL has no indices: corners are the same vertex when their bits are.
        let triangles = read_stl(&stl);
        let key = |p: P| p.map(|c| (c as f32).to_bits());
        let keyed: Vec<[[u32; 3]; 3]> = triangles.iter().map(|t| t.map(key)).collect();
        let (bad, stl_volume) = check_closed(&keyed, |k| k.map(|b| f32::from_bits(b) as f64));
        assert_eq!(
            bad, 0,
            "{name}: STL edges not shared by exactly two opposite triangles"
        );
        let error = (stl_volume - volume).abs() / volume;
        assert!(
            error < 0.01,
            "{name}: STL volume {stl_volume} vs solid {volume}"
        );

        let (positions, normals, faces) = read_obj(&obj);
        let corners: Vec<[usize; 3]> = faces.iter().map(|f| f.map(|c| c.0)).collect();
        let (bad, obj_volume) = check_closed(&corners, |i| positions[i]);
        assert_eq!(
            bad, 0,
            "{name}: OBJ edges not shared by exactly two opposite triangles"
        );
        let error = (obj_volume - volume).abs() / volume;
        assert!(
            error < 0.01,
            "{name}: OBJ volume {obj_volume} vs solid {volume}"
        );
        assert!(volume > 0.0 && obj_volume > 0.0, "{name}: outward");

        // Normals: unit, and on the outer side of their triangle.
        for f in &faces {
            let p = f.map(|c| positions[c.0]);
            let (e1, e2) = (
                [0, 1, 2].map(|k| p[1][k] - p[0][k]),
                [0, 1, 2].map(|k| p[2][k] - p[0][k]),
            );
            let own = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            for &(_, n) in f {
                let n = normals[n];
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-9, "{name}: unit normals");
                let side = n[0] * own[0] + n[1] * own[1] + n[2] * own[2];
                assert!(side >= 0.0, "{name}: a normal points inward");
            }
        }
    }
}

#[test]
fn flat_solids_mesh_exactly_and_curved_ones_follow_the_resolution() {
    let tetrahedron =
        std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    let (mesh, report) = tpps::mesh::tessellate(&common::solid(&tetrahedron), 64).unwrap();
    assert_eq!((mesh.triangles.len(), mesh.positions.len()), (4, 4));
    assert_eq!(report.segments, [1, 1, 1]);

    // The ball's longitude turns a full circle, its latitude half of one.
    let ball = std::fs::read_to_string(common::root().join("examples/ball.tpps")).unwrap();
    let solid = common::solid(&ball);
    let (_, coarse) = tpps::mesh::tessellate(&solid, 16).unwrap();
    let (_, fine) = tpps::mesh::tessellate(&solid, 64).unwrap();
    assert_eq!(coarse.segments, [1, 8, 16]);
    assert_eq!(fine.segments, [1, 32, 64]);
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 8.0;
    assert!((fine.volume - exact).abs() < (coarse.volume - exact).abs());
}

#[test]
fn cli_writes_meshes_and_refuses_unknown_formats() {
    let dir = std::env::temp_dir().join(format!("tpps-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("cone.obj");
    let out = common::tpps(&[
        "export",
        "examples/cone.tpps",
        "-o",
        obj.to_str().unwrap(),
        "--resolution",
        "24",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("watertight"), "{stderr}");
    let (_, _, faces) = read_obj(&std::fs::read_to_string(&obj).unwrap());
    // 24 segments around: a fan of 24 triangles on the base, 24 on the side.
    assert_eq!(faces.len(), 48, "{stderr}");

    let bad = common::tpps(&[
        "export",
        "examples/cone.tpps",
        "-o",
        dir.join("cone.ply").to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("*.stl, *.obj or *.3mf"));
    // A pole: the check warns (W0003) and export refuses what reaches
    // infinity.
    let undefined = dir.join("undefined.tpps");
    std::fs::write(&undefined, "M = (2*u, 2*v, 2*w + 0.1/(u - 0.5))\n").unwrap();
    let holes = common::tpps(&[
        "export",
        undefined.to_str().unwrap(),
        "-o",
        obj.to_str().unwrap(),
    ]);
    assert_eq!(holes.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&holes.stderr).contains("the solid is unbounded (W0003 above)"),
        "{}",
        String::from_utf8_lossy(&holes.stderr)
    );
    let zero = common::tpps(&[
        "export",
        "examples/cone.tpps",
        "-o",
        obj.to_str().unwrap(),
        "--resolution",
        "0",
    ]);
    assert!(!zero.status.success());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_mesh_covers_the_pixels_the_solid_covers() {
    use tpps::render::{Camera, Progress, RenderOptions};
    for name in ["ball", "torus-sector", "hexahedron", "twisted-prism"] {
        let source =
            std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
        let solid = common::solid(&source);
        let (mesh, _) = tpps::mesh::tessellate(&solid, tpps::mesh::DEFAULT_RESOLUTION).unwrap();
        let camera = Camera::default_for(&solid, 96, 72);
        let options = RenderOptions::default();
        let drawn = tpps::render::raster::rasterize(&mesh, &camera, &options.style, true);
        let cast = tpps::render::cpu::CpuRenderer::new(&solid).render(
            &camera,
            &options,
            &Progress::hidden(),
        );
        let bg = options.style.background.map(tpps::render::to_byte);
        let covered =
            |i: &tpps::render::Image| i.rgba.chunks(4).map(|p| p[..3] != bg).collect::<Vec<_>>();
        let (a, b) = (covered(&drawn), covered(&cast));
        let solid_pixels = b.iter().filter(|&&x| x).count();
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert!(solid_pixels > 300, "{name}: {solid_pixels} pixels");
        assert!(
            differ * 100 <= solid_pixels,
            "{name}: the mesh and the solid differ at {differ} of {solid_pixels} pixels"
        );
    }
}
