//! The embedded QP solver's real-time contract and its small cases: no allocation (set-up,
//! update, cold, warm and infeasible solves, error paths), known solutions, typed errors,
//! bounded iterations, the status mapping and the capacity against the controller's QPs.
//!
//! Counted by the shared counting allocator of tests/common (per thread).
#![cfg(feature = "std")]

mod common;

use common::allocations;
use common::controller_qp::{controller_qp, tick_sequence, ReducedQp, FAR};
use exo_control::controller::contact_rows::MAX_WRENCH_ROWS;
use exo_control::controller::NQP;
use exo_control::embedded_qp::{
    EmbeddedQp, EmbeddedQpData, EmbeddedQpError, EmbeddedSettings, EmbeddedStatus, MAX_ROWS, MAX_VARS,
};
use exo_control::qp::QpStatus;

fn data(qp: &ReducedQp) -> EmbeddedQpData<'_> {
    EmbeddedQpData { p: &qp.p_upper, q: &qp.q, a_eq: &[], b_eq: &[], a_in: &qp.a, b_in: &qp.b }
}

// ---------------------------------------------------------------- allocation

#[test]
fn set_up_updates_and_solves_allocate_nothing() {
    let ticks = tick_sequence(5, 3, 40, FAR);
    let (n, m) = (ticks[0].n, ticks[0].m);
    let settings = EmbeddedSettings::default();
    assert_eq!(allocations(|| EmbeddedQp::new(n, 0, m, &settings).map(|qp| qp.n())), 0);
    let mut qp = EmbeddedQp::new(n, 0, m, &settings).unwrap();
    let mut warm_iterations = 0;
    for t in &ticks {
        assert_eq!(allocations(|| qp.update(&data(t)).unwrap()), 0);
        // Warm: from the last tick's active set.
        assert_eq!(allocations(|| qp.solve().map(|s| s.x[0]).unwrap()), 0);
        warm_iterations += qp.info().iterations;
        // Cold: from an empty working set.
        qp.set_warm_start(&[]);
        assert_eq!(allocations(|| qp.solve().map(|s| s.x[0]).unwrap()), 0);
        assert!(qp.info().iterations > 1, "a cold solve of a QP with active rows takes more than one step");
    }
    assert!(warm_iterations < 2 * ticks.len() as u32, "warm solves took {warm_iterations} iterations");
}

#[test]
fn infeasible_solves_and_errors_allocate_nothing() {
    let mut bad = controller_qp(9, 6);
    let a: Vec<f64> = bad.row(0).iter().map(|v| -v).collect();
    let b = -bad.b[0] - 1.0;
    bad.push_row(&a, b);
    let mut qp = EmbeddedQp::new(bad.n, 0, bad.m, &EmbeddedSettings::default()).unwrap();
    qp.update(&data(&bad)).unwrap();
    let n = allocations(|| {
        let r = qp.solve().map(|s| s.x[0]);
        assert!(matches!(r, Err(EmbeddedQpError::NotSolved { status: EmbeddedStatus::PrimalInfeasible, .. })), "{r:?}");
    });
    assert_eq!(n, 0);
    assert_eq!(allocations(|| qp.certificate().map(|(_, y)| y[0])), 0);
    let mut nan = bad.clone();
    nan.a[3] = f64::NAN;
    assert_eq!(allocations(|| assert!(qp.update(&data(&nan)).is_err())), 0);
    assert_eq!(allocations(|| assert!(qp.update(&EmbeddedQpData { q: &[1.0], ..data(&bad) }).is_err())), 0);
}

// ---------------------------------------------------------------- known solutions

const TOL: f64 = 1e-12;

fn solve(n: usize, p: &[f64], q: &[f64], a_eq: &[f64], b_eq: &[f64], a_in: &[f64], b_in: &[f64]) -> EmbeddedQp {
    let mut qp = EmbeddedQp::new(n, b_eq.len(), b_in.len(), &EmbeddedSettings::default()).unwrap();
    qp.update(&EmbeddedQpData { p, q, a_eq, b_eq, a_in, b_in }).unwrap();
    qp
}

