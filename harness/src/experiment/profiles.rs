//! What E3 and E4 share: render one scene by several methods, take the column profile of
//! each, pool columns into bins, compare each method with pure Monte Carlo bin by bin,
//! and report: per-method summaries, the table, the CSV, the plot series and the images.

use std::fmt::Write as _;
use std::path::Path;

use plotters::style::RGBColor;
use serde::Serialize;
use sss_kernel::Medium;

use crate::method::Method;
use crate::output::exr::write_exr;
use crate::output::image::{auto_exposure, write_png, write_scalar_png, RgbImage};
use crate::output::plot::{Mark, Series};
use crate::output::OutputError;
use crate::parallel::Pool;
use crate::render::film::Film;
use crate::render::profile::{column_profile, Profile};
use crate::render::{progress_bar, render, RenderSettings, Scene, Stop};

/// What E3 and E4 share: the medium, the image, the methods and the profile's bins.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfilePlan {
    /// σs/σa as given (σt = 1; for titles).
    pub ratio: f64,
    /// g as given (for titles).
    pub g: f64,
    /// η as given (for titles).
    pub eta: f64,
    /// The medium (σt = 1) of `ratio`, `g` and `eta`.
    pub medium: Medium,
    /// Width, height in pixels.
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub spp: u32,
    /// The seed (sample k of pixel p draws from stream (seed, k · pixels + p)).
    pub seed: u64,
    /// Most scattering events per eye path.
    pub max_events: u32,
    /// The hybrids' core depth factor in place of each method's own.
    pub core_depth: Option<f32>,
    /// Methods in order, no repeats (any but the dipole's closed form).
    pub methods: Vec<Method>,
    /// Profile bins.
    pub bins: usize,
}

impl ProfilePlan {
    /// The render settings of the plan (the method is set per run).
    #[must_use]
    pub fn settings(&self) -> RenderSettings {
        RenderSettings {
            method: Method::MonteCarlo,
            spp: self.spp,
            seed: self.seed,
            max_events: self.max_events,
            core_depth: self.core_depth,
            ..RenderSettings::default()
        }
    }
}

/// One method's render and its profile.
#[derive(Clone, Debug)]
pub struct MethodRun {
    /// The method.
    pub method: Method,
    /// Its film.
    pub film: Film,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// The column profile pooled into bins.
    pub profile: Profile,
    /// The column profile, every column.
    pub columns: Profile,
}

/// Renders `scene` once per method (its settings' method replaced), each with its own
/// progress bar, and takes the binned column profile (`x_of_column` as in
/// [`column_profile`]).
#[must_use]
pub fn run_methods(
    scene: &Scene,
    methods: &[Method],
    pool: &Pool,
    quiet: bool,
    bins: usize,
    x_of_column: &dyn Fn(usize) -> f64,
) -> Vec<MethodRun> {
    methods
        .iter()
        .map(|&method| {
            let mut s = scene.clone();
            s.settings.method = method;
            let len = s.camera.pixels() * u64::from(s.settings.spp);
            let bar = progress_bar(len, method.name(), quiet);
            let rendered = render(&s, pool, &bar, &Stop::never());
            bar.finish_and_clear();
            let columns = column_profile(&rendered.film, x_of_column);
            MethodRun {
                method,
                film: rendered.film,
                seconds: rendered.seconds,
                profile: bin_profile(&columns, bins),
                columns,
            }
        })
        .collect()
}

/// Pools consecutive columns into `bins` bins of equal width (the last may be narrower
/// if the width does not divide): means of the columns' values, standard errors
/// combined as independent (`sqrt(Σ se²) / n`). `bins` ≥ the column count keeps the
/// columns.
#[must_use]
pub fn bin_profile(p: &Profile, bins: usize) -> Profile {
    let w = p.x.len();
    if bins == 0 || bins >= w {
        return p.clone();
    }
    let per = w.div_ceil(bins);
    let mut out = Profile {
        x: vec![],
        value: vec![],
        stderr: vec![],
        directional: vec![],
        diffuse: vec![],
        events: vec![],
        k_ud: vec![],
    };
    for start in (0..w).step_by(per) {
        let r = start..(start + per).min(w);
        let n = r.len() as f64;
        let mean = |v: &[f64]| v[r.clone()].iter().sum::<f64>() / n;
        out.x.push(mean(&p.x));
        out.value.push(mean(&p.value));
        out.stderr.push(
            p.stderr[r.clone()]
                .iter()
                .map(|s| s * s)
                .sum::<f64>()
                .sqrt()
                / n,
        );
        out.directional.push(mean(&p.directional));
        out.diffuse.push(mean(&p.diffuse));
        out.events.push(mean(&p.events));
        out.k_ud.push(mean(&p.k_ud));
    }
    out
}

