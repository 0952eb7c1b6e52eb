//! Checked solid → a closed triangle mesh of its boundary, for CAD tools.
//!
//! Each boundary face (seams and faces without area are left out) is sampled
//! on a grid over its two free parameters. The grid along a parameter is the
//! same on every face that has it free, so two faces sample their shared
//! edge at the same points; coinciding points (shared edges, seams, apexes,
//! poles) are welded, triangles that lose a corner to welding are dropped,
//! and the triangles are oriented consistently with the outside out.

mod format;

pub use format::{
    write_3mf, write_obj, write_obj_scene, write_stl, Format, MeshFileError, NamedMesh,
};

use crate::expr::Param;
use crate::geom::{unit, DVec3};
use crate::plan::{BoundaryPlan, Surface};
use crate::solid::Solid;
use std::collections::{HashMap, VecDeque};

/// Segments along a parameter whose faces turn a full circle, by default.
pub const DEFAULT_RESOLUTION: u32 = 64;
/// Segments along one parameter, at most.
pub const MAX_SEGMENTS: u32 = 1024;
/// Samples per parameter when measuring how much a face turns.
const TURN_SAMPLES: usize = 33;

/// Why a solid has no mesh.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// M is not finite at a point of the boundary: the mesh would have a
    /// hole there.
    #[error("M is not finite at u={}, v={}, w={} on the face {face}: a mesh needs a finite boundary", at[0], at[1], at[2])]
    NotFinite {
        /// u, v, w there.
        at: [f64; 3],
        /// The face, named by its fixed parameter.
        face: String,
    },
    /// The map folds (W0002): a mesh of its faces would not bound its
    /// image, and the fold surface is not meshed.
    #[error("the solid folds (W0002, det J changes sign near u in [{:.4}, {:.4}], v in [{:.4}, {:.4}], w in [{:.4}, {:.4}]): a mesh of its six faces would not be the boundary of its image, so none is made", .region.0[0].lo, .region.0[0].hi, .region.0[1].lo, .region.0[1].hi, .region.0[2].lo, .region.0[2].hi)]
    Folds {
        /// Where det J changes sign.
        region: crate::folds::ParamBox,
    },
    /// The map covers part of its image twice (W0004): its faces' mesh
    /// would hold a doubled part.
    #[error("the solid covers part of itself twice (W0004, (u, v, w) = ({:.4}, {:.4}, {:.4}) and ({:.4}, {:.4}, {:.4}) map to one point): a mesh of its six faces would not be the boundary of its image, so none is made", .overlap.first[0], .overlap.first[1], .overlap.first[2], .overlap.second[0], .overlap.second[1], .overlap.second[2])]
    Overlaps {
        /// The two preimages of one point.
        overlap: crate::preimage::Overlap,
    },
}

/// A triangle mesh: welded positions, per-corner normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, coinciding points welded into one.
    pub positions: Vec<DVec3>,
    /// Unit normals, the exact ∂M/∂a × ∂M/∂b where the face has a tangent
    /// plane (the triangle's own normal at apexes and poles).
    pub normals: Vec<DVec3>,
    /// The triangles, indexing `positions` and `normals`.
    pub triangles: Vec<Triangle>,
}

/// Corners counter-clockwise seen from outside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Triangle {
    /// The corners, as indices into [`Mesh::positions`].
    pub vertices: [u32; 3],
    /// The corners' normals, in the same order, as indices into
    /// [`Mesh::normals`].
    pub normals: [u32; 3],
}

/// What the mesh of a face grid and its checks came to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshReport {
    /// Grid segments along u, v, w.
    pub segments: [u32; 3],
    /// Edges not shared by exactly two triangles (0: watertight, manifold).
    pub open_edges: usize,
    /// Edges two triangles walk in the same direction (0: oriented).
    pub flipped_edges: usize,
    /// The volume the triangles enclose (positive when they face outward).
    pub volume: f64,
}

