//! The plant: the exo-system's constrained rigid-body dynamics (Mungai & Grizzle 2021,
//! eq. 1-2) with the hybrid switch from sitting to standing (eq. 6), simulated with the
//! plant's own [`Model`] (which may differ from the controller's).
//!
//! - State: `q` (18: x, y, z, yaw, pitch, roll, then the 12 joints of
//!   [`exo_dynamics::EXO_JOINT_ORDER`]), `v = qdot` (same coordinates), time `t`, and the
//!   active [`ContactSet`] with its [`Anchors`].
//! - Inputs, held over a tick: joint torques `u` (12, N m, B = [0; I12]), the user force
//!   `zeta` (3, N, torso frame, applied at `torso_top`: generalised force J_ext^T R zeta) and
//!   optional extra joint torques (12, N m: perturbations such as knee spasticity).
//! - Dynamics: the KKT system of the active contacts, solved by the Schur complement with a
//!   tree-sparse L^T L factorisation of D and a Cholesky factorisation of J D^-1 J^T
//!   (`kkt` and `factor` modules); the wrenches equal a dense LU solve of the KKT matrix to
//!   ~1e-13 relative (tests/plant_contacts.rs).
//! - Drift: Baumgarte stabilisation of the anchored contacts' position and orientation
//!   errors, `phi'' + 2 omega phi' + omega^2 phi = 0` with omega = 0.05 / h (200 rad/s at the
//!   default 0.25 ms substep). Chosen over a projection because it costs nothing beyond the
//!   terms the KKT solve already has and keeps the integrator a plain RK4 (a projection after
//!   each step changes the state outside the ODE and needs its own Newton iteration on the
//!   contact positions); with omega h = 0.05 it is resolved by the step (20 substeps per
//!   time constant) and deep inside RK4's stability interval. RK4 keeps the contact
//!   acceleration at 0 at every stage, so the drift it absorbs is the O(h^5) local error:
//!   below 2e-7 m through a 1 s zero-torque collapse, ~1e-15 m holding a posture.
//!   A velocity that moves the contacts (after `set_state`) is removed with
//!   [`IdealPlant::project_velocity`] (a plastic impact).
//! - Integrator: classical fixed-step RK4 on (q, v), `substeps` per tick of `dt` (default
//!   4 x 0.25 ms per 1 ms tick), inputs held across them. Why RK4: between events the ODE is
//!   smooth and not stiff (the contacts are constraints, not springs), so an explicit order-4
//!   method is the cheapest that meets the issue's order >= 4: 4 KKT evaluations a substep,
//!   no Jacobian of the dynamics as an implicit method needs. It is self-starting (no history
//!   to rebuild after a lift-off, unlike a multistep method) and its error is far below what
//!   the metrics resolve: relative energy error 3e-13 over 2 s at 0.25 ms, 8e-11 at 1 ms,
//!   falling 16x per halving (tests/plant_energy.rs).
//! - Guard (eq. 6): while sitting, a chair vertical force reaching 0 inside a substep is
//!   located in time (the `guard` module: Illinois regula falsi on the substep fraction, to
//!   `event_time_tolerance`, default 1e-8 s) and the plant switches to standing there,
//!   keeping the feet's anchors; the rest of the substep runs standing. Reported as a
//!   [`LiftOff`] in the [`StepReport`]. The sign is sampled at substep ends, so a force
//!   that dips below 0 and comes back within one substep (0.25 ms) goes unseen. A force
//!   already <= 0 at a tick's start (the new inputs unload the chair at once) lifts off at
//!   that instant.
//! - Touchdown: while standing on a plant given a [`Seat`] ([`IdealPlant::set_seat`]), the
//!   `sitting_point` coming down through the seat's top over its rectangle is located in time
//!   as the lift-off is (the gap to the top crossing 0 inside a substep) and the plant
//!   switches to sitting there, the chair anchored where the point touched, by a plastic
//!   impact ([`IdealPlant::project_velocity`]'s projection: the point stops, feet included).
//!   So a controlled descent after lift-off can end seated, as on a real chair. Reported in
//!   [`StepReport::touchdown`]. Off with the guard, and without a seat (a plant alone).
//! - Violations: a foot's Fz < 0, friction-cone and torsion excesses, recorded, never acted
//!   on ([`Violations`]).
//! - Sensors: [`IdealPlant::read_sensors`].
//!
//! [`IdealPlant::step`] allocates nothing: every buffer is sized at construction (fixed-size
//! arrays and the dynamics [`exo_dynamics::Data`]). Bad input is a
//! [`PlantError`], never a panic, and leaves the state as it was.
//!
//! # Examples
//! ```
//! use exo_sim::plants::ideal::{IdealPlant, PlantSettings};
//! use exo_sim::plants::{ContactSet, Inputs};
//! let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf/exo_nominal.urdf");
//! let mut plant = IdealPlant::from_urdf(urdf, PlantSettings::default()).unwrap();
//! // Upright, soles flat on z = 0, at rest; both feet held where they are.
//! let mut data = exo_dynamics::Data::new(plant.model());
//! let q = exo_sim::model_summary::standing_configuration(plant.model(), &mut data).unwrap();
//! plant.set_state(&q, &[0.0; 18], 0.0).unwrap();
//! plant.set_contacts(ContactSet::Standing).unwrap();
//! // One 1 ms controller tick with zero torques and no user force.
//! let report = plant.step(&Inputs::new(&[0.0; 12], &[0.0; 3])).unwrap();
//! assert_eq!(report.contacts, ContactSet::Standing);
//! let sensors = plant.read_sensors().unwrap();
//! let load: f64 = sensors.feet.right.iter().chain(&sensors.feet.left).sum();
//! assert!(load > 0.0); // the ground carries the exo-system
//! ```

