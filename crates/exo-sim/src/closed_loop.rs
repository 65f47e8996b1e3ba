//! The closed loop (Section VI-D, Appendix D): the plant (its own model) and the controller
//! (the nominal model, the motion file) at the controller's rate with zero-order hold.
//!
//! Per tick of `dt` (default 1 ms):
//! 1. the sensors of the plant's state: joint encoders, the foot force sensors; the base pose
//!    and rate are the plant's (an ideal state estimator: IMU orientation and leg kinematics),
//!    or, with the scenario's sensor faults, what [`crate::faults::SensorPath`] reads;
//! 2. the controller's command ([`exo_control::controller::Controller::step`]); on a sensor
//!    fault (or one its watchdog finds) its safe command;
//! 3. the perturbations: the motors deliver `factor * u` (torque deficiency, then the torque
//!    ripple of the faults), the knees get
//!    the spasticity torque, the user's arms exert `scale * zeta*(t)`, the optimal user force
//!    of the domain being tracked (zero while stopping);
//! 4. the plant steps and the sample is recorded at the tick's end: the ideal plant (RK4
//!    substeps, the chair lift-off located in time; wrenches and accelerations under the held
//!    inputs) or the rapier plant ([`RunSettings::plant_kind`]: the tick's mean wrenches and
//!    accelerations, the contacts as they touch).

use std::path::{Path, PathBuf};
use std::time::Instant;

use exo_control::controller::{ControlError, Controller, ControllerSettings, Fallback, Phase, SoleRectangle};
use exo_control::motion::Contact;
use exo_control::qp::QpStatus;
use exo_control::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::{center_of_mass, frame_placement, Data, Model};
use nalgebra::Vector3;

use crate::error::SimError;
use crate::faults::{Faults, SensorPath};
use crate::initial::{seated_pose, Soles};
use crate::loop_plant::{LoopPlant, PlantKind, RapierLoop, Slip};
use crate::plan::{self, LibraryPlan};
use crate::plant::{BuildError, ContactSet, Inputs, Plant, PlantSettings, Violations, GAMMA_LEN};
use crate::rapier_plant::{RapierPlant, RapierSettings};
use crate::scenario::{Scenario, SETTLE_S};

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

