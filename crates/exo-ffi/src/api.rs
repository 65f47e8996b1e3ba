//! The entry points: every pointer is checked before it is used (NULL, alignment, the live
//! tag), every failure is a code, and with std a panic (none is expected) is caught inside the
//! entry point and reported as `EXO_ERR_PANIC` rather than unwinding into C.

use core::mem::{align_of, size_of};
use core::ptr;

use crate::command::ExoCommand;
use crate::controller::{Slot, State, LIVE};
use crate::frame::ExoRawFrame;
use crate::status::{
    ExoStatus, EXO_ERR_BAD_ARGUMENT, EXO_ERR_BUFFER_TOO_SMALL, EXO_ERR_MISALIGNED, EXO_ERR_NOT_INITIALISED,
    EXO_ERR_NULL_POINTER, EXO_ERR_PANIC, EXO_OK,
};

/// A buffer of this many bytes holds the controller of every build and target of this version
/// (a static buffer's size; the build fails if it ever would not).
pub const EXO_CONTROLLER_SIZE_MAX: usize = 65536;
/// A buffer aligned to this many bytes suits every build and target of this version.
pub const EXO_CONTROLLER_ALIGN_MAX: usize = 16;
const _: () = assert!(size_of::<Slot>() <= EXO_CONTROLLER_SIZE_MAX && align_of::<Slot>() <= EXO_CONTROLLER_ALIGN_MAX);

/// A controller: opaque, it lives in a buffer the caller provides (`exo_controller_size()`
/// bytes aligned to `exo_controller_align()`), which `exo_init` fills and `exo_drop` empties.
/// Not thread-safe: one context (one ISR) uses a controller at a time. Never copy the bytes of
/// a live controller elsewhere: it owns memory it frees once.
pub struct ExoController {
    _opaque: [u8; 0],
}

/// The bytes a controller buffer must have: the same for every controller of this build
/// (whatever the image), at most `EXO_CONTROLLER_SIZE_MAX`.
#[no_mangle]
pub extern "C" fn exo_controller_size() -> usize {
    size_of::<Slot>()
}

/// The alignment a controller buffer must have, bytes (a power of two), at most
/// `EXO_CONTROLLER_ALIGN_MAX`.
#[no_mangle]
pub extern "C" fn exo_controller_align() -> usize {
    align_of::<Slot>()
}

