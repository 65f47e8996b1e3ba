//! Property tests of the hybrid [`Controller`] (issue 8): whatever it is fed, `step` does not
//! panic, the command (returned, or held after an error) is finite with |u_i| within the
//! settings' torque bounds (Table 8) and a finite zeta, and an error comes only from sensors the
//! supervisor documents as refused (a NaN or infinity, a joint past its limits plus
//! `SENSOR_JOINT_MARGIN_RAD`, a rate above `SENSOR_MAX_RATE`, a force above `SENSOR_MAX_FORCE_N`)
//! or from a documented failure of the model terms, and then the command is the safe one (the
//! last torques, `Fallback::Hold`, the fault recorded).
//!
//! Three strategies, each a case of 1 to 4 ticks 1 ms apart on one controller:
//! - **near**: a knot of either committed motion, q and qdot perturbed at one of five sizes
//!   (0, 1e-6, 1e-3, 1e-2, 1e-1; qdot ten times that), foot forces from the knot's wrenches split
//!   to the four corner sensors (or random), the seat sensor reading the chair's Fz (or absent, or
//!   random), t around the knot's time;
//! - **far**: any q within +-pi (the joints half the time within their limits and margin, so
//!   that the QPs run), qdot within +-20, forces within +-5000 N, t anywhere around the motion;
//! - **hostile**: a near or far state with one to three entries of any field (q, qdot, forces,
//!   seat, t) replaced by NaN, +-inf, +-f64::MAX, huge, tiny or negative values, or t running
//!   backwards.
//!
//! The controllers are built once per test and reused across cases: one per stage of each
//! motion (sitting, stand 1, stand 2, stopping), brought to its stage by replaying the nominal
//! knots and rebuilt when a case has moved it on. The random sensors thus also drive the stage
//! switches. The seeds are fixed, so a run is reproducible.
//!
//! The watchdog is off here (`WatchdogSettings::enabled = false`): its rules compare a frame with
//! the previous ones (stamps in order, encoders against their rates), and these cases jump
//! between unrelated states on purpose. `tests/controller.rs` tests the watchdog's rules; every
//! frame here is stamped at its tick's time (before a corruption of t).
//!
//! The default run is a few hundred cases per strategy (`EXO_PROPTEST_CASES` overrides it); the
//! `--ignored` test runs more than 10^6 states (figures in docs/reliability.md):
//! `cargo test --release -p exo-control --test controller_properties -- --ignored --nocapture`.
#![cfg(feature = "std")]

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

use exo_control::controller::{
    AbortMode, Command, ControlError, Controller, ControllerSettings, Fallback, Phase, Sensors, WatchdogSettings,
    SENSOR_JOINT_MARGIN_RAD, SENSOR_MAX_FORCE_N, SENSOR_MAX_RATE, TABLE8_TORQUE_MAX_NM,
};
use exo_control::motion::{Domain, Knot, Motion};
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};

const MOTIONS: [&str; 2] = ["trajectories/chair_to_stand.mcap", "trajectories/chair_to_crouch_to_stand.mcap"];
/// The stages in the order a replay meets them.
const STAGES: [Phase; 4] = [Phase::Sitting, Phase::Stand1, Phase::Stand2, Phase::Stopping];
/// Perturbation sizes of the near strategy (rad or m; qdot ten times, t the same in s).
const SCALES: [f64; 5] = [0.0, 1e-6, 1e-3, 1e-2, 1e-1];
/// The controller's tick, s.
const TICK: f64 = 1e-3;
/// Replacement values of the hostile strategy.
const HOSTILE: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    1e300,
    -1e300,
    1e9,
    -1e9,
    SENSOR_MAX_FORCE_N * 1.0001,
    -SENSOR_MAX_FORCE_N * 1.0001,
    5e-324,
    -0.0,
    -1.0,
    -100.0,
    -5000.0,
];
/// Default cases per strategy (a few seconds in all with `cargo test`).
const DEFAULT_CASES: u32 = 1000;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

// ---------------------------------------------------------------------------------------------
// The nominal motions and the pool of controllers.

