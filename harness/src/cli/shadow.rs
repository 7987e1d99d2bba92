//! `sss shadow`: E3, the shadow edge (the paper's Fig. 5b and 7). A half-space lit by a
//! point light, a long opaque shade casting a straight shadow edge across the field; an
//! orthographic camera looks straight down with a field of view of 5ℓ across the edge;
//! the profile of pixel values averaged along the edge against the distance across it,
//! by pure MC, hybrid (both placements) and Jensen (with S⁽¹⁾ and S_d apart).
//!
//! **Geometry (Choice).** Lengths in ℓ = 1/σt (σt = 1). The medium is z ≤ 0; the point
//! light is at distance 100 from the origin, tilted by `--light-angle` (default 45°)
//! from the normal toward +x, with intensity 100² W/sr (perpendicular irradiance 1 at the
//! origin); the shade is the half-plane z = 5 covering x below the point where the line
//! from the light to the origin crosses it, so the shadow edge on the surface is the
//! line x = 0 (shadow at x < 0). The camera's image spans x ∈ [−2.5, 2.5] across the
//! edge (columns) and the same length along it (rows, scaled by the aspect ratio). With
//! an oblique light the single-scattering term of an interior point is lit or shadowed by
//! where its own straight line to the light crosses the shade, so exact single scattering
//! is continuous across the edge (with a kink); the paper's Jensen discontinuity is
//! measured by [`jump_at`] for every method.
//!
//! The options shared with `sss wedge` are [`ExperimentArgs`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use plotters::style::RGBColor;
use serde::Serialize;
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::{Medium, Vec3};

use super::{at_least_one, check_ratio, check_threads, narrow, CliError};
use crate::experiment::events::ratio_medium;
use crate::output::exr::write_exr;
use crate::output::image::{auto_exposure, write_png, write_scalar_png, RgbImage};
use crate::output::plot::{self, Figure, Mark, Series};
use crate::render::experiment::{agreement, run_methods, Agreement, MethodRun};
use crate::render::geometry::SceneSurface;
use crate::render::profile::{jump_at, Estimate, Profile};
use crate::render::{
    Camera, Gloss, Light, Lights, Material, Occluder, Pool, Projection, RenderMethod,
    RenderSettings, Scene, SingleScatter,
};

/// A method of the experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodName {
    /// Pure Monte Carlo.
    Mc,
    /// Hybrid, the paper's source placement.
    HybridPaper,
    /// Hybrid, the nearest-point placement.
    HybridNearest,
    /// Jensen et al. 2001 (S⁽¹⁾ + S_d), S⁽¹⁾ connected to the light per sample point
    /// (SPEC §5).
    Jensen,
    /// Jensen with S⁽¹⁾'s light taken at the entry point x_o (the BRDF-style shortcut).
    JensenAtEntry,
}

impl From<MethodName> for RenderMethod {
    fn from(m: MethodName) -> Self {
        match m {
            MethodName::Mc => Self::MonteCarlo,
            MethodName::HybridPaper => Self::Hybrid(SourcePlacement::Paper),
            MethodName::HybridNearest => Self::Hybrid(SourcePlacement::Nearest),
            MethodName::Jensen => Self::Jensen(SingleScatter::Connected),
            MethodName::JensenAtEntry => Self::Jensen(SingleScatter::AtEntry),
        }
    }
}

/// The options `sss shadow` and `sss wedge` share.
#[derive(Clone, Debug, Args)]
pub struct ExperimentArgs {
    /// Image width in pixels (the profile's columns).
    #[arg(long, allow_negative_numbers = true)]
    pub width: Option<u32>,
    /// Image height in pixels (averaged along the edge).
    #[arg(long, allow_negative_numbers = true)]
    pub height: Option<u32>,
    /// Samples per pixel.
    #[arg(long, allow_negative_numbers = true)]
    pub spp: Option<u32>,
    /// The paper's size: 256 x 256 pixels at 100 samples per pixel (slow: minutes per
    /// method); --width, --height and --spp still override it.
    #[arg(long)]
    pub full: bool,
    /// Seed (sample k of pixel p draws from stream (seed, k * pixels + p)).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// σs/σa with σt = 1.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub ratio: f64,
    /// Henyey-Greenstein g.
    #[arg(long = "g", default_value_t = 0.0, allow_negative_numbers = true)]
    pub g: f64,
    /// Relative index of refraction η.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub eta: f64,
    /// Methods, comma-separated (default: mc, hybrid-paper, hybrid-nearest, jensen, and
    /// for `sss shadow` also jensen-at-entry).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub methods: Option<Vec<MethodName>>,
    /// Profile bins (columns are pooled; at least the column count keeps every column).
    #[arg(long, default_value_t = 32, allow_negative_numbers = true)]
    pub bins: usize,
    /// Print JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the profiles as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Also plot the profiles to this .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Also write each method's image (EXR and PNG) and diagnostics to this directory.
    #[arg(long, value_name = "DIR")]
    pub images: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Most scattering events per eye path.
    #[arg(long, default_value_t = 100_000, allow_negative_numbers = true)]
    pub max_events: u32,
}

