//! [`Qp`]: Clarabel's `DefaultSolver` set up once on a [`QpPattern`], updated in place.
#![deny(clippy::indexing_slicing)]

use super::csc::{Block, CscLayout};
use super::data::{QpData, QpSolution};
use super::error::QpError;
use super::pattern::QpPattern;
use super::settings::QpSettings;
use super::status::QpStatus;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// What the last solve did, whether or not it succeeded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpInfo {
    /// How it ended ([`QpStatus::Unsolved`] before the first solve).
    pub status: QpStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Primal objective at the last iterate (NaN when infeasible).
    pub objective: f64,
    /// Primal residual at the last iterate.
    pub primal_residual: f64,
    /// Dual residual at the last iterate.
    pub dual_residual: f64,
    /// Clarabel's own timing of the solve, seconds.
    pub solve_time: f64,
}

/// A QP of fixed sparsity on Clarabel: built once ([`Qp::new`], all allocation), then updated
/// ([`Qp::update`], `set_*`) and solved ([`Qp::solve`]) every tick without allocating in exo's
/// code. Clarabel's constraint form is `A x + s = b, s in K` with `A = [A_eq; A_in]` and
/// `K = {0}^m_eq x R+^m_in` (the zero cone first; Clarabel accepts its cones in any order).
pub struct Qp {
    solver: DefaultSolver<f64>,
    shape: Shape,
    buf: Buffers,
    info: QpInfo,
}

/// Dimensions and the maps from the caller's value order to Clarabel's CSC order.
#[derive(Debug)]
struct Shape {
    n: usize,
    m_eq: usize,
    m_in: usize,
    /// Caller's P order -> CSC position.
    p_slot: Vec<usize>,
    /// Caller's A_eq order then A_in order -> CSC position of the stacked A.
    a_slot: Vec<usize>,
    nnz_a_eq: usize,
}

/// The current values in Clarabel's order, handed to `update_P/q/A/b` (unscaled: Clarabel
/// copies them and re-applies its equilibration).
#[derive(Debug)]
struct Buffers {
    p_csc: Vec<f64>,
    a_csc: Vec<f64>,
    q: Vec<f64>,
    /// The stacked b = [b_eq; b_in].
    b: Vec<f64>,
}

impl core::fmt::Debug for Qp {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Qp")
            .field("n", &self.shape.n)
            .field("m_eq", &self.shape.m_eq)
            .field("m_in", &self.shape.m_in)
            .field("nnz_p", &self.buf.p_csc.len())
            .field("nnz_a", &self.buf.a_csc.len())
            .field("info", &self.info)
            .finish_non_exhaustive()
    }
}

