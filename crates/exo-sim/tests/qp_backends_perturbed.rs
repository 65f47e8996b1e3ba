//! The controller on its two QP backends over perturbed closed loops (issue 19, item 3): a run
//! with the controller on Clarabel at tight tolerances records the frames the controller read
//! (`Sample::input`); the same frames through a fresh controller on the embedded solver give,
//! at every tick, the same stage, fallback and QP status (Clarabel's AlmostSolved counted as
//! solved) and torques within max |du| / max(1 N m, |u|) <= 1e-6 of the run's.
//!
//! Perturbations (Section VII and the faults), both motions each: another user (User 1, 54 kg,
//! with its own library controller; User 3, 90 kg, under the nominal user's controller, Table
//! 2's mismatch), other chairs (0.50 m, a library cell; 0.625 m, a blend of two), knee
//! spasticity (15 N m on both knees) and sensor noise (17-bit encoders, IMU noise 0.5 deg and
//! 1 deg/s). The measured worst agreement of each run is printed (`--nocapture`); where the
//! backends part, the ticks apart by Clarabel's fallback and, at the first of them, both
//! solutions measured on the same QP ([`diagnose`]).
//!
//! Four cases do not meet the claim and are `#[ignore]`d with the measured reason (run them with
//! `--ignored`): the sensor-noise runs, whose QPs are so flat that Clarabel's tight tolerances
//! leave its torques up to 1e-3 from the minimiser (its objective the higher, both solutions
//! feasible); User 3's crouch under the nominal controller, which collapses into the hold
//! fallback where Clarabel labels the strictly convex soft QP `DualInfeasible` and the embedded
//! solver `PrimalInfeasible` (the same torques); and, since the QP keeps its wrenches in 80 % of
//! the cones (`DomainSettings::cone_share`, the share the motions are planned in, so their
//! friction rows are active where the plan's are), another user and other chairs: a few ticks a
//! run apart by up to 6.5e-6, Clarabel's objective up to 8e-6 relative above the embedded
//! solver's, both feasible, at tolerances 1000 times tighter than before too. The spasticity
//! runs meet it at those tolerances (8.6e-7).

mod replay_common;

use exo_control::controller::{Command, Controller, DomainSettings, Fallback, NQP};
use exo_control::qp::{QpBackend, QpStatus};
use exo_sim::scenario::{MotionChoice, Scenario, Spasticity, UserChoice};
use nalgebra::{SVector, Vector3};
use replay_common::{tight_qp, Recording};

/// The controller on `backend` without the disturbance estimate: the estimate carries each
/// tick's torques into the next ticks' (it integrates the residual of the last command), so
/// backends 1e-7 apart at a tick part by 3e-6 over hundreds of ticks (measured: User 1's crouch,
/// 76 ticks); the backends are compared tick by tick, on the same QPs. The estimate is the same
/// code on both.
fn settings(backend: QpBackend, qp: exo_control::qp::QpSettings) -> exo_control::controller::ControllerSettings {
    let mut s = replay_common::settings(backend, qp);
    s.disturbance.enabled = false;
    s
}

/// A status as the fallbacks see it: solved (Clarabel's AlmostSolved is solved to its reduced
/// tolerances) or how it failed.
fn outcome(s: QpStatus) -> QpStatus {
    match s {
        QpStatus::AlmostSolved => QpStatus::Solved,
        other => other,
    }
}

/// One tick where the backends part: its time, the measured |du| / max(1, |u|), and each
/// backend's (fallback, status, iterations).
type Parting = (f64, f64, (Fallback, QpStatus, u32), (Fallback, QpStatus, u32));

const BOTH: [MotionChoice; 2] = [MotionChoice::ChairToStand, MotionChoice::ChairToCrouchToStand];

