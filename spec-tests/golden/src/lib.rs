//! # sss-golden
//!
//! The cross-platform determinism check of method §8: a fixed workload over `sss-kernel`
//! and one 64-bit FNV-1a hash over the bit patterns of everything it computes. The same
//! hash must come out on x86_64 Linux, aarch64 Linux, a bare-metal Cortex-M4F
//! (`thumbv7em-none-eabihf`) and wasm32-wasip1, in release and debug builds; the expected
//! value is committed in `spec-tests/golden/EXPECTED_HASH` and `run-all.sh` checks all four.
//!
//! The workload, in [`PARTS`] order:
//! - the samplers and tables: random streams, HG sampling/evaluation/inversion over a
//!   (g, ξ) grid, directions, free flight, frames, Fresnel and F_dr, the media's derived
//!   quantities, the dipole tables of eight media (R_d, ring integrals, totals, the exact
//!   radial sampler, corrected pairs R_da), Wright ω and W₀, the surfaces and the hybrid's
//!   source placement;
//! - photon walks, pure Monte Carlo and hybrid with the `Paper` and `Nearest` placements,
//!   on the half-space and on `Wedge::new(0.3)`, for three media (9 216 photons in all);
//! - eye walks with a simple analytic light connection and the planar hand-off on both
//!   surfaces (2 304 paths).
//!
//! Each part has its own hash ([`run_parts`]), so a mismatch can be narrowed to a part;
//! [`golden_hash`] is the FNV-1a hash of the parts' names and hashes in order.
//!
//! `#![no_std]`, no allocation, no `unsafe`, no `core::fmt`: the report is written into a
//! fixed buffer by hand ([`Report`]), so the firmware links no formatting machinery and
//! any panic path in its image comes from the code under test.
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod hash;
pub mod media;
pub mod samplers;
pub mod walks;

use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::walk::Method;

pub use hash::Hasher;
use walks::Geometry;

/// One part of the workload: a name and the function that feeds its values to a hasher.
#[derive(Clone, Copy, Debug)]
pub struct Part {
    /// Short name, printed in the report.
    pub name: &'static str,
    /// Runs the part.
    pub run: fn(&mut Hasher),
}

const PAPER: Method = Method::Hybrid(SourcePlacement::Paper);
const NEAREST: Method = Method::Hybrid(SourcePlacement::Nearest);

/// The part `photon-halfspace-paper`: hybrid photon walks (paper placement) on the
/// half-space. Also on its own, for the size of a firmware that runs only the hybrid walk.
pub const HYBRID_WALK_PART: Part = Part {
    name: "photon-halfspace-paper",
    run: |h| walks::photon_part(h, Geometry::HalfSpace, PAPER),
};

/// The workload's parts, in order.
pub const PARTS: [Part; 17] = [
    Part {
        name: "rng",
        run: samplers::part_rng,
    },
    Part {
        name: "phase",
        run: samplers::part_phase,
    },
    Part {
        name: "flight",
        run: samplers::part_flight,
    },
    Part {
        name: "frame",
        run: samplers::part_frame,
    },
    Part {
        name: "fresnel",
        run: samplers::part_fresnel,
    },
    Part {
        name: "medium",
        run: samplers::part_medium,
    },
    Part {
        name: "dipole",
        run: samplers::part_dipole,
    },
    Part {
        name: "lambert",
        run: samplers::part_lambert,
    },
    Part {
        name: "hybrid",
        run: samplers::part_hybrid,
    },
    Part {
        name: "photon-halfspace-mc",
        run: |h| walks::photon_part(h, Geometry::HalfSpace, Method::MonteCarlo),
    },
    HYBRID_WALK_PART,
    Part {
        name: "photon-halfspace-nearest",
        run: |h| walks::photon_part(h, Geometry::HalfSpace, NEAREST),
    },
    Part {
        name: "photon-wedge-mc",
        run: |h| walks::photon_part(h, Geometry::Wedge, Method::MonteCarlo),
    },
    Part {
        name: "photon-wedge-paper",
        run: |h| walks::photon_part(h, Geometry::Wedge, PAPER),
    },
    Part {
        name: "photon-wedge-nearest",
        run: |h| walks::photon_part(h, Geometry::Wedge, NEAREST),
    },
    Part {
        name: "eye-halfspace",
        run: |h| walks::eye_part(h, Geometry::HalfSpace),
    },
    Part {
        name: "eye-wedge",
        run: |h| walks::eye_part(h, Geometry::Wedge),
    },
];

/// The number of parts.
pub const PART_COUNT: usize = PARTS.len();

/// What one part produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PartResult {
    /// The part's name.
    pub name: &'static str,
    /// The FNV-1a hash of its values.
    pub hash: u64,
    /// How many values it hashed.
    pub values: u32,
    /// How many of them were NaN (canonicalised; there should be none).
    pub nans: u32,
}

