//! An image against a reference (a converged pure-MC EXR): error measures on the lit
//! pixels and a side-by-side PNG.
//!
//! **Lit pixels:** those whose reference luminance exceeds [`LIT_FRACTION`] (1 %) of the
//! reference's 99th-percentile luminance, so the black background and deep shadow do not
//! dilute the errors.
//!
//! **Measures** over the lit pixels and the three channels: RMSE = sqrt(mean (x − r)²);
//! relative RMSE = RMSE / mean(r) (the normalised RMSE, robust where r is small); mean
//! relative error = mean |x − r| / r of the luminance; the bias of the means,
//! mean(x)/mean(r) − 1.
//!
//! **The PNG:** three panels left to right, the image, the reference (both tone-mapped
//! with the reference's automatic exposure), and the signed difference x − r in red
//! (brighter) and blue (darker) on black, saturating where |x − r| reaches a quarter of
//! the reference's display white (1 / exposure).

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::path::Path;

use serde::Serialize;

use super::image::{auto_exposure, luminance, srgb8, tone_map, write_png_bytes, RgbImage};
use super::OutputError;

/// The fraction of the reference's 99th-percentile luminance above which a pixel is lit.
pub const LIT_FRACTION: f64 = 0.01;

/// Error measures of an image against a reference (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Lit pixels compared.
    pub lit_pixels: usize,
    /// The luminance threshold that defines them.
    pub threshold: f64,
    /// RMSE over the lit pixels and channels.
    pub rmse: f64,
    /// RMSE / mean reference value over the lit pixels.
    pub relative_rmse: f64,
    /// Mean |x − r| / r of the luminance over the lit pixels.
    pub mean_relative_error: f64,
    /// mean(x) / mean(r) − 1 over the lit pixels.
    pub bias: f64,
}

/// Compares `image` with `reference`.
///
/// # Errors
/// A one-line message if the resolutions differ.
pub fn compare(image: &RgbImage, reference: &RgbImage) -> Result<Comparison, OutputError> {
    if (image.width, image.height) != (reference.width, reference.height) {
        return Err(OutputError::Invalid(format!(
            "the reference is {}x{} but the image is {}x{}: expected the same resolution",
            reference.width, reference.height, image.width, image.height
        )));
    }
    let threshold = LIT_FRACTION / f64::from(auto_exposure(reference));
    let (mut n, mut se, mut sum_r, mut sum_x, mut rel) = (0usize, 0.0, 0.0, 0.0, 0.0);
    for (x, r) in image.pixels.iter().zip(&reference.pixels) {
        let lr = luminance(*r);
        if !(lr > threshold) {
            continue;
        }
        n += 1;
        for c in 0..3 {
            let d = f64::from(x[c]) - f64::from(r[c]);
            se += d * d;
            sum_r += f64::from(r[c]);
            sum_x += f64::from(x[c]);
        }
        rel += (luminance(*x) - lr).abs() / lr;
    }
    if n == 0 {
        return Ok(Comparison {
            lit_pixels: 0,
            threshold,
            rmse: 0.0,
            relative_rmse: 0.0,
            mean_relative_error: 0.0,
            bias: 0.0,
        });
    }
    let values = 3.0 * n as f64;
    let rmse = (se / values).sqrt();
    let mean_r = sum_r / values;
    Ok(Comparison {
        lit_pixels: n,
        threshold,
        rmse,
        relative_rmse: if mean_r > 0.0 { rmse / mean_r } else { 0.0 },
        mean_relative_error: rel / n as f64,
        bias: if sum_r > 0.0 {
            sum_x / sum_r - 1.0
        } else {
            0.0
        },
    })
}

/// Writes the side-by-side PNG (module docs).
///
/// # Errors
/// A one-line message (different resolutions, an unwritable file).
pub fn write_comparison_png(
    path: &Path,
    image: &RgbImage,
    reference: &RgbImage,
) -> Result<(), OutputError> {
    if (image.width, image.height) != (reference.width, reference.height) {
        return Err(OutputError::Invalid(format!(
            "the reference is {}x{} but the image is {}x{}: expected the same resolution",
            reference.width, reference.height, image.width, image.height
        )));
    }
    let exposure = auto_exposure(reference);
    let (w, h) = (image.width as usize, image.height as usize);
    let a = tone_map(image, exposure);
    let b = tone_map(reference, exposure);
    let gain = 4.0 * exposure;
    let mut out = Vec::with_capacity(9 * w * h);
    for row in 0..h {
        out.extend_from_slice(&a[3 * row * w..3 * (row + 1) * w]);
        out.extend_from_slice(&b[3 * row * w..3 * (row + 1) * w]);
        for col in 0..w {
            let i = row * w + col;
            let d = (luminance(image.pixels[i]) - luminance(reference.pixels[i])) as f32 * gain;
            let (r, bl) = if d > 0.0 { (d, 0.0) } else { (0.0, -d) };
            out.extend_from_slice(&[srgb8(r), 0, srgb8(bl)]);
        }
    }
    write_png_bytes(path, 3 * image.width, image.height, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_have_no_error_and_a_scaled_one_has_its_bias() {
        let pixels: Vec<[f32; 3]> = (0..64).map(|i| [1.0 + i as f32; 3]).collect();
        let r = RgbImage::new(8, 8, pixels.clone());
        let c = compare(&r, &r).unwrap();
        assert_eq!((c.rmse, c.bias), (0.0, 0.0));
        assert_eq!(c.lit_pixels, 64);
        let x = RgbImage::new(8, 8, pixels.iter().map(|p| p.map(|v| 1.1 * v)).collect());
        let c = compare(&x, &r).unwrap();
        assert!((c.bias - 0.1).abs() < 1e-6 && (c.mean_relative_error - 0.1).abs() < 1e-6);
        assert!(compare(&RgbImage::new(1, 1, vec![[0.0; 3]]), &r).is_err());
    }
}