/// Builds a controller in the buffer `ctrl` (`ctrl_len` bytes) from the firmware image
/// `image` (`image_len` bytes, as `exo-sim export-image` writes it; read in place, the motion's
/// knots borrowed where the image is 8-byte aligned and copied out otherwise, so no alignment
/// is needed; not kept after the call), with the tick deadline `deadline_s` (s, > 0;
/// INFINITY turns the deadline check off).
///
/// Checks the image (magic, version, CRC-32, section table, every value of the model and the
/// motion) and builds the model, the base estimator and the hybrid controller, with the
/// default settings on the embedded QP solver. This is the one call that allocates: the
/// controller's workspaces come from the global allocator (the system's in a host build,
/// `exo_platform_alloc` in a firmware build; for the chair-to-stand motion 247 kB kept, 745 kB
/// allocated in all, which a bump arena that never frees must hold); only the top-level
/// structure is in `ctrl`. Call it before the control loop starts, not in an ISR, on a deep
/// stack: the construction holds the controller's parts by value (the controller's own
/// construction took 46 kB of stack on a Cortex-M7, and `exo_init` holds the controller's
/// top level by value besides).
///
/// Returns `EXO_OK`, `EXO_ERR_NULL_POINTER`, `EXO_ERR_MISALIGNED`, `EXO_ERR_BUFFER_TOO_SMALL`,
/// `EXO_ERR_BAD_ARGUMENT` (deadline), `EXO_ERR_IMAGE_*`, `EXO_ERR_MODEL_SECTION`,
/// `EXO_ERR_MOTION_SECTION` or `EXO_ERR_INCOMPATIBLE`. On any error the buffer holds no live
/// controller (when it could be written at all). A buffer that already holds a live
/// controller must be given to `exo_drop` first, or what that controller allocated leaks.
///
/// # Safety
/// `ctrl` is NULL or points to `ctrl_len` writable bytes; `image` is NULL or points to
/// `image_len` readable bytes that do not overlap them and are not modified during the call.
#[no_mangle]
pub unsafe extern "C" fn exo_init(
    ctrl: *mut ExoController,
    ctrl_len: usize,
    image: *const u8,
    image_len: usize,
    deadline_s: f64,
) -> ExoStatus {
    let slot = ctrl.cast::<Slot>();
    if slot.is_null() || image.is_null() {
        return EXO_ERR_NULL_POINTER;
    }
    if !slot.is_aligned() {
        return EXO_ERR_MISALIGNED;
    }
    if ctrl_len < size_of::<Slot>() {
        return EXO_ERR_BUFFER_TOO_SMALL;
    }
    // SAFETY: the buffer is non-NULL, aligned and large enough for a `Slot` (checked above).
    unsafe { ptr::write_volatile(ptr::addr_of_mut!((*slot).tag), 0) };
    if image_len > isize::MAX as usize {
        return EXO_ERR_BAD_ARGUMENT;
    }
    // SAFETY: the caller's contract: `image_len` readable bytes at `image` (non-NULL).
    let bytes = unsafe { core::slice::from_raw_parts(image, image_len) };
    guarded(EXO_ERR_PANIC, || {
        // SAFETY: as above: the state field is aligned and writable; the tag says it is live
        // only once it is written whole.
        match unsafe { State::build_in(ptr::addr_of_mut!((*slot).state), bytes, deadline_s) } {
            Ok(()) => {
                // SAFETY: as above.
                unsafe { ptr::write_volatile(ptr::addr_of_mut!((*slot).tag), LIVE) };
                EXO_OK
            }
            Err(code) => code,
        }
    })
}

/// One control tick at time `t` (s, the controller's clock; the first tick starts the motion)
/// on the sensor frame `frame`; the command goes to `out`. Allocation-free and bounded: call
/// it from the control ISR, whose stack must hold a tick's (35 kB on the Cortex-M7 of `scripts/pil`).
///
/// `last_tick_s` is how long the previous `exo_step` took by the caller's timer (s; 0 if not
/// measured, e.g. at the first tick). If it exceeds the deadline given to `exo_init`, this
/// tick is not computed: the call returns `EXO_DEADLINE_OVERRUN` at once with `out` the safe
/// command (the last torques held), which gives the loop one short tick to catch up; the
/// controller resumes with the next call, on its clock `t`. A loop that overruns repeatedly
/// should stop the motion (the caller counts).
///
/// `out` is written for every code but the caller's misuse (`-1 ..= -4`:
/// `EXO_ERR_NULL_POINTER`, `EXO_ERR_MISALIGNED` for any of the three pointers,
/// `EXO_ERR_NOT_INITIALISED`), and its torques are always finite and within bounds: apply
/// `out->u` whenever it was written. With `EXO_OK` it is the tick's command; with
/// `EXO_DEADLINE_OVERRUN`, a sensor fault (`EXO_ERR_NON_FINITE`, `EXO_ERR_SENSOR_RANGE`,
/// `EXO_ERR_STALE_SENSORS`, `EXO_ERR_INCONSISTENT_SENSORS`), `EXO_ERR_NUMERICAL`,
/// `EXO_ERR_BAD_ARGUMENT` (`last_tick_s`) or `EXO_ERR_PANIC` it is the safe command:
/// `fallback` `EXO_FALLBACK_HOLD`, the last torques clamped to the torque bounds, `fault` the
/// code. After a sensor fault the next tick runs normally on the next frame.
///
/// # Safety
/// `ctrl` is NULL or points to at least `exo_controller_size()` bytes; `frame` is NULL or
/// points to a readable `exo_raw_frame`; `out` is NULL or points to a writable `exo_command`
/// that overlaps neither.
#[no_mangle]
pub unsafe extern "C" fn exo_step(
    ctrl: *mut ExoController,
    frame: *const ExoRawFrame,
    t: f64,
    last_tick_s: f64,
    out: *mut ExoCommand,
) -> ExoStatus {
    if out.is_null() || frame.is_null() {
        return EXO_ERR_NULL_POINTER;
    }
    if !out.is_aligned() || !frame.is_aligned() {
        return EXO_ERR_MISALIGNED;
    }
    // SAFETY: the caller's contract on `ctrl`.
    let state = match unsafe { live(ctrl) } {
        Ok(s) => s,
        Err(code) => return code,
    };
    // SAFETY: non-NULL and aligned (checked above), readable by the caller's contract. Copied
    // first, so the tick reads a frame the caller cannot change under it.
    let raw = unsafe { frame.read() };
    let (code, command) = guarded(None, || Some(state.step(&raw, t, last_tick_s))).unwrap_or_else(|| {
        state.poisoned = true;
        state.safe(t, EXO_ERR_PANIC)
    });
    // SAFETY: non-NULL and aligned (checked above); writable by the caller's contract.
    unsafe { out.write(command) };
    code
}

