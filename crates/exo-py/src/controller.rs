//! `exo.Controller`: the hybrid sit-to-stand controller (`exo_control::controller::Controller`,
//! the supervisor of Fig. 5 over the SU and SP QP controllers), one `step` a tick.

use std::sync::Arc;

use exo_control::controller::{self as control, Command, ControllerSettings, Sensors};
use exo_control::motion;
use exo_control::qp::QpStatus;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array1, fixed, ArrayLike};
use crate::errors::control_err;
use crate::model::Model;
use crate::motion::Motion;
use crate::settings::{controller_settings, settings_dict};

/// The QP status's name: `unsolved`, `solved`, `almost_solved`, `primal_infeasible`,
/// `almost_primal_infeasible`, `dual_infeasible`, `almost_dual_infeasible`, `max_iterations`,
/// `max_time`, `numerical_error`, `insufficient_progress`.
pub(crate) fn status_name(s: QpStatus) -> &'static str {
    match s {
        QpStatus::Unsolved => "unsolved",
        QpStatus::Solved => "solved",
        QpStatus::AlmostSolved => "almost_solved",
        QpStatus::PrimalInfeasible => "primal_infeasible",
        QpStatus::AlmostPrimalInfeasible => "almost_primal_infeasible",
        QpStatus::DualInfeasible => "dual_infeasible",
        QpStatus::AlmostDualInfeasible => "almost_dual_infeasible",
        QpStatus::MaxIterations => "max_iterations",
        QpStatus::MaxTime => "max_time",
        QpStatus::NumericalError => "numerical_error",
        QpStatus::InsufficientProgress => "insufficient_progress",
        // A status added to exo-control after this list.
        _ => "other",
    }
}

/// The hybrid sit-to-stand controller of a motion (Fig. 5, Appendix D): sitting -> stand 1 ->
/// stand 2 -> stopping, each SU stage a QP tracking the motion's virtual constraints with its
/// optimal feedforward, stopping the SP controller holding the final set point.
///
/// `Controller(model, motion, **settings)`: `model` is the controller's `exo.Model` (the
/// motion's URDF, floating base), `motion` an `exo.Motion`. Settings (keywords, all optional;
/// `Controller.default_settings()` lists them with their defaults): `kp`, `kd` (a number or 6,
/// the SU gains of eq. 18), `alpha` (user-force weight, eq. 34), `torque_max_nm` (a number or
/// 12), `zeta_lateral_max_n`, `soft_equality_weight`, `qp_max_iter`, `qp_time_limit`,
/// `qp_tol_gap_abs`, `qp_tol_gap_rel`, `qp_tol_feas`, `qp_tol_infeas_abs`,
/// `qp_tol_infeas_rel`, `qp_tol_ktratio`, `qp_equilibrate`, `qp_iterative_refinement`,
/// `sp_kp`, `sp_kd`, `sp_ki_knee`, `sp_integral_max`, `sp_joint_bound_dt`, `chair_share_max`
/// (sitting ends when the chair carries at most this share of the weight, 0.25),
/// `stop_phase` (stand 2 hands over to SP at this t_bez, 0.95), `reanchor` (`"match_state"`
/// or `"keep_rate"`). An unknown keyword is a TypeError, a bad value a ValueError.
///
/// Call `step` once a tick with the time on the motion's clock (the first call starts the
/// first domain). Not for concurrent use from several threads (one controller, one loop);
/// `step` releases the GIL while it computes.
#[pyclass(module = "exo")]
pub struct Controller {
    inner: control::Controller,
    motion: Arc<motion::Motion>,
    settings: ControllerSettings,
}

/// The command as the dict `step` returns.
fn command_dict<'py>(py: Python<'py>, c: &Command, motion: &motion::Motion) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", c.t)?;
    d.set_item("u", array1(py, c.u))?;
    d.set_item("zeta", array1(py, c.zeta))?;
    d.set_item("phase", c.phase.name())?;
    d.set_item("domain", c.domain)?;
    d.set_item("domain_name", motion.domains.get(c.domain).map_or("stopping", |m| m.name.as_str()))?;
    d.set_item("t_bez", c.t_bez)?;
    d.set_item("status", status_name(c.status))?;
    d.set_item("iterations", c.iterations)?;
    d.set_item("fallback", c.fallback.name())?;
    d.set_item("ny", c.ny)?;
    d.set_item("y", array1(py, c.y.iter().take(c.ny).copied()))?;
    d.set_item("ydot", array1(py, c.ydot.iter().take(c.ny).copied()))?;
    d.set_item("gamma", array1(py, c.gamma))?;
    d.set_item("zmp", array1(py, c.zmp))?;
    d.set_item("chair_force", c.chair_force_n)?;
    d.set_item("fault", c.fault.map(|e| e.to_string()))?;
    let abort = match c.abort {
        Some(a) => {
            let ad = PyDict::new(py);
            ad.set_item("reason", a.reason.name())?;
            ad.set_item("mode", a.mode.name())?;
            ad.set_item("t", a.t)?;
            ad.set_item("path_end", a.path_end)?;
            Some(ad)
        }
        None => None,
    };
    d.set_item("abort", abort)?;
    Ok(d)
}