mod contacts;
mod factor;
mod gravity;
mod guard;
mod kkt;
mod loop_adapter;
mod settings;

pub use contacts::{Anchors, Drift};
pub use gravity::with_gravity;
pub use guard::LiftOff;
pub use settings::{PlantSettings, DEFAULT_FRICTION, MAX_BAUMGARTE_OMEGA_H};

use std::path::Path;

use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_placement, Data, DynError, FrameId, Model, EXO_JOINT_ORDER};
use nalgebra::Vector3;

use crate::plants::error::{copy_checked, frame, BuildError, PlantError, NON_FINITE};
use crate::plants::readings::{Readings, SensorSource, SoleSensors};
use crate::plants::seat::Seat;
use crate::plants::violations::Violations;
use crate::plants::wrenches::{ContactSet, Wrenches, GAMMA_LEN};
use crate::plants::Inputs;
use contacts::{foot_error, ContactFrames};
use kkt::{HeldInputs, Kkt, Vec18, VecGamma, NU, NV};

/// Number of generalised coordinates of the plant.
pub const NQ: usize = NV;
/// Number of actuated joints (length of `u`).
pub const NJ: usize = NU;

/// The constrained dynamics at one state for one set of inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// The accelerations qddot, in `q` order.
    pub qdd: [f64; NQ],
    /// The contact wrenches Gamma.
    pub wrenches: Wrenches,
}

/// What happened during one [`IdealPlant::step`] (or [`IdealPlant::advance`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The time at the end, s.
    pub t: f64,
    /// The contact set at the end.
    pub contacts: ContactSet,
    /// The chair lift-off, if it happened during this step.
    pub lift_off: Option<LiftOff>,
    /// When the person touched down on the seat during this step (module docs), s.
    pub touchdown: Option<f64>,
    /// The violations of this step's samples.
    pub violations: Violations,
}

/// A point of the trajectory: positions and velocities.
#[derive(Debug, Clone, Copy)]
struct State {
    q: Vec18,
    v: Vec18,
}

