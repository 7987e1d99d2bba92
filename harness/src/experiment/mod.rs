//! The paper's experiments (method §9), the figures report and the benchmark workloads,
//! each callable without the command line: a typed configuration in, a typed result out
//! (every result serialises to the JSON the command line prints).
//!
//! * [`slab`]: E1, R(r) of a semi-infinite medium under a pencil beam (Fig. 5a);
//! * [`events`]: E2, events per photon against σs/σa and g (Fig. 6a);
//! * [`profiles`]: what E3 and E4 share: one scene rendered by several methods, profiles
//!   across it, agreement with pure MC;
//! * [`shadow`]: E3, the profile across a shadow edge (Fig. 5b);
//! * [`wedge`]: E4, transmission through a wedge (Fig. 5c, 6b);
//! * [`bunny`]: E5, the bunny thick and thin, at equal samples and to equal error;
//! * [`report`]: every experiment at one size with plots, images and `report.md`;
//! * [`bench`](mod@bench): the speed workloads of `sss bench`;
//! * [`chandrasekhar`]: the exact half-space reflectance the Monte Carlo checks use.

pub mod bench;
pub mod bunny;
pub mod chandrasekhar;
pub mod events;
pub mod frontier;
pub mod profiles;
pub mod report;
pub mod shadow;
pub mod slab;
pub mod wedge;

use sss_kernel::MediumError;

use crate::output::OutputError;
use crate::parallel::PoolError;
use crate::scene::SceneError;

/// Why an experiment could not run or write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A configuration value outside its domain (one line naming it): the caller's input.
    #[error("{0}")]
    Invalid(String),
    /// A medium the kernel refuses (the caller's input).
    #[error(transparent)]
    Medium(#[from] MediumError),
    /// A built-in scene that does not build.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An output that cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Worker threads that cannot start.
    #[error(transparent)]
    Pool(#[from] PoolError),
}