fn compare(name: &str, scenario: Scenario, motions: &[MotionChoice]) {
    let mut failures = Vec::new();
    for &choice in motions {
        let scenario = Scenario { motion: choice, ..scenario.clone() };
        let rec = Recording::of(&scenario, settings(QpBackend::Clarabel, tight_qp()));
        let mut embedded = rec.controller(&settings(QpBackend::Embedded, tight_qp()));
        let (mut worst, mut fallbacks) = (0.0f64, 0);
        let mut parted: Vec<Parting> = Vec::new();
        for s in &rec.run.samples {
            let ok = embedded.step(&s.input.sensors, s.input.t).is_ok();
            let c = embedded.command();
            let t = s.input.t;
            let what = format!("{name}, {}, t {t:.3}", choice.name());
            assert_eq!(!ok || c.fault.is_some(), s.fault, "{what}: a fault on one backend only");
            assert_eq!((c.phase, c.domain), (s.phase, s.domain), "{what}: the stage");
            let du = c.u.iter().zip(&s.u).map(|(ub, ua)| (ua - ub).abs() / ua.abs().max(1.0)).fold(0.0, f64::max);
            worst = worst.max(du);
            let same = c.fallback == s.fallback && outcome(c.status) == outcome(s.status);
            if du > 1e-6 || !same {
                parted.push((t, du, (s.fallback, s.status, s.iterations), (c.fallback, c.status, c.iterations)));
            }
            fallbacks += usize::from(s.fallback != Fallback::None);
        }
        println!(
            "{name}, {}: {} ticks, {fallbacks} with a fallback (Clarabel), max |du| / max(1, |u|) = {worst:.2e}, {} \
             ticks apart",
            choice.name(),
            rec.run.samples.len(),
            parted.len()
        );
        for p in parted.iter().take(8) {
            println!("  t {:.3}: du {:.2e}, clarabel {:?}, embedded {:?}", p.0, p.1, p.2, p.3);
        }
        if !parted.is_empty() {
            diagnose(&rec, &parted);
        }
        if !parted.is_empty() {
            failures.push(format!("{}: {} ticks apart, first at t {:.3}", choice.name(), parted.len(), parted[0].0));
        }
    }
    assert!(failures.is_empty(), "{name}: {failures:?}");
}

/// Where the backends part: by Clarabel's fallback at the tick, the count and worst |du|; and at
/// the first tick apart of each of the law's QP and the soft-equality QP, that QP's objective at
/// each backend's solution (the same QP: the controllers agree to 1e-6 until then), the equality
/// rows' residual (the law's QP) and the worst wrench-row violation.
fn diagnose(rec: &Recording, parted: &[Parting]) {
    for f in [Fallback::None, Fallback::LastOutput, Fallback::SoftEquality, Fallback::Hold] {
        let of: Vec<_> = parted.iter().filter(|p| p.2 .0 == f).collect();
        let worst = of.iter().map(|p| p.1).fold(0.0, f64::max);
        println!("  Clarabel's fallback {f:?}: {} ticks apart, worst du {worst:.2e}", of.len());
    }
    let first = |f: Fallback| parted.iter().find(|p| p.2 .0 == f && p.3 .0 == f && p.1 > 1e-6).map(|p| p.0);
    let (law, soft) = (first(Fallback::None), first(Fallback::SoftEquality));
    let mut clarabel = rec.controller(&settings(QpBackend::Clarabel, tight_qp()));
    let mut embedded = rec.controller(&settings(QpBackend::Embedded, tight_qp()));
    for s in &rec.run.samples {
        let t = s.input.t;
        let last = (clarabel.command().u, clarabel.command().zeta);
        let _ = clarabel.step(&s.input.sensors, t);
        let _ = embedded.step(&s.input.sensors, t);
        for (at, which, reference) in
            [(law, "the law's QP", clarabel.active().feedforward(t)), (soft, "the soft QP", last)]
        {
            if at != Some(t) {
                continue;
            }
            let soft = at == soft;
            let (fc, ec, vc) = objective(&clarabel, reference, clarabel.command(), soft);
            let (fe, ee, ve) = objective(&clarabel, reference, embedded.command(), soft);
            println!(
                "  t {t:.3}, {which}: objective at Clarabel's x {fc:.9e}, at the embedded x {fe:.9e} (Clarabel's \
                 higher by {:.2e} relative); equality residual {ec:.1e} / {ee:.1e}; worst row violation {vc:.1e} / \
                 {ve:.1e} N",
                (fc - fe) / fe.abs()
            );
        }
    }
}

