//! Controller settings from Python keywords (`exo.Controller(model, motion, **settings)`,
//! `exo.simulate(..., controller_settings={...})`) onto `ControllerSettings`, and back as the
//! dict of `exo.Controller.default_settings()`. One table of names, so both directions agree.

use exo_control::bezier::Reanchor;
use exo_control::controller::ControllerSettings;
use exo_control::outputs::MAX_OUTPUTS;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The keyword names, in the order of `default_settings()`.
pub(crate) const NAMES: [&str; 42] = [
    "kp",
    "kd",
    "alpha",
    "torque_max_nm",
    "zeta_lateral_max_n",
    "soft_equality_weight",
    "foot_cop_margin_m",
    "cone_share",
    "qp_max_iter",
    "qp_time_limit",
    "qp_tol_gap_abs",
    "qp_tol_gap_rel",
    "qp_tol_feas",
    "qp_tol_infeas_abs",
    "qp_tol_infeas_rel",
    "qp_tol_ktratio",
    "qp_equilibrate",
    "qp_iterative_refinement",
    "sp_kp",
    "sp_kd",
    "sp_ki_knee",
    "sp_integral_max",
    "sp_joint_bound_dt",
    "chair_share_max",
    "stop_phase",
    "reanchor",
    "watchdog_enabled",
    "watchdog_max_age_s",
    "watchdog_max_encoder_residual_rad",
    "watchdog_dead_foot_ticks",
    "disturbance_enabled",
    "disturbance_gain",
    "disturbance_acceleration_weight",
    "abort_enabled",
    "abort_fallback_ticks",
    "abort_lift_off_margin",
    "abort_user_force_ratio",
    "abort_user_force_margin_n",
    "abort_user_force_ticks",
    "abort_fault_ticks",
    "abort_return_min_s",
    "abort_sit_back_drop_m",
];

/// A tick count >= 1, else ValueError naming the setting.
fn ticks(name: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
    v.extract::<u32>()
        .ok()
        .filter(|n| *n > 0)
        .ok_or_else(|| PyValueError::new_err(format!("setting {name} must be an integer >= 1")))
}

/// A finite float, else ValueError naming the setting.
fn finite(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    let x: f64 = v.extract().map_err(|_| PyTypeError::new_err(format!("setting {name} must be a number")))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(PyValueError::new_err(format!("setting {name} must be finite, got {x}")))
    }
}

/// A positive finite float.
fn positive(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    let x = finite(name, v)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(PyValueError::new_err(format!("setting {name} must be > 0, got {x}")))
    }
}

/// A number for every entry, or a sequence of `N` numbers (positive, finite).
fn per_entry<const N: usize>(name: &str, v: &Bound<'_, PyAny>, out: &mut [f64; N]) -> PyResult<()> {
    if v.extract::<f64>().is_ok() {
        out.fill(positive(name, v)?);
        return Ok(());
    }
    let values: Vec<f64> = v
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("setting {name} must be a number or a sequence of {N} numbers")))?;
    if values.len() != N {
        return Err(PyValueError::new_err(format!("setting {name} must have {N} values, got {}", values.len())));
    }
    for (o, x) in out.iter_mut().zip(values) {
        if !(x.is_finite() && x > 0.0) {
            return Err(PyValueError::new_err(format!("setting {name} must be finite and > 0, got {x}")));
        }
        *o = x;
    }
    Ok(())
}

fn flag(name: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
    v.extract().map_err(|_| PyTypeError::new_err(format!("setting {name} must be a bool")))
}