/// min 1/2 |x - c|^2 s.t. a.x <= beta with a.c > beta: the projection onto the half-space,
/// x = c - a (a.c - beta)/|a|^2, multiplier (a.c - beta)/|a|^2. a = [1, 2, 2], c = 1, beta = 2.
#[test]
fn one_active_inequality_is_the_projection() {
    let p = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0];
    let mut qp = solve(3, &p, &[-1.0; 3], &[], &[], &[1.0, 2.0, 2.0, 1.0, 0.0, 0.0], &[2.0, 10.0]);
    let sol = qp.solve().unwrap();
    let want = [2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0];
    assert!(sol.x.iter().zip(want).all(|(x, w)| (x - w).abs() < TOL), "{:?}", sol.x);
    assert!((sol.y_in[0] - 1.0 / 3.0).abs() < TOL && sol.y_in[1] == 0.0, "{:?}", sol.y_in);
    assert_eq!(qp.warm_start(), &[0]);
}

/// A box clamps the unconstrained minimiser: x_i = clamp(-q_i / P_ii, lo_i, hi_i).
#[test]
fn a_box_clamps_the_unconstrained_minimiser() {
    let n = 5;
    let pd = [1.0, 2.0, 0.5, 4.0, 1.0];
    let q = [-3.0, 1.0, -0.1, 8.0, 0.0];
    let (lo, hi) = ([-1.0, -1.0, -1.0, -1.0, 0.5], [1.0, 1.0, 1.0, 1.0, 2.0]);
    let p: Vec<f64> = (0..n).flat_map(|r| (r..n).map(move |c| if r == c { pd[r] } else { 0.0 })).collect();
    let mut a = vec![0.0; 2 * n * n];
    let mut b = vec![0.0; 2 * n];
    for i in 0..n {
        (a[2 * i * n + i], b[2 * i]) = (1.0, hi[i]);
        (a[(2 * i + 1) * n + i], b[2 * i + 1]) = (-1.0, -lo[i]);
    }
    let mut qp = solve(n, &p, &q, &[], &[], &a, &b);
    let x = qp.solve().unwrap().x.to_vec();
    for i in 0..n {
        assert!((x[i] - (-q[i] / pd[i]).clamp(lo[i], hi[i])).abs() < TOL, "x[{i}] = {}", x[i]);
    }
}

/// min 1/2 |x - c|^2 s.t. A x = b: x = c - A'(AA')^-1 (Ac - b) = [0, 1, 3, -1], y = [1, 0].
#[test]
fn equality_rows_give_the_least_squares_correction() {
    let p = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0];
    let a_eq = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0];
    let mut qp = solve(4, &p, &[-1.0, -2.0, -3.0, 1.0], &a_eq, &[1.0, 2.0], &[], &[]);
    let sol = qp.solve().unwrap();
    assert!(sol.x.iter().zip([0.0, 1.0, 3.0, -1.0]).all(|(x, w)| (x - w).abs() < TOL), "{:?}", sol.x);
    assert!(sol.y_eq.iter().zip([1.0, 0.0]).all(|(y, w)| (y - w).abs() < TOL), "{:?}", sol.y_eq);
    assert!((sol.objective + 6.5).abs() < TOL);
}

