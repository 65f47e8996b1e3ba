//! A campaign run's outcome: whether it stood the person up, and when it did not, how it ended.

use crate::closed_loop::Run;
use crate::metrics::{Summary, FINAL_COM_HEIGHT_FRACTION};

/// A run fell when its CoM went below this share of the motion's final (standing) CoM height:
/// below the seat of the lowest chair, so not a person still seated.
pub const FELL_COM_SHARE: f64 = 0.6;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// The success rule holds.
    Success,
    /// It stood up (the final CoM at the success rule's height), the rule failed.
    Stood,
    /// Neither stood nor fell: the controller held its torques where it was (a lasting fault
    /// or a stage that never ended). The controller has no safe abort yet: these are the runs
    /// a safe abort is to end seated or standing on purpose.
    Halted,
    /// It fell: the CoM below [`FELL_COM_SHARE`] of standing, a foot's force pulling the ground
    /// (a real foot lifts: the ideal plant's bilateral feet pull instead) or lifting off
    /// (rapier), or the plant's dynamics diverged.
    Fell,
    /// The run could not be set up or judged.
    Error,
}

impl Outcome {
    /// Every outcome, in report order.
    pub const ALL: [Outcome; 5] = [Outcome::Success, Outcome::Stood, Outcome::Halted, Outcome::Fell, Outcome::Error];

    /// Its name in the table and the report.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Stood => "stood",
            Outcome::Halted => "halted",
            Outcome::Fell => "fell",
            Outcome::Error => "error",
        }
    }

    /// The outcome named `name`.
    pub fn from_name(name: &str) -> Option<Outcome> {
        Outcome::ALL.into_iter().find(|o| o.name() == name)
    }

    /// The outcome of `run`, judged in `summary`.
    pub fn of(run: &Run, summary: &Summary) -> Outcome {
        let standing = summary.nominal_final_com_height_m;
        let lowest = run.samples.iter().map(|s| s.com[2]).fold(f64::INFINITY, f64::min);
        let lifted = summary.violations.foot_lift_off
            || summary.slip.as_ref().is_some_and(|s| s.foot_lift_offs.iter().any(|&n| n > 0));
        if run.stopped.is_some() || lowest.is_nan() || lowest < FELL_COM_SHARE * standing || lifted {
            Outcome::Fell
        } else if summary.success {
            Outcome::Success
        } else if summary.final_com_height_m >= FINAL_COM_HEIGHT_FRACTION * standing {
            Outcome::Stood
        } else {
            Outcome::Halted
        }
    }
}
