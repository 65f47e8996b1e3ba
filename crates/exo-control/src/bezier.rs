//! The desired outputs h_d(t) of a domain as a Bezier polynomial in the phase
//! s = t_bez = (t - t_start) / duration (eq. 45), with the re-anchoring at a domain start of
//! Appendix D.
//!
//! h_d(s) = sum_k alpha_k C(M, k) s^k (1 - s)^(M - k), one row of M + 1 coefficients alpha per
//! output: the convention of the motion files (`trajectories/README.md`, channel
//! `/motion/<domain>/bezier`) and of the pipeline's `exo_traj/bezier.py`. By the chain rule
//! dh_d/dt = (dh_d/ds) / duration and d2h_d/dt2 = (d2h_d/ds2) / duration^2, with
//! dh_d/ds = M sum_k (alpha_{k+1} - alpha_k) b_{k,M-1}(s) and
//! d2h_d/ds2 = M (M - 1) sum_k (alpha_{k+2} - 2 alpha_{k+1} + alpha_k) b_{k,M-2}(s). All three are
//! evaluated by de Casteljau's algorithm (numerically stable on [0, 1]), allocation-free.
//!
//! # Outside [0, 1]: hold
//! For s > 1 the curve holds its end: h_d = alpha_M, dh_d/dt = d2h_d/dt2 = 0 (and for s < 0,
//! which a supervisor should never ask for, h_d = alpha_0 with zero rates). The rates jump to
//! zero at s = 1 where the curve's end rate is not zero. Where this matters: the sitting domain
//! ends only when t_bez = 1 *and* the chair carries at most 25 % of the weight (Appendix D), so
//! the controller may sit past s = 1 regulating to the curve's end; the stand 2 domain hands
//! over to the SP controller at t_bez = 0.95, before its end. The pipeline's `bezier.evaluate`
//! extrapolates the polynomial instead (its docstring leaves the choice to the supervisor).
//!
//! # Re-anchoring (Appendix D)
//! "At the beginning of each domain the Bezier coefficients are modified such that y(t0) = 0".
//! [`BezierOutputs::reanchor`] restarts the nominal curve at the actual domain start t0
//! (t_bez = 0 there) and replaces its first two coefficients, from the actual h0(q(t0)) and
//! J_h qdot(t0); alpha_2 .. alpha_M, hence h_d at s = 1 and the end of the curve, are kept
//! (degree >= 2). How the rate is treated is a [`Reanchor`] choice (see there: the paper's
//! sentence reads two ways). For chair-to-stand, stand 1 and stand 2 share one curve and t_bez
//! is not reset between them (Appendix D-1): do not re-anchor there.
//!
//! # Examples
//! ```
//! use exo_control::bezier::{BezierOutputs, Reanchor};
//! use exo_control::outputs::DesiredOutputs;
//! // One output, degree 2, over t in [1, 3]: h_d(s) = (1 - s)^2 + 4 s (1 - s) + 3 s^2.
//! let mut bz = BezierOutputs::new(&[[1.0, 2.0, 3.0]], 1.0, 2.0)?;
//! let mut d = DesiredOutputs::new();
//! bz.evaluate(2.0, &mut d)?; // s = 0.5
//! assert!((d.h()[0] - 2.0).abs() < 1e-15);
//! assert!((d.hdot()[0] - 1.0).abs() < 1e-15); // dh_d/ds = 2, over a 2 s duration
//! // Re-anchor at t0 = 1.2 on the actual h0 = 1.1 and J_h qdot = 0.3.
//! bz.reanchor(1.2, &[1.1], &[0.3], Reanchor::MatchState)?;
//! bz.evaluate(1.2, &mut d)?;
//! assert!((d.h()[0] - 1.1).abs() < 1e-15 && (d.hdot()[0] - 0.3).abs() < 1e-15);
//! # Ok::<(), exo_control::outputs::OutputError>(())
//! ```

