//! `sss render SCENE.toml --method mc|hybrid|jensen --spp N --out FILE`: renders a TOML
//! scene ([`crate::scene`]) to a linear EXR or a tone-mapped PNG, optionally against a
//! reference EXR (RMSE and relative RMSE on the lit pixels, a side-by-side PNG), with the
//! per-pixel diagnostics k_ud and mean events.
//!
//! Options override the scene's `[render]` table. Ctrl-C or `--time-budget SECONDS`
//! stops after the current pass (of [`PASS_SPP`] samples per pixel) and writes the mean
//! over the passes done; the EXR header and the report say how many samples per pixel the
//! image holds.
//!
//! `--shard I/N --partial FILE` renders only shard I of N (its share of the passes) and
//! writes a partial film instead of an image; `sss merge FILE… --out IMAGE` writes the
//! image of the whole render from the partials, the bytes this command writes
//! ([`crate::shard::render`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::Args;
use serde::Serialize;

use super::{check_threads, CliError};
use crate::method::{self, placement_parser, Method, Placement};
use crate::output::compare::{compare, write_comparison_png, Comparison};
use crate::output::exr::{read_exr, write_exr};
use crate::output::image::{auto_exposure, write_png, write_scalar_png, RgbImage};
use crate::parallel::Pool;
use crate::render::film::Component;
use crate::render::Transport;
use crate::render::{progress_bar, render, Rendered, Stop, PASS_SPP};
use crate::scene::load_scene;
use crate::scene::{shadow_roulette, transport_parser};
use crate::shard::render::write_partial;
use crate::shard::ShardSpec;

/// Options of `sss render`.
#[derive(Clone, Debug, Args)]
pub struct RenderArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// The output image: .exr (linear f32) or .png (tone-mapped sRGB). Not with
    /// --partial: `sss merge --out FILE` writes a sharded render's image.
    #[arg(long, value_name = "FILE", required_unless_present = "partial")]
    pub out: Option<PathBuf>,
    /// The subsurface method (default: the scene's, else hybrid).
    #[arg(long, value_parser = method::parser(&Method::RENDERED))]
    pub method: Option<Method>,
    /// The hybrid's source placement (default: the method's or the scene's).
    #[arg(long, value_parser = placement_parser())]
    pub placement: Option<Placement>,
    /// The hybrid's core depth in transport mean free paths ℓ', from 0.1 to 100 (default:
    /// the scene's, else the method's own: 5 for hybrid, 1 for the paper's).
    #[arg(long, allow_negative_numbers = true)]
    pub core_depth: Option<f64>,
    /// Samples per pixel (default: the scene's, else 16).
    #[arg(long, allow_negative_numbers = true)]
    pub spp: Option<u32>,
    /// Seed (default: the scene's, else 1).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Most scattering events per eye path (default: the scene's, else 100000).
    #[arg(long, allow_negative_numbers = true)]
    pub max_events: Option<u32>,
    /// Transmittance floor of the shadow rays' Russian roulette, in [0, 1) (default: the
    /// scene's, else 0.1; 0 = exact connections). Unbiased either way.
    #[arg(long, value_name = "FLOOR", allow_negative_numbers = true)]
    pub shadow_roulette: Option<f64>,
    /// Transport of light and paths that meet the medium again: exact (at η = 1: through
    /// the medium, attenuated; paths re-enter) or straight (the medium blocks; exits end)
    /// (default: the scene's, else exact).
    #[arg(long, value_name = "TRANSPORT", value_parser = transport_parser())]
    pub transport: Option<Transport>,
    /// Worker threads (default: one per core). The image does not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Stop after the pass during which this many seconds have passed.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub time_budget: Option<f64>,
    /// A reference EXR (a converged pure-MC render): report the errors and write
    /// FILE-compare.png beside the output.
    #[arg(long, value_name = "REF.exr")]
    pub reference: Option<PathBuf>,
    /// Also write FILE-kud.png, FILE-events.png and the directional and diffuse parts as
    /// FILE-directional.exr and FILE-diffuse.exr.
    #[arg(long)]
    pub diagnostics: bool,
    /// PNG exposure (default: the 99th percentile of the luminance maps to 1).
    #[arg(long, allow_negative_numbers = true)]
    pub exposure: Option<f32>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Render only shard I of N (0-based, 0 <= I < N: contiguous passes of 8 samples per
    /// pixel) and write it to --partial; `sss merge --out FILE` combines the partials into
    /// this render's image.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Write the (shard's) partial film to this file instead of an image (with --partial
    /// alone: the whole render as shard 0/1).
    #[arg(long, value_name = "FILE")]
    pub partial: Option<PathBuf>,
}

