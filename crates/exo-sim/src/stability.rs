//! Local stability of the standing controller (Section VI-C): the Jacobian linearisation of the
//! closed loop under SP (eq. 44, Appendix C) about its equilibrium x_eq, and its eigenvalues.
//!
//! The paper's recipe, step by step:
//! 1. x_eq: the last knot's q at rest (the SP set point, eq. 35). The plant is the closed loop's
//!    during stopping: both feet held (12 constraint rows), torques u(x) of a fresh SP solve,
//!    and the user force the closed loop applies while stopping, zero
//!    ([`crate::closed_loop`]). With zero user force the last knot is not exactly at rest
//!    (the SP QP expects a small zeta, see [`Stability::zeta_expected_n`]), so x_eq is found by
//!    simulating that closed loop from the knot to rest and polished by Newton steps in the null
//!    space ([`Stability::knot_qdd_norm`] and [`Stability::eq_shift`] report both).
//! 2. N: an orthonormal basis (18 x 6) of the null space of the contact Jacobian J (12 x 18,
//!    both soles, world axes) at x_eq, from an SVD, turned so that J_h N is symmetric positive
//!    definite (the SVD's basis of a six-fold zero singular value is arbitrary; this one is
//!    unique, so A_lin's entries compare across runs and step sizes).
//! 3. Symmetric differences: the state x = (q, qdot) is perturbed by +-h along N's columns, in
//!    positions and in velocities (12 directions), and qddot(x) of the closed loop evaluated.
//!    The plant's Baumgarte term 2 omega J qdot + omega^2 phi is zero at every evaluation:
//!    `IdealPlant::set_state` anchors the feet where the perturbed q puts them (phi = 0), and
//!    J qdot = 0 along the perturbations (qdot = 0 for a position one, qdot in null(J) for a
//!    velocity one). A position perturbation N a moves the feet off the constraint manifold by
//!    O(a^2), alike for +a and -a: the symmetric difference cancels it (error O(h^2)).
//! 4. The derivative (36 x 12) is projected orthogonally onto the null space,
//!    A_lin = diag(N^T, N^T) [0, N; dqddot/da, dqddot/db], a 12 x 12 matrix over the reduced
//!    positions and velocities (6 DoF); its eigenvalues by a real Schur decomposition.
//!
//! The SP's integral on the mean knee is held at zero (the paper linearises the floating-base
//! model's state only): every evaluation restarts the SP controller ([`DomainController::start`]
//! clears the integral, and the first tick after it does not integrate).
//!
//! Closed form: the six outputs of eq. 35 span the six DoF (J_h N is invertible), so the QP's
//! equality rows fix qddot whatever its active set; with the controller's own model and user
//! force in the plant, the output dynamics are ydd = -Kp y - Kd ydot (eq. 18), so
//! A_lin = [0, I; -M^-1 Kp M, -M^-1 Kd M] with M = J_h N, eigenvalues the roots of
//! s^2 + kd s + kp per output (the double root -10 with the default gains).
//! [`Stability::closed_form`] compares. The loop that runs departs from it by the user force
//! the QP expects (and varies with the state) but the plant does not get, a few per cent of
//! A_lin on our model; [`UserForce::Expected`] removes it.

use std::path::Path;

use exo_control::bezier::Reanchor;
use exo_control::controller::{ControlError, ControllerSettings, DomainCommand, DomainController, Fallback};
use exo_control::outputs::{OutputSet, OutputTerms};
use exo_control::qp::QpSettings;
use exo_control::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_jacobian, Data, Model};
use nalgebra::{DMatrix, SMatrix, SVector};
use serde::Serialize;

use crate::error::SimError;
use crate::plants::ideal::{IdealPlant, PlantSettings};
use crate::plants::{ContactSet, Inputs, PlantError, PlantKind};
use crate::scenario::MotionChoice;

/// Generalised coordinates.
const NV: usize = exo_dynamics::EXO_NQ;
/// Contact constraint rows while standing (two flat feet).
const NC: usize = 12;
/// Degrees of freedom left by the contacts.
pub const NDOF: usize = NV - NC;
/// Dimension of the reduced state (positions and velocities).
pub const NSTATE: usize = 2 * NDOF;