/// The validated common options.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentPlan {
    /// The medium (σt = 1).
    pub medium: Medium,
    /// Width, height in pixels.
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub spp: u32,
    /// Methods in order.
    pub methods: Vec<RenderMethod>,
    /// Profile bins.
    pub bins: usize,
}

impl ExperimentArgs {
    /// Validates the common options with the experiment's default size.
    ///
    /// # Errors
    /// [`CliError::Input`] naming the first bad value.
    pub fn plan(
        &self,
        default: (u32, u32, u32),
        default_methods: &[MethodName],
    ) -> Result<ExperimentPlan, CliError> {
        let (dw, dh, ds) = if self.full { (256, 256, 100) } else { default };
        let (w, h, spp) = (
            self.width.unwrap_or(dw),
            self.height.unwrap_or(dh),
            self.spp.unwrap_or(ds),
        );
        for (name, v) in [("width", w), ("height", h)] {
            if !(1..=16384).contains(&v) {
                return Err(CliError::Input(format!(
                    "invalid {name} = {v}: expected an integer from 1 to 16384"
                )));
            }
        }
        at_least_one("spp", u64::from(spp))?;
        at_least_one("max-events", u64::from(self.max_events))?;
        at_least_one("bins", self.bins as u64)?;
        check_threads(self.threads)?;
        check_ratio(self.ratio)?;
        let names = self.methods.as_deref().unwrap_or(default_methods);
        if names.is_empty() {
            return Err(CliError::Input(
                "invalid methods = (none): expected at least one of mc, hybrid-paper, hybrid-nearest, jensen".into(),
            ));
        }
        if let Some(path) = &self.plot {
            plot::format_of(path).map_err(CliError::Input)?;
        }
        let medium = ratio_medium(self.ratio, narrow("g", self.g)?, narrow("eta", self.eta)?)?;
        let mut methods: Vec<RenderMethod> = Vec::new();
        for m in names {
            let m = RenderMethod::from(*m);
            if !methods.contains(&m) {
                methods.push(m);
            }
        }
        Ok(ExperimentPlan {
            medium,
            resolution: (w, h),
            spp,
            methods,
            bins: self.bins,
        })
    }
}

/// Options of `sss shadow`.
#[derive(Clone, Debug, Args)]
pub struct ShadowArgs {
    /// The light's angle from the surface normal in degrees, toward the lit side (0: the
    /// light is straight above the edge).
    #[arg(long, default_value_t = 45.0, allow_negative_numbers = true)]
    pub light_angle: f64,
    /// The field of view across the edge in ℓ.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub field: f64,
    /// The common options.
    #[command(flatten)]
    pub common: ExperimentArgs,
}

/// E3's default size: 128 x 64 pixels at 32 samples per pixel.
pub const SHADOW_DEFAULT: (u32, u32, u32) = (128, 64, 32);

/// E3's default methods.
pub const SHADOW_METHODS: [MethodName; 5] = [
    MethodName::Mc,
    MethodName::HybridPaper,
    MethodName::HybridNearest,
    MethodName::Jensen,
    MethodName::JensenAtEntry,
];

