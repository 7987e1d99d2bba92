//! E4, light transmitted through a wedge of medium (the paper's Fig. 5c, 6b
//! and 8): the profile across the wedge by pure MC, hybrid (both placements) and Jensen
//! (with S⁽¹⁾ and S_d apart), and the mean number of events against the normalised
//! thickness.
//!
//! **Geometry (Choice).** Lengths in ℓ = 1/σt. The kernel's [`Wedge`] of opening angle Φ
//! (`--angle`, default 30°): top face z = 0, edge along y at x = 0, thickness x·tan Φ
//! below the top face. The camera is orthographic, straight down onto the top face; its
//! image spans x ∈ [0, T/tan Φ] (columns), so the thickness grows linearly from 0 at the
//! left edge to T (`--max-thickness`, default 6ℓ) at the right. The light is directional,
//! at normal incidence on the tilted (lower) face with irradiance 1: light on one face,
//! camera on the other. Profiles are reported against the thickness t and the normalised
//! thickness t/T.
//!
//! The thin and thick ends are the first and last tenth of the field; Jensen's ratio to
//! MC there is the ratio of the profile means over those bins.

use std::fmt::Write as _;

use plotters::chart::SeriesLabelPosition;
use serde::Serialize;
use sss_kernel::geometry::Wedge;
use sss_kernel::{Medium, Vec3};

use super::profiles::{
    config, method_colour, method_reports, profile_series, run_methods, table, MethodReport,
    MethodRun, ProfilePlan, ReportConfig,
};
use super::ExperimentError;
use crate::method::{Method, Placement, SingleScatter};
use crate::output::plot::{Figure, Mark, Series};
use crate::parallel::Pool;
use crate::render::geometry::SceneSurface;
use crate::render::profile::Profile;
use crate::render::{Camera, Gloss, Light, Lights, Material, Projection, RenderSettings, Scene};

/// E4's own parameters beside the shared ones.
#[derive(Clone, Debug, PartialEq)]
pub struct WedgePlan {
    /// The medium, image, methods and bins.
    pub common: ProfilePlan,
    /// The wedge's opening angle in degrees, in (0, 90).
    pub angle_deg: f64,
    /// The thickness at the right edge of the field, in ℓ (> 0).
    pub max_thickness: f64,
}

/// E4 done: the scene, each method's render, and the report.
#[derive(Clone, Debug)]
pub struct WedgeRun {
    /// The scene rendered.
    pub scene: Scene,
    /// Each method's render and profiles.
    pub runs: Vec<MethodRun>,
    /// The report (the JSON `sss wedge --json` prints).
    pub report: WedgeReport,
}

/// Renders E4 by every method of the plan on `pool`.
///
/// # Errors
/// [`ExperimentError::Invalid`] for an angle or thickness outside its range.
pub fn run(plan: &WedgePlan, pool: &Pool, quiet: bool) -> Result<WedgeRun, ExperimentError> {
    let c = &plan.common;
    let scene = wedge_scene(
        c.medium,
        c.resolution,
        c.settings(),
        plan.angle_deg,
        plan.max_thickness,
    )
    .map_err(ExperimentError::Invalid)?;
    let (t, w) = (plan.max_thickness, f64::from(c.resolution.0));
    // Profiles against the thickness below the column centre.
    let thickness = move |j: usize| (j as f64 + 0.5) * t / w;
    let runs = run_methods(&scene, &c.methods, pool, quiet, c.bins, &thickness);
    let report = wedge_report(plan, &runs);
    Ok(WedgeRun {
        scene,
        runs,
        report,
    })
}

impl WedgeReport {
    /// The readable table: per method, the profile, and the ratios at the two ends.
    #[must_use]
    pub fn table(&self, plan: &WedgePlan) -> String {
        let c = &plan.common;
        let mut out = table(
            &format!(
                "E4 wedge: opening angle {} deg, thickness 0 to {} mean free paths across the field, sigma_s/sigma_a = {}, g = {}, eta = {}, {}x{} pixels, {} spp; light on the tilted face, camera on the top face (transmission)",
                plan.angle_deg, plan.max_thickness, c.ratio, c.g, c.eta, c.resolution.0, c.resolution.1, c.spp
            ),
            "t",
            &self.methods,
        );
        let _ = writeln!(
            out,
            "\nratio to mc at the thin end (first tenth) and the thick end (last tenth):"
        );
        for e in &self.ends {
            let _ = writeln!(
                out,
                "{:>16}  thin {:.3} ± {:.3}   thick {:.3} ± {:.3}",
                e.method, e.thin_end, e.thin_end_stderr, e.thick_end, e.thick_end_stderr
            );
        }
        out
    }

    /// The transmission plot (Fig. 5c) and the events plot (Fig. 6b).
    #[must_use]
    pub fn figures(&self, plan: &WedgePlan) -> (Figure, Figure) {
        let c = &plan.common;
        let t = plan.max_thickness;
        let profiles = Figure {
            title: format!(
                "E4 wedge (Fig. 5c): transmission, sigma_s/sigma_a = {}, eta = {}",
                c.ratio, c.eta
            ),
            x_label: "wedge thickness (mean free paths)".into(),
            y_label: "mean pixel value (radiance)".into(),
            x_log: false,
            y_log: false,
            series: profile_series(&self.methods, 1.0),
            legend: SeriesLabelPosition::UpperRight,
        };
        let events = Figure {
            title: "E4 wedge (Fig. 6b): mean scattering events per eye path".into(),
            x_label: "normalised thickness".into(),
            y_label: "events per path".into(),
            x_log: false,
            y_log: false,
            series: self
                .methods
                .iter()
                .filter(|r| !r.method.starts_with("jensen"))
                .map(|r| Series {
                    label: r.method.clone(),
                    points: r
                        .profile
                        .x
                        .iter()
                        .map(|&x| x / t)
                        .zip(r.profile.events.iter().copied())
                        .collect(),
                    color: method_colour(&r.method),
                    mark: Mark::LineDots,
                })
                .collect(),
            legend: SeriesLabelPosition::UpperLeft,
        };
        (profiles, events)
    }
}