/// Equality rows that repeat one another are redundant; ones that contradict are infeasible,
/// with a certificate over the equality rows (b_eq'y = -1, A_eq'y = 0).
#[test]
fn dependent_equality_rows_are_redundant_or_contradictory() {
    let p = [1.0, 0.0, 1.0];
    let a_eq = [1.0, 1.0, 2.0, 2.0];
    let mut ok = solve(2, &p, &[0.0, 0.0], &a_eq, &[1.0, 2.0], &[], &[]);
    let x = ok.solve().unwrap().x.to_vec();
    assert!((x[0] - 0.5).abs() < TOL && (x[1] - 0.5).abs() < TOL, "{x:?}");
    let mut bad = solve(2, &p, &[0.0, 0.0], &a_eq, &[1.0, 3.0], &[], &[]);
    assert!(bad.solve().is_err());
    assert_eq!(bad.info().status, EmbeddedStatus::PrimalInfeasible);
    let (y, _) = bad.certificate().unwrap();
    assert!((y[0] * 1.0 + y[1] * 3.0 + 1.0).abs() < TOL, "{y:?}");
    assert!((y[0] + 2.0 * y[1]).abs() < TOL, "{y:?}");
}

// ---------------------------------------------------------------- errors and bounds

#[test]
fn bad_dimensions_data_and_settings_are_typed_errors() {
    let s = EmbeddedSettings::default();
    assert!(matches!(EmbeddedQp::new(0, 0, 1, &s), Err(EmbeddedQpError::Capacity { what: "n", .. })));
    assert!(matches!(EmbeddedQp::new(MAX_VARS + 1, 0, 1, &s), Err(EmbeddedQpError::Capacity { what: "n", .. })));
    assert!(matches!(EmbeddedQp::new(3, 2, MAX_ROWS - 1, &s), Err(EmbeddedQpError::Capacity { what: "rows", .. })));
    for bad in [
        EmbeddedSettings { max_iter: 0, ..s },
        EmbeddedSettings { tol_primal: 0.0, ..s },
        EmbeddedSettings { tol_dual: f64::NAN, ..s },
        EmbeddedSettings { tol_pivot: 1.0, ..s },
        EmbeddedSettings { tol_check: -1.0, ..s },
    ] {
        assert!(matches!(EmbeddedQp::new(2, 0, 1, &bad), Err(EmbeddedQpError::BadSetting { .. })), "{bad:?}");
    }
    let mut qp = EmbeddedQp::new(2, 0, 1, &s).unwrap();
    assert!(matches!(qp.solve(), Err(EmbeddedQpError::NotSolved { status: EmbeddedStatus::Unsolved, .. })));
    let good =
        EmbeddedQpData { p: &[1.0, 0.0, 1.0], q: &[0.0, 0.0], a_eq: &[], b_eq: &[], a_in: &[1.0, 1.0], b_in: &[1.0] };
    assert_eq!(
        qp.update(&EmbeddedQpData { b_in: &[1.0, 2.0], ..good }),
        Err(EmbeddedQpError::SizeMismatch { arg: "b_in", expected: 1, got: 2 })
    );
    assert_eq!(
        qp.update(&EmbeddedQpData { q: &[0.0, f64::INFINITY], ..good }),
        Err(EmbeddedQpError::NonFinite { arg: "q", index: 1 })
    );
    // Indefinite, and singular: the factorisation stops at column 1.
    for p in [[1.0, 2.0, 1.0], [1.0, 1.0, 1.0]] {
        assert_eq!(
            qp.update(&EmbeddedQpData { p: &p, ..good }),
            Err(EmbeddedQpError::NotPositiveDefinite { column: 1 })
        );
    }
    // The failed updates kept nothing: still no data.
    assert!(qp.solve().is_err());
    qp.update(&good).unwrap();
    assert!(qp.solve().is_ok());
}

