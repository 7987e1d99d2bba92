//! `sss figures`: every experiment (E1–E5) at one size, its plots, images and JSON in one
//! folder, and `report.md` putting each figure beside the paper's claim and our numbers.
//!
//! E1–E4 run through the subcommands' own library entry points (`cli::slab::run` and the
//! others, with their options built here), writing CSV, plots and images into the folder;
//! E5 renders the built-in bunny (thick and thin) by MC, hybrid and Jensen at equal spp and
//! scores each against a higher-spp MC reference rendered in the same run.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, Parser};
use serde::Serialize;

use super::CliError;
use crate::output::image::{write_png, RgbImage};
use crate::output::write_atomic;
use crate::render::{self, Pool, RenderMethod, Scene, Stop};
use crate::scene::{method_from_names, parse_scene};

/// `sss figures` options.
#[derive(Clone, Debug, Args)]
pub struct FiguresArgs {
    /// The output folder (created).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Small settings: the whole command finishes in a few minutes on 2 cores (default).
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// The paper-sized settings (long).
    #[arg(long)]
    pub full: bool,
    /// Extra-small settings for tests.
    #[arg(long, hide = true, conflicts_with = "full")]
    pub tiny: bool,
    /// No progress output (the experiments always run quietly).
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
}

/// The sizes of one run.
#[derive(Clone, Copy, Debug, Serialize)]
struct Sizes {
    slab_photons: u64,
    events_photons: u64,
    image: (u32, u32),
    image_spp: u32,
    bunny_resolution: u32,
    bunny_spp: u32,
    reference_spp: u32,
}

impl FiguresArgs {
    fn sizes(&self) -> (&'static str, Sizes) {
        if self.tiny {
            (
                "tiny",
                Sizes {
                    slab_photons: 2_000,
                    events_photons: 200,
                    image: (16, 4),
                    image_spp: 1,
                    bunny_resolution: 16,
                    bunny_spp: 1,
                    reference_spp: 2,
                },
            )
        } else if self.full {
            (
                "full",
                Sizes {
                    slab_photons: 1_000_000,
                    events_photons: 100_000,
                    image: (256, 64),
                    image_spp: 64,
                    bunny_resolution: 256,
                    bunny_spp: 16,
                    reference_spp: 256,
                },
            )
        } else {
            (
                "quick",
                Sizes {
                    slab_photons: 200_000,
                    events_photons: 20_000,
                    image: (96, 24),
                    image_spp: 16,
                    bunny_resolution: 96,
                    bunny_spp: 16,
                    reference_spp: 256,
                },
            )
        }
    }
}

#[derive(Parser)]
struct SlabCmd {
    #[command(flatten)]
    a: super::slab::SlabArgs,
}
#[derive(Parser)]
struct EventsCmd {
    #[command(flatten)]
    a: super::events::EventsArgs,
}
#[derive(Parser)]
struct ShadowCmd {
    #[command(flatten)]
    a: super::shadow::ShadowArgs,
}
#[derive(Parser)]
struct WedgeCmd {
    #[command(flatten)]
    a: super::wedge::WedgeArgs,
}

fn argv(name: &str, args: &[String]) -> Vec<String> {
    std::iter::once(name.to_string())
        .chain(args.iter().cloned())
        .collect()
}

fn bad_args(e: &clap::Error) -> CliError {
    CliError::Failure(format!(
        "figures: internal option error: {}",
        e.to_string().lines().next().unwrap_or("")
    ))
}

fn path(dir: &Path, file: &str) -> String {
    dir.join(file).display().to_string()
}

/// One E5 render's result.
#[derive(Clone, Debug, Serialize)]
struct E5Method {
    variant: String,
    method: String,
    spp: u32,
    seconds: f64,
    relative_rmse: f64,
    image: String,
}

const BUNNY_THICK: &str = include_str!("../../scenes/bunny.toml");
const BUNNY_THIN: &str = include_str!("../../scenes/bunny-thin.toml");

/// E5's two scenes, in report order.
pub const E5_VARIANTS: [&str; 2] = ["thick", "thin"];

