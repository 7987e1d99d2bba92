//! method §8: streams and unit floats.

#![allow(clippy::disallowed_methods)] // tests run on std; the libm rule binds the kernel

use sss_kernel::rng::{stream, unit_f32, unit_f32_from_bits, unit_f32_pair, unit_f64};
use sss_kernel::Rng;

#[test]
fn distinct_stream_indices_give_distinct_sequences() {
    let first = |seed, index| {
        let mut s = stream(seed, index);
        [s.next_u64(), s.next_u64(), s.next_u64()]
    };
    let mut seen = std::collections::HashSet::new();
    for seed in 0..4 {
        for index in 0..256 {
            assert!(seen.insert(first(seed, index)), "seed {seed} index {index}");
        }
    }
    assert_eq!(first(1, 2), first(1, 2));
}

/// Value stability: these bits are part of the contract (method §8). A change here is a
/// value-breaking change that must be announced in the changelog.
#[test]
fn value_stability_of_stream_zero() {
    let mut s = stream(0, 0);
    let words: Vec<u64> = (0..4).map(|_| s.next_u64()).collect();
    assert_eq!(
        words,
        [
            0x5317_5d61_490b_23df,
            0x61da_6f3d_c380_d507,
            0x5c0f_df91_ec9a_7bfc,
            0x02ee_bf8c_3bbe_5e1a
        ]
    );
    let mut s = stream(2005, 42);
    let floats: Vec<u32> = (0..4).map(|_| unit_f32(&mut s).to_bits()).collect();
    assert_eq!(floats, [0x3f6d_75fb, 0x3f04_ed35, 0x3d39_daa0, 0x3f65_2983]);
    let doubles: Vec<u64> = (0..2).map(|_| unit_f64(&mut s).to_bits()).collect();
    assert_eq!(doubles, [0x3feb_4787_ea03_95d7, 0x3fec_77ec_7cc9_d1d6]);
}

struct Fixed(u64);
impl rand_core::TryRng for Fixed {
    type Error = core::convert::Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        Ok(self.0 as u32)
    }
    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        Ok(self.0)
    }
    fn try_fill_bytes(&mut self, _: &mut [u8]) -> Result<(), Self::Error> {
        Ok(())
    }
}

#[test]
fn unit_floats_never_reach_one() {
    let top = unit_f32(&mut Fixed(u64::MAX));
    assert!(top < 1.0);
    assert_eq!(top, 1.0 - 2.0_f32.powi(-24));
    assert_eq!(unit_f32(&mut Fixed(0)), 0.0);
    let top = unit_f64(&mut Fixed(u64::MAX));
    assert!(top < 1.0);
    assert_eq!(top, 1.0 - 2.0_f64.powi(-53));
    // bits used: the top 24 of the u32
    assert_eq!(unit_f32(&mut Fixed(0x0000_00ff)), 0.0);
    assert_eq!(unit_f32(&mut Fixed(0x0000_0100)), 2.0_f32.powi(-24));
}

/// `unit_f32_pair` takes both 32-bit halves of one `next_u64`: its first value is the
/// `unit_f32` of the same state (xoshiro256++'s `next_u32` is the high half), its second
/// the top 24 bits of the low half.
#[test]
fn unit_f32_pair_splits_one_u64_into_two_unit_floats() {
    for index in 0..64 {
        let mut a = stream(7, index);
        let mut b = stream(7, index);
        let mut c = stream(7, index);
        for _ in 0..64 {
            let (hi, lo) = unit_f32_pair(&mut a);
            assert_eq!(hi.to_bits(), unit_f32(&mut b).to_bits());
            let x = c.next_u64();
            assert_eq!(hi.to_bits(), unit_f32_from_bits((x >> 32) as u32).to_bits());
            assert_eq!(lo.to_bits(), unit_f32_from_bits(x as u32).to_bits());
            assert!((0.0..1.0).contains(&hi) && (0.0..1.0).contains(&lo));
        }
    }
    assert_eq!(unit_f32_from_bits(u32::MAX), 1.0 - 1.0 / 16_777_216.0);
    assert_eq!(unit_f32_from_bits(0xff), 0.0);
}

/// The low half is as uniform as the high half: mean ½ and variance 1/12 of 10⁶ low-half
/// floats within 5 standard errors, and no correlation with the high half beyond that.
#[test]
fn unit_f32_pair_low_half_is_uniform_and_uncorrelated() {
    let n = 1_000_000;
    let mut s = stream(2026, 0);
    let (mut sum, mut sum2, mut cross) = (0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..n {
        let (hi, lo) = unit_f32_pair(&mut s);
        let (hi, lo) = (f64::from(hi) - 0.5, f64::from(lo) - 0.5);
        sum += lo;
        sum2 += lo * lo;
        cross += hi * lo;
    }
    let n = n as f64;
    // Var(u − ½) = 1/12; Var((u − ½)²) = 1/180; Var((u − ½)(v − ½)) = 1/144.
    assert!(
        (sum / n).abs() < 5.0 * (1.0 / 12.0 / n).sqrt(),
        "mean {}",
        sum / n
    );
    assert!(
        (sum2 / n - 1.0 / 12.0).abs() < 5.0 * (1.0 / 180.0 / n).sqrt(),
        "variance {}",
        sum2 / n
    );
    assert!(
        (cross / n).abs() < 5.0 * (1.0 / 144.0 / n).sqrt(),
        "covariance {}",
        cross / n
    );
}

/// Value stability of the pair (method §8): the walks' phase ξ come from it.
#[test]
fn value_stability_of_unit_f32_pair() {
    let mut s = stream(2005, 42);
    let pairs: Vec<(u32, u32)> = (0..2)
        .map(|_| {
            let (a, b) = unit_f32_pair(&mut s);
            (a.to_bits(), b.to_bits())
        })
        .collect();
    // The high halves are the first two `unit_f32` of this stream above (one u64 each).
    assert_eq!(
        pairs,
        [(0x3f6d_75fb, 0x3f75_b23d), (0x3f04_ed35, 0x3f51_16a9)]
    );
}
