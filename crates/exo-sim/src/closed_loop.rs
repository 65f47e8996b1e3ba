//! The closed loop (Section VI-D, Appendix D): the plant (its own model) and the controller
//! (the nominal model, the motion file) at the controller's rate with zero-order hold, wired
//! as systems with inputs and outputs ([`wiring`]):
//!
//! 1. [`sensing`]: the plant's output (its state and sensor readings) made into the
//!    controller's frame: joint encoders, the foot force sensors; the base pose and rate are
//!    the plant's (an ideal state estimator), or, with the scenario's sensor faults, the
//!    leg-kinematics estimate from the faulty readings, delayed by the latency;
//! 2. the controller's command ([`exo_control::controller::Controller::step`]); on a sensor
//!    fault (or one its watchdog finds) its safe command;
//! 3. [`actuation`]: the motors deliver `factor * u` (torque deficiency, then the torque
//!    ripple of the faults), the knees get the spasticity torque; [`user`]: the user's arms
//!    exert `scale * zeta*(t)`, the plan's user force the controller publishes (zero while
//!    stopping);
//! 4. the plant steps ([`crate::plants`]) and the sample is recorded at the tick's end
//!    ([`record`]; the CoM and ZMP from [`geometry`]): the ideal plant (RK4 substeps, the chair
//!    lift-off located in time; wrenches and accelerations under the held inputs) or the
//!    rapier plant ([`RunSettings::plant_kind`]: the tick's mean wrenches and accelerations,
//!    the contacts as they touch).
//!
//! [`simulate`] builds the plant, the controller and the systems of a scenario and runs them.

pub mod actuation;
pub mod geometry;
pub mod record;
pub mod sensing;
pub mod user;
pub mod wiring;

pub use actuation::Actuation;
pub use record::{ControllerInput, Run, Sample};
pub use sensing::{Reading, SensorPath};
pub use user::UserArms;

use std::path::Path;

use exo_control::controller::{ControlError, Controller, ControllerSettings};
use exo_control::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::{Data, Model};

use crate::error::SimError;
use crate::initial::{seated_pose, Soles};
use crate::plan;
use crate::plants::ideal::{IdealPlant, PlantSettings};
use crate::plants::rapier::{RapierLoop, RapierPlant, RapierSettings};
use crate::plants::{ContactSet, LoopPlant, PlantKind, Seat};
use crate::scenario::{Scenario, SETTLE_S};
use geometry::Geometry;
use wiring::Systems;

/// Rates and controller settings of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunSettings {
    /// The plant's settings (tick `dt`, substeps, friction of the violation checks). The friction
    /// is the motion's unless set here.
    pub plant: PlantSettings,
    /// The controller's settings.
    pub controller: ControllerSettings,
    /// Which plant (default the ideal one).
    pub plant_kind: PlantKind,
    /// The rapier plant's settings; its tick, friction and chair are the run's (`plant.dt`,
    /// `plant.friction`, the scenario's chair), the rest as given.
    pub rapier: RapierSettings,
}

fn load_model(path: &Path) -> Result<Model, SimError> {
    Model::from_urdf_file(path, Base::Floating).map_err(|source| SimError::Urdf { path: path.to_path_buf(), source })
}

