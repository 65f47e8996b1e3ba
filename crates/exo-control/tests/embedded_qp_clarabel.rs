//! The embedded solver against Clarabel (`qp::Qp` at tight tolerances, the reference) on QPs
//! shaped like the controller's reduced QP (tests/common/controller_qp.rs: n 12 and 9, 50 and
//! 46 dense rows, P dense SPD, several rows active): random feasible ones, degenerate ones
//! (duplicated active rows, scaled copies, dependent combinations, zero rows with b >= 0; rows
//! through the minimiser with zero multipliers), infeasible ones (contradictory rows), the full
//! QP with its equality rows, and a warm-started sequence of slowly changing ticks. The same status class (solved / infeasible), x to
//! max|dx| / max(1, max|x|) <= 1e-6, the objective to 1e-9 relative, and the embedded solution's
//! own KKT conditions or infeasibility certificate.
//!
//! Cases come from proptest's runner with a fixed seed (`EXO_PROPTEST_CASES` cases a property,
//! default 96); each property prints its worst measured error (`--nocapture`).
#![cfg(feature = "std")]

mod common;

use common::controller_qp::{controller_full_qp, controller_qp_reach, tick_sequence, FullQp, ReducedQp, FAR, NEAR};
use exo_control::embedded_qp::{EmbeddedQp, EmbeddedQpData, EmbeddedQpError, EmbeddedSettings, EmbeddedStatus};
use exo_control::qp::{Qp, QpData, QpError, QpPattern, QpSettings, QpStatus};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::cell::Cell;

const X_TOL: f64 = 1e-6;
const OBJ_TOL: f64 = 1e-9;

/// Clarabel at tolerances tight enough to stand for the exact minimiser. Clarabel stops when
/// either gap tolerance is met, and these objectives are ~1e10 (the cost scale 1e3 on torques of
/// hundreds of N m): at a relative gap of 1e-11 x is good to only ~1e-6 (measured: up to 4e-7 on
/// these shapes, KKT residual 1e-3), so the gap is bounded in absolute terms (1e-6, i.e. ~1e-16
/// relative); x then agrees with the embedded solver's to ~1e-10.
fn reference_settings() -> QpSettings {
    QpSettings {
        max_iter: 200,
        tol_gap_abs: 1e-6,
        tol_gap_rel: 1e-15,
        tol_feas: 1e-11,
        tol_infeas_abs: 1e-9,
        tol_infeas_rel: 1e-9,
        iterative_refinement: true,
        equilibrate: true,
        ..QpSettings::default()
    }
}

/// The three classes both solvers report in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    Solved,
    Infeasible,
    Failed,
}

fn class(s: QpStatus) -> Class {
    if s.is_usable() {
        Class::Solved
    } else if s == QpStatus::PrimalInfeasible || s == QpStatus::AlmostPrimalInfeasible {
        Class::Infeasible
    } else {
        Class::Failed
    }
}

struct Outcome {
    class: Class,
    x: Vec<f64>,
    objective: f64,
}

fn clarabel(p_upper: &[f64], q: &[f64], n: usize, a_eq: &[f64], b_eq: &[f64], a_in: &[f64], b_in: &[f64]) -> Outcome {
    clarabel_with(&reference_settings(), p_upper, q, n, a_eq, b_eq, a_in, b_in)
}

#[allow(clippy::too_many_arguments)]
fn clarabel_with(
    settings: &QpSettings,
    p_upper: &[f64],
    q: &[f64],
    n: usize,
    a_eq: &[f64],
    b_eq: &[f64],
    a_in: &[f64],
    b_in: &[f64],
) -> Outcome {
    let (m_eq, m_in) = (b_eq.len(), b_in.len());
    let pattern = QpPattern::new(n, m_eq, m_in)
        .with_p_dense()
        .with_a_eq(QpPattern::dense_entries(m_eq, n))
        .with_a_in(QpPattern::dense_entries(m_in, n));
    let data = QpData { p: p_upper, q, a_eq, b_eq, a_in, b_in };
    let mut qp = Qp::new(&pattern, &data, settings).expect("clarabel set-up");
    match qp.solve() {
        Ok(sol) => Outcome { class: Class::Solved, x: sol.x.to_vec(), objective: sol.objective },
        Err(QpError::NotSolved { status, .. }) => Outcome { class: class(status), x: vec![], objective: f64::NAN },
        Err(e) => panic!("clarabel: {e}"),
    }
}

