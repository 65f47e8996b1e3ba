//! Shared by exo-control's real-time tests: a counting global allocator. It wraps `System` and
//! counts per thread (a `const` thread-local `Cell`: no allocation, no destructor), so tests on
//! other threads cannot disturb a measurement; besides the allocations it sums their bytes and
//! the bytes live ([`bytes`]: what a one-time init arena must hold). A test file that declares `mod common;` runs
//! under it. `controller_qp`: seeded QPs of the controller's reduced shape; `replay`: the committed
//! motions' knots as sensor frames.
#![allow(dead_code)] // each test file uses part of it

pub mod controller_qp;
pub mod replay;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

/// The counting allocator.
pub struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
    static LAST_SIZE: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
}

fn bump(size: usize) {
    // `try_with`: never panic inside the allocator, even during thread teardown.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
    let _ = LAST_SIZE.try_with(|c| c.set(size));
    let _ = BYTES.try_with(|c| c.set(c.get() + size));
    grow(size as isize);
}

/// Adds `delta` to the live bytes, raising the peak.
fn grow(delta: isize) {
    let _ = LIVE.try_with(|live| {
        live.set(live.get().wrapping_add_signed(delta));
        let _ = PEAK.try_with(|p| p.set(p.get().max(live.get())));
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump(new_size);
        grow(-(layout.size() as isize));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        grow(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The number of allocations this thread makes while running `f`.
pub fn allocations<R>(f: impl FnOnce() -> R) -> usize {
    let before = ALLOCS.with(Cell::get);
    black_box(f());
    ALLOCS.with(Cell::get) - before
}

/// What `f` allocates on this thread, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bytes {
    /// Allocations made.
    pub count: usize,
    /// Bytes of every allocation (a realloc counts its new size): what a bump arena that never
    /// frees must hold.
    pub total: usize,
    /// The most bytes live at once, above the live bytes at the start.
    pub peak: usize,
    /// Bytes still live when `f` returns (those it returns included).
    pub live: usize,
}

/// Runs `f`, counting what it allocates on this thread; returns its result and the count.
pub fn bytes<R>(f: impl FnOnce() -> R) -> (R, Bytes) {
    let (count0, total0, live0) = (ALLOCS.with(Cell::get), BYTES.with(Cell::get), LIVE.with(Cell::get));
    PEAK.with(|p| p.set(live0));
    let r = f();
    let live = LIVE.with(Cell::get).wrapping_sub(live0);
    let count = ALLOCS.with(Cell::get) - count0;
    let b = Bytes { count, total: BYTES.with(Cell::get) - total0, peak: PEAK.with(Cell::get) - live0, live };
    (r, b)
}

/// The size in bytes of this thread's most recent allocation.
pub fn last_allocation_size() -> usize {
    LAST_SIZE.with(Cell::get)
}
