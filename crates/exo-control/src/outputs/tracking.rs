//! Tracking errors y = h0(q) - h_d(t) (eq. 17), their rate, and the commanded output
//! acceleration Y = d2h_d/dt2 - Kd ydot - Kp y that the QP imposes (eq. 18, 33).

use nalgebra::SVector;

use super::{DesiredOutputs, OutputError, OutputTerms, MAX_OUTPUTS};

/// The default natural frequency of the error dynamics (eq. 18), rad/s.
///
/// The paper gives no values for Kp and Kd (Section IV-A: "selected so that y converges
/// sufficiently rapidly and smoothly to zero"; Appendix C-D give none either). Ours: critically
/// damped, omega = 10 rad/s, so Kp = omega^2 = 100 s^-2 and Kd = 2 omega = 20 s^-1: an error
/// decays as (1 + omega t) e^(-omega t), within 5 % in about 0.47 s, without overshoot, well
/// inside the 1-3 s domains and well below the 1 kHz tick (omega dt = 0.01).
pub const DEFAULT_NATURAL_FREQUENCY: f64 = 10.0;

/// The gains of eq. 18, one pair per output (diagonal Kp, Kd), s^-2 and s^-1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingGains {
    /// Proportional gains Kp (> 0), per output.
    pub kp: [f64; MAX_OUTPUTS],
    /// Derivative gains Kd (> 0), per output.
    pub kd: [f64; MAX_OUTPUTS],
}

impl Default for TrackingGains {
    /// Critically damped at [`DEFAULT_NATURAL_FREQUENCY`]: Kp = 100, Kd = 20 on every output.
    fn default() -> Self {
        Self::critically_damped(DEFAULT_NATURAL_FREQUENCY)
    }
}

impl TrackingGains {
    /// The same critically damped gains on every output: Kp = omega^2, Kd = 2 omega.
    pub fn critically_damped(omega: f64) -> Self {
        TrackingGains { kp: [omega * omega; MAX_OUTPUTS], kd: [2.0 * omega; MAX_OUTPUTS] }
    }

    /// Checks that the first `ny` gains are positive and finite.
    pub fn validate(&self, ny: usize) -> Result<(), OutputError> {
        for (gain, values) in [("kp", &self.kp), ("kd", &self.kd)] {
            for (index, &value) in values.iter().enumerate().take(ny) {
                if !(value.is_finite() && value > 0.0) {
                    return Err(OutputError::Gain { gain, index, value });
                }
            }
        }
        Ok(())
    }
}

/// The tracking error of an output set against its desired evolution, and the commanded output
/// acceleration:
///
/// - y = h0(q) - h_d(t) (eq. 17),
/// - ydot = J_h qdot - dh_d/dt,
/// - Y = d2h_d/dt2 - Kd ydot - Kp y (eq. 18 with eq. 19: the QP imposes
///   J_h qddot + Jdot_h qdot = Y, eq. 33).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingError {
    ny: usize,
    y: SVector<f64, MAX_OUTPUTS>,
    ydot: SVector<f64, MAX_OUTPUTS>,
    command: SVector<f64, MAX_OUTPUTS>,
}

impl Default for TrackingError {
    fn default() -> Self {
        Self::new()
    }
}

impl TrackingError {
    /// Zeroed buffers with no outputs.
    pub fn new() -> Self {
        TrackingError { ny: 0, y: SVector::zeros(), ydot: SVector::zeros(), command: SVector::zeros() }
    }

    /// Computes y, ydot and Y from the evaluated outputs and the desired ones (the same ny) with
    /// `gains` (checked: positive, finite). Allocation-free; on error `self` is untouched.
    pub fn update(
        &mut self,
        terms: &OutputTerms,
        desired: &DesiredOutputs,
        gains: &TrackingGains,
    ) -> Result<(), OutputError> {
        let ny = terms.ny();
        if ny == 0 {
            return Err(OutputError::OutputCount { got: 0 });
        }
        if desired.ny() != ny {
            return Err(OutputError::OutputsDiffer { arg: "desired", expected: ny, got: desired.ny() });
        }
        gains.validate(ny)?;
        self.ny = ny;
        self.y.fill(0.0);
        self.ydot.fill(0.0);
        self.command.fill(0.0);
        for r in 0..ny {
            let y = terms.h[r] - desired.h[r];
            let ydot = terms.hdot[r] - desired.hdot[r];
            self.y[r] = y;
            self.ydot[r] = ydot;
            self.command[r] = desired.hddot[r] - gains.kd[r] * ydot - gains.kp[r] * y;
        }
        Ok(())
    }

    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// y = h0(q) - h_d(t), ny.
    pub fn y(&self) -> &[f64] {
        &self.y.as_slice()[..self.ny]
    }

    /// ydot = J_h qdot - dh_d/dt, ny.
    pub fn ydot(&self) -> &[f64] {
        &self.ydot.as_slice()[..self.ny]
    }

    /// The commanded output acceleration Y = d2h_d/dt2 - Kd ydot - Kp y, ny (eq. 18, 33).
    pub fn command(&self) -> &[f64] {
        &self.command.as_slice()[..self.ny]
    }
}
