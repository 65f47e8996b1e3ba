//! The controller's QP behind one interface, on either backend ([`QpBackend`]): Clarabel
//! (`Qp`, the reference; std builds only) or the embedded dense solver ([`crate::embedded_qp`],
//! what firmware runs, and the only backend without std). Both take the same [`QpPattern`] and [`QpData`]; the embedded one gets the values
//! scattered into its dense storage (P's upper triangle, A row-major), zeros off the pattern.

use alloc::boxed::Box;
use alloc::vec::Vec;

#[cfg(feature = "std")]
use super::clarabel::Qp;
use super::data::{QpData, QpSolution};
use super::error::QpError;
use super::pattern::QpPattern;
use super::settings::QpSettings;
use super::status::QpStatus;
use crate::embedded_qp::{EmbeddedQp, EmbeddedQpData, EmbeddedQpError, EmbeddedSettings, MAX_ACTIVE, MAX_VARS};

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

// NOTE: the size difference is Clarabel's solver, inline (std builds only); the embedded
// solver's storage is boxed in `Dense`.
#[allow(clippy::large_enum_variant)]
enum Inner {
    #[cfg(feature = "std")]
    Clarabel(Qp),
    Embedded(Dense),
}

/// The rows a solve of the embedded solver starts from ([`QpSolver::warm_start`]).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WarmStart {
    rows: [usize; MAX_ACTIVE],
    n: usize,
}

/// The embedded solver with the pattern's scatter into its dense storage: P's upper triangle
/// here, A's rows straight into the solver's own (one dense copy of the rows).
struct Dense {
    /// Boxed: the solver's fixed-capacity storage is 32 kB.
    qp: Box<EmbeddedQp>,
    /// Per value of P, A_eq and A_in (the pattern's order), its index in `p` (P's upper triangle
    /// row by row), A_eq and A_in (row-major).
    at_p: Vec<u16>,
    at_a_eq: Vec<u16>,
    at_a_in: Vec<u16>,
    p: Vec<f64>,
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
                let qp = EmbeddedQp::new_boxed(n, m_eq, m_in, &EmbeddedSettings::default()).map_err(embedded_err)?;
                let mut d = Dense {
                    qp,
                    at_p: Vec::new(),
                    at_a_eq: Vec::new(),
                    at_a_in: Vec::new(),
                    p: Vec::new(),
                    singular: false,
                };
                d.reserve(pattern);
                d.scatter_of(pattern);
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

    /// Makes room for a later [`QpSolver::retarget`] to `pattern` (allocates: for the set-up).
    /// Only the embedded backend retargets; Clarabel keeps one solver a pattern.
    pub(crate) fn reserve(&mut self, pattern: &QpPattern) {
        match &mut self.inner {
            #[cfg(feature = "std")]
            Inner::Clarabel(_) => {}
            Inner::Embedded(d) => d.reserve(pattern),
        }
    }

    /// Makes this the solver of a QP of pattern `pattern`, as [`QpSolver::new`] would build it
    /// but without values (the next [`QpSolver::update`] gives them), in the old one's storage.
    /// Embedded backend only, within what [`QpSolver::reserve`] made room for: allocation-free.
    /// On error nothing changes.
    pub(crate) fn retarget(&mut self, pattern: &QpPattern) -> Result<(), QpError> {
        match &mut self.inner {
            #[cfg(feature = "std")]
            Inner::Clarabel(_) => Err(QpError::BadSetting { field: "qp: only the embedded backend retargets" }),
            Inner::Embedded(d) => d.retarget(pattern),
        }
    }

    /// The inequality rows the next solve starts from (embedded backend; empty on Clarabel,
    /// which starts cold).
    pub(crate) fn warm_start(&self) -> WarmStart {
        let mut w = WarmStart::default();
        match &self.inner {
            #[cfg(feature = "std")]
            Inner::Clarabel(_) => {}
            Inner::Embedded(d) => {
                for (slot, &r) in w.rows.iter_mut().zip(d.qp.warm_start()) {
                    *slot = r;
                    w.n += 1;
                }
            }
        }
        w
    }

