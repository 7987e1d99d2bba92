//! The hybrid's accuracy/speed frontier (method §9.8): every hand-off model at a range
//! of core depths, on E3's shadow edge (45°, η = 1 and η = 1.3), E4's wedge and E5's
//! bunny (thick and thin), scored against a converged pure-MC reference by its bias and
//! its time to a relative RMSE of 1 % and 5 % with the bias included.
//!
//! Error model: a render of N samples per pixel has, over the scored units u (profile
//! bins, or the lit pixels of an image), mean squared error B² + V/N relative to the
//! reference's mean, with B² the squared bias and V the variance of one sample. V comes
//! from the units' standard errors (profiles: the columns' own; images: two renders of
//! independent seeds, (a − b)²/4 per pixel), the reference's noise is removed the same
//! way, and B² = max(0, MSE − V/N − V_ref). The time to relative RMSE ε is then
//! (seconds per sample per pixel) · V/(ε² − B²), none where B ≥ ε.

use std::fmt::Write as _;

use plotters::style::RGBColor;
use serde::Serialize;

use super::bunny::e5_scene;
use super::events::ratio_medium;
use super::shadow::shadow_scene;
use super::wedge::wedge_scene;
use super::ExperimentError;
use crate::method::{Method, Placement};
use crate::output::plot::{Figure, Mark, Series};
use crate::parallel::Pool;
use crate::render::profile::column_profile;
use crate::render::{progress_bar, render, RenderSettings, Scene, Stop};

/// The frontier's sizes and sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontierPlan {
    /// Samples per pixel of each scored render.
    pub spp: u32,
    /// Samples per pixel of the MC reference (in two halves of independent seeds).
    pub reference_spp: u32,
    /// E3 and E4 width and height in pixels.
    pub profile_resolution: (u32, u32),
    /// E5's side in pixels.
    pub bunny_resolution: u32,
    /// The core depth factors swept for every model.
    pub core_depths: Vec<f32>,
}

impl FrontierPlan {
    /// `sss figures --quick`: about a minute on 2 cores.
    #[must_use]
    pub fn quick() -> Self {
        Self {
            spp: 64,
            reference_spp: 1024,
            profile_resolution: (96, 24),
            bunny_resolution: 48,
            core_depths: vec![1.0, 2.0, 3.0, 5.0, 8.0],
        }
    }

    /// `sss figures --full`.
    #[must_use]
    pub fn full() -> Self {
        Self {
            spp: 256,
            reference_spp: 4096,
            profile_resolution: (128, 64),
            bunny_resolution: 96,
            core_depths: vec![1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0],
        }
    }
}

/// The four hand-off models, in plot order: the paper's hybrid, the nearest placement,
/// and each with the diffusion exit.
pub const MODELS: [Method; 4] = [
    Method::Hybrid(Placement::Paper),
    Method::Hybrid(Placement::Nearest),
    Method::HybridDiffusionExit(Placement::Paper),
    Method::HybridDiffusionExit(Placement::Nearest),
];

/// The scenes, in report order.
pub const SCENES: [&str; 5] = [
    "e3-45deg-eta1",
    "e3-45deg-eta1.3",
    "e4-wedge",
    "e5-thick",
    "e5-thin",
];

/// One scored render.
#[derive(Clone, Debug, Serialize)]
pub struct FrontierPoint {
    /// The scene ([`SCENES`]).
    pub scene: String,
    /// The method's name (`mc` for the pure-MC row).
    pub method: String,
    /// The core depth factor k (0 for pure MC).
    pub core_depth: f32,
    /// Wall-clock seconds per sample per pixel.
    pub seconds_per_spp: f64,
    /// Mean scattering events per eye path.
    pub events: f64,
    /// The relative bias of the mean over the scored units (signed).
    pub mean_bias: f64,
    /// The relative RMS bias B over the units, the noise removed.
    pub bias: f64,
    /// The relative RMSE of one sample per pixel, sqrt(V).
    pub noise: f64,
    /// Seconds to a relative RMSE of 5 %, bias included (`None`: the bias exceeds it).
    pub seconds_to_5_percent: Option<f64>,
    /// Seconds to 1 %.
    pub seconds_to_1_percent: Option<f64>,
}

/// Per-unit values and their variances (of the mean at the render's spp).
struct Units {
    value: Vec<f64>,
    variance: Vec<f64>,
}