/// The E3 scene (module docs) for `medium` at `resolution`, `spp` and `seed`.
///
/// # Errors
/// A one-line message for a field or angle outside its range.
pub fn shadow_scene(
    medium: Medium,
    resolution: (u32, u32),
    settings: RenderSettings,
    light_angle_deg: f64,
    field: f64,
) -> Result<Scene, String> {
    if !(light_angle_deg.is_finite() && (0.0..85.0).contains(&light_angle_deg)) {
        return Err(format!(
            "invalid light-angle = {light_angle_deg}: expected degrees from 0 to below 85"
        ));
    }
    if !(field.is_finite() && field > 0.0 && field <= 1e6) {
        return Err(format!(
            "invalid field = {field}: expected a length > 0 (in mean free paths)"
        ));
    }
    let theta = light_angle_deg.to_radians();
    let distance = 100.0_f64;
    let light = Vec3::new(
        (distance * theta.sin()) as f32,
        0.0,
        (distance * theta.cos()) as f32,
    );
    let shade_height = 5.0_f64;
    let edge_x = (shade_height * theta.tan()) as f32;
    let camera = Camera::new(
        Vec3::new(0.0, 0.0, 10.0),
        Vec3::NEG_Z,
        Vec3::Y,
        Projection::Orthographic {
            width: field as f32,
        },
        resolution.0,
        resolution.1,
    )
    .ok_or("the camera frame is degenerate")?;
    Ok(Scene {
        name: "shadow".to_string(),
        camera,
        lights: Lights {
            lights: vec![Light::Point {
                position: light,
                intensity: [(distance * distance) as f32; 3],
            }],
            occluders: vec![Occluder::HalfPlane {
                origin: Vec3::new(edge_x, 0.0, shade_height as f32),
                normal: Vec3::Z,
                inward: Vec3::NEG_X,
            }],
        },
        surface: SceneSurface::HalfSpace(sss_kernel::geometry::HalfSpace),
        material: Material::grey(medium, Gloss::default()),
        settings,
    })
}

/// What `sss shadow` measured.
#[derive(Clone, Debug, Serialize)]
pub struct ShadowReport {
    /// "E3".
    pub experiment: &'static str,
    /// The setup.
    pub config: ExperimentConfig,
    /// Per method.
    pub methods: Vec<MethodReport>,
    /// The jump across the edge (x = 0) of each method's profile, and of Jensen's two
    /// terms apart.
    pub jumps: Vec<(String, Estimate)>,
}