    /// Sets the rows the next solve starts from, as [`QpSolver::warm_start`] gave them
    /// (embedded backend; nothing on Clarabel).
    pub(crate) fn set_warm_start(&mut self, warm: &WarmStart) {
        match &mut self.inner {
            #[cfg(feature = "std")]
            Inner::Clarabel(_) => {}
            Inner::Embedded(d) => d.qp.set_warm_start(warm.rows.get(..warm.n).unwrap_or(&[])),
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
    /// Room for `pattern`'s scatter (allocates: for the set-up).
    fn reserve(&mut self, pattern: &QpPattern) {
        let n = pattern.n();
        let grow = |v: &mut Vec<u16>, len: usize| v.reserve(len.saturating_sub(v.len()));
        grow(&mut self.at_p, pattern.p.len());
        grow(&mut self.at_a_eq, pattern.a_eq.len());
        grow(&mut self.at_a_in, pattern.a_in.len());
        self.p.reserve((n * (n + 1) / 2).saturating_sub(self.p.len()));
    }

    /// The scatter of `pattern` into zeroed dense storage (allocation-free within the room
    /// [`Dense::reserve`] made). An index past `u16` becomes one past the storage: dropped, as
    /// an entry out of range is.
    fn scatter_of(&mut self, pattern: &QpPattern) {
        let n = pattern.n();
        let at = |k: usize| u16::try_from(k).unwrap_or(u16::MAX);
        self.at_p.clear();
        // P's upper triangle, row by row: entry (r, c), c >= r, at r n - r (r - 1) / 2 + c - r.
        self.at_p.extend(pattern.p.iter().map(|&(r, c)| at(r * n - r * r.saturating_sub(1) / 2 + c - r)));
        // A's positions in the solver's row stride (`EmbeddedQp::update_strided`); a column
        // past n is dropped.
        let at_a = |(r, c): (usize, usize)| if c < n { at(r * MAX_VARS + c) } else { u16::MAX };
        self.at_a_eq.clear();
        self.at_a_eq.extend(pattern.a_eq.iter().map(|&e| at_a(e)));
        self.at_a_in.clear();
        self.at_a_in.extend(pattern.a_in.iter().map(|&e| at_a(e)));
        self.p.clear();
        self.p.resize(n * (n + 1) / 2, 0.0);
    }

    /// [`QpSolver::retarget`] of the embedded backend.
    fn retarget(&mut self, pattern: &QpPattern) -> Result<(), QpError> {
        let (n, m_eq, m_in) = (pattern.n(), pattern.m_eq(), pattern.m_in());
        let room = pattern.p.len() <= self.at_p.capacity()
            && pattern.a_eq.len() <= self.at_a_eq.capacity()
            && pattern.a_in.len() <= self.at_a_in.capacity()
            && n * (n + 1) / 2 <= self.p.capacity();
        if !room {
            return Err(QpError::BadSetting { field: "qp: retarget beyond the reserved pattern" });
        }
        // A was written at the last pattern's positions alone (`update_strided`): those zeroed.
        self.qp.reset_strided(n, m_eq, m_in, &self.at_a_eq, &self.at_a_in).map_err(embedded_err)?;
        self.scatter_of(pattern);
        self.singular = false;
        Ok(())
    }

    /// Scatters `data` into the dense storage and hands it to the solver.
    fn update(&mut self, data: &QpData<'_>) -> Result<(), QpError> {
        let (n, m_eq, m_in) = (self.qp.n(), self.qp.m_eq(), self.qp.m_in());
        let checks = [
            ("p", data.p, self.at_p.len()),
            ("q", data.q, n),
            ("a_eq", data.a_eq, self.at_a_eq.len()),
            ("b_eq", data.b_eq, m_eq),
            ("a_in", data.a_in, self.at_a_in.len()),
            ("b_in", data.b_in, m_in),
        ];
        for (arg, values, expected) in checks {
            if values.len() != expected {
                return Err(QpError::SizeMismatch { arg, expected, got: values.len() });
            }
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(QpError::NonFinite { arg, index, value });
            }
        }
        scatter(&mut self.p, &self.at_p, data.p);
        let dense_p = EmbeddedQpData {
            p: &self.p,
            q: data.q,
            a_eq: data.a_eq,
            b_eq: data.b_eq,
            a_in: data.a_in,
            b_in: data.b_in,
        };
        // A P the factorisation refuses is the solve's failure, not the update's: the
        // controller's fallbacks take it as they take an unsolved QP.
        // Every value was checked finite above (and P's positions off the pattern are zeros).
        match self.qp.update_strided(&dense_p, &self.at_a_eq, &self.at_a_in) {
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

/// Writes `values` at the positions `at` of `dense` (positions out of range are dropped).
fn scatter(dense: &mut [f64], at: &[u16], values: &[f64]) {
    for (&k, &v) in at.iter().zip(values) {
        if let Some(x) = dense.get_mut(usize::from(k)) {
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