type Vec18 = SVector<f64, NV>;
type Basis = SMatrix<f64, NV, NDOF>;
type Square = SMatrix<f64, NSTATE, NSTATE>;

/// Which user force the plant gets in the linearised loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UserForce {
    /// Zero, as the closed loop applies while stopping (the default: the loop that runs).
    #[default]
    Zero,
    /// The force the SP QP expects: the ideal loop of the closed form (a check).
    Expected,
}

/// Settings of the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilitySettings {
    /// The controller's settings; SP is built as the supervisor builds it, from `domain` and `sp`
    /// (default [`ControllerSettings::default`]).
    pub controller: ControllerSettings,
    /// The QP solver's tolerances for the analysis (default 1e-10 gap, 1e-10 feasibility, 200
    /// iterations, iterative refinement). The law is the QP's minimiser; the controller's
    /// real-time tolerances (1e-6) leave x up to ~1e-4 from it, noise a difference quotient
    /// divides by h. `None`: the controller's own.
    pub qp: Option<QpSettings>,
    /// The perturbation h along each unit null-space direction, m or rad (positions) and m/s or
    /// rad/s (velocities) (default 1e-5; > 0).
    pub step: f64,
    /// The plant's settings (its dt is the equilibrium search's tick; default
    /// [`PlantSettings::default`], friction the motion's).
    pub plant: PlantSettings,
    /// The user force the plant gets (default [`UserForce::Zero`], the closed loop's).
    pub user_force: UserForce,
    /// Simulated time of the closed loop from the knot to rest, s (default 4; >= 0).
    pub settle_s: f64,
    /// Newton steps polishing x_eq after the simulation (default 3).
    pub newton_steps: usize,
}

impl Default for StabilitySettings {
    fn default() -> Self {
        StabilitySettings {
            controller: ControllerSettings::default(),
            qp: Some(analysis_qp()),
            step: 1e-5,
            plant: PlantSettings::default(),
            user_force: UserForce::Zero,
            settle_s: 4.0,
            newton_steps: 3,
        }
    }
}

/// The QP settings of the analysis (see [`StabilitySettings::qp`]).
pub fn analysis_qp() -> QpSettings {
    QpSettings {
        max_iter: 200,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        tol_infeas_abs: 1e-10,
        tol_infeas_rel: 1e-10,
        iterative_refinement: true,
        ..QpSettings::default()
    }
}

/// The closed-form linearisation of the ideal loop (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosedForm {
    /// The roots of s^2 + kd_i s + kp_i for each output i, (re, im), 12 entries.
    pub eigenvalues: Vec<[f64; 2]>,
    /// A_cf = [0, I; -M^-1 Kp M, -M^-1 Kd M], M = J_h N (12 x 12, rows).
    pub a_lin: Vec<Vec<f64>>,
    /// |A_lin - A_cf| / |A_cf|, Frobenius norms (invariant under a change of null-space basis).
    pub relative_deviation: f64,
}

/// The linearisation of one motion's SP closed loop (Section VI-C).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// The motion file's name.
    pub motion: String,
    /// The eigenvalues of A_lin, (re, im), sorted by real part then imaginary part.
    pub eigenvalues: Vec<[f64; 2]>,
    /// The largest real part (negative: locally exponentially stable, Khalil Thm. 4.6-4.7).
    pub max_real_part: f64,
    /// A_lin (12 x 12, rows): reduced positions (N^T dq), then reduced velocities.
    pub a_lin: Vec<Vec<f64>>,
    /// The equilibrium's q (18); its qdot is zero.
    pub q_eq: Vec<f64>,
    /// The null-space basis N (18 x 6, rows of q).
    pub null_basis: Vec<Vec<f64>>,
    /// The smallest of J's 12 singular values and the largest of the six others at x_eq.
    pub contact_singular_values: [f64; 2],
    /// |qddot| at the last knot at rest under SP.
    pub knot_qdd_norm: f64,
    /// |qddot| at rest at the end of the closed-loop simulation from the knot (before Newton).
    pub settled_qdd_norm: f64,
    /// |qddot| at x_eq (the residual left by the search).
    pub eq_qdd_norm: f64,
    /// |q_eq - q_knot|, m and rad mixed.
    pub eq_shift: f64,
    /// The set-point error y at x_eq (eq. 35's six outputs).
    pub y_eq: Vec<f64>,
    /// The user force the SP QP expects at x_eq, torso axes, N.
    pub zeta_expected_n: [f64; 3],
    /// The user force the plant gets.
    pub user_force: UserForce,
    /// The perturbation h.
    pub step: f64,
    /// |(I - N N^T) dqddot| / |dqddot|: how far the derivative leaves the null space (~0 when
    /// x_eq is an equilibrium).
    pub off_null_space: f64,
    /// The ideal loop's closed form, compared.
    pub closed_form: ClosedForm,
}