#[test]
fn a_solve_stops_at_max_iter() {
    let qp_data = controller_qp(3, 3);
    let mut qp = EmbeddedQp::new(qp_data.n, 0, qp_data.m, &EmbeddedSettings::default()).unwrap();
    qp.update(&data(&qp_data)).unwrap();
    let needed = qp.solve().map(|s| s.iterations).unwrap();
    assert!(needed > 2, "{needed}");
    let mut capped =
        EmbeddedQp::new(qp_data.n, 0, qp_data.m, &EmbeddedSettings { max_iter: needed - 1, ..Default::default() })
            .unwrap();
    capped.update(&data(&qp_data)).unwrap();
    let r = capped.solve().map(|s| s.x[0]);
    assert_eq!(r, Err(EmbeddedQpError::NotSolved { status: EmbeddedStatus::MaxIterations, iterations: needed - 1 }));
    // A failed solve leaves no warm start.
    assert!(capped.warm_start().is_empty());
}

#[test]
fn statuses_map_onto_the_clarabel_layers() {
    assert_eq!(QpStatus::from(EmbeddedStatus::Solved), QpStatus::Solved);
    assert!(QpStatus::from(EmbeddedStatus::Solved).is_usable());
    assert_eq!(QpStatus::from(EmbeddedStatus::PrimalInfeasible), QpStatus::PrimalInfeasible);
    assert!(QpStatus::from(EmbeddedStatus::PrimalInfeasible).is_infeasible());
    assert_eq!(QpStatus::from(EmbeddedStatus::MaxIterations), QpStatus::MaxIterations);
    assert_eq!(QpStatus::from(EmbeddedStatus::NumericalError), QpStatus::NumericalError);
    assert_eq!(QpStatus::from(EmbeddedStatus::Unsolved), QpStatus::Unsolved);
}

#[test]
fn the_capacity_holds_the_controllers_largest_qp() {
    // domain.rs: the wrench rows, SP's joint bounds (2 a torque), the torque bounds, 6 user-force rows.
    let nu = NQP - 3;
    assert_eq!(MAX_VARS, NQP);
    assert!(MAX_WRENCH_ROWS + 2 * nu + 2 * nu + 6 <= MAX_ROWS);
}

#[test]
fn the_solver_state_is_the_stated_size() {
    // embedded_qp's docs: 32.1 KiB (32848 bytes on x86_64) at the capacities (15 variables, 96 rows).
    let bytes = std::mem::size_of::<EmbeddedQp>();
    eprintln!("EmbeddedQp: {bytes} bytes");
    assert!((30 * 1024..36 * 1024).contains(&bytes), "{bytes} bytes");
}

/// A sparse QP after a dense one in the same storage (the controller's soft-equality QP after
/// its law's): the positions off the sparse pattern are zero, not the dense QP's values, so the
/// solve is that of a fresh solver.
#[test]
fn reset_clears_the_rows_a_sparse_update_leaves() {
    use exo_control::embedded_qp::{EmbeddedQp, EmbeddedQpData, EmbeddedSettings};
    let s = EmbeddedSettings::default();
    let p = [1.0, 0.0, 1.0];
    let q = [-2.0, -2.0];
    let dense = EmbeddedQpData { p: &p, q: &q, a_eq: &[], b_eq: &[], a_in: &[1.0, 5.0, 7.0, 1.0], b_in: &[0.5, 0.5] };
    let mut qp = EmbeddedQp::new(2, 0, 2, &s).unwrap();
    qp.update(&dense).unwrap();
    qp.solve().unwrap();
    // x_0 <= 0.5, x_1 <= 0.5 on the diagonal positions only.
    let sparse = EmbeddedQpData { p: &p, q: &q, a_eq: &[], b_eq: &[], a_in: &[1.0, 1.0], b_in: &[0.5, 0.5] };
    qp.reset(2, 0, 2).unwrap();
    qp.update_sparse(&sparse, &[], &[0, 3]).unwrap();
    let x = qp.solve().unwrap().x.to_vec();
    let mut fresh = EmbeddedQp::new(2, 0, 2, &s).unwrap();
    fresh.update_sparse(&sparse, &[], &[0, 3]).unwrap();
    assert_eq!(x, fresh.solve().unwrap().x.to_vec());
    assert!((x[0] - 0.5).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12, "{x:?}");
}
