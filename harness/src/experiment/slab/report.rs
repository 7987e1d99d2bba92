//! E1's outputs: the JSON (one object per method), the readable table, the CSV of R(r)
//! and the Fig. 5a plot.

use std::fmt::Write as _;

use plotters::chart::SeriesLabelPosition;
use plotters::style::RGBColor;
use serde::Serialize;
use sss_kernel::Medium;

use super::{band_ratio, label, Band, SlabPlan, SlabResult};
use crate::ledger::LedgerTotals;
use crate::method::Method;
use crate::output::number;
use crate::output::plot::{Figure, Mark, Series};

/// The medium as given.
#[derive(Clone, Copy, Debug, Serialize)]
struct MediumJson {
    sigma_s: f32,
    sigma_a: f32,
    g: f32,
    eta: f32,
}

/// One E1 result's JSON view.
#[derive(Debug, Serialize)]
struct SlabJson<'a> {
    method: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    placement: Option<&'static str>,
    medium: MediumJson,
    photons: u64,
    seed: u64,
    dr: f64,
    r: &'a [f64],
    #[serde(rename = "R")]
    values: &'a [f64],
    #[serde(rename = "R_stderr")]
    stderr: &'a [f64],
    rd_total: f64,
    rd_total_stderr: f64,
    specular: f64,
    mean_events: f64,
    truncated: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    ledger: Option<&'a LedgerTotals>,
    bands: &'a [Band],
    seconds: f64,
}

/// The JSON of one E1 result, keys in this order: `method` (its family: `mc`, `hybrid`,
/// `dipole`), `placement` (hybrid only), `medium` (σs, σa, g, η), `photons`, `seed`,
/// `dr`, `r`, `R`, `R_stderr`, `rd_total`, `rd_total_stderr`, `specular`, `mean_events`,
/// `truncated`, `ledger` (not for the dipole), `bands`, `seconds`.
impl Serialize for SlabResult {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let m = &self.medium;
        SlabJson {
            method: self.method.family(),
            placement: self.method.placement().map(|p| p.name()),
            medium: MediumJson {
                sigma_s: m.sigma_s(),
                sigma_a: m.sigma_a(),
                g: m.g(),
                eta: m.eta(),
            },
            photons: self.photons,
            seed: self.seed,
            dr: self.rings.dr,
            r: &self.r,
            values: &self.values,
            stderr: &self.stderr,
            rd_total: self.rd_total,
            rd_total_stderr: self.rd_total_stderr,
            specular: self.specular,
            mean_events: self.mean_events,
            truncated: self.truncated,
            ledger: self.ledger.as_ref(),
            bands: &self.bands,
            seconds: self.seconds,
        }
        .serialize(serializer)
    }
}

/// The JSON `sss slab --json` prints: one object, or an array when the plan has several
/// methods.
///
/// # Errors
/// serde's (not expected for these types).
pub fn json(plan: &SlabPlan, results: &[SlabResult]) -> Result<String, serde_json::Error> {
    if plan.methods.len() > 1 {
        serde_json::to_string(results)
    } else {
        serde_json::to_string(&results[0])
    }
}

/// The CSV column suffix of a method: `mc`, `hybrid_paper`, `hybrid_nearest`, `dipole`.
fn suffix(method: Method) -> String {
    match method.placement() {
        Some(p) => format!("{}_{}", method.family(), p.name()),
        None => method.family().to_string(),
    }
}

/// E1's CSV: a column of ring centres `r`, then `R_<method>` and `R_stderr_<method>` for
/// each method run, numbers in the shortest form that reads back to the same f64.
#[must_use]
pub fn csv(results: &[SlabResult]) -> String {
    let mut out = String::from("r");
    for result in results {
        let s = suffix(result.method);
        let _ = write!(out, ",R_{s},R_stderr_{s}");
    }
    out.push('\n');
    let rows = results.first().map_or(0, |r| r.r.len());
    for i in 0..rows {
        out.push_str(&number(results[0].r[i]));
        for result in results {
            let _ = write!(
                out,
                ",{},{}",
                number(result.values[i]),
                number(result.stderr[i])
            );
        }
        out.push('\n');
    }
    out
}

/// The colour of an E1 method.
fn method_color(method: Method) -> RGBColor {
    match method {
        Method::MonteCarlo => RGBColor(0, 0, 0),
        Method::Hybrid(_) | Method::HybridDiffusionExit(_) => RGBColor(214, 39, 40),
        Method::Jensen(_) | Method::Dipole => RGBColor(31, 119, 180),
    }
}

/// Fig. 5a: R(r) on a log scale against r, one series per method (Monte Carlo as dots,
/// the others as lines).
#[must_use]
pub fn figure(results: &[SlabResult]) -> Figure {
    let subtitle = results
        .first()
        .map_or_else(String::new, |r| medium_summary(&r.medium));
    let series = results
        .iter()
        .map(|result| Series {
            label: label(result.method),
            points: result
                .r
                .iter()
                .copied()
                .zip(result.values.iter().copied())
                .collect(),
            color: method_color(result.method),
            mark: if result.method == Method::MonteCarlo {
                Mark::Dots
            } else {
                Mark::Line
            },
        })
        .collect();
    Figure {
        title: format!("Diffuse reflectance R(r), semi-infinite medium ({subtitle})"),
        x_label: "r (medium length units)".to_string(),
        y_label: "R(r) per unit area per incident photon".to_string(),
        x_log: false,
        y_log: true,
        series,
        legend: SeriesLabelPosition::UpperRight,
    }
}

