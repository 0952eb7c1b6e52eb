//! Compiled solid → image: one camera and one shading definition, a wgpu
//! renderer and a CPU renderer of the same algorithm.

pub mod accuracy;
#[cfg(feature = "animation")]
pub mod animation;
pub mod camera;
pub mod cpu;
pub mod embed;
pub mod gpu;
pub mod page;
pub mod proxy;
pub mod raster;
mod renderer;
pub mod scene;
pub mod section;
pub mod shading;
#[cfg(feature = "viewer")]
pub mod window;

pub use camera::Camera;
pub use renderer::{
    frames, turntable, with_heat_scale, Backend, Draw, Fallback, GpuPipeline, Pipeline,
    RenderError, Renderer,
};
pub use shading::{ShadeMode, Style};

use std::sync::atomic::{AtomicU64, Ordering};

/// The largest image side tpps renders (a GPU may allow less): 16384² RGBA
/// is 1 GiB.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// What to draw, besides the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// How pixels are coloured.
    pub shade: ShadeMode,
    /// Samples per pixel side: n gives n×n samples a pixel.
    pub samples: u32,
    /// The colours and ambient light.
    pub style: Style,
    /// Cut the solid by this plane (a solid compiled with sections).
    pub section: Option<section::Plane>,
    /// In `ShadeMode::Iterations`, the Newton steps shown in the hottest
    /// colour; when absent, the most any pixel took ([`Renderer::render`]
    /// measures it first).
    pub heat_scale: Option<u32>,
    /// Draw face borders and silhouettes as thin lines
    /// ([`shading::draw_edges`]).
    pub edges: bool,
}

impl RenderOptions {
    /// These options as a picture of data is drawn: `shade` (depth, ids,
    /// counts), one sample a pixel, no edges.
    pub fn data(&self, shade: ShadeMode) -> RenderOptions {
        RenderOptions {
            shade,
            samples: 1,
            edges: false,
            ..*self
        }
    }
}

/// The most Newton steps of any pixel of a `ShadeMode::Counts` image, at
/// least one: a heat map's own scale.
pub fn most_steps(counts: &Image) -> u32 {
    let most = counts
        .rgba
        .chunks_exact(4)
        .map(|p| p[0] as u32 + 256 * p[1] as u32)
        .max();
    most.unwrap_or(0).max(1)
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            shade: ShadeMode::Lambert,
            samples: 1,
            style: Style::default(),
            section: None,
            heat_scale: None,
            edges: false,
        }
    }
}

/// An 8-bit RGBA image, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// The width in pixels.
    pub width: u32,
    /// The height in pixels.
    pub height: u32,
    /// Four bytes a pixel, row after row from the top, without padding.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The RGBA bytes of column `c`, row `r` (from the top); panics outside
    /// the image.
    pub fn pixel(&self, c: u32, r: u32) -> [u8; 4] {
        let i = 4 * (r * self.width + c) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// The image as the bytes of an 8-bit RGBA PNG file.
    pub fn encode_png(&self) -> Result<Vec<u8>, ImageError> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width, self.height);
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header()?;
            writer.write_image_data(&self.rgba)?;
        }
        Ok(out)
    }

    /// The image as the bytes of a baseline JPEG file (quality
    /// [`JPEG_QUALITY`]; alpha is dropped, the image is opaque).
    pub fn encode_jpeg(&self) -> Result<Vec<u8>, ImageError> {
        let too_large = || ImageError::TooLargeForJpeg {
            width: self.width,
            height: self.height,
        };
        let width = u16::try_from(self.width).map_err(|_| too_large())?;
        let height = u16::try_from(self.height).map_err(|_| too_large())?;
        let mut out = Vec::new();
        jpeg_encoder::Encoder::new(&mut out, JPEG_QUALITY).encode(
            &self.rgba,
            width,
            height,
            jpeg_encoder::ColorType::Rgba,
        )?;
        Ok(out)
    }

    /// Writes the image to `path` as an 8-bit RGBA PNG.
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), ImageError> {
        self.save(path, StillFormat::Png)
    }

    /// Writes the image to `path` in `format`.
    pub fn save(&self, path: &std::path::Path, format: StillFormat) -> Result<(), ImageError> {
        let bytes = match format {
            StillFormat::Png => self.encode_png()?,
            StillFormat::Jpeg => self.encode_jpeg()?,
        };
        std::fs::write(path, bytes).map_err(|source| ImageError::Write {
            path: path.to_owned(),
            source,
        })
    }

    /// Reads an 8-bit RGBA PNG file; any other colour type or depth is an
    /// error.
    pub fn load_png(path: &std::path::Path) -> Result<Image, ImageError> {
        let file = std::fs::File::open(path).map_err(|source| ImageError::Read {
            path: path.to_owned(),
            source,
        })?;
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .map_err(|e| ImageError::Decode {
                path: path.to_owned(),
                why: e.to_string(),
            })?;
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| ImageError::Decode {
                path: path.to_owned(),
                why: e.to_string(),
            })?;
        if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
            return Err(ImageError::NotRgba8 {
                path: path.to_owned(),
            });
        }
        buf.truncate(info.buffer_size());
        Ok(Image {
            width: info.width,
            height: info.height,
            rgba: buf,
        })
    }
}

