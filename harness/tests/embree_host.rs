//! The Embree host against `sss render`: `sss-embree-render`
//! (`kernel/capi/examples/embree-host/`, a C++ host of the C ABI with Embree answering the
//! geometric queries) and this crate's renderer, on the same scene, method and seeds.
//!
//! Both draw sample k of pixel p from stream (seed, k · pixels + p) and make the same
//! estimate, but their geometry differs in rounding (Embree's ray-triangle test and BVH
//! against ours), so the images agree in distribution, not in bits. Per renderer, K
//! independent renders (seeds 1..K); per block of B × B pixels the mean over runs and its
//! SE from their spread. Bright blocks: this crate's block mean at least 10 % of the
//! brightest block's. Asserted: the image means agree within 1 % (within 3 combined SE
//! for independent runs, below), and every bright block within 3 combined SE.
//!
//! With the same seeds the two images share their random numbers, so they agree far more
//! closely than the SE (only rounding in the geometry separates them; the tests print the
//! largest per-pixel difference); with the host's seeds offset (K + 1..2K) the runs are
//! independent and the 3 SE bound is the real test. Both are run.
//!
//! The host is built by CMake (`cmake -S kernel/capi/examples/embree-host -B
//! out/embree-host && cmake --build out/embree-host`, which `.ci/run` does), so these tests
//! are ignored unless asked for: `cargo test --release -p sss-harness --test embree_host --
//! --ignored`. `SSS_EMBREE_RENDER` overrides the host's path. The first test is CI's small
//! version on the built-in bunny (no download); the second takes its scene and sizes from
//! the environment (`SSS_AGREE_SCENE`, `SSS_AGREE_RESOLUTION`, `SSS_AGREE_SPP`,
//! `SSS_AGREE_RUNS`, `SSS_AGREE_BLOCK`, `SSS_AGREE_METHODS`), for the full-size anchor.

use std::path::{Path, PathBuf};
use std::process::Command;

use sss_harness::method::Method;
use sss_harness::parallel::Pool;
use sss_harness::render::{self, Stop};
use sss_harness::scene::parse_scene;

fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn host() -> PathBuf {
    let path = std::env::var_os("SSS_EMBREE_RENDER").map_or_else(
        || repository().join("out/embree-host/sss-embree-render"),
        PathBuf::from,
    );
    assert!(
        path.exists(),
        "no Embree host at {} (cmake -S kernel/capi/examples/embree-host -B out/embree-host \
         && cmake --build out/embree-host)",
        path.display()
    );
    path
}

/// The scene's text at `width` × `height`, with its mesh path made absolute.
fn scene_text(scene: &str, width: u32, height: u32) -> String {
    let path = repository().join(scene);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let resolution = "resolution = [256, 256]";
    assert!(text.contains(resolution), "{scene} changed");
    let root = repository().canonicalize().unwrap();
    text.replace(resolution, &format!("resolution = [{width}, {height}]"))
        .replace(
            "path = \"out/",
            &format!("path = \"{}/out/", root.display()),
        )
        .replace(
            "path = \"harness/",
            &format!("path = \"{}/harness/", root.display()),
        )
}

/// A PFM (RGB, little-endian, rows bottom-up) as channel 0, rows top-down.
fn read_pfm(path: &Path) -> (u32, u32, Vec<f64>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = 0;
    let mut at = 0;
    while lines < 3 {
        if bytes[at] == b'\n' {
            lines += 1;
        }
        at += 1;
    }
    let header = std::str::from_utf8(&bytes[..at]).unwrap();
    let t: Vec<&str> = header.split_whitespace().collect();
    assert_eq!(t[0], "PF", "{header}");
    let (w, h): (u32, u32) = (t[1].parse().unwrap(), t[2].parse().unwrap());
    assert!(t[3].starts_with('-'), "little-endian");
    let floats: Vec<f32> = bytes[at..]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    assert_eq!(floats.len(), (w * h * 3) as usize);
    let mut image = vec![0.0; (w * h) as usize];
    for row in 0..h {
        let from = (h - 1 - row) * w * 3;
        for column in 0..w {
            image[(row * w + column) as usize] = f64::from(floats[(from + column * 3) as usize]);
        }
    }
    (w, h, image)
}

/// Channel 0 of `sss render`'s image (this crate's renderer, in process).
fn ours(text: &str, method: Method, spp: u32, seed: u64) -> Vec<f64> {
    let mut scene = parse_scene("agreement", text).unwrap();
    scene.settings.method = method;
    scene.settings.spp = spp;
    scene.settings.seed = seed;
    let pool = Pool::new(None).unwrap();
    let progress = render::progress_bar(0, "test", true);
    render::render(&scene, &pool, &progress, &Stop::never())
        .film
        .image()
        .iter()
        .map(|p| f64::from(p[0]))
        .collect()
}