fn render_units(scene: &Scene, pool: &Pool, profile: bool, seeds: [u64; 2]) -> (Units, f64, f64) {
    let bar = progress_bar(0, "frontier", true);
    if profile {
        let mut s = scene.clone();
        s.settings.seed = seeds[0];
        let r = render(&s, pool, &bar, &Stop::never());
        let p = column_profile(&r.film, |j| j as f64);
        let variance = p.stderr.iter().map(|e| e * e).collect();
        let events = r.film.totals().mean_events();
        return (
            Units {
                value: p.value,
                variance,
            },
            r.seconds,
            events,
        );
    }
    let mut images = Vec::new();
    let (mut seconds, mut events) = (0.0, 0.0);
    for seed in seeds {
        let mut s = scene.clone();
        s.settings.seed = seed;
        let r = render(&s, pool, &bar, &Stop::never());
        seconds += r.seconds;
        events += r.film.totals().mean_events() / 2.0;
        images.push(r.film.image());
    }
    let (a, b) = (&images[0], &images[1]);
    let mut value = Vec::with_capacity(a.len() * 3);
    let mut variance = Vec::with_capacity(a.len() * 3);
    for (p, q) in a.iter().zip(b) {
        for k in 0..3 {
            let (x, y) = (f64::from(p[k]), f64::from(q[k]));
            value.push(0.5 * (x + y));
            variance.push(0.25 * (x - y) * (x - y));
        }
    }
    (Units { value, variance }, seconds, events)
}

/// Scores `m` (rendered at `spp` samples per pixel in `seconds`) against `reference`
/// over the units where the reference is above 1 % of its mean.
fn score(
    m: &Units,
    reference: &Units,
    spp: u32,
    seconds: f64,
) -> (f64, f64, f64, [Option<f64>; 2]) {
    let mean_ref = reference.value.iter().sum::<f64>() / reference.value.len().max(1) as f64;
    let (mut n, mut mse, mut var, mut var_ref, mut sum, mut sum_ref) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..reference.value.len() {
        if reference.value[i].is_nan() || reference.value[i] <= 0.01 * mean_ref {
            continue;
        }
        let d = m.value[i] - reference.value[i];
        n += 1.0;
        mse += d * d;
        var += m.variance[i];
        var_ref += reference.variance[i];
        sum += m.value[i];
        sum_ref += reference.value[i];
    }
    if n == 0.0 || sum_ref.is_nan() || sum_ref <= 0.0 {
        return (f64::NAN, f64::NAN, f64::NAN, [None, None]);
    }
    let scale = sum_ref / n;
    let (mse, var, var_ref) = (mse / n / (scale * scale), var / n, var_ref / n);
    let (var, var_ref) = (var / (scale * scale), var_ref / (scale * scale));
    let bias2 = (mse - var - var_ref).max(0.0);
    let per_sample = var * f64::from(spp);
    let per_spp = seconds / f64::from(spp);
    let time = |eps: f64| {
        (eps * eps > bias2 && per_sample.is_finite())
            .then(|| per_spp * per_sample / (eps * eps - bias2))
    };
    (
        sum / sum_ref - 1.0,
        bias2.sqrt(),
        per_sample.sqrt(),
        [time(0.05), time(0.01)],
    )
}

fn base_scene(name: &str, plan: &FrontierPlan) -> Result<(Scene, bool), ExperimentError> {
    let settings = RenderSettings {
        method: Method::MonteCarlo,
        spp: plan.spp,
        ..RenderSettings::default()
    };
    let res = plan.profile_resolution;
    Ok(match name {
        "e3-45deg-eta1" => (
            shadow_scene(ratio_medium(100.0, 0.0, 1.0)?, res, settings, 45.0, 5.0)
                .map_err(ExperimentError::Invalid)?,
            true,
        ),
        "e3-45deg-eta1.3" => (
            shadow_scene(ratio_medium(100.0, 0.0, 1.3)?, res, settings, 45.0, 5.0)
                .map_err(ExperimentError::Invalid)?,
            true,
        ),
        "e4-wedge" => (
            wedge_scene(ratio_medium(100.0, 0.0, 1.0)?, res, settings, 30.0, 6.0)
                .map_err(ExperimentError::Invalid)?,
            true,
        ),
        "e5-thick" | "e5-thin" => {
            let mut s = e5_scene(&name[3..], plan.bunny_resolution)?;
            s.settings.spp = plan.spp;
            (s, false)
        }
        other => {
            return Err(ExperimentError::Invalid(format!(
                "unknown frontier scene \"{other}\": expected one of {}",
                SCENES.join(", ")
            )))
        }
    })
}

/// Runs the frontier: per scene the reference, pure MC and every model at every core
/// depth. `note` is told what runs.
///
/// # Errors
/// [`ExperimentError`] if a scene cannot be built.
pub fn run(
    plan: &FrontierPlan,
    pool: &Pool,
    note: &dyn Fn(&str),
) -> Result<Vec<FrontierPoint>, ExperimentError> {
    let mut points = Vec::new();
    for name in SCENES {
        let (base, profile) = base_scene(name, plan)?;
        note(&format!("frontier {name}: reference"));
        let mut reference = base.clone();
        reference.settings.spp = plan.reference_spp / if profile { 1 } else { 2 };
        let (reference, _, _) = render_units(&reference, pool, profile, [9_000_001, 9_000_002]);
        let mut runs: Vec<(Method, Option<f32>)> = vec![(Method::MonteCarlo, None)];
        for model in MODELS {
            for &k in &plan.core_depths {
                runs.push((model, Some(k)));
            }
        }
        for (method, k) in runs {
            note(&format!(
                "frontier {name}: {} k = {}",
                method.name(),
                k.map_or("-".to_string(), |k| k.to_string())
            ));
            let mut scene = base.clone();
            scene.settings.method = method;
            scene.settings.core_depth = k;
            let spp = if profile { plan.spp } else { 2 * plan.spp };
            let (units, seconds, events) = render_units(&scene, pool, profile, [1, 2]);
            let (mean_bias, bias, noise, [to5, to1]) = score(&units, &reference, spp, seconds);
            points.push(FrontierPoint {
                scene: name.to_string(),
                method: method.name().to_string(),
                core_depth: k.unwrap_or(0.0),
                seconds_per_spp: seconds / f64::from(spp),
                events,
                mean_bias,
                bias,
                noise,
                seconds_to_5_percent: to5,
                seconds_to_1_percent: to1,
            });
        }
    }
    Ok(points)
}

