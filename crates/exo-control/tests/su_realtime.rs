//! The SU controller's tick allocates nothing of exo's own: over every knot of both domains of
//! the committed chair-to-stand motion, `SuDomain::step` makes at most one heap allocation,
//! the one Clarabel 0.11.1's `solve()` makes per call for its timers (two on a solver's first
//! solve; see the `qp` module docs and tests/qp_realtime.rs). The error paths make none.
//!
//! A counting global allocator wraps `System`, per thread (a `const` thread-local `Cell`).
#![cfg(feature = "std")]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;
use std::path::{Path, PathBuf};

use exo_control::controller::{SuDomain, SuSettings};
use exo_control::motion::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    // `try_with`: never panic inside the allocator, even during thread teardown.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations<R>(f: impl FnOnce() -> R) -> usize {
    let before = ALLOCS.with(Cell::get);
    black_box(f());
    ALLOCS.with(Cell::get) - before
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

#[test]
fn a_tick_allocates_no_more_than_clarabels_solve() {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo("trajectories/chair_to_stand.mcap")).expect("motion");
    for d in &motion.domains {
        let mut su = SuDomain::new(&model, d, &motion.meta, &SuSettings::default()).expect("new");
        let mut counts = Vec::with_capacity(2 * d.knots.len());
        for pass in 0..2 {
            for k in &d.knots {
                let n = allocations(|| su.step(k.t, &k.q, &k.qdot).map(|c| c.u[0]).expect("step"));
                counts.push((pass, n));
            }
        }
        let first = counts[0].1;
        assert!(first <= 2, "{}: first tick made {first} allocations (Clarabel's first solve makes 2)", d.name);
        for (i, &(pass, n)) in counts.iter().enumerate().skip(1) {
            assert!(n <= 1, "{} tick {i} (pass {pass}): {n} allocations", d.name);
        }
        println!("{}: allocations per tick {:?}", d.name, counts.iter().map(|c| c.1).collect::<Vec<_>>());
        // Error paths allocate nothing.
        let k = &d.knots[0];
        let mut q = k.q;
        q[2] = f64::NAN;
        assert_eq!(allocations(|| su.step(k.t, &q, &k.qdot).is_err()), 0);
    }
}
