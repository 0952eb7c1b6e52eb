//! The CPU renderer: the exact method of the shader in f64 over the
//! boundary plan's tapes, one rayon task per image row. It is the oracle
//! the GPU is tested against, and the fallback without one. Its Newton runs
//! and closed forms are the shader's, step for step; the order it tries
//! them in, and the cells it culls, use tables the shader has no cheap room
//! for (`tables`, and the gathering in `tracer`).
//!
//! `tables`: what is found once per surface; `tracer`: one ray; `closed`:
//! the closed forms; `section`: sections and the cut face.

mod closed;
mod section;
mod tables;
mod tracer;

use super::camera::Camera;
use super::shading::{depth_bytes, shade, Hit};
use super::{Image, Progress, RenderOptions, ShadeMode};
use crate::expr::Tape;
use crate::geom::{DVec3, Ray};
use crate::plan::fold::Fold;
use crate::plan::{BoundaryPlan, FaceKind};
use crate::solid::{Bounds, Range, Solid};
use crate::tuning::exact_method::*;
use rayon::prelude::*;
use tables::SurfaceTable;
use tracer::{Scratch, Tracer};

/// How the exact method searches, for the renderer and for references.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// Newton cells per free parameter, in place of each face's own (which
    /// follow its curvature).
    pub cells: Option<u32>,
    /// The most Newton steps one search of a cell takes.
    pub max_steps: u32,
    /// Newton gives up on a cell after this many steps in a row that want
    /// to leave it.
    pub patience: u32,
    /// Use the closed forms for planes and bilinear patches; without it every
    /// face runs Newton (the brute-force reference).
    pub specialise: bool,
}

impl Search {
    /// What the shader does (`exact_method` in src/shader/mod.rs).
    pub const SHADER: Search = Search {
        cells: None,
        max_steps: MAX_STEPS,
        patience: PATIENCE,
        specialise: true,
    };

    /// A dense, slow search: the high-precision reference of the accuracy
    /// harness.
    pub const REFERENCE: Search = Search {
        cells: Some(12),
        max_steps: 40,
        patience: u32::MAX,
        specialise: false,
    };
}

/// The most boundary crossings [`CpuRenderer::crossings`] lists.
pub const MAX_CROSSINGS: usize = 64;

/// A solid prepared for ray casting on the CPU.
pub struct CpuRenderer {
    surfaces: Vec<SurfaceTable>,
    /// The surfaces in the order they are traced: those with closed forms
    /// first (as in the shader), so that their hit culls the searches, then
    /// the flat ones, then the curved ones (whose cells are gathered and
    /// searched together).
    order: Vec<usize>,
    /// The fold surface of a folded map.
    fold: Option<Fold>,
    /// M and its partials along u, v, w, for points inside (sections).
    interior: Tape,
    interior_cells: [u32; 3],
    ranges: [Range; 3],
    bounds: Bounds,
    search: Search,
}

impl CpuRenderer {
    /// The renderer of the shader's search.
    pub fn new(solid: &Solid) -> CpuRenderer {
        CpuRenderer::with_search(solid, Search::SHADER)
    }

    /// The renderer of the shader's search over `plan`, `solid`'s (a
    /// compiled solid's, planned once).
    pub fn with_plan(solid: &Solid, plan: BoundaryPlan) -> CpuRenderer {
        CpuRenderer::of_plan(solid, plan, Search::SHADER)
    }

    /// A renderer that searches as `search` says.
    pub fn with_search(solid: &Solid, search: Search) -> CpuRenderer {
        let plan = match search.cells {
            None => BoundaryPlan::of(solid),
            Some(n) => BoundaryPlan::new(solid, Some(n)),
        };
        CpuRenderer::of_plan(solid, plan, search)
    }

    fn of_plan(solid: &Solid, plan: BoundaryPlan, search: Search) -> CpuRenderer {
        let bounds = solid.bounds();
        let fold = plan.fold;
        let surfaces: Vec<SurfaceTable> = plan
            .surfaces
            .into_iter()
            .map(|surface| SurfaceTable::new(surface, bounds.radius))
            .collect();
        let mut order: Vec<usize> = (0..surfaces.len()).collect();
        order.sort_by_key(|&k| match surfaces[k].surface.kind {
            FaceKind::Plane | FaceKind::Bilinear => 0,
            FaceKind::Flat => 1,
            _ => 2,
        });
        CpuRenderer {
            surfaces,
            order,
            fold,
            interior: Tape::new(solid.graph(), &solid.point_and_jacobian()),
            interior_cells: plan.interior_cells,
            ranges: solid.ranges(),
            bounds,
            search,
        }
    }

