//! The controller's QP alone on Clarabel (criterion): `exo_control::qp::Qp`, update + solve.
//!
//! Fixture: a seeded random QP of the controller's shape, 15 variables (12 torques, 3 user
//! force), 3 equality rows dense over x, 50 inequality rows: 24 torque bounds (+-u_i <= u_max,
//! one nonzero each) and 26 friction-cone/ZMP-like rows over 6 variables each; P diagonal.
//! The values are built around a known interior point (so every instance is feasible) with a
//! linear cost pulling x outside the box (so bounds and rows are active), at physical scales
//! (torques up to 300 N m, forces of hundreds of N). 64 instances drift a few per cent from
//! one to the next, like consecutive ticks; each benchmark iteration updates the solver to the
//! next instance and solves it.
//!
//! Variants, one per formulation step (benches/README.md has the figures):
//! - `clarabel_defaults`: tolerances 1e-8, iterative refinement on (sparse A), and
//!   `clarabel_defaults_dense_a` (every A entry stored);
//! - `tol_1e-6_refine` / `tol_1e-6` / `tol_1e-7`: control tolerances, refinement on/off
//!   (`tol_1e-6` is `QpSettings::default()`); `tol_1e-6_no_equilibration`: without Ruiz scaling;
//! - `dense_a`: the same problem with every A entry in the pattern (750 + 45 stored values);
//! - `nullspace`: the equality rows eliminated, x = [x_B; z] with x_B = B^-1 (b_eq - A_F z)
//!   over 3 basic columns chosen once; the substitution is done every iteration and counted.
//! - `update_only`: `Qp::update` alone.
//!
//! After criterion, a second pass times single calls (`EXO_QP_CALLS`, default 4000) and prints
//! the per-call median, p99 and max of each variant: criterion reports means over batches.
//!
//! Perf history (per-call median / p99 in us, this machine kind, 2 cores, noisy ~10 %; details
//! in benches/README.md):
//! - 2026-12-15, clarabel 0.11.1, RT-pinned: Clarabel defaults 140.7 / 207.5 (dense A 336.6 /
//!   456.5); `QpSettings::default()` 84.1 / 162.3 (dense A 213.8 / 298.7); null space 113.8 / 183.3.

use criterion::{criterion_group, Criterion};
use exo_control::qp::{Qp, QpData, QpPattern, QpSettings};
use rand::{Rng, SeedableRng};
use std::hint::black_box;
use std::time::Instant;

const N: usize = 15;
const N_U: usize = 12;
const M_EQ: usize = 3;
const BOUNDS: usize = 2 * N_U;
const ROWS: usize = 26;
const ROW_VARS: usize = 6;
const M_IN: usize = BOUNDS + ROWS;
const TICKS: usize = 64;

/// One instance, in the full-x (sparse) pattern's order.
#[derive(Clone)]
struct Tick {
    p: Vec<f64>,
    q: Vec<f64>,
    a_eq: Vec<f64>, // row-major, dense
    b_eq: Vec<f64>,
    a_in: Vec<f64>, // bounds, then ROW_VARS per row
    b_in: Vec<f64>,
}

impl Tick {
    fn data(&self) -> QpData<'_> {
        QpData { p: &self.p, q: &self.q, a_eq: &self.a_eq, b_eq: &self.b_eq, a_in: &self.a_in, b_in: &self.b_in }
    }
}

/// The random problem: its sparse rows' columns and the 64 drifting instances.
struct Fixture {
    row_cols: Vec<[usize; ROW_VARS]>,
    ticks: Vec<Tick>,
}