impl RenderArgs {
    /// `--shard I/N --partial FILE`, validated: `None` for an unsharded render.
    ///
    /// # Errors
    /// [`CliError::Input`]: a bad `I/N`, `--shard` without `--partial`, or `--partial`
    /// with an output option or a time budget (the outputs belong to `sss merge`; a shard
    /// renders all its passes).
    pub fn shard_plan(&self) -> Result<Option<(ShardSpec, PathBuf)>, CliError> {
        let shard = self
            .shard
            .as_deref()
            .map(str::parse::<ShardSpec>)
            .transpose()
            .map_err(CliError::Input)?;
        let outputs = self.out.is_some()
            || self.reference.is_some()
            || self.diagnostics
            || self.exposure.is_some()
            || self.json;
        match (&self.partial, shard) {
            (None, None) => Ok(None),
            (None, Some(s)) => Err(CliError::Input(format!(
                "invalid shard = {s} without --partial: expected --partial FILE to write the shard's film to"
            ))),
            (Some(path), _) if outputs => Err(CliError::Input(format!(
                "invalid --partial {} with --out, --reference, --diagnostics, --exposure or --json: expected those on sss merge, which writes the merged image",
                path.display()
            ))),
            (Some(path), _) if self.time_budget.is_some() => Err(CliError::Input(format!(
                "invalid --partial {} with --time-budget: expected a shard to render all its passes (split the render into more shards instead)",
                path.display()
            ))),
            (Some(path), s) => Ok(Some((s.unwrap_or(ShardSpec::WHOLE), path.clone()))),
        }
    }
}

/// The report of a render.
#[derive(Clone, Debug, Serialize)]
pub struct RenderReport {
    /// The scene's name.
    pub scene: String,
    /// The method's label.
    pub method: String,
    /// The seed.
    pub seed: u64,
    /// Samples per pixel requested.
    pub spp_requested: u32,
    /// Samples per pixel in the image.
    pub spp: u32,
    /// Whether the render stopped early.
    pub stopped: bool,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Resolution.
    pub resolution: (u32, u32),
    /// Mean pixel value per channel.
    pub mean: [f64; 3],
    /// Fraction of eye paths that switched.
    pub k_ud: f64,
    /// Mean scattering events per eye path.
    pub mean_events: f64,
    /// Eye paths truncated at the event bound.
    pub truncated: u64,
    /// Against the reference, if one was given.
    pub comparison: Option<Comparison>,
}

/// `FILE-suffix.ext` beside `path` (`FILE.exr` → `FILE-kud.png`).
fn sibling(path: &Path, suffix: &str, ext: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("render");
    path.with_file_name(format!("{stem}-{suffix}.{ext}"))
}

/// The output format of `--out`: `true` for EXR, `false` for PNG.
///
/// # Errors
/// [`CliError::Input`] for another extension.
pub fn out_format(path: &Path) -> Result<bool, CliError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("exr") => Ok(true),
        Some("png") => Ok(false),
        _ => Err(CliError::Input(format!(
            "invalid out = {}: expected a file name ending in .exr or .png",
            path.display()
        ))),
    }
}

/// `--exposure`: `None`, or a finite number > 0.
///
/// # Errors
/// [`CliError::Input`] naming the value.
pub fn check_exposure(exposure: Option<f32>) -> Result<(), CliError> {
    match exposure {
        Some(e) if !(e.is_finite() && e > 0.0) => Err(CliError::Input(format!(
            "invalid exposure = {e}: expected a finite number > 0"
        ))),
        _ => Ok(()),
    }
}

/// Reads the reference EXR at `path` and checks it is `width` × `height`.
///
/// # Errors
/// [`CliError::Input`]: unreadable, or another size.
pub fn load_reference(path: &Path, width: u32, height: u32) -> Result<RgbImage, CliError> {
    let (image, _) = read_exr(path)?;
    if (image.width, image.height) != (width, height) {
        return Err(CliError::Input(format!(
            "invalid reference {}: it is {}x{}, expected the scene's {width}x{height}",
            path.display(),
            image.width,
            image.height,
        )));
    }
    Ok(image)
}

