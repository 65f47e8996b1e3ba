//! What the closed loop needs of a plant ([`LoopPlant`]): its output at the start of a tick
//! (the state and what the sensors read, [`PlantOutput`]), one tick under held inputs and what
//! that tick leaves ([`TickEnd`]), and the run's contact records.

use exo_dynamics::EXO_NQ;
use nalgebra::Vector3;
use serde::Serialize;

use crate::plants::error::PlantError;
use crate::plants::inputs::Inputs;
use crate::plants::kind::PlantKind;
use crate::plants::readings::Readings;
use crate::plants::violations::Violations;
use crate::plants::wrenches::{ContactSet, GAMMA_LEN};

/// How far the rapier plant's contacts slid and how often they gave way over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Slip {
    /// Horizontal distance each contact slid while touching, m: right foot, left foot, seat.
    pub distance_m: [f64; 3],
    /// How often each foot lost the ground after touching it (a lift-off): right, left.
    pub foot_lift_offs: [usize; 2],
    /// Of those, lift-offs while the seat touched (the person's weight on it, at the tick's
    /// start or end): right, left.
    pub seated_lift_offs: [usize; 2],
    /// Ticks at whose end a sole was tilted past the roll threshold: right, left.
    pub foot_rolls: [usize; 2],
    /// The deepest contact penetration seen at a tick's end, m.
    pub max_penetration_m: f64,
}

/// The plant's output at one instant: its state (what an ideal state estimator gives) and what
/// its sensors read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutput {
    /// Simulated time, s.
    pub t: f64,
    /// Positions (18, DESIGN.md's coordinates).
    pub q: [f64; EXO_NQ],
    /// Rates (18).
    pub v: [f64; EXO_NQ],
    /// The sensors.
    pub readings: Readings,
}

/// What a tick of the plant leaves for the sample.
#[derive(Debug, Clone, Copy)]
pub struct TickEnd {
    /// Simulated time at the tick's end, s.
    pub t: f64,
    /// Positions at the tick's end.
    pub q: [f64; EXO_NQ],
    /// Rates at the tick's end.
    pub v: [f64; EXO_NQ],
    /// Accelerations at the tick's end (ideal: under the held inputs; rapier: the tick's mean).
    pub qdd: [f64; EXO_NQ],
    /// Contact wrenches, Gamma layout, world axes.
    pub gamma: [f64; GAMMA_LEN],
    /// The contacts at the tick's end.
    pub contacts: ContactSet,
    /// When the chair contact ended during the tick, s.
    pub lift_off: Option<f64>,
    /// Ideal: the largest contact drift from its anchor; rapier: the deepest penetration, m.
    pub drift_m: f64,
}

/// What the closed loop needs of a plant.
pub trait LoopPlant {
    /// Which plant this is.
    fn kind(&self) -> PlantKind;
    /// Simulated time, s.
    fn t(&self) -> f64;
    /// The tick, s.
    fn dt(&self) -> f64;
    /// The state and the sensors at the current instant.
    fn output(&mut self) -> Result<PlantOutput, PlantError>;
    /// Where the soles' origins were put down (right, left), world: the leg-kinematics
    /// estimator's reference.
    fn feet_anchors(&self) -> [Vector3<f64>; 2];
    /// The person's own joint torques (spasticity) acting before the first tick, the motors
    /// off: the plant's first readings are taken under them, as a person already seated in the
    /// exoskeleton loads its sensors.
    fn rest(&mut self, joint_torque: &[f64; 12]) -> Result<(), PlantError>;
    /// One controller tick with `inputs` held.
    fn tick(&mut self, inputs: &Inputs<'_>) -> Result<TickEnd, PlantError>;
    /// The ideal plant's own violation record (every substep); none on rapier.
    fn violations(&self) -> Violations;
    /// The rapier plant's slip record; `None` on the ideal plant.
    fn slip(&self) -> Option<Slip>;
}

/// `x` (a state vector of [`EXO_NQ`] entries) as an array; zeros past its end.
pub(crate) fn as_state(x: &[f64]) -> [f64; EXO_NQ] {
    std::array::from_fn(|i| x.get(i).copied().unwrap_or(0.0))
}