/// The simulated exo-system (module docs).
#[derive(Debug, Clone)]
pub struct IdealPlant {
    model: Model,
    settings: PlantSettings,
    omega: f64,
    kkt: Kkt,
    frames: ContactFrames,
    imu: FrameId,
    /// Right, left.
    soles: [SoleSensors; 2],
    state: State,
    t: f64,
    contacts: ContactSet,
    anchors: Anchors,
    guard: bool,
    /// The seat the person can touch down on after lift-off.
    seat: Option<Seat>,
    /// The sitting point's placement for the touchdown guard (apart from the KKT's data).
    seat_data: Data,
    /// Whether `kkt` holds the factorisation at (state, contacts).
    prepared: bool,
    /// The inputs last applied.
    inputs: HeldInputs,
    /// The evaluation at the current state with `inputs`, once known.
    last: Option<Evaluation>,
    violations: Violations,
}

impl IdealPlant {
    /// A plant of the floating-base model in the URDF at `path`.
    pub fn from_urdf(path: impl AsRef<Path>, settings: PlantSettings) -> Result<Self, BuildError> {
        Self::new(Model::from_urdf_file(path, Base::Floating)?, settings)
    }

    /// A plant of `model` (with the exo-system's coordinates and frames). Its state starts at
    /// q = 0, v = 0, t = 0 with no contact: set it with [`IdealPlant::set_state`] and
    /// [`IdealPlant::set_contacts`].
    pub fn new(model: Model, settings: PlantSettings) -> Result<Self, BuildError> {
        settings.validate()?;
        let model = match settings.gravity {
            Some(g) => with_gravity(&model, Vector3::from(g))?,
            None => model,
        };
        model.check_joint_order(&EXO_JOINT_ORDER)?;
        let frames = ContactFrames::new(&model)?;
        let imu = frame(&model, "imu")?;
        let soles = [SoleSensors::new(&model, "r")?, SoleSensors::new(&model, "l")?];
        let kkt = Kkt::new(&model, frames);
        let seat_data = Data::new(&model);
        let identity = exo_dynamics::Se3::IDENTITY;
        let mut plant = Self {
            model,
            settings,
            omega: settings.omega(),
            kkt,
            frames,
            imu,
            soles,
            state: State { q: Vec18::zeros(), v: Vec18::zeros() },
            t: 0.0,
            contacts: ContactSet::None,
            anchors: Anchors { right_foot: identity, left_foot: identity, chair: Vector3::zeros() },
            guard: settings.chair_guard,
            seat: None,
            seat_data,
            prepared: false,
            inputs: HeldInputs::ZERO,
            last: None,
            violations: Violations::default(),
        };
        plant.anchors = anchors_at(&plant.model, &mut plant.kkt.data, frames, &Vec18::zeros())?;
        Ok(plant)
    }

