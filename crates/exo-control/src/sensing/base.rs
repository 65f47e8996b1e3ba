//! The floating base's pose and twist from the leg kinematics and the anchored feet; the IMU
//! as a cross-check.
//!
//! With both soles flat on the floor where they were anchored (as through the whole
//! sit-to-stand), each foot closes a kinematic chain: the encoders give the sole's pose and
//! twist relative to the base, `(R_s, p_s)` and `(v_s, w_s)` (base axes), and the anchor its
//! world pose `(Rz(yaw_a), a)` and a zero twist. So each foot gives the base exactly:
//! `R_b = Rz(yaw_a) R_s^T`, `t = a - R_b p_s`, `w_b = -R_b w_s`, `tdot = -R_b v_s - w_b x R_b p_s`.
//! The mean over the two feet splits a disagreement (a model or encoder error) evenly; the
//! orientation is the ZYX angles of the mean rotation, its rate the angles' rate of `w_b`.
//!
//! Why not the IMU (measured, issue 20): the campaign's falls at high IMU noise are aborts on
//! the QP falling back after lift-off, and the noise is their cause: of 30 falls with 0.12-0.2
//! deg of noise, 16 stand up when the same runs are made without it; with it 25 of them enter
//! stand 2 after a median 11 ms of stand 1 (0.7-1.4 s without) and the QP falls back on a
//! median 91 % of stand 2's ticks until the abort. The kinematic estimate
//! carries none of the IMU's noise or bias and is the plant's base with exact encoders (to
//! 1e-11); with 2^17-count encoders its orientation is within 6.2e-5 rad (the tests), against
//! 8.7e-4 rad for the best IMU of the designed range (0.05 deg) and 3.5e-3 rad for the worst,
//! so a variance-weighted fusion would give the IMU a weight below 5e-3: no fusion, a
//! cross-check. Its rates come from the joint rates, which the base's translation rate used
//! already; under raw one-tick differences of 2^17-count encoders the nominal runs now stand
//! up (they fell with the gyro's rates; they still leave the pitch-acceleration comfort band). When the IMU and the feet disagree by more than
//! [`IMU_DISAGREEMENT_RAD`], the feet cannot be where they were anchored (a foot tipped or
//! slipped): the orientation and its rate are then the IMU's, the translation from the feet
//! with them (the estimate before this one); [`BaseEstimator::imu_disagreement`] reports it.

use exo_dynamics::{frame_placement, frame_velocity, Data, FrameId, Model, Se3, EXO_NQ};
use nalgebra::{Matrix3, Vector3};

use super::RawFrame;
use crate::controller::{ControlError, Sensors};
use crate::plan::Plan;

/// The sole frames the anchors are of (right, left).
const SOLES: [&str; 2] = ["r_sole", "l_sole"];

/// The largest difference between the IMU's angles and the kinematic ones (any of the three,
/// rad) the feet are taken to be where they were anchored: 5 deg, 25 times the designed range's
/// IMU noise (0.2 deg), so noise never trips it, and a tipped foot does.
pub const IMU_DISAGREEMENT_RAD: f64 = 5.0 * core::f64::consts::PI / 180.0;

/// How far from the vertical a sole's normal may be for it to count as flat (rad): the plan's
/// and the plants' contact rows hold the feet to their solvers' tolerance.
const FLAT_RAD: f64 = 1e-6;

/// Where a sole was put down, flat on the floor: its origin (world, m) and heading (the yaw of
/// its x axis, rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// The sole's origin, world, m.
    pub position: [f64; 3],
    /// The sole's yaw about the world's z, rad.
    pub yaw: f64,
}

impl Anchor {
    /// The anchor of a sole at `pose` (world), which must be flat: its normal within
    /// 1e-6 rad of the vertical (`ControlError::Contacts` otherwise).
    pub fn flat(pose: &Se3) -> Result<Anchor, ControlError> {
        let r = &pose.rotation;
        if !(libm::sqrt(r[(2, 0)] * r[(2, 0)] + r[(2, 1)] * r[(2, 1)]) <= FLAT_RAD) {
            return Err(ControlError::Contacts { problem: "a sole's anchor is not flat on the floor" });
        }
        let p = pose.translation;
        Ok(Anchor { position: [p.x, p.y, p.z], yaw: libm::atan2(r[(1, 0)], r[(0, 0)]) })
    }
}

/// Forms the controller's [`Sensors`] from a [`RawFrame`]: the joints as read, the base's pose
/// and twist from the anchored feet (the module's doc). Allocates at construction only.
#[derive(Debug, Clone)]
pub struct BaseEstimator {
    data: Data,
    soles: [FrameId; 2],
    /// Where the soles are on the floor (right, left).
    anchors: [Anchor; 2],
    /// The last finite base translation and rate (kept when a reading is not finite, so the
    /// controller's check names the reading, not the base).
    last: ([f64; 3], [f64; 3]),
}

/// One foot's chain: the sole's pose and twist relative to the base, base axes.
struct Chain {
    rotation: Matrix3<f64>,
    position: Vector3<f64>,
    linear: Vector3<f64>,
    angular: Vector3<f64>,
}