/// One nominal tick: the knot's state and its sensor readings.
struct Nominal {
    t: f64,
    q: [f64; 18],
    qdot: [f64; 18],
    feet: [[f64; 4]; 2],
    /// The chair's Fz (0 when standing).
    chair: f64,
    /// Index in [`STAGES`] of the stage the replay was in after this tick.
    stage: usize,
}

/// A motion, its nominal ticks and one controller per stage.
struct Bench {
    model: Model,
    motion: Motion,
    settings: ControllerSettings,
    nominal: Vec<Nominal>,
    /// The first nominal tick in each stage.
    stage_start: [usize; 4],
    slots: [Option<Controller>; 4],
    joint_limits: [(f64, f64); 12],
    t_span: (f64, f64),
    rebuilds: usize,
}

/// The offsets (x, y) of a sole's corner sensors in sole axes, [`Sensors::foot_forces`] order.
fn corners(model: &Model, side: &str) -> [(f64, f64); 4] {
    let sole = model.frame(model.frame_id(&format!("{side}_sole")).expect("sole")).expect("sole frame");
    let to_sole = sole.placement.inverse();
    let mut out = [(0.0, 0.0); 4];
    for (o, c) in out.iter_mut().zip(["fl", "fr", "rl", "rr"]) {
        let f = model.frame(model.frame_id(&format!("{side}_sole_{c}")).expect("corner")).expect("corner frame");
        assert_eq!(f.parent, sole.parent, "{side}_sole_{c} is on the sole's body");
        let p = to_sole.act_point(&f.placement.translation);
        *o = (p.x, p.y);
    }
    out
}

/// Splits a foot's Fz, Mx, My (at the sole centre; sole axes taken as world axes, the soles
/// being flat at the knots) to its four corners: the plane fit f_i = Fz/4 + y_i Mx / sum(y^2)
/// - x_i My / sum(x^2) of a rectangular sole (x_i, y_i centred).
fn split(corners: &[(f64, f64); 4], fz: f64, mx: f64, my: f64) -> [f64; 4] {
    let sxx: f64 = corners.iter().map(|c| c.0 * c.0).sum();
    let syy: f64 = corners.iter().map(|c| c.1 * c.1).sum();
    corners.map(|(x, y)| fz / 4.0 + y * mx / syy - x * my / sxx)
}

impl Bench {
    fn new(file: &str, settings: ControllerSettings) -> Bench {
        let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
        let motion = Motion::load(repo(file)).expect("motion");
        motion.check_urdf(repo("assets/urdf/exo_nominal.urdf")).expect("the motion's model");
        let soles = [corners(&model, "r"), corners(&model, "l")];
        let mut nominal = Vec::new();
        for (i, d) in motion.domains.iter().enumerate() {
            // A domain's first knot repeats the previous one's last: it is fed once.
            for k in d.knots.iter().skip(usize::from(i > 0)) {
                nominal.push(nominal_tick(d, k, &soles));
            }
        }
        let mut joint_limits = [(0.0, 0.0); 12];
        for (j, l) in joint_limits.iter_mut().enumerate() {
            let lim = model.limits(6 + j).expect("joint limits");
            *l = (lim.lower, lim.upper);
        }
        let t_span = (nominal.first().expect("knots").t, nominal.last().expect("knots").t);
        let mut bench = Bench {
            model,
            motion,
            settings,
            nominal,
            stage_start: [0; 4],
            slots: [None, None, None, None],
            joint_limits,
            t_span,
            rebuilds: 0,
        };
        // The replay: which stage each nominal tick is in.
        let mut ctrl =
            Controller::new(&bench.model, &bench.motion.plan().expect("plan"), &settings).expect("controller");
        let mut seen = [false; 4];
        for (n, k) in bench.nominal.iter_mut().enumerate() {
            let c = ctrl.step(&k.sensors(), k.t).unwrap_or_else(|e| panic!("{file}: nominal t {}: {e}", k.t));
            k.stage = STAGES.iter().position(|p| *p == c.phase).expect("stage");
            if !seen[k.stage] {
                seen[k.stage] = true;
                bench.stage_start[k.stage] = n;
            }
        }
        assert_eq!(seen, [true; 4], "{file}: the replay meets every stage");
        bench
    }