#[pymethods]
impl Controller {
    /// Builds the controller of `motion` on `model` (every domain's QP and the SP QP; all
    /// allocation happens here). See the class docstring for the settings.
    #[new]
    #[pyo3(signature = (model, motion, **settings))]
    fn new(
        model: PyRef<'_, Model>,
        motion: &Bound<'_, Motion>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let settings = controller_settings("Controller()", settings)?;
        let m = motion.get().inner.clone();
        let plan = m.plan().map_err(|e| control_err(e.into()))?;
        let inner = control::Controller::new(model.dynamics(), &plan, &settings).map_err(control_err)?;
        Ok(Controller { inner, motion: m, settings })
    }

    /// The default settings, as the keywords of `Controller(...)` take them.
    #[staticmethod]
    fn default_settings(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        settings_dict(py, &ControllerSettings::default())
    }

    /// The settings this controller was built with.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        settings_dict(py, &self.settings)
    }

    /// One tick at time `t` (s, the motion's clock).
    ///
    /// ## Parameters
    /// - `q`, `qdot`: the state (18,), `exo.JOINT_ORDER`;
    /// - `foot_forces`: the four vertical force sensors under each foot, N, shape (2, 4) or
    ///   (8,): `[right, left]`, corners front-left, front-right, rear-left, rear-right;
    /// - `t`: time, s;
    /// - `seat_force`: the seat sensor's vertical force, N, when fitted (else the chair force is
    ///   estimated from the feet);
    /// - `stamp`: when the readings were taken, s, on `t`'s clock (default `t`): the watchdog
    ///   refuses a frame more than 2.5 ms old or out of order.
    ///
    /// Returns a dict: `t`; `u` (12, joint torques, N m, always finite and within the torque
    /// bounds); `zeta` (3, the user force the controller expects, torso axes, N); `phase`
    /// (`sitting`, `stand1`, `stand2`, `stopping`); `domain` (index of the motion domain
    /// tracked, the number of domains while stopping) and `domain_name`; `t_bez`; `status` (the
    /// QP's, e.g. `solved`); `iterations`; `fallback` (`none`, `last_output`, `soft_equality`,
    /// `hold`); `ny`, `y`, `ydot` (the tracking errors, ny); `gamma` (15, the solution's
    /// contact wrenches, Gamma order, world axes); `zmp` (2); `chair_force` (N); `fault`
    /// (None).
    ///
    /// A wrong shape raises ValueError before the tick (the controller is left as it was). A
    /// NaN or infinite entry or a sensor reading out of range (a joint far outside its limits,
    /// a rate or force too large to be real), a stale frame or inconsistent readings (the
    /// watchdog: encoders jumping past their rates, a foot reading nothing while the sitting
    /// guard relies on it) raise ValueError, and a failure of the model
    /// terms exo.ControlError, after the controller has switched to its safe command (the last
    /// torques, clamped; `fallback` `hold`, `fault` the message), which `command` returns.
    #[pyo3(signature = (q, qdot, foot_forces, t, seat_force = None, stamp = None))]
    #[allow(clippy::too_many_arguments)] // the Python signature: one argument a sensor
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: ArrayLike<'py>,
        qdot: ArrayLike<'py>,
        foot_forces: ArrayLike<'py>,
        t: f64,
        seat_force: Option<f64>,
        stamp: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = fixed::<18>("q", &q, None)?;
        let qdot = fixed::<18>("qdot", &qdot, None)?;
        let f = fixed::<8>("foot_forces", &foot_forces, Some("(2, 4) or (8,)"))?;
        let mut foot_forces = [[0.0; 4]; 2];
        foot_forces[0].copy_from_slice(&f[..4]);
        foot_forces[1].copy_from_slice(&f[4..]);
        let sensors = Sensors { q, qdot, foot_forces, seat_force, stamp: stamp.unwrap_or(t) };
        let inner = &mut self.inner;
        let result = py.detach(move || inner.step(&sensors, t).copied());
        let c = result.map_err(control_err)?;
        command_dict(py, &c, &self.motion)
    }

    /// The last command (after a fault: the safe one), as `step` returns it.
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        command_dict(py, self.inner.command(), &self.motion)
    }

    /// The current stage: `sitting`, `stand1`, `stand2` or `stopping`.
    #[getter]
    fn phase(&self) -> &'static str {
        self.inner.phase().name()
    }

    /// The total weight of the controller's model, N (the chair-force estimate uses it).
    #[getter]
    fn weight(&self) -> f64 {
        self.inner.weight()
    }

    /// The motion it runs.
    #[getter]
    fn motion(&self) -> Motion {
        Motion::from_arc(self.motion.clone())
    }

    /// The active stage's feedforward at `t`: `(u*, zeta*)`, (12,) and (3,), the optimal
    /// torques and user force (torso axes) interpolated between knots; zeros while stopping.
    fn feedforward<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> (Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>) {
        let (u, zeta) = self.inner.active().feedforward(t);
        (array1(py, u), array1(py, zeta))
    }

    fn __repr__(&self) -> String {
        let c = self.inner.command();
        format!(
            "exo.Controller(motion={:?}, phase={}, t={:.4}, fallback={})",
            self.motion.meta.name,
            self.inner.phase().name(),
            c.t,
            c.fallback.name()
        )
    }
}
