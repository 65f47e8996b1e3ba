//! [`ExoCommand`]: what one tick commands, as C lays it out, from the controller's
//! [`Command`]; the stage, fallback, QP status and abort codes it carries.

use exo_control::controller::{AbortMode, AbortReason, Command, Fallback, Phase};
use exo_control::qp::QpStatus;

use crate::frame::EXO_NU;
use crate::status::ExoStatus;

/// Most virtual-constraint outputs of a stage (`y`, `ydot`).
pub const EXO_MAX_OUTPUTS: usize = 6;
const _: () = assert!(EXO_MAX_OUTPUTS == exo_control::outputs::MAX_OUTPUTS);
/// Contact wrench entries: right foot (6), left foot (6), chair (3).
pub const EXO_NC_MAX: usize = 15;
const _: () = assert!(EXO_NC_MAX == exo_control::controller::NC_MAX);

/// The stage of the sit-to-stand (`exo_command.phase`).
pub type ExoPhase = u32;
/// Sitting: on the feet and the chair.
pub const EXO_PHASE_SITTING: ExoPhase = 0;
/// Stand 1: off the chair, the ZMP still allowed in the feet-and-chair polygon.
pub const EXO_PHASE_STAND1: ExoPhase = 1;
/// Stand 2: on the feet, the ZMP in the feet polygon.
pub const EXO_PHASE_STAND2: ExoPhase = 2;
/// Stopping: holding the final standing set point.
pub const EXO_PHASE_STOPPING: ExoPhase = 3;

/// Which line of defence produced the torques (`exo_command.fallback`).
pub type ExoFallback = u32;
/// The tick's QP was solved.
pub const EXO_FALLBACK_NONE: ExoFallback = 0;
/// Re-solved with the last output as the cost's reference.
pub const EXO_FALLBACK_LAST_OUTPUT: ExoFallback = 1;
/// Solved with the equality rows as a weighted cost.
pub const EXO_FALLBACK_SOFT_EQUALITY: ExoFallback = 2;
/// No QP solved: the last torques, clamped to the torque bounds (the safe command).
pub const EXO_FALLBACK_HOLD: ExoFallback = 3;

/// Why the controller aborted (`exo_command.abort_reason`; exo-control's `controller::abort`).
pub type ExoAbortReason = u32;
/// It has not aborted.
pub const EXO_ABORT_NONE: ExoAbortReason = 0;
/// The QP fell back for the stated number of ticks.
pub const EXO_ABORT_QP_FALLBACK: ExoAbortReason = 1;
/// The chair was still loaded the stated margin past the sitting curve's end.
pub const EXO_ABORT_LIFT_OFF_LATE: ExoAbortReason = 2;
/// The expected user force ran far above the plan for the stated number of ticks.
pub const EXO_ABORT_USER_FORCE: ExoAbortReason = 3;
/// `exo_step` failed for the stated number of ticks.
pub const EXO_ABORT_SENSOR_FAULT: ExoAbortReason = 4;

/// What the abort does (`exo_command.abort_mode`).
pub type ExoAbortMode = u32;
/// It has not aborted.
pub const EXO_ABORT_MODE_NONE: ExoAbortMode = 0;
/// Before lift-off: back to the seat along the reversed sitting curve, then resting there.
pub const EXO_ABORT_MODE_SEATED: ExoAbortMode = 1;
/// After lift-off: holding the final standing set point.
pub const EXO_ABORT_MODE_STANDING: ExoAbortMode = 2;
/// After lift-off, the standing set point out of reach: the standing curve reversed to the
/// lift-off pose, then the sitting curve reversed onto the seat.
pub const EXO_ABORT_MODE_DESCENT: ExoAbortMode = 3;

/// How the tick's last QP solve ended (`exo_command.qp_status`).
pub type ExoQpStatus = u32;
/// No solve ran.
pub const EXO_QP_UNSOLVED: ExoQpStatus = 0;
/// Solved to full accuracy.
pub const EXO_QP_SOLVED: ExoQpStatus = 1;
/// Solved to reduced accuracy.
pub const EXO_QP_ALMOST_SOLVED: ExoQpStatus = 2;
/// Infeasible (or unbounded), to full or reduced accuracy.
pub const EXO_QP_INFEASIBLE: ExoQpStatus = 3;
/// Out of iterations or time.
pub const EXO_QP_MAX_ITERATIONS: ExoQpStatus = 4;
/// A numerical failure or no progress.
pub const EXO_QP_NUMERICAL_ERROR: ExoQpStatus = 5;