fn fixture() -> Fixture {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2021);
    // Torque limits of the order of Table 8 (N m); user force in N.
    let u_max: Vec<f64> = (0..N_U).map(|_| rng.random_range(60.0..300.0)).collect();
    let scale: Vec<f64> = (0..N).map(|i| if i < N_U { u_max[i] } else { 400.0 }).collect();
    let x0: Vec<f64> = (0..N).map(|i| 0.4 * scale[i] * rng.random_range(-1.0..1.0)).collect();
    let target: Vec<f64> = (0..N).map(|i| 1.5 * scale[i] * rng.random_range(-1.0..1.0)).collect();
    let p_base: Vec<f64> = (0..N).map(|i| if i < N_U { rng.random_range(0.5..2.0) } else { 1e-2 }).collect();
    let a_eq_base: Vec<f64> = (0..M_EQ * N).map(|k| rng.random_range(-1.0..1.0) / scale[k % N]).collect();
    let mut row_cols = Vec::with_capacity(ROWS);
    while row_cols.len() < ROWS {
        let mut cols = [0usize; ROW_VARS];
        let mut k = 0;
        while k < ROW_VARS {
            let c = rng.random_range(0..N);
            if !cols[..k].contains(&c) {
                cols[k] = c;
                k += 1;
            }
        }
        cols.sort_unstable();
        row_cols.push(cols);
    }
    let rows_base: Vec<f64> = (0..ROWS * ROW_VARS)
        .map(|k| rng.random_range(-1.0..1.0) / scale[row_cols[k / ROW_VARS][k % ROW_VARS]])
        .collect();
    let slack: Vec<f64> = (0..ROWS).map(|_| rng.random_range(0.05..0.5)).collect();
    let mut ticks = Vec::with_capacity(TICKS);
    for _ in 0..TICKS {
        let mut drift = |v: f64| v * (1.0 + 0.03 * rng.random_range(-1.0..1.0));
        let p: Vec<f64> = p_base.iter().map(|&v| drift(v)).collect();
        let q: Vec<f64> = (0..N).map(|i| -p[i] * drift(target[i])).collect();
        let a_eq: Vec<f64> = a_eq_base.iter().map(|&v| drift(v)).collect();
        let b_eq: Vec<f64> = (0..M_EQ).map(|r| (0..N).map(|c| a_eq[r * N + c] * x0[c]).sum()).collect();
        let mut a_in: Vec<f64> = (0..BOUNDS).map(|r| if r % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let mut b_in: Vec<f64> = (0..BOUNDS).map(|r| u_max[r / 2]).collect();
        for r in 0..ROWS {
            let vals: Vec<f64> = rows_base[r * ROW_VARS..(r + 1) * ROW_VARS].iter().map(|&v| drift(v)).collect();
            let at_x0: f64 = (0..ROW_VARS).map(|j| vals[j] * x0[row_cols[r][j]]).sum();
            b_in.push(at_x0 + slack[r]);
            a_in.extend(vals);
        }
        ticks.push(Tick { p, q, a_eq, b_eq, a_in, b_in });
    }
    Fixture { row_cols, ticks }
}

fn sparse_in_entries(f: &Fixture) -> Vec<(usize, usize)> {
    let bounds = (0..BOUNDS).map(|r| (r, r / 2));
    let rows = f.row_cols.iter().enumerate().flat_map(|(r, cols)| cols.iter().map(move |&c| (BOUNDS + r, c)));
    bounds.chain(rows).collect()
}

fn sparse_pattern(f: &Fixture) -> QpPattern {
    QpPattern::new(N, M_EQ, M_IN)
        .with_p_diagonal()
        .with_a_eq(QpPattern::dense_entries(M_EQ, N))
        .with_a_in(sparse_in_entries(f))
}

/// A benchmarked formulation: one call = update to the tick's data, solve, return x.
trait Variant {
    fn name(&self) -> &'static str;
    fn call(&mut self, tick: &Tick) -> &[f64];
    fn iterations(&self) -> u32;
}

/// The QP over the full x, in the sparse pattern or with A stored densely.
struct Direct {
    name: &'static str,
    qp: Qp,
    /// For the dense layout: the dense A_in values, refilled from the sparse tick.
    dense_in: Option<(Vec<usize>, Vec<f64>)>,
}

