//! The energy ledger of many photons: the kernel's per-photon
//! [`sss_kernel::walk::Ledger`] summed in f64. The one ledger type of the harness:
//! E1 tallies it, partial files store it, the JSON prints it (with its imbalance).

use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};
use sss_kernel::walk::Ledger;

use crate::parallel::Merge;

/// The energy ledgers of many photons, summed in f64.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LedgerTotals {
    /// Weight that entered.
    pub incident: f64,
    /// Weight that left through the surface.
    pub exited: f64,
    /// Weight absorbed.
    pub absorbed: f64,
    /// Weight handed to the dipole (hybrid).
    pub dipole: f64,
    /// Weight left in truncated paths.
    pub truncated: f64,
    /// Net weight removed by roulette (zero in expectation).
    pub roulette: f64,
    /// The largest |imbalance| / incident of any one photon.
    pub max_photon_imbalance: f64,
}

impl LedgerTotals {
    /// Adds one photon's ledger.
    pub fn add(&mut self, ledger: &Ledger) {
        self.incident += ledger.incident;
        self.exited += ledger.exited;
        self.absorbed += ledger.absorbed;
        self.dipole += ledger.dipole;
        self.truncated += ledger.truncated;
        self.roulette += ledger.roulette;
        let relative = ledger.imbalance().abs() / ledger.incident.max(f64::MIN_POSITIVE);
        self.max_photon_imbalance = self.max_photon_imbalance.max(relative);
    }

    /// `incident − (exited + absorbed + dipole + truncated + roulette)`: 0 to rounding.
    #[must_use]
    pub fn imbalance(&self) -> f64 {
        self.incident - (self.exited + self.absorbed + self.dipole + self.truncated + self.roulette)
    }
}

impl Merge for LedgerTotals {
    fn merge(&mut self, other: &Self) {
        self.incident += other.incident;
        self.exited += other.exited;
        self.absorbed += other.absorbed;
        self.dipole += other.dipole;
        self.truncated += other.truncated;
        self.roulette += other.roulette;
        self.max_photon_imbalance = self.max_photon_imbalance.max(other.max_photon_imbalance);
    }
}

/// The JSON: the sums in field order, then `imbalance`, then `max_photon_imbalance`.
impl Serialize for LedgerTotals {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("LedgerTotals", 8)?;
        s.serialize_field("incident", &self.incident)?;
        s.serialize_field("exited", &self.exited)?;
        s.serialize_field("absorbed", &self.absorbed)?;
        s.serialize_field("dipole", &self.dipole)?;
        s.serialize_field("truncated", &self.truncated)?;
        s.serialize_field("roulette", &self.roulette)?;
        s.serialize_field("imbalance", &self.imbalance())?;
        s.serialize_field("max_photon_imbalance", &self.max_photon_imbalance)?;
        s.end()
    }
}