/// What one tick commands. SI units; vectors in the orders stated per field.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExoCommand {
    /// The tick's time, s (`exo_step`'s `t`).
    pub t: f64,
    /// Joint torques, N m, in the joint order of `exo_raw_frame.joints`: always finite and
    /// within the controller's torque bounds (Table 8), whatever the status. Apply these.
    pub u: [f64; EXO_NU],
    /// The user force the QP solved for, N, torso axes (x forward, y left, z up).
    pub zeta: [f64; 3],
    /// The user force the motion plans at this tick, N, torso axes (zero while stopping).
    pub zeta_plan: [f64; 3],
    /// t_bez, the phase of the stage's Bezier curve in [0, 1] (NaN while stopping).
    pub t_bez: f64,
    /// The stage's tracking errors y of its virtual constraints (`ny` of them, zero-padded).
    pub y: [f64; EXO_MAX_OUTPUTS],
    /// Their rates (`ny` of them, zero-padded).
    pub ydot: [f64; EXO_MAX_OUTPUTS],
    /// The contact wrenches of the solution, world axes: right foot (force x, y, z, moment x,
    /// y, z; N, N m), left foot (the same), chair (force x, y, z); zero where a contact is not
    /// in the stage.
    pub gamma: [f64; EXO_NC_MAX],
    /// The ZMP of the solution, world x, y, m (NaN before the first solve).
    pub zmp: [f64; 2],
    /// The chair's vertical force the sitting guard used, N (the seat sensor, or the estimate
    /// from the feet).
    pub chair_force_n: f64,
    /// The stage (`EXO_PHASE_*`).
    pub phase: ExoPhase,
    /// The motion domain tracked (0-based; the number of domains while stopping).
    pub domain: u32,
    /// How the QP ended (`EXO_QP_*`).
    pub qp_status: ExoQpStatus,
    /// QP iterations this tick.
    pub iterations: u32,
    /// Which line of defence produced `u` (`EXO_FALLBACK_*`).
    pub fallback: ExoFallback,
    /// Number of outputs in `y`, `ydot`.
    pub ny: u32,
    /// The fault of this tick: `EXO_OK` if none, else the code `exo_step` returned (a fault
    /// the controller worked around while returning `EXO_OK`, such as a dead foot sensor while
    /// sitting, shows here only).
    pub fault: ExoStatus,
    /// Why the controller aborted (`EXO_ABORT_*`; `EXO_ABORT_NONE` until it does, then for the
    /// rest of the run: it never resumes standing).
    pub abort_reason: ExoAbortReason,
    /// What the abort does (`EXO_ABORT_MODE_*`).
    pub abort_mode: ExoAbortMode,
}

impl ExoCommand {
    /// The C command of `c`, `fault` its fault's code (`EXO_OK` if none).
    pub fn new(c: &Command, fault: ExoStatus) -> ExoCommand {
        let count = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        ExoCommand {
            t: c.t,
            u: c.u,
            zeta: c.zeta,
            zeta_plan: c.zeta_plan,
            t_bez: c.t_bez,
            y: c.y,
            ydot: c.ydot,
            gamma: c.gamma,
            zmp: c.zmp,
            chair_force_n: c.chair_force_n,
            phase: phase(c.phase),
            domain: count(c.domain),
            qp_status: qp_status(c.status),
            iterations: c.iterations,
            fallback: fallback(c.fallback),
            ny: count(c.ny),
            fault,
            abort_reason: c.abort.map_or(EXO_ABORT_NONE, |a| abort_reason(a.reason)),
            abort_mode: c.abort.map_or(EXO_ABORT_MODE_NONE, |a| abort_mode(a.mode)),
        }
    }
}

fn phase(p: Phase) -> ExoPhase {
    match p {
        Phase::Sitting => EXO_PHASE_SITTING,
        Phase::Stand1 => EXO_PHASE_STAND1,
        Phase::Stand2 => EXO_PHASE_STAND2,
        Phase::Stopping => EXO_PHASE_STOPPING,
    }
}

fn fallback(f: Fallback) -> ExoFallback {
    match f {
        Fallback::None => EXO_FALLBACK_NONE,
        Fallback::LastOutput => EXO_FALLBACK_LAST_OUTPUT,
        Fallback::SoftEquality => EXO_FALLBACK_SOFT_EQUALITY,
        Fallback::Hold => EXO_FALLBACK_HOLD,
    }
}

fn abort_reason(r: AbortReason) -> ExoAbortReason {
    match r {
        AbortReason::QpFallback => EXO_ABORT_QP_FALLBACK,
        AbortReason::LiftOffLate => EXO_ABORT_LIFT_OFF_LATE,
        AbortReason::UserForce => EXO_ABORT_USER_FORCE,
        AbortReason::SensorFault => EXO_ABORT_SENSOR_FAULT,
    }
}

fn abort_mode(m: AbortMode) -> ExoAbortMode {
    match m {
        AbortMode::Seated => EXO_ABORT_MODE_SEATED,
        AbortMode::Standing => EXO_ABORT_MODE_STANDING,
        AbortMode::Descent => EXO_ABORT_MODE_DESCENT,
    }
}

fn qp_status(s: QpStatus) -> ExoQpStatus {
    match s {
        QpStatus::Unsolved => EXO_QP_UNSOLVED,
        QpStatus::Solved => EXO_QP_SOLVED,
        QpStatus::AlmostSolved => EXO_QP_ALMOST_SOLVED,
        s if s.is_infeasible() => EXO_QP_INFEASIBLE,
        QpStatus::MaxIterations | QpStatus::MaxTime => EXO_QP_MAX_ITERATIONS,
        _ => EXO_QP_NUMERICAL_ERROR,
    }
}