/// Tessellates the boundary of `solid`; `resolution` is the number of
/// segments along a parameter whose faces turn a full circle (fewer where
/// they turn less, one where they are flat). A boundary point where M is
/// not finite is an error: the mesh would have a hole there.
pub fn tessellate(solid: &Solid, resolution: u32) -> Result<(Mesh, MeshReport), MeshError> {
    if let Some(region) = solid.folds().fold {
        return Err(MeshError::Folds { region });
    }
    if let Some(overlap) = solid.overlap() {
        return Err(MeshError::Overlaps { overlap });
    }
    let plan = BoundaryPlan::of(solid);
    let boundary: Vec<&Surface> = plan.boundary().collect();
    let segments = segments(&boundary, resolution.max(1));

    let mut welder = Welder::new(1e-9 * solid.bounds().radius);
    let mut mesh = Mesh::default();
    let mut grid_normals: Vec<Option<DVec3>> = Vec::new();
    let mut corner_normals: Vec<[u32; 3]> = Vec::new();
    let mut scratch = Vec::new();
    for surface in &boundary {
        let [pa, pb] = surface.map.free;
        let (na, nb) = (segments[pa as usize], segments[pb as usize]);
        let first = grid_normals.len() as u32;
        let mut vertex = Vec::with_capacity(((na + 1) * (nb + 1)) as usize);
        for j in 0..=nb {
            for i in 0..=na {
                let [a, b] = [(0, i, na), (1, j, nb)]
                    .map(|(k, i, n)| surface.map.ranges[k].lerp(i as f64 / n as f64));
                let e = surface.eval(a, b, &mut scratch);
                if !e.point.is_finite() {
                    return Err(MeshError::NotFinite {
                        at: surface.map.params(a, b),
                        face: solid.face_name(surface.face),
                    });
                }
                vertex.push(welder.insert(e.point, &mut mesh.positions));
                grid_normals.push(finite_unit(e.d_a.cross(e.d_b)));
            }
        }
        let at = |i: u32, j: u32| (j * (na + 1) + i) as usize;
        for j in 0..nb {
            for i in 0..na {
                let quad = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                for corners in [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]] {
                    let v = corners.map(|c| vertex[c]);
                    if v[0] != v[1] && v[1] != v[2] && v[0] != v[2] {
                        mesh.triangles.push(Triangle {
                            vertices: v,
                            normals: [0; 3],
                        });
                        corner_normals.push(corners.map(|c| first + c as u32));
                    }
                }
            }
        }
    }
    orient(&mut mesh, &mut corner_normals);
    assign_normals(&mut mesh, &grid_normals, &corner_normals);
    let (open_edges, flipped_edges) = edge_check(&mesh);
    let report = MeshReport {
        segments,
        open_edges,
        flipped_edges,
        volume: signed_volume(&mesh, &mesh.triangles),
    };
    Ok((mesh, report))
}

/// Segments along each parameter: one per 1/resolution of a full turn of
/// the faces' normals or of the parameter's lines, the most over every
/// boundary face with that parameter free and every line of a sample grid.
fn segments(boundary: &[&Surface], resolution: u32) -> [u32; 3] {
    let step = std::f64::consts::TAU / resolution as f64;
    let n = TURN_SAMPLES;
    let mut scratch = Vec::new();
    Param::ALL.map(|p| {
        let mut turn = 0.0f64;
        for surface in boundary {
            // Lines along p: p is free parameter `along`, the other one
            // takes n values.
            let Some(along) = surface.map.free.iter().position(|&q| q == p) else {
                continue;
            };
            for line in 0..n {
                let mut previous: Option<(Option<DVec3>, Option<DVec3>)> = None;
                let (mut normal_turn, mut tangent_turn) = (0.0, 0.0);
                for s in 0..n {
                    let mut sr = [line as f64 / (n - 1) as f64; 2];
                    sr[along] = s as f64 / (n - 1) as f64;
                    let [a, b] = [0, 1].map(|k| surface.map.ranges[k].lerp(sr[k]));
                    let e = surface.eval(a, b, &mut scratch);
                    let tangent = [e.d_a, e.d_b][along];
                    let here = (finite_unit(e.d_a.cross(e.d_b)), finite_unit(tangent));
                    if let Some((normal, tangent)) = previous {
                        normal_turn += angle(normal, here.0);
                        tangent_turn += angle(tangent, here.1);
                    }
                    previous = Some(here);
                }
                turn = turn.max(normal_turn).max(tangent_turn);
            }
        }
        // A full circle sums to 2π plus rounding: that is `resolution`.
        ((turn / step - 1e-6).ceil() as u32).clamp(1, MAX_SEGMENTS)
    })
}

/// Merges points closer than a tolerance (a spatial hash of that cell size).
struct Welder {
    tolerance: f64,
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl Welder {
    fn new(tolerance: f64) -> Welder {
        Welder {
            tolerance: tolerance.max(f64::MIN_POSITIVE),
            cells: HashMap::new(),
        }
    }

    fn insert(&mut self, p: DVec3, positions: &mut Vec<DVec3>) -> u32 {
        let cell = p.to_array().map(|c| (c / self.tolerance).floor() as i64);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [
                        cell[0].saturating_add(dx),
                        cell[1].saturating_add(dy),
                        cell[2].saturating_add(dz),
                    ];
                    for &i in self.cells.get(&key).into_iter().flatten() {
                        if positions[i as usize].distance(p) <= self.tolerance {
                            return i;
                        }
                    }
                }
            }
        }
        let i = positions.len() as u32;
        positions.push(p);
        self.cells.entry(cell).or_default().push(i);
        i
    }
}

