//! How the compiler intersects each face of every example, from the face's
//! symbolic derivatives and samples: the path `tpps compile --stats` shows.

mod common;

use tpps::solid::FaceKind::{self, Bilinear, Curved, Degenerate, Flat, Plane, Seam};

#[test]
fn every_example_face_takes_its_path() {
    let expected: [(&str, [FaceKind; 6]); 11] = [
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
        ("hexahedron", [Bilinear; 6]),
        ("pillow", [Curved, Curved, Flat, Flat, Curved, Curved]),
        (
            "prism",
            [Bilinear, Bilinear, Degenerate, Bilinear, Bilinear, Bilinear],
        ),
        (
            "pyramid",
            [Bilinear, Bilinear, Bilinear, Bilinear, Bilinear, Degenerate],
        ),
        // The paper's tetrahedron: planar triangles, parameterised bilinearly.
        (
            "tetrahedron",
            [
                Bilinear, Bilinear, Degenerate, Bilinear, Bilinear, Degenerate,
            ],
        ),
        ("torus-sector", [Degenerate, Curved, Seam, Seam, Flat, Flat]),
        (
            "twisted-prism",
            [Curved, Curved, Degenerate, Curved, Bilinear, Bilinear],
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
    let mut solid = common::solid(&pillow);
    let faces = solid.faces();
    // v = 0 and v = 1 are the planes y = -1.2 and y = 1.2, parameterised
    // quadratically; u = 0 bends.
    for (face, y) in [(&faces[2], -1.2), (&faces[3], 1.2)] {
        let (n, d) = face.plane(&solid.graph, &solid.ranges).expect("a plane");
        assert!((n[1].abs() - 1.0).abs() < 1e-12, "{n:?}");
        assert!((d * n[1] - y).abs() < 1e-12, "{d}");
    }
    assert_eq!(faces[0].plane(&solid.graph, &solid.ranges), None);
}
