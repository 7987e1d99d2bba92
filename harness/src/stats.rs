//! Sample means and their standard errors from running sums.

/// The mean of `n` samples and its standard error, from the sum of the samples and the
/// sum of their squares.
///
/// `mean = S/n`; the unbiased sample variance is `s² = (S₂ − S·mean)/(n − 1)` (clamped at
/// 0 against rounding), and the standard error of the mean is `sqrt(s²/n)`. For `n < 2`
/// the standard error is reported as 0 (it is undefined), and for `n = 0` the mean is 0.
#[must_use]
pub fn mean_and_stderr(sum: f64, sum_sq: f64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 0.0);
    }
    let count = n as f64;
    let mean = sum / count;
    if n < 2 {
        return (mean, 0.0);
    }
    let variance = ((sum_sq - sum * mean) / (count - 1.0)).max(0.0);
    (mean, (variance / count).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stderr_of_a_known_sample() {
        // Samples 1, 2, 3, 4: mean 2.5, s² = 5/3, stderr = sqrt(5/12).
        let (mean, se) = mean_and_stderr(10.0, 30.0, 4);
        assert_eq!(mean, 2.5);
        assert!((se - (5.0_f64 / 12.0).sqrt()).abs() < 1e-15);
        assert_eq!(mean_and_stderr(3.0, 9.0, 1), (3.0, 0.0));
        assert_eq!(mean_and_stderr(0.0, 0.0, 0), (0.0, 0.0));
    }
}
