//! How the compiler intersects each face of every example, from the face's
//! symbolic derivatives and samples: the path `tpps compile --stats` shows.

use crate::common;
use tpps::render::Draw;

use tpps::plan::FaceKind::{self, Bilinear, Curved, Degenerate, Flat, Plane, Seam};

#[test]
fn every_example_face_takes_its_path() {
    let expected: [(&str, [FaceKind; 6]); 13] = [
        // Faces in the paper's order: u=lo, u=hi, v=lo, v=hi, w=lo, w=hi.
        (
            "ball",
            [Degenerate, Curved, Degenerate, Degenerate, Seam, Seam],
        ),
        ("cone", [Degenerate, Curved, Seam, Seam, Flat, Degenerate]),
        ("cylinder", [Degenerate, Curved, Seam, Seam, Flat, Flat]),
        (
            "cylinder-sector",
            [Curved, Curved, Plane, Plane, Flat, Flat],
        ),
        // Traced twice: u=0 and u=1 lie on one side of the solid (not a
        // seam); its far side is the fold.
        ("folded-sheet", [Plane, Plane, Flat, Flat, Curved, Curved]),
        ("hexahedron", [Bilinear; 6]),
        // The face u=1 lies inside; the side is the fold.
        (
            "overshooting-tube",
            [Degenerate, Curved, Seam, Seam, Flat, Flat],
        ),
        ("pillow", [Curved, Curved, Flat, Flat, Curved, Curved]),
        // Planar sides parameterised bilinearly, convex: polygons.
        ("prism", [Plane, Plane, Degenerate, Plane, Plane, Plane]),
        ("pyramid", [Plane, Plane, Plane, Plane, Plane, Degenerate]),
        // The paper's tetrahedron: planar triangles, parameterised bilinearly
        // with a collapsed edge.
        (
            "tetrahedron",
            [Plane, Plane, Degenerate, Plane, Plane, Degenerate],
        ),
        ("torus-sector", [Degenerate, Curved, Seam, Seam, Flat, Flat]),
        (
            "twisted-prism",
            [Curved, Curved, Degenerate, Curved, Plane, Plane],
        ),
    ];
    let examples = common::examples();
    assert_eq!(examples.len(), expected.len(), "every example is listed");
    for ((name, source), (expected_name, kinds)) in examples.iter().zip(expected) {
        assert_eq!(name, expected_name);
        let compiled = tpps::compile(source).unwrap();
        assert_eq!(compiled.face_kinds(), kinds, "{name}");
    }
}

#[test]
fn flat_faces_hold_their_plane_and_curved_ones_do_not() {
    let pillow = std::fs::read_to_string(common::root().join("examples/pillow.tpps")).unwrap();
    let solid = common::solid(&pillow);
    let plan = tpps::plan::BoundaryPlan::of(&solid);
    let faces = &plan.surfaces;
    // v = 0 and v = 1 are the planes y = -1.2 and y = 1.2, parameterised
    // quadratically; u = 0 bends.
    for (face, y) in [(&faces[2], -1.2), (&faces[3], 1.2)] {
        let plane = face.plane.expect("a plane");
        let (n, d) = (plane.normal, plane.offset);
        assert!((n.y.abs() - 1.0).abs() < 1e-12, "{n:?}");
        assert!((d * n.y - y).abs() < 1e-12, "{d}");
    }
    assert_eq!(faces[0].kind, Curved);
    assert_eq!(faces[0].plane, None);
}

/// A slab whose bottom and top (w = 0, 1) are one planar quadrilateral,
/// bilinear in u and v: with `d` as its fourth corner.
fn slab(d: &str) -> String {
    format!(
        "A = (0, 0, 0)\nB = (4, 0, 0)\nC = (4, 4, 0)\nD = {d}\nH = (0, 0, 1)\n\
         base = A*~u*~v + B*u*~v + C*u*v + D*~u*v\nM = base + H*w\n"
    )
}

#[test]
fn planar_quadrilaterals_are_polygons_only_when_convex() {
    // A kite (convex) and a dart (its fourth corner pulled past the
    // diagonal AC): both flat, but a dart is not inside all its edges.
    for (d, kind) in [("(0, 4, 0)", Plane), ("(3, 1, 0)", Bilinear)] {
        let compiled = tpps::compile(&slab(d)).unwrap();
        let kinds = compiled.face_kinds();
        assert_eq!([kinds[4], kinds[5]], [kind, kind], "fourth corner {d}");
    }
}

