//! The SU controller's tick allocates nothing of exo's own: over every knot of both domains of
//! the committed chair-to-stand motion, `DomainController::step` makes at most one heap allocation,
//! the one Clarabel 0.11.1's `solve()` makes per call for its timers (two on a solver's first
//! solve; see the `qp` module docs and tests/qp_realtime.rs). The error paths make none.
//!
//! Counted by the shared counting allocator of tests/common.
#![cfg(feature = "std")]

use std::path::{Path, PathBuf};

use exo_control::controller::{DomainController, DomainSettings};
use exo_control::motion::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

mod common;
use common::allocations;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

#[test]
fn a_tick_allocates_no_more_than_clarabels_solve() {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo("trajectories/chair_to_stand.mcap")).expect("motion");
    for d in &motion.domains {
        let mut su = DomainController::su(
            &model,
            &d.plan().expect("plan"),
            &motion.plan().expect("plan"),
            None,
            &DomainSettings::default(),
        )
        .expect("new");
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
