//! The hybrid [`Controller`] on the committed motions: replaying the optimal states tick by tick
//! (the stage sequence, feasibility, the equality rows, u against u*), sensor faults (typed
//! error, safe command), the watchdog (stale frames, encoder jumps, a dead foot), the fallbacks on an impossible QP, and a warm-updated domain QP against
//! a freshly built one.
#![cfg(feature = "std")]

mod common;

use std::path::{Path, PathBuf};

use exo_control::controller::{
    ControlError, Controller, ControllerSettings, DomainController, DomainSettings, Fallback, Phase, Sensors,
    TABLE8_TORQUE_MAX_NM,
};
use exo_control::motion::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

use common::replay::{knots, sensors};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn load(file: &str) -> (Model, Motion) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo(file)).expect("motion");
    motion.check_urdf(repo("assets/urdf/exo_nominal.urdf")).expect("the motion's model");
    (model, motion)
}

/// Replays `file`; fallbacks are allowed only in the domains named in `fallback_domains`, and
/// never `Hold`. Returns the number of knots that fell back.
fn replay(file: &str, fallback_domains: &[&str]) -> usize {
    let (model, motion) = load(file);
    // Knots are not a closed loop: a knot's state and wrenches do not follow from the last
    // command, which the disturbance estimate would read as a torque.
    let mut settings = ControllerSettings::default();
    settings.disturbance.enabled = false;
    let mut ctrl = Controller::new(&model, &motion.plan().expect("plan"), &settings).expect("controller");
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
fn the_command_publishes_the_plans_user_force() {
    // What the loop's user model pushes: the tracked domain's zeta*(t), the knot's own value at
    // a knot time; zero once stopping. Not the QP's zeta.
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let mut ctrl =
        Controller::new(&model, &motion.plan().expect("plan"), &ControllerSettings::default()).expect("controller");
    let (mut checked, mut stopping, mut differs) = (0, 0, false);
    for (i, sitting, k) in knots(&motion) {
        let cmd = *ctrl.step(&sensors(k, sitting), k.t).expect("step");
        if cmd.phase == Phase::Stopping {
            assert_eq!(cmd.zeta_plan, [0.0; 3], "t {}", k.t);
            stopping += 1;
        } else if cmd.domain == i {
            let err = cmd.zeta_plan.iter().zip(&k.zeta_torso).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(err < 1e-9, "t {}: zeta_plan {:?}, knot {:?}", k.t, cmd.zeta_plan, k.zeta_torso);
            differs |= cmd.zeta_plan != cmd.zeta;
            checked += 1;
        }
    }
    assert!(checked > 20 && stopping > 0, "{checked} knots checked, {stopping} stopping");
    assert!(differs, "the published plan is its own field, not the QP's zeta");
}

#[test]
fn bad_sensors_give_a_typed_error_and_a_safe_command() {
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let mut ctrl =
        Controller::new(&model, &motion.plan().expect("plan"), &ControllerSettings::default()).expect("controller");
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

/// Asserts that `err` is the safe command's recorded fault: the torques held, within bounds.
fn assert_safe(ctrl: &Controller, err: ControlError, held: &[f64; 12], what: &str) {
    let c = ctrl.command();
    assert_eq!(c.fault, Some(err), "{what}");
    assert_eq!(c.fallback, Fallback::Hold, "{what}");
    assert_eq!(&c.u, held, "{what}: the safe command holds the last torques");
}

#[test]
fn the_watchdog_refuses_stale_and_out_of_order_frames() {
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let mut ctrl =
        Controller::new(&model, &motion.plan().expect("plan"), &ControllerSettings::default()).expect("controller");
    let k = &motion.domains[0].knots[3];
    // (Field by field, not `Sensors { stamp, ..base }`: clippy 1.95 crashes on the struct update
    // of this struct in a closure.)
    let at = |stamp: f64| {
        let mut s = sensors(k, true);
        s.stamp = stamp;
        s
    };
    let t0 = k.t;
    let good = ctrl.step(&at(t0), t0).expect("fresh").u;
    // One tick of latency and a lost frame pass (limit 2.5 ms).
    // The same frame again, 1 ms and 2 ms later (a late bus).
    ctrl.step(&at(t0), t0 + 1e-3).expect("1 ms old");
    let held = ctrl.step(&at(t0), t0 + 2e-3).expect("2 ms old").u;
    // A frozen bus: the same frame 3 ms later.
    let err = ctrl.step(&at(t0), t0 + 3e-3).expect_err("3 ms old");
    assert_eq!(err, ControlError::StaleSensors { stamp: t0, t: t0 + 3e-3 });
    assert_safe(&ctrl, err, &held, "stale");
    // From the future.
    let err = ctrl.step(&at(t0 + 5e-3), t0 + 4e-3).expect_err("from the future");
    assert!(matches!(err, ControlError::StaleSensors { .. }), "{err}");
    // Fresh again, then a frame older than the last one (out of order).
    ctrl.step(&at(t0 + 5e-3), t0 + 5e-3).expect("fresh again");
    let err = ctrl.step(&at(t0 + 4.5e-3), t0 + 5.5e-3).expect_err("out of order");
    assert!(matches!(err, ControlError::StaleSensors { .. }), "{err}");
    assert!(good.iter().all(|u| u.is_finite()));
    let err = ctrl.step(&at(f64::NAN), t0 + 6e-3).expect_err("NaN stamp");
    assert_eq!(err, ControlError::NonFinite { arg: "stamp", index: 0 });
}

#[test]
fn the_watchdog_refuses_an_encoder_jump_the_rates_do_not_explain() {
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let mut ctrl =
        Controller::new(&model, &motion.plan().expect("plan"), &ControllerSettings::default()).expect("controller");
    let k = &motion.domains[0].knots[3];
    let frame = |t: f64, dq: f64| {
        let mut s = sensors(k, true);
        s.stamp = t;
        s.q[9] += dq;
        s
    };
    let t0 = k.t;
    let held = ctrl.step(&frame(t0, 0.0), t0).expect("first").u;
    let err = ctrl.step(&frame(t0 + 1e-3, 0.05), t0 + 1e-3).expect_err("a 0.05 rad jump in 1 ms");
    match err {
        ControlError::InconsistentSensors { check: "encoder", index: 9, value } => {
            assert!((value - 0.05).abs() < 0.01, "residual {value}")
        }
        e => panic!("expected the encoder check, got {e}"),
    }
    assert_safe(&ctrl, err, &held, "encoder");
    // The new position holds still: consistent with the (small) rates again.
    ctrl.step(&frame(t0 + 2e-3, 0.05), t0 + 2e-3).expect("consistent again");
    // A 0.01 rad step is within the residual allowed (0.02 rad).
    ctrl.step(&frame(t0 + 3e-3, 0.06), t0 + 3e-3).expect("small step");
    // Frames further apart than the pair window are not compared.
    ctrl.step(&frame(t0 + 10e-3, 0.2), t0 + 10e-3).expect("not a pair");
}

#[test]
fn the_watchdog_finds_a_dead_foot_where_the_sitting_guard_relies_on_it() {
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let k = &motion.domains[0].knots[3];
    assert!(k.wrench[2] > 150.0 && k.wrench[8] > 150.0, "the knot loads both feet: {:?}", &k.wrench[..12]);
    let settings = ControllerSettings::default();
    let ticks = settings.watchdog.dead_foot_ticks as usize;
    let frame = |j: usize, seat: Option<f64>, dead: bool| {
        let t = k.t + j as f64 * 1e-3;
        let mut s = sensors(k, true);
        (s.stamp, s.seat_force) = (t, seat);
        if dead {
            s.foot_forces[0] = [0.0; 4];
        }
        (s, t)
    };
    // Sitting without a seat sensor: the chair estimate rests on the feet.
    let mut ctrl = Controller::new(&model, &motion.plan().expect("plan"), &settings).expect("controller");
    let (s, t) = frame(0, None, false);
    ctrl.step(&s, t).expect("healthy");
    for j in 1..ticks {
        let (s, t) = frame(j, None, true);
        let c = ctrl.step(&s, t).unwrap_or_else(|e| panic!("tick {j} of the dead foot: {e}"));
        assert_eq!(c.fault, None, "tick {j}: not dead yet");
    }
    // Dead for the watchdog's ticks: reported, and the controller goes on (a degradation: the
    // sitting guard takes the solution's chair force instead of the sensors' estimate).
    for j in ticks..ticks + 3 {
        let (s, t) = frame(j, None, true);
        let last_solution_chair = ctrl.command().gamma[14];
        let c = *ctrl.step(&s, t).unwrap_or_else(|e| panic!("tick {j}: a dead foot is not an error: {e}"));
        match c.fault {
            Some(ControlError::InconsistentSensors { check: "foot", index: 0, value }) => {
                assert!(value > 100.0, "{value}")
            }
            f => panic!("tick {j}: expected the foot check, got {f:?}"),
        }
        assert_ne!(c.fallback, Fallback::Hold, "the state feedback goes on");
        assert_eq!(c.chair_force_n, last_solution_chair, "the guard's chair force is the solution's");
        assert!(c.u.iter().zip(TABLE8_TORQUE_MAX_NM).all(|(u, m)| u.is_finite() && u.abs() <= m));
    }
    // The foot recovers: no fault.
    let (s, t) = frame(ticks + 3, None, false);
    assert_eq!(ctrl.step(&s, t).expect("recovered").fault, None);
    // A seat sensor makes the feet irrelevant to the guard: no fault.
    let mut ctrl = Controller::new(&model, &motion.plan().expect("plan"), &settings).expect("controller");
    for j in 0..=2 * ticks {
        let (s, t) = frame(j, Some(k.wrench[14]), j > 0);
        ctrl.step(&s, t).unwrap_or_else(|e| panic!("with a seat sensor, tick {j}: {e}"));
    }
    // Standing, the foot forces steer nothing: no fault either.
    let mut ctrl = Controller::new(&model, &motion.plan().expect("plan"), &settings).expect("controller");
    let mut last = None;
    for (_, sitting, k) in knots(&motion) {
        ctrl.step(&sensors(k, sitting), k.t).expect("replay");
        if ctrl.phase() == Phase::Stand2 {
            last = Some(k);
            break;
        }
    }
    let k = last.expect("the replay reaches stand 2");
    for j in 1..=2 * ticks {
        let t = k.t + j as f64 * 1e-3;
        let mut s = sensors(k, false);
        (s.stamp, s.seat_force) = (t, None);
        s.foot_forces[0] = [0.0; 4];
        ctrl.step(&s, t).unwrap_or_else(|e| panic!("standing, tick {j}: {e}"));
    }
}

#[test]
fn an_impossible_qp_falls_back_and_says_so() {
    let (model, mut motion) = load("trajectories/chair_to_stand.mcap");
    // A feather-light user (no user force to speak of) and motors of 1 mN m: the output
    // dynamics cannot be met, while u = 0 with the gravity wrenches still meets the contact rows.
    motion.meta.user.mass_kg = 1e-4;
    let settings = DomainSettings { torque_max_nm: [1e-3; 12], ..DomainSettings::default() };
    let d = &motion.domains[0];
    let mut dc = DomainController::su(&model, &d.plan().expect("plan"), &motion.plan().expect("plan"), None, &settings)
        .expect("controller");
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
        let mut dc = DomainController::su(
            &model,
            &d.plan().expect("plan"),
            &motion.plan().expect("plan"),
            None,
            &DomainSettings::default(),
        )
        .expect("controller");
        *dc.step(k.t, &k.q, &k.qdot).expect("step")
    };
    // Frictionless contacts and no torque: the seated posture's contact forces cannot be met
    // by any x, with or without the equality rows.
    motion.meta.friction.mu_feet = 1e-9;
    motion.meta.friction.mu_chair = 1e-9;
    motion.meta.friction.gamma_feet_m = 1e-9;
    motion.meta.user.mass_kg = 1e-4;
    let settings = DomainSettings { torque_max_nm: [1e-3; 12], ..DomainSettings::default() };
    let mut dc = DomainController::su(&model, &d.plan().expect("plan"), &motion.plan().expect("plan"), None, &settings)
        .expect("controller");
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
        let mut warm = DomainController::su(&model, &d.plan().expect("plan"), &motion.plan().expect("plan"), None, &s)
            .expect("warm");
        for k in &d.knots {
            let w = *warm.step(k.t, &k.q, &k.qdot).expect("warm step");
            let mut fresh =
                DomainController::su(&model, &d.plan().expect("plan"), &motion.plan().expect("plan"), None, &s)
                    .expect("fresh");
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
            &d.plan().expect("plan"),
            &motion.plan().expect("plan"),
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

#[test]
fn the_qp_keeps_its_wrenches_in_the_cone_share() {
    // eq. 9-11 with mu, gamma scaled by `cone_share`: every solved knot's predicted wrenches
    // [right foot 6, left foot 6, chair 3] stay in that share of their cones.
    let (model, motion) = load("trajectories/chair_to_stand.mcap");
    let f = motion.meta.friction;
    for share in [0.8, 0.6] {
        let settings = DomainSettings { cone_share: share, ..DomainSettings::default() };
        let d = &motion.domains[0];
        let (dp, plan) = (d.plan().expect("plan"), motion.plan().expect("plan"));
        let mut dc = DomainController::su(&model, &dp, &plan, None, &settings).expect("controller");
        let mut solved = 0;
        for k in &d.knots {
            let c = *dc.step(k.t, &k.q, &k.qdot).expect("step");
            if c.fallback == Fallback::Hold {
                continue;
            }
            solved += 1;
            let g = c.gamma;
            let tol = 1e-6 * g[2].max(g[8]).max(g[14]).max(1.0);
            for (start, mu, torsion) in [(0, f.mu_feet, true), (6, f.mu_feet, true), (12, f.mu_chair, false)] {
                let fz = g[start + 2];
                let cone = share * mu / std::f64::consts::SQRT_2 * fz;
                assert!(
                    g[start].abs() <= cone + tol && g[start + 1].abs() <= cone + tol,
                    "share {share}, t {}: {g:?}",
                    k.t
                );
                if torsion {
                    assert!(g[start + 5].abs() <= share * f.gamma_feet_m * fz + tol, "share {share}, t {}: {g:?}", k.t);
                }
            }
        }
        assert!(solved > d.knots.len() / 2, "share {share}: {solved} of {} knots solved", d.knots.len());
    }
    for bad in [0.0, 1.5, f64::NAN] {
        let settings = DomainSettings { cone_share: bad, ..DomainSettings::default() };
        let (dp, plan) = (motion.domains[0].plan().expect("plan"), motion.plan().expect("plan"));
        match DomainController::su(&model, &dp, &plan, None, &settings) {
            Err(ControlError::BadSetting { field }) => assert_eq!(field, "cone_share"),
            other => panic!("cone_share {bad}: {:?}", other.map(|_| ())),
        }
    }
}