use crate::outputs::{DesiredOutputs, OutputError, OutputTerms, MAX_OUTPUTS};

/// The highest Bezier degree M held (the paper uses 5 sitting and 6 standing).
pub const MAX_BEZIER_DEGREE: usize = 10;

const MAX_COEFFS: usize = MAX_BEZIER_DEGREE + 1;

/// How [`BezierOutputs::reanchor`] sets the curve's initial rate. Both give h_d(t0) = h0(q(t0)),
/// i.e. y(t0) = 0, by alpha_0 = h0.
///
/// The paper (Appendix D) asks for "y(t0) = 0 while still maintaining the same value for
/// ydot(t0)", and DESIGN.md "y(t0) = 0 keeping ydot(t0)". Read with ydot the error rate (eq. 17),
/// that is [`Reanchor::KeepRate`], which the pipeline's `bezier.reanchor` implements; read with
/// ydot the output's own rate, it is [`Reanchor::MatchState`], the exo-control brief's formula and
/// the default here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reanchor {
    /// The curve starts at the actual state: alpha_0 = h0, alpha_1 = h0 + (J_h qdot) duration / M,
    /// so h_d(t0) = h0 and dh_d/dt(t0) = J_h qdot: y(t0) = 0 and ydot(t0) = 0. No feedback acts at
    /// t0; the curve bends back to the nominal alpha_2 .. alpha_M.
    #[default]
    MatchState,
    /// The curve is shifted at its start: alpha_0 and alpha_1 both move by h0 - alpha_0, so
    /// h_d(t0) = h0 and dh_d/dt(t0) is the nominal curve's: y(t0) = 0 and ydot(t0) = J_h qdot - the
    /// nominal initial rate, what it was before re-anchoring. `exo_traj.bezier.reanchor`.
    KeepRate,
}

/// The desired outputs of a domain: ny rows of M + 1 Bezier coefficients over
/// [t_start, t_start + duration] (eq. 45), evaluated allocation-free.
///
/// It keeps the nominal coefficients (from the motion file) and the working ones that
/// [`BezierOutputs::reanchor`] modifies; [`BezierOutputs::reset`] restores the nominal curve.
#[derive(Debug, Clone, PartialEq)]
pub struct BezierOutputs {
    ny: usize,
    degree: usize,
    nominal: [[f64; MAX_COEFFS]; MAX_OUTPUTS],
    coefficients: [[f64; MAX_COEFFS]; MAX_OUTPUTS],
    nominal_t_start: f64,
    t_start: f64,
    duration: f64,
}

impl BezierOutputs {
    /// A Bezier curve from its coefficient rows (ny rows, 1 <= ny <= [`MAX_OUTPUTS`], each of
    /// M + 1 values, 1 <= M <= [`MAX_BEZIER_DEGREE`]), its start time and duration (s, > 0).
    pub fn new<R: AsRef<[f64]>>(coefficients: &[R], t_start: f64, duration: f64) -> Result<Self, OutputError> {
        let ny = coefficients.len();
        if ny == 0 || ny > MAX_OUTPUTS {
            return Err(OutputError::OutputCount { got: ny });
        }
        let n = coefficients[0].as_ref().len();
        if !(2..=MAX_COEFFS).contains(&n) {
            let degree = n.saturating_sub(1);
            return Err(OutputError::BezierDegree { degree, min: 1, max: MAX_BEZIER_DEGREE });
        }
        if !t_start.is_finite() {
            return Err(OutputError::NonFinite { arg: "t_start", index: 0 });
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(OutputError::Duration { duration });
        }
        let mut nominal = [[0.0; MAX_COEFFS]; MAX_OUTPUTS];
        for (r, row) in coefficients.iter().enumerate() {
            let row = row.as_ref();
            if row.len() != n {
                return Err(OutputError::SizeMismatch { arg: "coefficients", expected: n, got: row.len() });
            }
            if row.iter().any(|v| !v.is_finite()) {
                return Err(OutputError::NonFinite { arg: "coefficients", index: r });
            }
            nominal[r][..n].copy_from_slice(row);
        }
        Ok(BezierOutputs {
            ny,
            degree: n - 1,
            nominal,
            coefficients: nominal,
            nominal_t_start: t_start,
            t_start,
            duration,
        })
    }

    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Degree M.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Start of the curve (t_bez = 0), s: the motion's, or the t0 of the last re-anchoring.
    pub fn t_start(&self) -> f64 {
        self.t_start
    }

