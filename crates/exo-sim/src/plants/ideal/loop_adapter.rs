//! The ideal plant as the closed loop drives it.

use nalgebra::Vector3;

use super::IdealPlant;
use crate::plants::error::PlantError;
use crate::plants::inputs::Inputs;
use crate::plants::kind::PlantKind;
use crate::plants::loop_plant::{as_state, LoopPlant, PlantOutput, Slip, TickEnd};
use crate::plants::violations::Violations;

impl LoopPlant for IdealPlant {
    fn kind(&self) -> PlantKind {
        PlantKind::Ideal
    }
    fn t(&self) -> f64 {
        IdealPlant::t(self)
    }
    fn dt(&self) -> f64 {
        self.settings().dt
    }
    fn output(&mut self) -> Result<PlantOutput, PlantError> {
        let readings = self.read_sensors()?;
        Ok(PlantOutput { t: IdealPlant::t(self), q: as_state(self.q()), v: as_state(self.v()), readings })
    }
    fn feet_anchors(&self) -> [Vector3<f64>; 2] {
        let a = self.anchors();
        [a.right_foot.translation, a.left_foot.translation]
    }
    fn rest(&mut self, joint_torque: &[f64; 12]) -> Result<(), PlantError> {
        self.set_rest_inputs(&Inputs::new(&[0.0; 12], &[0.0; 3]).with_joint_torque(joint_torque))
    }

    fn tick(&mut self, inputs: &Inputs<'_>) -> Result<TickEnd, PlantError> {
        let report = self.step(inputs)?;
        let drift_m = self.constraint_drift()?.position_m;
        let eval = self.last_evaluation().copied().ok_or(PlantError::Argument {
            arg: "state",
            value: f64::NAN,
            rule: "no evaluation after a step",
        })?;
        Ok(TickEnd {
            t: IdealPlant::t(self),
            q: as_state(self.q()),
            v: as_state(self.v()),
            qdd: eval.qdd,
            gamma: eval.wrenches.gamma,
            contacts: self.contacts(),
            lift_off: report.lift_off.map(|l| l.time),
            drift_m,
        })
    }
    fn violations(&self) -> Violations {
        *IdealPlant::violations(self)
    }
    fn slip(&self) -> Option<Slip> {
        None
    }
}
