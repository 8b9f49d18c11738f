//! An 8-bit RGB image in memory and its PNG files.

use crate::VizError;
use std::io::{BufReader, Cursor};
use std::path::Path;

/// An RGB image, 8 bits per channel, rows top to bottom, pixels left to
/// right: pixel `(x, y)` is `data[3 * (y * width + x) ..][..3]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl RgbImage {
    /// A `width` x `height` image filled with `color`.
    pub fn filled(width: u32, height: u32, color: [u8; 3]) -> RgbImage {
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(3 * n);
        for _ in 0..n {
            data.extend_from_slice(&color);
        }
        RgbImage {
            width,
            height,
            data,
        }
    }

    /// An image from its row-major bytes (`3 * width * height` of them).
    pub fn from_raw(width: u32, height: u32, data: Vec<u8>) -> Result<RgbImage, VizError> {
        let expected = 3 * width as usize * height as usize;
        if data.len() != expected {
            return Err(VizError::InvalidArgument(format!(
                "RgbImage::from_raw: {} bytes for a {width} x {height} RGB image, which needs {expected}",
                data.len()
            )));
        }
        Ok(RgbImage {
            width,
            height,
            data,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The row-major RGB bytes.
    pub fn as_raw(&self) -> &[u8] {
        &self.data
    }

    /// Pixel `(x, y)`, `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let k = 3 * (y as usize * self.width as usize + x as usize);
        Some([self.data[k], self.data[k + 1], self.data[k + 2]])
    }

    /// Set pixel `(x, y)`; ignored outside the image.
    pub fn put(&mut self, x: u32, y: u32, color: [u8; 3]) {
        if x < self.width && y < self.height {
            let k = 3 * (y as usize * self.width as usize + x as usize);
            self.data[k..k + 3].copy_from_slice(&color);
        }
    }
}

/// The image as PNG bytes (8-bit RGB, no alpha).
pub fn encode_png(image: &RgbImage) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    encode_to(&mut bytes, image)?;
    Ok(bytes)
}

fn encode_to(out: &mut dyn std::io::Write, image: &RgbImage) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(out, image.width, image.height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&image.data)?;
    writer.finish()
}

/// Write `image` to `path` as PNG, atomically (a temporary file renamed
/// over `path`: a reader never sees a half-written picture, and a failure
/// leaves an existing file as it was).
pub fn write_png(path: &Path, image: &RgbImage) -> Result<(), VizError> {
    if image.width == 0 || image.height == 0 {
        return Err(VizError::Png {
            path: path.to_path_buf(),
            message: format!(
                "cannot write an empty {} x {} image",
                image.width, image.height
            ),
        });
    }
    fm_mesh::io::write_atomic(path, |out| {
        encode_to(out, image).map_err(std::io::Error::other)
    })?;
    Ok(())
}

/// Read a PNG file as 8-bit RGB: 16-bit channels are reduced to 8, palettes
/// expanded, grey replicated, alpha dropped.
pub fn read_png(path: &Path) -> Result<RgbImage, VizError> {
    let bytes = std::fs::read(path).map_err(|e| VizError::Png {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    decode_png(&bytes).map_err(|message| VizError::Png {
        path: path.to_path_buf(),
        message,
    })
}

fn decode_png(bytes: &[u8]) -> Result<RgbImage, String> {
    let mut decoder = png::Decoder::new(BufReader::new(Cursor::new(bytes)));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| "the image is too large to decode".to_string())?;
    let mut buffer = vec![0u8; size];
    let info = reader.next_frame(&mut buffer).map_err(|e| e.to_string())?;
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err("unexpanded palette image".into()),
    };
    let (width, height) = (info.width, info.height);
    let mut data = Vec::with_capacity(3 * width as usize * height as usize);
    for row in buffer.chunks(info.line_size).take(height as usize) {
        for pixel in row.chunks(channels).take(width as usize) {
            if channels < 3 {
                data.extend_from_slice(&[pixel[0]; 3]);
            } else {
                data.extend_from_slice(&pixel[..3]);
            }
        }
    }
    RgbImage::from_raw(width, height, data).map_err(|e| e.to_string())
}
