//! The raw sensor frame of one tick.

use exo_dynamics::EXO_NU as NU;

/// What the exo's sensors read at one tick: everything the controller's input is formed from
/// ([`super::BaseEstimator::sensors`]). Joint order and angle conventions as DESIGN.md's `q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawFrame {
    /// The joint encoders, rad (`q[6..18]`).
    pub joints: [f64; NU],
    /// The drives' joint rates, rad/s (`qdot[6..18]`).
    pub joint_rates: [f64; NU],
    /// The IMU's base orientation, rad, in the base's rotation coordinates (`q[3..6]`).
    pub imu_angles: [f64; 3],
    /// The IMU's base rates, rad/s, in the same coordinates (`qdot[3..6]`).
    pub imu_rates: [f64; 3],
    /// The four vertical force sensors under each foot, N: `[right, left]`, corners
    /// front-left, front-right, rear-left, rear-right.
    pub foot_forces: [[f64; 4]; 2],
    /// The seat's vertical force, N, when a seat sensor is fitted.
    pub seat_force: Option<f64>,
    /// When the readings were taken, s (the sensor bus's stamp).
    pub stamp: f64,
}