/// Runs one part.
#[must_use]
pub fn run_part(part: &Part) -> PartResult {
    let mut h = Hasher::new();
    (part.run)(&mut h);
    PartResult {
        name: part.name,
        hash: h.finish(),
        values: h.values(),
        nans: h.nans(),
    }
}

/// Runs every part, in order.
#[must_use]
pub fn run_parts() -> [PartResult; PART_COUNT] {
    let mut results = [PartResult {
        name: "",
        hash: 0,
        values: 0,
        nans: 0,
    }; PART_COUNT];
    for (slot, part) in results.iter_mut().zip(PARTS.iter()) {
        *slot = run_part(part);
    }
    results
}

/// The golden hash of the parts' results: FNV-1a over each name's bytes and its hash.
#[must_use]
pub fn combine(results: &[PartResult]) -> u64 {
    let mut h = Hasher::new();
    for r in results {
        h.bytes(r.name.as_bytes());
        h.u64(r.hash);
    }
    h.finish()
}

/// Runs the whole workload and returns its hash (the value in `EXPECTED_HASH`).
#[must_use]
pub fn golden_hash() -> u64 {
    combine(&run_parts())
}

/// The capacity of a [`Report`] in bytes (the full report is about 1.3 KB).
pub const REPORT_CAPACITY: usize = 2048;

/// The report every platform prints: the golden hash as 16 lowercase hex digits on the
/// first line, then one line per part, `part NAME HASH values N nans K`.
///
/// Written by hand into a fixed buffer (no `core::fmt`, no allocation); bytes beyond the
/// capacity are dropped and the report then ends in `truncated`.
#[derive(Clone, Debug)]
pub struct Report {
    buf: [u8; REPORT_CAPACITY],
    len: usize,
    overflow: bool,
    /// The golden hash.
    pub hash: u64,
}

impl Report {
    /// Runs the workload and writes its report.
    #[must_use]
    pub fn generate() -> Self {
        Self::from_results(&run_parts())
    }

    /// The report of already computed results.
    #[must_use]
    pub fn from_results(results: &[PartResult]) -> Self {
        let hash = combine(results);
        let mut report = Self {
            buf: [0; REPORT_CAPACITY],
            len: 0,
            overflow: false,
            hash,
        };
        report.hex(hash);
        report.push(b'\n');
        for r in results {
            report.text(b"part ");
            report.text(r.name.as_bytes());
            report.push(b' ');
            report.hex(r.hash);
            report.text(b" values ");
            report.decimal(r.values);
            report.text(b" nans ");
            report.decimal(r.nans);
            report.push(b'\n');
        }
        if report.overflow {
            report.len = REPORT_CAPACITY - 10;
            report.overflow = false;
            report.text(b"truncated\n");
        }
        report
    }

    /// The report's bytes (ASCII, newline-terminated lines).
    #[must_use]
    pub fn as_bytes(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or(&[])
    }

    fn push(&mut self, b: u8) {
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = b;
                self.len += 1;
            }
            None => self.overflow = true,
        }
    }

    fn text(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.push(b);
        }
    }

    fn hex(&mut self, x: u64) {
        for shift in (0..16).rev() {
            self.push(hex_digit(x >> (4 * shift)));
        }
    }

    fn decimal(&mut self, x: u32) {
        let mut started = false;
        let mut divisor = 1_000_000_000_u32;
        while divisor > 0 {
            let digit = (x / divisor) % 10;
            if digit != 0 || started || divisor == 1 {
                started = true;
                self.push(b'0' + digit as u8);
            }
            divisor /= 10;
        }
    }
}

/// The lowercase hex digit of the low nibble of `x`.
#[must_use]
pub fn hex_digit(x: u64) -> u8 {
    let nibble = (x & 0xf) as u8;
    if nibble < 10 {
        b'0' + nibble
    } else {
        b'a' + (nibble - 10)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_format() {
        let results = [
            PartResult {
                name: "a",
                hash: 0x0123_4567_89ab_cdef,
                values: 0,
                nans: 0,
            },
            PartResult {
                name: "bc",
                hash: u64::MAX,
                values: 4_294_967_295,
                nans: 10,
            },
        ];
        let report = Report::from_results(&results);
        let text = core::str::from_utf8(report.as_bytes()).unwrap();
        let expected = format!(
            "{:016x}\npart a 0123456789abcdef values 0 nans 0\n\
             part bc ffffffffffffffff values 4294967295 nans 10\n",
            combine(&results)
        );
        assert_eq!(text, expected);
    }

    #[test]
    fn report_fits() {
        let results = [PartResult {
            name: "photon-halfspace-nearest",
            hash: u64::MAX,
            values: u32::MAX,
            nans: u32::MAX,
        }; PART_COUNT];
        let report = Report::from_results(&results);
        assert!(!report.as_bytes().ends_with(b"truncated\n"));
    }
}