impl Direct {
    fn sparse(name: &'static str, f: &Fixture, settings: QpSettings) -> Direct {
        let qp = Qp::new(&sparse_pattern(f), &f.ticks[0].data(), &settings).expect("sparse QP builds");
        Direct { name, qp, dense_in: None }
    }

    fn dense(name: &'static str, f: &Fixture, settings: QpSettings) -> Direct {
        // Position of each sparse A_in value in the row-major dense M_IN x N block.
        let map: Vec<usize> = sparse_in_entries(f).iter().map(|&(r, c)| r * N + c).collect();
        let pattern = QpPattern::new(N, M_EQ, M_IN)
            .with_p_diagonal()
            .with_a_eq(QpPattern::dense_entries(M_EQ, N))
            .with_a_in(QpPattern::dense_entries(M_IN, N));
        let mut dense = vec![0.0; M_IN * N];
        let t = &f.ticks[0];
        fill_dense(&mut dense, &map, &t.a_in);
        let qp = Qp::new(&pattern, &QpData { a_in: &dense, ..t.data() }, &settings).expect("dense QP builds");
        Direct { name, qp, dense_in: Some((map, dense)) }
    }
}

/// Scatters the sparse A_in values into the dense block (the zeros stay zero).
fn fill_dense(dense: &mut [f64], map: &[usize], a_in: &[f64]) {
    for (&k, &v) in map.iter().zip(a_in) {
        dense[k] = v;
    }
}

impl Variant for Direct {
    fn name(&self) -> &'static str {
        self.name
    }
    fn call(&mut self, t: &Tick) -> &[f64] {
        match &mut self.dense_in {
            Some((map, dense)) => {
                fill_dense(dense, map, &t.a_in);
                self.qp.update(&QpData { a_in: dense, ..t.data() }).expect("update");
            }
            None => self.qp.update(&t.data()).expect("update"),
        }
        self.qp.solve().expect("solves").x
    }
    fn iterations(&self) -> u32 {
        self.qp.info().iterations
    }
}

/// The equality rows eliminated by substitution: with B the 3 basic columns of A_eq and F the
/// 12 others, x_B = c - E z (c = B^-1 b_eq, E = B^-1 A_F) and x_F = z, so the QP in z has
/// P_z = P_F + E' P_B E (dense 12 x 12), q_z = q_F - E'(P_B c + q_B),
/// A_z = A_in,F - A_in,B E, b_z = b_in - A_in,B c. Rows touching a basic column become dense
/// over z; the others keep their pattern.
struct NullSpace {
    sub: Substitution,
    qp: Qp,
}

/// The substitution's fixed choices and its per-call work buffers.
struct Substitution {
    basic: [usize; M_EQ],
    free: [usize; NZ],
    /// Column of x -> (is basic, index in `basic` or `free`).
    slot_of: [(bool, usize); N],
    /// A_z's pattern (row, z-column), and per row whether it touches a basic column.
    az_entries: Vec<(usize, usize)>,
    row_touches_basic: Vec<bool>,
    /// Dense copy of A_in (M_IN x N, row-major), refilled each call, and its map from the tick.
    a_in_dense: Vec<f64>,
    map: Vec<usize>,
    c: [f64; M_EQ],
    e: [[f64; NZ]; M_EQ],
    pz: Vec<f64>,
    qz: Vec<f64>,
    az: Vec<f64>,
    bz: Vec<f64>,
    x: [f64; N],
}

const NZ: usize = N - M_EQ;

impl NullSpace {
    fn new(f: &Fixture, settings: QpSettings) -> NullSpace {
        let mut sub = Substitution::new(f);
        let t0 = &f.ticks[0];
        sub.substitute(t0);
        let pattern = QpPattern::new(NZ, 0, M_IN).with_p_dense().with_a_in(sub.az_entries.clone());
        let qp = Qp::new(&pattern, &sub.data(), &settings).expect("null-space QP builds");
        NullSpace { sub, qp }
    }
}

