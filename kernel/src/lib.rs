//! # sss-kernel
//!
//! The numerical kernel of the hybrid Monte Carlo subsurface-scattering method of Li,
//! Pellacini and Torrance, "A Hybrid Monte Carlo Method for Accurate and Efficient
//! Subsurface Scattering" (EGSR 2005), and of the Jensen et al. 2001 dipole it builds on.
//! The mathematics is stated in [`method`], the method document (also
//! `kernel/docs/method.md`); each module cites its sections as "method §N".
//!
//! `#![no_std]`, no allocation, no `unsafe`, every loop bounded: it embeds in a renderer
//! or in firmware.
//!
//! ## The determinism promise (method §8)
//! For the same inputs and the same seed, every function returns the same bits on every
//! target (x86_64, aarch64, Cortex-M4F; std or no_std): transcendentals come from `libm`,
//! sqrt is correctly rounded everywhere, and there is no implicit fused multiply-add. The
//! only glam type the kernel computes with is [`Vec3`], which is plain f32 arithmetic on
//! every target whatever glam's features, so the kernel needs no `scalar-math` and leaves
//! an embedder's glam SIMD alone. A change to the output values for a fixed seed is a
//! value-breaking change and is announced in the changelog.
//!
//! ## Example
//! One photon of a pencil beam into a half-space of a forward-scattering medium, traced by
//! pure Monte Carlo: the same seed gives the same walk, bit for bit, and the walk's energy
//! ledger accounts for all the light that got in.
//!
//! ```
//! use sss_kernel::geometry::HalfSpace;
//! use sss_kernel::walk::{photon_walk, PathStart, WalkConfig};
//! use sss_kernel::{rng, Medium};
//!
//! let medium = Medium::new(0.1, 10.0, 0.9, 1.3)?; // σa, σs [1/mm], g, η
//! // Normal incidence: the Fresnel reflection `specular` stays out, the rest gets in.
//! let (start, specular) = PathStart::pencil_beam(medium.eta());
//! let config = WalkConfig::default(); // pure Monte Carlo, implicit absorption
//! let walk = |seed| {
//!     // `()` is a tally that records nothing; photon 0 of the stream family `seed`.
//!     photon_walk(&medium, &HalfSpace, &config, &start, &mut (), &mut rng::stream(seed, 0))
//! };
//!
//! let summary = walk(7);
//! assert_eq!(summary, walk(7));
//! let ledger = summary.ledger;
//! assert!((ledger.incident + f64::from(specular) - 1.0).abs() < 1e-7);
//! assert!(ledger.imbalance().abs() < 1e-12 * ledger.incident);
//! assert!(ledger.exited + ledger.absorbed > 0.0);
//! # Ok::<(), sss_kernel::MediumError>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod dipole;
pub mod exit;
pub mod flight;
pub mod frame;
pub mod fresnel;
#[cfg(feature = "arbitrary")]
mod fuzzing;
pub mod geometry;
pub mod hybrid;
pub mod incidence;
pub mod lambert_w;
pub mod medium;
#[doc = include_str!("../docs/method.md")]
pub mod method {}
pub mod phase;
pub mod rng;
pub mod walk;

pub use glam::Vec3;
pub use medium::{DiffuseFresnel, Medium, MediumError, MediumParameter};
pub use rand_core::Rng;

// The README's example runs as a doctest, so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
