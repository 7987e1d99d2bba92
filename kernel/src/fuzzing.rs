//! `arbitrary::Arbitrary` for the kernel's plain configuration types (feature
//! `arbitrary`, for fuzzing only). Written by hand: the derive expands to `::std` paths,
//! which a `no_std` crate cannot name.

use arbitrary::{Arbitrary, Result, Unstructured};

use crate::hybrid::SourcePlacement;
use crate::medium::DiffuseFresnel;
use crate::walk::{Absorption, Method, WalkConfig};

impl<'a> Arbitrary<'a> for DiffuseFresnel {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(if bool::arbitrary(u)? {
            Self::Exact
        } else {
            Self::Fit
        })
    }
}

impl<'a> Arbitrary<'a> for SourcePlacement {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(if bool::arbitrary(u)? {
            Self::Nearest
        } else {
            Self::Paper
        })
    }
}

impl<'a> Arbitrary<'a> for Method {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(if bool::arbitrary(u)? {
            Self::Hybrid(SourcePlacement::arbitrary(u)?)
        } else {
            Self::MonteCarlo
        })
    }
}

impl<'a> Arbitrary<'a> for Absorption {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(if bool::arbitrary(u)? {
            Self::Analog
        } else {
            Self::Implicit
        })
    }
}

impl<'a> Arbitrary<'a> for WalkConfig {
    /// Any method and absorption, at most 4096 events (so an execution stays fast), and
    /// raw roulette parameters (the walk treats invalid ones as documented).
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(Self {
            method: Method::arbitrary(u)?,
            absorption: Absorption::arbitrary(u)?,
            max_events: u.int_in_range(0..=4096)?,
            roulette_threshold: f32::arbitrary(u)?,
            roulette_survival: f32::arbitrary(u)?,
        })
    }
}