    /// The plant's model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &PlantSettings {
        &self.settings
    }

    /// The Baumgarte natural frequency in use, rad/s.
    pub fn baumgarte_omega(&self) -> f64 {
        self.omega
    }

    /// Positions q (18).
    pub fn q(&self) -> &[f64] {
        self.state.q.as_slice()
    }

    /// Velocities v = qdot (18).
    pub fn v(&self) -> &[f64] {
        self.state.v.as_slice()
    }

    /// Simulated time, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The active contacts.
    pub fn contacts(&self) -> ContactSet {
        self.contacts
    }

    /// Where the contacts are held.
    pub fn anchors(&self) -> &Anchors {
        &self.anchors
    }

    /// The violations recorded since construction or [`IdealPlant::reset_violations`].
    pub fn violations(&self) -> &Violations {
        &self.violations
    }

    /// Clears the recorded violations.
    pub fn reset_violations(&mut self) {
        self.violations = Violations::default();
    }

    /// Turns the chair guard on or off (off: the plant stays sitting whatever the chair force,
    /// for analysis).
    pub fn set_chair_guard(&mut self, on: bool) {
        self.guard = on;
    }

    /// Sets the seat the standing person touches down on (module docs); `None`: no seat.
    pub fn set_seat(&mut self, seat: Option<Seat>) -> Result<(), PlantError> {
        if let Some(s) = seat {
            for (arg, value) in [("seat.top_z", s.top_z), ("seat.front_x", s.front_x)] {
                if !value.is_finite() {
                    return Err(PlantError::Argument { arg, value, rule: "must be finite" });
                }
            }
        }
        self.seat = seat;
        Ok(())
    }

    /// The seat, if one is set.
    pub fn seat(&self) -> Option<Seat> {
        self.seat
    }

    /// The evaluation at the current state with the inputs last applied, if one was made
    /// (by [`IdealPlant::step`], [`IdealPlant::advance`] or [`IdealPlant::evaluate`]) since the state or
    /// the contacts were last set.
    pub fn last_evaluation(&self) -> Option<&Evaluation> {
        self.last.as_ref()
    }

    /// Sets the state and re-anchors the active contacts where their frames now are.
    pub fn set_state(&mut self, q: &[f64], v: &[f64], t: f64) -> Result<(), PlantError> {
        let mut s = State { q: Vec18::zeros(), v: Vec18::zeros() };
        copy_checked("q", q, s.q.as_mut_slice())?;
        copy_checked("v", v, s.v.as_mut_slice())?;
        if !t.is_finite() {
            return Err(PlantError::Argument { arg: "t", value: t, rule: "must be finite" });
        }
        self.anchors = anchors_at(&self.model, &mut self.kkt.data, self.frames, &s.q)?;
        self.state = s;
        self.t = t;
        self.prepared = false;
        self.last = None;
        Ok(())
    }

    /// Activates `contacts`, anchored where their frames are now (feet flat where they are,
    /// the chair point where it is).
    pub fn set_contacts(&mut self, contacts: ContactSet) -> Result<(), PlantError> {
        self.anchors = anchors_at(&self.model, &mut self.kkt.data, self.frames, &self.state.q)?;
        self.contacts = contacts;
        self.prepared = false;
        self.last = None;
        Ok(())
    }

    /// Makes the velocity consistent with the active contacts (`J v = 0`) by a plastic
    /// impact: `v+ = v - D^-1 J^T (J D^-1 J^T)^-1 J v`, the velocity change of an impulse
    /// through the contacts that leaves them at rest (the kinetic-energy-minimising
    /// projection). Use it after [`IdealPlant::set_state`] or [`IdealPlant::set_contacts`] with a
    /// velocity that moves a contact; otherwise the Baumgarte term pulls the contact back
    /// over a few 1/omega and it drifts meanwhile.
    pub fn project_velocity(&mut self) -> Result<(), PlantError> {
        let s = self.state;
        self.prepare(&s, self.contacts, self.t)?;
        let v = self.kkt.project(&s.v);
        self.prepared = false;
        self.state.v = v;
        self.last = None;
        Ok(())
    }

    /// The constrained dynamics (qddot and Gamma) at the current state for `inputs`, without
    /// stepping. The inputs become the ones the sensors read under.
    pub fn evaluate(&mut self, inputs: &Inputs<'_>) -> Result<Evaluation, PlantError> {
        let held = held(inputs)?;
        self.evaluate_held(&held)
    }

    /// One controller tick: `settings.substeps` RK4 substeps covering `settings.dt`, inputs
    /// held. Allocation-free.
    pub fn step(&mut self, inputs: &Inputs<'_>) -> Result<StepReport, PlantError> {
        let held = held(inputs)?;
        self.run(&held, self.settings.substeps as u64, self.settings.substep())
    }

    /// Advances by `duration` with the inputs held, in equal RK4 substeps no longer than the
    /// settings' substep.
    pub fn advance(&mut self, inputs: &Inputs<'_>, duration: f64) -> Result<StepReport, PlantError> {
        let held = held(inputs)?;
        let h = self.settings.substep();
        let n = (duration / h * (1.0 - 1e-12)).ceil().max(1.0);
        if !(duration.is_finite() && duration > 0.0 && n <= 1e12) {
            return Err(PlantError::Argument {
                arg: "duration",
                value: duration,
                rule: "must be positive, finite and at most 1e12 substeps",
            });
        }
        self.run(&held, n as u64, duration / n)
    }

    /// The current distance of the active contacts from their anchors.
    pub fn constraint_drift(&mut self) -> Result<Drift, PlantError> {
        let qs = self.state.q.as_slice();
        let (model, data, f) = (&self.model, &mut self.kkt.data, self.frames);
        let mut d = Drift::default();
        if self.contacts.feet() {
            for (id, anchor) in [(f.right_sole, &self.anchors.right_foot), (f.left_sole, &self.anchors.left_foot)] {
                let e = foot_error(anchor, &frame_placement(model, data, qs, id)?);
                d.position_m = d.position_m.max(Vector3::new(e[0], e[1], e[2]).norm());
                d.orientation_rad = d.orientation_rad.max(Vector3::new(e[3], e[4], e[5]).norm());
            }
        }
        if self.contacts.chair() {
            let p = frame_placement(model, data, qs, f.sitting_point)?.translation;
            d.position_m = d.position_m.max((p - self.anchors.chair).norm());
        }
        Ok(d)
    }

    /// The inputs held before the first step (default: none): the first readings are the
    /// wrenches under them. An error for a mis-sized or non-finite input.
    pub fn set_rest_inputs(&mut self, inputs: &Inputs<'_>) -> Result<(), PlantError> {
        self.inputs = held(inputs)?;
        self.last = None;
        Ok(())
    }

    /// The sensors at the current state. The force sensors and the seat read the contact
    /// wrenches under the inputs last applied (zero before any), i.e. after a step, the
    /// wrenches at its end.
    pub fn read_sensors(&mut self) -> Result<Readings, PlantError> {
        let eval = match self.last {
            Some(e) => e,
            None => {
                let held = self.inputs;
                self.evaluate_held(&held)?
            }
        };
        let reading = SensorSource {
            q: self.state.q.as_slice(),
            v: self.state.v.as_slice(),
            t: self.t,
            imu: self.imu,
            soles: &self.soles,
            wrenches: [eval.wrenches.right_foot(), eval.wrenches.left_foot()],
            seat_force: self.contacts.chair().then(|| eval.wrenches.chair_fz()),
        };
        Ok(reading.read(&self.model, &mut self.kkt.data)?)
    }

    fn evaluate_held(&mut self, held: &HeldInputs) -> Result<Evaluation, PlantError> {
        if !self.prepared {
            let s = self.state;
            self.prepare(&s, self.contacts, self.t)?;
            self.prepared = true;
        }
        let (qdd, gamma) = self.kkt.solve(held);
        check_finite(&qdd, &gamma, self.t)?;
        let e = evaluation(&qdd, &gamma, self.contacts);
        self.inputs = *held;
        self.last = Some(e);
        Ok(e)
    }

    /// `n` RK4 substeps of `h` from the current state with `inputs` held; commits only on
    /// success.
    fn run(&mut self, inputs: &HeldInputs, n: u64, h: f64) -> Result<StepReport, PlantError> {
        let t0 = self.t;
        let friction = self.settings.friction.unwrap_or(DEFAULT_FRICTION);
        let s_tol = self.settings.event_time_tolerance / h;
        let mut st = self.state;
        let mut contacts = self.contacts;
        let mut t = t0;
        let mut lift_off = None;
        let mut touchdown = None;
        let mut viol = Violations::default();
        // The sitting point's height over the seat at the substep's start, while it can touch
        // down.
        let mut gap = self.seat_gap(&st, contacts)?;

        // k1 of the first substep: the factorisation at the current state may be cached (it
        // does not depend on the inputs); the solve is redone for the new inputs.
        if !self.prepared {
            self.prepare(&st, contacts, t)?;
        }
        self.prepared = false;
        let (mut a, mut g) = self.kkt.solve(inputs);
        check_finite(&a, &g, t)?;
        viol.check(&wrenches(&g, contacts), &friction);

        for i in 0..n {
            let sitting_guard = self.guard && contacts.chair();
            if sitting_guard && g[14] <= 0.0 {
                // Lift-off at the substep's start (the inputs just changed).
                lift_off = Some(LiftOff { time: t, bracket: [t, t], chair_fz: g[14], trials: 0 });
                contacts = ContactSet::Standing;
                self.prepare(&st, contacts, t)?;
                (a, g) = self.kkt.solve(inputs);
                viol.check(&wrenches(&g, contacts), &friction);
            }
            let t_end = t0 + (i + 1) as f64 * h;
            let mut end_gap = None;
            let mut end = self.rk4(&st, &a, h, contacts, inputs, t)?;
            self.prepare(&end, contacts, t_end)?;
            let (mut a_end, mut g_end) = self.kkt.solve(inputs);
            if self.guard && contacts.chair() && g_end[14] <= 0.0 && g_end[14].is_finite() {
                let (start, a0, ts) = (st, a, t);
                let c = guard::locate(g[14], g_end[14], end, s_tol, |s| {
                    let y = self.rk4(&start, &a0, s * h, ContactSet::Sitting, inputs, ts)?;
                    self.prepare(&y, ContactSet::Sitting, ts + s * h)?;
                    Ok((self.kkt.solve(inputs).1[14], y))
                })?;
                let te = t + c.s_hi * h;
                lift_off =
                    Some(LiftOff { time: te, bracket: [t + c.s_lo * h, te], chair_fz: c.g_hi, trials: c.trials });
                contacts = ContactSet::Standing;
                self.prepare(&c.state_hi, contacts, te)?;
                let (ae, ge) = self.kkt.solve(inputs);
                viol.check(&wrenches(&ge, contacts), &friction);
                let rest = (1.0 - c.s_hi) * h;
                end = if rest > 0.0 { self.rk4(&c.state_hi, &ae, rest, contacts, inputs, te)? } else { c.state_hi };
                self.prepare(&end, contacts, t_end)?;
                (a_end, g_end) = self.kkt.solve(inputs);
            } else if let (Some(g0), Some(seat)) = (gap, self.seat) {
                let g1 = self.seat_gap(&end, contacts)?.unwrap_or(f64::NAN);
                end_gap = Some(g1);
                if g0 > 0.0 && g1 <= 0.0 {
                    let (start, a0, ts) = (st, a, t);
                    let c = guard::locate(g0, g1, end, s_tol, |s| {
                        let y = self.rk4(&start, &a0, s * h, ContactSet::Standing, inputs, ts)?;
                        Ok((self.seat_gap(&y, ContactSet::Standing)?.unwrap_or(f64::NAN), y))
                    })?;
                    let p = self.sitting_point(&c.state_hi)?;
                    if seat.is_over(&p) {
                        end_gap = None;
                        let te = t + c.s_hi * h;
                        touchdown = Some(te);
                        contacts = ContactSet::Sitting;
                        self.anchors.chair = p;
                        self.prepare(&c.state_hi, contacts, te)?;
                        let hit = State { q: c.state_hi.q, v: self.kkt.project(&c.state_hi.v) };
                        self.prepare(&hit, contacts, te)?;
                        let (ae, ge) = self.kkt.solve(inputs);
                        viol.check(&wrenches(&ge, contacts), &friction);
                        let rest = (1.0 - c.s_hi) * h;
                        end = if rest > 0.0 { self.rk4(&hit, &ae, rest, contacts, inputs, te)? } else { hit };
                        self.prepare(&end, contacts, t_end)?;
                        (a_end, g_end) = self.kkt.solve(inputs);
                    }
                }
            }
            check_finite(&a_end, &g_end, t_end)?;
            viol.check(&wrenches(&g_end, contacts), &friction);
            st = end;
            t = t_end;
            a = a_end;
            g = g_end;
            // The end's gap, measured above unless an event changed the contacts.
            gap = match end_gap {
                Some(g) => Some(g),
                None => self.seat_gap(&st, contacts)?,
            };
        }

        self.state = st;
        self.t = t;
        self.contacts = contacts;
        self.prepared = true;
        self.inputs = *inputs;
        self.last = Some(evaluation(&a, &g, contacts));
        self.violations.merge(&viol);
        Ok(StepReport { t, contacts, lift_off, touchdown, violations: viol })
    }

    /// One classical RK4 step of `h` from `y0`, whose acceleration `a0` is known.
    fn rk4(
        &mut self,
        y0: &State,
        a0: &Vec18,
        h: f64,
        contacts: ContactSet,
        inputs: &HeldInputs,
        t: f64,
    ) -> Result<State, PlantError> {
        let hh = 0.5 * h;
        let s2 = State { q: y0.q + y0.v * hh, v: y0.v + a0 * hh };
        let a2 = self.acceleration(&s2, contacts, inputs, t + hh)?;
        let s3 = State { q: y0.q + s2.v * hh, v: y0.v + a2 * hh };
        let a3 = self.acceleration(&s3, contacts, inputs, t + hh)?;
        let s4 = State { q: y0.q + s3.v * h, v: y0.v + a3 * h };
        let a4 = self.acceleration(&s4, contacts, inputs, t + h)?;
        let w = h / 6.0;
        Ok(State { q: y0.q + (y0.v + (s2.v + s3.v) * 2.0 + s4.v) * w, v: y0.v + (a0 + (a2 + a3) * 2.0 + a4) * w })
    }

    fn acceleration(
        &mut self,
        s: &State,
        contacts: ContactSet,
        inputs: &HeldInputs,
        t: f64,
    ) -> Result<Vec18, PlantError> {
        self.prepare(s, contacts, t)?;
        Ok(self.kkt.solve(inputs).0)
    }

    /// The sitting point's height over the seat at `s`, while standing with a seat and the
    /// guard on (else `None`: no touchdown to watch for).
    fn seat_gap(&mut self, s: &State, contacts: ContactSet) -> Result<Option<f64>, PlantError> {
        match self.seat {
            Some(seat) if self.guard && contacts == ContactSet::Standing => Ok(Some(seat.gap(&self.sitting_point(s)?))),
            _ => Ok(None),
        }
    }

    fn sitting_point(&mut self, s: &State) -> Result<Vector3<f64>, PlantError> {
        Ok(frame_placement(&self.model, &mut self.seat_data, s.q.as_slice(), self.frames.sitting_point)?.translation)
    }

    fn prepare(&mut self, s: &State, contacts: ContactSet, t: f64) -> Result<(), PlantError> {
        if !(s.q.iter().all(|x| x.is_finite()) && s.v.iter().all(|x| x.is_finite())) {
            return Err(PlantError::Diverged { how: NON_FINITE, t });
        }
        self.kkt.prepare(&self.model, &s.q, &s.v, contacts, &self.anchors, self.omega, t)
    }
}

