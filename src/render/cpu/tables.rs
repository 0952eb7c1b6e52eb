//! What the CPU renderer finds once per surface, from the boundary plan:
//! each Newton cell's centre, reach, box and quarters, each block's centre
//! and reach, a polygon face's edges. The shader, which has no cheap tables,
//! evaluates these per ray.

use crate::geom::{DVec2, DVec3};
use crate::plan::{CellBox, FaceKind, Polygon, Surface, SurfacePoint, BLOCK_CELLS};
use crate::tuning::exact_method::{CELL_MARGIN, EDGE_TOLERANCE};

/// A surface with its tables.
pub(super) struct SurfaceTable {
    pub surface: Surface,
    /// A plane face's polygon.
    pub polygon: Option<Polygon>,
    /// The Newton cells, row by row along a, and their blocks of
    /// `BLOCK_CELLS` × `BLOCK_CELLS` (on the surfaces searched by Newton).
    pub cells: Vec<Cell>,
    pub blocks: Vec<Block>,
}

/// A Newton cell: M and its partials at its centre, how far its points lie
/// from the centre at most, its box in the frame of its centre (None where
/// the frame degenerates: the sphere of its reach stands alone there), and
/// its quarters (lo lo, hi lo, lo hi, hi hi), for the rays that meet the
/// cell nearly edge-on.
#[derive(Clone, Copy)]
pub(super) struct Cell {
    pub centre: SurfacePoint,
    pub reach: f64,
    pub cell_box: Option<CellBox>,
    pub quarters: [Quarter; 4],
}

/// A block of cells: M at its centre, and how far its points lie from it.
#[derive(Clone, Copy)]
pub(super) struct Block {
    pub centre: DVec3,
    pub reach: f64,
}

/// A quarter of a Newton cell: M and its partials at its centre, and its box.
#[derive(Clone, Copy)]
pub(super) struct Quarter {
    pub centre: SurfacePoint,
    pub cell_box: Option<CellBox>,
}

/// Samples per parameter of a Newton cell for its box.
pub(super) const BOX_SAMPLES: usize = 7;

impl SurfaceTable {
    /// The tables of `surface`; `search` says whether it is searched by
    /// Newton (it has cells then).
    pub fn new(surface: Surface, search: bool, radius: f64) -> SurfaceTable {
        let mut table = SurfaceTable {
            polygon: (surface.kind == FaceKind::Plane)
                .then(|| Polygon::new(surface.corners, radius)),
            surface,
            cells: Vec::new(),
            blocks: Vec::new(),
        };
        if search {
            table.evaluate_cells(&mut Vec::new());
        }
        table
    }

    /// The surface's parameter box.
    pub fn face_box(&self) -> FaceBox {
        let [ra, rb] = self.surface.map.ranges;
        FaceBox {
            lo: DVec2::new(ra.lo, rb.lo),
            hi: DVec2::new(ra.hi, rb.hi),
        }
    }

    /// Cell `cell` of the grid (row by row along a).
    pub fn cell_region(&self, cell: usize) -> Region {
        let grid = self.surface.cells;
        let fbox = self.face_box();
        let size = (fbox.hi - fbox.lo) / DVec2::new(grid[0] as f64, grid[1] as f64);
        let corner = DVec2::new(
            (cell as u32 % grid[0]) as f64,
            (cell as u32 / grid[0]) as f64,
        );
        Region {
            lo: fbox.lo + corner * size,
            size,
        }
    }

    /// Fills `cells` and `blocks` over the face's parameter box, with the
    /// plan's sampled reach of each cell and each block.
    fn evaluate_cells(&mut self, scratch: &mut Vec<f64>) {
        let surface = &self.surface;
        let centre = |region: &Region, scratch: &mut Vec<f64>| {
            let c = region.centre();
            surface.eval(c.x, c.y, scratch)
        };
        // A quarter's samples are the (n + 1) / 2 a side it shares with
        // the cell's n × n (n odd).
        let n = BOX_SAMPLES;
        let cells = surface
            .reach
            .cells
            .iter()
            .enumerate()
            .map(|(c, &reach)| {
                let region = self.cell_region(c);
                let quarters = [0, 1, 2, 3].map(|q| {
                    let quarter = region.quarter(q);
                    Quarter {
                        centre: centre(&quarter, scratch),
                        cell_box: surface.region_box(
                            quarter.lo,
                            quarter.size,
                            n.div_ceil(2),
                            scratch,
                        ),
                    }
                });
                Cell {
                    centre: centre(&region, scratch),
                    reach,
                    cell_box: surface.region_box(region.lo, region.size, n, scratch),
                    quarters,
                }
            })
            .collect();
        let grid = surface.cells;
        let fbox = self.face_box();
        let size = self.cell_region(0).size;
        let blocks = grid.map(|c| c.div_ceil(BLOCK_CELLS));
        self.blocks = surface
            .reach
            .blocks
            .iter()
            .enumerate()
            .map(|(b, &reach)| {
                let b = b as u32;
                let first = [b % blocks[0], b / blocks[0]].map(|x| x * BLOCK_CELLS);
                let last = [0, 1].map(|k| (first[k] + BLOCK_CELLS).min(grid[k]));
                let mid = DVec2::new(
                    0.5 * (first[0] + last[0]) as f64,
                    0.5 * (first[1] + last[1]) as f64,
                );
                let ab = fbox.lo + mid * size;
                Block {
                    centre: surface.point(ab.x, ab.y, scratch),
                    reach,
                }
            })
            .collect();
        self.cells = cells;
    }

