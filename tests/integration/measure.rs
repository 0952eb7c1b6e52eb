//! `tpps measure` against closed forms: every value within its own error
//! estimate (plus 1e-9 of the scale) of the exact one.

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