impl Qp {
    /// Builds Clarabel's matrices and solver for `pattern`, with `data` as the first values.
    ///
    /// `data` should be representative of the ticks to come (a nominal state, say): Clarabel
    /// equilibrates (Ruiz-scales) the problem once, here, and reuses that scaling after every
    /// update. All of the `Qp`'s memory is allocated here.
    ///
    /// Errors: [`QpError::NoVariables`], [`QpError::BadPattern`], [`QpError::SizeMismatch`],
    /// [`QpError::NonFinite`], [`QpError::BadSetting`], [`QpError::Rejected`].
    pub fn new(pattern: &QpPattern, data: &QpData<'_>, settings: &QpSettings) -> Result<Qp, QpError> {
        settings.validate()?;
        let (n, m_eq, m_in) = (pattern.n, pattern.m_eq, pattern.m_in);
        if n == 0 {
            return Err(QpError::NoVariables);
        }
        let p_layout = CscLayout::stacked(n, &[Block { matrix: "P", offset: 0, rows: n, entries: &pattern.p }])?;
        let a_layout = CscLayout::stacked(
            n,
            &[
                Block { matrix: "A_eq", offset: 0, rows: m_eq, entries: &pattern.a_eq },
                Block { matrix: "A_in", offset: m_eq, rows: m_in, entries: &pattern.a_in },
            ],
        )?;
        let shape = Shape { n, m_eq, m_in, p_slot: p_layout.slot, a_slot: a_layout.slot, nnz_a_eq: pattern.a_eq.len() };
        shape.check(data)?;
        let mut buf = Buffers {
            p_csc: vec![0.0; p_layout.rowval.len()],
            a_csc: vec![0.0; a_layout.rowval.len()],
            q: vec![0.0; n],
            b: vec![0.0; m_eq + m_in],
        };
        buf.scatter(&shape, data);
        let p = CscMatrix::new(n, n, p_layout.colptr, p_layout.rowval, buf.p_csc.clone());
        let a = CscMatrix::new(m_eq + m_in, n, a_layout.colptr, a_layout.rowval, buf.a_csc.clone());
        // Empty cones are left out (a QP without equality rows: the soft-equality fallback).
        let cones: Vec<SupportedConeT<f64>> =
            [(m_eq, SupportedConeT::ZeroConeT(m_eq)), (m_in, SupportedConeT::NonnegativeConeT(m_in))]
                .into_iter()
                .filter_map(|(m, cone)| (m > 0).then_some(cone))
                .collect();
        let solver = DefaultSolver::new(&p, &buf.q, &a, &buf.b, &cones, settings.to_clarabel()).map_err(rejected)?;
        if !solver.is_data_update_allowed() {
            return Err(QpError::Rejected("clarabel modified the problem structure; in-place updates impossible"));
        }
        Ok(Qp { solver, shape, buf, info: QpInfo::unsolved() })
    }

    /// Replaces every value (each slice in its pattern's order). All six slices are checked
    /// before anything is written, so on error the previous data stay. Allocation-free.
    pub fn update(&mut self, data: &QpData<'_>) -> Result<(), QpError> {
        self.shape.check(data)?;
        self.buf.scatter(&self.shape, data);
        self.push_p()?;
        self.push_q()?;
        self.push_a()?;
        self.push_b()
    }

    /// Replaces P's values (upper triangle, pattern order). Allocation-free.
    pub fn set_p(&mut self, p: &[f64]) -> Result<(), QpError> {
        check_values("p", p, self.shape.p_slot.len())?;
        scatter_into(&mut self.buf.p_csc, &self.shape.p_slot, p);
        self.push_p()
    }

    /// Replaces q. Allocation-free.
    pub fn set_q(&mut self, q: &[f64]) -> Result<(), QpError> {
        check_values("q", q, self.shape.n)?;
        self.buf.q.copy_from_slice(q);
        self.push_q()
    }

    /// Replaces A_eq's values (pattern order). Allocation-free.
    pub fn set_a_eq(&mut self, a_eq: &[f64]) -> Result<(), QpError> {
        let (eq_slot, _) = self.shape.a_slot.split_at(self.shape.nnz_a_eq);
        check_values("a_eq", a_eq, eq_slot.len())?;
        scatter_into(&mut self.buf.a_csc, eq_slot, a_eq);
        self.push_a()
    }

    /// Replaces A_in's values (pattern order). Allocation-free.
    pub fn set_a_in(&mut self, a_in: &[f64]) -> Result<(), QpError> {
        let (_, in_slot) = self.shape.a_slot.split_at(self.shape.nnz_a_eq);
        check_values("a_in", a_in, in_slot.len())?;
        scatter_into(&mut self.buf.a_csc, in_slot, a_in);
        self.push_a()
    }

    /// Replaces b_eq. Allocation-free.
    pub fn set_b_eq(&mut self, b_eq: &[f64]) -> Result<(), QpError> {
        check_values("b_eq", b_eq, self.shape.m_eq)?;
        let (eq, _) = split_b(&mut self.buf.b, self.shape.m_eq)?;
        eq.copy_from_slice(b_eq);
        self.push_b()
    }