    /// The controller of stage `s`, in that stage (rebuilt by a replay if a case moved it on).
    fn controller(&mut self, s: usize) -> &mut Controller {
        let fresh = self.slots[s].as_ref().is_none_or(|c| c.phase() != STAGES[s]);
        if fresh {
            self.rebuilds += 1;
            let mut ctrl =
                Controller::new(&self.model, &self.motion.plan().expect("plan"), &self.settings).expect("controller");
            for k in &self.nominal[..=self.stage_start[s]] {
                ctrl.step(&k.sensors(), k.t).expect("nominal replay");
            }
            assert_eq!(ctrl.phase(), STAGES[s], "the replay reaches stage {s}");
            self.slots[s] = Some(ctrl);
        }
        self.slots[s].as_mut().expect("built above")
    }

    /// Drops the controller of stage `s` (after a failed case: its history is suspect).
    fn discard(&mut self, s: usize) {
        self.slots[s] = None;
    }
}

fn nominal_tick(d: &Domain, k: &Knot, soles: &[[(f64, f64); 4]; 2]) -> Nominal {
    let w = &k.wrench;
    let feet = [split(&soles[0], w[2], w[3], w[4]), split(&soles[1], w[8], w[9], w[10])];
    let chair = if d.wrench_len() == 15 { w[14] } else { 0.0 };
    Nominal { t: k.t, q: k.q, qdot: k.qdot, feet, chair, stage: 0 }
}

impl Nominal {
    fn sensors(&self) -> Sensors {
        Sensors { q: self.q, qdot: self.qdot, foot_forces: self.feet, seat_force: Some(self.chair), stamp: self.t }
    }
}

// ---------------------------------------------------------------------------------------------
// Strategies.

/// A state near a nominal knot (see the module docs); the noise arrays are in [-1, 1].
#[derive(Debug, Clone)]
struct NearDraw {
    scale: usize,
    dq: [f64; 18],
    dqdot: [f64; 18],
    /// 0: the knot's corner split, perturbed; 1: random corners in [0, 1500] N.
    force_mode: usize,
    df: [f64; 8],
    /// 0: the chair's Fz, perturbed; 1: no seat sensor; 2: random in [0, 1500] N.
    seat_mode: usize,
    dseat: f64,
    dt: f64,
}

/// A state far from the motions; the draws are in [-1, 1].
#[derive(Debug, Clone)]
struct FarDraw {
    q: [f64; 18],
    joints_in_range: bool,
    qdot: [f64; 18],
    forces: [f64; 8],
    seat: Option<f64>,
    t: f64,
}

#[derive(Debug, Clone)]
enum Draw {
    Near(NearDraw),
    Far(FarDraw),
}

/// Replaces a field of the state: `field` 0..18 q, 18..36 qdot, 36..44 the foot forces, 44 the
/// seat, 45 t; `value` indexes [`HOSTILE`], or for t past its end runs the clock backwards.
#[derive(Debug, Clone, Copy)]
struct Corruption {
    field: usize,
    value: usize,
}

#[derive(Debug, Clone)]
struct Tick {
    base: Draw,
    corruptions: Vec<Corruption>,
}

#[derive(Debug, Clone)]
struct Case {
    bench: usize,
    knot: Index,
    /// The stage of a far case's controller (near cases take their knot's).
    slot: Index,
    ticks: Vec<Tick>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Near,
    Far,
    Hostile,
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::Near => "near",
            Kind::Far => "far",
            Kind::Hostile => "hostile",
        })
    }
}

fn unit() -> std::ops::RangeInclusive<f64> {
    -1.0..=1.0
}

fn near_draw() -> impl Strategy<Value = NearDraw> {
    (
        0..SCALES.len(),
        prop::array::uniform18(unit()),
        prop::array::uniform18(unit()),
        0..2usize,
        prop::array::uniform8(unit()),
        0..3usize,
        unit(),
        unit(),
    )
        .prop_map(|(scale, dq, dqdot, force_mode, df, seat_mode, dseat, dt)| NearDraw {
            scale,
            dq,
            dqdot,
            force_mode,
            df,
            seat_mode,
            dseat,
            dt,
        })
}