/// One tick of a run, at its end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// The controller's stage during the tick.
    pub phase: Phase,
    /// The motion domain tracked (the number of domains while stopping).
    pub domain: usize,
    /// t_bez of the tracked domain (NaN while stopping).
    pub t_bez: f64,
    /// Positions and rates (18 each).
    pub q: [f64; 18],
    /// Rates.
    pub qdot: [f64; 18],
    /// Accelerations under the held inputs.
    pub qddot: [f64; 18],
    /// Commanded torques, N m.
    pub u: [f64; 12],
    /// Torques the motors delivered, N m (deficiency applied; spasticity not included).
    pub u_applied: [f64; 12],
    /// The user force the controller expected, torso axes, N.
    pub zeta_expected: [f64; 3],
    /// The user force applied, torso axes, N.
    pub zeta_applied: [f64; 3],
    /// The plant's contacts.
    pub contacts: ContactSet,
    /// The plant's contact wrenches (Gamma order, world axes; the chair's zero when standing).
    pub gamma: [f64; GAMMA_LEN],
    /// The ZMP of the plant's wrenches and the applied user force, world x, y, m.
    pub zmp: [f64; 2],
    /// Centre of mass, world, m.
    pub com: [f64; 3],
    /// How far each foot's centre of pressure (its own wrench's, sole axes) lies outside its
    /// sole rectangle, m (right, left; 0 inside or unloaded). A rigid foot on the ground
    /// cannot have it outside: the ideal plant's bilateral feet then pull, rapier's feet roll.
    pub foot_cop_outside_m: [f64; 2],
    /// Tracking errors (ny entries, zero-padded).
    pub y: [f64; 6],
    /// Number of outputs of the stage.
    pub ny: usize,
    /// The QP's status.
    pub status: QpStatus,
    /// Its iterations.
    pub iterations: u32,
    /// The controller's fallback.
    pub fallback: Fallback,
    /// A sensor fault the controller reported.
    pub fault: bool,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    /// What was simulated.
    pub scenario: Scenario,
    /// The motion file's content.
    pub motion: Motion,
    /// The plant's URDF.
    pub plant_urdf: PathBuf,
    /// The chair height, m.
    pub chair_height: f64,
    /// The samples, one a tick.
    pub samples: Vec<Sample>,
    /// When the plant's chair contact ended (eq. 6), s.
    pub lift_off: Option<f64>,
    /// Which plant ran.
    pub plant_kind: PlantKind,
    /// The ideal plant's own violation record (every substep sample; empty on rapier).
    pub violations: Violations,
    /// How far the rapier plant's contacts slid (`None` on the ideal plant).
    pub slip: Option<Slip>,
    /// The largest contact drift (ideal) or penetration (rapier) seen at a tick's end, m.
    pub max_drift_m: f64,
    /// Wall time of the loop, s.
    pub wall_s: f64,
    /// Simulated time, s.
    pub sim_s: f64,
    /// Why the run stopped before its duration: the plant's dynamics failed mid-run (a state
    /// that diverged, e.g. a singular mass matrix after a collapse). The run up to there is
    /// kept and judged; `None`: it ran to the end.
    pub stopped: Option<String>,
    /// The first fault the controller reported: `at t = ... s: message`.
    pub first_fault: Option<String>,
    /// How the controller's motion came from the library (`None`: a pinned motion file).
    pub plan: Option<LibraryPlan>,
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
    plant_model.check_joint_order(&exo_dynamics::EXO_JOINT_ORDER).map_err(BuildError::from)?;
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

    // The friction of the plant's checks: the settings', else the seat motion's.
    let mut plant_settings = settings.plant;
    let fr = plant_settings.friction.unwrap_or(seat_motion.meta.friction);
    plant_settings.friction = Some(fr);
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
    let mut plant = match settings.plant_kind {
        PlantKind::Ideal => {
            let mut plant = Plant::new(plant_model.clone(), plant_settings)?;
            plant.set_state(&q0, &[0.0; 18], 0.0)?;
            plant.set_contacts(ContactSet::Sitting)?;
            BuiltPlant::Ideal(Box::new(plant))
        }
        PlantKind::Rapier => {
            let rapier_settings = RapierSettings {
                dt: plant_settings.dt,
                mu_feet: fr.mu_feet,
                mu_chair: fr.mu_chair,
                chair_height,
                // The seat's front edge 0.2 m ahead of the optimisation's chair point.
                seat_front_x: seat_motion.meta.chair_point_m[0] + 0.2,
                ..settings.rapier
            };
            let mut plant = RapierPlant::new(&plant_model, rapier_settings)?;
            plant.set_state(&q0, &[0.0; 18], 0.0)?;
            BuiltPlant::Rapier(Box::new(RapierLoop::new(plant, &plant_model)?))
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
            let mut first_read = SensorPath::new(&plant_model, scenario.faults)?;
            let frame = match &mut plant {
                BuiltPlant::Ideal(p) => first_read.read(p.as_mut(), &plant_model)?,
                BuiltPlant::Rapier(r) => first_read.read(r.as_mut(), &plant_model)?,
            };
            let estimate = exo_control::chair_estimate::chair_height(&model, &mut Data::new(&model), &frame.q)?;
            let (m, p) = plan::controller_motion(&lib, scenario, estimate, chair_height, seat_cells)?;
            (m, urdf, Some(p))
        }
    };
    motion.check_urdf(&controller_urdf)?;
    let controller_model = load_model(&controller_urdf)?;
    let ctrl = Controller::new(&controller_model, &motion, &settings.controller)?;
    let duration = scenario.duration.unwrap_or(motion.duration() + SETTLE_S);
    let dt = plant_settings.dt;
    let ticks = (duration / dt).round().max(1.0) as usize;
    let perturbation = Perturbation {
        factors: scenario.torque_deficiency.map_or([1.0; 12], |d| d.factors()),
        spasticity: scenario.spasticity.map_or([0.0; 12], |s| s.joint_torque()),
        scale: scenario.user_force.scale(),
        faults: scenario.faults,
    };
    let parts = Parts {
        ctrl,
        sensing: SensorPath::new(&plant_model, scenario.faults)?,
        geometry: Geometry::new(&plant_model)?,
        perturbation,
        ticks,
    };
    let done = match plant {
        BuiltPlant::Ideal(p) => run_loop(*p, &plant_model, parts, progress),
        BuiltPlant::Rapier(r) => run_loop(*r, &plant_model, parts, progress),
    };
    Ok(Run {
        scenario: scenario.clone(),
        motion,
        plant_urdf,
        chair_height,
        plant_kind: settings.plant_kind,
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
    Ideal(Box<Plant>),
    Rapier(Box<RapierLoop>),
}

/// What a run's loop is made of besides the plant.
struct Parts {
    ctrl: Controller,
    sensing: SensorPath,
    geometry: Geometry,
    perturbation: Perturbation,
    ticks: usize,
}

/// What a loop leaves for the [`Run`].
struct Done {
    samples: Vec<Sample>,
    lift_off: Option<f64>,
    max_drift: f64,
    violations: Violations,
    slip: Option<Slip>,
    wall_s: f64,
    stopped: Option<String>,
    first_fault: Option<String>,
}

/// Runs the ticks on `plant`; a plant failure mid-run ends it (kept in `stopped`).
fn run_loop<P: LoopPlant>(plant: P, plant_model: &Model, parts: Parts, progress: &mut dyn FnMut(f64)) -> Done {
    let Parts { ctrl, sensing, geometry, perturbation, ticks } = parts;
    let mut lp = Loop {
        sensing,
        first_fault: None,
        geometry,
        plant,
        ctrl,
        plant_model,
        perturbation,
        samples: Vec::with_capacity(ticks),
        lift_off: None,
        max_drift: 0.0,
    };
    let start = Instant::now();
    let mut stopped = None;
    for k in 0..ticks {
        let t = lp.plant.t();
        if let Err(e) = lp.tick() {
            stopped = Some(format!("at t = {t:.3} s: {e}"));
            break;
        }
        if k % 100 == 0 {
            progress(k as f64 / ticks as f64);
        }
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

/// What the plant gets besides the controller's command (closed-loop step 3 of the module docs).
#[derive(Debug, Clone, Copy)]
struct Perturbation {
    factors: [f64; 12],
    spasticity: [f64; 12],
    scale: f64,
    faults: Faults,
}

/// The loop's state across ticks.
struct Loop<'a, P> {
    plant: P,
    ctrl: Controller,
    sensing: SensorPath,
    first_fault: Option<String>,
    geometry: Geometry,
    plant_model: &'a Model,
    perturbation: Perturbation,
    samples: Vec<Sample>,
    lift_off: Option<f64>,
    max_drift: f64,
}

impl<P: LoopPlant> Loop<'_, P> {
    /// One tick: sensors, controller, perturbations, plant step; its sample appended.
    fn tick(&mut self) -> Result<(), SimError> {
        let Loop {
            plant,
            ctrl,
            sensing,
            first_fault,
            geometry,
            plant_model,
            perturbation,
            samples,
            lift_off,
            max_drift,
        } = self;
        let Perturbation { factors, spasticity, scale, faults } = *perturbation;
        let t = plant.t();
        let sensors = sensing.read(plant, plant_model)?;
        // An error (the safe command) or a degradation the controller reports.
        let fault = match ctrl.step(&sensors, t) {
            Ok(c) => c.fault,
            Err(e) => Some(e),
        };
        if let Some(e) = fault {
            first_fault.get_or_insert_with(|| format!("at t = {t:.3} s: {e}"));
        }
        let fault = fault.is_some();
        let cmd = *ctrl.command();
        let zeta_star = match cmd.phase {
            Phase::Stopping => [0.0; 3],
            _ => ctrl.active().feedforward(t).1,
        };
        let zeta_applied = zeta_star.map(|z| scale * z);
        let mut u_applied = cmd.u;
        for (u, f) in u_applied.iter_mut().zip(factors) {
            *u *= f;
        }
        faults.ripple(&mut u_applied, t);
        let end = plant.tick(&Inputs::new(&u_applied, &zeta_applied).with_joint_torque(&spasticity))?;
        if lift_off.is_none() {
            *lift_off = end.lift_off;
        }
        *max_drift = max_drift.max(end.drift_m);
        let mut sample = Sample {
            t: plant.t(),
            phase: cmd.phase,
            domain: cmd.domain,
            t_bez: cmd.t_bez,
            q: [0.0; 18],
            qdot: [0.0; 18],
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
            fault,
        };
        sample.q.copy_from_slice(plant.q());
        sample.qdot.copy_from_slice(plant.v());
        geometry.fill(plant_model, &mut sample)?;
        samples.push(sample);
        Ok(())
    }
}

/// The frames a sample's ZMP and CoM need.
struct Geometry {
    data: Data,
    frames: [exo_dynamics::FrameId; 4],
    /// Each sole's rectangle in its own axes (the corner frames).
    soles: [SoleRectangle; 2],
}

impl Geometry {
    fn new(model: &Model) -> Result<Self, SimError> {
        let id = |n: &'static str| model.frame_id(n).ok_or(SimError::Control(ControlError::MissingFrame { name: n }));
        let soles = [
            SoleRectangle::from_model(model, Contact::RightFoot)?,
            SoleRectangle::from_model(model, Contact::LeftFoot)?,
        ];
        Ok(Geometry {
            data: Data::new(model),
            frames: [id("r_sole")?, id("l_sole")?, id("sitting_point")?, id("torso_top")?],
            soles,
        })
    }

    /// CoM and ZMP (DESIGN.md: total force f and moment n about the origin of the contact
    /// wrenches and the user force; P = (-n_y / f_z, n_x / f_z)).
    fn fill(&mut self, model: &Model, s: &mut Sample) -> Result<(), SimError> {
        let d = &mut self.data;
        s.com.copy_from_slice(center_of_mass(model, d, &s.q)?.as_slice());
        let mut f = Vector3::zeros();
        let mut n = Vector3::zeros();
        for (k, frame) in self.frames[..2].iter().enumerate() {
            let pose = frame_placement(model, d, &s.q, *frame)?;
            let p = pose.translation;
            let w = &s.gamma[6 * k..6 * k + 6];
            let force = Vector3::new(w[0], w[1], w[2]);
            let moment = Vector3::new(w[3], w[4], w[5]);
            f += force;
            n += p.cross(&force) + moment;
            // The foot's own centre of pressure, sole axes (moment about the sole origin).
            let (fs, ms) = (pose.rotation.transpose() * force, pose.rotation.transpose() * moment);
            if fs.z > 1.0 {
                s.foot_cop_outside_m[k] = self.soles[k].outside([-ms.y / fs.z, ms.x / fs.z]);
            }
        }
        if s.contacts == ContactSet::Sitting {
            let p = frame_placement(model, d, &s.q, self.frames[2])?.translation;
            let force = Vector3::new(s.gamma[12], s.gamma[13], s.gamma[14]);
            f += force;
            n += p.cross(&force);
        }
        let top = frame_placement(model, d, &s.q, self.frames[3])?;
        let zeta = top.rotation * Vector3::from(s.zeta_applied);
        f += zeta;
        n += top.translation.cross(&zeta);
        if f.z > 0.0 {
            s.zmp = [-n.y / f.z, n.x / f.z];
        }
        Ok(())
    }
}
