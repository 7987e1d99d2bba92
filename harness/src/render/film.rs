//! The film: per-pixel sums in exact fixed point, sample passes, and the rule that makes
//! an image bit-identical for any thread count, tile order or split into shards.
//!
//! ## Streams and passes (method §8)
//! Sample k of pixel p (p = row · width + column) draws from the kernel stream
//! `stream(seed, k · (width · height) + p)` ([`stream_index`]). Samples are grouped into
//! **passes** of [`PASS_SPP`] samples per pixel: pass q holds samples
//! [q·PASS_SPP, min((q+1)·PASS_SPP, spp)). A pass is the unit of work for stopping early
//! (Ctrl-C, a time budget) and for sharding.
//!
//! ## Exact sums
//! Every sample's values are converted to fixed point (an `i128` in units of 2⁻⁶⁴,
//! [`to_fixed`]: round toward zero, saturating; non-finite values count as 0 and are
//! counted in [`PixelSums::nonfinite`]) before they are added. Integer addition is
//! associative, so the film's sums — and the image — are the same bits however the
//! samples are grouped: in any thread count, in any pass order, and when passes rendered
//! on different machines are [`Film::fold`]ed in any order. The range is ±9.2e18 per sum
//! with a resolution of 5.4e-20, far beyond any radiance the renderer produces.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

/// Samples per pixel in one pass. A constant (changing it changes which samples a
/// partial render holds, not the bits of a complete one).
pub const PASS_SPP: u32 = 8;

/// 2⁶⁴, the fixed-point scale.
const FIXED_SCALE: f64 = 18_446_744_073_709_551_616.0;

/// The most samples per pixel a render takes: 2²⁴ (2²¹ passes). A film records which
/// passes it holds, one entry each, so the bound keeps that record small (a few MB)
/// whatever a scene or a partial file asks for.
pub const MAX_SPP: u32 = 1 << 24;

/// Checks a render's samples per pixel: 1 to [`MAX_SPP`].
///
/// # Errors
/// `invalid spp = N: expected an integer from 1 to 16777216`.
pub fn check_spp(spp: u32) -> Result<(), String> {
    if (1..=MAX_SPP).contains(&spp) {
        Ok(())
    } else {
        Err(format!(
            "invalid spp = {spp}: expected an integer from 1 to {MAX_SPP}"
        ))
    }
}

/// The number of passes for `spp` samples per pixel: ⌈spp / [`PASS_SPP`]⌉.
#[must_use]
pub fn pass_count(spp: u32) -> u32 {
    spp.div_ceil(PASS_SPP)
}

/// The sample indices of pass `pass` out of `spp`.
#[must_use]
pub fn pass_samples(spp: u32, pass: u32) -> std::ops::Range<u32> {
    let start = pass.saturating_mul(PASS_SPP).min(spp);
    start..start.saturating_add(PASS_SPP).min(spp)
}

/// The RNG stream index of sample `sample` of pixel `pixel` in an image of `pixels`
/// pixels: `sample · pixels + pixel`.
#[must_use]
pub fn stream_index(sample: u32, pixels: u64, pixel: u64) -> u64 {
    u64::from(sample) * pixels + pixel
}

/// `v` in fixed point (units of 2⁻⁶⁴, toward zero, saturating); NaN and ±∞ give 0.
#[must_use]
pub fn to_fixed(v: f64) -> i128 {
    /// 2⁶³: below it in magnitude the conversion fits an i64.
    const I64_RANGE: f64 = 9_223_372_036_854_775_808.0;
    if !v.is_finite() {
        return 0;
    }
    let x = v * FIXED_SCALE;
    if x.abs() < I64_RANGE {
        // The same truncation toward zero as the i128 conversion, in one instruction on
        // x86_64 and aarch64 (the i128 one is a library call; a film adds 15 a sample).
        (x as i64).into()
    } else {
        x as i128
    }
}

/// A fixed-point sum back to f64.
#[must_use]
pub fn from_fixed(x: i128) -> f64 {
    x as f64 / FIXED_SCALE
}

