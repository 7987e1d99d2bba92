//! The same bits through C: `tests/c/same_bits.c`, linked against the staticlib, prints
//! what the C API computes as hex bit patterns, each line with its inputs; this test
//! recomputes every line through the kernel's Rust API and asserts bit equality. The walks
//! run on the half-space and the slab through surface callbacks written in C
//! (`examples/c/planes.c`), with the tally and the light connection in C; the golden
//! parts driven from C (`examples/c/golden_parts.c`) must hash like `sss_golden`'s.

mod common;

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::OnceLock;

use sss_kernel::dipole::{Dipole, DipolePair, DipoleTerm, RadiusSample};
use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::flight::transmittance;
use sss_kernel::frame::unit_or_z;
use sss_kernel::fresnel::fresnel_transmittance;
use sss_kernel::geometry::{HalfSpace, ProbeSurface, Slab, SurfacePoint};
use sss_kernel::hybrid::{rda, IsotropicSource, SourcePlacement};
use sss_kernel::incidence::IncidenceSampler;
use sss_kernel::rng::{self, unit_f32, unit_f64};
use sss_kernel::walk::{
    eye_walk, photon_walk, refract_in, Absorption, Connection, Irradiance, LightSample, Method,
    Outcome, PathStart, PlanarHandoff, ProbeHandoff, Tally, WalkConfig, WalkSummary,
};
use sss_kernel::{DiffuseFresnel, Medium, Rng, Vec3};

/// The program's output, built and run once for all the tests of this file.
fn output() -> &'static str {
    static OUTPUT: OnceLock<String> = OnceLock::new();
    OUTPUT.get_or_init(|| {
        let exe = common::build(
            "same_bits",
            &[
                "tests/c/same_bits.c",
                "examples/c/golden_parts.c",
                "examples/c/planes.c",
            ],
            common::Link::Static,
        );
        let out = common::run(&exe, &[]);
        let text = String::from_utf8(out.stdout).expect("ASCII output");
        assert!(
            out.status.success(),
            "same_bits failed ({}):\n{}{}",
            out.status,
            text.lines()
                .filter(|l| l.starts_with("failure"))
                .collect::<Vec<_>>()
                .join("\n"),
            String::from_utf8_lossy(&out.stderr)
        );
        text
    })
}

fn lines_of<'a>(kind: &str) -> Vec<&'a str> {
    let prefix = format!("{kind} ");
    let lines: Vec<&str> = output()
        .lines()
        .filter(|l| l.starts_with(&prefix))
        .collect();
    assert!(!lines.is_empty(), "no `{kind}` lines");
    lines
}

fn h32(x: f32) -> String {
    format!("{:08x}", x.to_bits())
}
fn h64(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}
fn hv(v: Vec3) -> String {
    format!("{} {} {}", h32(v.x), h32(v.y), h32(v.z))
}
fn f32_of(tok: &str) -> f32 {
    f32::from_bits(u32::from_str_radix(tok, 16).expect("f32 bits"))
}
fn f64_of(tok: &str) -> f64 {
    f64::from_bits(u64::from_str_radix(tok, 16).expect("f64 bits"))
}
fn u64_of(tok: &str) -> u64 {
    u64::from_str_radix(tok, 16).expect("u64")
}
fn vec_of(t: &[&str]) -> Vec3 {
    Vec3::new(f32_of(t[0]), f32_of(t[1]), f32_of(t[2]))
}

/// The media of the program, by index, rebuilt from their `medium` lines with the Rust
/// API (and checked against the record the C API wrote).
fn media() -> &'static HashMap<usize, Medium> {
    static MEDIA: OnceLock<HashMap<usize, Medium>> = OnceLock::new();
    MEDIA.get_or_init(|| {
        let mut map = HashMap::new();
        for line in lines_of("medium") {
            let t: Vec<&str> = line.split(' ').collect();
            let index: usize = t[1].parse().unwrap();
            let (a, s, g, eta) = (f32_of(t[2]), f32_of(t[3]), f32_of(t[4]), f32_of(t[5]));
            let k = f32_of(t[6]);
            let mut m = Medium::new(a, s, g, eta).expect("a valid medium");
            if t[7] == "1" {
                m = m.with_diffuse_fresnel(DiffuseFresnel::Exact).unwrap();
            }
            if k != 1.0 {
                m = m.with_core_depth_factor(k).unwrap();
            }
            let record = format!(
                "medium {index} {} {} {} {} {} {}",
                h32(m.sigma_a()),
                h32(m.sigma_s()),
                h32(m.g()),
                h32(m.eta()),
                h32(m.core_depth_factor()),
                u32::from(m.diffuse_fresnel() == DiffuseFresnel::Exact)
            );
            assert_eq!(line, record, "the C API's medium record");
            map.insert(index, m);
        }
        map
    })
}

