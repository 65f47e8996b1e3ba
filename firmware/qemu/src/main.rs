//! The processor-in-the-loop firmware: `exo_pil::replay` on QEMU's mps2-an500 (Cortex-M7 with
//! the double-precision FPU), over a recorded trace read tick by tick from the host.
//!
//! Arguments (semihosting's command line): the trace to read, the torque file to write and the
//! measurements file to write (`exo_pil::record`), paths on the host relative to QEMU's working
//! directory. The firmware image (model and motion) is linked in flash. Exits 0 when every tick
//! ran, 1 with a message otherwise; a panic prints and exits non-zero.
#![no_std]
#![no_main]

extern crate alloc;

mod heap;
mod stack;
mod timer;

use core::ffi::CStr;
use core::fmt;

use exo_pil::record::{self, Measures, TickInput, TORQUE_MAGIC, TRACE_MAGIC};
use exo_pil::replay::{Replay, ReplayError};
use semihosting::fs::File;
use semihosting::io::{Read, Write};
use semihosting::{eprintln, println};
// The single-core critical section the allocator's lock takes (interrupts masked).
use cortex_m as _;

use heap::HEAP;

/// The firmware image `exo-sim export-image` wrote (build.rs copies it from `EXO_PIL_IMAGE`),
/// in flash, 8-byte aligned as the image's section table asks.
#[repr(C, align(8))]
struct Aligned<T: ?Sized>(T);

static IMAGE: &Aligned<[u8]> = &Aligned(*include_bytes!(concat!(env!("OUT_DIR"), "/image.bin")));

/// Why the run stopped.
enum Error {
    Args(&'static str),
    Io(&'static str, semihosting::io::Error),
    Trace(record::RecordError),
    Replay(ReplayError),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Args(what) => write!(f, "arguments: {what} (expected: TRACE TORQUES MEASURES)"),
            Error::Io(what, e) => write!(f, "{what}: {e:?}"),
            Error::Trace(e) => write!(f, "trace: {e}"),
            Error::Replay(e) => write!(f, "{e}"),
        }
    }
}

#[cortex_m_rt::entry]
fn main() -> ! {
    match run() {
        Ok(()) => semihosting::process::exit(0),
        Err(e) => {
            eprintln!("exo-pil-qemu: {e}");
            semihosting::process::exit(1)
        }
    }
}

/// A path argument as a C string in `buf`.
fn c_path<'b>(arg: &str, buf: &'b mut [u8; 256]) -> Result<&'b CStr, Error> {
    let n = arg.len();
    if n >= buf.len() {
        return Err(Error::Args("a path longer than 255 bytes"));
    }
    buf[..n].copy_from_slice(arg.as_bytes());
    buf[n] = 0;
    CStr::from_bytes_until_nul(&buf[..=n]).map_err(|_| Error::Args("a path with a NUL"))
}

fn run() -> Result<(), Error> {
    HEAP.init();
    timer::start();
    let (calibration_instructions, calibration_counts) = timer::calibrate();
    let per_count = (calibration_instructions + calibration_counts / 2) / calibration_counts.max(1);

    let args = semihosting::experimental::env::args::<1024>().map_err(|e| Error::Io("command line", e))?;
    let mut args = (&args).skip(1).map(|a| a.map_err(|_| Error::Args("not UTF-8")));
    let mut next = || args.next().unwrap_or(Err(Error::Args("too few")));
    let (trace_arg, torques_arg, measures_arg) = (next()?, next()?, next()?);
    let mut buf = [0; 256];
    let mut trace = File::open(c_path(trace_arg, &mut buf)?).map_err(|e| Error::Io("trace", e))?;
    let mut header = [0; record::HEADER_BYTES];
    trace.read_exact(&mut header).map_err(|e| Error::Io("trace header", e))?;
    let ticks = record::parse_header(&header, TRACE_MAGIC, TickInput::BYTES).map_err(Error::Trace)?;
    let mut torques = File::create(c_path(torques_arg, &mut buf)?).map_err(|e| Error::Io("torque file", e))?;
    let io = |e| Error::Io("torque file", e);
    torques.write_all(&record::header(TORQUE_MAGIC, ticks, exo_pil::record::TickOutput::BYTES)).map_err(io)?;

    let t = timer::now();
    let mut replay = Replay::from_image(&IMAGE.0).map_err(Error::Replay)?;
    let init_instructions = u64::from(timer::since(t)) * per_count;
    let init_stack = stack::high_water();
    stack::repaint();

    let allocations = HEAP.allocations();
    let mut record = [0; TickInput::BYTES];
    let (mut worst, mut total) = (0u64, 0u64);
    for _ in 0..ticks {
        trace.read_exact(&mut record).map_err(|e| Error::Io("trace record", e))?;
        let input = TickInput::decode(&record);
        let t = timer::now();
        let mut out = replay.tick(&input);
        let instructions = u64::from(timer::since(t)) * per_count;
        out.instructions = u32::try_from(instructions).unwrap_or(u32::MAX);
        torques.write_all(&out.encode()).map_err(io)?;
        worst = worst.max(instructions);
        total += instructions;
    }

    let m = Measures {
        ticks: u64::from(ticks),
        heap_arena_bytes: heap::ARENA_BYTES as u64,
        heap_peak_bytes: HEAP.peak() as u64,
        heap_high_water_bytes: HEAP.high_water() as u64,
        tick_allocations: (HEAP.allocations() - allocations) as u64,
        stack_region_bytes: stack::region_bytes() as u64,
        stack_high_water_bytes: init_stack.max(stack::high_water()) as u64,
        stack_init_high_water_bytes: init_stack as u64,
        stack_tick_high_water_bytes: stack::high_water() as u64,
        init_instructions,
        calibration_instructions,
        calibration_counts,
        instructions_per_count: per_count,
    };
    let mut file = File::create(c_path(measures_arg, &mut buf)?).map_err(|e| Error::Io("measures file", e))?;
    let mut bytes = [0; record::HEADER_BYTES + Measures::BYTES];
    bytes[..record::HEADER_BYTES].copy_from_slice(&record::header(exo_pil::record::MEASURES_MAGIC, 1, Measures::BYTES));
    bytes[record::HEADER_BYTES..].copy_from_slice(&m.encode());
    file.write_all(&bytes).map_err(|e| Error::Io("measures file", e))?;
    println!(
        "exo-pil-qemu: {ticks} ticks; instructions a tick: mean {}, max {worst}; construction {init_instructions}; \
         heap {} of {} bytes; stack {} bytes (construction {}, ticks {}); {} allocations in the ticks",
        total / u64::from(ticks.max(1)),
        m.heap_high_water_bytes,
        m.heap_arena_bytes,
        m.stack_high_water_bytes,
        m.stack_init_high_water_bytes,
        m.stack_tick_high_water_bytes,
        m.tick_allocations
    );
    Ok(())
}
