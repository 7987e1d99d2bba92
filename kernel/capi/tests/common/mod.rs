//! Builds C programs against this crate's staticlib or cdylib, as cargo left them next to
//! the test binary (`target/<profile>/deps/libsss_capi.a` and `.so`: cargo builds every
//! crate type of the library for the integration tests, under names without a hash), and
//! runs them.

#![allow(dead_code)] // each test binary uses part of it

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// How a C program links the library.
#[derive(Clone, Copy, Debug)]
pub enum Link {
    /// `libsss_capi.a` and the system libraries Rust's std needs.
    Static,
    /// `libsss_capi.so` (or `.dylib`), found at run time through an rpath.
    Dynamic,
}

/// This crate's directory (`kernel/capi`).
pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Where cargo put the library's artifacts: the directory of the test binary.
fn artifact_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    exe.parent()
        .expect("the test binary's directory")
        .to_path_buf()
}

/// The C compiler: `$CC`, else `cc`.
pub fn c_compiler() -> String {
    std::env::var("CC").unwrap_or_else(|_| "cc".to_string())
}

/// The flags every C file here is compiled with: C11, warnings as errors, and no
/// contraction of `a * b + c` into a fused multiply-add (the determinism promise).
pub const C_FLAGS: [&str; 7] = [
    "-std=c11",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-ffp-contract=off",
];

/// System libraries a static Rust library with std needs on this host
/// (`rustc --print native-static-libs`).
fn native_libs() -> &'static [&'static str] {
    if cfg!(target_os = "macos") {
        &["-lSystem", "-lc", "-lm"]
    } else {
        &[
            "-lgcc_s",
            "-lutil",
            "-lrt",
            "-lpthread",
            "-lm",
            "-ldl",
            "-lc",
        ]
    }
}

/// Compiles `sources` (paths relative to this crate) into the program `name`, linked as
/// `link` says, in this test's temporary directory; panics with the compiler's output on
/// failure.
pub fn build(name: &str, sources: &[&str], link: Link) -> PathBuf {
    let out_dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi-c");
    std::fs::create_dir_all(&out_dir).expect("cannot create the output directory");
    let exe = out_dir.join(name);
    let dir = crate_dir();
    let libs = artifact_dir();
    let mut cmd = Command::new(c_compiler());
    cmd.args(C_FLAGS)
        .arg("-I")
        .arg(dir.join("include"))
        .arg("-I")
        .arg(dir.join("examples/c"));
    for source in sources {
        cmd.arg(dir.join(source));
    }
    cmd.arg("-o").arg(&exe);
    match link {
        Link::Static => {
            let lib = libs.join("libsss_capi.a");
            assert!(lib.exists(), "no staticlib at {}", lib.display());
            cmd.arg(lib).args(native_libs());
        }
        Link::Dynamic => {
            cmd.arg("-L")
                .arg(&libs)
                .arg("-lsss_capi")
                .arg(format!("-Wl,-rpath,{}", libs.display()))
                .arg("-lm");
        }
    }
    let output = cmd.output().expect("cannot run the C compiler");
    assert!(
        output.status.success(),
        "{} failed:\n{}{}",
        c_compiler(),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    exe
}

/// Runs `exe` with `args` and returns what it did.
pub fn run(exe: &Path, args: &[&str]) -> Output {
    Command::new(exe)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", exe.display()))
}