    /// The motion's start of the curve (t_bez = 0 before any re-anchoring), s.
    pub fn nominal_t_start(&self) -> f64 {
        self.nominal_t_start
    }

    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The working coefficients of output `row` (M + 1); empty for a row past ny.
    pub fn coefficients(&self, row: usize) -> &[f64] {
        self.coefficients.get(row).filter(|_| row < self.ny).map_or(&[], |c| &c[..=self.degree])
    }

    /// The nominal coefficients of output `row` (M + 1), as constructed; empty past ny.
    pub fn nominal_coefficients(&self, row: usize) -> &[f64] {
        self.nominal.get(row).filter(|_| row < self.ny).map_or(&[], |c| &c[..=self.degree])
    }

    /// The phase t_bez = (t - t_start) / duration (eq. 45), not clamped.
    pub fn phase(&self, t: f64) -> f64 {
        (t - self.t_start) / self.duration
    }

    /// h_d, dh_d/dt, d2h_d/dt2 at time `t` (s) into `out`; past the end (t_bez > 1) the curve
    /// holds its end with zero rates (module docs). Allocation-free; on error `out` is untouched.
    pub fn evaluate(&self, t: f64, out: &mut DesiredOutputs) -> Result<(), OutputError> {
        if !t.is_finite() {
            return Err(OutputError::NonFinite { arg: "t", index: 0 });
        }
        self.evaluate_phase(self.phase(t), out)
    }

    /// As [`BezierOutputs::evaluate`], at the phase `s` = t_bez directly (rates still per second).
    pub fn evaluate_phase(&self, s: f64, out: &mut DesiredOutputs) -> Result<(), OutputError> {
        if !s.is_finite() {
            return Err(OutputError::NonFinite { arg: "s", index: 0 });
        }
        out.reset(self.ny);
        let m = self.degree;
        let held = !(0.0..=1.0).contains(&s);
        let s = s.clamp(0.0, 1.0);
        let (inv_t, mf) = (1.0 / self.duration, m as f64);
        for r in 0..self.ny {
            let a = &self.coefficients[r];
            let mut buf = [0.0; MAX_COEFFS];
            buf[..=m].copy_from_slice(&a[..=m]);
            out.h[r] = casteljau(&mut buf[..=m], s);
            if held {
                continue;
            }
            for k in 0..m {
                buf[k] = a[k + 1] - a[k];
            }
            out.hdot[r] = mf * casteljau(&mut buf[..m], s) * inv_t;
            if m >= 2 {
                for k in 0..m - 1 {
                    buf[k] = a[k + 2] - 2.0 * a[k + 1] + a[k];
                }
                out.hddot[r] = mf * (mf - 1.0) * casteljau(&mut buf[..m - 1], s) * inv_t * inv_t;
            }
        }
        Ok(())
    }