/// Channel 0 of the Embree host's image.
fn theirs(text: &str, method: &str, spp: u32, seed: u64, size: (u32, u32)) -> Vec<f64> {
    let dir = std::env::temp_dir().join(format!("sss-embree-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // One file per scene text, so that tests running at once do not share one.
    let key = {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        text.hash(&mut h);
        h.finish()
    };
    let scene = dir.join(format!("{key:016x}.toml"));
    std::fs::write(&scene, text).unwrap();
    let out = dir.join(format!("{key:016x}-{method}-{seed}.pfm"));
    let status = Command::new(host())
        .arg(&scene)
        .args(["--method", method, "--spp", &spp.to_string()])
        .args(["--seed", &seed.to_string()])
        .args(["--resolution", &size.0.to_string(), &size.1.to_string()])
        .arg("--out")
        .arg(&out)
        .status()
        .expect("cannot run the Embree host");
    assert!(status.success(), "the Embree host failed: {status}");
    let (w, h, image) = read_pfm(&out);
    assert_eq!((w, h), size);
    image
}

/// Per pixel: the mean over runs and the SE of that mean, summed into blocks.
struct Runs {
    mean: Vec<f64>,
    runs: Vec<Vec<f64>>,
}

impl Runs {
    fn new(runs: Vec<Vec<f64>>) -> Self {
        let n = runs[0].len();
        let k = runs.len() as f64;
        let mean = (0..n)
            .map(|i| runs.iter().map(|r| r[i]).sum::<f64>() / k)
            .collect();
        Self { mean, runs }
    }

    /// Each run's mean over the pixels `pixels`.
    fn over(&self, pixels: &[usize]) -> Vec<f64> {
        self.runs
            .iter()
            .map(|r| pixels.iter().map(|&i| r[i]).sum::<f64>() / pixels.len() as f64)
            .collect()
    }
}

/// The mean of `v` and the SE of that mean.
fn mean_se(v: &[f64]) -> (f64, f64) {
    let k = v.len() as f64;
    let m = v.iter().sum::<f64>() / k;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (k - 1.0);
    (m, (var / k).sqrt())
}

struct Agreement {
    ratio: f64,
    mean_z: f64,
    bright_blocks: usize,
    worst_z: f64,
}

#[allow(clippy::too_many_arguments)] // the scene and its sizes, kept flat
fn agreement(
    scene: &str,
    method: Method,
    host_method: &str,
    size: (u32, u32),
    spp: u32,
    runs: u64,
    block: u32,
    offsets: &[u64],
) -> Vec<Agreement> {
    let text = scene_text(scene, size.0, size.1);
    let a = Runs::new((1..=runs).map(|s| ours(&text, method, spp, s)).collect());
    offsets
        .iter()
        .map(|&offset| {
            compare(
                scene,
                &a,
                &text,
                host_method,
                (size, spp, runs, block),
                offset,
            )
        })
        .collect()
}

/// This crate's runs `a` against the host's with seeds offset by `offset`.
fn compare(
    scene: &str,
    a: &Runs,
    text: &str,
    host_method: &str,
    (size, spp, runs, block): ((u32, u32), u32, u64, u32),
    offset: u64,
) -> Agreement {
    let b = Runs::new(
        (1..=runs)
            .map(|s| theirs(text, host_method, spp, s + offset, size))
            .collect(),
    );
    // Per pixel, run 1 against the host's run 1: the largest difference relative to the
    // image's mean.
    let image_mean = a.runs[0].iter().sum::<f64>() / a.runs[0].len() as f64;
    let largest = a.runs[0]
        .iter()
        .zip(&b.runs[0])
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / image_mean;
    let all: Vec<usize> = (0..a.mean.len()).collect();
    let (ma, sa) = mean_se(&a.over(&all));
    let (mb, sb) = mean_se(&b.over(&all));
    let mean_z = (mb - ma) / sa.hypot(sb);
    let (w, h) = size;
    let mut blocks = vec![];
    for by in 0..h / block {
        for bx in 0..w / block {
            let pixels: Vec<usize> = (0..block * block)
                .map(|k| ((by * block + k / block) * w + bx * block + k % block) as usize)
                .collect();
            let (ma, sa) = mean_se(&a.over(&pixels));
            let (mb, sb) = mean_se(&b.over(&pixels));
            blocks.push((ma, (mb - ma) / sa.hypot(sb)));
        }
    }
    let brightest = blocks.iter().map(|b| b.0).fold(0.0, f64::max);
    let bright: Vec<f64> = blocks
        .iter()
        .filter(|b| b.0 >= 0.1 * brightest)
        .map(|b| b.1)
        .collect();
    let worst_z = bright.iter().map(|z| z.abs()).fold(0.0, f64::max);
    let result = Agreement {
        ratio: mb / ma,
        mean_z,
        bright_blocks: bright.len(),
        worst_z,
    };
    eprintln!(
        "{scene} {host_method} {}x{} {spp} spp x {runs} runs, host seeds +{offset}: mean ours \
         {ma:.6e} ± {sa:.1e}, Embree {mb:.6e} ± {sb:.1e} (ratio {:.5}, {:+.2} SE); {} bright \
         {block}x{block} blocks, worst |z| {:.2}; largest pixel difference {largest:.2e} of \
         the mean",
        w, h, result.ratio, result.mean_z, result.bright_blocks, result.worst_z
    );
    result
}

/// The means within 1 % (with shared seeds) or within 3 SE (independent runs, whose
/// spread may exceed 1 % at small sizes), and every bright block within 3 SE.
fn assert_agrees(r: &Agreement, what: &str, independent: bool) {
    assert!(r.bright_blocks > 0, "{what}: no bright block");
    if independent {
        assert!(
            r.mean_z.abs() < 3.0,
            "{what}: means {:+.2} SE apart",
            r.mean_z
        );
    } else {
        assert!(
            (r.ratio - 1.0).abs() < 0.01,
            "{what}: mean ratio {}",
            r.ratio
        );
    }
    assert!(
        r.worst_z < 3.0,
        "{what}: a bright block at {:.2} SE",
        r.worst_z
    );
}

#[test]
#[ignore = "needs the Embree host, built by CMake (module docs)"]
fn embree_host_agrees_with_sss_render_on_the_builtin_bunny() {
    let scene = "harness/scenes/bunny-builtin-anchor-thin.toml";
    for (method, name) in [(Method::MonteCarlo, "mc"), (Method::HYBRID_PAPER, "hybrid")] {
        let r = agreement(scene, method, name, (64, 64), 4, 8, 16, &[0, 8]);
        assert_agrees(&r[0], name, false);
        assert_agrees(&r[1], name, true);
    }
}

#[test]
#[ignore = "needs the Embree host, built by CMake; sized by the environment (module docs)"]
fn embree_host_agrees_with_sss_render_on_a_scene_from_the_environment() {
    let var = |k: &str, d: &str| std::env::var(k).unwrap_or_else(|_| d.to_string());
    let scene = var("SSS_AGREE_SCENE", "harness/scenes/bunny-anchor.toml");
    let r: Vec<u32> = var("SSS_AGREE_RESOLUTION", "256 256")
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let spp: u32 = var("SSS_AGREE_SPP", "4").parse().unwrap();
    let runs: u64 = var("SSS_AGREE_RUNS", "4").parse().unwrap();
    let block: u32 = var("SSS_AGREE_BLOCK", "32").parse().unwrap();
    let mut results = vec![];
    for name in var("SSS_AGREE_METHODS", "mc hybrid").split_whitespace() {
        let method = if name == "mc" {
            Method::MonteCarlo
        } else {
            Method::HYBRID_PAPER
        };
        let found = agreement(
            &scene,
            method,
            name,
            (r[0], r[1]),
            spp,
            runs,
            block,
            &[0, runs],
        );
        results.push((name.to_string(), found));
    }
    for (name, found) in &results {
        assert_agrees(&found[0], name, false);
        assert_agrees(&found[1], name, true);
    }
}

#[test]
#[ignore = "needs the Embree host, built by CMake (module docs)"]
fn embree_host_image_does_not_depend_on_the_thread_count() {
    let dir = std::env::temp_dir().join(format!("sss-embree-threads-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    let text = scene_text("harness/scenes/bunny-builtin-anchor-thin.toml", 48, 48);
    std::fs::write(&scene, text).unwrap();
    let images: Vec<Vec<u8>> = ["1", "2", "3"]
        .iter()
        .map(|threads| {
            let out = dir.join(format!("{threads}.pfm"));
            let status = Command::new(host())
                .arg(&scene)
                .args(["--method", "hybrid", "--spp", "2", "--threads", threads])
                .arg("--out")
                .arg(&out)
                .status()
                .expect("cannot run the Embree host");
            assert!(status.success());
            std::fs::read(&out).unwrap()
        })
        .collect();
    assert!(images[0] == images[1] && images[0] == images[2]);
}