impl Substitution {
    fn new(f: &Fixture) -> Substitution {
        let t0 = &f.ticks[0];
        // Basic columns: among the well-conditioned triples (|det B| >= 0.2 of the best),
        // those touching the fewest inequality rows, so that the fewest rows fill in.
        let in_entries = sparse_in_entries(f);
        let mut rows_of = vec![Vec::new(); N];
        for &(r, c) in &in_entries {
            rows_of[c].push(r);
        }
        let det_of = |b: [usize; 3]| {
            let m = |r: usize, k: usize| t0.a_eq[r * N + b[k]];
            det3([[m(0, 0), m(0, 1), m(0, 2)], [m(1, 0), m(1, 1), m(1, 2)], [m(2, 0), m(2, 1), m(2, 2)]]).abs()
        };
        let col_scale: Vec<f64> =
            (0..N).map(|c| (0..M_EQ).map(|r| t0.a_eq[r * N + c].abs()).fold(0.0, f64::max)).collect();
        let mut triples = Vec::new();
        for i in 0..N {
            for j in i + 1..N {
                for k in j + 1..N {
                    let b = [i, j, k];
                    let rel = det_of(b) / (col_scale[i] * col_scale[j] * col_scale[k]);
                    let mut touched: Vec<usize> = b.iter().flat_map(|&c| rows_of[c].iter().copied()).collect();
                    touched.sort_unstable();
                    touched.dedup();
                    triples.push((b, rel, touched.len()));
                }
            }
        }
        let best_rel = triples.iter().map(|t| t.1).fold(0.0, f64::max);
        let basic = triples
            .iter()
            .filter(|t| t.1 >= 0.2 * best_rel)
            .min_by_key(|t| t.2)
            .map(|t| t.0)
            .expect("a well-conditioned basis");
        let mut free = [0usize; NZ];
        let mut slot_of = [(false, 0usize); N];
        let mut k = 0;
        for (c, slot) in slot_of.iter_mut().enumerate() {
            if let Some(b) = basic.iter().position(|&b| b == c) {
                *slot = (true, b);
            } else {
                free[k] = c;
                *slot = (false, k);
                k += 1;
            }
        }
        let mut row_touches_basic = vec![false; M_IN];
        for &(r, c) in &in_entries {
            if slot_of[c].0 {
                row_touches_basic[r] = true;
            }
        }
        let mut az_entries = Vec::new();
        for (r, &touches) in row_touches_basic.iter().enumerate() {
            for (z, &fc) in free.iter().enumerate() {
                let own = in_entries.iter().any(|&(rr, c)| rr == r && c == fc);
                if touches || own {
                    az_entries.push((r, z));
                }
            }
        }
        let map: Vec<usize> = in_entries.iter().map(|&(r, c)| r * N + c).collect();
        let nnz_a = az_entries.len();
        Substitution {
            basic,
            free,
            slot_of,
            az_entries,
            row_touches_basic,
            a_in_dense: vec![0.0; M_IN * N],
            map,
            c: [0.0; M_EQ],
            e: [[0.0; NZ]; M_EQ],
            pz: vec![0.0; NZ * (NZ + 1) / 2],
            qz: vec![0.0; NZ],
            az: vec![0.0; nnz_a],
            bz: vec![0.0; M_IN],
            x: [0.0; N],
        }
    }

