//! Instructions by the clock: under `-icount shift=0` QEMU advances its virtual clock by 1 ns a
//! guest instruction, and the board's CMSDK APB timer 0 (0x4000_0000, a 32-bit down-counter)
//! counts at the 25 MHz peripheral clock, so one count stands for 40 instructions. The ratio is
//! measured at boot on a loop of a known instruction count ([`calibrate`]), not assumed.
//! QEMU counts instructions, not cycles: a Cortex-M7 retires up to two a cycle and stalls on
//! memory, which QEMU does not model.

const CTRL: *mut u32 = 0x4000_0000 as *mut u32;
const VALUE: *mut u32 = 0x4000_0004 as *mut u32;
const RELOAD: *mut u32 = 0x4000_0008 as *mut u32;

/// Starts timer 0 free-running from its top.
pub fn start() {
    // SAFETY: the board's timer registers; nothing else uses timer 0.
    unsafe {
        CTRL.write_volatile(0);
        RELOAD.write_volatile(u32::MAX);
        VALUE.write_volatile(u32::MAX);
        CTRL.write_volatile(1);
    }
}

/// The counter now (it counts down).
#[inline(always)]
pub fn now() -> u32 {
    // SAFETY: a read of the timer's value register.
    unsafe { VALUE.read_volatile() }
}

/// The counts since `then` (a reading of [`now`]); wraps after 2^32 counts (171 s of virtual
/// time).
#[inline(always)]
pub fn since(then: u32) -> u32 {
    then.wrapping_sub(now())
}

/// The loop's iterations.
const SPIN: u32 = 1_000_000;

/// Runs a loop of `2 * SPIN` instructions (a subtract and a branch an iteration) and returns
/// that count and the timer counts it took.
pub fn calibrate() -> (u64, u64) {
    let t = now();
    // SAFETY: a register-only loop.
    unsafe {
        core::arch::asm!("2:", "subs {n}, {n}, #1", "bne 2b", n = inout(reg) SPIN => _, options(nomem, nostack));
    }
    (2 * u64::from(SPIN), u64::from(since(t)))
}