fn far_draw() -> impl Strategy<Value = FarDraw> {
    (
        prop::array::uniform18(unit()),
        any::<bool>(),
        prop::array::uniform18(unit()),
        prop::array::uniform8(unit()),
        prop::option::of(unit()),
        unit(),
    )
        .prop_map(|(q, joints_in_range, qdot, forces, seat, t)| FarDraw {
            q,
            joints_in_range,
            qdot,
            forces,
            seat,
            t,
        })
}

fn corruption() -> impl Strategy<Value = Corruption> {
    (0..46usize, 0..HOSTILE.len() + 1).prop_map(|(field, value)| Corruption { field, value })
}

fn case(strategy: Kind, benches: usize) -> BoxedStrategy<Case> {
    let tick = match strategy {
        Kind::Near => near_draw().prop_map(|d| Tick { base: Draw::Near(d), corruptions: Vec::new() }).boxed(),
        Kind::Far => far_draw().prop_map(|d| Tick { base: Draw::Far(d), corruptions: Vec::new() }).boxed(),
        Kind::Hostile => (
            prop_oneof![near_draw().prop_map(Draw::Near), far_draw().prop_map(Draw::Far)],
            prop::collection::vec(corruption(), 1..=3),
        )
            .prop_map(|(base, corruptions)| Tick { base, corruptions })
            .boxed(),
    };
    (0..benches, any::<Index>(), any::<Index>(), prop::collection::vec(tick, 1..=4))
        .prop_map(|(bench, knot, slot, ticks)| Case { bench, knot, slot, ticks })
        .boxed()
}

/// The sensors and time of tick `j` of a case.
fn realise(bench: &Bench, k: &Nominal, j: usize, tick: &Tick) -> (Sensors, f64) {
    let tj = j as f64 * TICK;
    let (mut s, mut t) = match &tick.base {
        Draw::Near(d) => {
            let h = SCALES[d.scale];
            let mut s = k.sensors();
            for i in 0..18 {
                s.q[i] += h * d.dq[i];
                s.qdot[i] += 10.0 * h * d.dqdot[i];
            }
            for (i, f) in s.foot_forces.as_flattened_mut().iter_mut().enumerate() {
                *f = match d.force_mode {
                    0 => *f * (1.0 + h * d.df[i]) + 10.0 * h * d.df[i],
                    _ => 750.0 * (1.0 + d.df[i]),
                };
            }
            s.seat_force = match d.seat_mode {
                0 => Some(k.chair * (1.0 + h * d.dseat) + 10.0 * h * d.dseat),
                1 => None,
                _ => Some(750.0 * (1.0 + d.dseat)),
            };
            (s, k.t + tj + h * d.dt)
        }
        Draw::Far(d) => {
            let mut q = d.q.map(|r| std::f64::consts::PI * r);
            if d.joints_in_range {
                for (j, &(lo, hi)) in bench.joint_limits.iter().enumerate() {
                    let m = SENSOR_JOINT_MARGIN_RAD;
                    q[6 + j] = lo - m + (hi - lo + 2.0 * m) * 0.5 * (d.q[6 + j] + 1.0);
                }
            }
            let f = d.forces.map(|r| 5000.0 * r);
            let s = Sensors {
                q,
                qdot: d.qdot.map(|r| 20.0 * r),
                foot_forces: [[f[0], f[1], f[2], f[3]], [f[4], f[5], f[6], f[7]]],
                seat_force: d.seat.map(|r| 5000.0 * r),
                stamp: 0.0,
            };
            let (t0, t1) = bench.t_span;
            (s, t0 - 0.5 + (t1 - t0 + 1.0) * 0.5 * (d.t + 1.0) + tj)
        }
    };
    s.stamp = t;
    for c in &tick.corruptions {
        let backwards = c.value == HOSTILE.len();
        let v = HOSTILE.get(c.value).copied().unwrap_or(-1.0);
        match c.field {
            f @ 0..18 => s.q[f] = v,
            f @ 18..36 => s.qdot[f - 18] = v,
            f @ 36..44 => s.foot_forces.as_flattened_mut()[f - 36] = v,
            44 => s.seat_force = Some(v),
            _ if backwards => t -= 2.0 * tj + 1.0,
            _ => t = v,
        }
    }
    (s, t)
}