fn clarabel_reduced(qp: &ReducedQp) -> Outcome {
    clarabel(&qp.p_upper, &qp.q, qp.n, &[], &[], &qp.a, &qp.b)
}

fn data(qp: &ReducedQp) -> EmbeddedQpData<'_> {
    EmbeddedQpData { p: &qp.p_upper, q: &qp.q, a_eq: &[], b_eq: &[], a_in: &qp.a, b_in: &qp.b }
}

fn embedded(qp: &ReducedQp) -> EmbeddedQp {
    let mut e = EmbeddedQp::new(qp.n, 0, qp.m, &EmbeddedSettings::default()).expect("capacity");
    e.update(&data(qp)).expect("update");
    e
}

fn class_of(e: &EmbeddedQp) -> Class {
    match QpStatus::from(e.info().status) {
        s if s.is_usable() => Class::Solved,
        QpStatus::PrimalInfeasible => Class::Infeasible,
        _ => Class::Failed,
    }
}

fn rel_dx(x: &[f64], reference: &[f64]) -> f64 {
    let scale = reference.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    x.iter().zip(reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
}

/// The embedded solution's KKT conditions, relative to the size of their terms: stationarity,
/// primal feasibility, y >= 0 and complementarity. Returns the worst relative residual.
#[allow(clippy::needless_range_loop)] // rows and columns of a dense A together
fn kkt(qp: &ReducedQp, x: &[f64], y: &[f64]) -> f64 {
    let (n, p) = (qp.n, qp.p_full());
    let mut worst = 0.0f64;
    for c in 0..n {
        let mut g = qp.q[c];
        let mut size = qp.q[c].abs();
        for k in 0..n {
            g += p[c * n + k] * x[k];
            size = size.max((p[c * n + k] * x[k]).abs());
        }
        for i in 0..qp.m {
            g += qp.row(i)[c] * y[i];
            size = size.max((qp.row(i)[c] * y[i]).abs());
        }
        worst = worst.max(g.abs() / size.max(1.0));
    }
    for i in 0..qp.m {
        let ax: f64 = qp.row(i).iter().zip(x).map(|(a, v)| a * v).sum();
        let size = qp.row(i).iter().zip(x).fold(qp.b[i].abs().max(1.0), |m, (a, v)| m.max((a * v).abs()));
        worst = worst.max((ax - qp.b[i]).max(0.0) / size);
        worst = worst.max((-y[i]).max(0.0));
        worst = worst.max((y[i] * (ax - qp.b[i])).abs() / (size * y[i].abs().max(1.0)));
    }
    worst
}

/// The certificate's defects: y_in >= 0, |A'y| relative to the rows' size, b'y = -1.
fn check_certificate(qp: &ReducedQp, e: &EmbeddedQp, worst: &Cell<f64>) -> Result<(), TestCaseError> {
    let (y_eq, y) = e.certificate().ok_or_else(|| TestCaseError::fail("no certificate"))?;
    prop_assert!(y_eq.is_empty());
    prop_assert!(y.iter().all(|&v| v >= 0.0), "negative multiplier in {y:?}");
    let by: f64 = qp.b.iter().zip(y).map(|(b, v)| b * v).sum();
    prop_assert!((by + 1.0).abs() < 1e-9, "b'y = {by}");
    // |A'y| against the size of its terms (the largest column sum of |a_ic y_i|).
    let column = |c: usize| {
        (0..qp.m).fold((0.0f64, 0.0f64), |(s, z), i| (s + qp.row(i)[c] * y[i], z + (qp.row(i)[c] * y[i]).abs()))
    };
    let size = (0..qp.n).map(|c| column(c).1).fold(0.0, f64::max);
    let residual = (0..qp.n).map(|c| column(c).0.abs()).fold(0.0, f64::max);
    prop_assert!(residual <= 1e-9 * size, "|A'y| = {residual:e} against terms of {size:e}");
    worst.set(worst.get().max(residual / size));
    Ok(())
}

fn cases() -> u32 {
    std::env::var("EXO_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(96)
}

fn run<S: Strategy>(name: &str, id: u8, strategy: S, test: impl Fn(S::Value) -> Result<(), TestCaseError>)
where
    S::Value: std::fmt::Debug,
{
    let config = Config { cases: cases(), failure_persistence: None, ..Config::default() };
    let mut seed = [0u8; 32];
    seed[0] = id;
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed));
    if let Err(e) = runner.run(&strategy, test) {
        panic!("{name}: {e}");
    }
}