/// E5's built-in bunny scene `variant` (`thick`: σt = 10, `thin`: σt = 1) at
/// `resolution`² pixels, with the scene file's method and spp (also used by `sss bench`).
///
/// # Errors
/// [`CliError::Failure`] for an unknown variant or a scene that does not parse.
pub fn e5_scene(variant: &str, resolution: u32) -> Result<Scene, CliError> {
    let text = match variant {
        "thick" => BUNNY_THICK,
        "thin" => BUNNY_THIN,
        other => {
            return Err(CliError::Failure(format!(
                "unknown E5 variant \"{other}\": expected thick or thin"
            )))
        }
    };
    let mut scene = parse_scene(&format!("bunny-{variant}"), text).map_err(CliError::Failure)?;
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
struct Convergence {
    variant: String,
    method: String,
    seconds: Vec<f64>,
    relative_rmse: Vec<f64>,
}

impl Convergence {
    /// The first cumulative time at which the error is at most `target`.
    fn time_to(&self, target: f64) -> Option<f64> {
        self.seconds
            .iter()
            .zip(&self.relative_rmse)
            .find(|(_, e)| **e <= target)
            .map(|(t, _)| *t)
    }
}

fn convergence(
    base: &Scene,
    method: &str,
    passes: u32,
    reference: &[[f32; 3]],
    pool: &Pool,
) -> Result<Convergence, CliError> {
    let mut scene = base.clone();
    scene.settings.method = method_from_names(method, "paper").map_err(CliError::Failure)?;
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
    Ok(Convergence {
        variant: String::new(),
        method: method.to_string(),
        seconds,
        relative_rmse: errors,
    })
}

fn e5(
    dir: &Path,
    sizes: &Sizes,
    pool: &Pool,
) -> Result<(Vec<E5Method>, Vec<Convergence>), CliError> {
    let mut out = Vec::new();
    let mut curves = Vec::new();
    for variant in E5_VARIANTS {
        let res = sizes.bunny_resolution;
        let base = e5_scene(variant, res)?;
        let mut reference = base.clone();
        reference.settings.method = RenderMethod::MonteCarlo;
        reference.settings.spp = sizes.reference_spp;
        reference.settings.seed = 1_000_003;
        let (ref_image, ref_seconds) = render_scene(&reference, pool);
        let name = format!("e5-{variant}-reference.png");
        write_png(
            &dir.join(&name),
            &RgbImage::new(res, res, ref_image.clone()),
            1.0,
        )
        .map_err(CliError::Failure)?;
        out.push(E5Method {
            variant: variant.to_string(),
            method: "mc-reference".to_string(),
            spp: sizes.reference_spp,
            seconds: ref_seconds,
            relative_rmse: 0.0,
            image: name,
        });
        for method in ["mc", "hybrid", "jensen"] {
            let mut scene = base.clone();
            scene.settings.method =
                method_from_names(method, "paper").map_err(CliError::Failure)?;
            scene.settings.spp = sizes.bunny_spp;
            let (image, seconds) = render_scene(&scene, pool);
            let name = format!("e5-{variant}-{method}.png");
            write_png(
                &dir.join(&name),
                &RgbImage::new(res, res, image.clone()),
                1.0,
            )
            .map_err(CliError::Failure)?;
            out.push(E5Method {
                variant: variant.to_string(),
                method: method.to_string(),
                spp: sizes.bunny_spp,
                seconds,
                relative_rmse: relative_rmse(&image, &ref_image),
                image: name,
            });
        }
        for method in ["mc", "hybrid"] {
            let mut c = convergence(&base, method, sizes.bunny_spp, &ref_image, pool)?;
            c.variant = variant.to_string();
            curves.push(c);
        }
    }
    Ok((out, curves))
}

/// Runs `sss figures`.
///
/// # Errors
/// [`CliError::Input`] for bad options, [`CliError::Failure`] if an output cannot be
/// written.
pub fn run(args: &FiguresArgs) -> Result<(), CliError> {
    super::check_threads(args.threads)?;
    let dir = &args.out;
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Failure(format!("cannot create {}: {e}", dir.display())))?;
    let (mode, sizes) = args.sizes();
    let mut threads = Vec::new();
    if let Some(t) = args.threads {
        threads = vec!["--threads".to_string(), t.to_string()];
    }
    let common = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = extra.iter().map(|s| (*s).to_string()).collect();
        v.extend(threads.iter().cloned());
        v.push("--quiet".to_string());
        v
    };
    let mut times = Vec::new();

    // E1.
    let t = std::time::Instant::now();
    let photons = sizes.slab_photons.to_string();
    let a = SlabCmd::try_parse_from(argv(
        "slab",
        &common(&[
            "--ratio",
            "100",
            "--photons",
            &photons,
            "--csv",
            &path(dir, "e1-slab.csv"),
            "--plot",
            &path(dir, "e1-slab.png"),
        ]),
    ))
    .map_err(|e| bad_args(&e))?;
    super::slab::run(&a.a)?;
    times.push(("E1", t.elapsed().as_secs_f64()));

    // E2.
    let t = std::time::Instant::now();
    let photons = sizes.events_photons.to_string();
    let a = EventsCmd::try_parse_from(argv(
        "events",
        &common(&["--photons", &photons, "--plot", &path(dir, "e2-events.png")]),
    ))
    .map_err(|e| bad_args(&e))?;
    super::events::run(&a.a)?;
    times.push(("E2", t.elapsed().as_secs_f64()));

    // E3, E4.
    let (w, h) = (sizes.image.0.to_string(), sizes.image.1.to_string());
    let spp = sizes.image_spp.to_string();
    let image_opts = |stem: &str| {
        common(&[
            "--width",
            &w,
            "--height",
            &h,
            "--spp",
            &spp,
            "--csv",
            &path(dir, &format!("{stem}.csv")),
            "--plot",
            &path(dir, &format!("{stem}.png")),
            "--images",
            &path(dir, &format!("{stem}-images")),
        ])
    };
    let t = std::time::Instant::now();
    let a = ShadowCmd::try_parse_from(argv("shadow", &image_opts("e3-shadow")))
        .map_err(|e| bad_args(&e))?;
    super::shadow::run(&a.a)?;
    times.push(("E3", t.elapsed().as_secs_f64()));
    let t = std::time::Instant::now();
    let a = WedgeCmd::try_parse_from(argv("wedge", &image_opts("e4-wedge")))
        .map_err(|e| bad_args(&e))?;
    super::wedge::run(&a.a)?;
    times.push(("E4", t.elapsed().as_secs_f64()));

    // E5.
    let pool = Pool::new(args.threads).map_err(CliError::Failure)?;
    let t = std::time::Instant::now();
    let (e5, curves) = e5(dir, &sizes, &pool)?;
    times.push(("E5", t.elapsed().as_secs_f64()));

    #[derive(Serialize)]
    struct Summary<'a> {
        mode: &'a str,
        sizes: Sizes,
        seconds: Vec<(&'a str, f64)>,
        e5: &'a [E5Method],
        convergence: &'a [Convergence],
    }
    let summary = Summary {
        mode,
        sizes,
        seconds: times.clone(),
        e5: &e5,
        convergence: &curves,
    };
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| CliError::Failure(format!("cannot encode JSON: {e}")))?;
    write_atomic(&dir.join("e5-bunny.json"), json.as_bytes()).map_err(CliError::Failure)?;
    write_atomic(
        &dir.join("report.md"),
        report(mode, &sizes, &times, &e5, &curves).as_bytes(),
    )
    .map_err(CliError::Failure)?;
    println!("figures ({mode}) -> {}", dir.join("report.md").display());
    Ok(())
}

