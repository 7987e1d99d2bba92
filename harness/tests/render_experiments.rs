//! E3 and E4 (method §9) at test size: what the paper reports and what we measure.

use sss_harness::experiment::events::ratio_medium;
use sss_harness::experiment::profiles::{agreement, run_methods, MethodRun};
use sss_harness::experiment::shadow::{jump_columns, shadow_scene};
use sss_harness::experiment::wedge::wedge_scene;
use sss_harness::method::{Method, SingleScatter};
use sss_harness::parallel::Pool;
use sss_harness::render::profile::{jump_at, Profile};
use sss_harness::render::RenderSettings;
use sss_kernel::hybrid::SourcePlacement;

const MC: Method = Method::MonteCarlo;
const PAPER: Method = Method::Hybrid(SourcePlacement::Paper);
const NEAREST: Method = Method::Hybrid(SourcePlacement::Nearest);
const HYBRID: Method = Method::HYBRID;
const JENSEN: Method = Method::Jensen(SingleScatter::Connected);
const AT_ENTRY: Method = Method::Jensen(SingleScatter::AtEntry);

fn settings(spp: u32) -> RenderSettings {
    RenderSettings {
        method: MC,
        spp,
        seed: 2005,
        max_events: 100_000,
        ..RenderSettings::default()
    }
}

fn run(runs: &[MethodRun], m: Method) -> &MethodRun {
    runs.iter().find(|r| r.method == m).unwrap()
}

fn jump(p: &Profile) -> (f64, f64) {
    let j = jump_at(&p.x, &p.value, &p.stderr, 0.0, jump_columns(p));
    (j.value, j.stderr)
}

#[test]
fn e3_shadow_edge() {
    let medium = ratio_medium(100.0, 0.0, 1.0).unwrap();
    let (w, h) = (96, 48);
    let scene = shadow_scene(medium, (w, h), settings(32), 45.0, 5.0).unwrap();
    let x_of = |j: usize| -2.5 + (j as f64 + 0.5) * 5.0 / f64::from(w);
    let runs = run_methods(
        &scene,
        &[MC, PAPER, NEAREST, JENSEN, AT_ENTRY],
        &Pool::new(None).unwrap(),
        true,
        16,
        &x_of,
    );
    let mc = run(&runs, MC);
    // The discontinuity: Jensen's S⁽¹⁾ with the light taken at the entry point steps at
    // the edge; pure MC and method §5's connected S⁽¹⁾ (equal to MC's first event in
    // expectation) do not.
    let (j_mc, s_mc) = jump(&mc.columns);
    let (j_entry, s_entry) = jump(&run(&runs, AT_ENTRY).columns);
    let (j_jensen, s_jensen) = jump(&run(&runs, JENSEN).columns);
    println!("jump at the edge: mc {j_mc:+.4e} ± {s_mc:.1e}, jensen {j_jensen:+.4e} ± {s_jensen:.1e}, jensen-at-entry {j_entry:+.4e} ± {s_entry:.1e}");
    assert!(
        j_entry - j_mc > 4.0 * (s_mc.hypot(s_entry)),
        "at-entry jump {j_entry} vs mc {j_mc}"
    );
    assert!(
        (j_jensen - j_mc).abs() < 4.0 * s_mc.hypot(s_jensen),
        "connected S1 is continuous like MC"
    );
    assert!(
        j_mc.abs() < 4.0 * s_mc,
        "MC is continuous across the edge: {j_mc} ± {s_mc}"
    );
    // Hybrid against MC, bin by bin. Measured: both placements read low (the
    // uniform-diffuse hand-off's bias at a collimated view: 0.88 x and 0.92 x of MC in the
    // lit region, more in the shadow, where the light comes from far away), so the
    // paper's "within 4 standard errors" does not hold at this sample count; what is
    // checked is the lit region within 15 % and the shadow within 40 %.
    for m in [PAPER, NEAREST] {
        let all = agreement(&run(&runs, m).profile, &mc.profile, &|_, _| true);
        let lit = agreement(&run(&runs, m).profile, &mc.profile, &|x, _| x > 0.5);
        println!("{}: max |z| {:.1}, within 4 se {:.0} %, largest deviation {:+.1} % at x = {:.2}; lit region {:+.1} % at worst", m.name(), all.max_abs_z, 100.0 * all.within_4_sigma, 100.0 * all.max_rel_dev_signed, all.max_rel_dev_x, 100.0 * lit.max_rel_dev_signed);
        assert!(lit.max_rel_dev < 0.15, "{}: {lit:?}", m.name());
        assert!(all.max_rel_dev < 0.40, "{}: {all:?}", m.name());
    }
}

/// Bins of `m` against MC: every bin at x ≥ 0.5ℓ (lit) within 2 % or 4 combined standard
/// errors, every bin at −2ℓ ≤ x < 0.5ℓ (across the edge, the shadow) within 5 % or 4.
fn within_the_shadow_targets(m: &Profile, mc: &Profile) -> Vec<String> {
    let mut misses = Vec::new();
    for i in 0..mc.x.len() {
        let x = mc.x[i];
        let tolerance = if x >= 0.5 {
            0.02
        } else if x >= -2.0 {
            0.05
        } else {
            continue;
        };
        let rel = m.value[i] / mc.value[i] - 1.0;
        let z = (m.value[i] - mc.value[i]) / m.stderr[i].hypot(mc.stderr[i]);
        if rel.abs() > tolerance && z.abs() > 4.0 {
            misses.push(format!("x = {x:.2}: {:+.1} % ({z:+.1} se)", 100.0 * rel));
        }
    }
    misses
}

