//! The media of the workload.

use sss_kernel::Medium;

use crate::hash::Hasher;
use crate::samplers::hash_medium_error;

/// A medium's parameters (σa, σs, g, η), as given to [`Medium::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MediumSpec {
    /// σa [1/length].
    pub sigma_a: f32,
    /// σs [1/length].
    pub sigma_s: f32,
    /// Henyey-Greenstein g.
    pub g: f32,
    /// Relative index of refraction η.
    pub eta: f32,
}

const fn spec(sigma_a: f32, sigma_s: f32, g: f32, eta: f32) -> MediumSpec {
    MediumSpec {
        sigma_a,
        sigma_s,
        g,
        eta,
    }
}

/// The media of the sampler and table parts. The first three are also the walks' media
/// ([`WALK_MEDIA`]).
pub const MEDIA: [MediumSpec; 8] = [
    // E1, the paper's default: σs/σa = 100, g = 0, index matched.
    spec(0.01, 0.99, 0.0, 1.0),
    // Forward scattering behind a mismatched boundary.
    spec(0.01, 0.99, 0.5, 1.3),
    // Strongly forward and absorbing (σs/σa = 9), η = 1.4.
    spec(0.1, 0.9, 0.9, 1.4),
    // σs/σa = 1000.
    spec(0.001, 0.999, 0.0, 1.3),
    // Backward scattering, half absorbing, in other units.
    spec(2.5, 2.5, -0.3, 1.5),
    // No absorption: σtr = 0.
    spec(0.0, 1.0, 0.0, 1.0),
    // No scattering: α' = 0.
    spec(1.0, 0.0, 0.0, 1.3),
    // Denser in its own units, η < 1.
    spec(0.05, 20.0, 0.2, 0.8),
];

/// How many of [`MEDIA`] the walks run on (the first ones).
pub const WALK_MEDIA: usize = 3;

/// The medium of `spec`, or `None` after hashing its construction error.
pub fn medium_or_hash_error(h: &mut Hasher, spec: &MediumSpec) -> Option<Medium> {
    match Medium::new(spec.sigma_a, spec.sigma_s, spec.g, spec.eta) {
        Ok(m) => Some(m),
        Err(e) => {
            hash_medium_error(h, e);
            None
        }
    }
}