fn medium(tok: &str) -> &'static Medium {
    &media()[&tok.parse::<usize>().unwrap()]
}

/// Asserts that every line of `kind` equals what `expected` recomputes from its tokens.
fn check_lines(kind: &str, expected: impl Fn(&[&str]) -> String) {
    let lines = lines_of(kind);
    for line in &lines {
        let t: Vec<&str> = line.split(' ').collect();
        assert_eq!(*line, expected(&t), "C and Rust differ");
    }
}

fn sample_line(s: &RadiusSample) -> String {
    let term = u32::from(s.term == DipoleTerm::Virtual);
    format!(
        "{} {} {} {term}",
        h32(s.radius),
        h32(s.pdf),
        h32(s.area_pdf)
    )
}

#[test]
fn the_abi_version_is_the_headers() {
    let line = lines_of("abi")[0];
    let v = format!("{:08x}", sss_capi::SSS_ABI_VERSION);
    assert_eq!(line, format!("abi {v} {v}"));
}

#[test]
fn media_and_derived_quantities() {
    assert_eq!(media().len(), 8);
    check_lines("derived", |t| {
        let m = medium(t[1]);
        let values = [
            m.sigma_t(),
            m.albedo(),
            m.reduced_sigma_s(),
            m.reduced_sigma_t(),
            m.reduced_albedo(),
            m.mean_free_path(),
            m.transport_mfp(),
            m.diffusion_coefficient(),
            m.sigma_tr(),
            m.diffuse_fresnel_reflectance(),
            m.boundary_a(),
            m.core_depth(),
        ];
        let hex: Vec<String> = values.iter().map(|&x| h32(x)).collect();
        format!("derived {} {}", t[1], hex.join(" "))
    });
}

#[test]
fn jensen_dipole_on_a_grid_of_radii_and_media() {
    check_lines("total", |t| {
        let d = Dipole::new(medium(t[1]));
        format!("total {} {}", t[1], h64(d.rd_total()))
    });
    check_lines("rd", |t| {
        let d = Dipole::new(medium(t[1]));
        format!("rd {} {} {}", t[1], t[2], h32(d.rd(f32_of(t[2]))))
    });
    check_lines("ring", |t| {
        let d = Dipole::new(medium(t[1]));
        let v = d.rd_ring(f32_of(t[2]), f32_of(t[3]));
        format!("ring {} {} {} {}", t[1], t[2], t[3], h64(v))
    });
    check_lines("sample", |t| {
        let d = Dipole::new(medium(t[1]));
        let s = d.sample_radius(f32_of(t[2]), f32_of(t[3]));
        format!("sample {} {} {} {}", t[1], t[2], t[3], sample_line(&s))
    });
}

#[test]
fn corrected_dipole_and_pairs() {
    check_lines("rda", |t| {
        let d = Dipole::new(medium(t[1]));
        let v = rda(&d, f32_of(t[2]), f32_of(t[3]));
        format!("rda {} {} {} {}", t[1], t[2], t[3], h32(v))
    });
    let pair = |t: &[&str]| -> DipolePair {
        let d = Dipole::new(medium(t[1]));
        match t[2] {
            "0" => *d.pair(),
            _ => d.corrected(f32_of(t[3])),
        }
    };
    let head = |t: &[&str]| format!("{} {} {} {}", t[0], t[1], t[2], t[3]);
    check_lines("pair", |t| {
        let p = pair(t);
        format!(
            "{} {} {} {} {} {}",
            head(t),
            h64(p.sigma_tr()),
            h64(p.z_r()),
            h64(p.z_v()),
            h64(p.p_real()),
            h64(p.p_virtual())
        )
    });
    check_lines("pair-total", |t| {
        format!("{} {}", head(t), h64(pair(t).total()))
    });
    check_lines("pair-eval", |t| {
        format!("{} {} {}", head(t), t[4], h64(pair(t).eval(f64_of(t[4]))))
    });
    check_lines("pair-cdf", |t| {
        format!("{} {} {}", head(t), t[4], h64(pair(t).cdf(f64_of(t[4]))))
    });
    check_lines("pair-ring", |t| {
        let v = pair(t).ring(f64_of(t[4]), f64_of(t[5]));
        format!("{} {} {} {}", head(t), t[4], t[5], h64(v))
    });
    check_lines("pair-sample", |t| {
        let s = pair(t).sample_radius(f32_of(t[4]), f32_of(t[5]));
        format!("{} {} {} {}", head(t), t[4], t[5], sample_line(&s))
    });
}

