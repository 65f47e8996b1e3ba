//! The binary files of the processor-in-the-loop run, defined once here for both sides.
//!
//! Each file is a 16-byte header (an 8-byte magic, the record count and the record size as
//! little-endian `u32`) and then fixed-size little-endian records:
//! - the trace ([`TRACE_MAGIC`]): one [`TickInput`] a tick, in tick order;
//! - the torque file ([`TORQUE_MAGIC`]): one [`TickOutput`] a tick, what `Controller::step`
//!   commanded;
//! - the measurements ([`MEASURES_MAGIC`]): one [`Measures`], what the firmware measured of
//!   itself.
//!
//! Every `f64` is stored as its bits, so a file carries the values exactly.

use exo_control::sensing::RawFrame;
use exo_dynamics::EXO_NU as NU;

/// The trace's magic.
pub const TRACE_MAGIC: [u8; 8] = *b"EXOPILT1";
/// The torque file's magic.
pub const TORQUE_MAGIC: [u8; 8] = *b"EXOPILU1";
/// The measurements' magic.
pub const MEASURES_MAGIC: [u8; 8] = *b"EXOPILM1";
/// The header's bytes.
pub const HEADER_BYTES: usize = 16;

/// Why a file could not be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordError {
    /// Shorter than its header.
    NoHeader,
    /// Another file's magic.
    Magic,
    /// The header's record size is not this build's.
    RecordSize {
        /// The header's.
        got: u32,
        /// This build's.
        expected: u32,
    },
    /// The records' bytes are not a whole number of records.
    Truncated {
        /// The bytes after the header.
        bytes: usize,
    },
}

impl core::fmt::Display for RecordError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RecordError::NoHeader => write!(f, "shorter than its {HEADER_BYTES}-byte header"),
            RecordError::Magic => write!(f, "not this kind of file (magic)"),
            RecordError::RecordSize { got, expected } => {
                write!(f, "records of {got} bytes, this build's are {expected}")
            }
            RecordError::Truncated { bytes } => write!(f, "{bytes} bytes of records: not a whole number"),
        }
    }
}

/// The header of a file of `count` records of `record_bytes` each.
pub fn header(magic: [u8; 8], count: u32, record_bytes: usize) -> [u8; HEADER_BYTES] {
    let mut h = [0; HEADER_BYTES];
    h[..8].copy_from_slice(&magic);
    h[8..12].copy_from_slice(&count.to_le_bytes());
    h[12..].copy_from_slice(&(record_bytes as u32).to_le_bytes());
    h
}

/// The record count a header announces, checked against `magic` and `record_bytes`.
pub fn parse_header(h: &[u8], magic: [u8; 8], record_bytes: usize) -> Result<u32, RecordError> {
    let h: &[u8; HEADER_BYTES] = h.get(..HEADER_BYTES).and_then(|h| h.try_into().ok()).ok_or(RecordError::NoHeader)?;
    if h[..8] != magic {
        return Err(RecordError::Magic);
    }
    let word = |at: usize| u32::from_le_bytes([h[at], h[at + 1], h[at + 2], h[at + 3]]);
    let size = word(12);
    if size as usize != record_bytes {
        return Err(RecordError::RecordSize { got: size, expected: record_bytes as u32 });
    }
    Ok(word(8))
}

/// The records of a whole file in memory (host side): its body split in records, after its
/// header is checked. The announced count is returned beside them (a run cut short writes fewer
/// records than its header announces).
pub fn records(
    file: &[u8],
    magic: [u8; 8],
    record_bytes: usize,
) -> Result<(u32, core::slice::ChunksExact<'_, u8>), RecordError> {
    let count = parse_header(file, magic, record_bytes)?;
    let body = &file[HEADER_BYTES..];
    if !body.len().is_multiple_of(record_bytes) {
        return Err(RecordError::Truncated { bytes: body.len() });
    }
    Ok((count, body.chunks_exact(record_bytes)))
}

/// Writes `f64`s and words in order into a record.
struct Put<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Put<'_> {
    fn f64(&mut self, x: f64) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
    fn f64s(&mut self, xs: &[f64]) {
        xs.iter().for_each(|&x| self.f64(x));
    }
    fn bytes(&mut self, b: &[u8]) {
        self.buf[self.at..self.at + b.len()].copy_from_slice(b);
        self.at += b.len();
    }
}

/// Reads them back in the same order.
struct Get<'a> {
    buf: &'a [u8],
    at: usize,
}

impl Get<'_> {
    fn f64(&mut self) -> f64 {
        let mut b = [0; 8];
        b.copy_from_slice(&self.buf[self.at..self.at + 8]);
        self.at += 8;
        f64::from_bits(u64::from_le_bytes(b))
    }
    fn f64s<const N: usize>(&mut self) -> [f64; N] {
        core::array::from_fn(|_| self.f64())
    }
    fn u8(&mut self) -> u8 {
        self.at += 1;
        self.buf[self.at - 1]
    }
    fn u32(&mut self) -> u32 {
        let b = [self.u8(), self.u8(), self.u8(), self.u8()];
        u32::from_le_bytes(b)
    }
    fn u64(&mut self) -> u64 {
        let lo = u64::from(self.u32());
        lo | (u64::from(self.u32()) << 32)
    }
}

