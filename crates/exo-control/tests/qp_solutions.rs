//! Small QPs with known solutions, and the statuses of problems without one.
#![cfg(feature = "std")]

use exo_control::qp::{Qp, QpData, QpError, QpPattern, QpSettings, QpStatus};

const TOL: f64 = 1e-6;

fn assert_close(got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol, "x[{i}] = {g}, want {w} (|diff| = {:e})", (g - w).abs());
    }
}

/// min 1/2 |x - c|^2 s.t. A x = b: x = c - A'(AA')^-1 (Ac - b).
/// Here AA' = 2 I, Ac - b = [2, 0], so x = c - A'[1, 0] = [0, 1, 3, -1], y_eq = [1, 0].
#[test]
fn equality_constrained_least_squares() {
    let pattern = QpPattern::new(4, 2, 0).with_p_diagonal().with_a_eq([(0, 0), (0, 1), (1, 2), (1, 3)]);
    let c = [1.0, 2.0, 3.0, -1.0];
    let q: Vec<f64> = c.iter().map(|v| -v).collect();
    let data = QpData { p: &[1.0; 4], q: &q, a_eq: &[1.0; 4], b_eq: &[1.0, 2.0], a_in: &[], b_in: &[] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let sol = qp.solve().unwrap();
    assert_eq!(sol.status, QpStatus::Solved);
    assert_close(sol.x, &[0.0, 1.0, 3.0, -1.0], TOL);
    assert_close(sol.y_eq, &[1.0, 0.0], TOL);
    // 1/2 |x|^2 - c.x = 1/2 (0 + 1 + 9 + 1) - (0 + 2 + 9 + 1) = -6.5
    assert!((sol.objective + 6.5).abs() < TOL);
}

/// min 1/2 |x - c|^2 s.t. a.x <= beta with a.c > beta: the projection onto the half-space,
/// x = c - a (a.c - beta)/|a|^2, multiplier (a.c - beta)/|a|^2. a = [1, 2, 2], c = 1, beta = 2.
#[test]
fn one_active_inequality() {
    let pattern = QpPattern::new(3, 0, 2).with_p_diagonal().with_a_in([(0, 0), (0, 1), (0, 2), (1, 0)]);
    // Row 1 (x0 <= 10) stays inactive.
    let data =
        QpData { p: &[1.0; 3], q: &[-1.0; 3], a_eq: &[], b_eq: &[], a_in: &[1.0, 2.0, 2.0, 1.0], b_in: &[2.0, 10.0] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let sol = qp.solve().unwrap();
    assert_close(sol.x, &[2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0], TOL);
    assert_close(sol.y_in, &[1.0 / 3.0, 0.0], TOL);
}

/// A box: x_i = clamp(-q_i / P_ii, lo_i, hi_i), rows x_i <= hi_i and -x_i <= -lo_i.
#[test]
fn box_constraints_clamp_the_unconstrained_minimiser() {
    let n = 5;
    let p = [1.0, 2.0, 0.5, 4.0, 1.0];
    let q = [-3.0, 1.0, -0.1, 8.0, 0.0];
    let lo = [-1.0, -1.0, -1.0, -1.0, 0.5];
    let hi = [1.0, 1.0, 1.0, 1.0, 2.0];
    let pattern =
        QpPattern::new(n, 0, 2 * n).with_p_diagonal().with_a_in((0..n).flat_map(|i| [(2 * i, i), (2 * i + 1, i)]));
    let a_in: Vec<f64> = (0..n).flat_map(|_| [1.0, -1.0]).collect();
    let b_in: Vec<f64> = (0..n).flat_map(|i| [hi[i], -lo[i]]).collect();
    let data = QpData { p: &p, q: &q, a_eq: &[], b_eq: &[], a_in: &a_in, b_in: &b_in };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let want: Vec<f64> = (0..n).map(|i| (-q[i] / p[i]).clamp(lo[i], hi[i])).collect();
    assert_eq!(want, [1.0, -0.5, 0.2, -1.0, 0.5]);
    assert_close(qp.solve().unwrap().x, &want, TOL);
}

/// An off-diagonal P entry, patterns listed in an order unlike CSC's: P = [[2, 1], [1, 2]],
/// q = [-1, 0], x0 + x1 = 1. Substituting x1 = 1 - x0 leaves x0^2 - 2 x0 + 1: x = [1, 0].
#[test]
fn off_diagonal_p_in_any_order() {
    let pattern = QpPattern::new(2, 1, 0).with_p([(1, 1), (0, 1), (0, 0)]).with_a_eq([(0, 1), (0, 0)]);
    let data = QpData { p: &[2.0, 1.0, 2.0], q: &[-1.0, 0.0], a_eq: &[1.0, 1.0], b_eq: &[1.0], a_in: &[], b_in: &[] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let sol = qp.solve().unwrap();
    assert_close(sol.x, &[1.0, 0.0], TOL);
    // The objective: 1/2 x'Px + q'x = 1 - 1 = 0.
    assert!(sol.objective.abs() < TOL);
}

/// Stationarity P x + q + A_eq' y_eq + A_in' y_in = 0 holds at the returned multipliers.
#[test]
fn multipliers_satisfy_stationarity() {
    let pattern =
        QpPattern::new(3, 1, 2).with_p_diagonal().with_a_eq([(0, 0), (0, 1), (0, 2)]).with_a_in([(0, 0), (1, 1)]);
    let (p, q) = ([1.0, 2.0, 3.0], [-4.0, -4.0, 1.0]);
    let data = QpData { p: &p, q: &q, a_eq: &[1.0; 3], b_eq: &[1.0], a_in: &[1.0, 1.0], b_in: &[0.5, 0.25] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let sol = qp.solve().unwrap();
    let (x, ye, yi) = (sol.x, sol.y_eq, sol.y_in);
    let grad = [p[0] * x[0] + q[0] + ye[0] + yi[0], p[1] * x[1] + q[1] + ye[0] + yi[1], p[2] * x[2] + q[2] + ye[0]];
    assert_close(&grad, &[0.0; 3], 1e-5);
    assert!(yi.iter().all(|&y| y >= -TOL));
    // Both bounds are active: x0 = 0.5, x1 = 0.25, so x2 = 0.25.
    assert_close(x, &[0.5, 0.25, 0.25], TOL);
}

#[test]
fn contradictory_bounds_are_primal_infeasible() {
    // x0 <= -1 and x0 >= 1.
    let pattern = QpPattern::new(2, 0, 2).with_p_diagonal().with_a_in([(0, 0), (1, 0)]);
    let data = QpData { p: &[1.0, 1.0], q: &[0.0, 0.0], a_eq: &[], b_eq: &[], a_in: &[1.0, -1.0], b_in: &[-1.0, -1.0] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let err = qp.solve().unwrap_err();
    assert!(matches!(err, QpError::NotSolved { status: QpStatus::PrimalInfeasible, .. }), "{err:?}");
    assert_eq!(qp.info().status, QpStatus::PrimalInfeasible);
    assert!(qp.info().objective.is_nan());
}

#[test]
fn contradictory_equalities_are_primal_infeasible() {
    // x0 + x1 = 1 and x0 + x1 = 2.
    let pattern = QpPattern::new(2, 2, 0).with_p_diagonal().with_a_eq(QpPattern::dense_entries(2, 2));
    let data = QpData { p: &[1.0, 1.0], q: &[0.0, 0.0], a_eq: &[1.0; 4], b_eq: &[1.0, 2.0], a_in: &[], b_in: &[] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let err = qp.solve().unwrap_err();
    assert!(matches!(err, QpError::NotSolved { status: QpStatus::PrimalInfeasible, .. }), "{err:?}");
}

#[test]
fn an_unbounded_lp_is_dual_infeasible() {
    // min -x0 s.t. -x0 <= 0, with an empty P pattern.
    let pattern = QpPattern::new(1, 0, 1).with_a_in([(0, 0)]);
    let data = QpData { p: &[], q: &[-1.0], a_eq: &[], b_eq: &[], a_in: &[-1.0], b_in: &[0.0] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::default()).unwrap();
    let err = qp.solve().unwrap_err();
    assert!(matches!(err, QpError::NotSolved { status: QpStatus::DualInfeasible, .. }), "{err:?}");
}

#[test]
fn an_iteration_cap_reports_max_iterations() {
    // The box problem needs several iterations; one is not enough, nor close to the reduced
    // tolerances, so Clarabel keeps MaxIterations rather than AlmostSolved.
    let n = 5;
    let pattern =
        QpPattern::new(n, 0, 2 * n).with_p_diagonal().with_a_in((0..n).flat_map(|i| [(2 * i, i), (2 * i + 1, i)]));
    let a_in: Vec<f64> = (0..n).flat_map(|_| [1.0, -1.0]).collect();
    let b_in = vec![1.0; 2 * n];
    let q = [-30.0, 10.0, -3.0, 80.0, 5.0];
    let data = QpData { p: &[1.0; 5], q: &q, a_eq: &[], b_eq: &[], a_in: &a_in, b_in: &b_in };
    let settings = QpSettings { max_iter: 1, ..QpSettings::default() };
    let mut qp = Qp::new(&pattern, &data, &settings).unwrap();
    let err = qp.solve().unwrap_err();
    assert_eq!(err, QpError::NotSolved { status: QpStatus::MaxIterations, iterations: 1 });
}

#[test]
fn clarabel_defaults_solve_the_same_problem() {
    let pattern = QpPattern::new(3, 0, 2).with_p_diagonal().with_a_in([(0, 0), (0, 1), (0, 2), (1, 0)]);
    let data =
        QpData { p: &[1.0; 3], q: &[-1.0; 3], a_eq: &[], b_eq: &[], a_in: &[1.0, 2.0, 2.0, 1.0], b_in: &[2.0, 10.0] };
    let mut qp = Qp::new(&pattern, &data, &QpSettings::clarabel_defaults()).unwrap();
    assert_close(qp.solve().unwrap().x, &[2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0], 1e-8);
}
