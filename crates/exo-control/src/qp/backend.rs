//! The controller's QP behind one interface, on either backend ([`QpBackend`]): Clarabel
//! (`Qp`, the reference; std builds only) or the embedded dense solver ([`crate::embedded_qp`],
//! what firmware runs, and the only backend without std). Both take the same [`QpPattern`] and [`QpData`]; the embedded one gets the values
//! scattered into its dense storage (P's upper triangle, A row-major), zeros off the pattern.

use alloc::boxed::Box;
use alloc::vec;
use alloc::vec::Vec;

#[cfg(feature = "std")]
use super::clarabel::Qp;
use super::data::{QpData, QpSolution};
use super::error::QpError;
use super::pattern::QpPattern;
use super::settings::QpSettings;
use super::status::QpStatus;
use crate::embedded_qp::{EmbeddedQp, EmbeddedQpData, EmbeddedQpError, EmbeddedSettings};

/// Which solver a controller's QPs run on: a setting of std builds (Clarabel by default);
/// without std the embedded solver is the only one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QpBackend {
    /// Clarabel's interior point (the std build's solver and the reference).
    #[cfg(feature = "std")]
    #[default]
    Clarabel,
    /// The embedded dual active-set solver (no_std, no allocation, warm-started).
    #[cfg_attr(not(feature = "std"), default)]
    Embedded,
}

impl QpBackend {
    /// `clarabel` or `embedded`.
    pub fn name(self) -> &'static str {
        match self {
            #[cfg(feature = "std")]
            QpBackend::Clarabel => "clarabel",
            QpBackend::Embedded => "embedded",
        }
    }
}

/// A QP of fixed pattern on one backend: built once (all allocation), updated and solved
/// every tick.
pub struct QpSolver {
    inner: Inner,
}

enum Inner {
    #[cfg(feature = "std")]
    Clarabel(Qp),
    // Boxed: the embedded solver's fixed-capacity storage is 32 kB.
    Embedded(Box<Dense>),
}

/// The embedded solver with the pattern's scatter into its dense storage.
struct Dense {
    qp: EmbeddedQp,
    pattern: QpPattern,
    p: Vec<f64>,
    a_eq: Vec<f64>,
    a_in: Vec<f64>,
    /// The last update's P was not positive definite: the next solve reports it.
    singular: bool,
}

impl QpSolver {
    /// The QP of `pattern` on `backend`, set up with `data` (Clarabel's equilibration and the
    /// embedded solver's first factor are computed from it). `settings` are Clarabel's; the
    /// embedded solver runs its defaults ([`EmbeddedSettings`]).
    #[cfg_attr(not(feature = "std"), expect(unused_variables, reason = "the settings are Clarabel's"))]
    pub fn new(
        backend: QpBackend,
        pattern: &QpPattern,
        data: &QpData<'_>,
        settings: &QpSettings,
    ) -> Result<Self, QpError> {
        let inner = match backend {
            #[cfg(feature = "std")]
            QpBackend::Clarabel => Inner::Clarabel(Qp::new(pattern, data, settings)?),
            QpBackend::Embedded => {
                let (n, m_eq, m_in) = (pattern.n(), pattern.m_eq(), pattern.m_in());
                let qp = EmbeddedQp::new(n, m_eq, m_in, &EmbeddedSettings::default()).map_err(embedded_err)?;
                let mut d = Box::new(Dense {
                    qp,
                    pattern: pattern.clone(),
                    p: vec![0.0; n * (n + 1) / 2],
                    a_eq: vec![0.0; m_eq * n],
                    a_in: vec![0.0; m_in * n],
                    singular: false,
                });
                d.update(data)?;
                Inner::Embedded(d)
            }
        };
        Ok(QpSolver { inner })
    }

    /// New values in the pattern's order (checked: lengths, finiteness).
    pub fn update(&mut self, data: &QpData<'_>) -> Result<(), QpError> {
        match &mut self.inner {
            #[cfg(feature = "std")]
            Inner::Clarabel(qp) => qp.update(data),
            Inner::Embedded(d) => d.update(data),
        }
    }

