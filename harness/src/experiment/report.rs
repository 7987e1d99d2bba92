//! `sss figures` as a library call: every experiment (E1–E5) at one [`Size`], its plots,
//! images, CSV and JSON in one folder, and `report.md` putting each figure beside the
//! paper's claim and our numbers. E1–E4 run through their experiments' own entry points
//! with their command lines' defaults; E5 through [`super::bunny`].

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::bunny::{self, BunnyPlan, Convergence, E5Method};
use super::events::{self, ratio_medium, EventsConfig, PAPER_GS, PAPER_RATIOS};
use super::frontier::{self, FrontierPlan, FrontierPoint};
use super::profiles::{profiles_csv, write_images, ProfilePlan};
use super::shadow::{self, ShadowPlan, SHADOW_METHODS};
use super::slab::{self, Rings, SlabConfig, SlabPlan};
use super::wedge::{self, WedgePlan, WEDGE_METHODS};
use super::ExperimentError;
use crate::method::Method;
use crate::output::{plot, write_atomic};
use crate::parallel::Pool;

/// The sizes of one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Sizes {
    /// Photons of E1 per method.
    pub slab_photons: u64,
    /// Photons of each E2 point.
    pub events_photons: u64,
    /// E3 and E4 images: width, height.
    pub image: (u32, u32),
    /// E3 and E4 samples per pixel.
    pub image_spp: u32,
    /// E5's side in pixels.
    pub bunny_resolution: u32,
    /// E5's samples per pixel.
    pub bunny_spp: u32,
    /// E5's reference samples per pixel.
    pub reference_spp: u32,
}

/// The size of a figures run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// Extra-small settings for tests.
    Tiny,
    /// A few minutes on 2 cores (the default).
    Quick,
    /// The paper-sized settings (long).
    Full,
}

impl Size {
    /// The name and the sizes.
    #[must_use]
    pub fn sizes(self) -> (&'static str, Sizes) {
        if self == Self::Tiny {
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
        } else if self == Self::Full {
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

/// What a figures run printed and wrote: each experiment's table (what its subcommand
/// prints), and the report's path.
#[derive(Clone, Debug)]
pub struct FiguresRun {
    /// The tables of E1–E4, in order.
    pub tables: Vec<String>,
    /// `DIR/report.md`.
    pub report: std::path::PathBuf,
    /// `quick`, `full` or `tiny`.
    pub mode: &'static str,
}

/// The default medium of E1, E3 and E4: σs/σa = 100, g = 0, η = 1, σt = 1.
const RATIO: f64 = 100.0;

/// The default event bound of the experiments' command lines.
const MAX_EVENTS: u32 = 100_000;

fn profile_plan(sizes: &Sizes, methods: &[Method]) -> Result<ProfilePlan, ExperimentError> {
    Ok(ProfilePlan {
        core_depth: None,
        ratio: RATIO,
        g: 0.0,
        eta: 1.0,
        medium: ratio_medium(RATIO, 0.0, 1.0)?,
        resolution: sizes.image,
        spp: sizes.image_spp,
        seed: 1,
        max_events: MAX_EVENTS,
        methods: methods.to_vec(),
        bins: 32,
    })
}

/// Runs every experiment at `size` on `pool` into `dir` (created).
///
/// # Errors
/// [`ExperimentError::Output`] if the folder or an output cannot be written.
pub fn run(dir: &Path, size: Size, pool: &Pool) -> Result<FiguresRun, ExperimentError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        crate::output::OutputError::Write(format!("cannot create {}: {e}", dir.display()))
    })?;
    let (mode, sizes) = size.sizes();
    let mut times = Vec::new();
    let mut tables = Vec::new();

    // E1.
    let t = std::time::Instant::now();
    let plan = SlabPlan {
        config: SlabConfig {
            medium: ratio_medium(RATIO, 0.0, 1.0)?,
            photons: sizes.slab_photons,
            seed: 1,
            rings: Rings { dr: 0.1, bins: 200 },
            max_events: MAX_EVENTS,
        },
        methods: vec![Method::MonteCarlo, Method::HYBRID_PAPER, Method::Dipole],
    };
    let results = slab::run(&plan, pool, true)?;
    tables.push(slab::table(&plan, &results));
    write_atomic(&dir.join("e1-slab.csv"), slab::csv(&results).as_bytes())?;
    plot::save(&dir.join("e1-slab.png"), &slab::figure(&results))?;
    times.push(("E1", t.elapsed().as_secs_f64()));

    // E2.
    let t = std::time::Instant::now();
    let config = EventsConfig {
        photons: sizes.events_photons,
        seed: 1,
        ratios: PAPER_RATIOS.to_vec(),
        gs: PAPER_GS.iter().map(|&g| g as f32).collect(),
        eta: 1.0,
        max_events: MAX_EVENTS,
    };
    let rows = events::run(&config, pool, true)?;
    tables.push(events::table(&rows));
    plot::save(&dir.join("e2-events.png"), &events::figure(&rows))?;
    times.push(("E2", t.elapsed().as_secs_f64()));

