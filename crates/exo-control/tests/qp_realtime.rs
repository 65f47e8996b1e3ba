//! The real-time path on a controller-sized QP: a solver updated in place solves like a
//! freshly built one, and neither the updates nor exo's side of a solve allocate.
//!
//! The QP has the controller's shape: 15 variables, 3 dense equality rows, 24 torque bounds
//! (one nonzero each) and 26 rows over 6 variables each, values from a hash of (entry, tick)
//! around a known interior point, so every tick is feasible and several bounds are active.
//!
//! Counted by the shared counting allocator of tests/common (per thread).
#![cfg(feature = "std")]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SupportedConeT};
use exo_control::qp::{Qp, QpData, QpError, QpPattern, QpSettings, QpStatus};
use std::hint::black_box;

mod common;
use common::allocations;

// ---------------------------------------------------------------- the fixture

const N: usize = 15;
const M_EQ: usize = 3;
const BOUNDS: usize = 24;
const ROWS: usize = 26;
const ROW_VARS: usize = 6;
const M_IN: usize = BOUNDS + ROWS;
const U_MAX: f64 = 1.0;

/// A deterministic value in [-1, 1) for each key (splitmix64's finaliser).
fn h(key: u64) -> f64 {
    let mut z = key.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_4768_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Entry `k` of block `block`, drifting 5 % from tick to tick.
fn value(block: u64, k: usize, tick: u64) -> f64 {
    let key = block * 1_000 + k as u64;
    h(key) + 0.05 * h(key + 1_000_000 * (tick + 1))
}

/// A_in's pattern. Rows 2i, 2i+1: x_i <= U_MAX and -x_i <= U_MAX for the 12 torques; then
/// rows over 6 variables each (a step of 7 is coprime to 15, so the 6 columns are distinct).
fn in_entries() -> Vec<(usize, usize)> {
    let bounds = (0..BOUNDS).map(|r| (r, r / 2));
    let rows = (0..ROWS).flat_map(|r| (0..ROW_VARS).map(move |j| (BOUNDS + r, (r + 7 * j) % N)));
    bounds.chain(rows).collect()
}

fn pattern() -> QpPattern {
    QpPattern::new(N, M_EQ, M_IN).with_p_diagonal().with_a_eq(QpPattern::dense_entries(M_EQ, N)).with_a_in(in_entries())
}

/// The values of one tick, each vector in `pattern()`'s order.
#[derive(Clone)]
struct Tick {
    p: Vec<f64>,
    q: Vec<f64>,
    a_eq: Vec<f64>,
    b_eq: Vec<f64>,
    a_in: Vec<f64>,
    b_in: Vec<f64>,
}

impl Tick {
    fn new(tick: u64) -> Tick {
        let x0: Vec<f64> = (0..N).map(|i| 0.3 * h(7_000 + i as u64)).collect();
        let p: Vec<f64> = (0..N).map(|i| 1.0 + 0.5 * value(1, i, tick)).collect();
        // Pull x towards a target outside the torque box, so bounds and rows become active.
        let q: Vec<f64> = (0..N).map(|i| -p[i] * 3.0 * value(2, i, tick)).collect();
        let a_eq: Vec<f64> = (0..M_EQ * N).map(|k| value(3, k, tick)).collect();
        let b_eq: Vec<f64> = (0..M_EQ).map(|r| (0..N).map(|c| a_eq[r * N + c] * x0[c]).sum()).collect();
        let mut a_in: Vec<f64> = (0..BOUNDS).map(|r| if r % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let mut b_in = vec![U_MAX; BOUNDS];
        for r in 0..ROWS {
            let row: Vec<f64> = (0..ROW_VARS).map(|j| value(4, r * ROW_VARS + j, tick)).collect();
            let at_x0: f64 = (0..ROW_VARS).map(|j| row[j] * x0[(r + 7 * j) % N]).sum();
            b_in.push(at_x0 + 0.2 + 0.3 * value(5, r, tick).abs());
            a_in.extend(row);
        }
        Tick { p, q, a_eq, b_eq, a_in, b_in }
    }

    fn data(&self) -> QpData<'_> {
        QpData { p: &self.p, q: &self.q, a_eq: &self.a_eq, b_eq: &self.b_eq, a_in: &self.a_in, b_in: &self.b_in }
    }
}

/// Tolerances tight enough to stand for the exact minimiser.
fn tight() -> QpSettings {
    QpSettings {
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        iterative_refinement: true,
        ..QpSettings::default()
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn solve_fresh(tick: &Tick, settings: &QpSettings) -> Vec<f64> {
    let mut qp = Qp::new(&pattern(), &tick.data(), settings).unwrap();
    let sol = qp.solve().unwrap();
    assert_eq!(sol.status, QpStatus::Solved);
    sol.x.to_vec()
}

// ---------------------------------------------------------------- warm = fresh

#[test]
fn the_fixture_is_a_solved_qp_with_active_bounds() {
    let tick = Tick::new(0);
    let mut qp = Qp::new(&pattern(), &tick.data(), &QpSettings::default()).unwrap();
    let sol = qp.solve().unwrap();
    assert_eq!(sol.status, QpStatus::Solved);
    let active = sol.y_in.iter().filter(|&&y| y > 1e-6).count();
    assert!(active >= 3, "only {active} active rows");
    let at_bound = sol.x[..12].iter().filter(|x| (x.abs() - U_MAX).abs() < 1e-6).count();
    assert!(at_bound >= 1, "no torque at its bound");
}

#[test]
fn without_equilibration_a_warm_update_solves_exactly_like_a_fresh_solver() {
    // The same data, the same (identity) scaling: the same arithmetic, bit for bit.
    let settings = QpSettings { equilibrate: false, ..QpSettings::default() };
    let mut warm = Qp::new(&pattern(), &Tick::new(0).data(), &settings).unwrap();
    warm.solve().unwrap();
    for t in 1..20 {
        let tick = Tick::new(t);
        warm.update(&tick.data()).unwrap();
        let x = warm.solve().unwrap().x.to_vec();
        assert_eq!(x, solve_fresh(&tick, &settings), "tick {t}");
    }
}

#[test]
fn with_equilibration_a_warm_update_matches_a_fresh_solver_to_1e_8() {
    // The warm solver keeps the Ruiz scaling of the data it was built on; the fresh one
    // computes its own. Both converge to the unique minimiser, so at tight tolerances they
    // agree to 1e-8 (measured: at most 2.6e-9 over these ticks).
    let tight = tight();
    let mut warm = Qp::new(&pattern(), &Tick::new(0).data(), &tight).unwrap();
    for t in 1..20 {
        let tick = Tick::new(t);
        warm.update(&tick.data()).unwrap();
        let sol = warm.solve().unwrap();
        assert_eq!(sol.status, QpStatus::Solved);
        let d = max_diff(sol.x, &solve_fresh(&tick, &tight));
        assert!(d < 1e-8, "tick {t}: warm and fresh differ by {d:e}");
    }
}

#[test]
fn at_control_tolerances_warm_and_fresh_are_both_near_the_exact_minimiser() {
    // At the default tolerances the two differ by up to the solver's accuracy, not 1e-8:
    // which of them is closer to the exact x varies by tick. Both stay within 1e-3 (variables
    // of order 1; measured worst over 50 ticks: 1.3e-4 at gap tolerance 1e-7, 5.7e-4 at 1e-6).
    let mut warm = Qp::new(&pattern(), &Tick::new(0).data(), &QpSettings::default()).unwrap();
    for t in 1..20 {
        let tick = Tick::new(t);
        warm.update(&tick.data()).unwrap();
        let x = warm.solve().unwrap().x.to_vec();
        let exact = solve_fresh(&tick, &tight());
        let (dw, df) = (max_diff(&x, &exact), max_diff(&solve_fresh(&tick, &QpSettings::default()), &exact));
        assert!(dw < 1e-3 && df < 1e-3, "tick {t}: warm {dw:e}, fresh {df:e} from the exact minimiser");
    }
}

#[test]
fn the_setters_equal_one_update() {
    let (t0, t1) = (Tick::new(0), Tick::new(1));
    let mut by_update = Qp::new(&pattern(), &t0.data(), &QpSettings::default()).unwrap();
    by_update.update(&t1.data()).unwrap();
    let x_update = by_update.solve().unwrap().x.to_vec();

    let mut by_setters = Qp::new(&pattern(), &t0.data(), &QpSettings::default()).unwrap();
    by_setters.set_p(&t1.p).unwrap();
    by_setters.set_q(&t1.q).unwrap();
    by_setters.set_a_eq(&t1.a_eq).unwrap();
    by_setters.set_b_eq(&t1.b_eq).unwrap();
    by_setters.set_a_in(&t1.a_in).unwrap();
    by_setters.set_b_in(&t1.b_in).unwrap();
    assert_eq!(by_setters.solve().unwrap().x, &x_update[..]);
}

#[test]
fn updating_back_to_the_first_data_restores_its_solution() {
    // Without equilibration, bit for bit. With it, to rounding: at setup Clarabel scales the
    // data in ten cumulative Ruiz passes, an update multiplies by the final scaling once, so
    // the internal copies differ in the last bits (measured: 8.9e-9 in x).
    let (t0, t1) = (Tick::new(0), Tick::new(1));
    for (equilibrate, tol) in [(false, 0.0), (true, 1e-7)] {
        let settings = QpSettings { equilibrate, ..QpSettings::default() };
        let mut qp = Qp::new(&pattern(), &t0.data(), &settings).unwrap();
        let first = qp.solve().unwrap().x.to_vec();
        qp.update(&t1.data()).unwrap();
        qp.solve().unwrap();
        qp.update(&t0.data()).unwrap();
        let d = max_diff(qp.solve().unwrap().x, &first);
        assert!(d <= tol, "equilibrate {equilibrate}: {d:e}");
    }
}

// ---------------------------------------------------------------- allocation

#[test]
fn the_counter_sees_allocations() {
    assert_eq!(allocations(|| vec![1.0_f64; 16]), 1);
    assert_eq!(allocations(|| Box::new(3_u64)), 1);
    assert_eq!(allocations(|| black_box(2.0_f64).sqrt()), 0);
}

#[test]
fn updates_and_their_errors_allocate_nothing() {
    let ticks: Vec<Tick> = (0..8).map(Tick::new).collect();
    let mut qp = Qp::new(&pattern(), &ticks[0].data(), &QpSettings::default()).unwrap();
    qp.solve().unwrap();
    for t in &ticks {
        assert_eq!(allocations(|| qp.update(&t.data()).unwrap()), 0);
        assert_eq!(allocations(|| qp.set_p(&t.p).unwrap()), 0);
        assert_eq!(allocations(|| qp.set_q(&t.q).unwrap()), 0);
        assert_eq!(allocations(|| qp.set_a_eq(&t.a_eq).unwrap()), 0);
        assert_eq!(allocations(|| qp.set_b_eq(&t.b_eq).unwrap()), 0);
        assert_eq!(allocations(|| qp.set_a_in(&t.a_in).unwrap()), 0);
        assert_eq!(allocations(|| qp.set_b_in(&t.b_in).unwrap()), 0);
    }
    let mut bad = ticks[1].clone();
    bad.a_in[7] = f64::NAN;
    assert_eq!(allocations(|| assert!(qp.update(&bad.data()).is_err())), 0);
    assert_eq!(allocations(|| assert!(qp.set_q(&bad.q[1..]).is_err())), 0);
    assert_eq!(allocations(|| qp.info()), 0);
}

/// Clarabel's own solver, built directly on the fixture's data (CSC from the triplets).
fn bare_clarabel(tick: &Tick, settings: DefaultSettings<f64>) -> DefaultSolver<f64> {
    let csc = |m: usize, triplets: Vec<(usize, usize, f64)>| {
        let mut t = triplets;
        t.sort_by_key(|&(r, c, _)| (c, r));
        let mut colptr = vec![0; N + 1];
        for &(_, c, _) in &t {
            colptr[c + 1] += 1;
        }
        for c in 0..N {
            colptr[c + 1] += colptr[c];
        }
        CscMatrix::new(m, N, colptr, t.iter().map(|e| e.0).collect(), t.iter().map(|e| e.2).collect())
    };
    let p = csc(N, (0..N).map(|i| (i, i, tick.p[i])).collect());
    let mut a_trip: Vec<(usize, usize, f64)> =
        QpPattern::dense_entries(M_EQ, N).into_iter().zip(&tick.a_eq).map(|((r, c), &v)| (r, c, v)).collect();
    a_trip.extend(in_entries().into_iter().zip(&tick.a_in).map(|((r, c), &v)| (M_EQ + r, c, v)));
    let a = csc(M_EQ + M_IN, a_trip);
    let b: Vec<f64> = tick.b_eq.iter().chain(&tick.b_in).copied().collect();
    let cones = [SupportedConeT::ZeroConeT(M_EQ), SupportedConeT::NonnegativeConeT(M_IN)];
    DefaultSolver::new(&p, &tick.q, &a, &b, &cones, settings).unwrap()
}

fn quiet() -> DefaultSettings<f64> {
    DefaultSettings { verbose: false, ..DefaultSettings::default() }
}

#[test]
fn a_solve_allocates_no_more_than_a_bare_clarabel_solve() {
    let ticks: Vec<Tick> = (0..8).map(Tick::new).collect();

    // Clarabel alone, same problem, after two warm-up solves (the first ones create the
    // timer maps and grow the timer stack).
    let mut bare = bare_clarabel(&ticks[0], quiet());
    bare.solve();
    bare.solve();
    let bare_counts: Vec<usize> = (0..8).map(|_| allocations(|| bare.solve())).collect();
    let bare_size = common::last_allocation_size();

    let mut qp = Qp::new(&pattern(), &ticks[0].data(), &QpSettings::default()).unwrap();
    qp.solve().unwrap();
    qp.solve().unwrap();
    let mut ours = Vec::new();
    for t in &ticks {
        assert_eq!(allocations(|| qp.update(&t.data()).unwrap()), 0);
        ours.push(allocations(|| qp.solve().map(|s| s.x[0]).unwrap()));
    }
    eprintln!("allocations per solve: clarabel alone {bare_counts:?} (last one {bare_size} bytes), exo's Qp {ours:?}");
    let bare_max = *bare_counts.iter().max().unwrap();
    assert!(
        ours.iter().all(|&n| n <= bare_max),
        "exo's solve allocates more than clarabel's: {ours:?} vs {bare_counts:?}"
    );
    // The measured count for clarabel 0.11.1 (its timers; see exo_control::qp). If this
    // changes with a clarabel upgrade, update the note in qp.rs and benches/README.md.
    assert!(bare_counts.iter().all(|&n| n == 1), "clarabel's per-solve allocations changed: {bare_counts:?}");
}

#[test]
fn no_clarabel_setting_removes_its_allocation_per_solve() {
    // Every setting that could plausibly touch the timers or the solve path: none gets a solve
    // below one allocation.
    let variants: [(&str, DefaultSettings<f64>); 6] = [
        ("defaults", quiet()),
        ("no iterative refinement", DefaultSettings { iterative_refinement_enable: false, ..quiet() }),
        ("no equilibration", DefaultSettings { equilibrate_enable: false, ..quiet() }),
        ("time limit", DefaultSettings { time_limit: 1.0, ..quiet() }),
        (
            "qdldl, no presolve",
            DefaultSettings { direct_solve_method: "qdldl".into(), presolve_enable: false, ..quiet() },
        ),
        ("max_iter 3", DefaultSettings { max_iter: 3, ..quiet() }),
    ];
    let tick = Tick::new(3);
    for (name, settings) in variants {
        let mut s = bare_clarabel(&tick, settings);
        s.solve();
        s.solve();
        let n = allocations(|| s.solve());
        assert_eq!(n, 1, "{name}: {n} allocations per solve");
    }
}

#[test]
fn a_failed_solve_allocates_like_a_successful_one() {
    let tick = Tick::new(0);
    let mut qp = Qp::new(&pattern(), &tick.data(), &QpSettings::default()).unwrap();
    qp.solve().unwrap();
    qp.solve().unwrap();
    // Make rows 0 and 1 contradictory: x0 <= -2 and -x0 <= -2.
    let mut b_in = tick.b_in.clone();
    b_in[0] = -2.0;
    b_in[1] = -2.0;
    assert_eq!(allocations(|| qp.set_b_in(&b_in).unwrap()), 0);
    let n = allocations(|| {
        let r = qp.solve().map(|s| s.x[0]);
        assert!(matches!(r, Err(QpError::NotSolved { status: QpStatus::PrimalInfeasible, .. })), "{r:?}");
    });
    assert!(n <= 1, "{n} allocations");
}
