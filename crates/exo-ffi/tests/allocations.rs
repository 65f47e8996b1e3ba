//! `exo_step` allocates nothing, on every path (a tick, a refused frame, an overrun, a NULL
//! pointer); `exo_init` is where the controller allocates, and `exo_drop` frees all of it.
//! Counted by a global allocator in this test binary, per thread.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{case, init, step, Buffer};
use exo_ffi::status::{EXO_DEADLINE_OVERRUN, EXO_ERR_NON_FINITE, EXO_ERR_NULL_POINTER, EXO_OK};

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static TOTAL: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

// SAFETY: forwards to `System` (no realloc of its own: the default one goes through these);
// the counters never allocate (const thread-locals).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        let _ = LIVE.try_with(|c| c.set(c.get() + layout.size() as isize));
        let _ = TOTAL.try_with(|c| c.set(c.get() + layout.size()));
        // SAFETY: the caller's layout.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        let _ = LIVE.try_with(|c| c.set(c.get() - layout.size() as isize));
        // SAFETY: allocated by `alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations `f` makes on this thread, and the bytes it leaves live.
fn counted<R>(f: impl FnOnce() -> R) -> (R, usize, isize) {
    let (c0, l0) = (COUNT.with(Cell::get), LIVE.with(Cell::get));
    let r = f();
    (r, COUNT.with(Cell::get) - c0, LIVE.with(Cell::get) - l0)
}

#[test]
fn a_tick_allocates_nothing_on_any_path() {
    let case = case();
    let buf = Buffer::new();
    let total = TOTAL.with(Cell::get);
    let (code, count, live) = counted(|| init(&buf, &case.image, 1e-3));
    let total = TOTAL.with(Cell::get) - total;
    assert_eq!(code, EXO_OK);
    assert!(count > 0, "init builds the controller on the heap");
    let size = exo_ffi::exo_controller_size();
    println!("exo_init: {count} allocations, {total} bytes in all, {live} kept; the buffer {size} bytes");
    let (mut ticks, mut codes) = (0, [0; 3]);
    for (i, (t, f)) in case.ticks.iter().enumerate() {
        let (code, count, _) = counted(|| {
            let (code, c) = step(&buf, f, *t, 1e-5);
            assert!(c.u.iter().all(|u| u.is_finite()));
            code
        });
        assert_eq!(count, 0, "t {t}: exo_step allocated (code {code})");
        codes[usize::from(code != EXO_OK)] += 1;
        ticks += 1;
        // Every 500th tick, the refused paths too: a NaN reading, an overrun, a NULL frame.
        if i % 500 == 250 {
            let mut bad = *f;
            bad.joint_rates[0] = f64::NAN;
            let ((a, b, c), count, _) = counted(|| {
                let a = step(&buf, &bad, *t, 1e-5).0;
                let b = step(&buf, f, *t, 2e-3).0;
                // SAFETY: a NULL frame is refused before anything is read.
                let c = unsafe { exo_ffi::exo_step(buf.ctrl(), std::ptr::null(), *t, 0.0, &mut std::mem::zeroed()) };
                (a, b, c)
            });
            assert_eq!((a, b, c), (EXO_ERR_NON_FINITE, EXO_DEADLINE_OVERRUN, EXO_ERR_NULL_POINTER));
            assert_eq!(count, 0, "t {t}: a refused tick allocated");
            codes[2] += 3;
        }
    }
    println!("{ticks} ticks ({} not OK), {} refused calls: no allocation", codes[1], codes[2]);
    // SAFETY: the buffer's size.
    let (code, _, freed) = counted(|| unsafe { exo_ffi::exo_drop(buf.ctrl()) });
    assert_eq!(code, EXO_OK);
    assert_eq!(freed, -live, "exo_drop frees what exo_init kept");
}