/// How a method's profile compares with a reference profile (pure MC), bin by bin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Agreement {
    /// Bins compared.
    pub bins: usize,
    /// The largest |difference| / combined standard error.
    pub max_abs_z: f64,
    /// The fraction of bins within 4 combined standard errors.
    pub within_4_sigma: f64,
    /// The largest |method / reference − 1| over the compared bins.
    pub max_rel_dev: f64,
    /// The signed relative deviation at that bin.
    pub max_rel_dev_signed: f64,
    /// The position of that bin.
    pub max_rel_dev_x: f64,
    /// The mean of method / reference − 1 over the compared bins.
    pub mean_rel_dev: f64,
}

/// Compares `test` with `reference` over the bins where `keep(x, reference value)` holds.
#[must_use]
pub fn agreement(
    test: &Profile,
    reference: &Profile,
    keep: &dyn Fn(f64, f64) -> bool,
) -> Agreement {
    let mut a = Agreement {
        bins: 0,
        max_abs_z: 0.0,
        within_4_sigma: 0.0,
        max_rel_dev: 0.0,
        max_rel_dev_signed: 0.0,
        max_rel_dev_x: f64::NAN,
        mean_rel_dev: 0.0,
    };
    let mut within = 0usize;
    for i in 0..test.x.len().min(reference.x.len()) {
        let (t, r) = (test.value[i], reference.value[i]);
        if !keep(reference.x[i], r) {
            continue;
        }
        a.bins += 1;
        let se = (test.stderr[i].powi(2) + reference.stderr[i].powi(2)).sqrt();
        let z = if se > 0.0 { (t - r).abs() / se } else { 0.0 };
        a.max_abs_z = a.max_abs_z.max(z);
        if z <= 4.0 {
            within += 1;
        }
        if r > 0.0 {
            let rel = t / r - 1.0;
            a.mean_rel_dev += rel;
            if rel.abs() > a.max_rel_dev {
                a.max_rel_dev = rel.abs();
                a.max_rel_dev_signed = rel;
                a.max_rel_dev_x = reference.x[i];
            }
        }
    }
    if a.bins > 0 {
        a.within_4_sigma = within as f64 / a.bins as f64;
        a.mean_rel_dev /= a.bins as f64;
    }
    a
}
/// The setup, for the reports.
#[derive(Clone, Debug, Serialize)]
pub struct ReportConfig {
    /// σs, σa, g, η.
    pub sigma_s: f32,
    /// σa.
    pub sigma_a: f32,
    /// g.
    pub g: f32,
    /// η.
    pub eta: f32,
    /// Pixels across, along.
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub spp: u32,
    /// Seed.
    pub seed: u64,
    /// Profile bins.
    pub bins: usize,
    /// Experiment-specific parameters (name, value).
    pub parameters: Vec<(String, f64)>,
}

/// One method's summary.
#[derive(Clone, Debug, Serialize)]
pub struct MethodReport {
    /// The method's label.
    pub method: String,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Mean scattering events per eye path.
    pub mean_events: f64,
    /// Fraction of eye paths that switched.
    pub k_ud: f64,
    /// Eye paths truncated at the event bound.
    pub truncated: u64,
    /// The binned profile.
    pub profile: Profile,
    /// Against pure MC (absent for MC itself or when MC did not run).
    pub agreement_vs_mc: Option<Agreement>,
}