/// Compares a solved embedded QP with Clarabel's solution of `reference`; records the worst.
fn agree(
    qp: &ReducedQp,
    e: &mut EmbeddedQp,
    reference: &Outcome,
    worst_dx: &Cell<f64>,
    worst_obj: &Cell<f64>,
) -> Result<(), TestCaseError> {
    let sol = e.solve();
    prop_assert_eq!(reference.class, Class::Solved, "clarabel did not solve the reference");
    let sol = sol.map_err(|err| TestCaseError::fail(format!("embedded: {err}")))?;
    let dx = rel_dx(sol.x, &reference.x);
    let dobj = (sol.objective - reference.objective).abs() / reference.objective.abs().max(1.0);
    worst_dx.set(worst_dx.get().max(dx));
    worst_obj.set(worst_obj.get().max(dobj));
    prop_assert!(dx <= X_TOL, "max|dx|/max(1,|x|) = {dx:e}");
    prop_assert!(dobj <= OBJ_TOL, "objective {} against {} ({dobj:e})", sol.objective, reference.objective);
    let (x, y) = (sol.x.to_vec(), sol.y_in.to_vec());
    let r = kkt(qp, &x, &y);
    prop_assert!(r <= 1e-9, "KKT residual {r:e}");
    Ok(())
}

#[test]
fn random_controller_qps_agree_with_clarabel() {
    let (dx, obj, inactive, total) = (Cell::new(0.0f64), Cell::new(0.0f64), Cell::new(0usize), Cell::new(0usize));
    let strategy = (any::<u64>(), prop::sample::select(vec![3usize, 6]), prop::sample::select(vec![NEAR, FAR]));
    run("random", 1, strategy, |(seed, ny, reach)| {
        let qp = controller_qp_reach(seed, ny, reach);
        prop_assert_eq!((qp.n, qp.m), if ny == 3 { (12, 50) } else { (9, 46) });
        let mut e = embedded(&qp);
        agree(&qp, &mut e, &clarabel_reduced(&qp), &dx, &obj)?;
        inactive.set(inactive.get() + usize::from(e.warm_start().is_empty()));
        total.set(total.get() + 1);
        Ok(())
    });
    let (dx, obj, inactive, total) = (dx.get(), obj.get(), inactive.get(), total.get());
    eprintln!(
        "random: worst max|dx|/max(1,|x|) {dx:.2e}, objective {obj:.2e}; {inactive} of {total} without an active row"
    );
    assert!(10 * inactive < total, "{inactive} of {total} cases without an active row");
}

/// The rows of `qp` active at Clarabel's solution `x` (relative slack below 1e-7).
fn active_rows(qp: &ReducedQp, x: &[f64]) -> Vec<usize> {
    (0..qp.m)
        .filter(|&i| {
            let ax: f64 = qp.row(i).iter().zip(x).map(|(a, v)| a * v).sum();
            (qp.b[i] - ax).abs() <= 1e-7 * qp.b[i].abs().max(1.0)
        })
        .collect()
}

#[test]
fn degenerate_controller_qps_agree_with_clarabel() {
    let (dx, obj) = (Cell::new(0.0f64), Cell::new(0.0f64));
    let strategy = (
        any::<u64>(),
        prop::sample::select(vec![3usize, 6]),
        prop::sample::select(vec![NEAR, FAR]),
        any::<prop::sample::Index>(),
        1.5f64..4.0,
    );
    run("degenerate", 2, strategy, |(seed, ny, reach, pick, factor)| {
        let base = controller_qp_reach(seed, ny, reach);
        let reference = clarabel_reduced(&base);
        prop_assert_eq!(reference.class, Class::Solved);
        let active = active_rows(&base, &reference.x);
        // (With one active row, j = i: its copies and multiples. A NEAR reference the rows
        // allow leaves none: no degenerate vertex to build, the case is drawn again.)
        prop_assume!(!active.is_empty());
        let mut qp = base.clone();
        let i = active[pick.index(active.len())];
        let j = active[(pick.index(active.len()) + 1) % active.len()];
        // Duplicated active rows (twice one of them), a scaled copy, a dependent combination.
        for r in [i, i, j] {
            let (a, b) = (qp.row(r).to_vec(), qp.b[r]);
            qp.push_row(&a, b);
        }
        let (a, b) = (qp.row(j).iter().map(|v| factor * v).collect::<Vec<_>>(), factor * qp.b[j]);
        qp.push_row(&a, b);
        let a: Vec<f64> = qp.row(i).iter().zip(qp.row(j)).map(|(u, v)| u + factor * v).collect();
        let b = qp.b[i] + factor * qp.b[j];
        qp.push_row(&a, b);
        // A redundant inactive row, zero rows with b = 0 and b = 1.
        let (a, b) = (qp.row(0).to_vec(), qp.b[0] + 10.0);
        qp.push_row(&a, b);
        qp.push_row(&vec![0.0; qp.n], 0.0);
        qp.push_row(&vec![0.0; qp.n], 1.0);
        let mut e = embedded(&qp);
        // The degenerate QP has the base QP's minimiser, the reference. Clarabel solves it too,
        // at its own tolerances (1e-8): at the reference's it ends in InsufficientProgress on
        // a few per cent of these (duplicated active rows split their multipliers).
        let own = clarabel_with(&QpSettings::clarabel_defaults(), &qp.p_upper, &qp.q, qp.n, &[], &[], &qp.a, &qp.b);
        prop_assert_eq!(own.class, Class::Solved);
        agree(&qp, &mut e, &reference, &dx, &obj)
    });
    eprintln!("degenerate: worst max|dx|/max(1,|x|) {:.2e}, objective {:.2e}", dx.get(), obj.get());
}