/// Flips triangles so that neighbours walk their shared edge in opposite
/// directions, then turns each connected piece outward (positive volume).
fn orient(mesh: &mut Mesh, corner_normals: &mut [[u32; 3]]) {
    let edges = edge_map(&mesh.triangles);
    let count = mesh.triangles.len();
    let mut flip: Vec<Option<bool>> = vec![None; count];
    for seed in 0..count {
        if flip[seed].is_some() {
            continue;
        }
        flip[seed] = Some(false);
        let mut piece = vec![seed];
        let mut queue = VecDeque::from([seed]);
        while let Some(t) = queue.pop_front() {
            let v = mesh.triangles[t].vertices;
            for e in 0..3 {
                let (a, b) = (v[e], v[(e + 1) % 3]);
                let users = &edges[&(a.min(b), a.max(b))];
                if users.len() != 2 {
                    continue;
                }
                for &(other, forward) in users {
                    if other == t || flip[other].is_some() {
                        continue;
                    }
                    // Same direction as this triangle's edge: one of the two
                    // must turn.
                    let same = forward == (a < b);
                    flip[other] = Some(flip[t].expect("set") ^ same);
                    piece.push(other);
                    queue.push_back(other);
                }
            }
        }
        let turned = |t: usize, f: bool| {
            let v = mesh.triangles[t].vertices;
            if f {
                [v[0], v[2], v[1]]
            } else {
                v
            }
        };
        let volume: f64 = piece
            .iter()
            .map(|&t| tetra_volume(&mesh.positions, turned(t, flip[t].expect("set"))))
            .sum();
        if volume < 0.0 {
            for &t in &piece {
                flip[t] = flip[t].map(|f| !f);
            }
        }
    }
    for (t, f) in flip.into_iter().enumerate() {
        if f == Some(true) {
            mesh.triangles[t].vertices.swap(1, 2);
            corner_normals[t].swap(1, 2);
        }
    }
}

/// Per-corner normals on the outer side of each triangle: the face's exact
/// normal where it has one, else the triangle's.
fn assign_normals(mesh: &mut Mesh, grid_normals: &[Option<DVec3>], corner_normals: &[[u32; 3]]) {
    let mut index: HashMap<(u32, bool), u32> = HashMap::new();
    for (t, corners) in mesh.triangles.iter_mut().zip(corner_normals) {
        let p = t.vertices.map(|v| mesh.positions[v as usize]);
        let own = finite_unit((p[1] - p[0]).cross(p[2] - p[0])).unwrap_or(DVec3::Z);
        for (slot, &c) in t.normals.iter_mut().zip(corners) {
            *slot = match grid_normals[c as usize] {
                Some(n) => {
                    let outward = n.dot(own) >= 0.0;
                    *index.entry((c, outward)).or_insert_with(|| {
                        mesh.normals.push(if outward { n } else { -n });
                        mesh.normals.len() as u32 - 1
                    })
                }
                None => {
                    mesh.normals.push(own);
                    mesh.normals.len() as u32 - 1
                }
            };
        }
    }
}

/// Undirected edge → the triangles using it, each with whether it walks the
/// edge from the lower vertex index to the higher.
fn edge_map(triangles: &[Triangle]) -> HashMap<(u32, u32), Vec<(usize, bool)>> {
    let mut edges: HashMap<(u32, u32), Vec<(usize, bool)>> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        let v = tri.vertices;
        for e in 0..3 {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push((t, a < b));
        }
    }
    edges
}

/// Edges not shared by exactly two triangles, and shared edges both
/// triangles walk the same way.
fn edge_check(mesh: &Mesh) -> (usize, usize) {
    let edges = edge_map(&mesh.triangles);
    let open = edges.values().filter(|u| u.len() != 2).count();
    let flipped = edges
        .values()
        .filter(|u| u.len() == 2 && u[0].1 == u[1].1)
        .count();
    (open, flipped)
}

/// The volume enclosed by triangles (positive when they face outward).
pub fn signed_volume(mesh: &Mesh, triangles: &[Triangle]) -> f64 {
    triangles
        .iter()
        .map(|t| tetra_volume(&mesh.positions, t.vertices))
        .sum()
}

fn tetra_volume(positions: &[DVec3], v: [u32; 3]) -> f64 {
    let p = v.map(|i| positions[i as usize]);
    p[0].dot(p[1].cross(p[2])) / 6.0
}

fn angle(x: Option<DVec3>, y: Option<DVec3>) -> f64 {
    match (x, y) {
        (Some(x), Some(y)) => x.dot(y).clamp(-1.0, 1.0).acos(),
        _ => 0.0,
    }
}

/// The unit vector along `c`, if it has a finite direction.
fn finite_unit(c: DVec3) -> Option<DVec3> {
    unit(c).filter(|u| u.is_finite())
}
