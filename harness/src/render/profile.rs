//! Profiles of an image averaged along its vertical axis (the direction along a shadow
//! edge or a wedge's edge), with standard errors, for E3 and E4.
//!
//! Column j's value is the mean of every sample of every pixel in that column (red
//! channel: the experiments use grey media). Along the averaging direction the scene is
//! invariant, so the samples of a column are identically distributed and the standard
//! error is the pooled one, `sqrt(var / N)` with the sample variance from the film's sums
//! of squares.

use serde::Serialize;

use super::film::{from_fixed, Film};

/// A profile across the image.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Profile {
    /// The position of each column's centre (scene units across the image).
    pub x: Vec<f64>,
    /// Mean radiance per column.
    pub value: Vec<f64>,
    /// Its standard error.
    pub stderr: Vec<f64>,
    /// The directional part per column (MC: all; hybrid: S_dd; Jensen: S⁽¹⁾).
    pub directional: Vec<f64>,
    /// The diffuse part per column (hybrid: L_ud; Jensen: S_d).
    pub diffuse: Vec<f64>,
    /// Mean scattering events per eye path per column.
    pub events: Vec<f64>,
    /// Fraction of eye paths that switched per column (k_ud).
    pub k_ud: Vec<f64>,
}

/// The column profile of `film`; `x_of_column(j)` gives column j's position.
#[must_use]
pub fn column_profile(film: &Film, x_of_column: impl Fn(usize) -> f64) -> Profile {
    let (w, h) = (film.width as usize, film.height as usize);
    let mut p = Profile {
        x: Vec::with_capacity(w),
        value: Vec::with_capacity(w),
        stderr: Vec::with_capacity(w),
        directional: Vec::with_capacity(w),
        diffuse: Vec::with_capacity(w),
        events: Vec::with_capacity(w),
        k_ud: Vec::with_capacity(w),
    };
    for j in 0..w {
        let (mut sum, mut sq, mut dir, mut dif) = (0i128, 0i128, 0i128, 0i128);
        let (mut n, mut paths, mut events, mut switched) = (0u64, 0u64, 0u64, 0u64);
        for i in 0..h {
            let px = &film.pixels[i * w + j];
            sum = sum.saturating_add(px.value[0]);
            sq = sq.saturating_add(px.value_sq[0]);
            dir = dir.saturating_add(px.directional[0]);
            dif = dif.saturating_add(px.diffuse[0]);
            n += px.samples;
            paths += px.paths;
            events += px.events;
            switched += px.switched;
        }
        let nf = n.max(1) as f64;
        let mean = from_fixed(sum) / nf;
        let var = if n > 1 {
            ((from_fixed(sq) / nf - mean * mean).max(0.0)) * nf / (nf - 1.0)
        } else {
            0.0
        };
        p.x.push(x_of_column(j));
        p.value.push(mean);
        p.stderr.push((var / nf).sqrt());
        p.directional.push(from_fixed(dir) / nf);
        p.diffuse.push(from_fixed(dif) / nf);
        let pf = paths.max(1) as f64;
        p.events.push(events as f64 / pf);
        p.k_ud.push(switched as f64 / pf);
    }
    p
}

/// A value with its standard error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard error.
    pub stderr: f64,
}

/// The jump of `values` (standard errors `stderr`) at `edge`: a least-squares line is
/// fitted to the `k` points on each side of the edge and both are extrapolated to it;
/// the jump is right minus left, its error propagated from the points' errors.
///
/// A continuous profile has a jump of 0 within its error (a kink included); a
/// discontinuity shows as a jump many errors away from 0.
#[must_use]
pub fn jump_at(x: &[f64], values: &[f64], stderr: &[f64], edge: f64, k: usize) -> Estimate {
    let left: Vec<usize> = (0..x.len())
        .filter(|&i| x[i] < edge)
        .rev()
        .take(k)
        .collect();
    let right: Vec<usize> = (0..x.len()).filter(|&i| x[i] >= edge).take(k).collect();
    let extrapolate = |idx: &[usize]| -> (f64, f64) {
        // Value at `edge` of the least-squares line: Σ c_i y_i with
        // c_i = 1/n + (x_i − x̄)(edge − x̄) / Σ (x_j − x̄)².
        let n = idx.len() as f64;
        if idx.is_empty() {
            return (0.0, 0.0);
        }
        let mean_x = idx.iter().map(|&i| x[i]).sum::<f64>() / n;
        let sxx: f64 = idx.iter().map(|&i| (x[i] - mean_x).powi(2)).sum();
        let (mut v, mut var) = (0.0, 0.0);
        for &i in idx {
            let c = 1.0 / n
                + if sxx > 0.0 {
                    (x[i] - mean_x) * (edge - mean_x) / sxx
                } else {
                    0.0
                };
            v += c * values[i];
            var += c * c * stderr[i] * stderr[i];
        }
        (v, var)
    };
    let (l, lv) = extrapolate(&left);
    let (r, rv) = extrapolate(&right);
    Estimate {
        value: r - l,
        stderr: (lv + rv).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_has_a_jump_and_a_kink_has_none() {
        let x: Vec<f64> = (0..40).map(|i| f64::from(i) - 19.5).collect();
        let se = vec![0.01; 40];
        let step: Vec<f64> = x
            .iter()
            .map(|&v| if v < 0.0 { 1.0 } else { 2.0 + 0.1 * v })
            .collect();
        let kink: Vec<f64> = x.iter().map(|&v| 1.0 + v.abs()).collect();
        let j = jump_at(&x, &step, &se, 0.0, 8);
        assert!((j.value - 1.0).abs() < 1e-9, "{j:?}");
        assert!(jump_at(&x, &kink, &se, 0.0, 8).value.abs() < 1e-9);
    }
}
