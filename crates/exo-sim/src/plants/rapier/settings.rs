//! The rapier plant's settings: tick and engine step, friction, the chair, gravity, the tilt
//! that counts as a foot roll, and the contact stiffness of rapier's soft contacts.

use rapier3d_f64::dynamics::{IntegrationParameters, SpringCoefficients};

use crate::plants::error::BuildError;

/// How the rapier plant is stepped and what its world looks like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierSettings {
    /// The time one [`super::RapierPlant::step`] advances (the controller tick), s. Default 1e-3.
    pub dt: f64,
    /// Engine steps per tick (each a `PhysicsPipeline::step` of `dt / substeps`: collision
    /// detection, then rapier's solver). The joint torques and the user force are re-applied
    /// at every engine step (their world directions follow the links). Default 1.
    pub substeps: usize,
    /// rapier's `num_solver_iterations`: the solver substeps inside one engine step; rapier
    /// integrates the multibody (semi-implicit Euler, first order) once per solver substep.
    /// Default 4, i.e. a 0.25 ms integration step as the ideal plant's RK4 substep: in free
    /// flight the state then stays within 2e-3 rad and 9e-3 rad/s of the ideal plant over
    /// 0.3 s of brisk motion, halving with the step (tests/rapier_free_flight.rs); the
    /// standing and seated force balances are the same at 8 or 16 substeps, and the cost grows
    /// linearly with `substeps * solver_iterations` (rapier re-assembles the multibody's mass
    /// matrix at every solver substep: three quarters of the time).
    pub solver_iterations: usize,
    /// Foot-ground Coulomb friction coefficient (the paper's 0.9).
    pub mu_feet: f64,
    /// Seat Coulomb friction coefficient (the paper's 0.5).
    pub mu_chair: f64,
    /// Height of the seat's top above the ground, m (the nominal chair: 0.6).
    pub chair_height: f64,
    /// World x of the seat's front edge, m; the seat extends [`crate::plants::seat::SEAT_DEPTH`] behind it.
    /// Default -0.24: the chair-to-stand motion's first knot has its sitting point at
    /// x = -0.444 (0.2 m behind the edge) and its heels at x = -0.13 (0.11 m in front of it:
    /// DESIGN.md's chair is at least 0.10 m behind the heels).
    pub seat_front_x: f64,
    /// Gravity in the world frame, m/s^2. `None` (the default): the model's.
    pub gravity: Option<[f64; 3]>,
    /// A sole tilted from the ground plane by more than this is reported as rolled, rad.
    /// Default 0.05 (about 3 degrees).
    pub tilt_threshold: f64,
    /// Natural frequency of rapier's contacts against the fixed ground and seat
    /// (`static_contact_softness`), Hz. rapier's contacts are soft constraints: the
    /// penetration at rest goes as 1 / frequency^2. Default 1000: a standing exo-system rests
    /// 3 um deep (rapier's default 60 Hz: 0.77 mm; 120 Hz: 0.19 mm; 240 Hz: 0.05 mm), and a
    /// 2 cm drop onto the soles lands without rebound at each of these.
    pub contact_frequency: f64,
    /// Damping ratio of those contacts. Default 10 (rapier's).
    pub contact_damping_ratio: f64,
    /// Engine steps that bring the contacts to rest at the closed loop's initial state under
    /// its first tick's inputs ([`super::RapierPlant::preload`]). Default 20: from zero
    /// impulses a seated start rings through its first 4 ms (the sole torsion 1.4 N m past
    /// eq. 11's cone on the nominal user at a 0.50 m chair); after 10, 20 or 50 steps the first
    /// ticks' wrenches agree with each other within rapier's solver noise (0.3 N m, 2 N) and
    /// with the ideal plant's. 0: no preload.
    pub contact_preload_steps: usize,
    /// The joints stop at the model's limits (the URDF's `<limit>`, the device's hardware
    /// bounds: Table 7's +- 5 degrees), as the device's mechanical stops do. Default true;
    /// false: free joints, as the ideal plant's.
    pub joint_stops: bool,
}

