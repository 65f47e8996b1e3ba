//! [`EmbeddedQp`]: the data of one QP, its solve and results (the loop itself: `active_set`).

mod active_set;

use alloc::boxed::Box;

use super::ldp::{dot, Ldp};
use super::settings::EmbeddedSettings;
use super::status::{EmbeddedQpError, EmbeddedStatus};
use super::working_set::WorkingSet;
use super::{MAX_ACTIVE, MAX_ROWS, MAX_VARS};
use active_set::End;

/// The values of one QP, dense: P by its upper triangle row by row (`P[0,0], P[0,1], ...,
/// P[0,n-1], P[1,1], ...`, the order of `QpPattern::with_p_dense`), A_eq and A_in row-major.
#[derive(Debug, Clone, Copy)]
pub struct EmbeddedQpData<'a> {
    /// P's upper triangle, n (n + 1) / 2 values.
    pub p: &'a [f64],
    /// q, n values.
    pub q: &'a [f64],
    /// A_eq, m_eq x n row-major.
    pub a_eq: &'a [f64],
    /// b_eq, m_eq values.
    pub b_eq: &'a [f64],
    /// A_in, m_in x n row-major.
    pub a_in: &'a [f64],
    /// b_in, m_in values.
    pub b_in: &'a [f64],
}

/// A solution, borrowed from the solver.
#[derive(Debug, Clone, Copy)]
pub struct EmbeddedSolution<'a> {
    /// The minimiser (n).
    pub x: &'a [f64],
    /// Multipliers of the equality rows (m_eq; P x + q + A_eq'y_eq + A_in'y_in = 0).
    pub y_eq: &'a [f64],
    /// Multipliers of the inequality rows (m_in, >= 0, zero off the active set).
    pub y_in: &'a [f64],
    /// Always [`EmbeddedStatus::Solved`].
    pub status: EmbeddedStatus,
    /// Working-set changes made.
    pub iterations: u32,
    /// 1/2 x'Px + q'x.
    pub objective: f64,
}

/// What the last solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmbeddedInfo {
    /// How it ended.
    pub status: EmbeddedStatus,
    /// Working-set changes made.
    pub iterations: u32,
    /// 1/2 x'Px + q'x at the end point (NaN unless solved).
    pub objective: f64,
}

/// A dense QP of fixed capacity (`n <= MAX_VARS`, `m_eq + m_in <= MAX_ROWS`) and its solver
/// state: the data, their transform to a least-distance problem, the working set, and the
/// active set of the last solve, which the next solve starts from. No heap; see the module docs.
#[derive(Debug, Clone)]
pub struct EmbeddedQp {
    n: usize,
    m_eq: usize,
    m_in: usize,
    settings: EmbeddedSettings,
    has_data: bool,
    p: [[f64; MAX_VARS]; MAX_VARS],
    q: [f64; MAX_VARS],
    /// A_eq's rows, then A_in's.
    a: [[f64; MAX_VARS]; MAX_ROWS],
    b: [f64; MAX_ROWS],
    ldp: Ldp,
    ws: WorkingSet,
    /// The last solution's active inequality rows (indices into A_in).
    warm: [usize; MAX_ACTIVE],
    n_warm: usize,
    x: [f64; MAX_VARS],
    /// Multipliers (solved) or the infeasibility certificate, equality rows first.
    y: [f64; MAX_ROWS],
    info: EmbeddedInfo,
}

impl EmbeddedQp {
    /// A solver for QPs of `n` variables, `m_eq` equality and `m_in` inequality rows.
    pub fn new(n: usize, m_eq: usize, m_in: usize, settings: &EmbeddedSettings) -> Result<Self, EmbeddedQpError> {
        check_capacity(n, m_eq, m_in)?;
        settings.validate()?;
        let m = m_eq + m_in;
        Ok(EmbeddedQp {
            n,
            m_eq,
            m_in,
            settings: *settings,
            has_data: false,
            p: [[0.0; MAX_VARS]; MAX_VARS],
            q: [0.0; MAX_VARS],
            a: [[0.0; MAX_VARS]; MAX_ROWS],
            b: [0.0; MAX_ROWS],
            ldp: Ldp::new(n, m),
            ws: WorkingSet::new(),
            warm: [0; MAX_ACTIVE],
            n_warm: 0,
            x: [0.0; MAX_VARS],
            y: [0.0; MAX_ROWS],
            info: EmbeddedInfo { status: EmbeddedStatus::Unsolved, iterations: 0, objective: f64::NAN },
        })
    }