    fn data(&self) -> QpData<'_> {
        QpData { p: &self.pz, q: &self.qz, a_eq: &[], b_eq: &[], a_in: &self.az, b_in: &self.bz }
    }

    /// Computes P_z, q_z, A_z, b_z for a tick (allocation-free).
    fn substitute(&mut self, t: &Tick) {
        let aeq = |r: usize, c: usize| t.a_eq[r * N + c];
        let b = self.basic;
        let bm = [
            [aeq(0, b[0]), aeq(0, b[1]), aeq(0, b[2])],
            [aeq(1, b[0]), aeq(1, b[1]), aeq(1, b[2])],
            [aeq(2, b[0]), aeq(2, b[1]), aeq(2, b[2])],
        ];
        let inv = inv3(bm);
        for (i, inv_i) in inv.iter().enumerate() {
            self.c[i] = (0..M_EQ).map(|k| inv_i[k] * t.b_eq[k]).sum();
            for (e, &fc) in self.e[i].iter_mut().zip(&self.free) {
                *e = (0..M_EQ).map(|k| inv_i[k] * aeq(k, fc)).sum();
            }
        }
        let pb = [t.p[b[0]], t.p[b[1]], t.p[b[2]]];
        // P_z upper triangle row by row (with_p_dense's order).
        let mut k = 0;
        for r in 0..NZ {
            for c in r..NZ {
                let mut v: f64 = (0..M_EQ).map(|i| self.e[i][r] * pb[i] * self.e[i][c]).sum();
                if r == c {
                    v += t.p[self.free[r]];
                }
                self.pz[k] = v;
                k += 1;
            }
        }
        let g: [f64; M_EQ] =
            [pb[0] * self.c[0] + t.q[b[0]], pb[1] * self.c[1] + t.q[b[1]], pb[2] * self.c[2] + t.q[b[2]]];
        for z in 0..NZ {
            self.qz[z] = t.q[self.free[z]] - (0..M_EQ).map(|i| self.e[i][z] * g[i]).sum::<f64>();
        }
        self.a_in_dense.fill(0.0);
        for (&pos, &v) in self.map.iter().zip(&t.a_in) {
            self.a_in_dense[pos] = v;
        }
        for (k, &(r, z)) in self.az_entries.iter().enumerate() {
            let row = &self.a_in_dense[r * N..(r + 1) * N];
            let mut v = row[self.free[z]];
            if self.row_touches_basic[r] {
                v -= (0..M_EQ).map(|i| row[b[i]] * self.e[i][z]).sum::<f64>();
            }
            self.az[k] = v;
        }
        for r in 0..M_IN {
            let row = &self.a_in_dense[r * N..(r + 1) * N];
            self.bz[r] = t.b_in[r] - (0..M_EQ).map(|i| row[b[i]] * self.c[i]).sum::<f64>();
        }
    }

    /// x from the last solve's z.
    fn recover(&mut self, z: &[f64]) {
        for c in 0..N {
            self.x[c] = match self.slot_of[c] {
                (false, k) => z[k],
                (true, i) => self.c[i] - (0..NZ).map(|k| self.e[i][k] * z[k]).sum::<f64>(),
            };
        }
    }
}

impl Variant for NullSpace {
    fn name(&self) -> &'static str {
        "nullspace"
    }
    fn call(&mut self, t: &Tick) -> &[f64] {
        self.sub.substitute(t);
        self.qp.update(&self.sub.data()).expect("update");
        let z = self.qp.solve().expect("solves").x;
        self.sub.recover(z);
        &self.sub.x
    }
    fn iterations(&self) -> u32 {
        self.qp.info().iterations
    }
}

/// Only `Qp::update`, no solve.
struct UpdateOnly(Qp);

impl Variant for UpdateOnly {
    fn name(&self) -> &'static str {
        "update_only"
    }
    fn call(&mut self, t: &Tick) -> &[f64] {
        self.0.update(&t.data()).expect("update");
        &[]
    }
    fn iterations(&self) -> u32 {
        0
    }
}

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn inv3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let d = det3(m);
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // Cofactor of m[j][i] over det: the adjugate's (i, j) entry.
            let (r0, r1) = ((j + 1) % 3, (j + 2) % 3);
            let (c0, c1) = ((i + 1) % 3, (i + 2) % 3);
            *v = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / d;
        }
    }
    inv
}