    /// Replaces b_in. Allocation-free.
    pub fn set_b_in(&mut self, b_in: &[f64]) -> Result<(), QpError> {
        check_values("b_in", b_in, self.shape.m_in)?;
        let (_, ineq) = split_b(&mut self.buf.b, self.shape.m_eq)?;
        ineq.copy_from_slice(b_in);
        self.push_b()
    }

    /// Solves the QP on the current data (Clarabel starts afresh each time; there is no warm
    /// start). A usable x ([`QpStatus::Solved`] or [`QpStatus::AlmostSolved`], and finite) is
    /// returned; any other outcome is [`QpError::NotSolved`] with the status, and
    /// [`Qp::info`] still describes it. Allocates nothing of exo's own (Clarabel's `solve`
    /// makes one allocation; see the module docs).
    pub fn solve(&mut self) -> Result<QpSolution<'_>, QpError> {
        self.solver.solve();
        let sol = &self.solver.solution;
        let mut status = QpStatus::from(sol.status);
        if status.is_usable() && !sol.x.iter().all(|v| v.is_finite()) {
            status = QpStatus::NumericalError;
        }
        self.info = QpInfo {
            status,
            iterations: sol.iterations,
            objective: sol.obj_val,
            primal_residual: sol.r_prim,
            dual_residual: sol.r_dual,
            solve_time: sol.solve_time,
        };
        if !status.is_usable() {
            return Err(QpError::NotSolved { status, iterations: sol.iterations });
        }
        let (y_eq, y_in) = sol.z.split_at(self.shape.m_eq);
        Ok(QpSolution { x: &sol.x, y_eq, y_in, status, iterations: sol.iterations, objective: sol.obj_val })
    }

    /// What the last solve did.
    pub fn info(&self) -> QpInfo {
        self.info
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.shape.n
    }

    /// Number of equality rows.
    pub fn m_eq(&self) -> usize {
        self.shape.m_eq
    }

    /// Number of inequality rows.
    pub fn m_in(&self) -> usize {
        self.shape.m_in
    }

    // NOTE: Clarabel takes an empty update as "no change", which is also right for an empty
    // pattern (no P entries, say).
    fn push_p(&mut self) -> Result<(), QpError> {
        self.solver.update_P(&self.buf.p_csc).map_err(update_rejected)
    }
    fn push_q(&mut self) -> Result<(), QpError> {
        self.solver.update_q(&self.buf.q).map_err(update_rejected)
    }
    fn push_a(&mut self) -> Result<(), QpError> {
        self.solver.update_A(&self.buf.a_csc).map_err(update_rejected)
    }
    fn push_b(&mut self) -> Result<(), QpError> {
        self.solver.update_b(&self.buf.b).map_err(update_rejected)
    }
}

impl Shape {
    /// Checks every slice of `data` against the pattern's lengths and for finiteness.
    fn check(&self, data: &QpData<'_>) -> Result<(), QpError> {
        check_values("p", data.p, self.p_slot.len())?;
        check_values("q", data.q, self.n)?;
        check_values("a_eq", data.a_eq, self.nnz_a_eq)?;
        check_values("b_eq", data.b_eq, self.m_eq)?;
        check_values("a_in", data.a_in, self.a_slot.len() - self.nnz_a_eq)?;
        check_values("b_in", data.b_in, self.m_in)
    }
}

impl Buffers {
    /// Writes checked `data` into Clarabel's order.
    fn scatter(&mut self, shape: &Shape, data: &QpData<'_>) {
        scatter_into(&mut self.p_csc, &shape.p_slot, data.p);
        let (eq_slot, in_slot) = shape.a_slot.split_at(shape.nnz_a_eq);
        scatter_into(&mut self.a_csc, eq_slot, data.a_eq);
        scatter_into(&mut self.a_csc, in_slot, data.a_in);
        self.q.copy_from_slice(data.q);
        // (b holds m_eq + m_in entries, checked with the data.)
        if let Ok((eq, ineq)) = split_b(&mut self.b, shape.m_eq) {
            eq.copy_from_slice(data.b_eq);
            ineq.copy_from_slice(data.b_in);
        }
    }
}