/// The setup, for the reports.
#[derive(Clone, Debug, Serialize)]
pub struct ExperimentConfig {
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
    let mc = runs.iter().find(|r| r.method == RenderMethod::MonteCarlo);
    runs.iter()
        .map(|run| {
            let totals = run.film.totals();
            MethodReport {
                method: run.method.label(),
                seconds: run.seconds,
                mean_events: totals.mean_events(),
                k_ud: totals.k_ud(),
                truncated: totals.truncated,
                profile: run.profile.clone(),
                agreement_vs_mc: match mc {
                    Some(mc) if run.method != RenderMethod::MonteCarlo => {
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
) -> Result<(), String> {
    let images: Vec<RgbImage> = runs
        .iter()
        .map(|r| RgbImage::new(r.film.width, r.film.height, r.film.image()))
        .collect();
    let exposure = runs
        .iter()
        .position(|r| r.method == RenderMethod::MonteCarlo)
        .map_or_else(|| auto_exposure(&images[0]), |i| auto_exposure(&images[i]));
    for (run, image) in runs.iter().zip(&images) {
        let stem = format!("{prefix}-{}", run.method.label());
        let attrs = vec![
            ("sss.scene".to_string(), scene.name.clone()),
            ("sss.method".to_string(), run.method.label()),
            ("sss.seed".to_string(), run.film.seed.to_string()),
            (
                "sss.spp".to_string(),
                run.film.samples_per_pixel().to_string(),
            ),
        ];
        write_exr(&dir.join(format!("{stem}.exr")), image, &attrs)?;
        write_png(&dir.join(format!("{stem}.png")), image, exposure)?;
        if !matches!(run.method, RenderMethod::Jensen(_)) {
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
        if matches!(run.method, RenderMethod::Hybrid(_)) {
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

/// `sss shadow`.
///
/// # Errors
/// [`CliError::Input`] for bad options (before any work), [`CliError::Failure`] if an
/// output cannot be written.
pub fn run(args: &ShadowArgs) -> Result<(), CliError> {
    let c = &args.common;
    let plan = c.plan(SHADOW_DEFAULT, &SHADOW_METHODS)?;
    let settings = RenderSettings {
        method: RenderMethod::MonteCarlo,
        spp: plan.spp,
        seed: c.seed,
        max_events: c.max_events,
        ..RenderSettings::default()
    };
    let scene = shadow_scene(
        plan.medium,
        plan.resolution,
        settings,
        args.light_angle,
        args.field,
    )
    .map_err(CliError::Input)?;
    let pool = Pool::new(c.threads).map_err(CliError::Failure)?;
    let field = args.field;
    let w = f64::from(plan.resolution.0);
    let x_of = move |j: usize| -field / 2.0 + (j as f64 + 0.5) * field / w;
    let runs = run_methods(&scene, &plan.methods, &pool, c.quiet, plan.bins, &x_of);
    let report = shadow_report(&plan, c.seed, args, &runs);
    emit(c, &report.methods, "x", &report, || {
        let mut t = table(
            &format!(
                "E3 shadow edge: half-space, sigma_s/sigma_a = {}, g = {}, eta = {}, light at {} deg, {}x{} pixels, {} spp; x across the edge in mean free paths (shadow at x < 0)",
                c.ratio, c.g, c.eta, args.light_angle, plan.resolution.0, plan.resolution.1, plan.spp
            ),
            "x",
            &report.methods,
        );
        let _ = writeln!(
            t,
            "\njump across the edge (line fits to the columns within {JUMP_SPAN} of it on each side, extrapolated to x = 0):"
        );
        for (name, j) in &report.jumps {
            let _ = writeln!(t, "{name:>16}  {:+.4e} ± {:.1e}", j.value, j.stderr);
        }
        t
    })?;
    if let Some(path) = &c.plot {
        let figure = Figure {
            title: format!(
                "E3 shadow edge (Fig. 5b): sigma_s/sigma_a = {}, eta = {}",
                c.ratio, c.eta
            ),
            x_label: "distance across the shadow edge (mean free paths)".into(),
            y_label: "mean pixel value (radiance)".into(),
            x_log: false,
            y_log: false,
            series: profile_series(&report.methods, 1.0),
            legend: plotters::chart::SeriesLabelPosition::UpperLeft,
        };
        plot::save(path, &figure).map_err(CliError::Failure)?;
    }
    if let Some(dir) = &c.images {
        write_images(dir, "shadow", &scene, &runs).map_err(CliError::Failure)?;
    }
    Ok(())
}

/// The E3 report from the runs.
#[must_use]
pub fn shadow_report(
    plan: &ExperimentPlan,
    seed: u64,
    args: &ShadowArgs,
    runs: &[MethodRun],
) -> ShadowReport {
    let methods = method_reports(runs, &|_, _| true);
    let mut jumps = Vec::new();
    for run in runs {
        let p = &run.columns;
        let label = run.method.label();
        let k = jump_columns(p);
        jumps.push((label.clone(), jump_at(&p.x, &p.value, &p.stderr, 0.0, k)));
        if matches!(run.method, RenderMethod::Jensen(_)) {
            // The terms' own errors are not kept apart; the total's stand in for them.
            jumps.push((
                format!("{label} S1"),
                jump_at(&p.x, &p.directional, &p.stderr, 0.0, k),
            ));
            jumps.push((
                format!("{label} Sd"),
                jump_at(&p.x, &p.diffuse, &p.stderr, 0.0, k),
            ));
        }
    }
    ShadowReport {
        experiment: "E3",
        config: config(
            plan,
            seed,
            vec![
                ("light_angle_deg".into(), args.light_angle),
                ("field".into(), args.field),
            ],
        ),
        methods,
        jumps,
    }
}

/// The span of the line fits of [`jump_at`] on each side of the edge, in ℓ.
pub const JUMP_SPAN: f64 = 0.25;

/// The columns on each side that [`JUMP_SPAN`] covers (at least 3).
#[must_use]
pub fn jump_columns(p: &Profile) -> usize {
    if p.x.len() < 2 {
        return 3;
    }
    let dx = (p.x[1] - p.x[0]).abs();
    ((JUMP_SPAN / dx).round() as usize).max(3)
}

/// The config block of a report.
#[must_use]
pub fn config(
    plan: &ExperimentPlan,
    seed: u64,
    parameters: Vec<(String, f64)>,
) -> ExperimentConfig {
    ExperimentConfig {
        sigma_s: plan.medium.sigma_s(),
        sigma_a: plan.medium.sigma_a(),
        g: plan.medium.g(),
        eta: plan.medium.eta(),
        resolution: plan.resolution,
        spp: plan.spp,
        seed,
        bins: plan.bins,
        parameters,
    }
}

/// Prints the JSON or the table, and writes the CSV.
///
/// # Errors
/// [`CliError::Failure`] if the JSON cannot be formatted or the CSV written.
pub fn emit<T: Serialize>(
    c: &ExperimentArgs,
    reports: &[MethodReport],
    x_name: &str,
    report: &T,
    table: impl FnOnce() -> String,
) -> Result<(), CliError> {
    if c.json {
        let text = serde_json::to_string(report)
            .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", table());
    }
    if let Some(path) = &c.csv {
        crate::output::create_parent(path).map_err(CliError::Failure)?;
        std::fs::write(path, profiles_csv(x_name, reports))
            .map_err(|e| CliError::Failure(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(())
}
