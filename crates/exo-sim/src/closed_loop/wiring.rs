//! The loop's wiring, once: each tick the plant's output goes through the sensing to the
//! controller, the controller's command through the actuation back to the plant, the plan's
//! user force it publishes through the user's arms; the sample is recorded at the tick's end.
//!
//! ```text
//!   plant --output--> sensing --Sensors--> controller --u--> actuation --u_applied--+
//!     ^                                        |                                    |
//!     |                                        +--zeta_plan--> user --zeta_applied--+
//!     +-------------------------------- Inputs (u_applied, zeta_applied, spasticity)
//! ```

use std::time::Instant;

use exo_control::controller::Controller;
use exo_dynamics::Model;

use super::actuation::Actuation;
use super::geometry::Geometry;
use super::record::{ControllerInput, Sample};
use super::sensing::{Reading, SensorPath};
use super::user::UserArms;
use crate::error::SimError;
use crate::plants::{Inputs, LoopPlant, Slip, Violations};
use crate::scenario::SETTLE_S;

/// The most time an abort adds to a run past its duration, s: the longest return to the seat
/// (the sitting domain's duration, about 1 s) and its settling with a wide margin.
pub const ABORT_EXTENSION_MAX_S: f64 = 5.0;

/// The systems around the plant.
pub(super) struct Systems {
    /// The controller.
    pub ctrl: Controller,
    /// Plant output to the controller's frame (+ sensor faults).
    pub sensing: SensorPath,
    /// Command to delivered torques (+ actuator faults, spasticity).
    pub actuation: Actuation,
    /// The user's push.
    pub user: UserArms,
    /// The sample's CoM and ZMP.
    pub geometry: Geometry,
}

/// What a loop leaves for the [`super::Run`].
pub(super) struct Done {
    pub samples: Vec<Sample>,
    pub lift_off: Option<f64>,
    pub max_drift: f64,
    pub violations: Violations,
    pub slip: Option<Slip>,
    pub wall_s: f64,
    pub stopped: Option<String>,
    pub first_fault: Option<String>,
}

/// Runs `ticks` ticks on `plant` (its model `plant_model`), calling `progress` with the
/// fraction done every 100 ticks; a plant failure mid-run ends it (kept in `stopped`). When the
/// controller aborts, the run goes on until the abort's planned path has ended and
/// [`SETTLE_S`] more, but at most [`ABORT_EXTENSION_MAX_S`] past `ticks`.
pub(super) fn run<P: LoopPlant>(
    plant: P,
    plant_model: &Model,
    systems: Systems,
    ticks: usize,
    progress: &mut dyn FnMut(f64),
) -> Done {
    let mut plant = plant;
    let rested = plant.rest(&systems.actuation.spasticity);
    let mut lp = Loop {
        plant,
        plant_model,
        systems,
        samples: Vec::with_capacity(ticks),
        first_fault: None,
        lift_off: None,
        max_drift: 0.0,
    };
    let start = Instant::now();
    let kind = lp.plant.kind();
    let mut stopped = rested.err().map(|e| format!("at t = 0.000 s: {}", SimError::Plant { kind, source: e }));
    let dt = lp.plant.dt();
    let (mut limit, most) = (ticks, ticks + (ABORT_EXTENSION_MAX_S / dt).round() as usize);
    let mut k = 0;
    while k < limit {
        if stopped.is_some() {
            break;
        }
        let t = lp.plant.t();
        if let Err(e) = lp.tick() {
            stopped = Some(format!("at t = {t:.3} s: {e}"));
            break;
        }
        if let Some(a) = lp.systems.ctrl.command().abort {
            limit = limit.max((((a.path_end + SETTLE_S) / dt).ceil() as usize).min(most));
        }
        if k % 100 == 0 {
            progress((k as f64 / limit as f64).min(1.0));
        }
        k += 1;
    }
    progress(1.0);
    Done {
        wall_s: start.elapsed().as_secs_f64(),
        violations: lp.plant.violations(),
        slip: lp.plant.slip(),
        samples: lp.samples,
        lift_off: lp.lift_off,
        max_drift: lp.max_drift,
        stopped,
        first_fault: lp.first_fault,
    }
}

/// The loop's state across ticks.
struct Loop<'a, P> {
    plant: P,
    plant_model: &'a Model,
    systems: Systems,
    samples: Vec<Sample>,
    first_fault: Option<String>,
    lift_off: Option<f64>,
    max_drift: f64,
}

impl<P: LoopPlant> Loop<'_, P> {
    /// One tick (module docs); its sample appended.
    fn tick(&mut self) -> Result<(), SimError> {
        let Systems { ctrl, sensing, actuation, user, geometry } = &mut self.systems;
        let kind = self.plant.kind();
        let plant_err = |source| SimError::Plant { kind, source };
        let out = self.plant.output().map_err(plant_err)?;
        let t = out.t;
        let Reading { raw, sensors } = sensing.read(&out);
        // An error (the safe command) or a degradation the controller reports.
        let fault = match ctrl.step(&sensors, t) {
            Ok(c) => c.fault,
            Err(e) => Some(e),
        };
        if let Some(e) = fault {
            self.first_fault.get_or_insert_with(|| format!("at t = {t:.3} s: {e}"));
        }
        let cmd = *ctrl.command();
        let u_applied = actuation.delivered(&cmd.u, t);
        let zeta_applied = user.force(&cmd.zeta_plan);
        let inputs = Inputs::new(&u_applied, &zeta_applied).with_joint_torque(&actuation.spasticity);
        let end = self.plant.tick(&inputs).map_err(plant_err)?;
        if self.lift_off.is_none() {
            self.lift_off = end.lift_off;
        }
        self.max_drift = self.max_drift.max(end.drift_m);
        let mut sample = Sample {
            t: end.t,
            phase: cmd.phase,
            domain: cmd.domain,
            t_bez: cmd.t_bez,
            q: end.q,
            qdot: end.v,
            qddot: end.qdd,
            u: cmd.u,
            u_applied,
            zeta_expected: cmd.zeta,
            zeta_applied,
            contacts: end.contacts,
            gamma: end.gamma,
            zmp: [f64::NAN; 2],
            com: [0.0; 3],
            foot_cop_outside_m: [0.0; 2],
            y: cmd.y,
            ny: cmd.ny,
            status: cmd.status,
            iterations: cmd.iterations,
            fallback: cmd.fallback,
            fault: fault.is_some(),
            abort: cmd.abort,
            input: ControllerInput { t, sensors, raw },
        };
        geometry.fill(self.plant_model, &mut sample)?;
        self.samples.push(sample);
        Ok(())
    }
}