fn control(tol_gap: f64, iterative_refinement: bool) -> QpSettings {
    QpSettings { tol_gap_abs: tol_gap, tol_gap_rel: tol_gap, iterative_refinement, ..QpSettings::default() }
}

fn variants(f: &Fixture) -> Vec<Box<dyn Variant>> {
    vec![
        Box::new(Direct::sparse("clarabel_defaults", f, QpSettings::clarabel_defaults())),
        Box::new(Direct::dense("clarabel_defaults_dense_a", f, QpSettings::clarabel_defaults())),
        Box::new(Direct::sparse("tol_1e-6_refine", f, control(1e-6, true))),
        Box::new(Direct::sparse("tol_1e-6", f, control(1e-6, false))),
        Box::new(Direct::sparse("tol_1e-7", f, control(1e-7, false))),
        Box::new(Direct::sparse(
            "tol_1e-6_no_equilibration",
            f,
            QpSettings { equilibrate: false, ..control(1e-6, false) },
        )),
        Box::new(Direct::dense("tol_1e-6_dense_a", f, control(1e-6, false))),
        Box::new(NullSpace::new(f, control(1e-6, false))),
        Box::new(UpdateOnly(Qp::new(&sparse_pattern(f), &f.ticks[0].data(), &QpSettings::default()).expect("builds"))),
    ]
}

/// Every formulation gives the same x (to its tolerance's accuracy) before anything is timed.
fn check_agreement(f: &Fixture) {
    let mut reference = Direct::sparse("reference", f, control(1e-10, true));
    let mut vs = variants(f);
    for t in f.ticks.iter().take(8) {
        let want = reference.call(t).to_vec();
        for v in vs.iter_mut().filter(|v| v.name() != "update_only") {
            let name = v.name();
            let got = v.call(t);
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                // Relative to the variable's scale (torque limit or user-force scale).
                let d = (g - w).abs() / w.abs().max(10.0);
                assert!(d < 1e-3, "{name}: x[{i}] = {g} against {w} (relative {d:e})");
            }
        }
    }
}

fn bench(c: &mut Criterion) {
    let f = fixture();
    check_agreement(&f);
    let mut g = c.benchmark_group("qp");
    for mut v in variants(&f) {
        let mut k = 0usize;
        g.bench_function(v.name(), |b| {
            b.iter(|| {
                k = (k + 1) % TICKS;
                black_box(v.call(black_box(&f.ticks[k])).first().copied())
            })
        });
    }
    g.finish();
}

/// Single-call timings: median, p99, max (us) and mean iterations of each variant.
fn per_call_table() {
    let calls: usize = std::env::var("EXO_QP_CALLS").ok().and_then(|s| s.parse().ok()).unwrap_or(4000);
    let f = fixture();
    println!("\nper-call times over {calls} calls (us): variant | median | p99 | max | mean iterations");
    for mut v in variants(&f) {
        for t in &f.ticks {
            v.call(t);
        }
        let mut times = Vec::with_capacity(calls);
        let mut iters = 0u64;
        for k in 0..calls {
            let t = &f.ticks[k % TICKS];
            let start = Instant::now();
            black_box(v.call(black_box(t)).first().copied());
            times.push(start.elapsed().as_secs_f64() * 1e6);
            iters += u64::from(v.iterations());
        }
        times.sort_by(f64::total_cmp);
        let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
        println!(
            "{:<28} | {:8.1} | {:8.1} | {:8.1} | {:5.2}",
            v.name(),
            at(0.5),
            at(0.99),
            times[times.len() - 1],
            iters as f64 / calls as f64
        );
    }
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    // `cargo test --benches` runs this binary in test mode: skip the timing pass there.
    if !std::env::args().any(|a| a == "--test" || a == "--list") {
        per_call_table();
    }
}