fn color(method: &str) -> RGBColor {
    match method {
        "hybrid-paper" => RGBColor(214, 39, 40),
        "hybrid-nearest" => RGBColor(255, 127, 14),
        "hybrid-paper-diffusion" => RGBColor(148, 103, 189),
        "hybrid" => RGBColor(44, 160, 44),
        _ => RGBColor(31, 119, 180),
    }
}

/// The frontier plot of one scene: the RMS bias (%) against the mean scattering events
/// per eye path (the cost, free of the machine's timing noise; the table has the
/// seconds), one line per model through its core depths, and pure MC as a point.
#[must_use]
pub fn figure(points: &[FrontierPoint], scene: &str) -> Figure {
    let mut series = Vec::new();
    for method in ["mc"].into_iter().chain(MODELS.iter().map(|m| m.name())) {
        let mut pts: Vec<&FrontierPoint> = points
            .iter()
            .filter(|p| p.scene == scene && p.method == method)
            .collect();
        pts.sort_by(|a, b| a.core_depth.total_cmp(&b.core_depth));
        series.push(Series {
            label: if method == "mc" {
                "mc".to_string()
            } else {
                format!("{method} (k = {})", core_depth_list(&pts))
            },
            // |bias| floored at 0.01 % so that the log axis keeps a bias-free point.
            points: pts
                .iter()
                .map(|p| (p.events, (100.0 * p.bias).max(0.01)))
                .collect(),
            color: color(method),
            mark: if method == "mc" {
                Mark::Dots
            } else {
                Mark::LineDots
            },
        });
    }
    Figure {
        title: format!("accuracy/speed frontier: {scene}"),
        x_label: "scattering events per eye path".to_string(),
        y_label: "relative RMS bias (%)".to_string(),
        x_log: true,
        y_log: true,
        series,
        legend: plotters::chart::SeriesLabelPosition::UpperRight,
    }
}

fn core_depth_list(points: &[&FrontierPoint]) -> String {
    points
        .iter()
        .map(|p| p.core_depth.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The frontier as a markdown table per scene.
#[must_use]
pub fn markdown(points: &[FrontierPoint]) -> String {
    let mut s = String::new();
    let fmt = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.3}"));
    for scene in SCENES {
        let _ = writeln!(s, "\n#### {scene}\n");
        let _ = writeln!(
            s,
            "| method | k | events | s/spp | mean bias | RMS bias | noise | s to 5 % | s to 1 % |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        for p in points.iter().filter(|p| p.scene == scene) {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.4} | {:+.2} % | {:.2} % | {:.3} | {} | {} |",
                p.method,
                if p.method == "mc" {
                    "-".to_string()
                } else {
                    p.core_depth.to_string()
                },
                p.events,
                p.seconds_per_spp,
                100.0 * p.mean_bias,
                100.0 * p.bias,
                p.noise,
                fmt(p.seconds_to_5_percent),
                fmt(p.seconds_to_1_percent)
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_score_separates_bias_from_noise() {
        // Units with a 3 % bias and known noise: the score finds both.
        let n = 20_000;
        let reference = Units {
            value: vec![1.0; n],
            variance: vec![0.0; n],
        };
        let mut rng = 12345_u64;
        let mut normal = || {
            // Box–Muller from a 64-bit LCG: reproducible and good enough for a test.
            let mut u = || {
                rng = rng
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                ((rng >> 11) as f64 + 0.5) / (1u64 << 53) as f64
            };
            let (a, b) = (u(), u());
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        };
        let sd = 0.1; // of the mean at 16 spp
        let m = Units {
            value: (0..n).map(|_| 1.03 + sd * normal()).collect(),
            variance: vec![sd * sd; n],
        };
        let (mean_bias, bias, noise, [to5, to1]) = score(&m, &reference, 16, 2.0);
        assert!((mean_bias - 0.03).abs() < 0.003, "{mean_bias}");
        assert!((bias - 0.03).abs() < 0.003, "{bias}");
        assert!((noise - sd * 4.0).abs() < 1e-12, "{noise}");
        // 5 %: (2/16 s) · 0.16 / (0.0025 − 0.0009) = 12.5 s; 1 % is below the bias.
        assert!((to5.unwrap() - 12.5).abs() < 1.5, "{to5:?}");
        assert_eq!(to1, None);
    }
}