    /// [`EmbeddedQp::new`] built in place on the heap: its 32 kB never pass through the stack,
    /// whose high-water mark at construction is part of a firmware's RAM.
    pub fn new_boxed(
        n: usize,
        m_eq: usize,
        m_in: usize,
        settings: &EmbeddedSettings,
    ) -> Result<Box<Self>, EmbeddedQpError> {
        check_capacity(n, m_eq, m_in)?;
        settings.validate()?;
        // SAFETY: all-zero bytes are a valid `EmbeddedQp`: its fields (and those of `Ldp`,
        // `WorkingSet`, `EmbeddedSettings`, `EmbeddedInfo`) are integers, bools, f64s, arrays of
        // them, and `EmbeddedStatus`, `repr(u8)` with `Unsolved` = 0.
        let mut qp = unsafe { Box::<Self>::new_zeroed().assume_init() };
        qp.settings = *settings;
        // Every other field as `new` sets it (`warm` is zero).
        qp.reset(n, m_eq, m_in)?;
        Ok(qp)
    }

    /// Makes this the solver of a new QP of `n` variables, `m_eq` equality and `m_in` inequality
    /// rows, as [`EmbeddedQp::new`] would build it (no data, no warm start), in place: one
    /// storage serves QPs of different shapes in turn. On error nothing changes.
    /// Allocation-free. A's rows of the new shape (m x n) are cleared, since
    /// [`EmbeddedQp::update_sparse`] keeps the positions off its pattern; P, the rest of A and
    /// the transform are left as they are: nothing reads them before the next
    /// [`EmbeddedQp::update`] writes them (a solve before it is refused); clearing all 27 kB
    /// cost a stage switch of the controller (benches/README.md).
    pub fn reset(&mut self, n: usize, m_eq: usize, m_in: usize) -> Result<(), EmbeddedQpError> {
        check_capacity(n, m_eq, m_in)?;
        // The new shape's part of A is cleared: `update_sparse` writes only its pattern's
        // positions and keeps the others, which must be zero, not the last QP's values (a
        // sparse QP retargeted after a dense one otherwise solves that QP's stale entries).
        for row in &mut self.a[..m_eq + m_in] {
            row[..n].fill(0.0);
        }
        self.reset_but_a(n, m_eq, m_in);
        Ok(())
    }

    /// [`EmbeddedQp::reset`] for a solver whose A has been written by
    /// [`EmbeddedQp::update_strided`] alone, at the positions `at_eq`, `at_in` (the last QP's):
    /// zeroing those leaves all of A zero, as clearing the new shape's rows would (a fraction of
    /// the stores: a stage switch of the controller).
    pub(crate) fn reset_strided(
        &mut self,
        n: usize,
        m_eq: usize,
        m_in: usize,
        at_eq: &[u16],
        at_in: &[u16],
    ) -> Result<(), EmbeddedQpError> {
        check_capacity(n, m_eq, m_in)?;
        // `update_strided`'s positions, in the last shape's split of the rows.
        let (eq, rest) = self.a.as_flattened_mut().split_at_mut(self.m_eq * MAX_VARS);
        for &k in at_eq {
            if let Some(x) = eq.get_mut(usize::from(k)) {
                *x = 0.0;
            }
        }
        for &k in at_in {
            if let Some(x) = rest.get_mut(usize::from(k)) {
                *x = 0.0;
            }
        }
        self.reset_but_a(n, m_eq, m_in);
        Ok(())
    }

