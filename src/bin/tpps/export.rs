//! `tpps export`.

use crate::args::SizeArgs;
use crate::output::writable;
use crate::report::load_bounded;
use crate::Failure;
use std::path::Path;
use std::process::ExitCode;
use tpps::mesh::Mesh;
use tpps::render::{self, Camera, Style};
use tpps::stderr_line;

pub(crate) fn export(
    (path, pick): (&Path, Option<&str>),
    output: &Path,
    resolution: u32,
    preview: Option<&Path>,
    size: SizeArgs,
) -> Result<ExitCode, Failure> {
    let format = tpps::mesh::Format::from_path(output)?;
    writable(output)?;
    if let Some(preview) = preview {
        writable(preview)?;
    }
    let Some((source, _, solids)) = load_bounded(path, pick, "export")? else {
        return Ok(ExitCode::FAILURE);
    };
    if solids.len() > 1 && format == tpps::mesh::Format::Stl {
        return Err(format!(
            "`{}` holds {} solids; an STL file holds one body: write *.3mf or *.obj (one object per solid), or pick one with --solid NAME",
            source.name,
            solids.len()
        ).into());
    }
    if solids.len() > 1 && preview.is_some() {
        return Err(
            "--preview draws one solid's mesh: pick it with --solid NAME"
                .to_string()
                .into(),
        );
    }
    let mut meshes = Vec::with_capacity(solids.len());
    for named in &solids {
        let label = match solids.len() {
            1 => source.name.clone(),
            _ => format!("{}: solid `{}`", source.name, named.name),
        };
        meshes.push(mesh_of(&label, &named.solid, resolution)?);
    }
    let named: Vec<tpps::mesh::NamedMesh> = solids
        .iter()
        .zip(&meshes)
        .map(|(s, mesh)| tpps::mesh::NamedMesh {
            name: &s.name,
            color: s.color.unwrap_or(Style::default().color),
            mesh,
        })
        .collect();
    let bytes = match (named.len(), format) {
        (1, _) => format.write(&named[0])?,
        (_, tpps::mesh::Format::ThreeMf) => tpps::mesh::write_3mf(&named)?,
        _ => {
            let mtl = output.with_extension("mtl");
            let mtl_name = mtl.file_name().expect("a file name").to_string_lossy();
            let (obj, materials) = tpps::mesh::write_obj_scene(&named, &mtl_name);
            std::fs::write(&mtl, materials)
                .map_err(|e| format!("cannot write `{}`: {e}", mtl.display()))?;
            obj.into_bytes()
        }
    };
    std::fs::write(output, bytes)
        .map_err(|e| format!("cannot write `{}`: {e}", output.display()))?;
    if let Some(png) = preview {
        let camera = Camera::default_for(&solids[0].solid, size.width, size.height);
        render::raster::rasterize(&meshes[0], &camera, &Style::default(), true).save_png(png)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Meshes a solid, saying (under `label`) what came out: the counts, the
/// volume against the solid's, whether it is closed.
fn mesh_of(label: &str, solid: &tpps::solid::Solid, resolution: u32) -> Result<Mesh, String> {
    let (mesh, report) =
        tpps::mesh::tessellate(solid, resolution).map_err(|e| format!("{label}: {e}"))?;
    if mesh.triangles.is_empty() {
        let faces = tpps::plan::BoundaryPlan::of(solid).boundary().count();
        return Err(if faces == 0 {
            format!("{label}: the solid has no boundary face with area to mesh")
        } else {
            format!(
                "{label}: at --resolution {resolution} every triangle of its {faces} boundary faces collapsed: give a higher --resolution"
            )
        });
    }
    // One line a solid; a mesh that is not closed gets a warning of its own.
    let [su, sv, sw] = report.segments;
    let volume = tpps::measure::volume(solid);
    let closed = report.open_edges == 0 && report.flipped_edges == 0;
    stderr_line!(
        "{label}: {} triangles, {} vertices (segments u {su}, v {sv}, w {sw}), volume {:.6} (the solid's {volume:.6}, {:+.3}%){}",
        mesh.triangles.len(),
        mesh.positions.len(),
        report.volume,
        100.0 * (report.volume - volume) / volume,
        if closed { ", watertight" } else { "" }
    );
    if !closed {
        stderr_line!(
            "warning: the mesh is not closed: {} edges not shared by two triangles, {} walked the same way by both",
            report.open_edges, report.flipped_edges
        );
    }
    Ok(mesh)
}
