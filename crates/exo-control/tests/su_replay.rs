//! The SU controller (eq. 33-34) replayed on the committed chair-to-stand motion: at every knot
//! (t_k, q_k, qdot_k) of both domains the QP solves, the equality rows hold, and u is compared
//! with the optimal u*(t_k).
//!
//! Two variants:
//! - tracking: Y = d2h_d - Kd ydot - Kp y from the file's Bezier. The motion is optimised on its
//!   Bezier outputs (trajectories/exo_traj/bezier_stage.py), so y = ydot = 0 and d2h_d equals the
//!   knot's output acceleration: u must be within 1e-3 (relative) of u* (the figure;
//!   the rest is the QP's tolerance).
//! - exact: Y = J_h qddot_k + Jdot_h qdot_k from the knot (the fit's error removed). The optimal
//!   (u*, zeta*) then satisfies every equality row with the knot's wrenches, so it is the QP's
//!   minimiser (cost 0) when it is feasible: u must reproduce u* (asserted).
//!
//! Also: a NaN or mis-sized state is a typed error (no panic), and a rough per-step time.
#![cfg(feature = "std")]

use std::path::{Path, PathBuf};
use std::time::Instant;

use exo_control::controller::{ControlError, DomainController, DomainSettings};
use exo_control::motion::Motion;
use exo_control::outputs::OutputTerms;
use exo_control::qp::{QpSettings, QpStatus};
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

/// |J_h qddot + Jdot_h qdot - Y| allowed (output units / s^2).
const EQ_TOL: f64 = 1e-6;
/// max |u - u*| / max |u*| allowed in the exact variant, per domain.
const EXACT_U_TOL: f64 = 1e-4;
/// The same in the tracking variant, at the default tolerances.
const TRACKING_U_TOL: f64 = 1e-3;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn load() -> (Model, Motion) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo("trajectories/chair_to_stand.mcap")).expect("motion");
    motion.check_urdf(repo("assets/urdf/exo_nominal.urdf")).expect("the motion's model");
    (model, motion)
}

/// Per-domain results of one replay.
struct Replay {
    u_rel: f64,
    zeta_max: f64,
    eq_residual: f64,
    iterations: (u32, u32),
    worst_knot: usize,
    step_us: f64,
}

fn replay(model: &Model, motion: &Motion, name: &str, exact: bool, settings: &DomainSettings) -> Replay {
    let domain = motion.domain(name).expect("domain");
    let mut su =
        DomainController::su(model, &domain.plan().expect("plan"), &motion.plan().expect("plan"), None, settings)
            .expect("DomainController::new");
    let vc = domain.virtual_constraints.to_outputs().expect("vc");
    let mut terms = OutputTerms::new();
    let u_scale = domain.knots.iter().flat_map(|k| k.u).fold(0.0f64, |m, v| m.max(v.abs()));
    let mut r =
        Replay { u_rel: 0.0, zeta_max: 0.0, eq_residual: 0.0, iterations: (u32::MAX, 0), worst_knot: 0, step_us: 0.0 };
    let mut elapsed = 0.0;
    for (k, knot) in domain.knots.iter().enumerate() {
        let start = Instant::now();
        let cmd = if exact {
            vc.evaluate(&knot.q, &knot.qdot, &mut terms).expect("outputs");
            let jq = terms.jacobian() * nalgebra::SVector::<f64, 18>::from(knot.qddot);
            let y: Vec<f64> = (0..vc.ny()).map(|i| jq[i] + terms.jdot_qdot()[i]).collect();
            su.step_with_output_acceleration(knot.t, &knot.q, &knot.qdot, &y)
        } else {
            su.step(knot.t, &knot.q, &knot.qdot)
        };
        let cmd = *cmd.unwrap_or_else(|e| panic!("{name} knot {k} (exact {exact}): {e}"));
        elapsed += start.elapsed().as_secs_f64();
        assert_eq!(cmd.status, QpStatus::Solved, "{name} knot {k}");
        assert!(cmd.u.iter().chain(&cmd.zeta).all(|v| v.is_finite()));
        r.iterations = (r.iterations.0.min(cmd.iterations), r.iterations.1.max(cmd.iterations));
        // Equality rows.
        let t = su.output_terms();
        let jq = t.jacobian() * su.expected_qddot();
        for i in 0..su.ny() {
            let res = (jq[i] + t.jdot_qdot()[i] - su.output_acceleration()[i]).abs();
            r.eq_residual = r.eq_residual.max(res);
        }
        let (u_ff, zeta_ff) = su.feedforward(knot.t);
        assert_eq!(u_ff, knot.u, "u*(t_k) is the knot's u");
        let du = cmd.u.iter().zip(&u_ff).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / u_scale;
        if du > r.u_rel {
            r.u_rel = du;
            r.worst_knot = k;
        }
        let dz = cmd.zeta.iter().zip(&zeta_ff).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        r.zeta_max = r.zeta_max.max(dz);
    }
    r.step_us = elapsed / domain.knots.len() as f64 * 1e6;
    r
}

