//! E5 (method §9): the built-in bunny, thick (σt = 10) and thin (σt = 1), rendered by
//! MC, hybrid and Jensen at equal samples per pixel and scored against a higher-spp MC
//! reference rendered in the same run; and each method's error against time in 1-spp
//! passes (the time to equal error).

use std::path::Path;

use serde::Serialize;

use super::ExperimentError;
use crate::method::{Method, SingleScatter};
use crate::output::image::{write_png, RgbImage};
use crate::parallel::Pool;
use crate::render::{self, Scene, Stop};
use crate::scene::parse_scene;

/// E5's sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BunnyPlan {
    /// Side in pixels.
    pub resolution: u32,
    /// Samples per pixel of the methods (and 1-spp passes of the curves).
    pub spp: u32,
    /// Samples per pixel of the MC reference.
    pub reference_spp: u32,
}

/// E5's methods at equal spp, in report order.
pub const E5_METHODS: [Method; 4] = [
    Method::MonteCarlo,
    Method::HYBRID,
    Method::HYBRID_PAPER,
    Method::Jensen(SingleScatter::Connected),
];

/// One E5 render's result.
#[derive(Clone, Debug, Serialize)]
pub struct E5Method {
    /// `thick` or `thin`.
    pub variant: String,
    /// `mc-reference` or the method's name (`mc`, `hybrid`, `hybrid-paper`, `jensen`).
    pub method: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Relative RMSE over lit pixels against the reference.
    pub relative_rmse: f64,
    /// The image's file name in the output folder.
    pub image: String,
}

const BUNNY_THICK: &str = include_str!("../../scenes/bunny.toml");
const BUNNY_THIN: &str = include_str!("../../scenes/bunny-thin.toml");

/// E5's two scenes, in report order.
pub const E5_VARIANTS: [&str; 2] = ["thick", "thin"];

/// E5's built-in bunny scene `variant` (`thick`: σt = 10, `thin`: σt = 1) at
/// `resolution`² pixels, with the scene file's method and spp (also used by `sss bench`).
///
/// # Errors
/// [`ExperimentError::Invalid`] for an unknown variant, [`ExperimentError::Scene`] for a
/// scene that does not parse.
pub fn e5_scene(variant: &str, resolution: u32) -> Result<Scene, ExperimentError> {
    let text = match variant {
        "thick" => BUNNY_THICK,
        "thin" => BUNNY_THIN,
        other => {
            return Err(ExperimentError::Invalid(format!(
                "unknown E5 variant \"{other}\": expected thick or thin"
            )))
        }
    };
    let mut scene = parse_scene(&format!("bunny-{variant}"), text)?;
    scene.camera.width = resolution;
    scene.camera.height = resolution;
    Ok(scene)
}

fn render_scene(scene: &Scene, pool: &Pool) -> (Vec<[f32; 3]>, f64) {
    let progress = render::progress_bar(0, "figures", true);
    let r = render::render(scene, pool, &progress, &Stop::never());
    (r.film.image(), r.seconds)
}

/// The relative RMSE over lit pixels (reference luminance > 0): RMS difference divided
/// by the reference's mean there, averaged over channels.
fn relative_rmse(image: &[[f32; 3]], reference: &[[f32; 3]]) -> f64 {
    let mut se = 0.0;
    let mut sum = 0.0;
    let mut n = 0usize;
    for (p, r) in image.iter().zip(reference) {
        if r.iter().sum::<f32>() > 0.0 {
            for k in 0..3 {
                let d = f64::from(p[k]) - f64::from(r[k]);
                se += d * d;
                sum += f64::from(r[k]);
            }
            n += 3;
        }
    }
    if n == 0 || sum <= 0.0 {
        return f64::NAN;
    }
    let n = n as f64;
    (se / n).sqrt() / (sum / n)
}