/// Why the analysis failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StabilityError {
    /// Loading the motion or the model, or a plant or controller call, failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A setting is out of range.
    #[error("stability setting `{0}` is out of range")]
    Setting(&'static str),
    /// The SP QP was not solved at a state of the analysis (a fallback acted): u(x) is not the
    /// law's there.
    #[error("the SP QP used the `{fallback}` fallback at a state of the linearisation")]
    Fallback {
        /// The fallback's name.
        fallback: &'static str,
    },
    /// A decomposition did not converge or J lost rank.
    #[error("numerical failure: {0}")]
    Numerical(&'static str),
}

impl From<PlantError> for StabilityError {
    fn from(e: PlantError) -> Self {
        StabilityError::Sim(SimError::Plant { kind: PlantKind::Ideal, source: e })
    }
}

impl From<ControlError> for StabilityError {
    fn from(e: ControlError) -> Self {
        StabilityError::Sim(SimError::Control(e))
    }
}

impl From<exo_dynamics::DynError> for StabilityError {
    fn from(e: exo_dynamics::DynError) -> Self {
        StabilityError::Sim(SimError::Dynamics(e))
    }
}

/// Linearises the SP closed loop of the committed `motion` of the repository at `root` on the
/// nominal model (the motion's URDF, in the plant and in the controller).
pub fn linearise(root: &Path, motion: MotionChoice, settings: &StabilitySettings) -> Result<Stability, StabilityError> {
    let motion = Motion::load(root.join(motion.file())).map_err(SimError::from)?;
    let urdf = root.join(&motion.meta.urdf.file);
    motion.check_urdf(&urdf).map_err(SimError::from)?;
    let model =
        Model::from_urdf_file(&urdf, Base::Floating).map_err(|source| SimError::Urdf { path: urdf.clone(), source })?;
    linearise_motion(&model, &model, &motion, settings)
}

/// As [`linearise`] with the models given: `controller_model` (the motion's), `plant_model`.
pub fn linearise_motion(
    controller_model: &Model,
    plant_model: &Model,
    motion: &Motion,
    settings: &StabilitySettings,
) -> Result<Stability, StabilityError> {
    if !(settings.step.is_finite() && settings.step > 0.0) {
        return Err(StabilityError::Setting("step"));
    }
    if !(settings.settle_s.is_finite() && settings.settle_s >= 0.0) {
        return Err(StabilityError::Setting("settle_s"));
    }
    let knot = motion
        .domains
        .last()
        .and_then(|d| d.knots.last())
        .ok_or(StabilityError::Sim(SimError::Control(ControlError::NoKnots)))?;
    let mut cl = Loop::new(controller_model, plant_model, motion, &knot.q, settings)?;
    let q_knot = Vec18::from_column_slice(&knot.q);
    let knot_qdd_norm = cl.qdd(&q_knot, &Vec18::zeros())?.0.norm();

    // x_eq: the closed loop from the knot to rest, then Newton in the null space.
    let mut q_eq = cl.settle(&q_knot, settings.settle_s)?;
    let settled_qdd_norm = cl.qdd(&q_eq, &Vec18::zeros())?.0.norm();
    for _ in 0..settings.newton_steps {
        let n = cl.null_basis(&q_eq)?.0;
        let k = n.transpose() * cl.derivative(&q_eq, &n, settings.step)?.fixed_view::<NV, NDOF>(0, 0);
        let r = n.transpose() * cl.qdd(&q_eq, &Vec18::zeros())?.0;
        let da = k.lu().solve(&(-r)).ok_or(StabilityError::Numerical("singular stiffness in the Newton step"))?;
        q_eq += n * da;
    }
    let (qdd_eq, cmd_eq) = cl.qdd(&q_eq, &Vec18::zeros())?;

    let (n, contact_singular_values) = cl.null_basis(&q_eq)?;
    let d = cl.derivative(&q_eq, &n, settings.step)?;
    let projected = n.transpose() * d;
    let off = (d - n * projected).norm() / d.norm().max(f64::MIN_POSITIVE);
    let mut a = Square::zeros();
    a.fixed_view_mut::<NDOF, NDOF>(0, NDOF).copy_from(&SMatrix::<f64, NDOF, NDOF>::identity());
    a.fixed_view_mut::<NDOF, NSTATE>(NDOF, 0).copy_from(&projected);
    let eigenvalues = eigenvalues(&a)?;
    let max_real_part = eigenvalues.iter().map(|e| e[0]).fold(f64::NEG_INFINITY, f64::max);

    let closed_form = closed_form(controller_model, &q_eq, &n, &settings.controller, &a)?;
    Ok(Stability {
        motion: motion.file.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
        eigenvalues,
        max_real_part,
        a_lin: rows(&a),
        q_eq: q_eq.as_slice().to_vec(),
        null_basis: rows(&n),
        contact_singular_values,
        knot_qdd_norm,
        settled_qdd_norm,
        eq_qdd_norm: qdd_eq.norm(),
        eq_shift: (q_eq - q_knot).norm(),
        y_eq: cmd_eq.y[..6].to_vec(),
        zeta_expected_n: cmd_eq.zeta,
        user_force: settings.user_force,
        step: settings.step,
        off_null_space: off,
        closed_form,
    })
}

/// The eigenvalues of a 12 x 12 real matrix (real Schur decomposition), (re, im), sorted by
/// real part, then imaginary part.
pub fn eigenvalues(a: &SMatrix<f64, NSTATE, NSTATE>) -> Result<Vec<[f64; 2]>, StabilityError> {
    let schur = nalgebra::linalg::Schur::try_new(*a, f64::EPSILON, 10_000)
        .ok_or(StabilityError::Numerical("the Schur decomposition did not converge"))?;
    let mut e: Vec<[f64; 2]> = schur.complex_eigenvalues().iter().map(|z| [z.re, z.im]).collect();
    e.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
    Ok(e)
}

/// The ideal loop's A_lin and eigenvalues (module docs), compared with `a`.
fn closed_form(
    model: &Model,
    q: &Vec18,
    n: &Basis,
    settings: &ControllerSettings,
    a: &Square,
) -> Result<ClosedForm, StabilityError> {
    let jh = output_jacobian(model, &mut Data::new(model), q)?;
    let m = jh * n;
    let m_inv = m.try_inverse().ok_or(StabilityError::Numerical("J_h N is singular: the outputs miss a DoF"))?;
    let g = settings.sp.gains;
    let kp = SMatrix::<f64, NDOF, NDOF>::from_diagonal(&SVector::from_column_slice(&g.kp[..NDOF]));
    let kd = SMatrix::<f64, NDOF, NDOF>::from_diagonal(&SVector::from_column_slice(&g.kd[..NDOF]));
    let mut acf = Square::zeros();
    acf.fixed_view_mut::<NDOF, NDOF>(0, NDOF).copy_from(&SMatrix::<f64, NDOF, NDOF>::identity());
    acf.fixed_view_mut::<NDOF, NDOF>(NDOF, 0).copy_from(&(-m_inv * kp * m));
    acf.fixed_view_mut::<NDOF, NDOF>(NDOF, NDOF).copy_from(&(-m_inv * kd * m));
    let mut eigenvalues = Vec::with_capacity(NSTATE);
    for i in 0..NDOF {
        let (p, d) = (g.kp[i], g.kd[i]);
        let disc = 0.25 * d * d - p;
        if disc >= 0.0 {
            eigenvalues.push([-0.5 * d - disc.sqrt(), 0.0]);
            eigenvalues.push([-0.5 * d + disc.sqrt(), 0.0]);
        } else {
            eigenvalues.push([-0.5 * d, -(-disc).sqrt()]);
            eigenvalues.push([-0.5 * d, (-disc).sqrt()]);
        }
    }
    eigenvalues.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
    let relative_deviation = (a - acf).norm() / acf.norm().max(f64::MIN_POSITIVE);
    Ok(ClosedForm { eigenvalues, a_lin: rows(&acf), relative_deviation })
}

/// J_h (6 x 18) of the set-point outputs of eq. 35 at q.
fn output_jacobian(model: &Model, data: &mut Data, q: &Vec18) -> Result<SMatrix<f64, NDOF, NV>, StabilityError> {
    let mut terms = OutputTerms::new();
    OutputSet::SetPoint.evaluate(model, data, q.as_slice(), &[0.0; NV], &mut terms).map_err(ControlError::from)?;
    Ok(SMatrix::<f64, NDOF, NV>::from_fn(|r, c| terms.jacobian_padded()[(r, c)]))
}

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R).map(|r| (0..C).map(|c| m[(r, c)]).collect()).collect()
}