/// `sss render`.
///
/// # Errors
/// [`CliError::Input`] for a bad scene or option (before any work),
/// [`CliError::Failure`] if an output cannot be written.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    let partial = args.shard_plan()?;
    if let Some(out) = &args.out {
        out_format(out)?;
    }
    check_threads(args.threads)?;
    if let Some(t) = args.time_budget {
        if !(t.is_finite() && t >= 0.0) {
            return Err(CliError::Input(format!(
                "invalid time-budget = {t}: expected a number of seconds >= 0"
            )));
        }
    }
    check_exposure(args.exposure)?;
    let mut scene = load_scene(&args.scene)?;
    if let Some(method) = args.method {
        scene.settings.method = method
            .accepted_in("method", &Method::RENDERED)
            .map_err(CliError::Input)?;
    }
    if let Some(placement) = args.placement {
        scene.settings.method = scene.settings.method.with_placement(placement);
    }
    if let Some(k) = args.core_depth {
        scene.settings.core_depth =
            Some(method::check_core_depth(k).map_err(|e| CliError::Input(format!("invalid {e}")))?);
    }
    if let Some(spp) = args.spp {
        crate::render::film::check_spp(spp).map_err(CliError::Input)?;
        scene.settings.spp = spp;
    }
    if let Some(seed) = args.seed {
        scene.settings.seed = seed;
    }
    if let Some(m) = args.max_events {
        super::at_least_one("max-events", u64::from(m))?;
        scene.settings.max_events = m;
    }
    if let Some(t) = args.transport {
        scene.settings.transport = t;
    }
    if let Some(floor) = args.shadow_roulette {
        scene.settings.shadow_roulette = shadow_roulette(floor).map_err(CliError::Input)?;
    }
    if let Some((shard, path)) = partial {
        // No Ctrl-C handler: an interrupted shard ends at once and leaves no partial.
        let pool = Pool::new(args.threads)?;
        let (header, trailer) =
            write_partial(&scene, &args.scene, shard, &path, &pool, args.quiet)?;
        println!(
            "wrote {}: shard {} of run {}, passes {}..{} of {}, {} of {} samples per pixel, {:.2} s",
            path.display(),
            header.shard,
            header.run_hash,
            header.chunks.start,
            header.chunks.end,
            header.chunks.total,
            header.units.shard,
            header.units.total,
            trailer.seconds.iter().sum::<f64>()
        );
        return Ok(());
    }
    let out = args.out.as_deref().ok_or_else(|| {
        CliError::Input("invalid render: expected --out FILE or --partial FILE".to_string())
    })?;
    let reference = match &args.reference {
        Some(path) => Some(load_reference(
            path,
            scene.camera.width,
            scene.camera.height,
        )?),
        None => None,
    };

    let flag = Arc::new(AtomicBool::new(false));
    {
        let flag = Arc::clone(&flag);
        // A second handler cannot be installed (tests call `run` more than once); the
        // first one keeps working, so the error is ignored.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let stop = Stop::new(Some(flag), args.time_budget);
    let pool = Pool::new(args.threads)?;
    let bar = progress_bar(
        scene.camera.pixels() * u64::from(scene.settings.spp),
        scene.settings.method.name(),
        args.quiet,
    );
    let rendered = render(&scene, &pool, &bar, &stop);
    bar.finish_and_clear();
    if rendered.stopped {
        let film = &rendered.film;
        eprintln!(
            "stopped after {} of {} passes: the image has {} of {} samples per pixel",
            film.passes.len(),
            crate::render::film::pass_count(scene.settings.spp),
            film.samples_per_pixel(),
            scene.settings.spp
        );
    }
    let labels = RenderLabels {
        scene: scene.name.clone(),
        method: scene.settings.method.name().to_string(),
        seed: scene.settings.seed,
        spp_requested: scene.settings.spp,
        core_depth: scene
            .settings
            .core_depth
            .or(scene.settings.method.core_depth()),
    };
    let outputs = RenderOutputs {
        out,
        reference: reference.as_ref(),
        diagnostics: args.diagnostics,
        exposure: args.exposure,
        json: args.json,
    };
    write_outputs(&labels, &rendered, &outputs)
}

/// What an image's header and report name besides the film: the scene, method, seed and
/// requested samples per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderLabels {
    /// The scene's name.
    pub scene: String,
    /// The method's label.
    pub method: String,
    /// The seed.
    pub seed: u64,
    /// Samples per pixel requested.
    pub spp_requested: u32,
    /// The hybrid's core depth factor (`None` for other methods).
    pub core_depth: Option<f32>,
}

/// The output options of `sss render`, validated (and of `sss merge` of its partials).
#[derive(Clone, Copy, Debug)]
pub struct RenderOutputs<'a> {
    /// The image: .exr or .png.
    pub out: &'a Path,
    /// A reference image of the film's size.
    pub reference: Option<&'a RgbImage>,
    /// Also write the diagnostics images.
    pub diagnostics: bool,
    /// The PNG exposure (`None`: automatic).
    pub exposure: Option<f32>,
    /// Print the report as JSON.
    pub json: bool,
}

