//! The loop's sensing: what the plant's sensors read, with the scenario's sensor faults, as
//! the raw frame ([`exo_control::sensing::RawFrame`]) and as the controller's frame
//! ([`exo_control::controller::Sensors`]), both delayed by the latency.
//!
//! Without encoder or IMU faults the controller's base pose and rate are the plant's state
//! itself (an ideal state estimator), bit for bit. With them the base position and velocity are
//! the controller core's estimate ([`exo_control::sensing::BaseEstimator`], as firmware forms
//! it), on the controller's model, from the read orientation and joints and the feet where they
//! were anchored (they never move on the ideal plant).

use std::collections::VecDeque;

use exo_control::controller::{ControlError, Sensors};
use exo_control::sensing::{BaseEstimator, RawFrame};
use exo_dynamics::Model;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::plants::PlantOutput;
use crate::scenario::faults::{Faults, FootFaultKind};

/// What the controller reads at one tick: the raw frame and the frame formed from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// What the sensors read (the firmware's input; run.mcap's `/sensors/raw`).
    pub raw: RawFrame,
    /// The controller's input.
    pub sensors: Sensors,
}

/// The sensor path of the loop: reads the plant, applies the faults, delays the frames.
#[derive(Debug)]
pub struct SensorPath {
    faults: Faults,
    rng: ChaCha8Rng,
    /// The controller's model (the estimate's kinematics).
    model: Model,
    estimator: BaseEstimator,
    /// The tick, s (the encoder derivative).
    dt: f64,
    /// The read joint positions of the last tick (the encoder derivative).
    last_joints: Option<[f64; 12]>,
    /// The filtered joint rates.
    rates: [f64; 12],
    queue: VecDeque<Reading>,
}

impl SensorPath {
    /// The path of `faults`, estimating on the controller's model `model` with the feet put
    /// down at `anchors` (right, left sole origins, world), read every `dt` s.
    pub fn new(model: &Model, faults: Faults, anchors: [Vector3<f64>; 2], dt: f64) -> Result<Self, ControlError> {
        let anchors = anchors.map(|a| [a.x, a.y, a.z]);
        Ok(SensorPath {
            faults,
            rng: ChaCha8Rng::seed_from_u64(faults.seed),
            model: model.clone(),
            estimator: BaseEstimator::new(model, anchors)?,
            dt,
            last_joints: None,
            rates: [0.0; 12],
            queue: VecDeque::with_capacity(faults.latency_ticks as usize + 1),
        })
    }

    /// What the controller reads for the plant's output `out`.
    pub fn read(&mut self, out: &PlantOutput) -> Reading {
        let t = out.t;
        let feet = out.readings.feet;
        let mut raw = RawFrame {
            joints: [0.0; 12],
            joint_rates: [0.0; 12],
            imu_angles: [0.0; 3],
            imu_rates: [0.0; 3],
            foot_forces: [feet.right, feet.left],
            seat_force: None,
            stamp: t,
        };
        raw.joints.copy_from_slice(&out.q[6..]);
        raw.joint_rates.copy_from_slice(&out.v[6..]);
        raw.imu_angles.copy_from_slice(&out.q[3..6]);
        raw.imu_rates.copy_from_slice(&out.v[3..6]);
        if let Some(f) = self.faults.foot {
            let active = match f.kind {
                FootFaultKind::Stuck => (t >= f.at).then_some(0.0),
                FootFaultKind::Dropout(d) => (t >= f.at && t < f.at + d).then_some(f64::NAN),
            };
            if let (Some(v), Some(forces)) = (active, raw.foot_forces.get_mut(f.foot)) {
                *forces = [v; 4];
            }
        }
        let sensors = if self.faults.corrupts_state() {
            self.corrupt(&mut raw);
            self.estimator.sensors(&self.model, &raw)
        } else {
            Sensors { q: out.q, qdot: out.v, foot_forces: raw.foot_forces, seat_force: raw.seat_force, stamp: t }
        };
        let reading = Reading { raw, sensors };
        self.queue.push_back(reading);
        while self.queue.len() > self.faults.latency_ticks as usize + 1 {
            self.queue.pop_front();
        }
        self.queue.front().copied().unwrap_or(reading)
    }

    /// Quantised joints with their differenced rates, a noisy biased orientation.
    fn corrupt(&mut self, raw: &mut RawFrame) {
        let f = self.faults;
        let dt = self.dt;
        if let Some(e) = f.encoders {
            let quantum = std::f64::consts::TAU / f64::from(e.counts);
            let joints = raw.joints.map(|q| (q / quantum).round() * quantum);
            let last = self.last_joints.unwrap_or(joints);
            let alpha = e.filter_hz.map_or(1.0, |hz| 1.0 - (-std::f64::consts::TAU * hz * dt).exp());
            for (k, rate) in self.rates.iter_mut().enumerate() {
                *rate += alpha * ((joints[k] - last[k]) / dt - *rate);
            }
            raw.joints = joints;
            raw.joint_rates = self.rates;
            self.last_joints = Some(joints);
        }
        let i = f.imu;
        let bias = [0.0, i.bias_deg, i.bias_deg];
        for ((q, v), b) in raw.imu_angles.iter_mut().zip(&mut raw.imu_rates).zip(bias) {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            let w: f64 = StandardNormal.sample(&mut self.rng);
            *q += (i.noise_deg * n + b).to_radians();
            *v += (i.gyro_noise_deg_s * w).to_radians();
        }
    }
}