// ---------------------------------------------------------------------------------------------
// The properties.

/// Whether the supervisor must refuse these sensors (its documented checks, restated).
fn must_refuse(bench: &Bench, s: &Sensors, t: f64) -> bool {
    let finite = t.is_finite()
        && s.q
            .iter()
            .chain(&s.qdot)
            .chain(s.foot_forces.as_flattened())
            .chain(s.seat_force.as_ref())
            .all(|v| v.is_finite());
    if !finite {
        return true;
    }
    let m = SENSOR_JOINT_MARGIN_RAD;
    let joint_out =
        bench.joint_limits.iter().enumerate().any(|(j, &(lo, hi))| s.q[6 + j] < lo - m || s.q[6 + j] > hi + m);
    let rate_out = s.qdot.iter().any(|v| v.abs() > SENSOR_MAX_RATE);
    let force_out =
        s.foot_forces.as_flattened().iter().chain(s.seat_force.as_ref()).any(|v| v.abs() > SENSOR_MAX_FORCE_N);
    joint_out || rate_out || force_out
}

/// What the figures count.
#[derive(Debug, Default)]
struct Stats {
    cases: u64,
    states: u64,
    ok: u64,
    refused: u64,
    /// Errors on sensors the checks accept, by kind.
    model_failures: BTreeMap<String, u64>,
    fallbacks: BTreeMap<&'static str, u64>,
    phases: BTreeMap<&'static str, u64>,
    max_u_ratio: f64,
}

impl Stats {
    fn merge(&mut self, o: &Stats) {
        self.cases += o.cases;
        self.states += o.states;
        self.ok += o.ok;
        self.refused += o.refused;
        for (k, v) in &o.model_failures {
            *self.model_failures.entry(k.clone()).or_default() += v;
        }
        for (k, v) in &o.fallbacks {
            *self.fallbacks.entry(k).or_default() += v;
        }
        for (k, v) in &o.phases {
            *self.phases.entry(k).or_default() += v;
        }
        self.max_u_ratio = self.max_u_ratio.max(o.max_u_ratio);
    }
}

/// The name of an error kind (its variant).
fn kind(e: &ControlError) -> String {
    let s = format!("{e:?}");
    s.split([' ', '(', '{']).next().unwrap_or("?").to_owned()
}

/// The command's own invariants: finite, within the bounds, a finite zeta.
fn check_command(c: &Command, bounds: &[f64; 12], what: &str) -> Result<f64, TestCaseError> {
    let mut ratio = 0.0f64;
    for (i, (u, m)) in c.u.iter().zip(bounds).enumerate() {
        prop_assert!(u.is_finite() && u.abs() <= *m, "{what}: u[{i}] = {u} (bound {m}); {c:?}");
        ratio = ratio.max(u.abs() / m);
    }
    prop_assert!(c.zeta.iter().all(|z| z.is_finite()), "{what}: zeta {:?}", c.zeta);
    prop_assert!(c.t.is_finite(), "{what}: t {}", c.t);
    Ok(ratio)
}

