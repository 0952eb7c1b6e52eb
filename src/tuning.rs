//! The numbers of the ray–surface algorithm that several stages share, in
//! one place: the shader bakes them into its constants and the CPU renderer
//! reads them, so both run one algorithm; the plan and the check size their
//! margins by them.

/// The exact method's tuning. The compiler bakes these into the shader and
/// the CPU renderer reads them, so both run one algorithm.
pub mod exact_method {
    /// Newton steps from one start, at most.
    pub const MAX_STEPS: u32 = 12;
    /// Newton gives up on a cell after this many steps in a row that want
    /// to leave it: its root, if any, is a neighbour's. (Two lost roots on
    /// the torus sector's 45° cells; three lose none.)
    pub const PATIENCE: u32 = 3;
    /// Newton stays in its cell widened by this fraction on each side.
    pub const CELL_MARGIN: f64 = 0.1;
    /// A ray meets a face edge-on when |n̂ · d| is below this, sin 22.5°:
    /// the normal turns by up to 45° across a cell, so a ray this close to
    /// edge-on at a cell's centre may touch the cell. Such a cell, or one
    /// whose root is met edge-on, is searched again in its four quarters:
    /// the ray may cross it twice, and Newton from a centre turned away from
    /// the ray finds one of the roots, or none (wrong faces on the
    /// silhouettes of the cylinders and the twisted prism without it).
    pub const GRAZING: f64 = 0.382_683_432_365_089_8;
    /// A cell inside the solid (sections) holds points within this times
    /// (|∂M/∂u| Δu + |∂M/∂v| Δv + |∂M/∂w| Δw) of its centre: 0.5 for an
    /// affine cell, more for curvature; farther points skip the cell. Face
    /// cells are culled by their sampled reach (`Face::cell_reach`).
    pub const CELL_REACH: f64 = 0.75;
    /// How far past its range (a fraction of the width) a hit's free
    /// parameter may lie, so shared edges leave no cracks.
    pub const EDGE_TOLERANCE: f64 = 1e-4;
    /// Converged when the residual is below this times the bounding radius.
    pub const CONVERGENCE: f64 = 1e-5;
    /// A face Jacobian whose determinant is below this is singular.
    pub const SINGULAR: f64 = 1e-20;
    /// A hit whose normal ∂M/∂a × ∂M/∂b, times the face's parameter area,
    /// is below this times the squared bounding radius sits at a singular
    /// point of the parametrisation (a pole, an apex, a collapsed edge):
    /// its normal is taken at a point [`NUDGE`] of the way to the face's
    /// centre, the limit of the normals around it.
    pub const SINGULAR_NORMAL: f64 = 1e-4;
    /// How far towards the face's centre a singular point's normal is
    /// taken, as a fraction of the way (0.09° on the ball's pole).
    pub const NUDGE: f64 = 1e-3;
    /// Halvings a ray's own subdivision makes of a leaf of an enclosure
    /// tree in the shader's certified search, at most, along a and b
    /// together (the f64 search's are `search::RAY_LEVELS` a side): past
    /// them an undecided box is solved by Newton from its middle. The
    /// shader's halves keep the leaf's partials, so halving only narrows
    /// down where a root may be; the f64 search's are bounded afresh.
    pub const SHADER_RAY_LEVELS: u32 = 6;
    /// `SHADER_RAY_LEVELS` of a standalone shader, whose tree is cut to its
    /// top nodes (`shader::tree::STANDALONE_NODES`): its leaves are large,
    /// and its rays halve them the more.
    pub const STANDALONE_RAY_LEVELS: u32 = 8;
    /// Newton steps, at most, in a box of the certified search where the
    /// ray's system is one-to-one but not proven to have its root there
    /// (its interval Jacobian has no singular matrix, the Krawczyk test is
    /// undecided): a root there is reached in a few steps from the middle,
    /// as G is nearly linear over the box, so a slower Newton (or one that
    /// wants to leave the box twice running) leaves the box undecided, to be
    /// halved.
    pub const UNIQUE_STEPS: u32 = 8;
    /// The shader's f32 rounding allowance, relative to the magnitudes
    /// involved: what its certified search adds to each bound and residual
    /// so that a box that holds a root is not culled by f32 rounding (the
    /// tree's bounds are rounded outward to f32; M evaluated in f32 at a
    /// box's middle errs by a few ulps of the values it sums).
    pub const F32_SLACK: f64 = 4e-6;
}

/// The paper's method as its authors' shader runs it.
pub mod paper_method {
    /// The step of its central differences (and of its normals' extra rays).
    pub const DELTA: f64 = 1e-3;
    /// Newton steps per face, at most.
    pub const MAX_STEPS: u32 = 100;
}
