//! `tpps measure` against closed forms (every value within its own error
//! estimate, plus 1e-9 of the scale, of the exact one), and what folded
//! solids measure and meet.

use crate::common;

use std::f64::consts::PI;
use tpps::measure::{Estimate, Measures};

fn measured(name: &str) -> Measures {
    let source =
        std::fs::read_to_string(common::root().join(format!("examples/{name}.tpps"))).unwrap();
    Measures::of(&common::solid(&source))
}

#[track_caller]
fn near(what: &str, e: Estimate, exact: f64, scale: f64) {
    assert!(
        (e.value - exact).abs() <= e.error + 1e-9 * scale,
        "{what}: {} ± {:.1e}, exactly {exact}",
        e.value,
        e.error
    );
}

#[test]
fn measures_match_closed_forms() {
    // Ball, radius 2.
    let m = measured("ball");
    let v = 4.0 / 3.0 * PI * 8.0;
    near("ball volume", m.volume, v, v);
    near("ball area", m.area, 4.0 * PI * 4.0, v);
    for k in 0..3 {
        near("ball centroid", m.centroid[k], 0.0, 2.0);
        near("ball inertia", m.inertia[k][k], 0.4 * v * 4.0, v * 4.0);
        near("ball bounds", m.bounds[1][k], 2.0, 2.0);
    }
    // Cylinder, radius 1.5, height 3, on the xy plane.
    let m = measured("cylinder");
    let (r, h) = (1.5, 3.0);
    let v = PI * r * r * h;
    near("cylinder volume", m.volume, v, v);
    near(
        "cylinder area",
        m.area,
        2.0 * PI * r * h + 2.0 * PI * r * r,
        v,
    );
    near("cylinder centroid", m.centroid[2], h / 2.0, h);
    near("cylinder Izz", m.inertia[2][2], 0.5 * v * r * r, v * 9.0);
    near(
        "cylinder Ixx",
        m.inertia[0][0],
        v * (3.0 * r * r + h * h) / 12.0,
        v * 9.0,
    );
    // Cone, radius 2, height 3.
    let m = measured("cone");
    let (r, h) = (2.0, 3.0);
    let v = PI * r * r * h / 3.0;
    near("cone volume", m.volume, v, v);
    near(
        "cone area",
        m.area,
        PI * r * r + PI * r * (r * r + h * h).sqrt(),
        v,
    );
    near("cone centroid", m.centroid[2], h / 4.0, h);
    near("cone Izz", m.inertia[2][2], 0.3 * v * r * r, v * 9.0);
    // Three quarters of a torus, R = 2, r = 0.7.
    let m = measured("torus-sector");
    let (big, small) = (2.0, 0.7);
    let v = 0.75 * 2.0 * PI * PI * big * small * small;
    near("torus volume", m.volume, v, v);
    let area = 0.75 * 4.0 * PI * PI * big * small + 2.0 * PI * small * small;
    near("torus area", m.area, area, v);
    near("torus bounds", m.bounds[0][0], -(big + small), 3.0);
    // The paper's tetrahedron: volume |det(B-A, C-A, D-A)|/6, centroid the
    // corners' mean.
    let m = measured("tetrahedron");
    near("tetrahedron volume", m.volume, 217.0 / 6.0, 36.0);
    for (k, c) in [3.75, 2.5, 1.75].into_iter().enumerate() {
        near("tetrahedron centroid", m.centroid[k], c, 8.0);
    }
    assert!(!m.folds);
}

