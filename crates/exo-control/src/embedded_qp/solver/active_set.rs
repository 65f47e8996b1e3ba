//! The dual active-set loop of [`EmbeddedQp`] (Arnström, Bemporad & Axehill 2022,
//! Algorithm 1), with the infeasibility certificate it reads off a dual ray.

use super::super::ldp::{dot, Ldp};
use super::super::status::EmbeddedStatus;
use super::super::working_set::WorkingSet;
use super::super::{MAX_ACTIVE, MAX_VARS};
use super::EmbeddedQp;

/// How the loop ended (before the final checks).
pub(super) enum End {
    Solved,
    Infeasible,
    Failed(EmbeddedStatus),
}

impl EmbeddedQp {
    /// The dual active-set loop (Arnström et al. 2022, Algorithm 1, with equality rows kept in
    /// the working set): the dual iterate lambda >= 0 on the working set W, W grown by the most
    /// violated row while the multipliers of W stay nonnegative, shrunk by the first multiplier
    /// to reach zero on the way to negative ones, or along the dual ray of a dependent row.
    pub(super) fn run(&mut self) -> (End, u32) {
        let n = self.n;
        let (m_eq, m) = (self.m_eq, self.m_eq + self.m_in);
        let s = self.settings;
        self.ws.clear();
        self.y[..m].fill(0.0);

        // Zero rows: 0 <= b_i (0 = b_i) holds or is its own certificate.
        for i in 0..m {
            if self.ldp.is_zero_row(i) {
                let b = self.b[i];
                let broken = if i < m_eq { b.abs() > s.tol_primal } else { b < -s.tol_primal };
                if broken {
                    self.y[i] = -1.0 / b;
                    return (End::Infeasible, 0);
                }
            }
        }
        let mut lam = [0.0; MAX_ACTIVE];

        // Equality rows: all in W; a dependent one is redundant or contradicts the others.
        for i in 0..m_eq {
            if self.ldp.is_zero_row(i) {
                continue;
            }
            join(&mut self.ws, &self.ldp, i, n, s.tol_pivot);
            if self.ws.is_singular() {
                let k = self.ws.len();
                let mut p = [0.0; MAX_ACTIVE];
                self.ws.null_direction(&mut p[..k]);
                let rows = self.ws.rows();
                let dp: f64 = rows.iter().zip(&p).map(|(&r, pj)| self.ldp.d[r] * pj).sum();
                let size = rows.iter().fold(1.0f64, |a, &r| a.max(self.ldp.d[r].abs()));
                let p1: f64 = p[..k].iter().map(|v| v.abs()).sum();
                if dp.abs() <= s.tol_primal * size * p1 {
                    self.ws.pop();
                } else {
                    self.set_certificate(&p[..k]);
                    return (End::Infeasible, 0);
                }
            }
        }

        // The warm start: the last active set, with zero multipliers (dual feasible).
        for w in 0..self.n_warm {
            let i = self.warm[w] + m_eq;
            if i < m && !self.ldp.is_zero_row(i) && !self.ws.contains(i) && self.ws.len() < n {
                join(&mut self.ws, &self.ldp, i, n, s.tol_pivot);
                if self.ws.is_singular() {
                    self.ws.pop();
                }
            }
        }

        for iteration in 0..s.max_iter {
            let k = self.ws.len();
            if self.ws.is_singular() {
                // M_W' p = 0 and d_W'p < 0: the dual objective falls without bound along p
                // unless a multiplier of an inequality row reaches zero first.
                let mut p = [0.0; MAX_ACTIVE];
                self.ws.null_direction(&mut p[..k]);
                let pmax = p[..k].iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let mut block: Option<(usize, f64)> = None;
                for (j, &r) in self.ws.rows().iter().enumerate() {
                    if r >= m_eq && p[j] < -1e-14 * pmax {
                        let step = lam[j] / -p[j];
                        if block.is_none_or(|(b, best)| step < best || (step == best && p[j] < p[b])) {
                            block = Some((j, step));
                        }
                    }
                }
                let Some((b, alpha)) = block else {
                    self.set_certificate(&p[..k]);
                    return (End::Infeasible, iteration + 1);
                };
                for j in 0..k {
                    lam[j] += alpha * p[j];
                }
                self.leave(&mut lam, b);
                continue;
            }

            // The multipliers that make every row of W active: G lambda* = -d_W.
            let mut sol = [0.0; MAX_ACTIVE];
            for (j, &r) in self.ws.rows().iter().enumerate() {
                sol[j] = -self.ldp.d[r];
            }
            self.ws.solve(&mut sol[..k]);
            if !sol[..k].iter().all(|v| v.is_finite()) {
                return (End::Failed(EmbeddedStatus::NumericalError), iteration + 1);
            }
            let big = sol[..k].iter().fold(1.0f64, |a, v| a.max(v.abs()));
            let lam_tol = s.tol_dual * big;
            let mut block: Option<(usize, f64)> = None;
            for (j, &r) in self.ws.rows().iter().enumerate() {
                if r >= m_eq && sol[j] < -lam_tol {
                    let step = lam[j] / (lam[j] - sol[j]);
                    if block.is_none_or(|(b, best)| step < best || (step == best && sol[j] < sol[b])) {
                        block = Some((j, step));
                    }
                }
            }
            if let Some((b, alpha)) = block {
                for j in 0..k {
                    lam[j] += alpha * (sol[j] - lam[j]);
                }
                self.leave(&mut lam, b);
                continue;
            }

            // Dual feasible: u = -M_W' lambda*; done unless a row outside W is violated.
            for (j, &r) in self.ws.rows().iter().enumerate() {
                lam[j] = if r >= m_eq { sol[j].max(0.0) } else { sol[j] };
            }
            let mut u = [0.0; MAX_VARS];
            for (j, &r) in self.ws.rows().iter().enumerate() {
                let row = &self.ldp.rows[r];
                for c in 0..n {
                    u[c] -= lam[j] * row[c];
                }
            }
            let unorm = crate::sqrt::sqrt(dot(&u[..n], &u[..n]));
            let mut worst: Option<(usize, f64)> = None;
            // A mirror's product is its partner's negated (`Ldp::is_mirror`; a zero's sign
            // changes no comparison below).
            let mut last: Option<(usize, f64)> = None;
            for i in m_eq..m {
                if self.ldp.is_zero_row(i) || self.ws.contains(i) {
                    continue;
                }
                let d = self.ldp.d[i];
                let mu_d = match last {
                    Some((r, p)) if r + 1 == i && self.ldp.is_mirror(i) => -p,
                    _ => dot(&self.ldp.rows[i][..n], &u[..n]),
                };
                last = Some((i, mu_d));
                let mu = mu_d - d;
                if mu > s.tol_primal * unorm.max(d.abs()).max(1.0) && worst.is_none_or(|(_, w)| mu > w) {
                    worst = Some((i, mu));
                }
            }
            match worst {
                None => {
                    self.ldp.x_of(&u, &mut self.x);
                    for (j, &r) in self.ws.rows().iter().enumerate() {
                        self.y[r] = lam[j] / self.ldp.scale[r];
                    }
                    return (End::Solved, iteration + 1);
                }
                Some((i, _)) => {
                    if !self.ws.has_room() {
                        return (End::Failed(EmbeddedStatus::NumericalError), iteration + 1);
                    }
                    join(&mut self.ws, &self.ldp, i, n, s.tol_pivot);
                    lam[k] = 0.0;
                }
            }
        }
        (End::Failed(EmbeddedStatus::MaxIterations), s.max_iter)
    }

