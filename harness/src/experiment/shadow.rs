//! E3, the shadow edge (the paper's Fig. 5b and 7). A half-space lit by a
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

use std::fmt::Write as _;

use plotters::chart::SeriesLabelPosition;
use serde::Serialize;
use sss_kernel::{Medium, Vec3};

use super::profiles::{
    config, method_reports, profile_series, run_methods, table, MethodReport, MethodRun,
    ProfilePlan, ReportConfig,
};
use super::ExperimentError;
use crate::method::{Method, Placement, SingleScatter};
use crate::output::plot::Figure;
use crate::parallel::Pool;
use crate::render::geometry::SceneSurface;
use crate::render::profile::{jump_at, Estimate, Profile};
use crate::render::{
    Camera, Gloss, Light, Lights, Material, Occluder, Projection, RenderSettings, Scene,
};

/// E3's own parameters beside the shared ones.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowPlan {
    /// The medium, image, methods and bins.
    pub common: ProfilePlan,
    /// The light's angle from the surface normal in degrees, toward the lit side, in
    /// [0, 85).
    pub light_angle_deg: f64,
    /// The field of view across the edge in ℓ (> 0).
    pub field: f64,
}

/// E3 done: the scene, each method's render, and the report.
#[derive(Clone, Debug)]
pub struct ShadowRun {
    /// The scene rendered (its settings' method is the last run's).
    pub scene: Scene,
    /// Each method's render and profiles.
    pub runs: Vec<MethodRun>,
    /// The report (the JSON `sss shadow --json` prints).
    pub report: ShadowReport,
}

/// Renders E3 by every method of the plan on `pool`.
///
/// # Errors
/// [`ExperimentError::Invalid`] for a light angle or field outside its range.
pub fn run(plan: &ShadowPlan, pool: &Pool, quiet: bool) -> Result<ShadowRun, ExperimentError> {
    let c = &plan.common;
    let scene = shadow_scene(
        c.medium,
        c.resolution,
        c.settings(),
        plan.light_angle_deg,
        plan.field,
    )
    .map_err(ExperimentError::Invalid)?;
    let field = plan.field;
    let w = f64::from(c.resolution.0);
    let x_of = move |j: usize| -field / 2.0 + (j as f64 + 0.5) * field / w;
    let runs = run_methods(&scene, &c.methods, pool, quiet, c.bins, &x_of);
    let report = shadow_report(plan, &runs);
    Ok(ShadowRun {
        scene,
        runs,
        report,
    })
}

impl ShadowReport {
    /// The readable table: per method, the profile, and the jumps across the edge.
    #[must_use]
    pub fn table(&self, plan: &ShadowPlan) -> String {
        let c = &plan.common;
        let mut t = table(
            &format!(
                "E3 shadow edge: half-space, sigma_s/sigma_a = {}, g = {}, eta = {}, light at {} deg, {}x{} pixels, {} spp; x across the edge in mean free paths (shadow at x < 0)",
                c.ratio, c.g, c.eta, plan.light_angle_deg, c.resolution.0, c.resolution.1, c.spp
            ),
            "x",
            &self.methods,
        );
        let _ = writeln!(
            t,
            "\njump across the edge (line fits to the columns within {JUMP_SPAN} of it on each side, extrapolated to x = 0):"
        );
        for (name, j) in &self.jumps {
            let _ = writeln!(t, "{name:>16}  {:+.4e} ± {:.1e}", j.value, j.stderr);
        }
        t
    }

    /// The profiles plot (Fig. 5b).
    #[must_use]
    pub fn figure(&self, plan: &ShadowPlan) -> Figure {
        let c = &plan.common;
        Figure {
            title: format!(
                "E3 shadow edge (Fig. 5b): sigma_s/sigma_a = {}, eta = {}",
                c.ratio, c.eta
            ),
            x_label: "distance across the shadow edge (mean free paths)".into(),
            y_label: "mean pixel value (radiance)".into(),
            x_log: false,
            y_log: false,
            series: profile_series(&self.methods, 1.0),
            legend: SeriesLabelPosition::UpperLeft,
        }
    }
}

/// E3's default size: 128 x 64 pixels at 32 samples per pixel.
pub const SHADOW_DEFAULT: (u32, u32, u32) = (128, 64, 32);

/// E3's default methods.
pub const SHADOW_METHODS: [Method; 6] = [
    Method::MonteCarlo,
    Method::HYBRID,
    Method::Hybrid(Placement::Paper),
    Method::Hybrid(Placement::Nearest),
    Method::Jensen(SingleScatter::Connected),
    Method::Jensen(SingleScatter::AtEntry),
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
    pub config: ReportConfig,
    /// Per method.
    pub methods: Vec<MethodReport>,
    /// The jump across the edge (x = 0) of each method's profile, and of Jensen's two
    /// terms apart.
    pub jumps: Vec<(String, Estimate)>,
}

/// The E3 report from the runs.
#[must_use]
pub fn shadow_report(plan: &ShadowPlan, runs: &[MethodRun]) -> ShadowReport {
    let methods = method_reports(runs, &|_, _| true);
    let mut jumps = Vec::new();
    for run in runs {
        let p = &run.columns;
        let label = run.method.name().to_string();
        let k = jump_columns(p);
        jumps.push((label.clone(), jump_at(&p.x, &p.value, &p.stderr, 0.0, k)));
        if matches!(run.method, Method::Jensen(_)) {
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
            &plan.common,
            vec![
                ("light_angle_deg".into(), plan.light_angle_deg),
                ("field".into(), plan.field),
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
