//! What a run records: one [`Sample`] a tick and the finished [`Run`].

use std::path::PathBuf;

use exo_control::controller::{Abort, Fallback, Phase, Sensors};
use exo_control::qp::QpStatus;
use exo_control::sensing::RawFrame;
use exo_control::Motion;

use crate::plan::LibraryPlan;
use crate::plants::{ContactSet, PlantKind, Slip, Violations, GAMMA_LEN};
use crate::scenario::Scenario;

/// One tick of a run, at its end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// The controller's stage during the tick.
    pub phase: Phase,
    /// The motion domain tracked (the number of domains while stopping).
    pub domain: usize,
    /// t_bez of the tracked domain (NaN while stopping).
    pub t_bez: f64,
    /// Positions and rates (18 each).
    pub q: [f64; 18],
    /// Rates.
    pub qdot: [f64; 18],
    /// Accelerations under the held inputs.
    pub qddot: [f64; 18],
    /// Commanded torques, N m.
    pub u: [f64; 12],
    /// Torques the motors delivered, N m (deficiency applied; spasticity not included).
    pub u_applied: [f64; 12],
    /// The user force the controller's QP expected, torso axes, N.
    pub zeta_expected: [f64; 3],
    /// The user force applied, torso axes, N.
    pub zeta_applied: [f64; 3],
    /// The plant's contacts.
    pub contacts: ContactSet,
    /// The plant's contact wrenches (Gamma order, world axes; the chair's zero when standing).
    pub gamma: [f64; GAMMA_LEN],
    /// The ZMP of the plant's wrenches and the applied user force, world x, y, m.
    pub zmp: [f64; 2],
    /// Centre of mass, world, m.
    pub com: [f64; 3],
    /// How far each foot's centre of pressure (its own wrench's, sole axes) lies outside its
    /// sole rectangle, m (right, left; 0 inside or unloaded). A rigid foot on the ground
    /// cannot have it outside: the ideal plant's bilateral feet then pull, rapier's feet roll.
    pub foot_cop_outside_m: [f64; 2],
    /// Tracking errors (ny entries, zero-padded).
    pub y: [f64; 6],
    /// Number of outputs of the stage.
    pub ny: usize,
    /// The QP's status.
    pub status: QpStatus,
    /// Its iterations.
    pub iterations: u32,
    /// The controller's fallback.
    pub fallback: Fallback,
    /// A sensor fault the controller reported.
    pub fault: bool,
    /// The controller's abort, from the tick it began on.
    pub abort: Option<Abort>,
    /// What the controller read this tick and when it was stepped: replaying these into a
    /// fresh controller of the run's motion and settings repeats its commands.
    pub input: ControllerInput,
}

/// One tick's input of [`exo_control::controller::Controller::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerInput {
    /// The `t` it was stepped at (the tick's start), s.
    pub t: f64,
    /// The frame it read.
    pub sensors: Sensors,
    /// The raw sensor frame `sensors` was formed from (with latency, the same tick's).
    pub raw: RawFrame,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    /// What was simulated.
    pub scenario: Scenario,
    /// The motion file's content.
    pub motion: Motion,
    /// The plant's URDF.
    pub plant_urdf: PathBuf,
    /// The chair height, m.
    pub chair_height: f64,
    /// The samples, one a tick.
    pub samples: Vec<Sample>,
    /// When the plant's chair contact ended (eq. 6), s.
    pub lift_off: Option<f64>,
    /// Which plant ran.
    pub plant_kind: PlantKind,
    /// The ideal plant's own violation record (every substep sample; empty on rapier).
    pub violations: Violations,
    /// How far the rapier plant's contacts slid (`None` on the ideal plant).
    pub slip: Option<Slip>,
    /// The largest contact drift (ideal) or penetration (rapier) seen at a tick's end, m.
    pub max_drift_m: f64,
    /// Wall time of the loop, s.
    pub wall_s: f64,
    /// Simulated time, s.
    pub sim_s: f64,
    /// Why the run stopped before its duration: the plant's dynamics failed mid-run (a state
    /// that diverged, e.g. a singular mass matrix after a collapse). The run up to there is
    /// kept and judged; `None`: it ran to the end.
    pub stopped: Option<String>,
    /// The first fault the controller reported: `at t = ... s: message`.
    pub first_fault: Option<String>,
    /// How the controller's motion came from the library (`None`: a pinned motion file).
    pub plan: Option<LibraryPlan>,
}