/// Distances from the eye along each pixel's ray (through the pixel's
/// centre) to the first point of the solid, +inf where the ray misses it:
/// what a compositor needs besides the colour.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthImage {
    /// The width in pixels.
    pub width: u32,
    /// The height in pixels.
    pub height: u32,
    /// One distance a pixel, row after row from the top, in the solid's
    /// units.
    pub depth: Vec<f32>,
}

impl DepthImage {
    /// The distances of a `ShadeMode::Depth` image (each pixel the bytes of
    /// an f32, low byte first).
    pub fn from_bytes(image: &Image) -> DepthImage {
        DepthImage {
            width: image.width,
            height: image.height,
            depth: image
                .rgba
                .chunks_exact(4)
                .map(|p| f32::from_le_bytes([p[0], p[1], p[2], p[3]]))
                .collect(),
        }
    }

    /// The distance at column `c`, row `r` (from the top).
    pub fn at(&self, c: u32, r: u32) -> f32 {
        self.depth[(r * self.width + c) as usize]
    }

    /// The image as a NumPy `.npy` file: float32, shape (height, width),
    /// rows from the top.
    pub fn encode_npy(&self) -> Result<Vec<u8>, ImageError> {
        use npyz::WriterBuilder;
        let mut out = Vec::new();
        let mut writer = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&[self.height as u64, self.width as u64])
            .writer(&mut out)
            .begin_nd()?;
        writer.extend(self.depth.iter().copied())?;
        writer.finish()?;
        Ok(out)
    }
}

/// The quality a JPEG is written at, of 100.
pub const JPEG_QUALITY: u8 = 92;

/// A file format for a still image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StillFormat {
    /// PNG, lossless, 8-bit RGBA.
    Png,
    /// Baseline JPEG.
    Jpeg,
}

impl StillFormat {
    /// The format a file name's extension names (`.png`, `.jpg`, `.jpeg`),
    /// if it is one.
    pub fn from_path(path: &std::path::Path) -> Option<StillFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(StillFormat::Png),
            "jpg" | "jpeg" => Some(StillFormat::Jpeg),
            _ => None,
        }
    }
}

/// Why an image could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The PNG encoder refused the image.
    #[error("cannot encode the image as PNG: {0}")]
    Encode(#[from] png::EncodingError),
    /// The JPEG encoder refused the image.
    #[error("cannot encode the image as JPEG: {0}")]
    EncodeJpeg(#[from] jpeg_encoder::EncodingError),
    /// The NPY writer refused the depths.
    #[error("cannot encode the depths as NPY: {0}")]
    EncodeNpy(#[from] std::io::Error),
    /// JPEG's sides are at most 65535 pixels.
    #[error("{width}×{height} is larger than a JPEG holds (65535 a side)")]
    TooLargeForJpeg {
        /// The width in pixels.
        width: u32,
        /// The height in pixels.
        height: u32,
    },
    /// The file could not be written.
    #[error("cannot write `{}`: {source}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file could not be opened.
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file is not a PNG the decoder reads.
    #[error("`{}` is not a readable PNG: {why}", path.display())]
    Decode {
        /// The file.
        path: std::path::PathBuf,
        /// What the decoder said.
        why: String,
    },
    /// The PNG has another colour type or depth.
    #[error("`{}` is not an 8-bit RGBA PNG", path.display())]
    NotRgba8 {
        /// The file.
        path: std::path::PathBuf,
    },
}

pub use crate::color::to_byte;

/// Progress of a long render: each step counted, and the count (done,
/// total) handed to a callback, which may draw a bar (the binary's does).
/// Safe to share between threads.
pub struct Progress {
    total: u64,
    done: AtomicU64,
    report: Option<Box<dyn Fn(u64, u64) + Send + Sync>>,
}

impl Progress {
    /// `total` steps to do, each reported to `report` as (done, total).
    pub fn new(total: u64, report: impl Fn(u64, u64) + Send + Sync + 'static) -> Progress {
        Progress {
            total,
            done: AtomicU64::new(0),
            report: Some(Box::new(report)),
        }
    }

    /// A progress that reports to no one (tests, benchmarks, the viewer).
    pub fn hidden() -> Progress {
        Progress {
            total: 0,
            done: AtomicU64::new(0),
            report: None,
        }
    }

    /// `n` more steps are done.
    pub fn advance(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        if let Some(report) = &self.report {
            report(done, self.total);
        }
    }
}