/// One method's error-against-time curve: after each 1-spp pass, the cumulative render
/// seconds and the relative RMSE of the running mean against the reference.
#[derive(Clone, Debug, Serialize)]
pub struct Convergence {
    /// `thick` or `thin`.
    pub variant: String,
    /// `mc` or `hybrid`.
    pub method: String,
    /// Cumulative render seconds after each pass.
    pub seconds: Vec<f64>,
    /// The running mean's relative RMSE after each pass.
    pub relative_rmse: Vec<f64>,
}

impl Convergence {
    /// The first cumulative time at which the error is at most `target`.
    #[must_use]
    pub fn time_to(&self, target: f64) -> Option<f64> {
        self.seconds
            .iter()
            .zip(&self.relative_rmse)
            .find(|(_, e)| **e <= target)
            .map(|(t, _)| *t)
    }
}

fn convergence(
    base: &Scene,
    method: Method,
    passes: u32,
    reference: &[[f32; 3]],
    pool: &Pool,
) -> Convergence {
    let mut scene = base.clone();
    scene.settings.method = method;
    scene.settings.spp = 1;
    let mut sum = vec![[0.0f64; 3]; reference.len()];
    let (mut seconds, mut errors, mut elapsed) = (Vec::new(), Vec::new(), 0.0);
    for pass in 0..passes {
        scene.settings.seed = 5_000 + u64::from(pass);
        let (image, t) = render_scene(&scene, pool);
        elapsed += t;
        for (s, p) in sum.iter_mut().zip(&image) {
            for k in 0..3 {
                s[k] += f64::from(p[k]);
            }
        }
        let n = f64::from(pass + 1);
        let mean: Vec<[f32; 3]> = sum.iter().map(|s| s.map(|v| (v / n) as f32)).collect();
        seconds.push(elapsed);
        errors.push(relative_rmse(&mean, reference));
    }
    Convergence {
        variant: String::new(),
        method: method.name().to_string(),
        seconds,
        relative_rmse: errors,
    }
}

/// E5 at `sizes`: per variant, an MC reference at `reference_spp`, then MC, hybrid and
/// Jensen at `spp` scored against it, and the 1-spp convergence curves of MC and the
/// hybrid; the images go to `dir`.
///
/// # Errors
/// [`ExperimentError::Output`] if an image cannot be written.
pub fn run(
    dir: &Path,
    sizes: &BunnyPlan,
    pool: &Pool,
) -> Result<(Vec<E5Method>, Vec<Convergence>), ExperimentError> {
    let mut out = Vec::new();
    let mut curves = Vec::new();
    for variant in E5_VARIANTS {
        let res = sizes.resolution;
        let base = e5_scene(variant, res)?;
        let mut reference = base.clone();
        reference.settings.method = Method::MonteCarlo;
        reference.settings.spp = sizes.reference_spp;
        reference.settings.seed = 1_000_003;
        let (ref_image, ref_seconds) = render_scene(&reference, pool);
        let name = format!("e5-{variant}-reference.png");
        write_png(
            &dir.join(&name),
            &RgbImage::new(res, res, ref_image.clone()),
            1.0,
        )?;
        out.push(E5Method {
            variant: variant.to_string(),
            method: "mc-reference".to_string(),
            spp: sizes.reference_spp,
            seconds: ref_seconds,
            relative_rmse: 0.0,
            image: name,
        });
        for method in E5_METHODS {
            let mut scene = base.clone();
            scene.settings.method = method;
            scene.settings.spp = sizes.spp;
            let (image, seconds) = render_scene(&scene, pool);
            let method = method.name();
            let name = format!("e5-{variant}-{method}.png");
            write_png(
                &dir.join(&name),
                &RgbImage::new(res, res, image.clone()),
                1.0,
            )?;
            out.push(E5Method {
                variant: variant.to_string(),
                method: method.to_string(),
                spp: sizes.spp,
                seconds,
                relative_rmse: relative_rmse(&image, &ref_image),
                image: name,
            });
        }
        for method in [Method::MonteCarlo, Method::HYBRID, Method::HYBRID_PAPER] {
            let mut c = convergence(&base, method, sizes.spp, &ref_image, pool);
            c.variant = variant.to_string();
            curves.push(c);
        }
    }
    Ok((out, curves))
}