/// `sigma_s/sigma_a = 100, g = 0, eta = 1`.
pub(super) fn medium_summary(medium: &Medium) -> String {
    let ratio = if medium.sigma_a() > 0.0 {
        format!(
            "{:.4}",
            f64::from(medium.sigma_s()) / f64::from(medium.sigma_a())
        )
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_string()
    } else {
        "inf".to_string()
    };
    format!(
        "sigma_s/sigma_a = {ratio}, g = {}, eta = {}",
        medium.g(),
        medium.eta()
    )
}

/// The readable report: medium, totals per method, R at a few radii, and, when Monte
/// Carlo ran, every other method's ratio to it in the acceptance bands.
#[must_use]
pub fn table(plan: &SlabPlan, results: &[SlabResult]) -> String {
    let c = &plan.config;
    let m = &c.medium;
    let mfp = f64::from(m.transport_mfp());
    let mut out = String::new();
    let _ = writeln!(
        out,
        "E1 semi-infinite medium, pencil beam at normal incidence: sigma_s = {}, sigma_a = {}, g = {}, eta = {} (l' = {mfp:.6})",
        m.sigma_s(),
        m.sigma_a(),
        m.g(),
        m.eta()
    );
    let _ = writeln!(
        out,
        "{} photons per Monte Carlo method, seed {}, {} rings of width {}; R per unit area per incident photon",
        c.photons, c.seed, c.rings.bins, c.rings.dr
    );
    let w = 22;
    let _ = write!(out, "\n{:<16}", "");
    for r in results {
        let _ = write!(out, "{:>w$}", label(r.method));
    }
    out.push('\n');
    let row = |out: &mut String, name: &str, f: &dyn Fn(&SlabResult) -> String| {
        let _ = write!(out, "{name:<16}");
        for r in results {
            let _ = write!(out, "{:>w$}", f(r));
        }
        out.push('\n');
    };
    row(&mut out, "rd_total", &|r| {
        if r.rd_total_stderr > 0.0 {
            format!("{:.5} ± {:.5}", r.rd_total, r.rd_total_stderr)
        } else {
            format!("{:.5}", r.rd_total)
        }
    });
    row(&mut out, "specular", &|r| format!("{:.5}", r.specular));
    row(&mut out, "mean events", &|r| {
        format!("{:.2}", r.mean_events)
    });
    row(&mut out, "truncated", &|r| r.truncated.to_string());
    row(&mut out, "seconds", &|r| format!("{:.2}", r.seconds));

    let _ = write!(out, "\n{:<16}", "R(r) at r =");
    out.push('\n');
    let mut shown: Vec<usize> = Vec::new();
    for k in [0.0, 0.25, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 15.0] {
        if let Some(i) = c.rings.index(k * mfp) {
            if !shown.contains(&i) {
                shown.push(i);
            }
        }
    }
    for i in shown {
        let _ = write!(out, "{:<16}", format!("{:.3}", c.rings.centre(i)));
        for r in results {
            let cell = if r.stderr[i] > 0.0 {
                format!("{:.4e} ± {:.1e}", r.values[i], r.stderr[i])
            } else {
                format!("{:.4e}", r.values[i])
            };
            let _ = write!(out, "{cell:>w$}");
        }
        out.push('\n');
    }

    if let Some(mc) = results.iter().find(|r| r.method == Method::MonteCarlo) {
        let others: Vec<&SlabResult> = results
            .iter()
            .filter(|r| r.method != Method::MonteCarlo)
            .collect();
        if !others.is_empty() {
            let _ = writeln!(out, "\nratio to mc, ring averages pooled in bands of l':");
            let _ = write!(out, "{:<16}", "band");
            for r in &others {
                let _ = write!(out, "{:>w$}", label(r.method));
            }
            out.push('\n');
            for (b, band) in mc.bands.iter().enumerate() {
                let _ = write!(
                    out,
                    "{:<16}",
                    format!("[{:.1}, {:.1})", band.from / mfp, band.to / mfp)
                );
                for r in &others {
                    let cell = match band_ratio(&r.bands[b], band) {
                        Some((ratio, se)) => format!("{ratio:.4} ± {se:.4}"),
                        None => "-".to_string(),
                    };
                    let _ = write!(out, "{cell:>w$}");
                }
                out.push('\n');
            }
            let _ = write!(out, "{:<16}", "rd_total");
            for r in &others {
                let cell = if mc.rd_total > 0.0 {
                    format!("{:.4}", r.rd_total / mc.rd_total)
                } else {
                    "-".to_string()
                };
                let _ = write!(out, "{cell:>w$}");
            }
            out.push('\n');
        }
    }
    out
}