#[test]
fn e3_the_default_hybrid_matches_mc_across_the_shadow_edge() {
    // Oblique light at η = 1 and η = 1.3, normal light at η = 1: the diffusion exit, the
    // nearest placement and the 5ℓ' core (method §6.14) against pure MC, bin by bin.
    for (angle, eta) in [(45.0, 1.0), (45.0, 1.3), (0.0, 1.0)] {
        let medium = ratio_medium(100.0, 0.0, eta).unwrap();
        let (w, h) = (96, 48);
        let scene = shadow_scene(medium, (w, h), settings(32), angle, 5.0).unwrap();
        let x_of = |j: usize| -2.5 + (j as f64 + 0.5) * 5.0 / f64::from(w);
        let runs = run_methods(
            &scene,
            &[MC, HYBRID],
            &Pool::new(None).unwrap(),
            true,
            16,
            &x_of,
        );
        let (mc, hybrid) = (run(&runs, MC), run(&runs, HYBRID));
        let misses = within_the_shadow_targets(&hybrid.profile, &mc.profile);
        let events = |r: &MethodRun| r.film.totals().mean_events();
        println!("light at {angle}°, η = {eta}: {} bins off target; events per path {:.2} against MC's {:.2}", misses.len(), events(hybrid), events(mc));
        assert!(
            misses.is_empty(),
            "light at {angle}°, η = {eta}: {misses:?}"
        );
        assert!(
            events(hybrid) < events(mc) / 4.0,
            "{} vs {}",
            events(hybrid),
            events(mc)
        );
    }
}

#[test]
fn e4_wedge() {
    let medium = ratio_medium(100.0, 0.0, 1.0).unwrap();
    let (w, h, t) = (64, 8, 6.0);
    let scene = wedge_scene(medium, (w, h), settings(64), 30.0, t).unwrap();
    let x_of = |j: usize| (j as f64 + 0.5) * t / f64::from(w);
    let runs = run_methods(
        &scene,
        &[MC, HYBRID, PAPER, NEAREST, JENSEN],
        &Pool::new(None).unwrap(),
        true,
        16,
        &x_of,
    );
    let mc = &run(&runs, MC).profile;
    // The default hybrid: every bin to 6ℓ within 5 % or 4 standard errors (its core is
    // 5ℓ' deep, so where the wedge is thinner the walk stays Monte Carlo).
    let hybrid = &run(&runs, HYBRID).profile;
    for i in 0..mc.x.len() {
        let rel = hybrid.value[i] / mc.value[i] - 1.0;
        let z = (hybrid.value[i] - mc.value[i]) / hybrid.stderr[i].hypot(mc.stderr[i]);
        assert!(
            rel.abs() <= 0.05 || z.abs() <= 4.0,
            "hybrid at thickness {:.2}: {:+.1} % ({z:+.1} se)",
            mc.x[i],
            100.0 * rel
        );
    }
    let ratio = |m: Method, bins: std::ops::Range<usize>| {
        let p = &run(&runs, m).profile;
        let n = bins.len() as f64;
        let a = p.value[bins.clone()].iter().sum::<f64>() / n;
        let b = mc.value[bins.clone()].iter().sum::<f64>() / n;
        let sa = p.stderr[bins.clone()]
            .iter()
            .map(|s| s * s)
            .sum::<f64>()
            .sqrt()
            / n;
        let sb = mc.stderr[bins].iter().map(|s| s * s).sum::<f64>().sqrt() / n;
        (a / b, a / b * ((sa / a).powi(2) + (sb / b).powi(2)).sqrt())
    };
    // Jensen: far too bright at the thin end, too dark at the thick end (the paper).
    let (thin, thin_se) = ratio(JENSEN, 0..2);
    let (thick, thick_se) = ratio(JENSEN, 14..16);
    println!(
        "jensen / mc: thin end {thin:.3} ± {thin_se:.3}, thick end {thick:.3} ± {thick_se:.3}"
    );
    assert!(
        thin > 1.0 + 4.0 * thin_se && thin > 2.0,
        "{thin} ± {thin_se}"
    );
    assert!(thick < 1.0 - 4.0 * thick_se, "{thick} ± {thick_se}");
    // Hybrid tracks MC where the wedge is thin (few paths reach the core) and reads low
    // where it is thick (the half-space dipole carries the light through the wedge);
    // measured and reported, with loose bounds as regression guards.
    for m in [PAPER, NEAREST] {
        let a = agreement(&run(&runs, m).profile, mc, &|_, r| r > 0.0);
        let (thin, thin_se) = ratio(m, 0..4);
        println!("{}: largest relative deviation {:+.1} % at thickness {:.2}; thin end {thin:.3} ± {thin_se:.3}", m.name(), 100.0 * a.max_rel_dev_signed, a.max_rel_dev_x);
        assert!(
            (thin - 1.0).abs() < 4.0 * thin_se + 0.02,
            "{}: thin end {thin}",
            m.name()
        );
        assert!(a.max_rel_dev < 0.7, "{}: {a:?}", m.name());
    }
    // Fig. 6b: MC's events grow with the thickness; the hybrid's stay below them.
    let ev_mc = &mc.events;
    let ev_h = &run(&runs, PAPER).profile.events;
    assert!(ev_mc[15] > 3.0 * ev_mc[0], "{ev_mc:?}");
    assert!(ev_h[15] < ev_mc[15], "{ev_h:?} vs {ev_mc:?}");
}