/// Frees what the controller in `ctrl` allocated and marks the buffer empty (`exo_init` may
/// build another in it). Returns `EXO_OK`, `EXO_ERR_NULL_POINTER`, `EXO_ERR_MISALIGNED` or
/// `EXO_ERR_NOT_INITIALISED` (nothing to free: never initialised, or dropped already).
///
/// # Safety
/// `ctrl` is NULL or points to at least `exo_controller_size()` bytes, used by no other call
/// at the same time.
#[no_mangle]
pub unsafe extern "C" fn exo_drop(ctrl: *mut ExoController) -> ExoStatus {
    // SAFETY: the caller's contract on `ctrl`.
    let state = match unsafe { live(ctrl) } {
        Ok(s) => ptr::from_mut(s),
        Err(code) => return code,
    };
    let slot = ctrl.cast::<Slot>();
    // SAFETY: the tag said the state is live; it is marked dead before it is dropped, so a
    // panic in a destructor (none is expected) cannot leave a live tag on a dropped state.
    unsafe { ptr::write_volatile(ptr::addr_of_mut!((*slot).tag), 0) };
    guarded(EXO_ERR_PANIC, || {
        // SAFETY: the state was live and is dropped exactly once (its tag is 0 now).
        unsafe { ptr::drop_in_place(state) };
        EXO_OK
    })
}

/// The live state in `ctrl`, or why there is none.
///
/// # Safety
/// `ctrl` is NULL or points to at least `exo_controller_size()` bytes.
unsafe fn live<'a>(ctrl: *mut ExoController) -> Result<&'a mut State, ExoStatus> {
    let slot = ctrl.cast::<Slot>();
    if slot.is_null() {
        return Err(EXO_ERR_NULL_POINTER);
    }
    if !slot.is_aligned() {
        return Err(EXO_ERR_MISALIGNED);
    }
    // SAFETY: non-NULL, aligned, and `size_of::<Slot>()` bytes by the caller's contract. A
    // volatile read: the buffer's bytes are whatever the caller left there.
    let tag = unsafe { ptr::read_volatile(ptr::addr_of!((*slot).tag)) };
    if tag != LIVE {
        return Err(EXO_ERR_NOT_INITIALISED);
    }
    // SAFETY: the live tag is written only after a whole state (`exo_init`).
    Ok(unsafe { &mut *ptr::addr_of_mut!((*slot).state) })
}

/// Runs `f`, turning a panic into `on_panic` (std); without std a panic goes to the
/// platform's hook and never returns.
#[cfg(feature = "std")]
fn guarded<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or(on_panic)
}

#[cfg(not(feature = "std"))]
fn guarded<R>(_on_panic: R, f: impl FnOnce() -> R) -> R {
    f()
}
