//! The plants the closed loop can drive ([`LoopPlant`]): the ideal plant (bilateral contacts,
//! [`crate::plant::Plant`]) and the rapier plant (unilateral Coulomb contacts that can slip and
//! lift off, [`crate::rapier_plant::RapierPlant`]), and the choice between them ([`PlantKind`]).

use exo_dynamics::Model;
use nalgebra::Vector3;
use serde::Serialize;

use crate::error::{ScenarioError, SimError};
use crate::plant::{ContactSet, Inputs, Plant, PlantError, Sensors, Violations, GAMMA_LEN};
use crate::rapier_plant::RapierPlant;

/// Which plant a run simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, PartialOrd, Ord, Hash)]
pub enum PlantKind {
    /// The paper's simulator: every contact held, violations only counted.
    #[default]
    Ideal,
    /// rapier3d: the feet and the seat really slip, tip and lift off.
    Rapier,
}

impl PlantKind {
    /// `ideal` or `rapier`.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Ideal => "ideal",
            PlantKind::Rapier => "rapier",
        }
    }

    /// The choice of a CLI name.
    pub fn parse(s: &str) -> Result<Self, ScenarioError> {
        match s {
            "ideal" => Ok(PlantKind::Ideal),
            "rapier" => Ok(PlantKind::Rapier),
            _ => Err(ScenarioError::Option { option: "plant", value: s.into(), expected: "ideal or rapier" }),
        }
    }
}

/// How far the rapier plant's contacts slid and how often they gave way over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Slip {
    /// Horizontal distance each contact slid while touching, m: right foot, left foot, seat.
    pub distance_m: [f64; 3],
    /// How often each foot lost the ground after touching it (a lift-off): right, left.
    pub foot_lift_offs: [usize; 2],
    /// Ticks at whose end a sole was tilted past the roll threshold: right, left.
    pub foot_rolls: [usize; 2],
    /// The deepest contact penetration seen at a tick's end, m.
    pub max_penetration_m: f64,
}

