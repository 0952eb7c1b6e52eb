//! Frames → an animation file: APNG (lossless, 8-bit RGBA) or GIF (256
//! colours a frame, for tools that show nothing else), looping forever.

use super::Image;
use std::path::Path;

/// An animation format, chosen by the output file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimationFormat {
    /// Animated PNG: lossless 8-bit RGBA.
    Apng,
    /// GIF: at most 256 colours a frame.
    Gif,
}

impl AnimationFormat {
    /// The format that the path's extension names (`png` or `apng`, `gif`,
    /// in any case); any other is an error.
    pub fn from_path(path: &Path) -> Result<AnimationFormat, AnimationError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png" | "apng") => Ok(AnimationFormat::Apng),
            Some("gif") => Ok(AnimationFormat::Gif),
            _ => Err(AnimationError::UnknownExtension(path.to_path_buf())),
        }
    }
}

/// Why frames could not be encoded.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    /// The path names no animation format.
    #[error("cannot tell the animation format of `{}`: name it *.gif, *.png or *.apng", .0.display())]
    UnknownExtension(std::path::PathBuf),
    /// No frames were given.
    #[error("an animation needs frames")]
    NoFrames,
    /// The frames differ in size.
    #[error("the frames of an animation must have one size")]
    MixedSizes,
    /// A GIF side is a 16-bit number.
    #[error("a GIF is at most 65535 pixels a side, not {0}")]
    TooLargeForGif(u32),
    /// The APNG encoder failed.
    #[error("cannot encode the APNG: {0}")]
    Png(#[from] png::EncodingError),
    /// The GIF encoder failed.
    #[error("cannot encode the GIF: {0}")]
    Gif(#[from] gif::EncodingError),
}

/// Encodes frames of one size, each shown for `delay_ms`.
pub fn encode(
    frames: &[Image],
    delay_ms: u16,
    format: AnimationFormat,
) -> Result<Vec<u8>, AnimationError> {
    let first = frames.first().ok_or(AnimationError::NoFrames)?;
    let (width, height) = (first.width, first.height);
    if frames
        .iter()
        .any(|f| (f.width, f.height) != (width, height))
    {
        return Err(AnimationError::MixedSizes);
    }
    let mut out = Vec::new();
    match format {
        AnimationFormat::Apng => {
            let mut encoder = png::Encoder::new(&mut out, width, height);
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            encoder
                .set_animated(frames.len() as u32, 0)
                .and_then(|_| encoder.set_frame_delay(delay_ms, 1000))?;
            let mut writer = encoder.write_header()?;
            for frame in frames {
                writer.write_image_data(&frame.rgba)?;
            }
            writer.finish()?;
        }
        AnimationFormat::Gif => {
            let side = |s: u32| u16::try_from(s).map_err(|_| AnimationError::TooLargeForGif(s));
            let (w, h) = (side(width)?, side(height)?);
            let mut encoder = gif::Encoder::new(&mut out, w, h, &[])?;
            encoder.set_repeat(gif::Repeat::Infinite)?;
            for frame in frames {
                let mut rgba = frame.rgba.clone();
                // Speed 10 of 1..30: NeuQuant's usual balance of palette
                // quality and time.
                let mut f = gif::Frame::from_rgba_speed(w, h, &mut rgba, 10);
                f.delay = delay_ms.div_ceil(10);
                encoder.write_frame(&f)?;
            }
        }
    }
    Ok(out)
}