#[test]
fn weakly_active_rows_at_the_minimiser_agree_with_clarabel() {
    // Dual degeneracy: rows through the minimiser in random directions are active there with a
    // zero multiplier (the minimiser is already optimal without them), so the active set is not
    // unique. Three such rows, on the base QP's active rows or none (NEAR: the unconstrained
    // minimiser).
    let (dx, obj) = (Cell::new(0.0f64), Cell::new(0.0f64));
    let strategy = (
        any::<u64>(),
        prop::sample::select(vec![3usize, 6]),
        prop::sample::select(vec![NEAR, FAR]),
        prop::collection::vec(-1.0f64..1.0, 3 * 12),
    );
    run("weakly active", 5, strategy, |(seed, ny, reach, directions)| {
        let mut qp = controller_qp_reach(seed, ny, reach);
        let reference = clarabel_reduced(&qp);
        prop_assert_eq!(reference.class, Class::Solved);
        let n = qp.n;
        for d in directions.chunks(12).map(|d| &d[..n]) {
            let b: f64 = d.iter().zip(&reference.x).map(|(a, x)| a * x).sum();
            qp.push_row(d, b);
        }
        let mut e = embedded(&qp);
        agree(&qp, &mut e, &reference, &dx, &obj)
    });
    eprintln!("weakly active: worst max|dx|/max(1,|x|) {:.2e}, objective {:.2e}", dx.get(), obj.get());
}

#[test]
fn infeasible_controller_qps_are_infeasible_for_both() {
    let strategy = (
        any::<u64>(),
        prop::sample::select(vec![3usize, 6]),
        prop::sample::select(vec![NEAR, FAR]),
        any::<prop::sample::Index>(),
        0usize..3,
        1e-3f64..1.0,
    );
    let worst = Cell::new(0.0f64);
    run("infeasible", 3, strategy, |(seed, ny, reach, pick, kind, gap)| {
        let mut qp = controller_qp_reach(seed, ny, reach);
        let m = qp.m;
        let i = pick.index(m);
        match kind {
            // The opposite of one row, beyond it: a z <= b and a z >= b + gap (1 + |b|).
            0 => {
                let a: Vec<f64> = qp.row(i).iter().map(|v| -v).collect();
                let b = -qp.b[i] - gap * (1.0 + qp.b[i].abs());
                qp.push_row(&a, b);
            }
            // Against the sum of three rows.
            1 => {
                let rows = [i, (i + 7) % m, (i + 19) % m];
                let a: Vec<f64> = (0..qp.n).map(|c| -rows.iter().map(|&r| qp.row(r)[c]).sum::<f64>()).collect();
                let sum: f64 = rows.iter().map(|&r| qp.b[r]).sum();
                qp.push_row(&a, -sum - gap * (1.0 + sum.abs()));
            }
            // A zero row with b < 0.
            _ => qp.push_row(&vec![0.0; qp.n], -gap),
        }
        prop_assert_eq!(clarabel_reduced(&qp).class, Class::Infeasible, "clarabel");
        let mut e = embedded(&qp);
        let r = e.solve().map(|s| s.x[0]);
        prop_assert!(
            matches!(r, Err(EmbeddedQpError::NotSolved { status: EmbeddedStatus::PrimalInfeasible, .. })),
            "embedded: {r:?}"
        );
        prop_assert_eq!(class_of(&e), Class::Infeasible);
        check_certificate(&qp, &e, &worst)
    });
    eprintln!("infeasible: worst certificate |A'y| / |terms| {:.2e}", worst.get());
}