/// What a tick of the plant leaves for the sample.
#[derive(Debug, Clone, Copy)]
pub struct TickEnd {
    /// Accelerations at the tick's end (ideal: under the held inputs; rapier: the tick's mean).
    pub qdd: [f64; 18],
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
    /// Simulated time, s.
    fn t(&self) -> f64;
    /// Positions (18).
    fn q(&self) -> &[f64];
    /// Rates (18).
    fn v(&self) -> &[f64];
    /// The tick, s.
    fn dt(&self) -> f64;
    /// The sensors at the current state.
    fn sensors(&mut self) -> Result<Sensors, SimError>;
    /// Where the soles' origins were put down (right, left), world: the leg-kinematics
    /// estimator's reference.
    fn feet_anchors(&self) -> [Vector3<f64>; 2];
    /// One controller tick with `inputs` held.
    fn tick(&mut self, inputs: &Inputs<'_>) -> Result<TickEnd, SimError>;
    /// The ideal plant's own violation record (every substep); none on rapier.
    fn violations(&self) -> Violations;
    /// The rapier plant's slip record; `None` on the ideal plant.
    fn slip(&self) -> Option<Slip>;
}

impl LoopPlant for Plant {
    fn t(&self) -> f64 {
        Plant::t(self)
    }
    fn q(&self) -> &[f64] {
        Plant::q(self)
    }
    fn v(&self) -> &[f64] {
        Plant::v(self)
    }
    fn dt(&self) -> f64 {
        self.settings().dt
    }
    fn sensors(&mut self) -> Result<Sensors, SimError> {
        Ok(Plant::sensors(self)?)
    }
    fn feet_anchors(&self) -> [Vector3<f64>; 2] {
        let a = self.anchors();
        [a.right_foot.translation, a.left_foot.translation]
    }
    fn tick(&mut self, inputs: &Inputs<'_>) -> Result<TickEnd, SimError> {
        let report = self.step(inputs)?;
        let drift_m = self.constraint_drift()?.position_m;
        let eval = self.last_evaluation().copied().ok_or(PlantError::Argument {
            arg: "state",
            value: f64::NAN,
            rule: "no evaluation after a step",
        })?;
        Ok(TickEnd {
            qdd: eval.qdd,
            gamma: eval.wrenches.gamma,
            contacts: self.contacts(),
            lift_off: report.lift_off.map(|l| l.time),
            drift_m,
        })
    }
    fn violations(&self) -> Violations {
        *Plant::violations(self)
    }
    fn slip(&self) -> Option<Slip> {
        None
    }
}

/// The rapier plant with the run's bookkeeping: the feet's anchors, the slip record. Its first
/// tick first brings the contacts to rest under that tick's inputs
/// ([`RapierPlant::preload`]): the run starts from a person seated at rest.
pub struct RapierLoop {
    /// The plant.
    pub plant: RapierPlant,
    anchors: [Vector3<f64>; 2],
    slip: Slip,
    /// The contacts still to be brought to rest under the first tick's inputs.
    preload: bool,
}

impl RapierLoop {
    /// `plant`, its state set: the soles' origins now are the anchors.
    pub fn new(plant: RapierPlant, model: &Model) -> Result<Self, SimError> {
        let mut data = exo_dynamics::Data::new(model);
        let mut anchors = [Vector3::zeros(); 2];
        for (a, name) in anchors.iter_mut().zip(["r_sole", "l_sole"]) {
            let id = model.frame_id(name).ok_or(crate::plant::BuildError::MissingFrame(name))?;
            *a = exo_dynamics::frame_placement(model, &mut data, plant.q(), id)?.translation;
        }
        Ok(RapierLoop { plant, anchors, slip: Slip::default(), preload: true })
    }
}

impl LoopPlant for RapierLoop {
    fn t(&self) -> f64 {
        self.plant.t()
    }
    fn q(&self) -> &[f64] {
        self.plant.q()
    }
    fn v(&self) -> &[f64] {
        self.plant.v()
    }
    fn dt(&self) -> f64 {
        self.plant.settings().dt
    }
    fn sensors(&mut self) -> Result<Sensors, SimError> {
        Ok(self.plant.sensors()?)
    }
    fn feet_anchors(&self) -> [Vector3<f64>; 2] {
        self.anchors
    }
    fn tick(&mut self, inputs: &Inputs<'_>) -> Result<TickEnd, SimError> {
        let v0: [f64; 18] = std::array::from_fn(|i| self.plant.v().get(i).copied().unwrap_or(0.0));
        let dt = self.dt();
        if std::mem::take(&mut self.preload) {
            let steps = self.plant.settings().contact_preload_steps;
            self.plant.preload(inputs, steps)?;
        }
        let seated = self.plant.touching().seat;
        let r = self.plant.step(inputs)?;
        let mut qdd = [0.0; 18];
        for ((a, v1), v0) in qdd.iter_mut().zip(self.plant.v()).zip(v0) {
            *a = (v1 - v0) / dt;
        }
        let s = &mut self.slip;
        s.distance_m = self.plant.slip_distance();
        for k in 0..2 {
            let lost = [r.events.lost.right_foot, r.events.lost.left_foot][k];
            s.foot_lift_offs[k] += usize::from(lost);
            s.foot_rolls[k] += usize::from(r.events.rolled[k]);
        }
        s.max_penetration_m = s.max_penetration_m.max(r.penetration);
        Ok(TickEnd {
            qdd,
            gamma: self.plant.contact_wrenches(),
            contacts: if r.touching.seat { ContactSet::Sitting } else { ContactSet::Standing },
            lift_off: (seated && !r.touching.seat).then_some(r.t),
            drift_m: r.penetration,
        })
    }
    fn violations(&self) -> Violations {
        Violations::default()
    }
    fn slip(&self) -> Option<Slip> {
        Some(self.slip)
    }
}