impl QpInfo {
    fn unsolved() -> Self {
        QpInfo {
            status: QpStatus::Unsolved,
            iterations: 0,
            objective: f64::NAN,
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
            solve_time: 0.0,
        }
    }
}

/// Length and finiteness of one value slice.
fn check_values(arg: &'static str, values: &[f64], expected: usize) -> Result<(), QpError> {
    if values.len() != expected {
        return Err(QpError::SizeMismatch { arg, expected, got: values.len() });
    }
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(QpError::NonFinite { arg, index, value }),
        None => Ok(()),
    }
}

/// b's equality and inequality parts.
fn split_b(b: &mut [f64], m_eq: usize) -> Result<(&mut [f64], &mut [f64]), QpError> {
    let len = b.len();
    b.split_at_mut_checked(m_eq).ok_or(QpError::SizeMismatch { arg: "b_eq", expected: len, got: m_eq })
}

/// Writes `values` at their CSC slots (every slot is inside `csc`: the layout made both).
fn scatter_into(csc: &mut [f64], slot: &[usize], values: &[f64]) {
    for (&s, &v) in slot.iter().zip(values) {
        if let Some(c) = csc.get_mut(s) {
            *c = v;
        }
    }
}

fn rejected(e: clarabel::solver::SolverError) -> QpError {
    match e {
        clarabel::solver::SolverError::BadInputData(what) => QpError::Rejected(what),
        clarabel::solver::SolverError::SettingsError(_) => QpError::Rejected("settings"),
        _ => QpError::Rejected("setup"),
    }
}

fn update_rejected(e: clarabel::solver::DataUpdateError) -> QpError {
    match e {
        clarabel::solver::DataUpdateError::PresolveIsActive => QpError::Rejected("update refused: presolve active"),
        clarabel::solver::DataUpdateError::DroppedStructuralZeros => {
            QpError::Rejected("update refused: structural zeros dropped")
        }
        _ => QpError::Rejected("update refused: data format"),
    }
}

impl QpSettings {
    /// Clarabel's settings for these: the fields above, plus what in-place updates need.
    pub(crate) fn to_clarabel(self) -> DefaultSettings<f64> {
        DefaultSettings {
            verbose: false,
            max_iter: self.max_iter,
            time_limit: self.time_limit,
            tol_gap_abs: self.tol_gap_abs,
            tol_gap_rel: self.tol_gap_rel,
            tol_feas: self.tol_feas,
            tol_infeas_abs: self.tol_infeas_abs,
            tol_infeas_rel: self.tol_infeas_rel,
            tol_ktratio: self.tol_ktratio,
            equilibrate_enable: self.equilibrate,
            iterative_refinement_enable: self.iterative_refinement,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            direct_kkt_solver: true,
            direct_solve_method: "qdldl".into(),
            ..DefaultSettings::default()
        }
    }
}

impl From<SolverStatus> for QpStatus {
    fn from(s: SolverStatus) -> Self {
        match s {
            SolverStatus::Unsolved => QpStatus::Unsolved,
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible => QpStatus::PrimalInfeasible,
            SolverStatus::AlmostPrimalInfeasible => QpStatus::AlmostPrimalInfeasible,
            SolverStatus::DualInfeasible => QpStatus::DualInfeasible,
            SolverStatus::AlmostDualInfeasible => QpStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => QpStatus::MaxIterations,
            SolverStatus::MaxTime => QpStatus::MaxTime,
            SolverStatus::NumericalError | SolverStatus::CallbackTerminated => QpStatus::NumericalError,
            SolverStatus::InsufficientProgress => QpStatus::InsufficientProgress,
        }
    }
}