/// The SP closed loop of the stopping phase at a state: the controller and the plant.
struct Loop {
    sp: DomainController,
    plant: IdealPlant,
    data: Data,
    controller_model: Model,
    controller_data: Data,
    soles: [exo_dynamics::FrameId; 2],
    user_force: UserForce,
}

impl Loop {
    fn new(
        controller_model: &Model,
        plant_model: &Model,
        motion: &Motion,
        target_q: &[f64],
        settings: &StabilitySettings,
    ) -> Result<Self, StabilityError> {
        // As the supervisor builds SP (`Controller::new`): the domain settings, the SP settings,
        // the last knot's q as the target; the analysis's QP tolerances.
        let c = &settings.controller;
        let mut domain = c.domain;
        if let Some(qp) = settings.qp {
            domain.qp = qp;
        }
        let sp = DomainController::sp(
            controller_model,
            &motion.plan().map_err(ControlError::from)?,
            target_q,
            &domain,
            &c.sp,
        )?;
        let plant_settings = settings.plant.with_friction_of(motion.meta.friction);
        let mut plant = IdealPlant::new(plant_model.clone(), plant_settings)
            .map_err(|source| SimError::Build { kind: PlantKind::Ideal, source })?;
        plant.set_state(target_q, &[0.0; NV], 0.0)?;
        plant.set_contacts(ContactSet::Standing)?;
        let frame = |n: &'static str| {
            plant_model
                .frame_id(n)
                .ok_or(StabilityError::Sim(SimError::Control(ControlError::MissingFrame { name: n })))
        };
        let soles = [frame("r_sole")?, frame("l_sole")?];
        Ok(Loop {
            sp,
            plant,
            data: Data::new(plant_model),
            controller_model: controller_model.clone(),
            controller_data: Data::new(controller_model),
            soles,
            user_force: settings.user_force,
        })
    }

    /// The SP command at (q, qdot) with the integral at zero (module docs).
    fn command(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<DomainCommand, StabilityError> {
        self.sp.start(t, q, v, Reanchor::default())?;
        let cmd = *self.sp.step(t, q, v)?;
        if cmd.fallback != Fallback::None {
            return Err(StabilityError::Fallback { fallback: cmd.fallback.name() });
        }
        Ok(cmd)
    }

    fn zeta(&self, cmd: &DomainCommand) -> [f64; 3] {
        match self.user_force {
            UserForce::Zero => [0.0; 3],
            UserForce::Expected => cmd.zeta,
        }
    }

    /// The closed loop's qddot at (q, qdot), feet held where q puts them.
    fn qdd(&mut self, q: &Vec18, v: &Vec18) -> Result<(Vec18, DomainCommand), StabilityError> {
        let cmd = self.command(0.0, q.as_slice(), v.as_slice())?;
        self.plant.set_state(q.as_slice(), v.as_slice(), 0.0)?;
        let zeta = self.zeta(&cmd);
        let e = self.plant.evaluate(&Inputs::new(&cmd.u, &zeta))?;
        Ok((Vec18::from_column_slice(&e.qdd), cmd))
    }

    /// Simulates the loop from q at rest for `duration` (controller at the plant's dt, zero-order
    /// hold, as [`crate::closed_loop`]) and returns the final q.
    fn settle(&mut self, q0: &Vec18, duration: f64) -> Result<Vec18, StabilityError> {
        self.plant.set_state(q0.as_slice(), &[0.0; NV], 0.0)?;
        let ticks = (duration / self.plant.settings().dt).round() as usize;
        for _ in 0..ticks {
            let t = self.plant.t();
            let (q, v) = (Vec18::from_column_slice(self.plant.q()), Vec18::from_column_slice(self.plant.v()));
            let cmd = self.command(t, q.as_slice(), v.as_slice())?;
            let zeta = self.zeta(&cmd);
            self.plant.step(&Inputs::new(&cmd.u, &zeta))?;
        }
        Ok(Vec18::from_column_slice(self.plant.q()))
    }

    /// N (18 x 6), orthonormal, spanning the null space of the feet's J at q (an SVD), turned so
    /// that M = J_h N is symmetric positive definite (the polar factor of M: the SVD's basis of a
    /// six-fold zero singular value is arbitrary, this one is unique and continuous in q, so that
    /// A_lin's entries compare across runs); and [sigma_12, sigma_13] of J.
    fn null_basis(&mut self, q: &Vec18) -> Result<(Basis, [f64; 2]), StabilityError> {
        let mut j = DMatrix::<f64>::zeros(NV, NV);
        for (k, id) in self.soles.into_iter().enumerate() {
            frame_jacobian(self.plant.model(), &mut self.data, q.as_slice(), id, &mut j.view_mut((6 * k, 0), (6, NV)))?;
        }
        let svd = nalgebra::linalg::SVD::try_new(j, false, true, f64::EPSILON, 10_000)
            .ok_or(StabilityError::Numerical("the SVD of J did not converge"))?;
        let v_t = svd.v_t.ok_or(StabilityError::Numerical("the SVD gave no V"))?;
        let s = &svd.singular_values;
        if s[NC - 1].is_nan() || s[NC - 1] <= 1e-6 * s[0] {
            return Err(StabilityError::Numerical("the feet's contact Jacobian has rank < 12"));
        }
        let n = Basis::from_fn(|r, c| v_t[(NC + c, r)]);
        let m = output_jacobian(&self.controller_model, &mut self.controller_data, q)? * n;
        let polar = nalgebra::linalg::SVD::try_new(m, true, true, f64::EPSILON, 10_000)
            .ok_or(StabilityError::Numerical("the SVD of J_h N did not converge"))?;
        let sv = &polar.singular_values;
        if sv[NDOF - 1].is_nan() || sv[NDOF - 1] <= 1e-9 * sv[0] {
            return Err(StabilityError::Numerical("J_h N is singular: the outputs miss a DoF"));
        }
        let (Some(w), Some(v_t)) = (polar.u, polar.v_t) else {
            return Err(StabilityError::Numerical("the SVD of J_h N gave no U or V"));
        };
        Ok((n * v_t.transpose() * w.transpose(), [s[NC - 1], s[NC]]))
    }

    /// d qddot / d(a, b) (18 x 12) at (q, 0) by symmetric differences of step h, with
    /// q = q_eq + N a, qdot = N b.
    fn derivative(&mut self, q: &Vec18, n: &Basis, h: f64) -> Result<SMatrix<f64, NV, NSTATE>, StabilityError> {
        let mut d = SMatrix::<f64, NV, NSTATE>::zeros();
        for k in 0..NSTATE {
            let dir: Vec18 = n.column(k % NDOF) * h;
            let (plus, minus) = if k < NDOF {
                (self.qdd(&(q + dir), &Vec18::zeros())?.0, self.qdd(&(q - dir), &Vec18::zeros())?.0)
            } else {
                (self.qdd(q, &dir)?.0, self.qdd(q, &(-dir))?.0)
            };
            d.set_column(k, &((plus - minus) / (2.0 * h)));
        }
        Ok(d)
    }
}