#[test]
fn the_full_qp_with_its_equality_rows_agrees_with_clarabel_and_with_the_reduced_one() {
    let (dx, obj) = (Cell::new(0.0f64), Cell::new(0.0f64));
    run("full", 4, (any::<u64>(), prop::sample::select(vec![3usize, 6])), |(seed, ny)| {
        let (full, reduced): (FullQp, ReducedQp) = controller_full_qp(seed, ny);
        let n = FullQp::N;
        let p = full.p_upper();
        let reference = clarabel(&p, &full.q, n, &full.a_eq, &full.b_eq, &full.a_in, &full.b_in);
        prop_assert_eq!(reference.class, Class::Solved);
        let mut e = EmbeddedQp::new(n, ny, full.b_in.len(), &EmbeddedSettings::default()).expect("capacity");
        let d = EmbeddedQpData {
            p: &p,
            q: &full.q,
            a_eq: &full.a_eq,
            b_eq: &full.b_eq,
            a_in: &full.a_in,
            b_in: &full.b_in,
        };
        e.update(&d).expect("update");
        let sol = e.solve().map_err(|err| TestCaseError::fail(format!("embedded: {err}")))?;
        let d = rel_dx(sol.x, &reference.x);
        dx.set(dx.get().max(d));
        prop_assert!(d <= X_TOL, "full: {d:e}");
        // The reduced QP's objective differs by a constant; its active set is the full one's.
        let full_active = e.warm_start().to_vec();
        let mut r = embedded(&reduced);
        r.solve().map_err(|err| TestCaseError::fail(format!("reduced: {err}")))?;
        let mut reduced_active = r.warm_start().to_vec();
        reduced_active.sort_unstable();
        let mut full_sorted = full_active;
        full_sorted.sort_unstable();
        prop_assert_eq!(full_sorted, reduced_active);
        let o = (e.info().objective - reference.objective).abs() / reference.objective.abs().max(1.0);
        obj.set(obj.get().max(o));
        prop_assert!(o <= OBJ_TOL, "objective {o:e}");
        Ok(())
    });
    eprintln!("full QP with equality rows: worst max|dx|/max(1,|x|) {:.2e}, objective {:.2e}", dx.get(), obj.get());
}

#[test]
fn a_warm_started_tick_sequence_agrees_with_cold_solves_and_clarabel() {
    let (mut warm_iters, mut cold_iters, mut worst_dx, mut worst_wc) = (0u32, 0u32, 0.0f64, 0.0f64);
    let mut ticks_run = 0u32;
    for (seed, ny, reach) in [(11u64, 3usize, FAR), (12, 6, FAR), (13, 3, NEAR), (14, 6, NEAR)] {
        let ticks = tick_sequence(seed, ny, 300, reach);
        let mut warm = EmbeddedQp::new(ticks[0].n, 0, ticks[0].m, &EmbeddedSettings::default()).unwrap();
        for (t, qp) in ticks.iter().enumerate() {
            warm.update(&data(qp)).unwrap();
            let xw = warm.solve().unwrap().x.to_vec();
            warm_iters += warm.info().iterations;
            let mut cold = embedded(qp);
            let xc = cold.solve().unwrap().x.to_vec();
            cold_iters += cold.info().iterations;
            worst_wc = worst_wc.max(rel_dx(&xw, &xc));
            if t % 10 == 0 {
                let reference = clarabel_reduced(qp);
                let d = rel_dx(&xw, &reference.x);
                worst_dx = worst_dx.max(d);
                assert!(d <= X_TOL, "ny {ny} tick {t}: {d:e}");
            }
            ticks_run += 1;
        }
    }
    let (w, c) = (f64::from(warm_iters) / f64::from(ticks_run), f64::from(cold_iters) / f64::from(ticks_run));
    eprintln!(
        "ticks: mean iterations warm {w:.2}, cold {c:.2}; warm vs cold {worst_wc:.1e}, vs clarabel {worst_dx:.2e}"
    );
    assert!(worst_wc <= 1e-9, "warm and cold differ by {worst_wc:e}");
    assert!(w < c, "warm start saves nothing: {w} against {c} iterations");
}