#[test]
fn rng_streams() {
    check_lines("stream", |t| {
        let words = rng::stream_state(u64_of(t[1]), u64_of(t[2]));
        let hex: Vec<String> = words.iter().map(|w| format!("{w:016x}")).collect();
        format!("stream {} {} {}", t[1], t[2], hex.join(" "))
    });
    check_lines("draws", |t| {
        let mut s = rng::stream(u64_of(t[1]), u64_of(t[2]));
        let mut out = vec![];
        for _ in 0..4 {
            out.push(format!("{:016x}", s.next_u64()));
        }
        for _ in 0..4 {
            out.push(format!("{:08x}", s.next_u32()));
        }
        for _ in 0..4 {
            out.push(h32(unit_f32(&mut s)));
            out.push(h64(unit_f64(&mut s)));
        }
        format!("draws {} {} {}", t[1], t[2], out.join(" "))
    });
    check_lines("mix64", |t| {
        format!("mix64 {} {:016x}", t[1], rng::mix64(u64_of(t[1])))
    });
}

#[test]
fn refraction_and_fresnel() {
    check_lines("unit", |t| {
        format!(
            "unit {} {}",
            t[1..4].join(" "),
            hv(unit_or_z(vec_of(&t[1..4])))
        )
    });
    check_lines("refract", |t| {
        let r = refract_in(vec_of(&t[1..4]), Vec3::Z, f32_of(t[4]));
        format!(
            "refract {} {} {} {} {}",
            t[1..4].join(" "),
            t[4],
            hv(r.direction),
            h32(r.transmittance),
            h32(r.specular)
        )
    });
    check_lines("fresnel", |t| {
        let v = fresnel_transmittance(f32_of(t[1]), f32_of(t[2]));
        format!("fresnel {} {} {}", t[1], t[2], h32(v))
    });
}

/// The lines one walk writes, from the tally and the light callbacks, in event order.
type Log = RefCell<Vec<String>>;

struct LogTally<'a>(&'a Log);

impl Tally for LogTally<'_> {
    fn exit(&mut self, p: Vec3, d: Vec3, w: f32) {
        self.0
            .borrow_mut()
            .push(format!("exit {} {} {}", hv(p), hv(d), h32(w)));
    }
    fn switch(&mut self, s: &IsotropicSource) {
        self.0.borrow_mut().push(format!(
            "switch {} {} {} {} {} {}",
            hv(s.position),
            hv(s.centre),
            hv(s.normal),
            h32(s.depth),
            h32(s.weight),
            s.events
        ));
    }
    fn absorb(&mut self, p: Vec3, w: f32) {
        self.0
            .borrow_mut()
            .push(format!("absorb {} {}", hv(p), h32(w)));
    }
    fn roulette(&mut self, p: Vec3, before: f32, after: f32) {
        self.0
            .borrow_mut()
            .push(format!("roulette {} {} {}", hv(p), h32(before), h32(after)));
    }
    fn truncate(&mut self, p: Vec3, w: f32) {
        self.0
            .borrow_mut()
            .push(format!("truncate {} {}", hv(p), h32(w)));
    }
}

/// The C program's light: straight down on the top face, seen 3/4 of the time.
#[derive(Clone, Copy)]
struct Light<'a> {
    sigma_t: f32,
    entering: f32,
    log: &'a Log,
}

impl Connection for Light<'_> {
    fn sample_light<R: Rng + ?Sized>(&mut self, p: Vec3, rng: &mut R) -> Option<LightSample> {
        let xi = unit_f32(rng);
        let depth = -p.z;
        if xi >= 0.75 || depth.is_nan() || depth < 0.0 {
            self.log.borrow_mut().push(format!("light {} 0", hv(p)));
            return None;
        }
        let value = self.entering / 0.75 * transmittance(self.sigma_t, depth);
        self.log
            .borrow_mut()
            .push(format!("light {} {}", hv(p), h32(value)));
        Some(LightSample {
            direction: Vec3::NEG_Z,
            value,
        })
    }
}