/// One tick through `step`, every property checked.
fn check_tick(
    ctrl: &mut Controller,
    bench: &Bench,
    s: &Sensors,
    t: f64,
    stats: &mut Stats,
) -> Result<(), TestCaseError> {
    let bounds = bench.settings.domain.torque_max_nm;
    let prev = *ctrl.command();
    let prev_stage = STAGES.iter().position(|p| *p == ctrl.phase());
    let refuse = must_refuse(bench, s, t);
    let result = ctrl.step(s, t).copied();
    let c = *ctrl.command();
    stats.states += 1;
    stats.max_u_ratio = stats.max_u_ratio.max(check_command(&c, &bounds, "command")?);
    let stage = STAGES.iter().position(|p| *p == ctrl.phase());
    // Only an abort's descent goes back (to the seat).
    let descent = c.abort.is_some_and(|a| a.mode == AbortMode::Descent);
    prop_assert!(stage >= prev_stage || descent, "the stage went back: {prev_stage:?} -> {stage:?}");
    // While aborted, a failed force sensor is worked around: Ok, the fault reported.
    let worked_around = c.abort.is_some()
        && matches!(
            c.fault,
            Some(
                ControlError::NonFinite { arg: "foot_forces" | "seat_force", .. }
                    | ControlError::SensorOutOfRange { arg: "foot_forces", .. }
            )
        );
    match result {
        Ok(r) => {
            prop_assert!(!refuse || worked_around, "sensors the checks must refuse were accepted: {s:?} t {t}");
            // (Not `==`: t_bez is NaN while stopping, the ZMP NaN without a solution.)
            let same =
                (r.t, r.u, r.zeta, r.phase, r.fallback, r.status) == (c.t, c.u, c.zeta, c.phase, c.fallback, c.status);
            prop_assert!(same, "the returned command is the held one");
            prop_assert!((c.fault.is_none() || worked_around) && c.t == t, "{c:?}");
            stats.ok += 1;
            *stats.fallbacks.entry(c.fallback.name()).or_default() += 1;
            *stats.phases.entry(c.phase.name()).or_default() += 1;
        }
        Err(e) => {
            let sensor_fault = matches!(e, ControlError::NonFinite { .. } | ControlError::SensorOutOfRange { .. });
            // Aborted, a frame refused for its forces alone runs the law on its state: a model
            // failure there is one of an accepted state.
            if refuse && (sensor_fault || c.abort.is_none()) {
                prop_assert!(sensor_fault, "refused sensors gave {e:?}");
                stats.refused += 1;
            } else {
                // A failure of the model terms at an accepted state: documented on `step`.
                prop_assert!(
                    matches!(
                        e,
                        ControlError::NotPositiveDefinite { .. }
                            | ControlError::Dynamics(_)
                            | ControlError::Outputs(_)
                            | ControlError::Qp(_)
                    ),
                    "accepted sensors gave {e:?}: {s:?} t {t}"
                );
                *stats.model_failures.entry(kind(&e)).or_default() += 1;
            }
            // (Debug, not `==`: the error may carry the NaN it found.)
            prop_assert_eq!(format!("{:?}", c.fault), format!("{:?}", Some(e)), "the fault is recorded");
            prop_assert_eq!(c.fallback, Fallback::Hold, "the safe command holds");
            prop_assert_eq!(c.u, prev.u, "the safe command is the last torques (within the bounds already)");
            if t.is_finite() {
                prop_assert_eq!(c.t, t);
            }
        }
    }
    Ok(())
}

fn run_case(benches: &mut [Bench], strategy: Kind, case: &Case, stats: &mut Stats) -> Result<(), TestCaseError> {
    let bench = &mut benches[case.bench];
    let k = case.knot.index(bench.nominal.len());
    let slot = match strategy {
        Kind::Near => bench.nominal[k].stage,
        _ => case.slot.index(STAGES.len()),
    };
    // Take the controller out so that the bench can be read while it steps.
    bench.controller(slot);
    let mut ctrl = bench.slots[slot].take().expect("built");
    let mut result = Ok(());
    for (j, tick) in case.ticks.iter().enumerate() {
        let (s, t) = realise(bench, &bench.nominal[k], j, tick);
        result = check_tick(&mut ctrl, bench, &s, t, stats);
        if result.is_err() {
            break;
        }
    }
    stats.cases += 1;
    bench.slots[slot] = Some(ctrl);
    if result.is_err() {
        bench.discard(slot);
    }
    result
}

