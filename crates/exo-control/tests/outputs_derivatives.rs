//! The outputs layer against finite differences: J_h against central differences of h0, and
//! Jdot_h qdot against d/dt (J_h(q + t qdot) qdot) at t = 0, for random virtual constraints
//! (eq. 29) and for the set-point (eq. 35) and literature (eq. 36) sets on the nominal model;
//! the fixed sets' values against their definitions; typed errors on bad input.

use std::path::Path;

use exo_control::exo_dynamics::urdf::Base;
use exo_control::exo_dynamics::{center_of_mass, Data, Model};
use exo_control::outputs::{
    DesiredOutputs, OutputError, OutputSet, OutputTerms, QuadraticTerm, TrackingError, TrackingGains,
    VirtualConstraints, MAX_OUTPUTS, NQ,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Step of the central differences.
const STEP: f64 = 1e-6;
/// J_h against central differences of h0, relative to max(1, |entry|).
const JAC_TOL: f64 = 1e-7;
/// Jdot_h qdot against central differences of J_h(q + t qdot) qdot.
const JDOT_TOL: f64 = 1e-6;

fn nominal_model() -> Model {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/urdf/exo_nominal.urdf");
    Model::from_urdf_file(urdf, Base::Floating).expect("assets/urdf/exo_nominal.urdf loads")
}

/// A random configuration around the sit-to-stand range, and a random velocity.
fn random_state(rng: &mut ChaCha8Rng) -> ([f64; NQ], [f64; NQ]) {
    let mut q = [0.0; NQ];
    let mut v = [0.0; NQ];
    for k in 0..NQ {
        q[k] = if k < 3 { rng.random_range(-0.5..0.5) } else { rng.random_range(-0.8..0.8) };
        v[k] = rng.random_range(-1.5..1.5);
    }
    (q, v)
}

fn random_vc(rng: &mut ChaCha8Rng) -> VirtualConstraints {
    let ny = rng.random_range(1..=MAX_OUTPUTS);
    let h0: Vec<[f64; NQ]> = (0..ny).map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0))).collect();
    let n_terms = rng.random_range(0..40);
    let mut terms: Vec<QuadraticTerm> = (0..n_terms)
        .map(|_| QuadraticTerm {
            row: rng.random_range(0..ny),
            i: rng.random_range(0..NQ),
            j: rng.random_range(0..NQ),
            coef: rng.random_range(-2.0..2.0),
        })
        .collect();
    // Squares, and a product given in both orders, on purpose.
    terms.push(QuadraticTerm { row: 0, i: 4, j: 4, coef: 0.7 });
    terms.push(QuadraticTerm { row: 0, i: 9, j: 15, coef: -0.3 });
    terms.push(QuadraticTerm { row: 0, i: 15, j: 9, coef: 0.1 });
    VirtualConstraints::new(&h0, &terms).expect("valid virtual constraints")
}

/// Checks `out`'s J_h and Jdot_h qdot against central differences of `eval`.
fn check_against_differences(
    what: &str,
    q: &[f64; NQ],
    v: &[f64; NQ],
    out: &OutputTerms,
    mut eval: impl FnMut(&[f64; NQ], &[f64; NQ], &mut OutputTerms),
) {
    let ny = out.ny();
    let mut plus = OutputTerms::new();
    let mut minus = OutputTerms::new();
    for k in 0..NQ {
        let (mut qp, mut qm) = (*q, *q);
        qp[k] += STEP;
        qm[k] -= STEP;
        eval(&qp, v, &mut plus);
        eval(&qm, v, &mut minus);
        for r in 0..ny {
            let fd = (plus.h()[r] - minus.h()[r]) / (2.0 * STEP);
            let j = out.jacobian()[(r, k)];
            assert!(
                (fd - j).abs() <= JAC_TOL * j.abs().max(1.0),
                "{what}: J_h[{r}, {k}] = {j}, central difference {fd}"
            );
        }
    }
    let (mut qp, mut qm) = (*q, *q);
    for k in 0..NQ {
        qp[k] += STEP * v[k];
        qm[k] -= STEP * v[k];
    }
    eval(&qp, v, &mut plus);
    eval(&qm, v, &mut minus);
    for r in 0..ny {
        let fd = (plus.hdot()[r] - minus.hdot()[r]) / (2.0 * STEP);
        let a = out.jdot_qdot()[r];
        assert!((fd - a).abs() <= JDOT_TOL * a.abs().max(1.0), "{what}: Jdot_h qdot[{r}] = {a}, difference {fd}");
    }
    // J_h qdot is the Jacobian times qdot.
    for r in 0..ny {
        let jv: f64 = (0..NQ).map(|c| out.jacobian()[(r, c)] * v[c]).sum();
        assert!((jv - out.hdot()[r]).abs() <= 1e-12 * jv.abs().max(1.0), "{what}: J_h qdot[{r}]");
    }
    // Rows past ny stay zero in the padded matrix.
    let padded = out.jacobian_padded();
    assert!((ny..MAX_OUTPUTS).all(|r| (0..NQ).all(|c| padded[(r, c)] == 0.0)), "{what}: padding");
}