impl Irradiance for Light<'_> {
    fn irradiance(&mut self, p: Vec3, n: Vec3, _exit: &ExitLobe) -> f32 {
        let e = if n.z > 0.0 { self.entering * n.z } else { 0.0 };
        self.log
            .borrow_mut()
            .push(format!("irradiance {} {} {}", hv(p), hv(n), h32(e)));
        e
    }
}

fn summary_lines(log: &Log, s: &WalkSummary, rng: &mut impl Rng) {
    let l = &s.ledger;
    let outcome = match s.outcome {
        Outcome::Exited => 1,
        Outcome::Absorbed => 2,
        Outcome::Rouletted => 3,
        Outcome::Switched => 4,
        Outcome::Truncated => 5,
    };
    log.borrow_mut().push(format!(
        "summary {} {} {outcome} 0 {} {} {} {} {} {}",
        s.events,
        s.reflections,
        h64(l.incident),
        h64(l.exited),
        h64(l.absorbed),
        h64(l.dipole),
        h64(l.truncated),
        h64(l.roulette)
    ));
    log.borrow_mut()
        .push(format!("next {:016x}", rng.next_u64()));
}

const INCIDENT: [Vec3; 5] = [
    Vec3::new(0.0, 0.0, -1.0),
    Vec3::new(0.5, 0.0, -1.0),
    Vec3::new(1.0, 0.3, -1.0),
    Vec3::new(-2.0, 1.0, -0.5),
    Vec3::new(1.0, 0.0, -0.01),
];

/// The block of lines the walk of header `header` writes, recomputed through the Rust API
/// on the kernel's own half-space or slab.
fn walk_block(header: &str) -> Vec<String> {
    let t: Vec<&str> = header.split(' ').collect();
    let eye = t[1] == "1";
    let thickness = f32_of(t[2]);
    let method = match t[3] {
        "0" => Method::MonteCarlo,
        "1" => Method::Hybrid(SourcePlacement::Paper),
        _ => Method::Hybrid(SourcePlacement::Nearest),
    };
    let config = WalkConfig {
        method,
        absorption: if t[4] == "1" {
            Absorption::Analog
        } else {
            Absorption::Implicit
        },
        max_events: t[5].parse().unwrap(),
        ..WalkConfig::default()
    };
    let m = medium(t[6]);
    let (seed, index) = (u64_of(t[7]), u64_of(t[8]));
    let incident = unit_or_z(INCIDENT[t[9].parse::<usize>().unwrap()]);
    let handoff = t[10].parse::<u32>().unwrap();
    let r = refract_in(incident, Vec3::Z, m.eta());
    let start = PathStart {
        entry: SurfacePoint {
            point: Vec3::ZERO,
            normal: Vec3::Z,
            distance: 0.0,
        },
        direction: r.direction,
        weight: r.transmittance,
    };
    let log: Log = RefCell::new(vec![header.to_string()]);
    if thickness > 0.0 {
        run_walk(
            &log,
            &Slab::new(thickness),
            m,
            &config,
            &start,
            eye,
            handoff,
            seed,
            index,
        );
    } else {
        run_walk(
            &log, &HalfSpace, m, &config, &start, eye, handoff, seed, index,
        );
    }
    log.borrow_mut().push("end".to_string());
    log.into_inner()
}

#[allow(clippy::too_many_arguments)]
fn run_walk<S: ProbeSurface>(
    log: &Log,
    surface: &S,
    m: &Medium,
    config: &WalkConfig,
    start: &PathStart,
    eye: bool,
    handoff: u32,
    seed: u64,
    index: u64,
) {
    let mut rng = rng::stream(seed, index);
    let mut tally = LogTally(log);
    if !eye {
        let s = photon_walk(m, surface, config, start, &mut tally, &mut rng);
        summary_lines(log, &s, &mut rng);
        return;
    }
    let mut light = Light {
        sigma_t: m.sigma_t(),
        entering: 2.0 * fresnel_transmittance(m.eta(), 1.0),
        log,
    };
    let dipole = Dipole::new(m);
    let s = if handoff == 2 {
        let mut sampler = IncidenceSampler::new();
        let mut probe = ProbeHandoff {
            surface,
            dipole: &dipole,
            irradiance: light,
            sampler: &mut sampler,
            exit: ExitWeight::diffuse(m),
        };
        eye_walk(
            m, surface, config, start, &mut light, &mut probe, &mut tally, &mut rng,
        )
    } else if handoff == 1 {
        let mut handoff = PlanarHandoff {
            dipole: &dipole,
            irradiance: light,
            exit: ExitWeight::diffuse(m),
        };
        eye_walk(
            m,
            surface,
            config,
            start,
            &mut light,
            &mut handoff,
            &mut tally,
            &mut rng,
        )
    } else {
        eye_walk(
            m,
            surface,
            config,
            start,
            &mut light,
            &mut (),
            &mut tally,
            &mut rng,
        )
    };
    log.borrow_mut()
        .push(format!("eye {} {}", h64(s.directional), h64(s.diffuse)));
    summary_lines(log, &s.walk, &mut rng);
}

