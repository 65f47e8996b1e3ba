//! [`Solvers`]: a stage's two QPs (the law's over the reduced variables, the soft-equality
//! fallback's) on their backend. Clarabel keeps one solver a QP, built for its pattern. The
//! embedded solver is one fixed-capacity storage (32 kB) retargeted between the two QPs when
//! the tick needs the other one (the fallback's ticks, and the tick after), each QP's warm start
//! kept across, and between the stages of a motion at their switch: a QP solved in it starts
//! from the state a solver of its own would have had.

use super::super::error::ControlError;
use super::settings::DomainSettings;
use super::workspace::Workspace;
use super::DomainStage;
use crate::qp::{QpBackend, QpError, QpPattern, QpSettings, QpSolver, WarmStart};

/// Which QP the shared embedded solver holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Role {
    Law,
    Soft,
}

/// A stage's QP solvers (module docs).
// NOTE: the size difference is Clarabel's solver, inline in `QpSolver` (std builds only).
#[allow(clippy::large_enum_variant)]
pub(super) enum Solvers {
    /// One solver a QP: the law's (`None` with [`DomainSettings::soft_outputs`]), the soft one.
    Own { qp: Option<QpSolver>, soft: QpSolver },
    /// One embedded solver holding the QP `role`, with the warm start of the law's QP and the
    /// soft one's (of the QP not held: `warm[role]` is stale).
    Shared { qp: QpSolver, role: Role, warm: [WarmStart; 2] },
}

impl Solvers {
    /// The solvers of `stage` on `settings.backend`, set up on its values in `ws` (which holds
    /// its reduced pattern).
    pub fn new(stage: &DomainStage, ws: &Workspace, settings: &DomainSettings) -> Result<Solvers, ControlError> {
        let asm = &stage.asm;
        let soft = || -> Result<QpSolver, QpError> {
            // The soft-equality QP is always equilibrated: its cost weighs the equality rows 1e4
            // against the torques, a spread Clarabel's scaling has to even out (off the nominal
            // path).
            let soft_settings = QpSettings { equilibrate: true, ..settings.qp };
            QpSolver::new(settings.backend, &asm.soft_pattern(), &asm.soft_data(ws), &soft_settings)
        };
        let law = || QpSolver::new(settings.backend, &ws.pattern, &asm.reduced_data(ws), &settings.qp);
        if settings.backend != QpBackend::Embedded {
            let qp = if stage.soft_outputs { None } else { Some(law()?) };
            return Ok(Solvers::Own { qp, soft: soft()? });
        }
        let (qp, role) = if stage.soft_outputs { (soft()?, Role::Soft) } else { (law()?, Role::Law) };
        let mut solvers = Solvers::Shared { qp, role, warm: [WarmStart::default(); 2] };
        solvers.reserve(stage, ws);
        Ok(solvers)
    }

    /// Makes room for retargeting the shared solver to `stage`'s QPs (allocates: for the
    /// set-up; `ws` holds the stage's reduced pattern).
    pub fn reserve(&mut self, stage: &DomainStage, ws: &Workspace) {
        if let Solvers::Shared { qp, .. } = self {
            qp.reserve(&ws.pattern);
            qp.reserve(&stage.asm.soft_pattern());
        }
    }

    /// The shared solver retargeted to `stage`'s first QP (the law's, or the soft one with soft
    /// outputs), no warm start: the solvers of a stage that starts. `pattern` holds the
    /// stage's reduced pattern. Allocation-free.
    pub fn start(&mut self, stage: &DomainStage, pattern: &mut QpPattern) -> Result<(), ControlError> {
        if let Solvers::Shared { qp, role, warm } = self {
            *warm = [WarmStart::default(); 2];
            *role = if stage.soft_outputs { Role::Soft } else { Role::Law };
            retarget(qp, *role, stage, pattern)?;
        }
        Ok(())
    }

    /// The law's QP solver (`None` with soft outputs), retargeted to it if need be (`pattern`
    /// holds the stage's reduced pattern). Allocation-free.
    pub fn law(&mut self, stage: &DomainStage, pattern: &mut QpPattern) -> Result<Option<&mut QpSolver>, ControlError> {
        if stage.soft_outputs {
            return Ok(None);
        }
        match self {
            Solvers::Own { qp, .. } => Ok(qp.as_mut()),
            Solvers::Shared { qp, role, warm } => {
                hold(qp, role, warm, Role::Law, stage, pattern)?;
                Ok(Some(qp))
            }
        }
    }

    /// The soft-equality QP's solver, retargeted to it if need be (`pattern` holds the stage's
    /// reduced pattern, and does again after). Allocation-free.
    pub fn soft(&mut self, stage: &DomainStage, pattern: &mut QpPattern) -> Result<&mut QpSolver, ControlError> {
        match self {
            Solvers::Own { soft, .. } => Ok(soft),
            Solvers::Shared { qp, role, warm } => {
                hold(qp, role, warm, Role::Soft, stage, pattern)?;
                Ok(qp)
            }
        }
    }
}

/// Makes the shared solver `qp` hold the QP `want`, keeping the warm start of the one it held.
fn hold(
    qp: &mut QpSolver,
    role: &mut Role,
    warm: &mut [WarmStart; 2],
    want: Role,
    stage: &DomainStage,
    pattern: &mut QpPattern,
) -> Result<(), ControlError> {
    if *role == want {
        return Ok(());
    }
    warm[*role as usize] = qp.warm_start();
    retarget(qp, want, stage, pattern)?;
    *role = want;
    qp.set_warm_start(&warm[want as usize]);
    Ok(())
}

/// Retargets `qp` to `stage`'s QP `role` (the soft one's pattern written into `pattern` for it,
/// then the reduced one back).
fn retarget(qp: &mut QpSolver, role: Role, stage: &DomainStage, pattern: &mut QpPattern) -> Result<(), ControlError> {
    match role {
        Role::Law => qp.retarget(pattern)?,
        Role::Soft => {
            stage.asm.fill_soft_pattern(pattern);
            let done = qp.retarget(pattern);
            stage.asm.reduction.fill_pattern(pattern);
            done?;
        }
    }
    Ok(())
}