/// The contact frames' placements at `q`.
fn anchors_at(model: &Model, data: &mut Data, f: ContactFrames, q: &Vec18) -> Result<Anchors, DynError> {
    let qs = q.as_slice();
    Ok(Anchors {
        right_foot: frame_placement(model, data, qs, f.right_sole)?,
        left_foot: frame_placement(model, data, qs, f.left_sole)?,
        chair: frame_placement(model, data, qs, f.sitting_point)?.translation,
    })
}

fn wrenches(g: &VecGamma, contacts: ContactSet) -> Wrenches {
    let mut gamma = [0.0; GAMMA_LEN];
    gamma.copy_from_slice(g.as_slice());
    Wrenches { gamma, contacts }
}

fn evaluation(a: &Vec18, g: &VecGamma, contacts: ContactSet) -> Evaluation {
    let mut qdd = [0.0; NQ];
    qdd.copy_from_slice(a.as_slice());
    Evaluation { qdd, wrenches: wrenches(g, contacts) }
}

fn check_finite(a: &Vec18, g: &VecGamma, t: f64) -> Result<(), PlantError> {
    if a.iter().chain(g.iter()).all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(PlantError::Diverged { how: NON_FINITE, t })
    }
}

/// The inputs held over a tick, checked.
fn held(inputs: &Inputs<'_>) -> Result<HeldInputs, PlantError> {
    let mut h = HeldInputs::ZERO;
    copy_checked("u", inputs.u, &mut h.u)?;
    copy_checked("zeta", inputs.zeta, &mut h.zeta)?;
    if let Some(x) = inputs.joint_torque {
        copy_checked("joint_torque", x, &mut h.joint_torque)?;
    }
    Ok(h)
}