/// The walk blocks of the program: each from its `walk` line to its `end` line.
fn walk_blocks() -> Vec<Vec<&'static str>> {
    let mut blocks = vec![];
    let mut current: Option<Vec<&str>> = None;
    for line in output().lines() {
        if line.starts_with("walk ") {
            current = Some(vec![line]);
        } else if let Some(block) = current.as_mut() {
            block.push(line);
            if line == "end" {
                blocks.extend(current.take());
            }
        }
    }
    blocks
}

fn check_walks(eye: bool) {
    let blocks: Vec<_> = walk_blocks()
        .into_iter()
        .filter(|b| b[0].split(' ').nth(1) == Some(if eye { "1" } else { "0" }))
        .collect();
    assert!(blocks.len() > 100, "{} walks", blocks.len());
    let mut surfaces = std::collections::BTreeSet::new();
    for block in &blocks {
        let expected = walk_block(block[0]);
        surfaces.insert(block[0].split(' ').nth(2).unwrap().to_string());
        if block.len() != expected.len() || block.iter().zip(&expected).any(|(a, b)| a != b) {
            let at = block
                .iter()
                .zip(&expected)
                .position(|(a, b)| a != b)
                .unwrap_or(block.len().min(expected.len()));
            panic!(
                "walk `{}` differs at line {at}:\n  C:    {:?}\n  Rust: {:?}",
                block[0],
                block.get(at),
                expected.get(at)
            );
        }
    }
    // The half-space (thickness 0) and two slabs.
    assert_eq!(surfaces.len(), 3, "{surfaces:?}");
}

#[test]
fn photon_walks_through_c_surface_callbacks_give_the_kernels_bits() {
    check_walks(false);
    let text = output();
    for event in ["exit ", "switch ", "absorb ", "roulette ", "truncate "] {
        assert!(text.contains(event), "no {event}event in the photon walks");
    }
}

#[test]
fn eye_walks_through_c_callbacks_give_the_kernels_bits() {
    check_walks(true);
    let text = output();
    assert!(text.contains("\nirradiance "), "no planar hand-off");
    let probe_diffuse = walk_blocks()
        .iter()
        .filter(|b| b[0].ends_with(" 2"))
        .filter(|b| {
            b.iter()
                .any(|l| l.starts_with("eye ") && !l.ends_with(" 0000000000000000"))
        })
        .count();
    assert!(
        probe_diffuse > 10,
        "{probe_diffuse} probe hand-offs with light"
    );
    assert!(text.contains("\nlight "), "no light connection");
}

#[test]
fn golden_parts_driven_from_c_hash_like_sss_golden() {
    let lines = lines_of("golden");
    assert_eq!(lines.len(), 9);
    for line in lines {
        let t: Vec<&str> = line.split(' ').collect();
        let part = sss_golden::PARTS
            .iter()
            .find(|p| p.name == t[1])
            .unwrap_or_else(|| panic!("no golden part {}", t[1]));
        let r = sss_golden::run_part(part);
        let expected = format!(
            "golden {} {:016x} {} {} 0",
            r.name, r.hash, r.values, r.nans
        );
        assert_eq!(line, expected);
    }
}

#[test]
fn the_program_ran_every_line_without_a_failure() {
    let last = output().lines().last().unwrap();
    let t: Vec<&str> = last.split(' ').collect();
    assert_eq!(t[0], "done");
    assert_eq!(t[2], "0", "{last}");
    assert_eq!(t[1].parse::<usize>().unwrap() + 1, output().lines().count());
}