    /// Renders the solid as the camera sees it.
    pub fn render(&self, camera: &Camera, options: &RenderOptions, progress: &Progress) -> Image {
        let frame = camera.frame();
        let lights = options.style.lights(&frame);
        let (w, h) = (camera.width as usize, camera.height as usize);
        let n = options.samples.max(1);
        let rows: Vec<Vec<u8>> = (0..h)
            .into_par_iter()
            .map(|r| {
                let mut scratch = Scratch::default();
                let mut row = Vec::with_capacity(4 * w);
                for c in 0..w {
                    if options.shade == ShadeMode::Depth {
                        let dir = camera.direction(&frame, c as f64 + 0.5, r as f64 + 0.5);
                        let hit = self.hit(&Ray::new(camera.eye, dir), options, &mut scratch);
                        row.extend(depth_bytes(&hit));
                        continue;
                    }
                    let mut sum = DVec3::ZERO;
                    for sy in 0..n {
                        for sx in 0..n {
                            let ox = (sx as f64 + 0.5) / n as f64 - 0.5;
                            let oy = (sy as f64 + 0.5) / n as f64 - 0.5;
                            let dir =
                                camera.direction(&frame, c as f64 + 0.5 + ox, r as f64 + 0.5 + oy);
                            let hit = self.hit(&Ray::new(camera.eye, dir), options, &mut scratch);
                            sum += shade(&hit, &lights, options);
                        }
                    }
                    let count = (n * n) as f64;
                    row.extend((sum / count).to_array().map(super::to_byte));
                    row.push(255);
                }
                progress.advance(1);
                row
            })
            .collect();
        Image {
            width: camera.width,
            height: camera.height,
            rgba: rows.concat(),
        }
    }

    /// What the ray meets, cut by the section plane where `options` has one.
    fn hit(&self, ray: &Ray, options: &RenderOptions, scratch: &mut Scratch) -> Hit {
        match &options.section {
            Some(plane) => self.trace_cut(ray, plane, scratch),
            None => self.trace(ray, scratch),
        }
    }

    /// The nearest hit along the ray: as `trace_exact` in the shader.
    fn trace(&self, ray: &Ray, scratch: &mut Scratch) -> Hit {
        Tracer::trace_between(self, ray, (0.0, 1e30), scratch)
    }

    /// Where the ray meets the boundary surfaces (faces, those inside the
    /// image of a folded map too, and the fold) for t in [0, `t_max`),
    /// nearest first: the nearest hit, then the nearest past it, and so on
    /// (at most `MAX_CROSSINGS`). Between two the ray is, as a rule, inside
    /// the image or outside it throughout; a ray that crosses one Newton
    /// cell twice away from edge-on may be found crossing it once.
    pub fn crossings(&self, ray: &Ray, t_max: f64) -> Vec<f64> {
        let mut scratch = Scratch::default();
        // Past a hit by the convergence tolerance, so that neither it nor
        // a neighbouring cell's root at the same point is found again.
        let step = CONVERGENCE * self.bounds.radius;
        let mut crossings: Vec<f64> = Vec::new();
        while crossings.len() < MAX_CROSSINGS {
            let from = crossings.last().map_or(0.0, |t| t + step);
            let hit = Tracer::trace_between(self, ray, (from, t_max), &mut scratch);
            if hit.face.is_none() {
                break;
            }
            crossings.push(hit.t);
        }
        crossings
    }

    /// How a surface is searched: its kind, or Newton everywhere for the
    /// brute-force reference.
    fn kind(&self, table: &SurfaceTable) -> FaceKind {
        match (self.search.specialise, table.surface.kind) {
            (false, kind) if kind.is_boundary() => FaceKind::Curved,
            (_, kind) => kind,
        }
    }

    /// The bounding sphere the renderer clips rays to.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }
}