/// Runs `cases` cases of `strategy` (seeded by `seed`) on fresh benches; panics on a failure
/// with the shrunk case.
fn run(strategy: Kind, cases: u32, seed: u8, settings: ControllerSettings) -> (Stats, usize) {
    let benches: Vec<Bench> = MOTIONS.iter().map(|f| Bench::new(f, settings)).collect();
    let config = Config { cases, failure_persistence: None, max_shrink_iters: 256, ..Config::default() };
    let mut seed_bytes = [0u8; 32];
    seed_bytes[0] = seed;
    seed_bytes[1] = strategy as u8;
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let cell = std::cell::RefCell::new((benches, Stats::default()));
    let outcome = runner.run(&case(strategy, MOTIONS.len()), |c| {
        let mut guard = cell.borrow_mut();
        let (benches, stats) = &mut *guard;
        run_case(benches, strategy, &c, stats)
    });
    let (benches, mut stats) = cell.into_inner();
    match outcome {
        Ok(()) => {}
        Err(TestError::Fail(why, case)) => panic!("{strategy}: {why}\nminimal failing case: {case:#?}"),
        Err(TestError::Abort(why)) => panic!("{strategy}: aborted: {why}"),
    }
    // Shrinking re-runs cases: count only the accepted run's (equal without a failure).
    stats.cases = stats.cases.min(u64::from(cases));
    let rebuilds = benches.iter().map(|b| b.rebuilds).sum();
    (stats, rebuilds)
}

fn default_cases() -> u32 {
    std::env::var("EXO_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(DEFAULT_CASES)
}

fn report(strategy: Kind, stats: &Stats, rebuilds: usize, secs: f64) {
    println!(
        "{strategy}: {} cases, {} states ({} ok, {} refused, model failures {:?}), fallbacks {:?}, phases {:?}, \
         max |u|/bound {:.3}, {rebuilds} controller rebuilds, {secs:.1} s",
        stats.cases,
        stats.states,
        stats.ok,
        stats.refused,
        stats.model_failures,
        stats.fallbacks,
        stats.phases,
        stats.max_u_ratio
    );
}

/// The default settings without the watchdog (module docs).
fn settings() -> ControllerSettings {
    ControllerSettings {
        watchdog: WatchdogSettings { enabled: false, ..WatchdogSettings::default() },
        ..Default::default()
    }
}

fn property(strategy: Kind) {
    let start = Instant::now();
    let settings = settings();
    assert_eq!(settings.domain.torque_max_nm, TABLE8_TORQUE_MAX_NM);
    let (stats, rebuilds) = run(strategy, default_cases(), 1, settings);
    report(strategy, &stats, rebuilds, start.elapsed().as_secs_f64());
    assert!(stats.states >= stats.cases);
}

#[test]
fn near_nominal_states_give_finite_bounded_torques() {
    property(Kind::Near);
}

#[test]
fn far_states_give_finite_bounded_torques() {
    property(Kind::Far);
}

#[test]
fn hostile_states_give_a_typed_error_and_the_safe_command() {
    property(Kind::Hostile);
}

/// More than 10^6 states: 2/5 near, 3/10 far, 3/10 hostile (2.5 ticks a case on average),
/// sharded over the machine's threads.
#[test]
#[ignore = "about 10^6 states: run in release with --ignored (figures in docs/reliability.md)"]
fn a_million_states() {
    let plan: [(Kind, u32); 3] = [(Kind::Near, 170_000), (Kind::Far, 125_000), (Kind::Hostile, 125_000)];
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get()).max(1);
    let start = Instant::now();
    let mut jobs = Vec::new();
    for (strategy, cases) in plan {
        let shards = threads as u32;
        for shard in 0..shards {
            let n = cases / shards + u32::from(shard < cases % shards);
            jobs.push((strategy, n, 100 + shard as u8));
        }
    }
    let queue = std::sync::Mutex::new(jobs);
    let results: Vec<(Kind, Stats, usize, f64)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        // (Not in the `while let`: its guard would hold the lock for the body.)
                        let job = queue.lock().expect("queue").pop();
                        let Some((strategy, n, seed)) = job else { break };
                        let t0 = Instant::now();
                        let (stats, rebuilds) = run(strategy, n, seed, settings());
                        out.push((strategy, stats, rebuilds, t0.elapsed().as_secs_f64()));
                    }
                    out
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().expect("worker")).collect()
    });
    let mut by: BTreeMap<Kind, (Stats, usize, f64)> = BTreeMap::new();
    for (strategy, stats, rebuilds, secs) in &results {
        let e = by.entry(*strategy).or_default();
        e.0.merge(stats);
        e.1 += rebuilds;
        e.2 += secs;
    }
    let mut total = Stats::default();
    for (strategy, (stats, rebuilds, secs)) in &by {
        report(*strategy, stats, *rebuilds, *secs);
        total.merge(stats);
    }
    println!(
        "total: {} cases, {} states on {threads} threads, {:.1} s wall",
        total.cases,
        total.states,
        start.elapsed().as_secs_f64()
    );
    assert!(total.states >= 1_000_000, "only {} states", total.states);
}

