//! The safe abort (issue 20) forced branch by branch on the committed chair-to-stand: each
//! trigger, the return to the seat before lift-off (the reversed sitting curve, then resting),
//! the standing set point after it, the settings' checks, and that it never resumes standing.
//! The closed-loop branches are exo-sim's tests/abort.rs.
#![cfg(feature = "std")]

mod common;

use std::path::{Path, PathBuf};

use exo_control::controller::{
    Abort, AbortMode, AbortReason, AbortSettings, Command, ControlError, Controller, ControllerSettings, Fallback,
    Phase, Sensors,
};
use exo_control::motion::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

use common::replay::{knots, sensors};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn load() -> (Model, Motion) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo("trajectories/chair_to_stand.mcap")).expect("motion");
    (model, motion)
}

/// Knots are not a closed loop: the disturbance estimate would read their differences as torques.
fn settings(abort: AbortSettings) -> ControllerSettings {
    let mut s = ControllerSettings { abort, ..ControllerSettings::default() };
    s.disturbance.enabled = false;
    s
}

fn controller(motion: &Motion, s: &ControllerSettings) -> Controller {
    let (model, _) = load();
    Controller::new(&model, &motion.plan().expect("plan"), s).expect("controller")
}

/// The first knot's seated frame at `t` (stamped then): the chair keeps its load.
fn seated_at(motion: &Motion, t: f64) -> Sensors {
    Sensors { stamp: t, ..sensors(&motion.domains[0].knots[0], true) }
}

fn assert_within_bounds(c: &Command, what: &str) {
    let m = exo_control::controller::TABLE8_TORQUE_MAX_NM;
    assert!(c.u.iter().zip(m).all(|(u, m)| u.is_finite() && u.abs() <= m), "{what}: torques");
}

#[test]
fn bad_abort_settings_are_refused_by_name() {
    let (model, motion) = load();
    let plan = motion.plan().expect("plan");
    let d = AbortSettings::default();
    let cases = [
        (AbortSettings { fallback_ticks: 0, ..d }, "abort.fallback_ticks"),
        (AbortSettings { user_force_ticks: 0, ..d }, "abort.user_force_ticks"),
        (AbortSettings { fault_ticks: 0, ..d }, "abort.fault_ticks"),
        (AbortSettings { lift_off_margin: -0.1, ..d }, "abort.lift_off_margin"),
        (AbortSettings { user_force_ratio: 0.5, ..d }, "abort.user_force_ratio"),
        (AbortSettings { user_force_margin_n: f64::NAN, ..d }, "abort.user_force_margin_n"),
        (AbortSettings { return_min_s: 0.0, ..d }, "abort.return_min_s"),
        (AbortSettings { sit_back_drop_m: -0.01, ..d }, "abort.sit_back_drop_m"),
    ];
    for (abort, field) in cases {
        let err = Controller::new(&model, &plan, &settings(abort)).expect_err(field);
        assert_eq!(err, ControlError::BadSetting { field });
    }
}

#[test]
fn the_nominal_replay_never_aborts() {
    let (_, motion) = load();
    let mut ctrl = controller(&motion, &settings(AbortSettings::default()));
    for (_, sitting, k) in knots(&motion) {
        let c = ctrl.step(&sensors(k, sitting), k.t).expect("tick");
        assert_eq!(c.abort, None, "t {}", k.t);
    }
    assert_eq!(ctrl.phase(), Phase::Stopping);
}

#[test]
fn a_chair_that_never_unloads_aborts_back_to_the_seat_and_rests_there() {
    let (_, motion) = load();
    // The frame stands still while the curve runs on: its QP falls back long before t_bez 1.5
    // (the fallback trigger's own test is below); this one isolates the chair's.
    let abort = AbortSettings { fallback_ticks: u32::MAX, user_force_ticks: u32::MAX, ..AbortSettings::default() };
    let mut ctrl = controller(&motion, &settings(abort));
    let sitting = motion.domains[0].duration;
    let dt = 0.01;
    let mut began: Option<Abort> = None;
    let mut last_t_bez = f64::NAN;
    for n in 0..600 {
        let t = n as f64 * dt;
        let c = *ctrl.step(&seated_at(&motion, t), t).expect("tick");
        assert_within_bounds(&c, "seated");
        assert_eq!(c.phase, Phase::Sitting, "t {t}: it never leaves the seat");
        match (began, c.abort) {
            (None, None) => last_t_bez = c.t_bez,
            (None, Some(a)) => {
                assert_eq!((a.reason, a.mode), (AbortReason::LiftOffLate, AbortMode::Seated));
                assert!(last_t_bez >= 1.0 + abort.lift_off_margin - dt / sitting, "triggered at t_bez {last_t_bez}");
                assert!(a.t < (1.0 + abort.lift_off_margin) * sitting + 3.0 * dt, "t {}", a.t);
                // From the sitting curve's end (t_bez clamped to 1): the whole way back.
                assert!((a.path_end - a.t - sitting).abs() < 1e-9, "{a:?}, sitting {sitting} s");
                assert!(c.t_bez.abs() < 1e-9, "the way back starts at t_bez 0: {}", c.t_bez);
                began = Some(a);
            }
            (Some(a), Some(b)) => assert_eq!(a, b, "the abort stays"),
            (Some(_), None) => panic!("t {t}: the abort was dropped"),
        }
    }
    let a = began.expect("it aborted");
    let c = *ctrl.command();
    assert!(c.t > a.path_end && c.t_bez > 1.0, "resting past the way back's end: {c:?}");
    assert_ne!(c.fallback, Fallback::Hold, "the law runs while resting");
}

