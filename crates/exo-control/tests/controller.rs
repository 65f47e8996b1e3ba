//! The hybrid [`Controller`] on the committed motions: replaying the optimal states tick by tick
//! (the stage sequence, feasibility, the equality rows, u against u*), sensor faults (typed
//! error, safe command), the fallbacks on an impossible QP, and a warm-updated domain QP against
//! a freshly built one.
#![cfg(feature = "std")]

use std::path::{Path, PathBuf};

use exo_control::controller::{
    ControlError, Controller, ControllerSettings, DomainController, DomainSettings, Fallback, Phase, Sensors,
    TABLE8_TORQUE_MAX_NM,
};
use exo_control::motion::{Knot, Motion};
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn load(file: &str) -> (Model, Motion) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo(file)).expect("motion");
    motion.check_urdf(repo("assets/urdf/exo_nominal.urdf")).expect("the motion's model");
    (model, motion)
}

/// The sensors at a knot: its state, a seat sensor reading the chair's Fz (0 standing), the
/// feet's Fz spread evenly over the corners.
fn sensors(k: &Knot, sitting: bool) -> Sensors {
    let feet = [k.wrench[2] / 4.0, k.wrench[8] / 4.0];
    Sensors {
        q: k.q,
        qdot: k.qdot,
        foot_forces: [[feet[0]; 4], [feet[1]; 4]],
        seat_force: Some(if sitting { k.wrench[14] } else { 0.0 }),
    }
}

/// Every knot of the motion in time order (a domain's first knot repeats the previous one's
/// last; it is fed once), with whether it is sitting.
fn knots(motion: &Motion) -> Vec<(usize, bool, &Knot)> {
    let mut out = Vec::new();
    for (i, d) in motion.domains.iter().enumerate() {
        let skip = usize::from(i > 0);
        let sitting = d.wrench_len() == 15;
        out.extend(d.knots.iter().skip(skip).map(|k| (i, sitting, k)));
    }
    out
}

/// Replays `file`; fallbacks are allowed only in the domains named in `fallback_domains`, and
/// never `Hold`. Returns the number of knots that fell back.
fn replay(file: &str, fallback_domains: &[&str]) -> usize {
    let (model, motion) = load(file);
    let mut ctrl = Controller::new(&model, &motion, &ControllerSettings::default()).expect("controller");
    let mut phases = Vec::new();
    let mut worst_u = 0.0f64;
    let mut fallbacks = 0;
    for (i, sitting, k) in knots(&motion) {
        let cmd = *ctrl.step(&sensors(k, sitting), k.t).unwrap_or_else(|e| panic!("{file} t {}: {e}", k.t));
        if cmd.fallback != Fallback::None {
            let name = motion.domains[i].name.as_str();
            assert!(fallback_domains.contains(&name), "{file} t {}: {:?} in {name}", k.t, cmd.fallback);
            assert_ne!(cmd.fallback, Fallback::Hold, "{file} t {}", k.t);
            fallbacks += 1;
            continue;
        }
        assert!(cmd.u.iter().zip(TABLE8_TORQUE_MAX_NM).all(|(u, m)| u.is_finite() && u.abs() <= m));
        if phases.last() != Some(&cmd.phase) {
            phases.push(cmd.phase);
        }
        if cmd.phase != Phase::Stopping {
            // At a boundary knot the stage may switch a tick early or late.
            assert!(cmd.domain.abs_diff(i) <= 1, "{file} t {}: tracks domain {} at a knot of {i}", k.t, cmd.domain);
            // The equality rows of the stage hold at its solution.
            let dc = ctrl.active();
            let t = dc.output_terms();
            let jq = t.jacobian() * dc.expected_qddot();
            for r in 0..dc.ny() {
                let res = (jq[r] + t.jdot_qdot()[r] - dc.output_acceleration()[r]).abs();
                assert!(res < 1e-6, "{file} t {}: equality row {r} residual {res:.2e}", k.t);
            }
            let scale = k.u.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let du = cmd.u.iter().zip(&k.u).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            worst_u = worst_u.max(du / scale);
        }
    }
    assert_eq!(phases, [Phase::Sitting, Phase::Stand1, Phase::Stand2, Phase::Stopping], "{file}");
    println!("{file}: max |u - u*| / max |u*| over the SU knots = {worst_u:.2e}; {fallbacks} knots fell back");
    // The motions are optimised on their Bezier outputs: at the knots y = ydot = 0 and u = u*.
    assert!(worst_u < 1e-3, "{file}: max |u - u*| / max |u*| = {worst_u:.2e}");
    fallbacks
}

