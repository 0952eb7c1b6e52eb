//! What a picture shows, defined once for the shader (which the compiler
//! writes these into) and the CPU renderer: the shading modes, the gamma,
//! the heat map's scale, the colours of the surfaces and the index of a
//! section's cut face.

/// How a pixel is coloured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShadeMode {
    /// Lambert shading with the ambient light and gamma of the style.
    #[default]
    Lambert = 0,
    /// The normal's components mapped to RGB.
    Normals = 1,
    /// Newton steps per pixel as a heat map.
    Iterations = 2,
    /// A colour per boundary surface hit.
    Faces = 3,
    /// For benchmarks: Newton steps in red and green (low, high byte), face
    /// solves in blue, exactly.
    Counts = 4,
}

impl ShadeMode {
    /// Every mode, with the name of its shader constant.
    pub const ALL: [(ShadeMode, &'static str); 5] = [
        (ShadeMode::Lambert, "SHADE_LAMBERT"),
        (ShadeMode::Normals, "SHADE_NORMALS"),
        (ShadeMode::Iterations, "SHADE_ITERATIONS"),
        (ShadeMode::Faces, "SHADE_FACES"),
        (ShadeMode::Counts, "SHADE_COUNTS"),
    ];
}

/// The exponent of Lambert intensity.
pub const GAMMA: f64 = 0.45;
/// Iteration counts at or above this are the hottest colour of the heat map.
pub const HEAT_MAX: f64 = 200.0;

/// The colour of each surface in `ShadeMode::Faces`, in the plan's order.
pub const FACE_COLORS: [[f64; 3]; 6] = [
    [0.90, 0.30, 0.25],
    [0.95, 0.65, 0.20],
    [0.30, 0.70, 0.35],
    [0.25, 0.65, 0.85],
    [0.45, 0.35, 0.85],
    [0.85, 0.40, 0.75],
];

/// The face index of a section's cut face.
pub const SECTION_FACE: usize = 6;
