//! `tpps intersect`.

use crate::report::load_bounded;
use crate::Failure;
use std::path::Path;
use std::process::ExitCode;
use tpps::geom::DVec3;
use tpps::intersect::Intersector;
use tpps::solid::FaceId;

pub(crate) fn intersect(
    (path, pick): (&Path, Option<&str>),
    from: DVec3,
    to: DVec3,
    json: bool,
) -> Result<ExitCode, Failure> {
    if from == to {
        return Err(
            "--from and --to are one point: a segment needs two (the paper's P and Q)".into(),
        );
    }
    let Some((_, blocks, solids)) = load_bounded(path, pick, "intersect")? else {
        return Ok(ExitCode::FAILURE);
    };
    let mut objects = Vec::with_capacity(solids.len());
    for named in &solids {
        let result = Intersector::new(&named.solid).intersect(from, to);
        if json {
            let mut object = serde_json::to_value(result.record(&named.solid))
                .expect("a record of numbers and names serialises");
            if blocks {
                object["solid"] = serde_json::json!(named.name);
            }
            objects.push(object);
            continue;
        }
        if blocks {
            outln!("solid {}:", named.name)?;
        }
        print_intersection(&named.solid, &result)?;
    }
    if json {
        let out = match blocks {
            true => serde_json::json!({ "solids": objects }),
            false => objects.remove(0),
        };
        outln!("{out}")?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A solid's intersection with the segment as a table: each face's
/// solutions, then the inside intervals.
fn print_intersection(
    solid: &tpps::solid::Solid,
    result: &tpps::intersect::Intersection,
) -> Result<(), String> {
    let face_name = |id: FaceId| solid.face_name(id);
    outln!(
        "{:<8} {:>12} {:>12} {:>12} {:>12}",
        "face",
        "u",
        "v",
        "w",
        "t"
    )?;
    for face in FaceId::ALL {
        let name = face_name(face);
        let mut any = false;
        for r in result.roots.iter().filter(|r| r.face == face) {
            any = true;
            let [u, v, w] = r.params;
            let status = if r.in_range {
                "hit"
            } else {
                "outside the ranges"
            };
            outln!(
                "{name:<8} {u:>12.6} {v:>12.6} {w:>12.6} {:>12.6}  {status}",
                r.t
            )?;
        }
        if !any {
            outln!("{name:<8} no solution")?;
        }
    }
    for (name, crossings, why) in [
        ("fold", &result.folds, "det J = 0"),
        ("edge", &result.edges, "M undefined or jumping past it"),
    ] {
        for c in crossings {
            let [u, v, w] = c.params;
            outln!(
                "{name:<8} {u:>12.6} {v:>12.6} {w:>12.6} {:>12.6}  hit ({why})",
                c.t
            )?;
        }
    }
    if result.inside.is_empty() {
        let touches = result.hits().any(|r| (0.0..=1.0).contains(&r.t))
            || !result.folds.is_empty()
            || !result.edges.is_empty();
        let why = if touches {
            "the segment touches the boundary only"
        } else {
            "the segment misses the solid"
        };
        outln!("inside: none ({why})")?;
    }
    for [a, b] in &result.inside {
        outln!("inside: t in [{a:.6}, {b:.6}]")?;
    }
    Ok(())
}
