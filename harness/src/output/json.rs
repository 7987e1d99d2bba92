//! The JSON shapes of the command line's results (key order as documented in the issue:
//! serde writes struct fields in declaration order).

use serde::Serialize;
use sss_kernel::Medium;

use crate::experiment::events::EventsRow;
use crate::experiment::slab::{Band, LedgerTotals, SlabResult};

/// The medium as given.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MediumJson {
    /// σs.
    pub sigma_s: f32,
    /// σa.
    pub sigma_a: f32,
    /// g.
    pub g: f32,
    /// η.
    pub eta: f32,
}

impl From<&Medium> for MediumJson {
    fn from(m: &Medium) -> Self {
        Self {
            sigma_s: m.sigma_s(),
            sigma_a: m.sigma_a(),
            g: m.g(),
            eta: m.eta(),
        }
    }
}

/// The summed energy ledger, with its imbalance.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LedgerJson {
    /// Weight that entered.
    pub incident: f64,
    /// Weight that left.
    pub exited: f64,
    /// Weight absorbed.
    pub absorbed: f64,
    /// Weight handed to the dipole.
    pub dipole: f64,
    /// Weight in truncated paths.
    pub truncated: f64,
    /// Net weight removed by roulette.
    pub roulette: f64,
    /// incident − (the rest), 0 to rounding.
    pub imbalance: f64,
    /// The largest relative imbalance of one photon.
    pub max_photon_imbalance: f64,
}

impl From<&LedgerTotals> for LedgerJson {
    fn from(l: &LedgerTotals) -> Self {
        Self {
            incident: l.incident,
            exited: l.exited,
            absorbed: l.absorbed,
            dipole: l.dipole,
            truncated: l.truncated,
            roulette: l.roulette,
            imbalance: l.imbalance(),
            max_photon_imbalance: l.max_photon_imbalance,
        }
    }
}

/// A band of pooled rings.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct BandJson {
    /// Inner radius (length units).
    pub from: f64,
    /// Outer radius.
    pub to: f64,
    /// Area-weighted mean R over the band.
    #[serde(rename = "R")]
    pub value: f64,
    /// Its standard error.
    #[serde(rename = "R_stderr")]
    pub stderr: f64,
}

impl From<&Band> for BandJson {
    fn from(b: &Band) -> Self {
        Self {
            from: b.from,
            to: b.to,
            value: b.value,
            stderr: b.stderr,
        }
    }
}

/// One E1 result: the keys in its order, then `ledger` (not for the dipole) and
/// `bands` (the acceptance bands × ℓ') as extensions before `seconds`.
#[derive(Debug, Serialize)]
pub struct SlabJson<'a> {
    /// `mc`, `hybrid` or `dipole`.
    pub method: &'static str,
    /// `paper` or `nearest` (hybrid only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub placement: Option<&'static str>,
    /// The medium.
    pub medium: MediumJson,
    /// Photons traced (0 for the dipole).
    pub photons: u64,
    /// The seed.
    pub seed: u64,
    /// Ring width.
    pub dr: f64,
    /// Ring centres.
    pub r: &'a [f64],
    /// R(r).
    #[serde(rename = "R")]
    pub values: &'a [f64],
    /// Standard errors of R.
    #[serde(rename = "R_stderr")]
    pub stderr: &'a [f64],
    /// Total diffuse reflectance.
    pub rd_total: f64,
    /// Its standard error.
    pub rd_total_stderr: f64,
    /// Specular reflectance.
    pub specular: f64,
    /// Mean events per photon.
    pub mean_events: f64,
    /// Truncated photons.
    pub truncated: u64,
    /// Summed energy ledger (Monte Carlo methods only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ledger: Option<LedgerJson>,
    /// Acceptance bands.
    pub bands: Vec<BandJson>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

impl<'a> SlabJson<'a> {
    /// The JSON view of `result` on `medium`.
    #[must_use]
    pub fn new(result: &'a SlabResult, medium: &Medium) -> Self {
        Self {
            method: result.method.name(),
            placement: result.method.placement().map(|p| p.name()),
            medium: medium.into(),
            photons: result.photons,
            seed: result.seed,
            dr: result.rings.dr,
            r: &result.r,
            values: &result.values,
            stderr: &result.stderr,
            rd_total: result.rd_total,
            rd_total_stderr: result.rd_total_stderr,
            specular: result.specular,
            mean_events: result.mean_events,
            truncated: result.truncated,
            ledger: result.ledger.as_ref().map(LedgerJson::from),
            bands: result.bands.iter().map(BandJson::from).collect(),
            seconds: result.seconds,
        }
    }
}

/// One E2 row.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct EventsJson {
    /// σs/σa.
    pub ratio: f64,
    /// g.
    pub g: f32,
    /// `mc` or `hybrid`.
    pub method: &'static str,
    /// Photons.
    pub photons: u64,
    /// Mean events per photon.
    pub mean_events: f64,
    /// Its standard error.
    pub mean_events_stderr: f64,
    /// Wall-clock seconds per photon.
    pub seconds_per_photon: f64,
    /// Truncated photons.
    pub truncated: u64,
}

impl From<&EventsRow> for EventsJson {
    fn from(r: &EventsRow) -> Self {
        Self {
            ratio: r.ratio,
            g: r.g,
            method: r.method.name(),
            photons: r.photons,
            mean_events: r.mean_events,
            mean_events_stderr: r.mean_events_stderr,
            seconds_per_photon: r.seconds_per_photon,
            truncated: r.truncated,
        }
    }
}