#[test]
fn virtual_constraints_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for case in 0..50 {
        let vc = random_vc(&mut rng);
        let (q, v) = random_state(&mut rng);
        let mut out = OutputTerms::new();
        vc.evaluate(&q, &v, &mut out).expect("evaluate");
        assert_eq!(out.ny(), vc.ny());
        check_against_differences(&format!("random VC {case}"), &q, &v, &out, |q, v, o| {
            vc.evaluate(q, v, o).expect("evaluate")
        });
    }
}

#[test]
fn virtual_constraints_values_are_eq_29() {
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    let mut h0 = [[0.0; NQ]; 2];
    for row in &mut h0 {
        for x in row.iter_mut() {
            *x = rng.random_range(-1.0..1.0);
        }
    }
    let terms = [
        QuadraticTerm { row: 1, i: 3, j: 3, coef: 0.25 },
        QuadraticTerm { row: 0, i: 2, j: 7, coef: -1.5 },
        QuadraticTerm { row: 0, i: 7, j: 2, coef: 0.5 },
        QuadraticTerm { row: 1, i: 0, j: 1, coef: 2.0 },
        QuadraticTerm { row: 1, i: 1, j: 0, coef: -2.0 }, // cancels the previous term
    ];
    let vc = VirtualConstraints::new(&h0, &terms).expect("valid");
    // Merged: (0, 2, 7, -1.0) and (1, 3, 3, 0.25); the cancelled pair is gone.
    let mut stored: Vec<_> = vc.quadratic_terms().map(|t| (t.row, t.i, t.j, t.coef)).collect();
    stored.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(stored, vec![(0, 2, 7, -1.0), (1, 3, 3, 0.25)]);
    let (q, v) = random_state(&mut rng);
    let mut out = OutputTerms::new();
    vc.evaluate(&q, &v, &mut out).expect("evaluate");
    for (r, row) in h0.iter().enumerate() {
        let mut want: f64 = (0..NQ).map(|c| row[c] * q[c]).sum();
        for t in &terms {
            if t.row == r {
                want += t.coef * q[t.i] * q[t.j];
            }
        }
        assert!((out.h()[r] - want).abs() < 1e-14, "h0[{r}]");
    }
    // Jdot_h qdot: 2 c v_i v_j per term, squares included.
    assert!((out.jdot_qdot()[0] - -2.0 * v[2] * v[7]).abs() < 1e-14);
    assert!((out.jdot_qdot()[1] - 2.0 * 0.25 * v[3] * v[3]).abs() < 1e-14);
}

#[test]
fn output_set_forwards_virtual_constraints() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let model = nominal_model();
    let mut data = Data::new(&model);
    let vc = random_vc(&mut rng);
    let (q, v) = random_state(&mut rng);
    let (mut a, mut b) = (OutputTerms::new(), OutputTerms::new());
    vc.evaluate(&q, &v, &mut a).expect("evaluate");
    let set = OutputSet::from(vc.clone());
    assert_eq!(set.ny(), vc.ny());
    assert!(set.names().is_none() && !set.uses_model());
    set.evaluate(&model, &mut data, &q, &v, &mut b).expect("evaluate");
    assert_eq!(a, b);
}

#[test]
fn fixed_sets_match_finite_differences_on_the_nominal_model() {
    let model = nominal_model();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(35);
    for set in [OutputSet::SetPoint, OutputSet::Literature1, OutputSet::Literature2] {
        set.check_model(&model).expect("the nominal model is in EXO_JOINT_ORDER");
        for case in 0..10 {
            let (q, v) = random_state(&mut rng);
            let mut out = OutputTerms::new();
            set.evaluate(&model, &mut data, &q, &v, &mut out).expect("evaluate");
            assert_eq!(out.ny(), 6);
            let mut data2 = Data::new(&model);
            check_against_differences(&format!("{set:?} {case}"), &q, &v, &out, |q, v, o| {
                set.evaluate(&model, &mut data2, q, v, o).expect("evaluate")
            });
        }
    }
}

#[test]
fn fixed_sets_are_eq_35_and_36() {
    let model = nominal_model();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(36);
    let (q, v) = random_state(&mut rng);
    let com = center_of_mass(&model, &mut data, &q).expect("CoM");
    let (knee_mean, knee_half_diff) = ((q[9] + q[15]) / 2.0, (q[9] - q[15]) / 2.0);
    let ankle_mean = (q[10] + q[16]) / 2.0;
    let cases = [
        (OutputSet::SetPoint, [com[0], com[1], knee_mean, knee_half_diff, q[4], q[3]], true),
        (OutputSet::Literature1, [com[0], com[1], q[3], com[2], knee_half_diff, ankle_mean], true),
        (OutputSet::Literature2, [q[4], q[5], q[3], knee_mean, knee_half_diff, ankle_mean], false),
    ];
    for (set, want, uses_model) in cases {
        let mut out = OutputTerms::new();
        set.evaluate(&model, &mut data, &q, &v, &mut out).expect("evaluate");
        for (r, (&h, w)) in out.h().iter().zip(want).enumerate() {
            assert!((h - w).abs() < 1e-14, "{set:?} output {r}: {h} vs {w}");
        }
        assert_eq!(set.uses_model(), uses_model);
        assert_eq!(set.names().map(|n| n.len()), Some(6));
    }
    assert_eq!(
        OutputSet::SetPoint.names().unwrap(),
        &["com_x", "com_y", "knee_mean", "knee_half_difference", "torso_pitch", "torso_yaw"]
    );
    // y_lit2 has no CoM row: its Jdot qdot is zero and it needs no model.
    let mut out = OutputTerms::new();
    OutputSet::Literature2.evaluate(&model, &mut data, &q, &v, &mut out).expect("evaluate");
    assert!(out.jdot_qdot().iter().all(|&x| x == 0.0));
}