/// One tick of the trace: the time `Controller::step` is called with and the raw sensor frame
/// of that tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickInput {
    /// The controller's clock at the tick, s.
    pub t: f64,
    /// What the sensors read.
    pub raw: RawFrame,
}

impl TickInput {
    /// A record's bytes: `t`, `stamp`, the joints (12), their rates (12), the IMU's angles (3)
    /// and rates (3), the feet's corner forces (right then left, 4 each), then the seat force
    /// as a presence flag (1 or 0) and its value (0 when absent); 42 `f64` in all.
    pub const BYTES: usize = 8 * (2 + 2 * NU + 6 + 8 + 2);

    /// The record of this tick.
    pub fn encode(&self) -> [u8; Self::BYTES] {
        let mut buf = [0; Self::BYTES];
        let mut p = Put { buf: &mut buf, at: 0 };
        let r = &self.raw;
        p.f64(self.t);
        p.f64(r.stamp);
        p.f64s(&r.joints);
        p.f64s(&r.joint_rates);
        p.f64s(&r.imu_angles);
        p.f64s(&r.imu_rates);
        r.foot_forces.iter().for_each(|f| p.f64s(f));
        p.f64(if r.seat_force.is_some() { 1.0 } else { 0.0 });
        p.f64(r.seat_force.unwrap_or(0.0));
        buf
    }

    /// The tick of a record.
    pub fn decode(buf: &[u8; Self::BYTES]) -> TickInput {
        let mut g = Get { buf, at: 0 };
        let t = g.f64();
        let stamp = g.f64();
        let joints = g.f64s();
        let joint_rates = g.f64s();
        let imu_angles = g.f64s();
        let imu_rates = g.f64s();
        let foot_forces = [g.f64s(), g.f64s()];
        let present = g.f64() != 0.0;
        let seat = g.f64();
        let raw = RawFrame {
            joints,
            joint_rates,
            imu_angles,
            imu_rates,
            foot_forces,
            seat_force: present.then_some(seat),
            stamp,
        };
        TickInput { t, raw }
    }
}

/// One tick of the torque file: what the controller commanded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickOutput {
    /// The joint torques, N m (the command's `u`, the safe command's when `step` failed).
    pub u: [f64; NU],
    /// `Controller::step` returned an error (the torques are then `Controller::command`'s).
    pub step_error: bool,
    /// The command's stage (`Phase` in declaration order: sitting 0 .. stopping 3).
    pub phase: u8,
    /// The command's line of defence (`Fallback` in declaration order: none 0 .. hold 3).
    pub fallback: u8,
    /// The motion domain tracked.
    pub domain: u8,
    /// The instructions the tick took (the firmware's measurement; 0 from the host).
    pub instructions: u32,
}

impl TickOutput {
    /// A record's bytes: the torques (12 `f64`), the error flag, phase, fallback and domain
    /// (one byte each), the instructions (`u32`).
    pub const BYTES: usize = 8 * NU + 4 + 4;

    /// The record of this tick.
    pub fn encode(&self) -> [u8; Self::BYTES] {
        let mut buf = [0; Self::BYTES];
        let mut p = Put { buf: &mut buf, at: 0 };
        p.f64s(&self.u);
        p.bytes(&[u8::from(self.step_error), self.phase, self.fallback, self.domain]);
        p.bytes(&self.instructions.to_le_bytes());
        buf
    }

    /// The tick of a record.
    pub fn decode(buf: &[u8; Self::BYTES]) -> TickOutput {
        let mut g = Get { buf, at: 0 };
        let u = g.f64s();
        let step_error = g.u8() != 0;
        let (phase, fallback, domain) = (g.u8(), g.u8(), g.u8());
        TickOutput { u, step_error, phase, fallback, domain, instructions: g.u32() }
    }
}

/// What the firmware measured of itself (the host runner turns it into result.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Measures {
    /// The ticks run.
    pub ticks: u64,
    /// The heap arena's bytes (a static in RAM).
    pub heap_arena_bytes: u64,
    /// The most bytes the allocator had handed out at once (its `used()` after each
    /// allocation).
    pub heap_peak_bytes: u64,
    /// How far into the arena memory was ever written (the arena painted at boot, scanned
    /// after the run from its top down).
    pub heap_high_water_bytes: u64,
    /// The allocations made while the ticks ran (construction excluded).
    pub tick_allocations: u64,
    /// The stack region's bytes (RAM after the statics).
    pub stack_region_bytes: u64,
    /// The stack's high-water mark over the whole run (the region painted at boot, scanned
    /// from its bottom up).
    pub stack_high_water_bytes: u64,
    /// Its mark after construction.
    pub stack_init_high_water_bytes: u64,
    /// Its mark over the ticks alone (the free region painted again after construction).
    pub stack_tick_high_water_bytes: u64,
    /// The instructions of construction (image parse, model and plan decode, estimator and
    /// controller).
    pub init_instructions: u64,
    /// The calibration loop's instructions (a known count, executed).
    pub calibration_instructions: u64,
    /// The timer counts the calibration loop took.
    pub calibration_counts: u64,
    /// The instructions one timer count stands for (the calibration's ratio, rounded).
    pub instructions_per_count: u64,
}