    /// Everything of a reset but A (the shape checked).
    fn reset_but_a(&mut self, n: usize, m_eq: usize, m_in: usize) {
        (self.n, self.m_eq, self.m_in) = (n, m_eq, m_in);
        self.has_data = false;
        self.q = [0.0; MAX_VARS];
        self.b = [0.0; MAX_ROWS];
        self.ldp.reset(n, m_eq + m_in);
        // Empty, as new: its factor's entries are written by each join before they are read.
        self.ws.clear();
        self.n_warm = 0;
        self.x = [0.0; MAX_VARS];
        self.y = [0.0; MAX_ROWS];
        self.info = EmbeddedInfo { status: EmbeddedStatus::Unsolved, iterations: 0, objective: f64::NAN };
    }

    /// Replaces every value. The slices are checked (lengths, finiteness) and P factored before
    /// anything is written, so on error the previous data stay. The warm start is kept.
    pub fn update(&mut self, data: &EmbeddedQpData<'_>) -> Result<(), EmbeddedQpError> {
        let (n, m_eq, m_in) = (self.n, self.m_eq, self.m_in);
        self.load(data, (m_eq * n, m_in * n), false, |a| {
            let rows = data.a_eq.chunks_exact(n).chain(data.a_in.chunks_exact(n));
            for (dst, src) in a.iter_mut().zip(rows) {
                dst[..n].copy_from_slice(src);
            }
        })
    }

    /// [`EmbeddedQp::update`] with A_eq and A_in sparse: `data.a_eq` and `data.a_in` are the
    /// values at the row-major positions `at_eq` and `at_in` (a position past the rows is
    /// dropped), written straight into the solver's rows, so that no dense copy of them is kept
    /// beside the solver. The other positions keep their values: zero since
    /// [`EmbeddedQp::reset`], when every update gives the same positions (a QP pattern's).
    pub fn update_sparse(
        &mut self,
        data: &EmbeddedQpData<'_>,
        at_eq: &[u16],
        at_in: &[u16],
    ) -> Result<(), EmbeddedQpError> {
        let (n, m_eq, m_in) = (self.n, self.m_eq, self.m_in);
        self.load(data, (at_eq.len(), at_in.len()), false, |a| {
            let at = |k: u16| (usize::from(k) / n, usize::from(k) % n);
            for (&k, &v) in at_eq.iter().zip(data.a_eq) {
                let (r, c) = at(k);
                if r < m_eq {
                    a[r][c] = v;
                }
            }
            for (&k, &v) in at_in.iter().zip(data.a_in) {
                let (r, c) = at(k);
                if r < m_in {
                    a[m_eq + r][c] = v;
                }
            }
        })
    }

    /// [`EmbeddedQp::update_sparse`] with the positions `r * MAX_VARS + c` (the solver's own row
    /// stride: no division a value) for a caller that has checked every value finite (the QP
    /// layer, whose own check comes first): the values are checked once a tick, not twice. The
    /// lengths are checked; a position past the rows is dropped.
    pub(crate) fn update_strided(
        &mut self,
        data: &EmbeddedQpData<'_>,
        at_eq: &[u16],
        at_in: &[u16],
    ) -> Result<(), EmbeddedQpError> {
        let (m_eq, m_in) = (self.m_eq, self.m_in);
        self.load(data, (at_eq.len(), at_in.len()), true, |a| {
            // m_eq + m_in <= MAX_ROWS (`reset`).
            let (eq, rest) = a.as_flattened_mut().split_at_mut(m_eq * MAX_VARS);
            let rows_in = &mut rest[..m_in * MAX_VARS];
            for (&k, &v) in at_eq.iter().zip(data.a_eq) {
                if let Some(x) = eq.get_mut(usize::from(k)) {
                    *x = v;
                }
            }
            for (&k, &v) in at_in.iter().zip(data.a_in) {
                if let Some(x) = rows_in.get_mut(usize::from(k)) {
                    *x = v;
                }
            }
        })
    }