    /// Re-anchors the nominal curve at a domain start (Appendix D): t_bez = 0 at `t0`, and
    /// from the actual outputs `h0` = h0(q(t0)) and their rate `hdot` = J_h qdot(t0) (ny each),
    /// alpha_0 = h0 and alpha_1 as `mode` says; alpha_2 .. alpha_M are the nominal ones. Needs
    /// degree >= 2 (so the curve's end is kept). Allocation-free; on error nothing changes.
    pub fn reanchor(&mut self, t0: f64, h0: &[f64], hdot: &[f64], mode: Reanchor) -> Result<(), OutputError> {
        if self.degree < 2 {
            return Err(OutputError::BezierDegree { degree: self.degree, min: 2, max: MAX_BEZIER_DEGREE });
        }
        if !t0.is_finite() {
            return Err(OutputError::NonFinite { arg: "t0", index: 0 });
        }
        for (arg, v) in [("h0", h0), ("hdot", hdot)] {
            if v.len() != self.ny {
                return Err(OutputError::OutputsDiffer { arg, expected: self.ny, got: v.len() });
            }
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(OutputError::NonFinite { arg, index });
            }
        }
        self.coefficients = self.nominal;
        let step = self.duration / self.degree as f64;
        for r in 0..self.ny {
            let c = &mut self.coefficients[r];
            c[1] = match mode {
                Reanchor::MatchState => h0[r] + hdot[r] * step,
                Reanchor::KeepRate => c[1] + (h0[r] - c[0]),
            };
            c[0] = h0[r];
        }
        self.t_start = t0;
        Ok(())
    }

    /// [`BezierOutputs::reanchor`] on evaluated outputs: h0 = `terms.h()`, rate `terms.hdot()`.
    pub fn reanchor_to(&mut self, t0: f64, terms: &OutputTerms, mode: Reanchor) -> Result<(), OutputError> {
        self.reanchor(t0, terms.h(), terms.hdot(), mode)
    }

    /// Moves the start of the curve (t_bez = 0) to `t0` without changing the coefficients.
    pub fn set_t_start(&mut self, t0: f64) -> Result<(), OutputError> {
        if !t0.is_finite() {
            return Err(OutputError::NonFinite { arg: "t0", index: 0 });
        }
        self.t_start = t0;
        Ok(())
    }

    /// Makes the nominal curve the way back (the safe abort's return to the seat,
    /// [`crate::controller::AbortSettings`]): the sub-curve over t_bez in [0, `s`] (`s` clamped to
    /// [0, 1]; de Casteljau's subdivision keeps the degree) run backwards, from h_d(s) to the
    /// curve's start, over `s` times the duration but at least `min_duration` s. Re-anchor it
    /// at the abort ([`BezierOutputs::reanchor`]) to start on the measured state. Returns the new
    /// duration. Allocation-free; on error nothing changes.
    pub fn reverse_to_start(&mut self, s: f64, min_duration: f64) -> Result<f64, OutputError> {
        if !s.is_finite() {
            return Err(OutputError::NonFinite { arg: "s", index: 0 });
        }
        if !(min_duration.is_finite() && min_duration > 0.0) {
            return Err(OutputError::Duration { duration: min_duration });
        }
        let s = s.clamp(0.0, 1.0);
        let m = self.degree;
        for r in 0..self.ny {
            // Level j of de Casteljau's triangle starts with the left sub-curve's control point j.
            let mut buf = self.nominal[r];
            let mut left = [0.0; MAX_COEFFS];
            left[0] = buf[0];
            for (level, l) in left.iter_mut().enumerate().take(m + 1).skip(1) {
                for k in 0..=m - level {
                    buf[k] = (1.0 - s) * buf[k] + s * buf[k + 1];
                }
                *l = buf[0];
            }
            for k in 0..=m {
                self.nominal[r][k] = left[m - k];
            }
        }
        self.coefficients = self.nominal;
        self.duration = (s * self.duration).max(min_duration);
        Ok(self.duration)
    }

    /// Restores the nominal coefficients and start time.
    pub fn reset(&mut self) {
        self.coefficients = self.nominal;
        self.t_start = self.nominal_t_start;
    }
}

/// De Casteljau's algorithm: the Bezier polynomial with control values `b` at `s`
/// (overwrites `b`).
fn casteljau(b: &mut [f64], s: f64) -> f64 {
    let n = b.len();
    let u = 1.0 - s;
    for level in 1..n {
        for k in 0..n - level {
            b[k] = u * b[k] + s * b[k + 1];
        }
    }
    b[0]
}
