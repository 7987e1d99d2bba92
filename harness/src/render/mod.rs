//! The renderer: pure Monte Carlo, hybrid and Jensen images of a medium under point and
//! directional lights (method §5–7), over any [`Geometry`].
//!
//! * [`geometry`]: the [`Geometry`] trait (the kernel's `ProbeSurface` plus camera-ray
//!   and self-shadow queries), its analytic implementations, and [`SceneSurface`];
//! * [`camera`], [`light`], [`connection`], [`roulette`], [`material`]: cameras, lights
//!   and occluders, the shared straight-line light connection and its shadow-ray
//!   roulette, media per RGB channel and Jensen's presets;
//! * [`integrator`]: the per-sample estimators (the incidence-point sampler of method §7
//!   and the hybrid's hand-off are the kernel's: `sss_kernel::incidence`,
//!   `sss_kernel::walk::ProbeHandoff`);
//! * [`film`]: exact per-pixel sums, passes, streams ([`film`] states the determinism
//!   rule);
//! * [`profile`]: profiles of an image averaged along one axis (E3, E4);
//! * [`scene`]: what a render needs ([`Scene`], [`RenderSettings`], [`Transport`]), the
//!   types apart from the loop;
//! * [`passes`]: the render loop. [`render`] renders the passes in order on a
//!   [`Pool`](crate::parallel::Pool), parallel over rows, with a progress bar and an
//!   optional stop (Ctrl-C or a time budget) checked between passes; [`add_pass`] renders
//!   one pass into a film in place, the unit a sharded render distributes, and
//!   [`render_pass`] renders one into a film of its own.

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod camera;
pub mod connection;
pub mod film;
pub mod geometry;
pub mod integrator;
pub mod light;
pub mod material;
pub mod mesh_geometry;
pub mod passes;
pub mod profile;
pub mod roulette;
pub mod scene;

pub use camera::{Camera, Projection};
pub use connection::{StraightConnection, SurfaceIrradiance};
pub use film::{Film, FoldError, PASS_SPP};
pub use geometry::{Geometry, SceneSurface};
pub use light::{Gloss, Light, Lights, Occluder};
pub use material::Material;
pub use passes::{add_pass, progress_bar, render, render_pass, Rendered, Stop};
pub use roulette::{ShadowRays, ShadowRoulette};
pub use scene::{RenderSettings, Scene, Transport};