    /// An update: every slice checked (A_eq's and A_in's `a_len` long; finite unless `finite`
    /// says the caller checked), P factored, then A's rows written by `rows` and everything
    /// transformed.
    fn load(
        &mut self,
        data: &EmbeddedQpData<'_>,
        a_len: (usize, usize),
        finite: bool,
        rows: impl FnOnce(&mut [[f64; MAX_VARS]; MAX_ROWS]),
    ) -> Result<(), EmbeddedQpError> {
        let (n, m_eq, m_in) = (self.n, self.m_eq, self.m_in);
        let check = |arg, values: &[f64], expected| check(arg, values, expected, !finite);
        check("p", data.p, n * (n + 1) / 2)?;
        check("q", data.q, n)?;
        check("a_eq", data.a_eq, a_len.0)?;
        check("b_eq", data.b_eq, m_eq)?;
        check("a_in", data.a_in, a_len.1)?;
        check("b_in", data.b_in, m_in)?;
        // P factored from its upper triangle, then kept whole (no copy of it between).
        let mut l = [[0.0; MAX_VARS]; MAX_VARS];
        Ldp::cholesky_upper(data.p, n, &mut l).map_err(|column| EmbeddedQpError::NotPositiveDefinite { column })?;
        Ldp::symmetric_into(data.p, n, &mut self.p);
        self.q[..n].copy_from_slice(data.q);
        rows(&mut self.a);
        self.b[..m_eq].copy_from_slice(data.b_eq);
        self.b[m_eq..m_eq + m_in].copy_from_slice(data.b_in);
        self.ldp.transform(&l, &self.q, &self.a, &self.b);
        self.has_data = true;
        self.info = EmbeddedInfo { status: EmbeddedStatus::Unsolved, iterations: 0, objective: f64::NAN };
        Ok(())
    }