/// A ray that hits a singular point of the parametrisation (the ball's
/// pole, where ∂M/∂w vanishes; the cone's apex) is shaded with a finite unit
/// normal, on the GPU as on the CPU: at the pole the sphere's, within 1°; at
/// the apex one of the side's around it.
#[test]
fn singular_points_have_limit_normals() {
    use tpps::geom::DVec3;
    use tpps::render::camera::View;
    use tpps::render::{Backend, Progress, RenderOptions, Renderer, ShadeMode};
    let options = RenderOptions {
        shade: ShadeMode::Normals,
        ..RenderOptions::default()
    };
    // The centre pixel of an odd image looks exactly at the target.
    let normal_seen = |renderer: &Renderer, solid: &tpps::solid::Solid, eye, target| {
        let view = View {
            eye: Some(eye),
            target: Some(target),
            ..View::default()
        };
        let image = renderer
            .render(&view.camera(&[solid], 3, 3), &options, &Progress::hidden())
            .unwrap();
        let p = image.pixel(1, 1);
        DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) / 255.0 * 2.0 - 1.0
    };
    for (name, target) in [
        ("ball", DVec3::new(0.0, 0.0, 2.0)),
        ("cone", DVec3::new(0.0, 0.0, 3.0)),
    ] {
        let source =
            std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
        let compiled = tpps::compile(&source).unwrap();
        let gpu = Renderer::on_gpu(common::gpu(), &compiled).unwrap();
        let cpu = Renderer::new(&compiled, Backend::Cpu).unwrap();
        for azimuth in [0.0f64, 1.0, 2.5, 4.0] {
            let eye = target + DVec3::new(3.0 * azimuth.cos(), 3.0 * azimuth.sin(), 3.0);
            for (which, renderer) in [("gpu", &gpu), ("cpu", &cpu)] {
                let n = normal_seen(renderer, &compiled.solid, eye, target);
                // Bytes hold a unit normal to within rounding.
                assert!(
                    (n.length() - 1.0).abs() < 0.02,
                    "{name} {which} from {eye}: {n}"
                );
                let angle = n.angle_between(DVec3::Z).to_degrees();
                if name == "ball" {
                    assert!(angle < 1.0, "{name} {which} from {eye}: {n}, {angle}° off");
                } else {
                    // A normal of the cone's side near the apex (radius 2,
                    // height 3): atan(3/2) from the axis, either way up;
                    // not the viewer's direction, 45° off it here.
                    let side = (3.0f64 / 2.0).atan().to_degrees();
                    let off = (angle - side).abs().min((180.0 - angle - side).abs());
                    assert!(
                        off < 2.0,
                        "{name} {which} from {eye}: {n}, {angle}° from the axis"
                    );
                }
            }
        }
    }
}

/// Two faces that are one point set are a seam (skipped) only where the
/// solid lies on both sides of them, as where an angle turns full circle
/// (the examples above); a slab traced twice (x = sin(πu)) lies on one side
/// of its faces u=0 and u=1, which are both the plane x = 0: boundary.
#[test]
fn coincident_faces_on_one_side_are_boundary() {
    let solid = common::solid("M = (sin(pi*u), v, w)");
    let kinds = tpps::plan::BoundaryPlan::of(&solid).kinds();
    assert_eq!(kinds[0], Plane, "{kinds:?}");
    assert_eq!(kinds[1], Plane, "{kinds:?}");
    let tube = common::solid("param v in [0, 2*pi]\nM = ((1 + u)*cos(v), (1 + u)*sin(v), w)");
    let kinds = tpps::plan::BoundaryPlan::of(&tube).kinds();
    assert_eq!((kinds[2], kinds[3]), (Seam, Seam), "{kinds:?}");
}

/// A face whose partial vanishes at a Newton cell's centre (x = s³ at s =
/// 0) still takes its roots: its cells are split until no centre sits
/// there. `((2u - 1)³, v, w)` is the box that `(2u - 1, v, w)` is, so both
/// renderers draw the same mask for both (its four flat faces were missing).
#[test]
fn a_partial_vanishing_at_a_cell_centre_leaves_no_face_out() {
    use tpps::render::camera::View;
    use tpps::render::{Backend, Progress, RenderOptions, Renderer};
    let cubic = tpps::compile("s = 2*u - 1\nM = (s^3, v, w)").unwrap();
    let affine = tpps::compile("M = (2*u - 1, v, w)").unwrap();
    let options = RenderOptions::default();
    let background = options.style.background.map(tpps::render::to_byte);
    for (theta, phi) in [(30.0, 60.0), (150.0, 110.0)] {
        let view = View {
            theta_deg: Some(theta),
            phi_deg: phi,
            target: Some(tpps::geom::DVec3::new(0.0, 0.5, 0.5)),
            distance: Some(3.5),
            ..View::default()
        };
        let camera = view.camera(&[&affine.solid], 64, 48);
        let mask = |compiled: &tpps::Compiled, backend| {
            let renderer = match backend {
                Backend::Gpu => Renderer::on_gpu(common::gpu(), compiled).unwrap(),
                _ => Renderer::new(compiled, backend).unwrap(),
            };
            let image = renderer
                .render(&camera, &options, &Progress::hidden())
                .unwrap();
            image
                .rgba
                .chunks(4)
                .map(|p| p[..3] != background)
                .collect::<Vec<bool>>()
        };
        let truth = mask(&affine, Backend::Cpu);
        assert!(truth.iter().filter(|&&h| h).count() > 200);
        for backend in [Backend::Gpu, Backend::Cpu] {
            let seen = mask(&cubic, backend);
            let differ = seen.iter().zip(&truth).filter(|(a, b)| a != b).count();
            assert!(differ <= 2, "{backend:?} θ={theta}: {differ} pixels differ");
        }
    }
}
