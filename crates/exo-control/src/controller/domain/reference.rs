//! What a domain controller regulates its outputs to: SU's Bezier with the knots' feedforward
//! (Section VI-A), or SP's set point with the knee integral (Section VI-B). Every place where
//! SU and SP differ in what the outputs are, what they should be and what the cost tracks is a
//! method here.

use alloc::vec::Vec;

use exo_dynamics::{Data, Model};

use super::super::elimination::{NU, NV};
use super::super::error::ControlError;
use super::settings::SpSettings;
use crate::bezier::{BezierOutputs, Reanchor};
use crate::outputs::{DesiredOutputs, OutputSet, OutputTerms, MAX_OUTPUTS};
use crate::plan::PlanKnot;

/// The set-point output the SP integral acts on: the mean knee (eq. 35's third).
pub(super) const SP_INTEGRAL_OUTPUT: usize = 2;

/// One feedforward knot: t, u*, zeta* (torso axes).
#[derive(Debug, Clone, Copy)]
pub(super) struct Feedforward {
    t: f64,
    u: [f64; NU],
    zeta: [f64; 3],
}

/// What the outputs are regulated to.
// NOTE: H0 and the Bezier's fixed-capacity storage make the SU variant larger than SP's (2 kB);
// not worth a box of its own (a stage is one allocation already).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub(super) enum Reference {
    /// SU: the outputs (the motion's virtual constraints, or a literature set) against the
    /// Bezier, with the knots' feedforward.
    Bezier { outputs: OutputSet, bezier: BezierOutputs, feedforward: Vec<Feedforward>, reversed: Option<Reversal> },
    /// SP: the set-point outputs held at `target`.
    SetPoint(SetPoint),
}

/// The clock of a Bezier run backwards (the safe abort's return to the seat): the feedforward
/// of the motion's time tau = `tau0` - `rate` (t - `t0`), so that each posture of the way back
/// gets the knots' torques and user force of the same posture on the way up.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reversal {
    t0: f64,
    tau0: f64,
    rate: f64,
}

/// SP's set point, its knee integral and the joint bounds it keeps.
#[derive(Debug, Clone)]
pub(super) struct SetPoint {
    target: [f64; MAX_OUTPUTS],
    sp: SpSettings,
    integral: f64,
    t_prev: Option<f64>,
    q_lo: [f64; NU],
    q_hi: [f64; NU],
}

/// SP's bounds on the joints at t + dt: the look-ahead dt and the model's limits.
pub(super) struct JointBounds<'a> {
    pub dt: f64,
    pub lower: &'a [f64; NU],
    pub upper: &'a [f64; NU],
}

impl Reference {
    /// SU on `outputs` against `bezier`, the feedforward from `knots`.
    pub fn bezier(outputs: OutputSet, bezier: BezierOutputs, knots: &[PlanKnot]) -> Self {
        let feedforward = knots.iter().map(|k| Feedforward { t: k.t, u: k.u, zeta: k.zeta_torso }).collect();
        Reference::Bezier { outputs, bezier, feedforward, reversed: None }
    }