/// What one camera sample produced, per RGB channel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SampleValue {
    /// First-surface gloss.
    pub gloss: [f64; 3],
    /// Pure MC: all subsurface light; hybrid: S_dd (next-event estimation before the
    /// switch); Jensen: the single-scattering term S⁽¹⁾.
    pub directional: [f64; 3],
    /// Hybrid: L_ud (the corrected dipole after the switch); Jensen: the diffusion term
    /// S_d; pure MC: 0.
    pub diffuse: [f64; 3],
    /// Scattering events of the eye paths (summed over the channels traced).
    pub events: u32,
    /// Eye paths traced (0 if the camera ray missed; 1 or 3 per sample).
    pub paths: u32,
    /// Eye paths that switched to an isotropic source (hybrid).
    pub switched: u32,
    /// Eye paths that hit the event bound.
    pub truncated: u32,
}

impl SampleValue {
    /// gloss + directional + diffuse in `channel`.
    #[must_use]
    pub fn total(&self, channel: usize) -> f64 {
        self.gloss[channel] + self.directional[channel] + self.diffuse[channel]
    }
}

/// One pixel's exact sums (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PixelSums {
    /// Σ total radiance per channel.
    pub value: [i128; 3],
    /// Σ total² per channel (for standard errors).
    pub value_sq: [i128; 3],
    /// Σ gloss per channel.
    pub gloss: [i128; 3],
    /// Σ directional per channel.
    pub directional: [i128; 3],
    /// Σ diffuse per channel.
    pub diffuse: [i128; 3],
    /// Camera samples.
    pub samples: u64,
    /// Eye paths traced.
    pub paths: u64,
    /// Scattering events.
    pub events: u64,
    /// Paths that switched.
    pub switched: u64,
    /// Paths truncated at the event bound.
    pub truncated: u64,
    /// Sample values that were not finite (counted as 0; never seen in practice).
    pub nonfinite: u64,
}

impl PixelSums {
    /// Adds one sample.
    pub fn add(&mut self, s: &SampleValue) {
        for c in 0..3 {
            let total = s.total(c);
            if !total.is_finite() {
                self.nonfinite += 1;
            }
            self.value[c] = self.value[c].saturating_add(to_fixed(total));
            self.value_sq[c] = self.value_sq[c].saturating_add(to_fixed(total * total));
            self.gloss[c] = self.gloss[c].saturating_add(to_fixed(s.gloss[c]));
            self.directional[c] = self.directional[c].saturating_add(to_fixed(s.directional[c]));
            self.diffuse[c] = self.diffuse[c].saturating_add(to_fixed(s.diffuse[c]));
        }
        self.samples += 1;
        self.paths += u64::from(s.paths);
        self.events += u64::from(s.events);
        self.switched += u64::from(s.switched);
        self.truncated += u64::from(s.truncated);
    }

    /// Adds another pixel's sums.
    pub fn merge(&mut self, o: &Self) {
        for c in 0..3 {
            self.value[c] = self.value[c].saturating_add(o.value[c]);
            self.value_sq[c] = self.value_sq[c].saturating_add(o.value_sq[c]);
            self.gloss[c] = self.gloss[c].saturating_add(o.gloss[c]);
            self.directional[c] = self.directional[c].saturating_add(o.directional[c]);
            self.diffuse[c] = self.diffuse[c].saturating_add(o.diffuse[c]);
        }
        self.samples += o.samples;
        self.paths += o.paths;
        self.events += o.events;
        self.switched += o.switched;
        self.truncated += o.truncated;
        self.nonfinite += o.nonfinite;
    }

    /// The mean of a channel sum over the samples (0 with no samples).
    #[must_use]
    pub fn mean(&self, sum: i128) -> f64 {
        if self.samples == 0 {
            0.0
        } else {
            from_fixed(sum) / self.samples as f64
        }
    }