    /// Removes W's row at position `b` and its multiplier (the others' clamped at zero).
    fn leave(&mut self, lam: &mut [f64; MAX_ACTIVE], b: usize) {
        let k = self.ws.len();
        for j in b..k.saturating_sub(1) {
            lam[j] = lam[j + 1];
        }
        self.ws.remove(b, self.settings.tol_pivot);
        for (j, &r) in self.ws.rows().iter().enumerate() {
            if r >= self.m_eq {
                lam[j] = lam[j].max(0.0);
            }
        }
    }

    /// y from the dual ray p over W: y_r = p_j / s_r (the rows' scales undone).
    fn set_certificate(&mut self, p: &[f64]) {
        self.y.fill(0.0);
        for (&r, &pj) in self.ws.rows().iter().zip(p) {
            // (An inequality's ray component is >= 0 up to rounding: no row blocked.)
            let pj = if r >= self.m_eq { pj.max(0.0) } else { pj };
            self.y[r] = pj / self.ldp.scale[r];
        }
    }
}

/// Puts row `i` into W: its products with W's rows, a forced zero pivot once W spans R^n.
fn join(ws: &mut WorkingSet, ldp: &Ldp, i: usize, n: usize, tol_pivot: f64) {
    let mut g = [0.0; MAX_ACTIVE];
    let k = ws.len();
    let row = &ldp.rows[i][..n];
    for (gj, &r) in g.iter_mut().zip(ws.rows()) {
        *gj = dot(&ldp.rows[r][..n], row);
    }
    ws.push(i, &g[..k], tol_pivot, k >= n);
}
