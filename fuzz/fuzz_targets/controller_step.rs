//! Sensor frames to `Controller::step`: whatever the readings and the clock, `step` does not
//! panic and the command (`Controller::command`, after an `Ok` or an `Err`) has finite torques
//! within the settings' bounds (|u_i| <= `torque_max_nm[i]`) and a finite user force.
//!
//! The input is a sequence of ticks of [`TICK_BYTES`] bytes each (a shorter tail is ignored):
//! one flag byte (bit 0: a seat sensor is fitted), then little-endian f64 bit patterns, so that
//! NaN, infinities, subnormals and huge values all occur: t, the frame's stamp, q (18), qdot
//! (18), the foot forces (right then left, four corners each) and the seat force.
//!
//! The controller (nominal model, `trajectories/chair_to_stand.mcap`, default settings) is not
//! `Clone` and costs about 1 ms to build, several times an input's ticks, so one is kept across
//! inputs. It is rebuilt once it has reached `Phase::Stopping`, and every [`REBUILD_EVERY`]
//! inputs: the watchdog remembers the newest stamp it has seen, so one frame stamped far ahead
//! would otherwise make it refuse every later input (in a 120 s run that halved the coverage).
//! A rebuild after every refused input costs too much: most inputs end refused, and a build
//! takes about 15 ms under AddressSanitizer. A finding may therefore depend on the inputs run
//! before it; with `EXO_FUZZ_FRESH_CONTROLLER` set, every input gets a new controller (slower,
//! but an artifact then reproduces on its own).
#![no_main]

use std::cell::RefCell;
use std::sync::OnceLock;

use exo_control::controller::{Controller, ControllerSettings, Phase, Sensors};
use exo_control::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use libfuzzer_sys::fuzz_target;

/// Inputs a controller runs before it is rebuilt (see the module docs).
const REBUILD_EVERY: u32 = 64;

/// f64 fields of a tick: t, stamp, q, qdot, foot forces, seat.
const FIELDS: usize = 2 + 18 + 18 + 8 + 1;
/// Bytes of a tick: the flag byte and the fields.
const TICK_BYTES: usize = 1 + 8 * FIELDS;

struct IdealPlant {
    model: Model,
    motion: Motion,
    settings: ControllerSettings,
}

fn plant() -> &'static IdealPlant {
    static PLANT: OnceLock<IdealPlant> = OnceLock::new();
    PLANT.get_or_init(|| {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
        let model = Model::from_urdf_file(format!("{root}/assets/urdf/exo_nominal.urdf"), Base::Floating)
            .expect("the nominal model loads");
        let motion = Motion::load(format!("{root}/trajectories/chair_to_stand.mcap")).expect("the motion loads");
        IdealPlant { model, motion, settings: ControllerSettings::default() }
    })
}

fn controller() -> Controller {
    let p = plant();
    Controller::new(&p.model, &p.motion.plan().expect("plan"), &p.settings).expect("the nominal controller builds")
}

/// Whether every input gets a new controller (`EXO_FUZZ_FRESH_CONTROLLER`).
fn fresh() -> bool {
    static FRESH: OnceLock<bool> = OnceLock::new();
    *FRESH.get_or_init(|| std::env::var_os("EXO_FUZZ_FRESH_CONTROLLER").is_some())
}

thread_local! {
    /// The controller kept across inputs, and the inputs it has run.
    static CONTROLLER: RefCell<Option<(Controller, u32)>> = const { RefCell::new(None) };
}

/// One tick's sensors and time from its bytes (`chunk.len() == TICK_BYTES`).
fn tick(chunk: &[u8]) -> (Sensors, f64) {
    let (flag, rest) = chunk.split_first().expect("a tick has a flag byte");
    let mut x = rest.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")));
    let mut next = || x.next().expect("a tick has all its fields");
    let t = next();
    let stamp = next();
    let q = std::array::from_fn(|_| next());
    let qdot = std::array::from_fn(|_| next());
    let foot_forces = std::array::from_fn(|_| std::array::from_fn(|_| next()));
    let seat = next();
    let sensors = Sensors { q, qdot, foot_forces, seat_force: (flag & 1 == 1).then_some(seat), stamp };
    (sensors, t)
}

fuzz_target!(|bytes: &[u8]| {
    let bounds = plant().settings.domain.torque_max_nm;
    CONTROLLER.with(|cell| {
        let mut slot = cell.borrow_mut();
        if fresh() || slot.as_ref().is_none_or(|(c, inputs)| *inputs >= REBUILD_EVERY || c.phase() == Phase::Stopping) {
            *slot = Some((controller(), 0));
        }
        let (ctrl, inputs) = slot.as_mut().expect("built above");
        *inputs += 1;
        for (k, chunk) in bytes.chunks_exact(TICK_BYTES).enumerate() {
            let (sensors, t) = tick(chunk);
            let result = ctrl.step(&sensors, t).map(|_| ()).map_err(|e| e.to_string());
            let c = ctrl.command();
            for (i, (&u, &bound)) in c.u.iter().zip(&bounds).enumerate() {
                assert!(
                    u.is_finite() && u.abs() <= bound,
                    "tick {k}: u[{i}] = {u} is not finite within +-{bound} ({:?}, step: {result:?})",
                    c.phase
                );
            }
            assert!(c.zeta.iter().all(|z| z.is_finite()), "tick {k}: zeta {:?} is not finite", c.zeta);
        }
    });
});
