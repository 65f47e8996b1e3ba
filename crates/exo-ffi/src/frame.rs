//! [`ExoRawFrame`]: the raw sensor frame of one tick as C lays it out, and its conversion to
//! the controller's [`RawFrame`].

use exo_control::sensing::RawFrame;

/// Actuated joints (the 12 of `q[6..18]`).
pub const EXO_NU: usize = 12;
const _: () = assert!(EXO_NU == exo_dynamics::EXO_NU);

/// What the exo's sensors read at one tick. SI units, angles in radians.
///
/// Joint arrays (`joints`, `joint_rates`) are in the controller's joint order: left leg then
/// right leg, each hip frontal, hip transverse, hip sagittal, knee, ankle sagittal, ankle
/// Henke (the generalised coordinates q[6..18] of the design). The base's position is not
/// read: the controller estimates it from the feet, anchored where the motion's first knot
/// puts them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExoRawFrame {
    /// The joint encoders, rad.
    pub joints: [f64; EXO_NU],
    /// The drives' joint rates, rad/s.
    pub joint_rates: [f64; EXO_NU],
    /// The IMU's base orientation, rad: yaw, pitch, roll (ZYX Euler angles, q[3..6]).
    pub imu_angles: [f64; 3],
    /// The rates of those three angles, rad/s (qdot[3..6]; not body rates).
    pub imu_rates: [f64; 3],
    /// The four vertical force sensors under each foot, N: `foot_forces[foot][corner]`, foot
    /// 0 right, 1 left; corners front-left, front-right, rear-left, rear-right.
    pub foot_forces: [[f64; 4]; 2],
    /// The seat's vertical force, N; read only when `seat_force_fitted` is nonzero.
    pub seat_force: f64,
    /// When the readings were taken, s, on the clock of `exo_step`'s `t` (the sensor bus's
    /// time stamp): a frame older than 2.5 ms at its tick, stamped after it, or before the
    /// previous frame is refused (EXO_ERR_STALE_SENSORS).
    pub stamp: f64,
    /// Nonzero when a seat force sensor is fitted and `seat_force` holds its reading; zero
    /// when there is none (the controller then estimates the chair's force from the feet).
    /// A fitted sensor reading NaN is a fault (EXO_ERR_NON_FINITE), not an absent sensor.
    pub seat_force_fitted: u32,
}

impl ExoRawFrame {
    /// The controller's frame.
    pub fn raw(&self) -> RawFrame {
        RawFrame {
            joints: self.joints,
            joint_rates: self.joint_rates,
            imu_angles: self.imu_angles,
            imu_rates: self.imu_rates,
            foot_forces: self.foot_forces,
            seat_force: (self.seat_force_fitted != 0).then_some(self.seat_force),
            stamp: self.stamp,
        }
    }
}

impl From<&RawFrame> for ExoRawFrame {
    fn from(r: &RawFrame) -> Self {
        ExoRawFrame {
            joints: r.joints,
            joint_rates: r.joint_rates,
            imu_angles: r.imu_angles,
            imu_rates: r.imu_rates,
            foot_forces: r.foot_forces,
            seat_force: r.seat_force.unwrap_or(0.0),
            stamp: r.stamp,
            seat_force_fitted: u32::from(r.seat_force.is_some()),
        }
    }
}