/// A folded map covers points more than once: ∫|det J| counts them so,
/// the image's volume (by rays through it) once.
#[test]
fn folded_maps_measure_their_image() {
    // The overshooting tube covers the cylinder of radius 4/3, height 2.
    let m = measured("overshooting-tube");
    let v = PI * 16.0 / 9.0 * 2.0;
    let image = m.image_volume.expect("it folds");
    near("tube image", image, v, v);
    assert!(m.volume.value > v + 1.0, "{m:?}");
    // The folded sheet: over x = 2 sin(pi u) the two sheets' z ranges
    // [u, u + 1] and [1 - u, 2 - u] join, 2 - 2 asin(x/2)/pi high, 3 deep.
    let m = measured("folded-sheet");
    let v = 3.0 * (2.0 + 4.0 / PI);
    near("sheet image", m.image_volume.expect("it folds"), v, v);
    near("sheet ∫|det J|", m.volume, 12.0, 12.0);
    // The same sheet turned so that its fold (z = 2) lies across the rays.
    let turned = Measures::of(&common::solid("M = (3*v, w + u, 2*sin(pi*u))"));
    let image = turned.image_volume.expect("it folds");
    near("turned sheet image", image, v, v);
    for e in [image, m.image_volume.unwrap()] {
        assert!(e.error < 0.1 * v, "{e:?}");
    }
    assert_eq!(measured("ball").image_volume, None);
}

#[test]
fn the_cli_measures_as_json_and_warns_of_folds() {
    let run = common::tpps(&["measure", "examples/cone.tpps", "--json"]);
    common::assert_succeeded(&run);
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let volume = json["volume"]["value"].as_f64().unwrap();
    assert!((volume - 4.0 * PI).abs() < 1e-9, "{json}");
    assert_eq!(json["folds"], false);
    let run = common::tpps(&["measure", "tests/diagnostics/W0002-folds.tpps"]);
    common::assert_succeeded(&run);
    assert!(String::from_utf8_lossy(&run.stderr).contains("the solid folds"));
}

/// `intersect` on folded solids: the fold is a boundary point ("face":
/// "fold") and the inside parts are the image's, not the faces'.
#[test]
fn intersect_finds_the_fold_and_the_true_inside() {
    use tpps::geom::DVec3;
    use tpps::intersect::Intersector;
    // The slab x = sin(πu) covers x in [0, 1] twice; its fold is x = 1.
    let slab = common::solid("M = (sin(pi*u), v, w)");
    let hit =
        Intersector::new(&slab).intersect(DVec3::new(-1.0, 0.5, 0.5), DVec3::new(2.0, 0.5, 0.5));
    assert_eq!(hit.folds.len(), 1, "{hit:?}");
    assert!(
        (hit.folds[0].t - 2.0 / 3.0).abs() < 1e-6 && (hit.folds[0].params[0] - 0.5).abs() < 1e-3
    );
    assert_eq!(hit.inside.len(), 1);
    assert!(
        (hit.inside[0][0] - 1.0 / 3.0).abs() < 1e-6 && (hit.inside[0][1] - 2.0 / 3.0).abs() < 1e-6
    );
    // A tube whose radius u(4 - 3u) overshoots to 4/3 at u = 2/3: the
    // image is the disc of radius 4/3 (its face u = 1 lies inside).
    let tube = common::solid("param v in [0, 2*pi]\nr = u*(4 - 3*u)\nM = (r*cos(v), r*sin(v), w)");
    let hit =
        Intersector::new(&tube).intersect(DVec3::new(-2.0, 0.0, 0.5), DVec3::new(2.0, 0.0, 0.5));
    let edge = (2.0 - 4.0 / 3.0) / 4.0;
    assert_eq!(hit.folds.len(), 2, "{hit:?}");
    assert_eq!(hit.inside.len(), 1, "{hit:?}");
    assert!(
        (hit.inside[0][0] - edge).abs() < 1e-6 && (hit.inside[0][1] - (1.0 - edge)).abs() < 1e-6,
        "{hit:?}"
    );
    let run = common::tpps(&[
        "intersect",
        "tests/diagnostics/W0002-folds.tpps",
        "--from=-1,0.5,0.5",
        "--to=2,0.5,0.5",
        "--json",
    ]);
    common::assert_succeeded(&run);
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert!(
        json["hits"]
            .as_array()
            .unwrap()
            .iter()
            .any(|h| h["face"] == "fold"),
        "{json}"
    );
}
