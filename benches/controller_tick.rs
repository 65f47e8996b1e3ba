//! The whole controller tick (criterion): `exo_control::controller::Controller::step`, the
//! hybrid supervisor with its domain controllers as the closed loop calls it, on each QP backend
//! (Clarabel and the embedded solver) in the same run.
//!
//! Inputs: the frames a nominal closed-loop run fed its controller (`exo_sim::closed_loop`,
//! the library's nominal cell at 0.60 m on the ideal plant, Clarabel at the default settings:
//! `Sample::input`), replayed in order into a fresh controller of each backend at
//! `ControllerSettings::default()` (the replayed controller rebuilt when the run's end is
//! reached, outside the timing). Both motions.
//!
//! Criterion: `{motion}/{backend}/sitting` times the sitting ticks only (the reference
//! is Clarabel's sitting tick), `{motion}/{backend}/all` every tick. The per-call pass then
//! times single calls over whole replays (`EXO_TICK_PASSES` passes, default 20) and prints the
//! median, p99 and max by stage and the embedded/Clarabel ratios; `elimination/...` times
//! `ContactElimination::update` alone (the dynamics terms and the wrench elimination, the
//! largest part of the tick outside the QP) over the same states, in criterion and per call.
//! `EXO_TICK_BACKEND=clarabel|embedded` restricts the per-call pass to one backend (for a
//! profiler). Figures: benches/README.md, "The whole controller tick on both backends".
//!
//! Perf history (per-call median / p99 in us of a sitting tick, chair-to-stand, AMD EPYC, 2
//! shared cores, pinned real-time; details in benches/README.md):
//! - 2026-12-20: Clarabel 83.3 / 149.8, embedded 27.8 / 50.8 (ratio 0.334); with the
//!   elimination's single Cholesky factor and column sweeps, Clarabel 88.7 / 134.4, embedded
//!   23.1 / 42.9 (0.261).

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::Criterion;
use exo_control::contact::Contact;
use exo_control::controller::{ContactElimination, Controller, ControllerSettings, Phase};
use exo_control::qp::QpBackend;
use exo_control::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use exo_sim::closed_loop::{simulate, ControllerInput, RunSettings};
use exo_sim::scenario::{MotionChoice, Scenario};

const BACKENDS: [QpBackend; 2] = [QpBackend::Clarabel, QpBackend::Embedded];
const STAGES: [Phase; 4] = [Phase::Sitting, Phase::Stand1, Phase::Stand2, Phase::Stopping];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// A recorded nominal run: the controller's model and motion, and its inputs in order.
struct Recording {
    name: &'static str,
    model: Model,
    motion: Motion,
    inputs: Vec<ControllerInput>,
}

fn recordings() -> Vec<Recording> {
    [MotionChoice::ChairToStand, MotionChoice::ChairToCrouchToStand]
        .into_iter()
        .map(|choice| {
            let scenario = Scenario { motion: choice, ..Scenario::default() };
            let run = simulate(&root(), &scenario, &RunSettings::default(), &mut |_| {}).expect("nominal run");
            let urdf = root().join(&run.motion.meta.urdf.file);
            run.motion.check_urdf(&urdf).expect("the controller's model");
            let model = Model::from_urdf_file(&urdf, Base::Floating).expect("model");
            let inputs = run.samples.iter().map(|s| s.input).collect();
            Recording { name: choice.name(), model, motion: run.motion, inputs }
        })
        .collect()
}

fn controller(rec: &Recording, backend: QpBackend) -> Controller {
    let mut settings = ControllerSettings::default();
    settings.domain.backend = backend;
    Controller::new(&rec.model, &rec.motion.plan().expect("plan"), &settings).expect("controller")
}

/// A controller replaying a recording in order, rebuilt (untimed) at the end of the run.
struct Replay<'a> {
    rec: &'a Recording,
    backend: QpBackend,
    ctrl: Controller,
    next: usize,
}

impl<'a> Replay<'a> {
    fn new(rec: &'a Recording, backend: QpBackend) -> Self {
        Replay { rec, backend, ctrl: controller(rec, backend), next: 0 }
    }

    /// The time of `iters` ticks of the stages `timed` accepts (the controller's stage before
    /// the tick), the other ticks run untimed in between.
    fn time(&mut self, iters: u64, timed: impl Fn(Phase) -> bool) -> Duration {
        let mut total = Duration::ZERO;
        let mut done = 0;
        while done < iters {
            if self.next == self.rec.inputs.len() {
                self.ctrl = controller(self.rec, self.backend);
                self.next = 0;
            }
            let input = &self.rec.inputs[self.next];
            self.next += 1;
            if timed(self.ctrl.phase()) {
                let start = Instant::now();
                black_box(self.ctrl.step(&input.sensors, input.t).map(|c| c.u[0]).ok());
                total += start.elapsed();
                done += 1;
            } else {
                black_box(self.ctrl.step(&input.sensors, input.t).map(|c| c.u[0]).ok());
            }
        }
        total
    }
}

fn bench(c: &mut Criterion, recs: &[Recording]) {
    let mut g = c.benchmark_group("controller_tick");
    for rec in recs {
        for backend in BACKENDS {
            let mut replay = Replay::new(rec, backend);
            g.bench_function(format!("{}/{}/sitting", rec.name, backend.name()), |b| {
                b.iter_custom(|iters| replay.time(iters, |p| p == Phase::Sitting))
            });
            let mut replay = Replay::new(rec, backend);
            g.bench_function(format!("{}/{}/all", rec.name, backend.name()), |b| {
                b.iter_custom(|iters| replay.time(iters, |_| true))
            });
        }
    }
    g.finish();
    let mut g = c.benchmark_group("elimination");
    for (contacts, name, stage) in [
        (&[Contact::RightFoot, Contact::LeftFoot, Contact::Chair][..], "sitting", Phase::Sitting),
        (&[Contact::RightFoot, Contact::LeftFoot][..], "standing", Phase::Stand2),
    ] {
        let rec = &recs[0];
        let states = stage_states(rec, stage);
        let mut elim = ContactElimination::new(&rec.model, contacts).expect("elimination");
        let mut k = 0;
        g.bench_function(format!("{}/{name}", rec.name), |b| {
            b.iter(|| {
                let s = &states[k % states.len()];
                k += 1;
                black_box(elim.update(&rec.model, &s.sensors.q, &s.sensors.qdot).is_ok())
            })
        });
    }
    g.finish();
}