    /// The mean total radiance per channel.
    #[must_use]
    pub fn radiance(&self) -> [f32; 3] {
        [0, 1, 2].map(|c| self.mean(self.value[c]) as f32)
    }

    /// k_ud: the fraction of eye paths that switched (0 with no paths).
    #[must_use]
    pub fn k_ud(&self) -> f64 {
        if self.paths == 0 {
            0.0
        } else {
            self.switched as f64 / self.paths as f64
        }
    }

    /// Mean scattering events per eye path (0 with no paths).
    #[must_use]
    pub fn mean_events(&self) -> f64 {
        if self.paths == 0 {
            0.0
        } else {
            self.events as f64 / self.paths as f64
        }
    }
}

/// Why two films cannot be folded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FoldError {
    /// Different resolutions.
    Resolution,
    /// Different total sample counts (spp) or seeds: not parts of the same render.
    Render,
    /// A pass is in both.
    Overlap(u32),
}

impl std::fmt::Display for FoldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Resolution => f.write_str("the films have different resolutions"),
            Self::Render => {
                f.write_str("the films are parts of different renders (spp or seed differ)")
            }
            Self::Overlap(p) => write!(f, "pass {p} is in both films"),
        }
    }
}

impl std::error::Error for FoldError {}

/// A film: the exact sums of every pixel over the passes it holds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The render's requested samples per pixel (all passes).
    pub spp: u32,
    /// The render's seed.
    pub seed: u64,
    /// The passes whose samples are in the sums.
    pub passes: BTreeSet<u32>,
    /// Row-major pixel sums, row 0 at the top.
    pub pixels: Vec<PixelSums>,
}

impl Film {
    /// An empty film (no passes).
    #[must_use]
    pub fn new(width: u32, height: u32, spp: u32, seed: u64) -> Self {
        Self {
            width,
            height,
            spp,
            seed,
            passes: BTreeSet::new(),
            pixels: vec![PixelSums::default(); width as usize * height as usize],
        }
    }

    /// Samples per pixel actually held: the sizes of the passes summed.
    #[must_use]
    pub fn samples_per_pixel(&self) -> u32 {
        self.passes
            .iter()
            .map(|&p| pass_samples(self.spp, p).len() as u32)
            .sum()
    }

    /// Whether every pass of the render is in.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.passes.len() as u32 == pass_count(self.spp)
    }

    /// Whether passes `passes` of the render (`width` × `height`, `spp`, `seed`) can be
    /// added to this film: the same render, and none of the passes already in it.
    ///
    /// # Errors
    /// [`FoldError::Resolution`], [`FoldError::Render`] or [`FoldError::Overlap`] with the
    /// first pass both hold.
    pub fn accepts(
        &self,
        width: u32,
        height: u32,
        spp: u32,
        seed: u64,
        passes: &BTreeSet<u32>,
    ) -> Result<(), FoldError> {
        if (self.width, self.height) != (width, height) {
            return Err(FoldError::Resolution);
        }
        if (self.spp, self.seed) != (spp, seed) {
            return Err(FoldError::Render);
        }
        match self.passes.intersection(passes).next() {
            Some(&p) => Err(FoldError::Overlap(p)),
            None => Ok(()),
        }
    }

    /// Adds another film of the same render (other passes) into this one. Exact, so the
    /// order of folds does not matter (module docs).
    ///
    /// # Errors
    /// [`FoldError`] if the films do not fit together; `self` is then unchanged.
    pub fn fold(&mut self, other: &Film) -> Result<(), FoldError> {
        self.accepts(
            other.width,
            other.height,
            other.spp,
            other.seed,
            &other.passes,
        )?;
        for (a, b) in self.pixels.iter_mut().zip(&other.pixels) {
            a.merge(b);
        }
        self.passes.extend(other.passes.iter().copied());
        Ok(())
    }

    /// The mean radiance image, row-major RGB.
    #[must_use]
    pub fn image(&self) -> Vec<[f32; 3]> {
        self.pixels.iter().map(PixelSums::radiance).collect()
    }

    /// A component image (gloss, directional or diffuse), row-major RGB.
    #[must_use]
    pub fn component(&self, which: Component) -> Vec<[f32; 3]> {
        self.pixels
            .iter()
            .map(|p| {
                let sums = match which {
                    Component::Gloss => &p.gloss,
                    Component::Directional => &p.directional,
                    Component::Diffuse => &p.diffuse,
                };
                [0, 1, 2].map(|c| p.mean(sums[c]) as f32)
            })
            .collect()
    }

    /// Totals over the whole film: (paths, events, switched, truncated, nonfinite).
    #[must_use]
    pub fn totals(&self) -> PixelSums {
        let mut t = PixelSums::default();
        for p in &self.pixels {
            t.merge(p);
        }
        t
    }
}