/// The per-method summaries, with agreement against MC over the bins `keep` selects.
#[must_use]
pub fn method_reports(runs: &[MethodRun], keep: &dyn Fn(f64, f64) -> bool) -> Vec<MethodReport> {
    let mc = runs.iter().find(|r| r.method == Method::MonteCarlo);
    runs.iter()
        .map(|run| {
            let totals = run.film.totals();
            MethodReport {
                method: run.method.name().to_string(),
                seconds: run.seconds,
                mean_events: totals.mean_events(),
                k_ud: totals.k_ud(),
                truncated: totals.truncated,
                profile: run.profile.clone(),
                agreement_vs_mc: match mc {
                    Some(mc) if run.method != Method::MonteCarlo => {
                        Some(agreement(&run.profile, &mc.profile, keep))
                    }
                    _ => None,
                },
            }
        })
        .collect()
}

/// The profiles as CSV: `x`, then per method `<m>`, `<m>_stderr`, `<m>_directional`,
/// `<m>_diffuse`, `<m>_events`, `<m>_k_ud` (methods as `mc`, `hybrid_paper`, …).
#[must_use]
pub fn profiles_csv(x_name: &str, reports: &[MethodReport]) -> String {
    let mut out = String::from(x_name);
    for r in reports {
        let m = r.method.replace('-', "_");
        let _ = write!(
            out,
            ",{m},{m}_stderr,{m}_directional,{m}_diffuse,{m}_events,{m}_k_ud"
        );
    }
    out.push('\n');
    let rows = reports.first().map_or(0, |r| r.profile.x.len());
    for i in 0..rows {
        let _ = write!(out, "{}", reports[0].profile.x[i]);
        for r in reports {
            let p = &r.profile;
            let _ = write!(
                out,
                ",{},{},{},{},{},{}",
                p.value[i], p.stderr[i], p.directional[i], p.diffuse[i], p.events[i], p.k_ud[i]
            );
        }
        out.push('\n');
    }
    out
}

/// The colour of a method in the plots.
#[must_use]
pub fn method_colour(label: &str) -> RGBColor {
    match label {
        "mc" => RGBColor(0, 0, 0),
        "hybrid-paper" => RGBColor(214, 39, 40),
        "hybrid-nearest" => RGBColor(255, 127, 14),
        "jensen-at-entry" => RGBColor(23, 190, 207),
        _ => RGBColor(31, 119, 180),
    }
}

/// Series of each method's profile (MC as dots), plus Jensen's two terms apart.
#[must_use]
pub fn profile_series(reports: &[MethodReport], x_scale: f64) -> Vec<Series> {
    let mut series = Vec::new();
    for r in reports {
        let p = &r.profile;
        let pts = |v: &[f64]| {
            p.x.iter()
                .map(|&x| x * x_scale)
                .zip(v.iter().copied())
                .collect()
        };
        series.push(Series {
            label: r.method.clone(),
            points: pts(&p.value),
            color: method_colour(&r.method),
            mark: if r.method == "mc" {
                Mark::Dots
            } else {
                Mark::Line
            },
        });
        if r.method.starts_with("jensen") {
            series.push(Series {
                label: format!("{} S1 (single)", r.method),
                points: pts(&p.directional),
                color: if r.method == "jensen" {
                    RGBColor(44, 160, 44)
                } else {
                    RGBColor(188, 189, 34)
                },
                mark: Mark::Line,
            });
            series.push(Series {
                label: format!("{} Sd (diffusion)", r.method),
                points: pts(&p.diffuse),
                color: if r.method == "jensen" {
                    RGBColor(148, 103, 189)
                } else {
                    RGBColor(227, 119, 194)
                },
                mark: Mark::Line,
            });
        }
    }
    series
}