fn report(
    mode: &str,
    sizes: &Sizes,
    times: &[(&str, f64)],
    e5: &[E5Method],
    curves: &[Convergence],
) -> String {
    let mut s = String::new();
    let time = |k: &str| times.iter().find(|t| t.0 == k).map_or(0.0, |t| t.1);
    let _ = writeln!(s, "# Figures ({mode})\n");
    let _ = writeln!(
        s,
        "Sizes: `{}`\n",
        serde_json::to_string(sizes).unwrap_or_default()
    );
    let _ = writeln!(s, "## E1: R(r) of a semi-infinite medium (Fig. 5a)\n");
    let _ = writeln!(s, "Paper: the hybrid matches pure MC at all r; the dipole deviates near the source. ![E1](e1-slab.png) — data `e1-slab.csv`; {:.1} s.\n", time("E1"));
    let _ = writeln!(s, "## E2: scattering events against σs/σa (Fig. 6a)\n");
    let _ = writeln!(s, "Paper: the number of events grows steeply with σs/σa (and with g), which is what makes pure MC slow in thick media. ![E2](e2-events.png); {:.1} s.\n", time("E2"));
    let _ = writeln!(s, "## E3: profile across a shadow edge (Fig. 5b)\n");
    let _ = writeln!(s, "Paper: the hybrid follows MC across the edge; Jensen's dipole blurs it. ![E3](e3-shadow.png) — data `e3-shadow.csv`, images `e3-shadow-images/`; {:.1} s.\n", time("E3"));
    let _ = writeln!(s, "## E4: wedge transmission (Fig. 5c, 6b)\n");
    let _ = writeln!(s, "Paper: the dipole is wrong at the thin end, the hybrid matches MC everywhere; events grow with thickness. ![E4](e4-wedge.png) — data `e4-wedge.csv`, events against thickness `e4-wedge-events.png`, images `e4-wedge-images/`; {:.1} s.\n", time("E4"));
    let _ = writeln!(s, "## E5: the bunny, thick and thin (Fig. 4 style)\n");
    let _ = writeln!(s, "Paper: the hybrid agrees with MC at a fraction of its cost; Jensen is fastest but biased where the medium is thin. Equal spp ({}) against an MC reference at {} spp, {}×{} pixels; relative RMSE over lit pixels (the reference's own noise is included: it is about sqrt(spp/reference spp) of an equal-spp render's).\n", sizes.bunny_spp, sizes.reference_spp, sizes.bunny_resolution, sizes.bunny_resolution);
    let _ = writeln!(
        s,
        "| variant | method | spp | seconds | speedup vs MC | rel. RMSE | image |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for m in e5 {
        let mc = e5
            .iter()
            .find(|x| x.variant == m.variant && x.method == "mc")
            .map_or(f64::NAN, |x| x.seconds);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {:.2} | {:.4} | ![]({}) |",
            m.variant,
            m.method,
            m.spp,
            m.seconds,
            mc / m.seconds,
            m.relative_rmse,
            m.image
        );
    }
    let _ = writeln!(s, "\n### E5: time to equal error (hybrid vs MC)\n");
    let _ = writeln!(s, "Paper: the hybrid reaches MC's error in much less time in thick media. Each method renders 1-spp passes; the target is the larger of the two final errors (so both reach it); `e5-bunny.json` has the curves.\n");
    let _ = writeln!(
        s,
        "| variant | target rel. RMSE | MC seconds | hybrid seconds | speedup |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for variant in ["thick", "thin"] {
        let find = |m: &str| {
            curves
                .iter()
                .find(|c| c.variant == variant && c.method == m)
        };
        if let (Some(mc), Some(hy)) = (find("mc"), find("hybrid")) {
            let last = |c: &Convergence| c.relative_rmse.last().copied().unwrap_or(f64::NAN);
            let target = last(mc).max(last(hy));
            let (tm, th) = (mc.time_to(target), hy.time_to(target));
            let speedup = match (tm, th) {
                (Some(a), Some(b)) if b > 0.0 => format!("{:.2}", a / b),
                _ => "n/a".to_string(),
            };
            let fmt = |t: Option<f64>| t.map_or("n/a".to_string(), |t| format!("{t:.3}"));
            let _ = writeln!(
                s,
                "| {variant} | {target:.4} | {} | {} | {speedup} |",
                fmt(tm),
                fmt(th)
            );
        }
    }
    let _ = writeln!(
        s,
        "\nTotal: {:.1} s.",
        times.iter().map(|t| t.1).sum::<f64>()
    );
    s
}
