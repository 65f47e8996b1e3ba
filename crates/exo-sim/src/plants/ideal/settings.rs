//! The plant's settings: step sizes, drift stabilisation, guard and friction parameters.

use exo_control::plan::Friction;

use crate::plants::error::BuildError;

/// The violation checks' friction (eq. 9-11) when the settings give none: the paper's
/// assumptions, mu 0.9 at the feet and 0.5 on the chair, and the motions' torsional gamma
/// 0.03 m (the paper's "100" bounds nothing, DESIGN.md; 0.03 m is a few centimetres of a
/// foot's contact patch).
pub const DEFAULT_FRICTION: Friction = Friction { mu_feet: 0.9, mu_chair: 0.5, gamma_feet_m: 0.03 };

/// How the plant integrates and checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantSettings {
    /// The time one [`super::IdealPlant::step`] advances (the controller tick), s. Default 1e-3.
    pub dt: f64,
    /// RK4 substeps per tick; the inputs are held (zero-order hold) across them. Default 4
    /// (0.25 ms each).
    pub substeps: usize,
    /// Natural frequency omega of the Baumgarte stabilisation, rad/s. `None` (the default)
    /// ties it to the substep h: omega = 0.05 / h (200 rad/s at 0.25 ms).
    pub baumgarte_omega: Option<f64>,
    /// Replaces the model's gravity (world frame, m/s^2), e.g. `[0.0; 3]` for the
    /// energy-conservation checks. `None` (the default) keeps the model's.
    pub gravity: Option<[f64; 3]>,
    /// Whether the chair guard (eq. 6) is on: while sitting, when the chair's vertical force
    /// reaches 0 the lift-off is located in time and the plant switches to standing. Default on.
    pub chair_guard: bool,
    /// Time tolerance of the lift-off location, s: the crossing is bracketed to this width.
    /// Default 1e-8.
    pub event_time_tolerance: f64,
    /// The friction of the violation checks; `None` (the default): a closed loop takes its
    /// motion's, a plant alone [`DEFAULT_FRICTION`].
    pub friction: Option<Friction>,
}

impl Default for PlantSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            substeps: 4,
            baumgarte_omega: None,
            gravity: None,
            chair_guard: true,
            event_time_tolerance: 1e-8,
            friction: None,
        }
    }
}

/// The largest omega h allowed: the stabilisation's double eigenvalue -omega must stay well
/// inside RK4's stability interval (-2.78, 0) and be resolved by the step.
pub const MAX_BAUMGARTE_OMEGA_H: f64 = 0.5;

impl PlantSettings {
    /// These settings with their friction, or `motion`'s when they give none (a closed loop's
    /// checks: the friction the motion was optimised for).
    pub fn with_friction_of(self, motion: Friction) -> Self {
        Self { friction: Some(self.friction.unwrap_or(motion)), ..self }
    }

    /// The RK4 substep, s.
    pub fn substep(&self) -> f64 {
        self.dt / self.substeps as f64
    }

    /// The Baumgarte natural frequency in use, rad/s.
    pub fn omega(&self) -> f64 {
        self.baumgarte_omega.unwrap_or(0.05 / self.substep())
    }

    /// Checks every setting's range.
    pub fn validate(&self) -> Result<(), BuildError> {
        let bad = |name, value, rule| Err(BuildError::Setting { name, value, rule });
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", self.dt, "must be finite and positive");
        }
        if self.substeps == 0 || self.substeps > 1_000_000 {
            return bad("substeps", self.substeps as f64, "must be between 1 and 1e6");
        }
        let omega = self.omega();
        if !(omega.is_finite() && omega >= 0.0) {
            return bad("baumgarte_omega", omega, "must be finite and non-negative");
        }
        if omega * self.substep() > MAX_BAUMGARTE_OMEGA_H {
            return bad(
                "baumgarte_omega",
                omega,
                "omega * substep must be <= 0.5 for a stable, resolved stabilisation",
            );
        }
        if let Some(g) = self.gravity {
            if let Some(&x) = g.iter().find(|x| !x.is_finite()) {
                return bad("gravity", x, "must be finite");
            }
        }
        if !(self.event_time_tolerance.is_finite() && self.event_time_tolerance > 0.0) {
            return bad("event_time_tolerance", self.event_time_tolerance, "must be finite and positive");
        }
        if let Some(f) = &self.friction {
            for (name, value) in [("mu_feet", f.mu_feet), ("mu_chair", f.mu_chair), ("gamma_feet_m", f.gamma_feet_m)] {
                if !(value.is_finite() && value >= 0.0) {
                    return bad(name, value, "must be finite and non-negative");
                }
            }
        }
        Ok(())
    }
}
