//! The controller's tick on the embedded QP backend allocates nothing (issue 19), counted by
//! exo-control's counting allocator (per thread):
//! - over whole nominal closed loops of both motions, every stage through stopping: the run's
//!   recorded inputs replayed into a fresh controller, which repeats the loop's commands bit for
//!   bit (so these are the loop's ticks);
//! - over forced fallbacks: the soft-equality QP (after the law's QP and its last-output re-solve
//!   fail) and the hold fallback (all three fail), as exo-control's tests/controller.rs forces
//!   them; and a refused sensor frame (the safe command);
//! - over the safe abort's paths (exo-control's `controller::abort`): the return to the seat,
//!   the standing set point and the descent (near the seat, and with both its legs), each
//!   begun on a refused frame in the nominal loop's recorded frames, and the dead force sensor
//!   worked around while aborted.

#[allow(dead_code)]
#[path = "../../exo-control/tests/common/mod.rs"]
mod common;
mod replay_common;

use std::collections::BTreeSet;

use common::allocations;
use exo_control::controller::{AbortMode, Command, Controller, DomainSettings, Fallback, Phase, Sensors};
use exo_control::motion::{Knot, Motion};
use exo_control::qp::QpBackend;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use exo_sim::scenario::{MotionChoice, Scenario};
use replay_common::{root, settings, Recording};

/// Steps `ctrl` under the counter; panics on any allocation.
fn counted_step(ctrl: &mut Controller, s: &Sensors, t: f64, what: &str) -> Command {
    let mut ok = false;
    let n = allocations(|| ok = ctrl.step(s, t).is_ok());
    assert_eq!(n, 0, "{what}: t {t}: {n} allocations (ok {ok})");
    *ctrl.command()
}

fn closed_loop(choice: MotionChoice) {
    let embedded = settings(QpBackend::Embedded, DomainSettings::default().qp);
    let scenario = Scenario { motion: choice, ..Scenario::default() };
    let rec = Recording::of(&scenario, embedded);
    let mut ctrl = rec.controller(&embedded);
    let mut stages = BTreeSet::new();
    for (k, s) in rec.run.samples.iter().enumerate() {
        let c = counted_step(&mut ctrl, &s.input.sensors, s.input.t, choice.name());
        assert_eq!((c.u, c.phase, c.fallback, c.status), (s.u, s.phase, s.fallback, s.status), "tick {k}");
        stages.insert(c.phase);
    }
    let all = BTreeSet::from([Phase::Sitting, Phase::Stand1, Phase::Stand2, Phase::Stopping]);
    assert_eq!(stages, all, "{}: every stage", choice.name());
    println!("{}: {} ticks, 0 allocations, stages {stages:?}", choice.name(), rec.run.samples.len());
}

#[test]
fn the_nominal_chair_to_stand_loop_allocates_nothing_per_tick() {
    closed_loop(MotionChoice::ChairToStand);
}

#[test]
fn the_nominal_chair_to_crouch_to_stand_loop_allocates_nothing_per_tick() {
    closed_loop(MotionChoice::ChairToCrouchToStand);
}

/// A knot as a sitting sensor frame (seat sensor, the feet's Fz spread over the corners).
fn seated(k: &Knot) -> Sensors {
    let feet = [k.wrench[2] / 4.0, k.wrench[8] / 4.0];
    Sensors {
        q: k.q,
        qdot: k.qdot,
        foot_forces: [[feet[0]; 4], [feet[1]; 4]],
        seat_force: Some(k.wrench[14]),
        stamp: k.t,
    }
}