/// A part of the radiance the film keeps apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// First-surface gloss.
    Gloss,
    /// MC: all; hybrid: S_dd; Jensen: S⁽¹⁾.
    Directional,
    /// Hybrid: L_ud; Jensen: S_d.
    Diffuse,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_point_conversion_is_the_i128_truncation() {
        // The i64 path and the i128 conversion agree on every value near the switch
        // between them (2⁶³ / 2⁶⁴ = 0.5), at the ends of f64 and on a spread of
        // magnitudes and signs; and the fixed point saturates at i128's range.
        let reference = |v: f64| {
            if v.is_finite() {
                (v * FIXED_SCALE) as i128
            } else {
                0
            }
        };
        let mut values = vec![
            0.0,
            -0.0,
            1e-300,
            f64::MIN_POSITIVE,
            1.0,
            1e30,
            1e300,
            f64::MAX,
        ];
        let (mut up, mut down) = (0.5_f64, 0.5_f64);
        for _ in 0..64 {
            values.extend([up, down]);
            up = f64::from_bits(up.to_bits() + 1);
            down = f64::from_bits(down.to_bits() - 1);
        }
        let mut x = 1e-25_f64;
        while x < 1e40 {
            values.push(x);
            x *= 1.37;
        }
        for v in values {
            for v in [v, -v] {
                assert_eq!(to_fixed(v), reference(v), "{v:e}");
            }
        }
        assert_eq!(to_fixed(f64::NAN), 0);
        assert_eq!(to_fixed(f64::INFINITY), 0);
        assert_eq!(to_fixed(1e300), i128::MAX);
        assert_eq!(to_fixed(-1e300), i128::MIN);
        assert_eq!(to_fixed(0.5), 1_i128 << 63);
    }

    #[test]
    fn passes_cover_the_samples() {
        assert_eq!(pass_count(1), 1);
        assert_eq!(pass_count(8), 1);
        assert_eq!(pass_count(9), 2);
        assert_eq!(pass_samples(9, 1), 8..9);
        assert!(pass_samples(9, 2).is_empty());
    }

    #[test]
    fn fixed_point_is_exact_for_sums_in_any_order() {
        let values = [0.1, 1e-7, 3.5, 2.0 / 3.0, 1e6, 7e-12];
        let fwd: i128 = values.iter().map(|&v| to_fixed(v)).sum();
        let rev: i128 = values.iter().rev().map(|&v| to_fixed(v)).sum();
        assert_eq!(fwd, rev);
        assert!((from_fixed(fwd) - values.iter().sum::<f64>()).abs() < 1e-9);
        assert_eq!(to_fixed(f64::NAN), 0);
        assert_eq!(to_fixed(1e300), i128::MAX);
    }

    #[test]
    fn fold_rejects_overlaps() {
        let mut a = Film::new(2, 2, 16, 1);
        a.passes.insert(0);
        let mut b = Film::new(2, 2, 16, 1);
        b.passes.insert(0);
        assert_eq!(a.fold(&b), Err(FoldError::Overlap(0)));
        b.passes = [1].into();
        assert!(a.fold(&b).is_ok());
        assert!(a.is_complete());
        assert_eq!(a.samples_per_pixel(), 16);
    }
}