#[test]
fn replay_chair_to_stand() {
    assert_eq!(replay("trajectories/chair_to_stand.mcap", &[]), 0);
}

#[test]
fn replay_chair_to_crouch_to_stand() {
    assert_eq!(replay("trajectories/chair_to_crouch_to_stand.mcap", &[]), 0);
}

#[test]
fn bad_sensors_give_a_typed_error_and_a_safe_command() {
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let mut ctrl = Controller::new(&model, &motion, &ControllerSettings::default()).expect("controller");
    let k = &motion.domains[0].knots[3];
    let good = *ctrl.step(&sensors(k, true), k.t).expect("good tick");
    type Corruption = (&'static str, fn(&mut Sensors));
    let cases: [Corruption; 5] = [
        ("q NaN", |s| s.q[9] = f64::NAN),
        ("qdot inf", |s| s.qdot[2] = f64::INFINITY),
        ("knee far out", |s| s.q[9] = 7.0),
        ("rate too fast", |s| s.qdot[12] = 400.0),
        ("force NaN", |s| s.foot_forces[1][2] = f64::NAN),
    ];
    for (name, corrupt) in cases {
        let mut s = sensors(k, true);
        corrupt(&mut s);
        let err = ctrl.step(&s, k.t + 1e-3).expect_err(name);
        assert!(matches!(err, ControlError::NonFinite { .. } | ControlError::SensorOutOfRange { .. }), "{name}: {err}");
        let c = ctrl.command();
        assert_eq!(c.fault, Some(err), "{name}");
        assert_eq!(c.fallback, Fallback::Hold, "{name}");
        assert_eq!(c.u, good.u, "{name}: the safe command holds the last torques");
        assert!(c.u.iter().zip(TABLE8_TORQUE_MAX_NM).all(|(u, m)| u.is_finite() && u.abs() <= m), "{name}");
    }
    let err = ctrl.step(&sensors(k, true), f64::NAN).expect_err("NaN time");
    assert_eq!(err, ControlError::NonFinite { arg: "t", index: 0 });
    // The controller recovers on good sensors.
    let c = ctrl.step(&sensors(k, true), k.t + 2e-3).expect("good again");
    assert_eq!((c.fault, c.fallback), (None, Fallback::None));
}

#[test]
fn an_impossible_qp_falls_back_and_says_so() {
    let (model, mut motion) = load("trajectories/chair_to_stand.mcap");
    // A feather-light user (no user force to speak of) and motors of 1 mN m: the output
    // dynamics cannot be met, while u = 0 with the gravity wrenches still meets the contact rows.
    motion.meta.user.mass_kg = 1e-4;
    let settings = DomainSettings { torque_max_nm: [1e-3; 12], ..DomainSettings::default() };
    let d = &motion.domains[0];
    let mut dc = DomainController::su(&model, d, &motion.meta, None, &settings).expect("controller");
    let k = &d.knots[5];
    let c = *dc.step(k.t, &k.q, &k.qdot).expect("step");
    assert_eq!(c.fallback, Fallback::SoftEquality, "status {:?}", c.status);
    assert!(c.u.iter().all(|u| u.is_finite() && u.abs() <= 1e-3));
    assert!(c.zeta.iter().all(|z| z.is_finite()));
}

#[test]
fn with_no_solvable_qp_the_last_command_is_held_within_limits() {
    let (model, mut motion) = load("trajectories/chair_to_stand.mcap");
    let d = motion.domains[0].clone();
    let k = &d.knots[5];
    let good = {
        let mut dc =
            DomainController::su(&model, &d, &motion.meta, None, &DomainSettings::default()).expect("controller");
        *dc.step(k.t, &k.q, &k.qdot).expect("step")
    };
    // Frictionless contacts and no torque: the seated posture's contact forces cannot be met
    // by any x, with or without the equality rows.
    motion.meta.friction.mu_feet = 1e-9;
    motion.meta.friction.mu_chair = 1e-9;
    motion.meta.friction.gamma_feet_m = 1e-9;
    motion.meta.user.mass_kg = 1e-4;
    let settings = DomainSettings { torque_max_nm: [1e-3; 12], ..DomainSettings::default() };
    let mut dc = DomainController::su(&model, &d, &motion.meta, None, &settings).expect("controller");
    dc.set_last_command(&good.u, &good.zeta);
    let c = *dc.step(k.t, &k.q, &k.qdot).expect("step");
    assert_eq!(c.fallback, Fallback::Hold, "status {:?}", c.status);
    assert!(c.u.iter().all(|u| u.is_finite() && u.abs() <= 1e-3), "held torques clamped to the bounds");
    assert!(c.zeta.iter().all(|z| z.is_finite()));
}

#[test]
fn a_warm_updated_domain_qp_matches_a_fresh_one() {
    let (model, motion) = load("trajectories/chair_to_crouch_to_stand.mcap");
    let mut compared = 0;
    for d in &motion.domains {
        let s = DomainSettings::default();
        let mut warm = DomainController::su(&model, d, &motion.meta, None, &s).expect("warm");
        for k in &d.knots {
            let w = *warm.step(k.t, &k.q, &k.qdot).expect("warm step");
            let mut fresh = DomainController::su(&model, d, &motion.meta, None, &s).expect("fresh");
            let f = *fresh.step(k.t, &k.q, &k.qdot).expect("fresh step");
            assert_eq!(w.fallback, f.fallback, "{} t {}", d.name, k.t);
            if w.fallback != Fallback::None {
                continue; // a fallback's reference is the last output, which differs
            }
            compared += 1;
            let du = w.u.iter().zip(&f.u).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let dz = w.zeta.iter().zip(&f.zeta).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                du < 1e-6 && dz < 1e-6,
                "{} t {}: |du| {du:.2e}, |dzeta| {dz:.2e} ({:?} {:?} / {:?} {:?})",
                d.name,
                k.t,
                w.status,
                w.fallback,
                f.status,
                f.fallback
            );
        }
    }
    let total: usize = motion.domains.iter().map(|d| d.knots.len()).sum();
    assert!(compared * 10 >= total * 8, "only {compared} of {total} knots solved without fallback");
}

