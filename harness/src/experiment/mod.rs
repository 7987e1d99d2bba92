//! The estimators of the paper's experiments (SPEC §9), independent of the command line.

pub mod chandrasekhar;
pub mod events;
pub mod slab;