/// Thickness of the sole boxes, m: the box's bottom face is the sole rectangle, its top is
/// this much higher inside the foot. Thin so that it stays inside the foot, thick enough for
/// a robust box-ground manifold (its four bottom corners).
pub const SOLE_THICKNESS: f64 = 0.02;
/// Radius of the ball that carries the seat contact, m. Its lowest point is the
/// `sitting_point` when the torso is upright (the ball is centred this far above it along the
/// torso's z axis); a torso pitched by theta lowers the contact point by r (1 - cos theta) and
/// moves it by r sin theta (0.6 mm and 3.4 mm at 20 degrees).
pub const SEAT_BALL_RADIUS: f64 = 0.01;

impl Default for RapierSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            substeps: 1,
            solver_iterations: 4,
            mu_feet: 0.9,
            mu_chair: 0.5,
            chair_height: 0.6,
            seat_front_x: -0.24,
            gravity: None,
            tilt_threshold: 0.05,
            contact_frequency: 1000.0,
            contact_damping_ratio: 10.0,
            contact_preload_steps: 20,
            joint_stops: true,
        }
    }
}

impl RapierSettings {
    /// The engine step `dt / substeps`, s.
    pub fn engine_dt(&self) -> f64 {
        self.dt / self.substeps as f64
    }

    /// rapier's integration parameters for these settings: the engine step, the solver
    /// substeps, the contact stiffness and no contact recycling (rapier would otherwise reuse
    /// a pair's contact points while it moves less than 5 cm, the size of the slips this plant
    /// is for). The plant's contacts are all on its multibody, which rapier always solves with
    /// per-point Coulomb cones: they slide with exactly mu (tests/rapier_incline.rs). Free
    /// rigid bodies keep rapier's default `Simplified` friction (one cone per face contact),
    /// which slides with mu too; its per-point `Coulomb` model was measured to slide a box
    /// with 0.9 mu (the corners' friction impulses fan out and partly cancel).
    pub fn integration_parameters(&self) -> IntegrationParameters {
        IntegrationParameters {
            dt: self.engine_dt(),
            num_solver_iterations: self.solver_iterations,
            contact_recycling: false,
            static_contact_softness: SpringCoefficients::new(self.contact_frequency, self.contact_damping_ratio),
            ..IntegrationParameters::default()
        }
    }

    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), BuildError> {
        let bad = |name, value, rule| Err(BuildError::Setting { name, value, rule });
        let positive =
            [("dt", self.dt), ("contact_frequency", self.contact_frequency), ("tilt_threshold", self.tilt_threshold)];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return bad(name, value, "must be finite and positive");
            }
        }
        if self.substeps == 0 || self.substeps > 100_000 {
            return bad("substeps", self.substeps as f64, "must be between 1 and 1e5");
        }
        if self.contact_preload_steps > 100_000 {
            return bad("contact_preload_steps", self.contact_preload_steps as f64, "must be at most 1e5");
        }
        if self.solver_iterations == 0 || self.solver_iterations > 1_000 {
            return bad("solver_iterations", self.solver_iterations as f64, "must be between 1 and 1000");
        }
        let non_negative = [
            ("mu_feet", self.mu_feet),
            ("mu_chair", self.mu_chair),
            ("chair_height", self.chair_height),
            ("contact_damping_ratio", self.contact_damping_ratio),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return bad(name, value, "must be finite and non-negative");
            }
        }
        if !self.seat_front_x.is_finite() {
            return bad("seat_front_x", self.seat_front_x, "must be finite");
        }
        if let Some(g) = self.gravity {
            if let Some(&x) = g.iter().find(|x| !x.is_finite()) {
                return bad("gravity", x, "must be finite");
            }
        }
        Ok(())
    }
}