#[test]
fn the_corner_split_reproduces_the_foot_wrench() {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    for side in ["r", "l"] {
        let c = corners(&model, side);
        let f = split(&c, 400.0, 3.0, -5.0);
        let fz: f64 = f.iter().sum();
        let mx: f64 = f.iter().zip(&c).map(|(f, c)| f * c.1).sum();
        let my: f64 = f.iter().zip(&c).map(|(f, c)| -f * c.0).sum();
        let got = Vector3::new(fz, mx, my);
        assert!((got - Vector3::new(400.0, 3.0, -5.0)).norm() < 1e-9, "{side}: {got:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Regressions found by the properties.

/// Regression (hostile, shrunk to one tick: the crouch motion, a nominal knot, q[0] = f64::MAX):
/// a stage switch re-anchors the new stage's Bezier on the measured state, and when that failed
/// (the outputs not finite at an absurd but finite base position the checks accept) `step`
/// returned the error without making the command the safe one. The very first tick's start was
/// the same.
#[test]
fn a_failed_stage_start_gives_the_safe_command() {
    for file in MOTIONS {
        let bench = Bench::new(file, ControllerSettings::default());
        // The first tick.
        let mut ctrl =
            Controller::new(&bench.model, &bench.motion.plan().expect("plan"), &bench.settings).expect("controller");
        let k = &bench.nominal[0];
        let mut bad = k.sensors();
        bad.q[0] = f64::MAX;
        let e = ctrl.step(&bad, k.t).expect_err("an absurd base position");
        let c = ctrl.command();
        assert_eq!(format!("{:?}", c.fault), format!("{:?}", Some(e)), "{file}: first tick");
        assert_eq!((c.fallback, c.u), (Fallback::Hold, [0.0; 12]), "{file}: first tick");
        // Every stage switch of the replay.
        let mut switches = 0;
        for n in 1..bench.nominal.len() {
            let (before, k) = (&bench.nominal[n - 1], &bench.nominal[n]);
            if before.stage == k.stage {
                continue;
            }
            switches += 1;
            let mut ctrl = Controller::new(&bench.model, &bench.motion.plan().expect("plan"), &bench.settings)
                .expect("controller");
            for p in &bench.nominal[..n] {
                ctrl.step(&p.sensors(), p.t).expect("nominal replay");
            }
            let prev = *ctrl.command();
            let mut bad = k.sensors();
            bad.q[0] = f64::MAX;
            let e = ctrl.step(&bad, k.t).expect_err("an absurd base position");
            let c = *ctrl.command();
            assert_eq!(format!("{:?}", c.fault), format!("{:?}", Some(e)), "{file} t {}", k.t);
            assert_eq!((c.fallback, c.u), (Fallback::Hold, prev.u), "{file} t {}", k.t);
            check_command(&c, &TABLE8_TORQUE_MAX_NM, file).expect("the safe command");
            // The next good tick switches as the replay did.
            let c = *ctrl.step(&k.sensors(), k.t + TICK).expect("good again");
            assert_eq!((c.phase, c.fault), (STAGES[k.stage], None), "{file} t {}", k.t);
        }
        assert_eq!(switches, 3, "{file}");
    }
}
