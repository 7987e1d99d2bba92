//! # sss-kernel
//!
//! The numerical kernel of the hybrid Monte Carlo subsurface-scattering method of Li,
//! Pellacini and Torrance, "A Hybrid Monte Carlo Method for Accurate and Efficient
//! Subsurface Scattering" (EGSR 2005), and of the Jensen et al. 2001 dipole it builds on.
//! The mathematics is stated in the project's SPEC; each module cites its section.
//!
//! `#![no_std]`, no allocation, no `unsafe`, every loop bounded: it embeds in a renderer
//! or in firmware.
//!
//! ## The determinism promise (SPEC §8)
//! For the same inputs and the same seed, every function returns the same bits on every
//! target (x86_64, aarch64, Cortex-M4F; std or no_std): transcendentals come from `libm`,
//! sqrt is correctly rounded everywhere, and there is no implicit fused multiply-add. The
//! only glam type the kernel computes with is [`Vec3`], which is plain f32 arithmetic on
//! every target whatever glam's features, so the kernel needs no `scalar-math` and leaves
//! an embedder's glam SIMD alone. A change to the output values for a fixed seed is a
//! value-breaking change and is announced in the changelog.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod dipole;
pub mod flight;
pub mod frame;
pub mod fresnel;
#[cfg(feature = "arbitrary")]
mod fuzzing;
pub mod geometry;
pub mod hybrid;
pub mod lambert_w;
pub mod medium;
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