    // E3.
    let t = std::time::Instant::now();
    let plan = ShadowPlan {
        common: profile_plan(&sizes, &SHADOW_METHODS)?,
        light_angle_deg: 45.0,
        field: 5.0,
    };
    let done = shadow::run(&plan, pool, true)?;
    tables.push(done.report.table(&plan));
    write_atomic(
        &dir.join("e3-shadow.csv"),
        profiles_csv("x", &done.report.methods).as_bytes(),
    )?;
    plot::save(&dir.join("e3-shadow.png"), &done.report.figure(&plan))?;
    write_images(
        &dir.join("e3-shadow-images"),
        "shadow",
        &done.scene,
        &done.runs,
    )?;
    times.push(("E3", t.elapsed().as_secs_f64()));

    // E4.
    let t = std::time::Instant::now();
    let plan = WedgePlan {
        common: profile_plan(&sizes, &WEDGE_METHODS)?,
        angle_deg: 30.0,
        max_thickness: 6.0,
    };
    let done = wedge::run(&plan, pool, true)?;
    tables.push(done.report.table(&plan));
    write_atomic(
        &dir.join("e4-wedge.csv"),
        profiles_csv("thickness", &done.report.methods).as_bytes(),
    )?;
    let (profiles, events_figure) = done.report.figures(&plan);
    let plot_path = dir.join("e4-wedge.png");
    plot::save(&plot_path, &profiles)?;
    plot::save(&wedge::events_path(&plot_path), &events_figure)?;
    write_images(
        &dir.join("e4-wedge-images"),
        "wedge",
        &done.scene,
        &done.runs,
    )?;
    times.push(("E4", t.elapsed().as_secs_f64()));

    // E5.
    let t = std::time::Instant::now();
    let bunny_plan = BunnyPlan {
        resolution: sizes.bunny_resolution,
        spp: sizes.bunny_spp,
        reference_spp: sizes.reference_spp,
    };
    let (e5, curves) = bunny::run(dir, &bunny_plan, pool)?;
    times.push(("E5", t.elapsed().as_secs_f64()));

    // The hybrid's accuracy/speed frontier.
    let t = std::time::Instant::now();
    let frontier_plan = match size {
        Size::Tiny => FrontierPlan {
            spp: 2,
            reference_spp: 8,
            profile_resolution: (24, 8),
            bunny_resolution: 16,
            core_depths: vec![1.0, 5.0],
        },
        Size::Quick => FrontierPlan::quick(),
        Size::Full => FrontierPlan::full(),
    };
    let points = frontier::run(&frontier_plan, pool, &|_| {})?;
    for scene in frontier::SCENES {
        plot::save(
            &dir.join(format!("frontier-{scene}.png")),
            &frontier::figure(&points, scene),
        )?;
    }
    let json = serde_json::to_string_pretty(&points)
        .map_err(|e| crate::output::OutputError::Write(format!("cannot encode JSON: {e}")))?;
    write_atomic(&dir.join("frontier.json"), json.as_bytes())?;
    times.push(("frontier", t.elapsed().as_secs_f64()));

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
        .map_err(|e| crate::output::OutputError::Write(format!("cannot encode JSON: {e}")))?;
    write_atomic(&dir.join("e5-bunny.json"), json.as_bytes())?;
    let report = dir.join("report.md");
    write_atomic(
        &report,
        markdown(mode, &sizes, &times, &e5, &curves, &points).as_bytes(),
    )?;
    Ok(FiguresRun {
        tables,
        report,
        mode,
    })
}

fn markdown(
    mode: &str,
    sizes: &Sizes,
    times: &[(&str, f64)],
    e5: &[E5Method],
    curves: &[Convergence],
    frontier_points: &[FrontierPoint],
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
        "| variant | method | target rel. RMSE | MC seconds | method seconds | speedup |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for variant in ["thick", "thin"] {
        let find = |m: &str| {
            curves
                .iter()
                .find(|c| c.variant == variant && c.method == m)
        };
        for hybrid in ["hybrid", "hybrid-paper"] {
            let (Some(mc), Some(hy)) = (find("mc"), find(hybrid)) else {
                continue;
            };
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
                "| {variant} | {hybrid} | {target:.4} | {} | {} | {speedup} |",
                fmt(tm),
                fmt(th)
            );
        }
    }
    let _ = writeln!(s, "\n## The hybrid's accuracy/speed frontier\n");
    let _ = writeln!(s, "Every hand-off model at every core depth k, against a converged MC reference: the bias (the noise removed) and the time to a relative RMSE of 5 % and 1 % with the bias included (method §9.8). `frontier.json` has the points.\n");
    for scene in frontier::SCENES {
        let _ = writeln!(s, "![frontier {scene}](frontier-{scene}.png)");
    }
    s.push_str(&frontier::markdown(frontier_points));
    let _ = writeln!(
        s,
        "\nTotal: {:.1} s.",
        times.iter().map(|t| t.1).sum::<f64>()
    );
    s
}
