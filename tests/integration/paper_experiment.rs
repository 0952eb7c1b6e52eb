//! The paper's computational experiment (section 3): the tetrahedron ABCD and
//! the segment P(7,5,4) → Q(0,1,2).

use crate::common;

use tpps::expr::Param;
use tpps::geom::DVec3;
use tpps::intersect::Intersector;
use tpps::solid::{End, FaceId};

fn roots_on(result: &tpps::intersect::Intersection, face: FaceId) -> Vec<tpps::intersect::Root> {
    result
        .roots
        .iter()
        .copied()
        .filter(|r| r.face == face)
        .collect()
}

#[test]
fn tetrahedron_segment_matches_the_paper() {
    let source = std::fs::read_to_string(common::root().join("examples/tetrahedron.tpps")).unwrap();
    let solid = common::solid(&source);
    let result =
        Intersector::new(&solid).intersect(DVec3::new(7.0, 5.0, 4.0), DVec3::new(0.0, 1.0, 2.0));
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;

    let u0 = roots_on(&result, FaceId::new(Param::U, End::Lo));
    assert_eq!(u0.len(), 1, "{u0:?}");
    assert!(u0[0].in_range);
    assert!(
        close(u0[0].t, 9.0 / 22.0)
            && close(u0[0].params[1], 0.25)
            && close(u0[0].params[2], 5.0 / 11.0)
    );

    let u1 = roots_on(&result, FaceId::new(Param::U, End::Hi));
    assert_eq!(u1.len(), 1, "{u1:?}");
    assert!(u1[0].in_range);
    assert!(close(u1[0].t, 12.0 / 19.0) && close(u1[0].params[1], 4.0 / 9.0));
    assert!(close(u1[0].params[2], 52.0 / 133.0));

    assert!(roots_on(&result, FaceId::new(Param::V, End::Lo)).is_empty());
    assert!(roots_on(&result, FaceId::new(Param::W, End::Hi)).is_empty());
    for face in [
        FaceId::new(Param::V, End::Hi),
        FaceId::new(Param::W, End::Lo),
    ] {
        let roots = roots_on(&result, face);
        assert!(!roots.is_empty(), "{face:?} solves");
        assert!(
            roots.iter().all(|r| !r.in_range),
            "{face:?} solves outside the ranges"
        );
    }

    assert_eq!(result.inside.len(), 1);
    assert!(close(result.inside[0][0], 9.0 / 22.0) && close(result.inside[0][1], 12.0 / 19.0));
}

#[test]
fn cli_prints_the_paper_solution_as_json() {
    let out = common::tpps_command()
        .args([
            "intersect",
            "examples/tetrahedron.tpps",
            "--from",
            "7,5,4",
            "--to",
            "0,1,2",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let hits = v["hits"].as_array().unwrap();
    assert_eq!(hits.len(), 2);
    assert_eq!(hits[0]["face"], "u=0");
    assert!((hits[0]["t"].as_f64().unwrap() - 9.0 / 22.0).abs() < 1e-9);
    assert_eq!(hits[1]["face"], "u=1");
    assert!((v["inside"][0][1].as_f64().unwrap() - 12.0 / 19.0).abs() < 1e-9);
}

#[test]
fn negative_components_are_accepted_on_the_command_line() {
    let out = common::tpps_command()
        .args([
            "intersect",
            "examples/cylinder-sector.tpps",
            "--from=-3,0.5,1",
            "--to",
            "3,0.5,1.5",
            "--json",
        ])
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Through both walls of the half shell, twice.
    assert_eq!(v["hits"].as_array().unwrap().len(), 4);
    assert_eq!(v["inside"].as_array().unwrap().len(), 2);
}

#[test]
fn curved_solid_hits_lie_on_the_walls() {
    let source =
        std::fs::read_to_string(common::root().join("examples/cylinder-sector.tpps")).unwrap();
    let solid = common::solid(&source);
    let (p, q) = (DVec3::new(-3.0, 0.5, 1.0), DVec3::new(3.0, 0.5, 1.5));
    let result = Intersector::new(&solid).intersect(p, q);
    // The closed form, independent of the solver: the segment runs at
    // y = 0.5 with x = −3 + 6t, so it meets the wall of radius r (1 inner,
    // 2 outer) of the half shell y ≥ 0 where x = ±√(r² − 0.25), all four
    // within the height (z = 1 + t/2 in [0, 3]).
    let mut expected: Vec<(f64, f64)> = [1.0f64, 2.0]
        .iter()
        .flat_map(|&r| {
            let x = (r * r - 0.25).sqrt();
            [(-x + 3.0) / 6.0, (x + 3.0) / 6.0].map(|t| (t, r))
        })
        .collect();
    expected.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut hits: Vec<_> = result.hits().collect();
    hits.sort_by(|a, b| a.t.total_cmp(&b.t));
    assert_eq!(hits.len(), expected.len(), "{hits:?}");
    for (hit, (t, r)) in hits.iter().zip(&expected) {
        let radius = p.lerp(q, hit.t).truncate().length();
        let wall = if hit.face.end == End::Lo { 1.0 } else { 2.0 };
        assert!((hit.t - t).abs() < 1e-9, "{hit:?}: t {t} expected");
        assert!(
            (radius - r).abs() < 1e-9 && wall == *r,
            "{hit:?} at radius {radius}, on the wall of radius {wall}"
        );
    }
}