/// Runs `scenario` with the repository at `root` (motion files, URDFs), calling `progress` with
/// the fraction done every 100 ticks.
pub fn simulate(
    root: &Path,
    scenario: &Scenario,
    settings: &RunSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, SimError> {
    scenario.validate()?;
    let plant_urdf = scenario.user.urdf(root);
    let plant_model = load_model(&plant_urdf)?;
    // The exo's coordinates before anything reads the model's frames (the ideal plant checks
    // them too; this names the joint for both plants).
    let kind = settings.plant_kind;
    let build_err = |source| SimError::Build { kind, source };
    let plant_err = |source| SimError::Plant { kind, source };
    plant_model.check_joint_order(&exo_dynamics::EXO_JOINT_ORDER).map_err(|e| build_err(e.into()))?;
    // The seat: the pinned motion's, or the plant's user's library motion at its chair.
    let (lib, seat_motion, seat_cells, chair_height) = match &scenario.motion_file {
        Some(file) => {
            let m = Motion::load(file)?;
            let h = scenario.chair_height.unwrap_or(m.meta.chair_height_m);
            (None, m, Vec::new(), h)
        }
        None => {
            let lib = plan::library(root)?;
            let h = scenario.chair_height.unwrap_or(plan::DEFAULT_CHAIR_HEIGHT_M);
            let (m, cells) = plan::seat(&lib, scenario, h)?;
            (Some(lib), m, cells, h)
        }
    };

    let plant_settings = settings.plant.with_friction_of(seat_motion.meta.friction);
    let fr = plant_settings.friction.unwrap_or(seat_motion.meta.friction);
    let first = seat_motion.domains.first().and_then(|d| d.knots.first()).ok_or(ControlError::NoKnots)?;
    let seat_urdf = root.join(&seat_motion.meta.urdf.file);
    // The rapier plant's ground and seat are real: another user's model seated at the motion's
    // knot may hold its feet above or in the ground (User 1: 4.4 cm above), so its pose is
    // re-solved with the soles on the ground (the ideal plant anchors the contacts where they
    // are, as the paper's simulator).
    let rapier_user = settings.plant_kind == PlantKind::Rapier && plant_urdf != seat_urdf;
    // A blend of two cells' seated knots is near, not on, the contacts (its soles 0.5 mm off
    // the ground at 0.625 m): solved again, the soles put on the ground.
    let blended = seat_cells.len() > 1;
    let soles = if settings.plant_kind == PlantKind::Rapier || blended { Soles::OnGround } else { Soles::AsInKnot };
    let on_knot = (chair_height - seat_motion.meta.chair_height_m).abs() < 1e-12 && !blended;
    let q0 = if !on_knot || rapier_user {
        seated_pose(&plant_model, &first.q, chair_height, soles)?
    } else {
        first.q.to_vec()
    };
    let mut plant = match kind {
        PlantKind::Ideal => {
            let mut plant = IdealPlant::new(plant_model.clone(), plant_settings).map_err(build_err)?;
            plant.set_state(&q0, &[0.0; 18], 0.0).map_err(plant_err)?;
            plant.set_contacts(ContactSet::Sitting).map_err(plant_err)?;
            // The seat where rapier's is, its top where the plant holds the person.
            let top_z = plant.anchors().chair.z;
            plant.set_seat(Some(Seat::ahead_of(seat_motion.meta.chair_point_m[0], top_z))).map_err(plant_err)?;
            BuiltPlant::Ideal(Box::new(plant))
        }
        PlantKind::Rapier => {
            let rapier_settings = RapierSettings {
                dt: plant_settings.dt,
                mu_feet: fr.mu_feet,
                mu_chair: fr.mu_chair,
                chair_height,
                seat_front_x: Seat::ahead_of(seat_motion.meta.chair_point_m[0], chair_height).front_x,
                ..settings.rapier
            };
            let mut plant = RapierPlant::new(&plant_model, rapier_settings).map_err(build_err)?;
            plant.set_state(&q0, &[0.0; 18], 0.0).map_err(plant_err)?;
            BuiltPlant::Rapier(Box::new(RapierLoop::new(plant, &plant_model).map_err(build_err)?))
        }
    };

    // The controller: on the pinned motion's model, or fitted to its user and choosing its
    // library motion by the chair it sees in its first sensor frame.
    let (motion, controller_urdf, library_plan) = match lib {
        None => {
            let urdf = root.join(&seat_motion.meta.urdf.file);
            (seat_motion, urdf, None)
        }
        Some(lib) => {
            let user = plan::controller_user(scenario)?;
            let urdf = plan::controller_urdf(root, &user);
            let model = load_model(&urdf)?;
            let p = plant.as_loop();
            let mut first_read = SensorPath::new(&model, scenario.faults, p.feet_anchors(), p.dt())?;
            let frame = first_read.read(&p.output().map_err(plant_err)?).sensors;
            let estimate = exo_control::chair_estimate::chair_height(&model, &mut Data::new(&model), &frame.q)?;
            let (m, p) = plan::controller_motion(&lib, scenario, estimate, chair_height, seat_cells)?;
            (m, urdf, Some(p))
        }
    };
    motion.check_urdf(&controller_urdf)?;
    let controller_model = load_model(&controller_urdf)?;
    let plan = motion.plan().map_err(ControlError::from)?;
    let ctrl = Controller::new(&controller_model, &plan, &settings.controller)?;
    let duration = scenario.duration.unwrap_or(motion.duration() + SETTLE_S);
    let dt = plant_settings.dt;
    let ticks = (duration / dt).round().max(1.0) as usize;
    let p = plant.as_loop();
    let systems = Systems {
        ctrl,
        sensing: SensorPath::new(&controller_model, scenario.faults, p.feet_anchors(), dt)?,
        actuation: Actuation::of(scenario),
        user: UserArms::of(scenario),
        geometry: Geometry::new(&plant_model)?,
    };
    let done = match plant {
        BuiltPlant::Ideal(p) => wiring::run(*p, &plant_model, systems, ticks, progress),
        BuiltPlant::Rapier(r) => wiring::run(*r, &plant_model, systems, ticks, progress),
    };
    Ok(Run {
        scenario: scenario.clone(),
        motion,
        plant_urdf,
        chair_height,
        plant_kind: kind,
        sim_s: done.samples.len() as f64 * dt,
        violations: done.violations,
        slip: done.slip,
        samples: done.samples,
        lift_off: done.lift_off,
        max_drift_m: done.max_drift,
        wall_s: done.wall_s,
        stopped: done.stopped,
        first_fault: done.first_fault,
        plan: library_plan,
    })
}

/// The plant of a run, of the kind its settings ask for.
enum BuiltPlant {
    // Boxed: both hold their fixed-size buffers inline (10-22 kB).
    Ideal(Box<IdealPlant>),
    Rapier(Box<RapierLoop>),
}

impl BuiltPlant {
    /// The plant as the loop drives it.
    fn as_loop(&mut self) -> &mut dyn LoopPlant {
        match self {
            BuiltPlant::Ideal(p) => p.as_mut(),
            BuiltPlant::Rapier(r) => r.as_mut(),
        }
    }
}