fn report(
    label: &str,
    motion: &Motion,
    exact: bool,
    settings: &DomainSettings,
    model: &Model,
) -> Vec<(String, Replay)> {
    let mut out = Vec::new();
    for d in &motion.domains {
        let r = replay(model, motion, &d.name, exact, settings);
        println!(
            "{label} {:9}: max|u - u*|/max|u*| = {:.3e} (knot {}), max|zeta - zeta*| = {:.3e} N, \
             equality residual {:.1e}, iterations {}-{}, {:.0} us/step",
            d.name, r.u_rel, r.worst_knot, r.zeta_max, r.eq_residual, r.iterations.0, r.iterations.1, r.step_us
        );
        out.push((d.name.clone(), r));
    }
    out
}

#[test]
fn replay_with_the_bezier_tracking() {
    let (model, motion) = load();
    for (name, r) in report("tracking", &motion, false, &DomainSettings::default(), &model) {
        assert!(r.eq_residual < EQ_TOL, "{name}: equality residual {}", r.eq_residual);
        assert!(r.u_rel < TRACKING_U_TOL, "{name}: max|u - u*|/max|u*| = {}", r.u_rel);
    }
}

#[test]
fn replay_with_the_knots_output_acceleration_reproduces_u_star() {
    let (model, motion) = load();
    let tight = DomainSettings {
        qp: QpSettings { tol_gap_abs: 1e-9, tol_gap_rel: 1e-9, tol_feas: 1e-9, ..DomainSettings::default().qp },
        ..DomainSettings::default()
    };
    report("exact/default-tol", &motion, true, &DomainSettings::default(), &model);
    for (name, r) in report("exact/tight-tol", &motion, true, &tight, &model) {
        assert!(r.eq_residual < EQ_TOL, "{name}: equality residual {}", r.eq_residual);
        assert!(r.u_rel < EXACT_U_TOL, "{name}: max|u - u*|/max|u*| = {}", r.u_rel);
    }
}

#[test]
fn qp_sizes() {
    let (model, motion) = load();
    for d in &motion.domains {
        let su = DomainController::su(
            &model,
            &d.plan().expect("plan"),
            &motion.plan().expect("plan"),
            None,
            &DomainSettings::default(),
        )
        .expect("new");
        let p = su.pattern();
        println!(
            "{:9}: n {}, equality rows {} ({} nonzeros), inequality rows {} ({} nonzeros: {} wrench rows dense), P {} nonzeros",
            d.name,
            p.n(),
            p.m_eq(),
            p.nnz_a_eq(),
            p.m_in(),
            p.nnz_a_in(),
            su.contact_rows().len(),
            p.nnz_p()
        );
        // The equality rows (one an output) are eliminated: 15 - ny variables remain.
        assert_eq!((p.n(), p.m_eq()), (15 - d.virtual_constraints.outputs.len(), 0));
    }
}

#[test]
fn bad_states_are_typed_errors() {
    let (model, motion) = load();
    let d = &motion.domains[0];
    let mut su = DomainController::su(
        &model,
        &d.plan().expect("plan"),
        &motion.plan().expect("plan"),
        None,
        &DomainSettings::default(),
    )
    .expect("new");
    let k = &d.knots[3];
    let mut q = k.q;
    q[7] = f64::NAN;
    assert_eq!(su.step(k.t, &q, &k.qdot).unwrap_err(), ControlError::NonFinite { arg: "q", index: 7 });
    let mut qdot = k.qdot;
    qdot[0] = f64::INFINITY;
    assert_eq!(su.step(k.t, &k.q, &qdot).unwrap_err(), ControlError::NonFinite { arg: "qdot", index: 0 });
    assert_eq!(su.step(f64::NAN, &k.q, &k.qdot).unwrap_err(), ControlError::NonFinite { arg: "t", index: 0 });
    assert!(matches!(su.step(k.t, &k.q[..17], &k.qdot), Err(ControlError::SizeMismatch { arg: "q", .. })));
    assert!(matches!(
        su.step_with_output_acceleration(k.t, &k.q, &k.qdot, &[0.0; 2]),
        Err(ControlError::SizeMismatch { arg: "command", .. })
    ));
    // Still usable afterwards.
    assert_eq!(su.step(k.t, &k.q, &k.qdot).expect("step").status, QpStatus::Solved);
}