#[test]
fn tracking_error_is_eq_17_18() {
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let vc = random_vc(&mut rng);
    let (q, v) = random_state(&mut rng);
    let mut terms = OutputTerms::new();
    vc.evaluate(&q, &v, &mut terms).expect("evaluate");
    let ny = vc.ny();
    let hd: Vec<f64> = (0..ny).map(|_| rng.random_range(-1.0..1.0)).collect();
    let desired = DesiredOutputs::constant(&hd).expect("set point");
    let gains = TrackingGains::default();
    assert_eq!((gains.kp[0], gains.kd[0]), (100.0, 20.0));
    let mut err = TrackingError::new();
    err.update(&terms, &desired, &gains).expect("update");
    for (r, &hd_r) in hd.iter().enumerate() {
        let y = terms.h()[r] - hd_r;
        let ydot = terms.hdot()[r];
        assert!((err.y()[r] - y).abs() < 1e-15);
        assert!((err.ydot()[r] - ydot).abs() < 1e-15);
        assert!((err.command()[r] - (-20.0 * ydot - 100.0 * y)).abs() < 1e-12);
    }
    // Mismatched ny and bad gains are typed errors.
    let other = DesiredOutputs::constant(&vec![0.0; if ny == 1 { 2 } else { ny - 1 }]).unwrap();
    assert!(matches!(err.update(&terms, &other, &gains), Err(OutputError::OutputsDiffer { .. })));
    let mut bad = gains;
    bad.kd[0] = f64::NAN;
    assert!(matches!(err.update(&terms, &desired, &bad), Err(OutputError::Gain { gain: "kd", index: 0, .. })));
    bad = gains;
    bad.kp[0] = 0.0;
    assert!(matches!(err.update(&terms, &desired, &bad), Err(OutputError::Gain { gain: "kp", index: 0, .. })));
}

#[test]
fn bad_input_gives_typed_errors() {
    let row = [[0.0; NQ]];
    assert!(matches!(VirtualConstraints::new(&[], &[]), Err(OutputError::OutputCount { got: 0 })));
    assert!(matches!(VirtualConstraints::new(&[[0.0; NQ]; 7], &[]), Err(OutputError::OutputCount { got: 7 })));
    let mut nan = row;
    nan[0][3] = f64::NAN;
    assert!(matches!(VirtualConstraints::new(&nan, &[]), Err(OutputError::NonFinite { arg: "h0", index: 0 })));
    let t = |row, i, j, coef| QuadraticTerm { row, i, j, coef };
    let e = VirtualConstraints::new(&row, &[t(1, 0, 0, 1.0)]);
    assert!(matches!(e, Err(OutputError::TermIndex { term: 0, field: "row", index: 1, bound: 1 })));
    let e = VirtualConstraints::new(&row, &[t(0, 0, 0, 1.0), t(0, 2, 18, 1.0)]);
    assert!(matches!(e, Err(OutputError::TermIndex { term: 1, field: "j", index: 18, bound: 18 })));
    let e = VirtualConstraints::new(&row, &[t(0, 0, 0, f64::INFINITY)]);
    assert!(matches!(e, Err(OutputError::NonFinite { arg: "quadratic", index: 0 })));

    let vc = VirtualConstraints::new(&row, &[]).unwrap();
    let mut out = OutputTerms::new();
    let (q, mut v) = ([0.0; NQ], [0.0; NQ]);
    assert!(matches!(vc.evaluate(&q[..17], &v, &mut out), Err(OutputError::SizeMismatch { arg: "q", .. })));
    v[5] = f64::NAN;
    assert!(matches!(vc.evaluate(&q, &v, &mut out), Err(OutputError::NonFinite { arg: "qdot", index: 5 })));

    let model = nominal_model();
    let mut data = Data::new(&model);
    let e = OutputSet::SetPoint.evaluate(&model, &mut data, &q, &v, &mut out);
    assert!(matches!(e, Err(OutputError::NonFinite { arg: "qdot", index: 5 })));
    assert!(matches!(DesiredOutputs::constant(&[]), Err(OutputError::OutputCount { got: 0 })));
    // Every error displays.
    assert!(format!("{}", OutputError::TooManyTerms { got: 2000 }).contains("2000"));
}