    /// Calls `visit` with each cell (row by row along a within each block)
    /// whose centre, and whose block's centre, the ray passes `near`.
    pub fn near_cells(&self, near: impl Fn(DVec3, f64) -> bool, mut visit: impl FnMut(usize)) {
        let grid = self.surface.cells;
        let blocks = grid.map(|c| c.div_ceil(BLOCK_CELLS));
        for (b, block) in (0..).zip(&self.blocks) {
            if !near(block.centre, block.reach) {
                continue;
            }
            let first = [b % blocks[0], b / blocks[0]].map(|x| x * BLOCK_CELLS);
            let last = [0, 1].map(|k| (first[k] + BLOCK_CELLS).min(grid[k]));
            for j in first[1]..last[1] {
                for i in first[0]..last[0] {
                    let cell = (j * grid[0] + i) as usize;
                    if near(self.cells[cell].centre.point, self.cells[cell].reach) {
                        visit(cell);
                    }
                }
            }
        }
    }
}

/// A face's parameter box, as `FaceBox` in the shader.
#[derive(Clone, Copy)]
pub(super) struct FaceBox {
    pub lo: DVec2,
    pub hi: DVec2,
}

impl FaceBox {
    /// Whether `ab` is on the face, within the edge tolerance.
    pub fn holds(&self, ab: DVec2) -> bool {
        let slack = EDGE_TOLERANCE * (self.hi - self.lo);
        ab.cmpge(self.lo - slack).all() && ab.cmple(self.hi + slack).all()
    }

    /// The parameters at fractions `sr` of the box.
    pub fn lerp(&self, sr: DVec2) -> DVec2 {
        self.lo + sr * (self.hi - self.lo)
    }
}

/// A Newton cell's (or quarter's) part of the parameter box: its corner
/// and size.
#[derive(Clone, Copy)]
pub(super) struct Region {
    pub lo: DVec2,
    pub size: DVec2,
}

impl Region {
    pub fn centre(&self) -> DVec2 {
        self.lo + 0.5 * self.size
    }

    /// Quarter `q` (lo lo, hi lo, lo hi, hi hi).
    pub fn quarter(&self, q: usize) -> Region {
        let size = 0.5 * self.size;
        let corner = DVec2::new((q % 2) as f64, (q / 2) as f64);
        Region {
            lo: self.lo + corner * size,
            size,
        }
    }

    /// The region widened by the cell margin on every side, where Newton
    /// stays.
    pub fn widened(&self) -> (DVec2, DVec2) {
        (
            self.lo - CELL_MARGIN * self.size,
            self.lo + (1.0 + CELL_MARGIN) * self.size,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell's box, built from `BOX_SAMPLES` points a side, and every
    /// quarter's, holds the points of its region sampled four times as
    /// densely: the margin covers what bulges between the samples, on every
    /// example.
    #[test]
    fn cell_boxes_hold_their_cells() {
        let dense = 4 * (BOX_SAMPLES - 1) + 1;
        let mut checked = 0;
        for (path, solid) in crate::example_solids() {
            let radius = solid.bounds().radius;
            let mut scratch = Vec::new();
            for surface in crate::plan::BoundaryPlan::of(&solid).boundary() {
                let table = SurfaceTable::new(surface.clone(), true, radius);
                for (index, cell) in table.cells.iter().enumerate() {
                    let region = table.cell_region(index);
                    let quarters = cell.quarters.iter().enumerate();
                    let regions =
                        quarters.map(|(q, quarter)| (region.quarter(q), quarter.cell_box));
                    for (region, cell_box) in regions.chain([(region, cell.cell_box)]) {
                        let Some(cell_box) = cell_box else { continue };
                        for s in 0..dense * dense {
                            let x = DVec2::new((s % dense) as f64, (s / dense) as f64)
                                / (dense - 1) as f64;
                            let ab = region.lo + x * region.size;
                            let point = table.surface.point(ab.x, ab.y, &mut scratch);
                            assert!(
                                cell_box.holds(point),
                                "{}: face {:?}, cell {index}: M({ab}) outside its box",
                                path.display(),
                                surface.face,
                            );
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 500, "only {checked} cells and quarters had boxes");
    }
}