/// `ControllerSettings::default()` with the keywords of `kwargs` applied; an unknown keyword
/// is a TypeError (as Python's own), a bad value a ValueError. `caller` names the function in
/// messages.
pub(crate) fn controller_settings(caller: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<ControllerSettings> {
    let mut s = ControllerSettings::default();
    let Some(kwargs) = kwargs else { return Ok(s) };
    for (key, v) in kwargs.iter() {
        let key: String = key.extract()?;
        let name = key.as_str();
        match name {
            "kp" => per_entry::<MAX_OUTPUTS>(name, &v, &mut s.domain.gains.kp)?,
            "kd" => per_entry::<MAX_OUTPUTS>(name, &v, &mut s.domain.gains.kd)?,
            "alpha" => s.domain.alpha = positive(name, &v)?,
            "torque_max_nm" => per_entry::<12>(name, &v, &mut s.domain.torque_max_nm)?,
            "zeta_lateral_max_n" => s.domain.zeta_lateral_max_n = positive(name, &v)?,
            "soft_equality_weight" => s.domain.soft_equality_weight = positive(name, &v)?,
            "foot_cop_margin_m" => {
                let x = finite(name, &v)?;
                if x < 0.0 {
                    return Err(PyValueError::new_err(format!("setting foot_cop_margin_m must be >= 0, got {x}")));
                }
                s.domain.foot_cop_margin_m = x;
            }
            "cone_share" => {
                let x = positive(name, &v)?;
                if x > 1.0 {
                    return Err(PyValueError::new_err(format!("setting cone_share must be in (0, 1], got {x}")));
                }
                s.domain.cone_share = x;
            }
            "qp_max_iter" => {
                let n: u32 =
                    v.extract().map_err(|_| PyTypeError::new_err("setting qp_max_iter must be an int >= 1"))?;
                if n == 0 {
                    return Err(PyValueError::new_err("setting qp_max_iter must be >= 1"));
                }
                s.domain.qp.max_iter = n;
            }
            "qp_time_limit" => {
                let x: f64 = v.extract().map_err(|_| PyTypeError::new_err("setting qp_time_limit must be a number"))?;
                if x.is_nan() || x <= 0.0 {
                    return Err(PyValueError::new_err(format!("setting qp_time_limit must be > 0 (or inf), got {x}")));
                }
                s.domain.qp.time_limit = x;
            }
            "qp_tol_gap_abs" => s.domain.qp.tol_gap_abs = positive(name, &v)?,
            "qp_tol_gap_rel" => s.domain.qp.tol_gap_rel = positive(name, &v)?,
            "qp_tol_feas" => s.domain.qp.tol_feas = positive(name, &v)?,
            "qp_tol_infeas_abs" => s.domain.qp.tol_infeas_abs = positive(name, &v)?,
            "qp_tol_infeas_rel" => s.domain.qp.tol_infeas_rel = positive(name, &v)?,
            "qp_tol_ktratio" => s.domain.qp.tol_ktratio = positive(name, &v)?,
            "qp_equilibrate" => s.domain.qp.equilibrate = flag(name, &v)?,
            "qp_iterative_refinement" => s.domain.qp.iterative_refinement = flag(name, &v)?,
            "sp_kp" => per_entry::<MAX_OUTPUTS>(name, &v, &mut s.sp.gains.kp)?,
            "sp_kd" => per_entry::<MAX_OUTPUTS>(name, &v, &mut s.sp.gains.kd)?,
            "sp_ki_knee" => {
                let x = finite(name, &v)?;
                if x < 0.0 {
                    return Err(PyValueError::new_err(format!("setting sp_ki_knee must be >= 0, got {x}")));
                }
                s.sp.ki_knee = x;
            }
            "sp_integral_max" => s.sp.integral_max = positive(name, &v)?,
            "sp_joint_bound_dt" => s.sp.joint_bound_dt = positive(name, &v)?,
            "chair_share_max" => s.chair_share_max = finite(name, &v)?,
            "stop_phase" => s.stop_phase = finite(name, &v)?,
            "watchdog_enabled" => {
                s.watchdog.enabled =
                    v.extract().map_err(|_| PyTypeError::new_err("setting watchdog_enabled must be a bool"))?
            }
            "disturbance_enabled" => {
                s.disturbance.enabled =
                    v.extract().map_err(|_| PyTypeError::new_err("setting disturbance_enabled must be a bool"))?
            }
            "disturbance_gain" => {
                let g = positive(name, &v)?;
                if g > 1.0 {
                    return Err(PyValueError::new_err(format!("setting {name} must be in (0, 1], got {g}")));
                }
                s.disturbance.gain = g;
            }
            "disturbance_acceleration_weight" => {
                let w = finite(name, &v)?;
                if w < 0.0 {
                    return Err(PyValueError::new_err(format!("setting {name} must be >= 0, got {w}")));
                }
                s.disturbance.acceleration_weight = w;
            }
            "abort_enabled" => s.abort.enabled = flag(name, &v)?,
            "abort_fallback_ticks" => s.abort.fallback_ticks = ticks(name, &v)?,
            "abort_user_force_ticks" => s.abort.user_force_ticks = ticks(name, &v)?,
            "abort_fault_ticks" => s.abort.fault_ticks = ticks(name, &v)?,
            // Their ranges: `AbortSettings::validate`, a ValueError naming the field at construction.
            "abort_lift_off_margin" => s.abort.lift_off_margin = finite(name, &v)?,
            "abort_user_force_ratio" => s.abort.user_force_ratio = finite(name, &v)?,
            "abort_user_force_margin_n" => s.abort.user_force_margin_n = finite(name, &v)?,
            "abort_return_min_s" => s.abort.return_min_s = positive(name, &v)?,
            "abort_sit_back_drop_m" => s.abort.sit_back_drop_m = finite(name, &v)?,
            "watchdog_max_age_s" => s.watchdog.max_age_s = positive(name, &v)?,
            "watchdog_max_encoder_residual_rad" => s.watchdog.max_encoder_residual_rad = positive(name, &v)?,
            "watchdog_dead_foot_ticks" => {
                s.watchdog.dead_foot_ticks =
                    v.extract::<u32>().ok().filter(|n| *n > 0).ok_or_else(|| {
                        PyValueError::new_err("setting watchdog_dead_foot_ticks must be an integer >= 1")
                    })?
            }
            "reanchor" => {
                let r: String = v.extract().map_err(|_| PyTypeError::new_err("setting reanchor must be a string"))?;
                s.reanchor = match r.as_str() {
                    "match_state" => Reanchor::MatchState,
                    "keep_rate" => Reanchor::KeepRate,
                    _ => {
                        return Err(PyValueError::new_err(format!(
                            "setting reanchor {r:?}: expected 'match_state' or 'keep_rate'"
                        )))
                    }
                };
            }
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "{caller} got an unexpected setting {name:?} (settings: {})",
                    NAMES.join(", ")
                )))
            }
        }
    }
    Ok(s)
}