/// Writes each method's image as EXR and PNG (one exposure for all, MC's if it ran),
/// and, for MC and the hybrid, the k_ud and mean-events diagnostics, to `dir` as
/// `<prefix>-<method>.*`.
///
/// # Errors
/// A one-line message if a file cannot be written.
pub fn write_images(
    dir: &Path,
    prefix: &str,
    scene: &Scene,
    runs: &[MethodRun],
) -> Result<(), OutputError> {
    let images: Vec<RgbImage> = runs
        .iter()
        .map(|r| RgbImage::new(r.film.width, r.film.height, r.film.image()))
        .collect();
    let exposure = runs
        .iter()
        .position(|r| r.method == Method::MonteCarlo)
        .map_or_else(|| auto_exposure(&images[0]), |i| auto_exposure(&images[i]));
    for (run, image) in runs.iter().zip(&images) {
        let stem = format!("{prefix}-{}", run.method.name());
        let attrs = vec![
            ("sss.scene".to_string(), scene.name.clone()),
            ("sss.method".to_string(), run.method.name().to_string()),
            ("sss.seed".to_string(), run.film.seed.to_string()),
            (
                "sss.spp".to_string(),
                run.film.samples_per_pixel().to_string(),
            ),
        ];
        write_exr(&dir.join(format!("{stem}.exr")), image, &attrs)?;
        write_png(&dir.join(format!("{stem}.png")), image, exposure)?;
        if !matches!(run.method, Method::Jensen(_)) {
            let events: Vec<f64> = run.film.pixels.iter().map(|p| p.mean_events()).collect();
            let max = events.iter().copied().fold(0.0, f64::max);
            write_scalar_png(
                &dir.join(format!("{stem}-events.png")),
                image.width,
                image.height,
                &events,
                max,
            )?;
        }
        if matches!(run.method, Method::Hybrid(_)) {
            let k: Vec<f64> = run.film.pixels.iter().map(|p| p.k_ud()).collect();
            write_scalar_png(
                &dir.join(format!("{stem}-kud.png")),
                image.width,
                image.height,
                &k,
                1.0,
            )?;
        }
    }
    Ok(())
}

/// The readable table: per method, then the profile.
#[must_use]
pub fn table(title: &str, x_name: &str, reports: &[MethodReport]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{title}\n");
    let _ = writeln!(
        out,
        "{:<16}{:>10}{:>12}{:>8}{:>10}{:>12}{:>14}{:>16}",
        "method", "seconds", "events", "k_ud", "trunc", "max |z|", "within 4 se", "max rel dev"
    );
    for r in reports {
        let (z, w, d) = match &r.agreement_vs_mc {
            Some(a) => (
                format!("{:.2}", a.max_abs_z),
                format!("{:.0}%", 100.0 * a.within_4_sigma),
                format!(
                    "{:+.1}% @ {:.2}",
                    100.0 * a.max_rel_dev_signed,
                    a.max_rel_dev_x
                ),
            ),
            None => ("-".into(), "-".into(), "-".into()),
        };
        let _ = writeln!(
            out,
            "{:<16}{:>10.2}{:>12.2}{:>8.3}{:>10}{:>12}{:>14}{:>16}",
            r.method, r.seconds, r.mean_events, r.k_ud, r.truncated, z, w, d
        );
    }
    let _ = write!(out, "\n{x_name:>8}");
    for r in reports {
        let _ = write!(out, "{:>24}", r.method);
        if r.method.starts_with("jensen") {
            let _ = write!(out, "{:>12}{:>12}", "S1", "Sd");
        }
    }
    out.push('\n');
    let rows = reports.first().map_or(0, |r| r.profile.x.len());
    for i in 0..rows {
        let _ = write!(out, "{:>8.3}", reports[0].profile.x[i]);
        for r in reports {
            let p = &r.profile;
            let _ = write!(
                out,
                "{:>24}",
                format!("{:.5e} ± {:.1e}", p.value[i], p.stderr[i])
            );
            if r.method.starts_with("jensen") {
                let _ = write!(out, "{:>12.4e}{:>12.4e}", p.directional[i], p.diffuse[i]);
            }
        }
        out.push('\n');
    }
    out
}

/// The config block of a report.
#[must_use]
pub fn config(plan: &ProfilePlan, parameters: Vec<(String, f64)>) -> ReportConfig {
    ReportConfig {
        sigma_s: plan.medium.sigma_s(),
        sigma_a: plan.medium.sigma_a(),
        g: plan.medium.g(),
        eta: plan.medium.eta(),
        resolution: plan.resolution,
        spp: plan.spp,
        seed: plan.seed,
        bins: plan.bins,
        parameters,
    }
}
