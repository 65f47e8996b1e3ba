//! One tick of the SU controller (criterion): `exo_control::controller::DomainController::step` on the
//! committed nominal chair-to-stand, every knot of a domain in turn (dynamics terms, the wrench
//! elimination, outputs and Bezier, QP update and Clarabel solve).
//!
//! Criterion reports means over batches; a second pass times single calls over the knots
//! (`EXO_SU_PASSES` passes, default 200) and prints the per-call median, p99 and max, which the
//! budget is about (median <= 100 us, p99 <= 250 us), and the mean interior-point iterations a
//! tick (less noisy than the times on a shared machine). Figures: benches/README.md.

use criterion::{criterion_group, Criterion};
use exo_control::controller::{DomainController, DomainSettings};
use exo_control::motion::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A knot as the controller sees it: (t, q, qdot).
type Knot = (f64, [f64; 18], [f64; 18]);

fn controllers() -> Vec<(String, DomainController, Vec<Knot>)> {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo("trajectories/chair_to_stand.mcap")).expect("motion");
    motion
        .domains
        .iter()
        .map(|d| {
            let su = DomainController::su(
                &model,
                &d.plan().expect("plan"),
                &motion.plan().expect("plan"),
                None,
                &DomainSettings::default(),
            )
            .expect("controller");
            (d.name.clone(), su, d.knots.iter().map(|k| (k.t, k.q, k.qdot)).collect())
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("su_tick");
    for (name, mut su, knots) in controllers() {
        let mut k = 0;
        group.bench_function(&name, |b| {
            b.iter(|| {
                let (t, q, qdot) = &knots[k % knots.len()];
                k += 1;
                // A tick that falls back is a tick too: time it.
                black_box(su.step(*t, q, qdot).map(|cmd| cmd.u[0]).ok())
            })
        });
    }
    group.finish();
}

/// Per-call median, p99 and max over `passes` sweeps of the knots.
fn per_call(passes: usize) {
    for (name, mut su, knots) in controllers() {
        let mut times = Vec::with_capacity(passes * knots.len());
        let mut failed = 0usize;
        let mut iterations = 0u64;
        for _ in 0..passes {
            for (t, q, qdot) in &knots {
                let start = Instant::now();
                let result = su.step(*t, q, qdot);
                times.push(start.elapsed().as_secs_f64() * 1e6);
                match result {
                    Ok(cmd) => iterations += u64::from(cmd.iterations),
                    Err(_) => failed += 1,
                }
            }
        }
        times.sort_by(f64::total_cmp);
        let at = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
        println!(
            "su_tick/{name}: per call median {:.1} us, p99 {:.1} us, max {:.1} us over {} ticks ({failed} not \
             solved), {:.2} IP iterations a tick",
            at(0.5),
            at(0.99),
            times[times.len() - 1],
            times.len(),
            iterations as f64 / (times.len() - failed).max(1) as f64
        );
    }
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    // `cargo test --benches` runs this binary in test mode: skip the timing pass there.
    if !std::env::args().any(|a| a == "--test" || a == "--list") {
        let passes = std::env::var("EXO_SU_PASSES").ok().and_then(|s| s.parse().ok()).unwrap_or(200);
        per_call(passes);
    }
}