#[test]
fn a_qp_that_keeps_falling_back_aborts() {
    let (_, mut motion) = load();
    // A feather-light user and motors of 1 mN m (tests/controller.rs): every tick falls back.
    motion.meta.user.mass_kg = 1e-4;
    let abort = AbortSettings { fallback_ticks: 5, ..AbortSettings::default() };
    let mut s = settings(abort);
    s.domain.torque_max_nm = [1e-3; 12];
    let mut ctrl = controller(&motion, &s);
    let knots = &motion.domains[0].knots;
    let mut fell_back = 0;
    for k in knots.iter().take(12) {
        let c = *ctrl.step(&sensors(k, true), k.t).expect("tick");
        match c.abort {
            None => {
                assert_ne!(c.fallback, Fallback::None, "t {}", k.t);
                fell_back += 1;
            }
            Some(a) => {
                assert_eq!((a.reason, a.mode), (AbortReason::QpFallback, AbortMode::Seated));
                assert_eq!(c.phase, Phase::Sitting);
            }
        }
    }
    // Counted on the tick's command, begun on the next tick.
    assert_eq!(fell_back, abort.fallback_ticks as usize);
}

#[test]
fn a_lasting_sensor_fault_aborts_and_a_dead_force_sensor_no_longer_stops_the_law() {
    let (_, motion) = load();
    let abort = AbortSettings { fault_ticks: 3, ..AbortSettings::default() };
    let mut ctrl = controller(&motion, &settings(abort));
    let k = &motion.domains[0].knots[3];
    ctrl.step(&sensors(k, true), k.t).expect("good tick");
    let mut bad = sensors(k, true);
    bad.foot_forces[0][1] = f64::NAN;
    for n in 1..=3 {
        let t = k.t + n as f64 * 1e-3;
        let err = ctrl.step(&Sensors { stamp: t, ..bad }, t).expect_err("refused before the abort");
        assert_eq!(err, ControlError::NonFinite { arg: "foot_forces", index: 1 });
        assert_eq!(ctrl.command().fallback, Fallback::Hold);
    }
    // Aborted: the same frame now runs the way back, the fault reported.
    let t = k.t + 4e-3;
    let c = *ctrl.step(&Sensors { stamp: t, ..bad }, t).expect("the abort's law runs on the state");
    let a = c.abort.expect("aborted");
    assert_eq!((a.reason, a.mode), (AbortReason::SensorFault, AbortMode::Seated));
    assert_eq!(c.fault, Some(ControlError::NonFinite { arg: "foot_forces", index: 1 }));
    assert_ne!(c.fallback, Fallback::Hold);
    assert_within_bounds(&c, "dead foot sensor");
    // A state that cannot be read still gives the safe command.
    let mut worse = Sensors { stamp: t + 1e-3, ..bad };
    worse.q[9] = f64::NAN;
    assert!(ctrl.step(&worse, t + 1e-3).is_err());
    assert_eq!(ctrl.command().fallback, Fallback::Hold);
    assert_eq!(ctrl.command().abort, Some(a));
}

#[test]
fn after_lift_off_the_abort_holds_the_standing_set_point_for_good() {
    let (_, motion) = load();
    let abort = AbortSettings { fault_ticks: 2, ..AbortSettings::default() };
    let mut ctrl = controller(&motion, &settings(abort));
    let all = knots(&motion);
    let mut rest = all.iter();
    // Up to the first knot of stand 2.
    for &(_, sitting, k) in rest.by_ref() {
        if ctrl.step(&sensors(k, sitting), k.t).expect("tick").phase == Phase::Stand2 {
            break;
        }
    }
    let &(_, _, k) = rest.next().expect("a knot of stand 2");
    let mut bad = sensors(k, false);
    bad.qdot[3] = f64::NAN;
    for _ in 0..2 {
        assert!(ctrl.step(&bad, k.t).is_err());
    }
    let c = *ctrl.step(&sensors(k, false), k.t).expect("tick");
    let a = c.abort.expect("aborted");
    assert_eq!((a.reason, a.mode), (AbortReason::SensorFault, AbortMode::Standing));
    assert_eq!((c.phase, a.path_end), (Phase::Stopping, a.t));
    assert!(ctrl.active().set_point().is_some(), "the SP stage runs");
    for &(_, _, k) in rest {
        let c = ctrl.step(&sensors(k, false), k.t).expect("tick");
        assert_eq!((c.phase, c.abort), (Phase::Stopping, Some(a)));
    }
}

#[test]
fn a_user_force_above_its_bound_aborts() {
    let (_, motion) = load();
    // A bound every tick exceeds: no margin, the plan's own size, one tick.
    let abort = AbortSettings {
        user_force_ratio: 1.0,
        user_force_margin_n: 0.0,
        user_force_ticks: 1,
        ..AbortSettings::default()
    };
    let mut ctrl = controller(&motion, &settings(abort));
    let norm = |v: &[f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut above = None;
    for (_, sitting, k) in knots(&motion) {
        let c = *ctrl.step(&sensors(k, sitting), k.t).expect("tick");
        if let Some(a) = c.abort {
            assert_eq!(a.reason, AbortReason::UserForce);
            assert!(above.is_some(), "aborted with no tick above the bound");
            return;
        }
        if norm(&c.zeta) > norm(&c.zeta_plan) {
            above = Some(k.t);
        }
    }
    panic!("no abort: the QP's user force never exceeded the plan's ({above:?})");
}
