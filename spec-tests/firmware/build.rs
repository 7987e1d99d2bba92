//! For the bare-metal target only: puts `memory.x` on the linker's search path and links
//! with cortex-m-rt's `link.x` (which includes it). Done here rather than in
//! `.cargo/config.toml` so that the firmware links the same whether cargo runs in this
//! directory or at the workspace root (`cargo build -p sss-firmware --target ...`).
//! On the host the stub binary links normally.

use std::env;
use std::fs;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    if env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("none") {
        return;
    }
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::write(out.join("memory.x"), include_bytes!("memory.x")).expect("cannot write memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=--nmagic");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