/// The inputs of the ticks the Clarabel controller ran in `stage`.
fn stage_states(rec: &Recording, stage: Phase) -> Vec<ControllerInput> {
    let mut ctrl = controller(rec, QpBackend::Clarabel);
    rec.inputs
        .iter()
        .filter(|i| ctrl.step(&i.sensors, i.t).map(|c| c.phase == stage).unwrap_or(false))
        .copied()
        .collect()
}

/// Per-call median and p99 of `ContactElimination::update` over the run's sitting and standing
/// states, `passes` sweeps.
fn elimination_per_call(rec: &Recording, passes: usize) {
    for (contacts, name, stage) in [
        (&[Contact::RightFoot, Contact::LeftFoot, Contact::Chair][..], "sitting", Phase::Sitting),
        (&[Contact::RightFoot, Contact::LeftFoot][..], "standing", Phase::Stand2),
    ] {
        let states = stage_states(rec, stage);
        let mut elim = ContactElimination::new(&rec.model, contacts).expect("elimination");
        let mut times = Vec::with_capacity(passes * states.len());
        for _ in 0..passes {
            for s in &states {
                let start = Instant::now();
                black_box(elim.update(&rec.model, &s.sensors.q, &s.sensors.qdot).is_ok());
                times.push(start.elapsed().as_secs_f64() * 1e6);
            }
        }
        let (m, p99, _) = percentiles(&mut times);
        println!("elimination/{}/{name}: per call median {m:.1} us, p99 {p99:.1} ({} calls)", rec.name, times.len());
    }
}

/// Median, p99 and max of `times` (us; sorted in place).
fn percentiles(times: &mut [f64]) -> (f64, f64, f64) {
    times.sort_by(f64::total_cmp);
    let at = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    (at(0.5), at(0.99), times[times.len() - 1])
}

/// Per-call median, p99 and max by stage, both backends, over `passes` whole replays each.
fn per_call(recs: &[Recording], passes: usize, only: Option<&str>) {
    for rec in recs {
        // [backend][stage, then all]: the times of single calls, us.
        let mut times = vec![vec![Vec::new(); STAGES.len() + 1]; BACKENDS.len()];
        let mut iterations = [0u64; 2];
        let mut fallbacks = [0usize; 2];
        // The backends alternate pass by pass, so a slow minute of the shared machine hits both.
        for _ in 0..passes {
            for (b, &backend) in BACKENDS.iter().enumerate() {
                if only.is_some_and(|o| o != backend.name()) {
                    continue;
                }
                let mut ctrl = controller(rec, backend);
                for input in &rec.inputs {
                    let start = Instant::now();
                    // An error is a tick too (the safe command): time it.
                    black_box(ctrl.step(&input.sensors, input.t).is_ok());
                    let us = start.elapsed().as_secs_f64() * 1e6;
                    let c = *ctrl.command();
                    let stage = STAGES.iter().position(|&p| p == c.phase).expect("stage");
                    times[b][stage].push(us);
                    times[b][STAGES.len()].push(us);
                    iterations[b] += u64::from(c.iterations);
                    fallbacks[b] += usize::from(c.fallback != exo_control::controller::Fallback::None);
                }
            }
        }
        for (b, backend) in BACKENDS.iter().enumerate() {
            let ticks = times[b][STAGES.len()].len();
            if ticks == 0 {
                continue;
            }
            println!(
                "controller_tick/{}/{}: {} ticks, {:.2} QP iterations a tick, {} ticks with a fallback",
                rec.name,
                backend.name(),
                ticks,
                iterations[b] as f64 / ticks as f64,
                fallbacks[b]
            );
        }
        elimination_per_call(rec, passes);
        let names: Vec<&str> = STAGES.iter().map(|p| p.name()).chain(["all"]).collect();
        for (s, name) in names.iter().enumerate() {
            if times[0][s].is_empty() || times[1][s].is_empty() {
                continue;
            }
            let (c50, c99, cmax) = percentiles(&mut times[0][s]);
            let (e50, e99, emax) = percentiles(&mut times[1][s]);
            println!(
                "controller_tick/{}/{name}: clarabel median {c50:.1} us, p99 {c99:.1}, max {cmax:.1}; embedded median \
                 {e50:.1} us, p99 {e99:.1}, max {emax:.1}; embedded/clarabel median {:.3}, p99 {:.3} ({} ticks each)",
                rec.name,
                e50 / c50,
                e99 / c99,
                times[0][s].len()
            );
        }
    }
}

fn benches(recs: &[Recording]) {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c, recs);
    c.final_summary();
}

fn main() {
    let recs = recordings();
    benches(&recs);
    // `cargo test --benches` runs this binary in test mode: skip the timing pass there.
    if !std::env::args().any(|a| a == "--test" || a == "--list") {
        let passes = std::env::var("EXO_TICK_PASSES").ok().and_then(|s| s.parse().ok()).unwrap_or(20);
        let only = std::env::var("EXO_TICK_BACKEND").ok();
        per_call(&recs, passes, only.as_deref());
    }
}
