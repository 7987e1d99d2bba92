//! Images for people: linear RGB tone-mapped to 8-bit sRGB PNG, and false-colour PNGs of
//! per-pixel diagnostics (k_ud, mean events).
//!
//! **Tone mapping:** a plain exposure and clamp, `v' = clamp(exposure · v, 0, 1)`, then the
//! sRGB transfer function (IEC 61966-2-1: 12.92 v below 0.0031308, else
//! 1.055 v^(1/2.4) − 0.055), rounded to 8 bits. The automatic exposure
//! ([`auto_exposure`]) maps the 99th percentile of the luminance of the non-black pixels
//! to 1, so a few hot pixels clip and the rest keeps its contrast; comparisons use one
//! exposure for every panel.

use std::path::Path;

use super::OutputError;

/// A linear RGB image, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height` pixels.
    pub pixels: Vec<[f32; 3]>,
}

impl RgbImage {
    /// The image of `pixels` (`width · height` of them).
    #[must_use]
    pub fn new(width: u32, height: u32, pixels: Vec<[f32; 3]>) -> Self {
        debug_assert_eq!(pixels.len(), width as usize * height as usize);
        Self {
            width,
            height,
            pixels,
        }
    }
}

/// Rec. 709 luminance of a linear RGB pixel.
#[must_use]
pub fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
}

/// The exposure that maps the 99th percentile of the luminance of the pixels with
/// luminance > 0 to 1 (1 for a black image).
#[must_use]
pub fn auto_exposure(image: &RgbImage) -> f32 {
    let mut lum: Vec<f64> = image
        .pixels
        .iter()
        .map(|&p| luminance(p))
        .filter(|&l| l > 0.0 && l.is_finite())
        .collect();
    if lum.is_empty() {
        return 1.0;
    }
    lum.sort_by(f64::total_cmp);
    let k = (((lum.len() - 1) as f64 * 0.99) as usize).min(lum.len() - 1);
    (1.0 / lum[k]) as f32
}

/// The sRGB encoding of a linear value in [0, 1] (clamped; NaN → 0), as 8 bits.
#[must_use]
pub fn srgb8(v: f32) -> u8 {
    let v = if v > 0.0 { v.min(1.0) } else { 0.0 };
    let e = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0 + 0.5) as u8
}

/// 8-bit sRGB bytes (RGB interleaved) of `image` at `exposure`.
#[must_use]
pub fn tone_map(image: &RgbImage, exposure: f32) -> Vec<u8> {
    image
        .pixels
        .iter()
        .flat_map(|p| p.map(|v| srgb8(v * exposure)))
        .collect()
}

/// Writes 8-bit RGB bytes as a PNG, creating the directory (atomically:
/// [`super::write_atomic`]).
///
/// # Errors
/// A one-line message naming the file.
pub fn write_png_bytes(
    path: &Path,
    width: u32,
    height: u32,
    bytes: Vec<u8>,
) -> Result<(), OutputError> {
    let buffer = ::image::RgbImage::from_raw(width, height, bytes).ok_or_else(|| {
        OutputError::Invalid(format!(
            "cannot write {}: wrong buffer size",
            path.display()
        ))
    })?;
    let mut png = std::io::Cursor::new(Vec::new());
    buffer
        .write_to(&mut png, ::image::ImageFormat::Png)
        .map_err(|e| OutputError::Write(format!("cannot write {}: {e}", path.display())))?;
    super::write_atomic(path, png.get_ref())
}

/// Writes `image` tone-mapped (module docs) as an sRGB PNG.
///
/// # Errors
/// A one-line message naming the file.
pub fn write_png(path: &Path, image: &RgbImage, exposure: f32) -> Result<(), OutputError> {
    write_png_bytes(path, image.width, image.height, tone_map(image, exposure))
}

/// A perceptually ordered false-colour map (a five-stop piecewise-linear approximation of
/// matplotlib's viridis) of t ∈ [0, 1] (clamped; NaN → 0).
#[must_use]
pub fn false_colour(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t > 0.0 { t.min(1.0) } else { 0.0 };
    let x = t * 4.0;
    let i = (x as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [0, 1, 2].map(|c| (a[c] + (b[c] - a[c]) * f + 0.5) as u8)
}

/// Writes per-pixel `values` as a false-colour PNG with `max` mapped to the top of the
/// scale (0 to the bottom).
///
/// # Errors
/// A one-line message naming the file.
pub fn write_scalar_png(
    path: &Path,
    width: u32,
    height: u32,
    values: &[f64],
    max: f64,
) -> Result<(), OutputError> {
    let scale = if max > 0.0 { 1.0 / max } else { 0.0 };
    let bytes = values
        .iter()
        .flat_map(|&v| false_colour(v * scale))
        .collect();
    write_png_bytes(path, width, height, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_encoding_has_its_fixed_points() {
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(2.0), 255);
        assert_eq!(srgb8(f32::NAN), 0);
        assert_eq!(srgb8(0.214), 127); // mid grey: sRGB 0.4999
    }

    #[test]
    fn auto_exposure_maps_the_99th_percentile_to_one() {
        let mut pixels = vec![[0.5f32; 3]; 100];
        pixels[0] = [100.0; 3];
        let e = auto_exposure(&RgbImage::new(10, 10, pixels));
        assert!((e - 2.0).abs() < 1e-5, "{e}");
    }
}