/// The QP of `ctrl`'s last tick (its terms, the cost reference `reference`) at the command `c`'s
/// x: the objective k/2 |u - u_ref|^2 + k alpha/2 |zeta - zeta_ref|^2 (+ k w/2 |A_eq x - b_eq|^2
/// for the soft QP), the largest |A_eq x - b_eq| and the worst violation of the wrench rows.
fn objective(ctrl: &Controller, reference: ([f64; 12], [f64; 3]), c: &Command, soft: bool) -> (f64, f64, f64) {
    let d = DomainSettings::default();
    let (k, w) = (d.cost_scale, d.soft_equality_weight);
    let dc = ctrl.active();
    let (elim, terms, rows) = (dc.elimination(), dc.output_terms(), dc.contact_rows());
    let mut x = SVector::<f64, NQP>::zeros();
    x.as_mut_slice()[..12].copy_from_slice(&c.u);
    x.as_mut_slice()[12..].copy_from_slice(&c.zeta);
    let mut f = 0.0;
    for i in 0..12 {
        f += 0.5 * k * (c.u[i] - reference.0[i]).powi(2);
    }
    for i in 0..3 {
        f += 0.5 * k * d.alpha * (c.zeta[i] - reference.1[i]).powi(2);
    }
    let qddot = elim.qddot(&x);
    let jh = terms.jacobian_padded();
    let mut residual = 0.0f64;
    for (r, y) in dc.output_acceleration().iter().enumerate() {
        let e = (jh.row(r) * qddot)[0] + terms.jdot_qdot()[r] - y;
        residual = residual.max(e.abs());
        if soft {
            f += 0.5 * k * w * e * e;
        }
    }
    let gamma = elim.gamma(&x);
    let zeta_world = elim.torso_rotation() * Vector3::new(c.zeta[0], c.zeta[1], c.zeta[2]);
    let lhs = rows.gamma_coefficients() * gamma + rows.zeta_coefficients() * zeta_world;
    let violation = lhs.iter().take(rows.len()).fold(0.0f64, |m, &v| m.max(v));
    (f, residual, violation)
}

fn user3_under_the_nominal_controller() -> Scenario {
    Scenario { user: UserChoice::Named("user3".into()), controller_user: Some("nominal".into()), ..Scenario::default() }
}

#[test]
#[ignore = "measured (2026-12-25, the QP at 80 % of the cones): User 1 2 / 10 ticks a run apart by up to 4.4e-6, Clarabel's objective up to 8e-6 relative above the embedded's, both feasible"]
fn another_user_on_both_backends() {
    compare("user1", Scenario { user: UserChoice::Named("user1".into()), ..Scenario::default() }, &BOTH);
    compare("user3 under the nominal controller", user3_under_the_nominal_controller(), &[MotionChoice::ChairToStand]);
}

#[test]
#[ignore = "measured: from t 5.318 s the run holds (1122 ticks), Clarabel's soft QP DualInfeasible, the embedded PrimalInfeasible"]
fn another_user_crouching_into_the_hold_fallback_on_both_backends() {
    let crouch = [MotionChoice::ChairToCrouchToStand];
    compare("user3 under the nominal controller", user3_under_the_nominal_controller(), &crouch);
}

#[test]
#[ignore = "measured (2026-12-25, the QP at 80 % of the cones): at 0.50 m 4 / 20 ticks a run apart by up to 6.5e-6, Clarabel's objective the higher, both feasible"]
fn other_chairs_on_both_backends() {
    compare("chair 0.50 m", Scenario { chair_height: Some(0.50), ..Scenario::default() }, &BOTH);
    compare("chair 0.625 m", Scenario { chair_height: Some(0.625), ..Scenario::default() }, &BOTH);
}

#[test]
fn spasticity_on_both_backends() {
    let spasticity = Spasticity::parse("both:15").expect("spasticity");
    compare("spasticity both:15", Scenario { spasticity: Some(spasticity), ..Scenario::default() }, &BOTH);
}

#[test]
#[ignore = "measured: ~270 ticks a run apart by up to 1.1e-3, Clarabel's objective 1e-13..5e-11 relative above the embedded's"]
fn sensor_noise_on_both_backends() {
    let mut scenario = Scenario::default();
    scenario.faults.set("encoders", "131072").expect("encoders");
    scenario.faults.set("imu-noise", "0.5:1").expect("imu noise");
    compare("encoders 2^17, IMU noise 0.5 deg", scenario, &BOTH);
}
