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
    /// For edge lines: the face hit plus one in red (0 on a miss), the
    /// ray's log2 distance in green and blue (high, low byte; see
    /// [`DEPTH_LOG2_SPAN`]), exactly.
    Ids = 5,
    /// The distance from the eye along the pixel's ray to the hit (+inf on
    /// a miss) as the four little-endian bytes of an f32 in red, green,
    /// blue and alpha, exactly: one sample at the pixel's centre.
    Depth = 6,
}

impl ShadeMode {
    /// Every mode, with the name of its shader constant.
    pub const ALL: [(ShadeMode, &'static str); 7] = [
        (ShadeMode::Lambert, "SHADE_LAMBERT"),
        (ShadeMode::Normals, "SHADE_NORMALS"),
        (ShadeMode::Iterations, "SHADE_ITERATIONS"),
        (ShadeMode::Faces, "SHADE_FACES"),
        (ShadeMode::Counts, "SHADE_COUNTS"),
        (ShadeMode::Ids, "SHADE_IDS"),
        (ShadeMode::Depth, "SHADE_DEPTH"),
    ];

    /// The `SHADE_ANY` of the shaders: a value no mode has, the
    /// `SHADE_FIXED` of a shader whose uniform picks the mode each frame.
    pub const ANY: u32 = ShadeMode::ALL.len() as u32;

    /// The modes a viewer steps through (its S key), in order, with the
    /// names `--shade` gives them.
    pub const INTERACTIVE: [(ShadeMode, &'static str); 4] = [
        (ShadeMode::Lambert, "lambert"),
        (ShadeMode::Normals, "normals"),
        (ShadeMode::Iterations, "iterations"),
        (ShadeMode::Faces, "faces"),
    ];

    /// The mode after this one in [`ShadeMode::INTERACTIVE`] (the first
    /// after the last, or after a mode not in it).
    pub fn next_interactive(self) -> ShadeMode {
        let modes = ShadeMode::INTERACTIVE.map(|(mode, _)| mode);
        let next = modes.iter().position(|&m| m == self).map_or(0, |k| k + 1);
        modes[next % modes.len()]
    }
}

/// The key light's direction in the camera's frame (right, up, back
/// towards the eye): to the left of the viewer, above and in front, so
/// faces turned left and right of the view differ (a headlight lights them
/// alike) and tops are brightest.
pub const KEY_LIGHT: [f64; 3] = [-0.7, 0.5, 0.5];
/// The fill light's direction in the camera's frame: from the right, near
/// the viewer, so faces turned from the key still show their shape.
pub const FILL_LIGHT: [f64; 3] = [0.6, 0.1, 0.8];
/// The share of the diffuse light the key gives.
pub const KEY_WEIGHT: f64 = 0.8;
/// The share of the diffuse light the fill gives (their sum is capped at
/// one).
pub const FILL_WEIGHT: f64 = 0.3;

/// The exponent of Lambert intensity.
pub const GAMMA: f64 = 0.45;
/// The heat map's scale where none is given and none is measured (the
/// viewer): Newton steps at or above this are its hottest colour.
pub const HEAT_MAX: u32 = 200;

/// The colour of each surface in `ShadeMode::Faces`: the six faces in the
/// plan's order, then the fold ([`FOLD_FACE`]).
pub const FACE_COLORS: [[f64; 3]; 7] = [
    [0.90, 0.30, 0.25],
    [0.95, 0.65, 0.20],
    [0.30, 0.70, 0.35],
    [0.25, 0.65, 0.85],
    [0.45, 0.35, 0.85],
    [0.85, 0.40, 0.75],
    [0.55, 0.55, 0.50],
];

/// What each of [`FACE_COLORS`] is called, for a legend.
pub const FACE_COLOR_NAMES: [&str; 7] = [
    "red", "orange", "green", "sky blue", "violet", "pink", "grey",
];

/// `ShadeMode::Ids` codes log2 of the ray's distance in
/// [−DEPTH_LOG2_SPAN, DEPTH_LOG2_SPAN] with 16 bits: steps of 0.07% in
/// distance.
pub const DEPTH_LOG2_SPAN: f64 = 32.0;

/// The colour of edge lines, RGB in [0, 1].
pub const EDGE_COLOR: [f64; 3] = [0.12, 0.10, 0.08];

/// The face index of a hit on the fold surface of a folded map.
pub const FOLD_FACE: usize = 6;

/// The face index of a section's cut face.
pub const SECTION_FACE: usize = 7;

/// The fields of the skeleton's `Camera` uniform (group 0, binding 0,
/// std140, one vec4 each) and what each carries, for the interface comment
/// of generated files; `render::gpu::CameraUniform` is its Rust form.
pub const CAMERA_FIELDS: [(&str, &str); 10] = [
    ("eye", "xyz: the eye, in the solid's coordinates; w: focal length, in image heights"),
    ("right", "xyz: the image's right, unit; w: image width, pixels"),
    ("up", "xyz: the image's up, unit; w: image height, pixels"),
    ("forward", "xyz: from the eye to the point looked at, unit; w: ambient light, 0..1"),
    ("color", "rgb: the solid's colour, 0..1"),
    ("background", "rgb: the background's colour, 0..1"),
    ("section", "the cut plane xyz . p = w, |xyz| = 1, keeping xyz . p <= w"),
    ("mode", "u32 x: shading mode (see below); y: samples per pixel side; z: 1 to cut by the section plane; w: Newton steps the heat map shows hottest"),
    ("key_light", "xyz: towards the key light, unit"),
    ("fill_light", "xyz: towards the fill light, unit"),
];

/// The fields of the skeleton's `Embedding` uniform (group 0, binding 1,
/// std140), which only `fs_embed` reads; `render::embed::EmbeddingUniform`
/// is its Rust form.
pub const EMBEDDING_FIELDS: [(&str, &str); 5] = [
    ("clip", "mat4x4: the solid's (a placed shape's: the shape's) coordinates to clip space (wgpu's depth, z / w in 0..1, 0 at the near plane; depth test less)"),
    ("unclip", "mat4x4: the inverse of clip"),
    ("viewport", "xy: the viewport's top-left corner; zw: its size; in framebuffer pixels"),
    ("placement", "mat4x4: the solid's coordinates to the world's (the identity but for a shape placed in a scene)"),
    ("normals", "mat3x3: the placement's inverse transpose, for normals"),
];
