//! method §8's golden workload on a bare-metal Cortex-M4F.
//!
//! Runs every part of `sss_golden` on `thumbv7em-none-eabihf` (hardware f32, soft-float
//! f64), prints the same report as the host's `golden` binary to the semihosting stdout —
//! the golden hash as 16 hex digits on the first line — and exits QEMU through
//! semihosting: success after the report, failure on a panic or a fault.
//!
//! It also measures its peak stack use: cortex-m-rt's `paint-stack` feature fills the
//! whole stack area with 0xCCCC_CCCC at reset; before each part the firmware repaints the
//! free stack below its own frame, and after it scans up from the bottom of the stack
//! area for the first word that lost its paint. The figures go to the semihosting
//! stderr, one line per part (`stack`: from the top of RAM, so including `main`'s frame
//! with the report buffer; `own`: below `main`'s stack pointer, the part alone; `time_cs`:
//! semihosting SYS_CLOCK centiseconds, host time) and one for the whole run.
//!
//! Run it (after `cargo build --release -p sss-firmware --target thumbv7em-none-eabihf`):
//!
//! ```text
//! timeout 120 qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic \
//!     -semihosting-config enable=on,target=native \
//!     -kernel target/thumbv7em-none-eabihf/release/sss-firmware
//! ```
//!
//! On any other target the binary is a stub that says so, so that the host's
//! `cargo build/clippy/test --workspace` builds this crate without its embedded
//! dependencies.
#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod firmware {
    use core::panic::PanicInfo;
    use core::ptr::{addr_of, read_volatile, write_volatile};

    use cortex_m_rt::{entry, exception, ExceptionFrame, STACK_PAINT_VALUE};
    use cortex_m_semihosting::{debug, hio};

    extern "C" {
        /// The top of the stack (cortex-m-rt's link.x: the end of RAM).
        static _stack_start: u32;
        /// The bottom of the stack area (the end of .bss/.uninit).
        static _stack_end: u32;
    }

    /// Bytes left unpainted below the caller's stack pointer when repainting, for the
    /// frames of the repaint itself.
    const REPAINT_MARGIN: usize = 256;

    fn stack_top() -> usize {
        // Taking the address of an extern static is safe; it is never read.
        addr_of!(_stack_start) as usize
    }

    fn stack_bottom() -> usize {
        // Taking the address of an extern static is safe; it is never read.
        addr_of!(_stack_end) as usize
    }

    /// Paints the words in [from, to) with the stack paint.
    #[inline(never)]
    fn repaint(from: usize, to: usize) {
        let mut p = from & !3;
        while p + 4 <= to {
            // SAFETY: [from, to) is stack memory below the live frames (the caller passes
            // an upper bound below its own stack pointer), and nothing else runs.
            unsafe { write_volatile(p as *mut u32, STACK_PAINT_VALUE) };
            p += 4;
        }
    }

    /// The lowest address in [from, to) whose word lost its paint (`to` if none did).
    #[inline(never)]
    fn lowest_dirty(from: usize, to: usize) -> usize {
        let mut p = from & !3;
        while p + 4 <= to {
            // SAFETY: reads RAM inside the stack area.
            if unsafe { read_volatile(p as *const u32) } != STACK_PAINT_VALUE {
                return p;
            }
            p += 4;
        }
        to
    }

    /// The parts this build runs: all of them, or with the `walk-only` feature only the
    /// hybrid photon walk on the half-space (chosen at compile time, so that the linker
    /// drops the rest).
    #[cfg(not(feature = "walk-only"))]
    const PARTS_RUN: &[sss_golden::Part] = &sss_golden::PARTS;
    #[cfg(feature = "walk-only")]
    const PARTS_RUN: &[sss_golden::Part] = &[sss_golden::HYBRID_WALK_PART];

    /// Centiseconds since the program started (semihosting SYS_CLOCK; host time under
    /// QEMU, so only a rough figure).
    fn clock() -> usize {
        // SAFETY: SYS_CLOCK takes no argument and only returns a value.
        unsafe { cortex_m_semihosting::syscall!(CLOCK) }
    }

    /// Writes bytes to the semihosting stdout or stderr; failures are ignored (there is
    /// nowhere to report them).
    fn write(stderr: bool, bytes: &[u8]) {
        let stream = if stderr {
            hio::hstderr()
        } else {
            hio::hstdout()
        };
        if let Ok(mut s) = stream {
            let _ = s.write_all(bytes);
        }
    }

    /// A line buffer filled without `core::fmt`.
    struct Line {
        buf: [u8; 96],
        len: usize,
    }

    impl Line {
        fn new() -> Self {
            Self {
                buf: [0; 96],
                len: 0,
            }
        }
        fn text(&mut self, bytes: &[u8]) -> &mut Self {
            for &b in bytes {
                if let Some(slot) = self.buf.get_mut(self.len) {
                    *slot = b;
                    self.len += 1;
                }
            }
            self
        }
        fn decimal(&mut self, mut x: usize) -> &mut Self {
            let mut digits = [0u8; 20];
            let mut n = 0;
            loop {
                if let Some(d) = digits.get_mut(n) {
                    *d = b'0' + (x % 10) as u8;
                }
                n += 1;
                x /= 10;
                if x == 0 || n >= digits.len() {
                    break;
                }
            }
            while n > 0 {
                n -= 1;
                let d = digits.get(n).copied().unwrap_or(b'?');
                self.text(&[d]);
            }
            self
        }
        fn emit(&mut self) {
            self.text(b"\n");
            write(true, self.buf.get(..self.len).unwrap_or(&[]));
            self.len = 0;
        }
    }

    #[entry]
    fn main() -> ! {
        let top = stack_top();
        let bottom = stack_bottom();
        let mut results = [sss_golden::PartResult {
            name: "",
            hash: 0,
            values: 0,
            nans: 0,
        }; sss_golden::PART_COUNT];
        let mut peak = 0_usize;
        let mut line = Line::new();
        let start = clock();
        let mut count = 0_usize;
        for (slot, part) in results.iter_mut().zip(PARTS_RUN.iter()) {
            count += 1;
            let sp = cortex_m::register::msp::read() as usize;
            repaint(bottom, sp - REPAINT_MARGIN);
            let t = clock();
            *slot = sss_golden::run_part(part);
            let elapsed = clock().wrapping_sub(t);
            let lowest = lowest_dirty(bottom, top);
            let used = top - lowest;
            peak = peak.max(used);
            line.text(b"part ")
                .text(part.name.as_bytes())
                .text(b" stack ")
                .decimal(used)
                .text(b" own ")
                .decimal(sp.saturating_sub(lowest))
                .text(b" time_cs ")
                .decimal(elapsed)
                .emit();
        }
        let elapsed = clock().wrapping_sub(start);
        let sp = cortex_m::register::msp::read() as usize;
        repaint(bottom, sp - REPAINT_MARGIN);
        let report = sss_golden::Report::from_results(results.get(..count).unwrap_or(&[]));
        write(false, report.as_bytes());
        let used = top - lowest_dirty(bottom, top);
        line.text(b"report stack ").decimal(used).emit();
        line.text(b"peak stack ")
            .decimal(peak.max(used))
            .text(b" bytes of ")
            .decimal(top - bottom)
            .text(b" time_cs ")
            .decimal(elapsed)
            .emit();
        debug::exit(debug::EXIT_SUCCESS);
        loop {
            cortex_m::asm::wfi();
        }
    }

    fn fail(what: &[u8]) -> ! {
        write(true, what);
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    }

    #[exception]
    unsafe fn HardFault(_frame: &ExceptionFrame) -> ! {
        fail(b"firmware: hard fault\n")
    }

    #[exception]
    unsafe fn DefaultHandler(_irqn: i16) {
        fail(b"firmware: unexpected exception\n")
    }

    #[panic_handler]
    fn panic(info: &PanicInfo) -> ! {
        let mut line = Line::new();
        line.text(b"firmware: panic");
        if let Some(location) = info.location() {
            line.text(b" at ")
                .text(location.file().as_bytes())
                .text(b":")
                .decimal(location.line() as usize);
        }
        line.emit();
        fail(b"")
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    eprintln!(
        "sss-firmware is the thumbv7em-none-eabihf firmware of spec-tests/golden; build it with \
         `cargo build --release -p sss-firmware --target thumbv7em-none-eabihf` and run it \
         under qemu-system-arm (see spec-tests/golden/run-all.sh). On the host, run \
         `cargo run --release -p sss-golden --bin golden` instead."
    );
    std::process::exit(2);
}
