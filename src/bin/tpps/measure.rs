//! `tpps measure`.

use crate::report::load_bounded;
use crate::Failure;
use std::path::Path;
use std::process::ExitCode;
use tpps::stderr_line;

pub(crate) fn measure(
    (path, pick): (&Path, Option<&str>),
    json: bool,
) -> Result<ExitCode, Failure> {
    use tpps::measure::Estimate;
    let Some((_, blocks, solids)) = load_bounded(path, pick, "measure")? else {
        return Ok(ExitCode::FAILURE);
    };
    let measures: Vec<tpps::measure::Measures> = solids
        .iter()
        .map(|s| tpps::measure::Measures::of(&s.solid))
        .collect();
    // The solids' volumes add (where they do not overlap), and so do their
    // error bounds.
    let total = Estimate {
        value: measures.iter().map(|m| m.volume.value).sum(),
        error: measures.iter().map(|m| m.volume.error).sum(),
    };
    if json {
        let mut objects: Vec<serde_json::Value> = solids
            .iter()
            .zip(&measures)
            .map(|(named, m)| {
                let mut object = serde_json::to_value(m).expect("measures of numbers serialise");
                if blocks {
                    object["solid"] = serde_json::json!(named.name);
                }
                object
            })
            .collect();
        let out = match blocks {
            true => serde_json::json!({ "solids": objects, "total_volume": total }),
            false => objects.remove(0),
        };
        outln!("{out}")?;
        return Ok(ExitCode::SUCCESS);
    }
    let e = |e: &Estimate| format!("{:.6} ± {:.1e}", e.value, e.error);
    let v = |v: &[Estimate; 3]| v.iter().map(e).collect::<Vec<_>>().join(", ");
    for (named, m) in solids.iter().zip(&measures) {
        if blocks {
            outln!("solid {}:", named.name)?;
        }
        outln!(
            "volume      {}  (∫|det J|; ∫det J = {})",
            e(&m.volume),
            e(&m.signed_volume)
        )?;
        if let Some(image) = &m.image_volume {
            outln!(
                "image       {}  (the volume of the image it covers)",
                e(image)
            )?;
        }
        outln!("area        {}", e(&m.area))?;
        outln!("centroid    ({})", v(&m.centroid))?;
        for (k, row) in m.inertia.iter().enumerate() {
            let label = if k == 0 { "inertia" } else { "" };
            outln!("{label:<11} [{}]", v(row))?;
        }
        outln!("bounds min  ({})", v(&m.bounds[0]))?;
        outln!("bounds max  ({})", v(&m.bounds[1]))?;
        if m.folds {
            stderr_line!("warning: the solid folds (W0002): `image` is the volume of what it covers; the integrals count points it covers twice, and the area its faces inside the image");
        }
        if m.overlaps {
            stderr_line!("warning: the solid covers part of itself twice (W0004): `image` is the volume of what it covers; the integrals count the doubled part twice");
        }
    }
    if blocks {
        outln!(
            "total volume {}  (the solids' sum, counting overlaps twice)",
            e(&total)
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