impl Measures {
    const FIELDS: usize = 13;
    /// A record's bytes: the fields as `u64`, in declaration order.
    pub const BYTES: usize = 8 * Self::FIELDS;

    fn fields(&self) -> [u64; Self::FIELDS] {
        [
            self.ticks,
            self.heap_arena_bytes,
            self.heap_peak_bytes,
            self.heap_high_water_bytes,
            self.tick_allocations,
            self.stack_region_bytes,
            self.stack_high_water_bytes,
            self.stack_init_high_water_bytes,
            self.stack_tick_high_water_bytes,
            self.init_instructions,
            self.calibration_instructions,
            self.calibration_counts,
            self.instructions_per_count,
        ]
    }

    /// The record.
    pub fn encode(&self) -> [u8; Self::BYTES] {
        let mut buf = [0; Self::BYTES];
        for (chunk, v) in buf.chunks_exact_mut(8).zip(self.fields()) {
            chunk.copy_from_slice(&v.to_le_bytes());
        }
        buf
    }

    /// The measures of a record.
    pub fn decode(buf: &[u8; Self::BYTES]) -> Measures {
        let mut g = Get { buf, at: 0 };
        let mut f = [0u64; Self::FIELDS];
        f.iter_mut().for_each(|v| *v = g.u64());
        let [ticks, heap_arena_bytes, heap_peak_bytes, heap_high_water_bytes, tick_allocations, stack_region_bytes, stack_high_water_bytes, stack_init_high_water_bytes, stack_tick_high_water_bytes, init_instructions, calibration_instructions, calibration_counts, instructions_per_count] =
            f;
        Measures {
            ticks,
            heap_arena_bytes,
            heap_peak_bytes,
            heap_high_water_bytes,
            tick_allocations,
            stack_region_bytes,
            stack_high_water_bytes,
            stack_init_high_water_bytes,
            stack_tick_high_water_bytes,
            init_instructions,
            calibration_instructions,
            calibration_counts,
            instructions_per_count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input() -> TickInput {
        let mut raw = RawFrame {
            joints: [0.0; NU],
            joint_rates: [0.0; NU],
            imu_angles: [0.1, -0.2, 0.3],
            imu_rates: [1e-300, f64::MIN_POSITIVE, -0.0],
            foot_forces: [[1.0, 2.0, 3.0, 4.0], [f64::NAN, 6.0, 7.0, 8.0]],
            seat_force: Some(-0.0),
            stamp: 0.1 + 0.2,
        };
        raw.joints.iter_mut().enumerate().for_each(|(i, q)| *q = 1.0 / (i as f64 + 3.0));
        raw.joint_rates.iter_mut().enumerate().for_each(|(i, q)| *q = -(i as f64) * 0.7);
        TickInput { t: 0.3, raw }
    }

    fn bits(i: &TickInput) -> [u8; TickInput::BYTES] {
        i.encode()
    }

    #[test]
    fn a_tick_comes_back_bit_for_bit() {
        let i = input();
        let back = TickInput::decode(&i.encode());
        assert_eq!(bits(&back), bits(&i));
        assert_eq!(back.raw.seat_force.map(f64::to_bits), Some((-0.0f64).to_bits()));
        let none = TickInput { raw: RawFrame { seat_force: None, ..i.raw }, ..i };
        assert_eq!(TickInput::decode(&none.encode()).raw.seat_force, None);
        assert_eq!(TickInput::BYTES, 336);
    }

    #[test]
    fn outputs_and_measures_come_back() {
        let o = TickOutput { u: [1.5; NU], step_error: true, phase: 2, fallback: 3, domain: 1, instructions: 123_456 };
        assert_eq!(TickOutput::decode(&o.encode()), o);
        let m = Measures { ticks: 7, heap_peak_bytes: 1 << 40, instructions_per_count: 40, ..Measures::default() };
        assert_eq!(Measures::decode(&m.encode()), m);
    }

    #[test]
    fn headers_are_checked() {
        let h = header(TRACE_MAGIC, 5, TickInput::BYTES);
        assert_eq!(parse_header(&h, TRACE_MAGIC, TickInput::BYTES), Ok(5));
        assert_eq!(parse_header(&h, TORQUE_MAGIC, TickInput::BYTES), Err(RecordError::Magic));
        assert!(matches!(parse_header(&h, TRACE_MAGIC, 8), Err(RecordError::RecordSize { .. })));
        assert_eq!(parse_header(&h[..15], TRACE_MAGIC, TickInput::BYTES), Err(RecordError::NoHeader));
    }
}
