//! Solver settings for the controller's QP, with defaults suited to a 1 kHz loop: Clarabel's
//! (std builds; the embedded backend runs its own defaults), a setting on every build so that a
//! controller's settings are one type.

use super::error::QpError;

/// Settings of a [`Qp`](super::Qp), fixed at [`Qp::new`](super::Qp::new).
///
/// The defaults are for control, not for Clarabel's general use: tolerances of 1e-6 on the gap
/// and 1e-7 on feasibility (Clarabel: 1e-8 throughout) — a torque good to 1e-6 relative is far
/// below motor resolution — and a bounded iteration count. [`QpSettings::clarabel_defaults`]
/// gives Clarabel's own values for comparison. What the gap tolerance buys, measured on
/// `tests/qp_realtime.rs`'s controller-sized fixture (variables of order 1), as the worst
/// distance of x from the exact minimiser over 50 instances: 5.7e-4 at 1e-6 (the default),
/// 1.3e-4 at 1e-7 (+0.6 iterations on average), 1.6e-5 at 1e-8 (+1.1). Always set, whatever the fields: no printing,
/// no presolve, structural zeros kept, a direct (QDLDL) KKT solve; Clarabel's chordal
/// decomposition exists only with its `sdp` feature, which exo does not enable. Those are what
/// Clarabel's in-place data updates require.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpSettings {
    /// Interior-point iteration bound (default 50; a well-posed controller QP takes 6-15).
    pub max_iter: u32,
    /// Wall-clock bound on one solve, seconds (default: none, `f64::INFINITY`).
    pub time_limit: f64,
    /// Absolute duality-gap tolerance (default 1e-6).
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance (default 1e-6).
    pub tol_gap_rel: f64,
    /// Primal and dual feasibility tolerance (default 1e-7).
    pub tol_feas: f64,
    /// Absolute tolerance of the infeasibility certificates (default 1e-7).
    pub tol_infeas_abs: f64,
    /// Relative tolerance of the infeasibility certificates (default 1e-7).
    pub tol_infeas_rel: f64,
    /// Tolerance on Clarabel's kappa/tau ratio (default 1e-6, Clarabel's).
    pub tol_ktratio: f64,
    /// Ruiz equilibration of the data given to [`Qp::new`](super::Qp::new); its scaling is
    /// kept for every later update (default true).
    pub equilibrate: bool,
    /// Iterative refinement of each KKT solve (default false: at this problem size and with
    /// the tolerances above it costs time and buys no accuracy the controller uses; see
    /// benches/README.md).
    pub iterative_refinement: bool,
}

impl Default for QpSettings {
    fn default() -> Self {
        QpSettings {
            max_iter: 50,
            time_limit: f64::INFINITY,
            tol_gap_abs: 1e-6,
            tol_gap_rel: 1e-6,
            tol_feas: 1e-7,
            tol_infeas_abs: 1e-7,
            tol_infeas_rel: 1e-7,
            tol_ktratio: 1e-6,
            equilibrate: true,
            iterative_refinement: false,
        }
    }
}

impl QpSettings {
    /// Clarabel 0.11's own defaults for these fields (tolerances 1e-8, 200 iterations,
    /// iterative refinement on), for comparison and benchmarks.
    pub fn clarabel_defaults() -> Self {
        QpSettings {
            max_iter: 200,
            time_limit: f64::INFINITY,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            tol_infeas_abs: 1e-8,
            tol_infeas_rel: 1e-8,
            tol_ktratio: 1e-6,
            equilibrate: true,
            iterative_refinement: true,
        }
    }

    /// Checks every field: tolerances finite and positive, at least one iteration, a positive
    /// (possibly infinite) time limit.
    pub fn validate(&self) -> Result<(), QpError> {
        if self.max_iter == 0 {
            return Err(QpError::BadSetting { field: "max_iter" });
        }
        if self.time_limit.is_nan() || self.time_limit <= 0.0 {
            return Err(QpError::BadSetting { field: "time_limit" });
        }
        let tolerances = [
            ("tol_gap_abs", self.tol_gap_abs),
            ("tol_gap_rel", self.tol_gap_rel),
            ("tol_feas", self.tol_feas),
            ("tol_infeas_abs", self.tol_infeas_abs),
            ("tol_infeas_rel", self.tol_infeas_rel),
            ("tol_ktratio", self.tol_ktratio),
        ];
        for (field, t) in tolerances {
            if !t.is_finite() || t <= 0.0 {
                return Err(QpError::BadSetting { field });
            }
        }
        Ok(())
    }
}