/// Writes the image of `rendered` (EXR with its header attributes, or PNG), the
/// diagnostics and the comparison if asked, and prints the report: the output of
/// `sss render`, and of `sss merge` of its partials (so a merged render writes the same
/// bytes; `sss.seconds` apart).
///
/// # Errors
/// [`CliError::Failure`] if an output cannot be written.
pub fn write_outputs(
    labels: &RenderLabels,
    rendered: &Rendered,
    outputs: &RenderOutputs<'_>,
) -> Result<(), CliError> {
    let out = outputs.out;
    let exr = out_format(out)?;
    let reference = outputs.reference;
    let film = &rendered.film;
    let image = RgbImage::new(film.width, film.height, film.image());
    let spp = film.samples_per_pixel();
    let mut attrs = vec![
        ("sss.scene".to_string(), labels.scene.clone()),
        ("sss.method".to_string(), labels.method.clone()),
        ("sss.seed".to_string(), labels.seed.to_string()),
        ("sss.spp".to_string(), spp.to_string()),
        (
            "sss.spp_requested".to_string(),
            labels.spp_requested.to_string(),
        ),
        ("sss.pass_spp".to_string(), PASS_SPP.to_string()),
        (
            "sss.seconds".to_string(),
            format!("{:.3}", rendered.seconds),
        ),
    ];
    if let Some(k) = labels.core_depth {
        attrs.push(("sss.core_depth".to_string(), k.to_string()));
    }
    let exposure = outputs
        .exposure
        .unwrap_or_else(|| auto_exposure(reference.unwrap_or(&image)));
    if exr {
        write_exr(out, &image, &attrs)?;
    } else {
        write_png(out, &image, exposure)?;
    }
    if outputs.diagnostics {
        let (w, h) = (film.width, film.height);
        let k: Vec<f64> = film.pixels.iter().map(|p| p.k_ud()).collect();
        write_scalar_png(&sibling(out, "kud", "png"), w, h, &k, 1.0)?;
        let events: Vec<f64> = film.pixels.iter().map(|p| p.mean_events()).collect();
        let max = events.iter().copied().fold(0.0, f64::max);
        write_scalar_png(&sibling(out, "events", "png"), w, h, &events, max)?;
        for (name, which) in [
            ("directional", Component::Directional),
            ("diffuse", Component::Diffuse),
        ] {
            let part = RgbImage::new(w, h, film.component(which));
            write_exr(&sibling(out, name, "exr"), &part, &attrs)?;
        }
    }
    let comparison = match reference {
        Some(r) => {
            write_comparison_png(&sibling(out, "compare", "png"), &image, r)?;
            Some(compare(&image, r)?)
        }
        None => None,
    };
    let totals = film.totals();
    let n = image.pixels.len().max(1) as f64;
    let mean = [0, 1, 2].map(|c| image.pixels.iter().map(|p| f64::from(p[c])).sum::<f64>() / n);
    let report = RenderReport {
        scene: labels.scene.clone(),
        method: labels.method.clone(),
        seed: labels.seed,
        spp_requested: labels.spp_requested,
        spp,
        stopped: rendered.stopped,
        seconds: rendered.seconds,
        resolution: (film.width, film.height),
        mean,
        k_ud: totals.k_ud(),
        mean_events: totals.mean_events(),
        truncated: totals.truncated,
        comparison,
    };
    if outputs.json {
        let text = serde_json::to_string(&report)
            .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        println!(
            "{} by {}: {}x{}, {} spp{}, seed {}, {:.2} s; mean pixel ({:.4e}, {:.4e}, {:.4e}), k_ud {:.3}, {:.2} events per path, {} truncated -> {}",
            report.scene,
            report.method,
            film.width,
            film.height,
            spp,
            if rendered.stopped { format!(" (of {})", labels.spp_requested) } else { String::new() },
            report.seed,
            report.seconds,
            mean[0],
            mean[1],
            mean[2],
            report.k_ud,
            report.mean_events,
            report.truncated,
            out.display()
        );
        if let Some(c) = &report.comparison {
            println!(
                "against the reference, {} lit pixels: RMSE {:.4e}, relative RMSE {:.4}, mean relative error {:.4}, bias {:+.4}",
                c.lit_pixels, c.rmse, c.relative_rmse, c.mean_relative_error, c.bias
            );
        }
    }
    Ok(())
}