/// The sitting knots of `motion` (but its last) through a controller of it with motors of
/// 1 mN m on the embedded backend, then the last knot as a refused frame; the fallbacks seen.
fn forced(motion: &Motion, what: &str) -> Vec<Fallback> {
    let model = Model::from_urdf_file(root().join("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let mut s = settings(QpBackend::Embedded, DomainSettings::default().qp);
    s.domain.torque_max_nm = [1e-3; 12];
    let mut ctrl = Controller::new(&model, &motion.plan().expect("plan"), &s).expect("controller");
    let mut seen = Vec::new();
    let (last, knots) = motion.domains[0].knots.split_last().expect("knots");
    for k in knots {
        let c = counted_step(&mut ctrl, &seated(k), k.t, what);
        assert!(c.u.iter().all(|u| u.is_finite() && u.abs() <= 1e-3), "{what}: torques within the bounds");
        if !seen.contains(&c.fallback) {
            seen.push(c.fallback);
        }
    }
    // A refused frame: the safe command, no allocation either.
    let mut bad = seated(last);
    bad.q[9] = f64::NAN;
    let n = allocations(|| ctrl.step(&bad, last.t).is_err());
    assert_eq!(n, 0, "{what}: a refused frame allocated");
    assert_eq!(ctrl.command().fallback, Fallback::Hold);
    seen
}

fn chair_to_stand() -> Motion {
    Motion::load(root().join("trajectories/chair_to_stand.mcap")).expect("motion")
}

#[test]
fn the_soft_equality_fallback_allocates_nothing() {
    // A feather-light user and motors of 1 mN m: the output dynamics cannot be met, u = 0 with
    // the gravity wrenches still meets the contact rows (tests/controller.rs).
    let mut motion = chair_to_stand();
    motion.meta.user.mass_kg = 1e-4;
    let seen = forced(&motion, "soft equality");
    assert!(seen.contains(&Fallback::SoftEquality), "{seen:?}");
}

#[test]
fn the_hold_fallback_allocates_nothing() {
    // Frictionless contacts as well: no x meets the seated posture's contact rows.
    let mut motion = chair_to_stand();
    motion.meta.user.mass_kg = 1e-4;
    motion.meta.friction.mu_feet = 1e-9;
    motion.meta.friction.mu_chair = 1e-9;
    motion.meta.friction.gamma_feet_m = 1e-9;
    let seen = forced(&motion, "hold");
    assert!(seen.contains(&Fallback::Hold), "{seen:?}");
}

/// The nominal chair-to-stand's recorded frames into a controller on the embedded backend that
/// aborts on one refused frame, the first refused when the loop entered `at` (plus `after`
/// ticks); every tick counted. Returns the abort's mode and the stages seen after it.
fn aborted_replay(at: Phase, after: usize, bad_forces: bool) -> (AbortMode, Vec<Phase>) {
    let mut embedded = settings(QpBackend::Embedded, DomainSettings::default().qp);
    let rec = Recording::of(&Scenario::default(), embedded);
    embedded.abort.fault_ticks = 1;
    let mut ctrl = rec.controller(&embedded);
    let start = rec.run.samples.iter().position(|s| s.phase == at).expect("the stage") + after;
    let mut phases = Vec::new();
    for (k, s) in rec.run.samples.iter().enumerate() {
        let mut frame = s.input.sensors;
        if k == start || (bad_forces && k > start) {
            frame.foot_forces[0][0] = f64::NAN;
        }
        let mut ok = false;
        let n = allocations(|| ok = ctrl.step(&frame, s.input.t).is_ok());
        assert_eq!(n, 0, "{at:?}: tick {k}: {n} allocations (ok {ok})");
        let c = ctrl.command();
        assert!(c.u.iter().all(|u| u.is_finite()), "tick {k}");
        if c.abort.is_some() && phases.last() != Some(&c.phase) {
            phases.push(c.phase);
        }
    }
    let mode = ctrl.command().abort.expect("aborted").mode;
    (mode, phases)
}

#[test]
fn the_return_to_the_seat_allocates_nothing() {
    let (mode, phases) = aborted_replay(Phase::Sitting, 300, true);
    assert_eq!((mode, phases), (AbortMode::Seated, vec![Phase::Sitting]));
}

#[test]
fn the_standing_set_point_abort_allocates_nothing() {
    let (mode, phases) = aborted_replay(Phase::Stand2, 100, false);
    assert_eq!((mode, phases), (AbortMode::Standing, vec![Phase::Stopping]));
}

#[test]
fn the_descent_allocates_nothing_on_both_legs() {
    // Stand 1 0.85 s in: the ZMP still behind the feet, the set point out of reach, the seat
    // 12 cm below; the way up back to lift-off, then the sitting curve.
    let (mode, phases) = aborted_replay(Phase::Stand1, 850, false);
    assert_eq!((mode, phases), (AbortMode::Descent, vec![Phase::Stand1, Phase::Sitting]));
}

#[test]
fn the_descent_near_the_seat_allocates_nothing() {
    // Stand 1's first ticks: the seat a few mm below, the sitting curve at once.
    let (mode, phases) = aborted_replay(Phase::Stand1, 20, false);
    assert_eq!((mode, phases), (AbortMode::Descent, vec![Phase::Sitting]));
}