/// The settings as a dict with the keyword names.
pub(crate) fn settings_dict<'py>(py: Python<'py>, s: &ControllerSettings) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let q = &s.domain.qp;
    d.set_item("kp", PyList::new(py, s.domain.gains.kp)?)?;
    d.set_item("kd", PyList::new(py, s.domain.gains.kd)?)?;
    d.set_item("alpha", s.domain.alpha)?;
    d.set_item("torque_max_nm", PyList::new(py, s.domain.torque_max_nm)?)?;
    d.set_item("zeta_lateral_max_n", s.domain.zeta_lateral_max_n)?;
    d.set_item("soft_equality_weight", s.domain.soft_equality_weight)?;
    d.set_item("foot_cop_margin_m", s.domain.foot_cop_margin_m)?;
    d.set_item("cone_share", s.domain.cone_share)?;
    d.set_item("qp_max_iter", q.max_iter)?;
    d.set_item("qp_time_limit", q.time_limit)?;
    d.set_item("qp_tol_gap_abs", q.tol_gap_abs)?;
    d.set_item("qp_tol_gap_rel", q.tol_gap_rel)?;
    d.set_item("qp_tol_feas", q.tol_feas)?;
    d.set_item("qp_tol_infeas_abs", q.tol_infeas_abs)?;
    d.set_item("qp_tol_infeas_rel", q.tol_infeas_rel)?;
    d.set_item("qp_tol_ktratio", q.tol_ktratio)?;
    d.set_item("qp_equilibrate", q.equilibrate)?;
    d.set_item("qp_iterative_refinement", q.iterative_refinement)?;
    d.set_item("sp_kp", PyList::new(py, s.sp.gains.kp)?)?;
    d.set_item("sp_kd", PyList::new(py, s.sp.gains.kd)?)?;
    d.set_item("sp_ki_knee", s.sp.ki_knee)?;
    d.set_item("sp_integral_max", s.sp.integral_max)?;
    d.set_item("sp_joint_bound_dt", s.sp.joint_bound_dt)?;
    d.set_item("chair_share_max", s.chair_share_max)?;
    d.set_item("stop_phase", s.stop_phase)?;
    d.set_item("watchdog_enabled", s.watchdog.enabled)?;
    d.set_item("watchdog_max_age_s", s.watchdog.max_age_s)?;
    d.set_item("watchdog_max_encoder_residual_rad", s.watchdog.max_encoder_residual_rad)?;
    d.set_item("watchdog_dead_foot_ticks", s.watchdog.dead_foot_ticks)?;
    d.set_item("disturbance_enabled", s.disturbance.enabled)?;
    d.set_item("disturbance_gain", s.disturbance.gain)?;
    d.set_item("disturbance_acceleration_weight", s.disturbance.acceleration_weight)?;
    let a = &s.abort;
    d.set_item("abort_enabled", a.enabled)?;
    d.set_item("abort_fallback_ticks", a.fallback_ticks)?;
    d.set_item("abort_lift_off_margin", a.lift_off_margin)?;
    d.set_item("abort_user_force_ratio", a.user_force_ratio)?;
    d.set_item("abort_user_force_margin_n", a.user_force_margin_n)?;
    d.set_item("abort_user_force_ticks", a.user_force_ticks)?;
    d.set_item("abort_fault_ticks", a.fault_ticks)?;
    d.set_item("abort_return_min_s", a.return_min_s)?;
    d.set_item("abort_sit_back_drop_m", a.sit_back_drop_m)?;
    d.set_item(
        "reanchor",
        match s.reanchor {
            Reanchor::MatchState => "match_state",
            Reanchor::KeepRate => "keep_rate",
        },
    )?;
    Ok(d)
}