    /// Solves the QP on the current data, starting from the last solution's active set. A
    /// solution is returned; any other outcome is [`EmbeddedQpError::NotSolved`], and
    /// [`EmbeddedQp::info`] still describes it. Allocation-free and bounded by `max_iter`.
    pub fn solve(&mut self) -> Result<EmbeddedSolution<'_>, EmbeddedQpError> {
        if !self.has_data {
            return Err(EmbeddedQpError::NotSolved { status: EmbeddedStatus::Unsolved, iterations: 0 });
        }
        let (end, iterations) = self.run();
        let status = match end {
            End::Solved if self.meets_rows() => EmbeddedStatus::Solved,
            End::Solved => EmbeddedStatus::NumericalError,
            End::Infeasible if self.normalise_certificate() => EmbeddedStatus::PrimalInfeasible,
            End::Infeasible => EmbeddedStatus::NumericalError,
            End::Failed(s) => s,
        };
        let objective = if status.is_solved() { self.objective() } else { f64::NAN };
        self.info = EmbeddedInfo { status, iterations, objective };
        if !status.is_solved() {
            self.n_warm = 0;
            return Err(EmbeddedQpError::NotSolved { status, iterations });
        }
        self.n_warm = 0;
        for &r in self.ws.rows() {
            if r >= self.m_eq && self.n_warm < MAX_ACTIVE {
                self.warm[self.n_warm] = r - self.m_eq;
                self.n_warm += 1;
            }
        }
        let (n, m_eq, m) = (self.n, self.m_eq, self.m_eq + self.m_in);
        Ok(EmbeddedSolution {
            x: &self.x[..n],
            y_eq: &self.y[..m_eq],
            y_in: &self.y[m_eq..m],
            status,
            iterations,
            objective,
        })
    }

    /// What the last solve did.
    pub fn info(&self) -> EmbeddedInfo {
        self.info
    }

    /// After a [`EmbeddedStatus::PrimalInfeasible`] solve, the certificate `(y_eq, y_in)`:
    /// y_in >= 0, A_eq'y_eq + A_in'y_in = 0 (to rounding), b_eq'y_eq + b_in'y_in = -1.
    pub fn certificate(&self) -> Option<(&[f64], &[f64])> {
        if self.info.status != EmbeddedStatus::PrimalInfeasible {
            return None;
        }
        let (m_eq, m) = (self.m_eq, self.m_eq + self.m_in);
        Some((&self.y[..m_eq], &self.y[m_eq..m]))
    }

    /// The inequality rows (indices into A_in) the next solve starts from: the last solution's
    /// active set, empty after a failed solve.
    pub fn warm_start(&self) -> &[usize] {
        &self.warm[..self.n_warm]
    }

    /// Sets the rows the next solve starts from (indices into A_in; rows out of range, repeated
    /// or beyond the capacity are ignored, and a row dependent on those before it is dropped).
    pub fn set_warm_start(&mut self, rows: &[usize]) {
        self.n_warm = 0;
        for &r in rows {
            if r < self.m_in && self.n_warm < MAX_ACTIVE && !self.warm[..self.n_warm].contains(&r) {
                self.warm[self.n_warm] = r;
                self.n_warm += 1;
            }
        }
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of equality rows.
    pub fn m_eq(&self) -> usize {
        self.m_eq
    }

    /// Number of inequality rows.
    pub fn m_in(&self) -> usize {
        self.m_in
    }

    /// Scales y to b'y = -1 (flipping an all-equality ray); false unless b'y < 0 is clear and
    /// the inequality part nonnegative.
    fn normalise_certificate(&mut self) -> bool {
        let m = self.m_eq + self.m_in;
        let mut by: f64 = self.b[..m].iter().zip(&self.y[..m]).map(|(b, y)| b * y).sum();
        if self.y[self.m_eq..m].iter().all(|&y| y == 0.0) && by > 0.0 {
            self.y[..m].iter_mut().for_each(|y| *y = -*y);
            by = -by;
        }
        let size: f64 = self.b[..m].iter().zip(&self.y[..m]).map(|(b, y)| (b * y).abs()).sum();
        let clear = by < -self.settings.tol_primal * size; // (false for NaN)
        if !clear || self.y[self.m_eq..m].iter().any(|&y| y < 0.0) {
            return false;
        }
        self.y[..m].iter_mut().for_each(|y| *y /= -by);
        true
    }

    /// The final check: x meets every original row to `tol_check` (relative to the row's terms).
    fn meets_rows(&self) -> bool {
        let n = self.n;
        let x = &self.x[..n];
        if !x.iter().all(|v| v.is_finite()) {
            return false;
        }
        // A mirror row's products are its partner's negated (`Ldp::is_mirror`; a zero's sign
        // changes no comparison below), its largest term the same.
        let (mut ax, mut largest) = (0.0, 0.0f64);
        (0..self.m_eq + self.m_in).all(|i| {
            if self.ldp.is_mirror(i) {
                ax = -ax;
            } else {
                let row = &self.a[i][..n];
                ax = dot(row, x);
                largest = row.iter().zip(x).fold(0.0f64, |a, (r, v)| a.max((r * v).abs()));
            }
            let size = self.b[i].abs().max(1.0).max(largest);
            let r = ax - self.b[i];
            let tol = self.settings.tol_check * size;
            if i < self.m_eq {
                r.abs() <= tol
            } else {
                r <= tol
            }
        })
    }

    /// 1/2 x'Px + q'x.
    fn objective(&self) -> f64 {
        let n = self.n;
        let x = &self.x[..n];
        let quad: f64 = (0..n).map(|r| x[r] * dot(&self.p[r][..n], x)).sum();
        0.5 * quad + dot(&self.q[..n], x)
    }
}

/// A QP of `n` variables and `m_eq + m_in` rows fits the capacities.
fn check_capacity(n: usize, m_eq: usize, m_in: usize) -> Result<(), EmbeddedQpError> {
    if n == 0 || n > MAX_VARS {
        return Err(EmbeddedQpError::Capacity { what: "n", max: MAX_VARS, got: n });
    }
    let m = m_eq.saturating_add(m_in);
    if m > MAX_ROWS {
        return Err(EmbeddedQpError::Capacity { what: "rows", max: MAX_ROWS, got: m });
    }
    Ok(())
}

/// Length and (with `finite`) finiteness of one value slice.
fn check(arg: &'static str, values: &[f64], expected: usize, finite: bool) -> Result<(), EmbeddedQpError> {
    if values.len() != expected {
        return Err(EmbeddedQpError::SizeMismatch { arg, expected, got: values.len() });
    }
    if !finite {
        return Ok(());
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(EmbeddedQpError::NonFinite { arg, index }),
        None => Ok(()),
    }
}