    /// Solves on the current values; anything but a usable x is [`QpError::NotSolved`].
    pub fn solve(&mut self) -> Result<QpSolution<'_>, QpError> {
        match &mut self.inner {
            #[cfg(feature = "std")]
            Inner::Clarabel(qp) => qp.solve(),
            Inner::Embedded(d) => {
                if d.singular {
                    return Err(QpError::NotSolved { status: QpStatus::NumericalError, iterations: 0 });
                }
                let s = d.qp.solve().map_err(embedded_err)?;
                Ok(QpSolution {
                    x: s.x,
                    y_eq: s.y_eq,
                    y_in: s.y_in,
                    status: s.status.into(),
                    iterations: s.iterations,
                    objective: s.objective,
                })
            }
        }
    }

    /// The backend.
    pub fn backend(&self) -> QpBackend {
        match self.inner {
            #[cfg(feature = "std")]
            Inner::Clarabel(_) => QpBackend::Clarabel,
            Inner::Embedded(_) => QpBackend::Embedded,
        }
    }
}

impl Dense {
    /// Scatters `data` into the dense storage and hands it to the solver.
    fn update(&mut self, data: &QpData<'_>) -> Result<(), QpError> {
        let pat = &self.pattern;
        let n = pat.n();
        let checks = [
            ("p", data.p, pat.p.len()),
            ("q", data.q, n),
            ("a_eq", data.a_eq, pat.a_eq.len()),
            ("b_eq", data.b_eq, pat.m_eq()),
            ("a_in", data.a_in, pat.a_in.len()),
            ("b_in", data.b_in, pat.m_in()),
        ];
        for (arg, values, expected) in checks {
            if values.len() != expected {
                return Err(QpError::SizeMismatch { arg, expected, got: values.len() });
            }
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(QpError::NonFinite { arg, index, value });
            }
        }
        // P's upper triangle, row by row: entry (r, c), c >= r, at r n - r (r - 1) / 2 + c - r.
        for (&(r, c), &v) in pat.p.iter().zip(data.p) {
            if let Some(x) = self.p.get_mut(r * n - r * r.saturating_sub(1) / 2 + c - r) {
                *x = v;
            }
        }
        scatter(&mut self.a_eq, &pat.a_eq, data.a_eq, n);
        scatter(&mut self.a_in, &pat.a_in, data.a_in, n);
        let dense = EmbeddedQpData {
            p: &self.p,
            q: data.q,
            a_eq: &self.a_eq,
            b_eq: data.b_eq,
            a_in: &self.a_in,
            b_in: data.b_in,
        };
        // A P the factorisation refuses is the solve's failure, not the update's: the
        // controller's fallbacks take it as they take an unsolved QP.
        match self.qp.update(&dense) {
            Ok(()) => {
                self.singular = false;
                Ok(())
            }
            Err(EmbeddedQpError::NotPositiveDefinite { .. }) => {
                self.singular = true;
                Ok(())
            }
            Err(e) => Err(embedded_err(e)),
        }
    }
}

/// Writes `values` at the row-major positions of `entries` in the n-column `dense`.
fn scatter(dense: &mut [f64], entries: &[(usize, usize)], values: &[f64], n: usize) {
    for (&(r, c), &v) in entries.iter().zip(values) {
        if let Some(x) = dense.get_mut(r * n + c) {
            *x = v;
        }
    }
}

/// The embedded solver's errors as the QP layer's: a solve that did not end solved is
/// [`QpError::NotSolved`] (the controller's fallbacks take over); a size the fixed capacity
/// cannot hold is a setting out of range.
fn embedded_err(e: EmbeddedQpError) -> QpError {
    match e {
        EmbeddedQpError::NotSolved { status, iterations } => QpError::NotSolved { status: status.into(), iterations },
        EmbeddedQpError::NotPositiveDefinite { .. } => {
            QpError::NotSolved { status: QpStatus::NumericalError, iterations: 0 }
        }
        EmbeddedQpError::SizeMismatch { arg, expected, got } => QpError::SizeMismatch { arg, expected, got },
        EmbeddedQpError::NonFinite { arg, index } => QpError::NonFinite { arg, index, value: f64::NAN },
        _ => QpError::BadSetting { field: "embedded_qp: the QP exceeds its fixed capacity" },
    }
}
