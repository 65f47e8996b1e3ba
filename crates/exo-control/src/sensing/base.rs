//! The floating base's position and velocity from the leg kinematics: no sensor reads them.
//!
//! The base's first three coordinates are its world translation, so each sole's world position
//! is that translation plus what the read orientation and joints put between base and sole,
//! and its velocity likewise. With both feet where they were anchored (flat on the floor, as
//! through the whole sit-to-stand), one evaluation at a zero translation gives the base
//! exactly: the mean over the two feet of anchor minus sole, and the rate that keeps them
//! still. The mean splits a disagreement of the two feet (a model or encoder error) evenly.

use exo_dynamics::{frame_placement, frame_velocity, Data, FrameId, Model, EXO_NQ};

use super::RawFrame;
use crate::controller::{ControlError, Sensors};
use crate::plan::Plan;

/// The sole frames the anchors are of (right, left).
const SOLES: [&str; 2] = ["r_sole", "l_sole"];

/// Forms the controller's [`Sensors`] from a [`RawFrame`]: the joints and orientation as read,
/// the base translation and its rate from the anchored feet. Allocates at construction only.
#[derive(Debug, Clone)]
pub struct BaseEstimator {
    data: Data,
    soles: [FrameId; 2],
    /// Where the soles' origins are on the floor (right, left), world, m.
    anchors: [[f64; 3]; 2],
    /// The last finite base translation and rate (kept when a reading is not finite, so the
    /// controller's check names the reading, not the base).
    last: ([f64; 3], [f64; 3]),
}

impl BaseEstimator {
    /// The estimator on `model` (the controller's) with the soles' origins at `anchors`
    /// (right, left; world, m).
    pub fn new(model: &Model, anchors: [[f64; 3]; 2]) -> Result<BaseEstimator, ControlError> {
        if model.nv() != EXO_NQ || model.nq() != EXO_NQ {
            return Err(ControlError::ModelDof { got: model.nv() });
        }
        if let Some(index) = anchors.iter().flatten().position(|a| !a.is_finite()) {
            return Err(ControlError::NonFinite { arg: "anchors", index });
        }
        let sole = |name: &'static str| model.frame_id(name).ok_or(ControlError::MissingFrame { name });
        Ok(BaseEstimator {
            data: Data::new(model),
            soles: [sole(SOLES[0])?, sole(SOLES[1])?],
            anchors,
            last: ([0.0; 3], [0.0; 3]),
        })
    }

    /// The estimator with the feet where the plan's first knot puts them: the world of the
    /// plan is the floor the person's feet stand on.
    pub fn from_plan(model: &Model, plan: &Plan) -> Result<BaseEstimator, ControlError> {
        let knot = plan.domains.first().and_then(|d| d.knots.first()).ok_or(ControlError::NoKnots)?;
        let mut estimator = BaseEstimator::new(model, [[0.0; 3]; 2])?;
        for (anchor, sole) in estimator.anchors.iter_mut().zip(estimator.soles) {
            let p = frame_placement(model, &mut estimator.data, &knot.q, sole)?.translation;
            *anchor = [p.x, p.y, p.z];
        }
        estimator.last = ([knot.q[0], knot.q[1], knot.q[2]], [knot.qdot[0], knot.qdot[1], knot.qdot[2]]);
        Ok(estimator)
    }

    /// The soles' anchors (right, left), world, m.
    pub fn anchors(&self) -> [[f64; 3]; 2] {
        self.anchors
    }

    /// The controller's input for `raw` on `model` (the one the estimator was built on).
    /// Allocation-free; a non-finite reading passes through to its own coordinate, and the
    /// base keeps its last finite estimate, so `Controller::step` names the reading.
    pub fn sensors(&mut self, model: &Model, raw: &RawFrame) -> Sensors {
        let mut q = [0.0; EXO_NQ];
        let mut qdot = [0.0; EXO_NQ];
        q[3..6].copy_from_slice(&raw.imu_angles);
        q[6..].copy_from_slice(&raw.joints);
        qdot[3..6].copy_from_slice(&raw.imu_rates);
        qdot[6..].copy_from_slice(&raw.joint_rates);
        let (mut p, mut v) = ([0.0; 3], [0.0; 3]);
        let mut ok = true;
        for (sole, anchor) in self.soles.iter().zip(self.anchors) {
            let placed = frame_placement(model, &mut self.data, &q, *sole);
            let moving = frame_velocity(model, &mut self.data, &q, &qdot, *sole);
            let (Ok(placed), Ok(moving)) = (placed, moving) else {
                ok = false;
                break;
            };
            for k in 0..3 {
                p[k] += 0.5 * (anchor[k] - placed.translation[k]);
                v[k] -= 0.5 * moving[k];
            }
        }
        if ok && p.iter().chain(&v).all(|x| x.is_finite()) {
            self.last = (p, v);
        }
        q[..3].copy_from_slice(&self.last.0);
        qdot[..3].copy_from_slice(&self.last.1);
        Sensors { q, qdot, foot_forces: raw.foot_forces, seat_force: raw.seat_force, stamp: raw.stamp }
    }
}
