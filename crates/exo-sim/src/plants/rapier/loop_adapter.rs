//! The rapier plant as the closed loop drives it ([`RapierLoop`]): with the run's bookkeeping.

use exo_dynamics::{frame_placement, Data, Model, EXO_NQ};
use nalgebra::Vector3;

use super::RapierPlant;
use crate::plants::error::{frame, BuildError, PlantError};
use crate::plants::inputs::Inputs;
use crate::plants::kind::PlantKind;
use crate::plants::loop_plant::{as_state, LoopPlant, PlantOutput, Slip, TickEnd};
use crate::plants::violations::Violations;
use crate::plants::wrenches::ContactSet;

/// The rapier plant with the run's bookkeeping: the feet's anchors, the slip record. Its
/// first readings are the contacts settled under the person's own joint torques, the motors
/// off ([`RapierPlant::settle`]); its first tick first brings the contacts to rest under that
/// tick's inputs ([`RapierPlant::preload`]): the run starts from a person seated at rest.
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
    pub fn new(plant: RapierPlant, model: &Model) -> Result<Self, BuildError> {
        let mut data = Data::new(model);
        let mut anchors = [Vector3::zeros(); 2];
        for (a, name) in anchors.iter_mut().zip(["r_sole", "l_sole"]) {
            *a = frame_placement(model, &mut data, plant.q(), frame(model, name)?)?.translation;
        }
        Ok(RapierLoop { plant, anchors, slip: Slip::default(), preload: true })
    }
}

impl LoopPlant for RapierLoop {
    fn kind(&self) -> PlantKind {
        PlantKind::Rapier
    }
    fn t(&self) -> f64 {
        self.plant.t()
    }
    fn dt(&self) -> f64 {
        self.plant.settings().dt
    }
    fn output(&mut self) -> Result<PlantOutput, PlantError> {
        let readings = self.plant.read_sensors()?;
        Ok(PlantOutput { t: self.plant.t(), q: as_state(self.plant.q()), v: as_state(self.plant.v()), readings })
    }
    fn feet_anchors(&self) -> [Vector3<f64>; 2] {
        self.anchors
    }
    fn rest(&mut self, joint_torque: &[f64; 12]) -> Result<(), PlantError> {
        let steps = self.plant.settings().contact_preload_steps;
        self.plant.settle(&Inputs::new(&[0.0; 12], &[0.0; 3]).with_joint_torque(joint_torque), steps)
    }

    fn tick(&mut self, inputs: &Inputs<'_>) -> Result<TickEnd, PlantError> {
        let v0 = as_state(self.plant.v());
        let dt = self.dt();
        if std::mem::take(&mut self.preload) {
            let steps = self.plant.settings().contact_preload_steps;
            self.plant.preload(inputs, steps)?;
        }
        let seated = self.plant.touching().seat;
        let r = self.plant.step(inputs)?;
        let mut qdd = [0.0; EXO_NQ];
        for ((a, v1), v0) in qdd.iter_mut().zip(self.plant.v()).zip(v0) {
            *a = (v1 - v0) / dt;
        }
        let s = &mut self.slip;
        s.distance_m = self.plant.slip_distance();
        for k in 0..2 {
            let lost = [r.events.lost.right_foot, r.events.lost.left_foot][k];
            s.foot_lift_offs[k] += usize::from(lost);
            s.seated_lift_offs[k] += usize::from(lost && (seated || r.touching.seat));
            s.foot_rolls[k] += usize::from(r.events.rolled[k]);
        }
        s.max_penetration_m = s.max_penetration_m.max(r.penetration);
        Ok(TickEnd {
            t: self.plant.t(),
            q: as_state(self.plant.q()),
            v: as_state(self.plant.v()),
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