/// E4's default size: 128 x 32 pixels at 64 samples per pixel.
pub const WEDGE_DEFAULT: (u32, u32, u32) = (128, 32, 64);

/// E4's default methods.
pub const WEDGE_METHODS: [Method; 5] = [
    Method::MonteCarlo,
    Method::HYBRID,
    Method::Hybrid(Placement::Paper),
    Method::Hybrid(Placement::Nearest),
    Method::Jensen(SingleScatter::Connected),
];

/// The E4 scene (module docs).
///
/// # Errors
/// A one-line message for an angle or thickness outside its range.
pub fn wedge_scene(
    medium: Medium,
    resolution: (u32, u32),
    settings: RenderSettings,
    angle_deg: f64,
    max_thickness: f64,
) -> Result<Scene, String> {
    if !(angle_deg.is_finite() && angle_deg > 0.0 && angle_deg < 90.0) {
        return Err(format!(
            "invalid angle = {angle_deg}: expected degrees strictly between 0 and 90"
        ));
    }
    if !(max_thickness.is_finite() && max_thickness > 0.0 && max_thickness <= 1e6) {
        return Err(format!(
            "invalid max-thickness = {max_thickness}: expected a length > 0 (in mean free paths)"
        ));
    }
    let phi = angle_deg.to_radians();
    let wedge = Wedge::new(phi as f32).map_err(|e| e.to_string())?;
    let field = max_thickness / phi.tan();
    let camera = Camera::new(
        Vec3::new((field / 2.0) as f32, 0.0, 10.0),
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
        name: "wedge".to_string(),
        camera,
        lights: Lights {
            lights: vec![Light::Directional {
                direction: Vec3::new(phi.sin() as f32, 0.0, phi.cos() as f32),
                irradiance: [1.0; 3],
            }],
            occluders: vec![],
        },
        surface: SceneSurface::Wedge(wedge),
        material: Material::grey(medium, Gloss::default()),
        settings,
    })
}

/// Jensen's (or any method's) ratio to MC at the two ends of the wedge.
#[derive(Clone, Debug, Serialize)]
pub struct EndRatios {
    /// The method.
    pub method: String,
    /// mean(method) / mean(MC) over the thinnest tenth of the field.
    pub thin_end: f64,
    /// Its standard error.
    pub thin_end_stderr: f64,
    /// mean(method) / mean(MC) over the thickest tenth.
    pub thick_end: f64,
    /// Its standard error.
    pub thick_end_stderr: f64,
}

/// What `sss wedge` measured.
#[derive(Clone, Debug, Serialize)]
pub struct WedgeReport {
    /// "E4".
    pub experiment: &'static str,
    /// The setup.
    pub config: ReportConfig,
    /// Per method (profile x = thickness in ℓ).
    pub methods: Vec<MethodReport>,
    /// Each method's ratio to MC at the thin and thick ends.
    pub ends: Vec<EndRatios>,
}

/// The ratio of the means of `a` and `b` over `range` of the columns, with its error.
fn end_ratio(a: &Profile, b: &Profile, range: std::ops::Range<usize>) -> (f64, f64) {
    let n = range.len().max(1) as f64;
    let ma = a.value[range.clone()].iter().sum::<f64>() / n;
    let mb = b.value[range.clone()].iter().sum::<f64>() / n;
    let sa = a.stderr[range.clone()]
        .iter()
        .map(|s| s * s)
        .sum::<f64>()
        .sqrt()
        / n;
    let sb = b.stderr[range].iter().map(|s| s * s).sum::<f64>().sqrt() / n;
    if mb > 0.0 && ma > 0.0 {
        let ratio = ma / mb;
        (
            ratio,
            ratio * ((sa / ma).powi(2) + (sb / mb).powi(2)).sqrt(),
        )
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// The E4 report from the runs.
#[must_use]
pub fn wedge_report(plan: &WedgePlan, runs: &[MethodRun]) -> WedgeReport {
    let methods = method_reports(runs, &|_, mc| mc > 0.0);
    let mut ends = Vec::new();
    if let Some(mc) = runs.iter().find(|r| r.method == Method::MonteCarlo) {
        let w = mc.columns.x.len();
        let tenth = (w / 10).max(1);
        for run in runs.iter().filter(|r| r.method != Method::MonteCarlo) {
            let (thin, thin_se) = end_ratio(&run.columns, &mc.columns, 0..tenth);
            let (thick, thick_se) = end_ratio(&run.columns, &mc.columns, w - tenth..w);
            ends.push(EndRatios {
                method: run.method.name().to_string(),
                thin_end: thin,
                thin_end_stderr: thin_se,
                thick_end: thick,
                thick_end_stderr: thick_se,
            });
        }
    }
    WedgeReport {
        experiment: "E4",
        config: config(
            &plan.common,
            vec![
                ("angle_deg".into(), plan.angle_deg),
                ("max_thickness".into(), plan.max_thickness),
            ],
        ),
        methods,
        ends,
    }
}

/// The events plot's file: `NAME-events.EXT` beside `--plot NAME.EXT`.
#[must_use]
pub fn events_path(plot: &std::path::Path) -> std::path::PathBuf {
    let stem = plot.file_stem().and_then(|s| s.to_str()).unwrap_or("wedge");
    let ext = plot.extension().and_then(|s| s.to_str()).unwrap_or("png");
    plot.with_file_name(format!("{stem}-events.{ext}"))
}
