//! Mesh → file bytes: binary STL (the usual exchange format of CAD and 3D
//! printing), Wavefront OBJ with normals, and 3MF (several named objects,
//! each with its colour: what slicers and CAD tools open as one model).

use super::Mesh;
use std::fmt::Write;
use std::path::Path;

/// A mesh file format, chosen by the output file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Binary STL (`*.stl`).
    Stl,
    /// Wavefront OBJ with normals (`*.obj`).
    Obj,
    /// 3MF (`*.3mf`): objects with names and colours.
    ThreeMf,
}

/// A mesh file that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum MeshFileError {
    /// The path names no format tpps writes.
    #[error("cannot tell the mesh format of `{}`: name it *.stl, *.obj or *.3mf", .0.display())]
    UnknownExtension(std::path::PathBuf),
    /// lib3mf could not build the package.
    #[error("cannot write the 3MF package: {0}")]
    ThreeMf(#[source] lib3mf::Error),
}

impl Format {
    /// The format named by the extension of `path` (`stl` or `obj`, in any
    /// case); an error for any other.
    pub fn from_path(path: &Path) -> Result<Format, MeshFileError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("stl") => Ok(Format::Stl),
            Some("obj") => Ok(Format::Obj),
            Some("3mf") => Ok(Format::ThreeMf),
            _ => Err(MeshFileError::UnknownExtension(path.to_path_buf())),
        }
    }

    /// The file's bytes for `mesh` (named and coloured as `3MF` keeps)
    /// in this format.
    pub fn write(self, mesh: &NamedMesh) -> Result<Vec<u8>, MeshFileError> {
        Ok(match self {
            Format::Stl => write_stl(mesh.mesh),
            Format::Obj => write_obj(mesh.mesh).into_bytes(),
            Format::ThreeMf => write_3mf(std::slice::from_ref(mesh))?,
        })
    }
}

/// Binary STL: an 80-byte header, the triangle count, then per triangle its
/// unit normal and corners as little-endian f32 and a zero attribute word.
/// A welded vertex is written with the same bits wherever it is used.
pub fn write_stl(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    let mut header = [b' '; 80];
    let title = b"tpps mesh";
    header[..title.len()].copy_from_slice(title);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in &mesh.triangles {
        let p = t.vertices.map(|v| mesh.positions[v as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        for v in std::iter::once(n).chain(p) {
            for c in v.to_array() {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&0u16.to_le_bytes());
    }
    out
}

/// OBJ: `v` positions, `vn` normals, `f v//vn` faces (1-based), numbers in
/// the shortest form that reads back to the same f64.
pub fn write_obj(mesh: &Mesh) -> String {
    let mut out = String::from("# tpps mesh\n");
    write_obj_body(&mut out, mesh, (0, 0));
    out
}

/// A solid's mesh with the name and colour a scene exports it under.
#[derive(Clone, Copy, Debug)]
pub struct NamedMesh<'a> {
    /// The solid's name: the object's and its material's.
    pub name: &'a str,
    /// RGB in [0, 1].
    pub color: [f64; 3],
    /// The mesh.
    pub mesh: &'a Mesh,
}

/// The OBJ of a scene, one object (`o`) per mesh with its material
/// (`usemtl`), and the MTL file `mtl_name` it refers to (a diffuse colour
/// per material).
pub fn write_obj_scene(meshes: &[NamedMesh], mtl_name: &str) -> (String, String) {
    let mut obj = format!("# tpps scene\nmtllib {mtl_name}\n");
    let mut mtl = String::from("# tpps scene materials\n");
    let mut offsets = (0, 0);
    for m in meshes {
        let _ = writeln!(obj, "o {}\nusemtl {}", m.name, m.name);
        write_obj_body(&mut obj, m.mesh, offsets);
        offsets.0 += m.mesh.positions.len() as u32;
        offsets.1 += m.mesh.normals.len() as u32;
        let [r, g, b] = m.color;
        let _ = writeln!(mtl, "newmtl {}\nKd {r} {g} {b}", m.name);
    }
    (obj, mtl)
}

/// The `v`, `vn` and `f` lines of `mesh`, its indices past `offsets`
/// (positions, normals) of the objects before it.
fn write_obj_body(out: &mut String, mesh: &Mesh, (positions, normals): (u32, u32)) {
    for p in &mesh.positions {
        let _ = writeln!(out, "v {} {} {}", p[0], p[1], p[2]);
    }
    for n in &mesh.normals {
        let _ = writeln!(out, "vn {} {} {}", n[0], n[1], n[2]);
    }
    for t in &mesh.triangles {
        let [a, b, c] =
            [0, 1, 2].map(|k| (t.vertices[k] + 1 + positions, t.normals[k] + 1 + normals));
        let _ = writeln!(out, "f {}//{} {}//{} {}//{}", a.0, a.1, b.0, b.1, c.0, c.1);
    }
}

/// A 3MF package of the meshes: one object each, named, with its colour as
/// a base material of one group.
pub fn write_3mf(meshes: &[NamedMesh]) -> Result<Vec<u8>, MeshFileError> {
    use lib3mf::{
        BaseMaterial, BaseMaterialGroup, BuildItem, Extension, Model, Object, Triangle, Vertex,
    };
    let mut model = Model::new();
    // Declares the `m:` namespace the colours are written in.
    model.required_extensions.push(Extension::Material);
    let mut group = BaseMaterialGroup::new(1);
    for (k, m) in meshes.iter().enumerate() {
        let [r, g, b] = m.color.map(crate::color::to_byte);
        group
            .materials
            .push(BaseMaterial::new(m.name.to_string(), (r, g, b, 255)));
        let mut mesh = lib3mf::Mesh::new();
        for p in &m.mesh.positions {
            mesh.vertices.push(Vertex::new(p[0], p[1], p[2]));
        }
        for t in &m.mesh.triangles {
            let [a, b, c] = t.vertices.map(|v| v as usize);
            mesh.triangles.push(Triangle::new(a, b, c));
        }
        let mut object = Object::new(k + 2);
        object.name = Some(m.name.to_string());
        object.mesh = Some(mesh);
        object.pid = Some(1);
        object.pindex = Some(k);
        model.resources.objects.push(object);
        model.build.items.push(BuildItem::new(k + 2));
    }
    model.resources.base_material_groups.push(group);
    let package = model
        .to_writer(std::io::Cursor::new(Vec::new()))
        .map_err(MeshFileError::ThreeMf)?;
    Ok(package.into_inner())
}
