//! The hybrid controller's tick allocates nothing of exo's own: over the replay of both
//! committed motions (every knot, then 200 ticks of SP at the final state), each
//! `Controller::step` makes at most one heap allocation per Clarabel `solve()` it runs (Clarabel
//! 0.11.1's timers; a solver's first solve makes two: see the `qp` module docs and
//! tests/qp_realtime.rs). Sensor faults make none.
#![cfg(feature = "std")]

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use exo_control::controller::{Controller, ControllerSettings, Fallback, Phase, Sensors};
use exo_control::motion::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

mod common;
use common::allocations;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// Clarabel solves a tick runs for each outcome (the law's QP, its re-solve, the soft QP).
fn solves(f: Fallback) -> usize {
    match f {
        Fallback::None => 1,
        Fallback::LastOutput => 2,
        Fallback::SoftEquality | Fallback::Hold => 3,
    }
}

fn check(file: &str) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo(file)).expect("motion");
    let mut ctrl =
        Controller::new(&model, &motion.plan().expect("plan"), &ControllerSettings::default()).expect("controller");
    let mut ticks = Vec::new();
    for (i, d) in motion.domains.iter().enumerate() {
        let sitting = d.wrench_len() == 15;
        for k in d.knots.iter().skip(usize::from(i > 0)) {
            let feet = [k.wrench[2] / 4.0, k.wrench[8] / 4.0];
            let seat = Some(if sitting { k.wrench[14] } else { 0.0 });
            ticks.push((
                k.t,
                Sensors {
                    q: k.q,
                    qdot: k.qdot,
                    foot_forces: [[feet[0]; 4], [feet[1]; 4]],
                    seat_force: seat,
                    stamp: k.t,
                },
            ));
        }
    }
    let (t_end, last) = *ticks.last().expect("knots");
    ticks.extend((1..=200).map(|j| {
        let t = t_end + j as f64 * 1e-3;
        let mut s = last;
        s.stamp = t;
        (t, s)
    }));
    let mut started: HashSet<(Phase, bool)> = HashSet::new();
    let mut reached_sp = false;
    for (t, s) in &ticks {
        let mut out = None;
        let n = allocations(|| out = Some(*ctrl.step(s, *t).expect("step")));
        let c = out.expect("command");
        // A solver's first solve makes one more: the stage's QP, and the soft QP on its first use.
        let first_main = started.insert((c.phase, false));
        let first_soft = c.fallback == Fallback::SoftEquality && started.insert((c.phase, true));
        let allowed = solves(c.fallback) + usize::from(first_main) + usize::from(first_soft);
        assert!(n <= allowed, "{file} t {t}: {n} allocations, {allowed} allowed ({:?}, {:?})", c.phase, c.fallback);
        reached_sp |= c.phase == Phase::Stopping;
    }
    assert!(reached_sp, "{file}: the replay must reach SP");
    // A sensor fault is refused before any solve.
    let mut bad = last;
    bad.q[10] = f64::NAN;
    let n = allocations(|| ctrl.step(&bad, t_end + 1.0).map(|c| c.u[0]).is_err());
    assert_eq!(n, 0, "{file}: a refused tick allocated");
}

#[test]
fn chair_to_stand_ticks_allocate_only_clarabels_timers() {
    check("trajectories/chair_to_stand.mcap");
}

#[test]
fn chair_to_crouch_to_stand_ticks_allocate_only_clarabels_timers() {
    check("trajectories/chair_to_crouch_to_stand.mcap");
}