impl BaseEstimator {
    /// The estimator on `model` (the controller's) with the soles at `anchors` (right, left).
    pub fn new(model: &Model, anchors: [Anchor; 2]) -> Result<BaseEstimator, ControlError> {
        if model.nv() != EXO_NQ || model.nq() != EXO_NQ {
            return Err(ControlError::ModelDof { got: model.nv() });
        }
        let flat = anchors.iter().flat_map(|a| [a.position[0], a.position[1], a.position[2], a.yaw]);
        if let Some(index) = flat.clone().position(|a| !a.is_finite()) {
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
    /// plan is the floor the person's feet stand on. The knot's soles must be flat.
    pub fn from_plan(model: &Model, plan: &Plan) -> Result<BaseEstimator, ControlError> {
        let knot = plan.domains.first().and_then(|d| d.knots.first()).ok_or(ControlError::NoKnots)?;
        let zero = Anchor { position: [0.0; 3], yaw: 0.0 };
        let mut estimator = BaseEstimator::new(model, [zero; 2])?;
        for (anchor, sole) in estimator.anchors.iter_mut().zip(estimator.soles) {
            *anchor = Anchor::flat(&frame_placement(model, &mut estimator.data, &knot.q, sole)?)?;
        }
        estimator.last = ([knot.q[0], knot.q[1], knot.q[2]], [knot.qdot[0], knot.qdot[1], knot.qdot[2]]);
        Ok(estimator)
    }

    /// The soles' anchors (right, left).
    pub fn anchors(&self) -> [Anchor; 2] {
        self.anchors
    }

    /// The largest difference between `raw`'s IMU angles and the feet's (rad, each wrapped to
    /// [-pi, pi]), and the feet's angles: the cross-check [`Self::sensors`] applies. `None`
    /// when the joints give no finite orientation.
    pub fn imu_disagreement(&mut self, model: &Model, raw: &RawFrame) -> Option<(f64, [f64; 3])> {
        let (_, mean) = self.chains(model, raw)?;
        let angles = zyx_angles(&mean)?;
        Some((disagreement(&angles, &raw.imu_angles), angles))
    }

    /// The controller's input for `raw` on `model` (the one the estimator was built on).
    /// Allocation-free. A non-finite reading passes through to its own coordinate (an IMU
    /// reading too, though the estimate does not use it), a non-finite joint leaves the
    /// orientation to the IMU, and the base translation keeps its last finite estimate, so
    /// `Controller::step` names the reading.
    pub fn sensors(&mut self, model: &Model, raw: &RawFrame) -> Sensors {
        let mut q = [0.0; EXO_NQ];
        let mut qdot = [0.0; EXO_NQ];
        q[3..6].copy_from_slice(&raw.imu_angles);
        q[6..].copy_from_slice(&raw.joints);
        qdot[3..6].copy_from_slice(&raw.imu_rates);
        qdot[6..].copy_from_slice(&raw.joint_rates);
        if let Some((chains, mean)) = self.chains(model, raw) {
            let kinematic = zyx_angles(&mean).filter(|a| disagreement(a, &raw.imu_angles) <= IMU_DISAGREEMENT_RAD);
            let angles = kinematic.unwrap_or(raw.imu_angles);
            let rotation = zyx_rotation(&angles);
            // The IMU's rate when the feet are not trusted, else each foot's own.
            let imu_rate = kinematic.is_none().then(|| euler_rate_to_world(&rotation, &raw.imu_rates));
            let (mut p, mut v, mut w) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
            for (chain, anchor) in chains.iter().zip(self.anchors) {
                let r = rotation * chain.position;
                let omega = imu_rate.unwrap_or(-(rotation * chain.angular));
                p += 0.5 * (Vector3::from(anchor.position) - r);
                v += 0.5 * (-(rotation * chain.linear) - omega.cross(&r));
                w += 0.5 * omega;
            }
            if let (Some(a), Some(d)) = (kinematic, world_to_euler_rate(&rotation, &w)) {
                for i in 0..3 {
                    // A non-finite IMU reading still reaches its coordinate.
                    if raw.imu_angles[i].is_finite() {
                        q[3 + i] = a[i];
                    }
                    if raw.imu_rates[i].is_finite() {
                        qdot[3 + i] = d[i];
                    }
                }
            }
            if p.iter().chain(&v).all(|x| x.is_finite()) {
                self.last = (p.into(), v.into());
            }
        }
        q[..3].copy_from_slice(&self.last.0);
        qdot[..3].copy_from_slice(&self.last.1);
        Sensors { q, qdot, foot_forces: raw.foot_forces, seat_force: raw.seat_force, stamp: raw.stamp }
    }

    /// Both feet's chains at `raw`'s joints and the mean over the feet of the base rotation
    /// they give (`None` when a kinematics call fails or a result is not finite).
    fn chains(&mut self, model: &Model, raw: &RawFrame) -> Option<([Chain; 2], Matrix3<f64>)> {
        let mut q = [0.0; EXO_NQ];
        let mut qdot = [0.0; EXO_NQ];
        q[6..].copy_from_slice(&raw.joints);
        qdot[6..].copy_from_slice(&raw.joint_rates);
        let mut chain = |sole: FrameId| -> Option<Chain> {
            let placed = frame_placement(model, &mut self.data, &q, sole).ok()?;
            let moving = frame_velocity(model, &mut self.data, &q, &qdot, sole).ok()?;
            Some(Chain {
                rotation: placed.rotation,
                position: placed.translation,
                linear: Vector3::new(moving[0], moving[1], moving[2]),
                angular: Vector3::new(moving[3], moving[4], moving[5]),
            })
        };
        let chains = [chain(self.soles[0])?, chain(self.soles[1])?];
        let mut mean = Matrix3::zeros();
        for (c, a) in chains.iter().zip(self.anchors) {
            let (s, co) = (libm::sin(a.yaw), libm::cos(a.yaw));
            let yaw = Matrix3::new(co, -s, 0.0, s, co, 0.0, 0.0, 0.0, 1.0);
            mean += 0.5 * yaw * c.rotation.transpose();
        }
        let finite = chains
            .iter()
            .all(|c| c.position.iter().chain(&c.linear).chain(&c.angular).chain(&c.rotation).all(|x| x.is_finite()));
        (finite && mean.iter().all(|x| x.is_finite())).then_some((chains, mean))
    }
}

/// The ZYX angles `[yaw, pitch, roll]` of `r` (`Rz(yaw) Ry(pitch) Rx(roll)`, the base's
/// coordinates); scale-free, so the mean of two nearby rotations gives their mid angles.
/// `None` at pitch +-90 deg (the angles are not defined there).
fn zyx_angles(r: &Matrix3<f64>) -> Option<[f64; 3]> {
    let cp = libm::sqrt(r[(2, 1)] * r[(2, 1)] + r[(2, 2)] * r[(2, 2)]);
    (cp > 1e-9)
        .then(|| [libm::atan2(r[(1, 0)], r[(0, 0)]), libm::atan2(-r[(2, 0)], cp), libm::atan2(r[(2, 1)], r[(2, 2)])])
}

/// `Rz(a[0]) Ry(a[1]) Rx(a[2])`.
fn zyx_rotation(a: &[f64; 3]) -> Matrix3<f64> {
    let (sy, cy) = (libm::sin(a[0]), libm::cos(a[0]));
    let (sp, cp) = (libm::sin(a[1]), libm::cos(a[1]));
    let (sr, cr) = (libm::sin(a[2]), libm::cos(a[2]));
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// The world angular velocity of the ZYX angles of `r` (`Rz Ry Rx`, [`zyx_rotation`]'s)
/// moving at `d`: `d[0] e_z + d[1] Rz e_y + d[2] Rz Ry e_x`.
fn euler_rate_to_world(r: &Matrix3<f64>, d: &[f64; 3]) -> Vector3<f64> {
    let (cp_cy, cp_sy, sp) = (r[(0, 0)], r[(1, 0)], -r[(2, 0)]);
    let cp = libm::sqrt(cp_cy * cp_cy + cp_sy * cp_sy);
    let (cy, sy) = if cp > 0.0 { (cp_cy / cp, cp_sy / cp) } else { (1.0, 0.0) };
    Vector3::new(-sy * d[1] + cp_cy * d[2], cy * d[1] + cp_sy * d[2], d[0] - sp * d[2])
}

/// The ZYX angles' rates `[yaw, pitch, roll]` of the world angular velocity `w` at the
/// rotation `r` (the inverse of [`euler_rate_to_world`]); `None` at pitch +-90 deg.
fn world_to_euler_rate(r: &Matrix3<f64>, w: &Vector3<f64>) -> Option<[f64; 3]> {
    let (cp_cy, cp_sy, sp) = (r[(0, 0)], r[(1, 0)], -r[(2, 0)]);
    let cp2 = cp_cy * cp_cy + cp_sy * cp_sy;
    if !(cp2 > 1e-18) {
        return None;
    }
    // In the yaw frame w = (roll' cp, pitch', yaw' - roll' sp); cy = cp_cy / cp, sy = cp_sy / cp.
    let roll = (cp_cy * w.x + cp_sy * w.y) / cp2;
    let pitch = (-cp_sy * w.x + cp_cy * w.y) / libm::sqrt(cp2);
    Some([w.z + roll * sp, pitch, roll])
}

/// The largest of the three angle differences, each wrapped to [-pi, pi] (angles within
/// [-pi, pi] and a noisy reading of one: one turn at most); a NaN counts as no difference.
fn disagreement(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    use core::f64::consts::{PI, TAU};
    let wrap = |d: f64| {
        if d > PI {
            d - TAU
        } else if d < -PI {
            d + TAU
        } else {
            d
        }
    };
    a.iter().zip(b).map(|(x, y)| wrap(x - y).abs()).fold(0.0, f64::max)
}