    /// SP holding eq. 35's outputs at their values in `target_q` (18) on `model`, the joints in
    /// the model's limits (`data`: a workspace of `model`).
    pub fn set_point(model: &Model, data: &mut Data, target_q: &[f64], sp: &SpSettings) -> Result<Self, ControlError> {
        OutputSet::SetPoint.check_model(model)?;
        let mut terms = OutputTerms::new();
        OutputSet::SetPoint.evaluate(model, data, target_q, &[0.0; NV], &mut terms)?;
        let mut target = [0.0; MAX_OUTPUTS];
        target.copy_from_slice(terms.h());
        let (mut q_lo, mut q_hi) = ([0.0; NU], [0.0; NU]);
        for j in 0..NU {
            let l = model.limits(6 + j).ok_or(ControlError::ModelDof { got: model.nv() })?;
            if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
                return Err(ControlError::BadSetting { field: "model joint limits" });
            }
            (q_lo[j], q_hi[j]) = (l.lower, l.upper);
        }
        Ok(Reference::SetPoint(SetPoint { target, sp: *sp, integral: 0.0, t_prev: None, q_lo, q_hi }))
    }

    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        match self {
            Reference::Bezier { outputs, .. } => outputs.ny(),
            Reference::SetPoint(_) => MAX_OUTPUTS,
        }
    }

    /// The outputs at (q, qdot) into `terms` (`data`: the workspace of `model`) and what they
    /// should be at `t` into `desired`.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &mut self,
        model: &Model,
        data: &mut Data,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        terms: &mut OutputTerms,
        desired: &mut DesiredOutputs,
    ) -> Result<(), ControlError> {
        match self {
            Reference::Bezier { outputs, bezier, .. } => {
                outputs.evaluate(model, data, q, qdot, terms)?;
                bezier.evaluate(t, desired)?;
            }
            Reference::SetPoint(sp) => {
                OutputSet::SetPoint.evaluate(model, data, q, qdot, terms)?;
                desired.set_constant(&sp.target)?;
            }
        }
        Ok(())
    }

    /// SP: moves the knee integral on by the error `y` (ny) at `t` when `advance` (a tick, not
    /// the set-up; anti-windup clamp) and returns Ki times it, to take off the output
    /// acceleration of [`SP_INTEGRAL_OUTPUT`]; `None` for SU.
    pub fn knee_integral(&mut self, y: &[f64], t: f64, advance: bool) -> Option<f64> {
        let Reference::SetPoint(sp) = self else { return None };
        let y = y.get(SP_INTEGRAL_OUTPUT).copied().unwrap_or(0.0);
        if advance {
            if let Some(tp) = sp.t_prev {
                let dt = (t - tp).clamp(0.0, 0.01);
                sp.integral = (sp.integral + y * dt).clamp(-sp.sp.integral_max, sp.sp.integral_max);
            }
            sp.t_prev = Some(t);
        }
        Some(sp.sp.ki_knee * sp.integral)
    }

    /// SP's joint bounds; `None` for SU.
    pub fn joint_bounds(&self) -> Option<JointBounds<'_>> {
        match self {
            Reference::SetPoint(sp) => Some(JointBounds { dt: sp.sp.joint_bound_dt, lower: &sp.q_lo, upper: &sp.q_hi }),
            Reference::Bezier { .. } => None,
        }
    }

    /// u*(t), zeta*(t): linear between the knots, held outside them; zeros for SP.
    pub fn feedforward(&self, t: f64) -> ([f64; NU], [f64; 3]) {
        let Reference::Bezier { feedforward: ff, reversed, .. } = self else {
            return ([0.0; NU], [0.0; 3]);
        };
        let t = reversed.map_or(t, |r| r.tau0 - r.rate * (t - r.t0));
        let i = ff.partition_point(|k| k.t <= t);
        let (k0, k1) = match (i.checked_sub(1).and_then(|j| ff.get(j)), ff.get(i)) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, a),
            (None, Some(b)) => (b, b),
            (None, None) => return ([0.0; NU], [0.0; 3]),
        };
        let span = k1.t - k0.t;
        let s = if span > 0.0 { ((t - k0.t) / span).clamp(0.0, 1.0) } else { 0.0 };
        let mut u = [0.0; NU];
        let mut zeta = [0.0; 3];
        for (i, v) in u.iter_mut().enumerate() {
            *v = k0.u[i] + s * (k1.u[i] - k0.u[i]);
        }
        for (i, v) in zeta.iter_mut().enumerate() {
            *v = k0.zeta[i] + s * (k1.zeta[i] - k0.zeta[i]);
        }
        (u, zeta)
    }

    /// SU: re-anchors the Bezier at `t0` on the state (q, qdot) (Appendix D; `terms` is scratch
    /// for the outputs there, `data` the workspace of `model`); SP: clears the integral.
    #[allow(clippy::too_many_arguments)]
    pub fn start(
        &mut self,
        model: &Model,
        data: &mut Data,
        t0: f64,
        q: &[f64],
        qdot: &[f64],
        mode: Reanchor,
        terms: &mut OutputTerms,
    ) -> Result<(), ControlError> {
        match self {
            Reference::Bezier { outputs, bezier, .. } => {
                outputs.evaluate(model, data, q, qdot, terms)?;
                bezier.reanchor_to(t0, terms, mode)?;
            }
            Reference::SetPoint(sp) => {
                sp.integral = 0.0;
                sp.t_prev = None;
            }
        }
        Ok(())
    }

    /// SU: turns the Bezier back at `t0` to its start (the safe abort's return to the seat,
    /// [`BezierOutputs::reverse_to_start`] from the phase reached, at least `min_duration` s)
    /// and re-anchors it there on (q, qdot) as [`Reference::start`] does; the feedforward runs
    /// back with it ([`Reversal`]). Returns when the way back ends, s. SP: an error.
    #[allow(clippy::too_many_arguments)]
    pub fn reverse(
        &mut self,
        model: &Model,
        data: &mut Data,
        t0: f64,
        q: &[f64],
        qdot: &[f64],
        mode: Reanchor,
        min_duration: f64,
        terms: &mut OutputTerms,
    ) -> Result<f64, ControlError> {
        let Reference::Bezier { outputs, bezier, reversed, .. } = self else {
            return Err(ControlError::BadSetting { field: "reverse: the SP stage has no curve" });
        };
        outputs.evaluate(model, data, q, qdot, terms)?;
        let s = bezier.phase(t0).clamp(0.0, 1.0);
        // The nominal time at the phase reached: the motion's own start, not the re-anchored one.
        let (nominal_start, duration) = (bezier.nominal_t_start(), bezier.duration());
        let back = bezier.reverse_to_start(s, min_duration)?;
        bezier.reanchor_to(t0, terms, mode)?;
        *reversed = Some(Reversal { t0, tau0: nominal_start + s * duration, rate: s * duration / back });
        Ok(t0 + back)
    }

    /// Takes over `other`'s re-anchored Bezier (the same SU domain under another polygon);
    /// false when the two are not Beziers of the same shape.
    pub fn continue_from(&mut self, other: &Reference) -> bool {
        match (self, other) {
            (Reference::Bezier { bezier, .. }, Reference::Bezier { bezier: theirs, .. })
                if bezier.ny() == theirs.ny() && bezier.degree() == theirs.degree() =>
            {
                bezier.clone_from(theirs);
                true
            }
            _ => false,
        }
    }

    /// The phase t_bez at `t` (eq. 45); `None` for SP.
    pub fn phase(&self, t: f64) -> Option<f64> {
        match self {
            Reference::Bezier { bezier, .. } => Some(bezier.phase(t)),
            Reference::SetPoint(_) => None,
        }
    }

    /// SP's set point (eq. 35's six values in the target posture); `None` for SU.
    pub fn set_point_target(&self) -> Option<&[f64; MAX_OUTPUTS]> {
        match self {
            Reference::SetPoint(sp) => Some(&sp.target),
            Reference::Bezier { .. } => None,
        }
    }
}