#[test]
fn literature_outputs_plug_into_the_same_qp() {
    use exo_control::bezier::BezierOutputs;
    use exo_control::outputs::{OutputSet, OutputTerms};
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let d = &motion.domains[1];
    let mut data = exo_dynamics::Data::new(&model);
    let mut terms = OutputTerms::new();
    for set in [OutputSet::Literature1, OutputSet::Literature2] {
        // Their desired evolution: the straight line from the first knot's outputs to the last's.
        let mut ends = Vec::new();
        for k in [&d.knots[0], &d.knots[d.knots.len() - 1]] {
            set.evaluate(&model, &mut data, &k.q, &k.qdot, &mut terms).expect("outputs");
            ends.push(terms.h().to_vec());
        }
        let rows: Vec<Vec<f64>> =
            (0..6).map(|r| vec![ends[0][r], 0.5 * (ends[0][r] + ends[1][r]), ends[1][r]]).collect();
        let bezier = BezierOutputs::new(&rows, d.t_start, d.duration).expect("bezier");
        let mut dc = DomainController::su_with_outputs(
            &model,
            d,
            &motion.meta,
            None,
            set.clone(),
            bezier,
            &DomainSettings::default(),
        )
        .expect("controller");
        // Six outputs: Clarabel solves over 15 - 6 variables, the equality rows eliminated.
        assert_eq!((dc.ny(), dc.pattern().n(), dc.pattern().m_eq()), (6, 9, 0), "{set:?}");
        for k in &d.knots {
            let c = *dc.step(k.t, &k.q, &k.qdot).expect("step");
            assert!(c.u.iter().zip(TABLE8_TORQUE_MAX_NM).all(|(u, m)| u.is_finite() && u.abs() <= m), "{set:?}");
            if c.fallback == Fallback::None {
                let t = dc.output_terms();
                let jq = t.jacobian() * dc.expected_qddot();
                for r in 0..6 {
                    let res = (jq[r] + t.jdot_qdot()[r] - dc.output_acceleration()[r]).abs();
                    assert!(res < 1e-6, "{set:?} t {}: equality row {r} residual {res:.2e}", k.t);
                }
            }
        }
    }
}
