//! How a run ended: whether it stood the person up, and when it did not, whether it failed safe
//! (the controller's abort, `exo_control::controller::abort`) or fell. `exo-sim stand` writes it
//! into `summary.json` and `report.md`; the campaign counts it.

use exo_control::controller::AbortMode;

/// A run fell when its CoM went below this share of the motion's final (standing) CoM height:
/// below the seat of the lowest chair, so not a person still seated.
pub const FELL_COM_SHARE: f64 = 0.6;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// The success rule holds.
    Success,
    /// It stood up, the rule failed; no abort: the controller ended in its stopping stage (SP
    /// at the standing set point) or the final CoM is at the success rule's height (a user
    /// shorter than the motion's stands lower: Table 1's User 1 ends at 0.825 m of 0.890).
    Stood,
    /// The controller aborted and returned the person to the seat: before lift-off, or after it
    /// by a controlled descent.
    AbortedSeated,
    /// The controller aborted after lift-off and held a standing set point (an aborted run is
    /// not a success even when it ends standing).
    AbortedStanding,
    /// It fell: the CoM below [`FELL_COM_SHARE`] of standing, a foot's force pulling the ground
    /// (a real foot lifts: the ideal plant's bilateral feet pull instead) or lifting off
    /// (rapier) while the seat did not carry the person, or the plant's dynamics diverged.
    /// Judged before the abort: an abort that fell is a fall.
    Fell,
    /// Neither stood, aborted nor fell: the run ended before the controller's stopping stage,
    /// the person neither standing nor down, and no abort (the simulated time ran out
    /// mid-motion, or the triggers disabled).
    Unfinished,
    /// The run could not be set up or judged.
    Error,
}

/// What [`Outcome::of`] judges: a run's facts, from its samples and its summary.
#[derive(Debug, Clone, Copy)]
pub struct Ending {
    /// The plant's dynamics failed mid-run (the run stopped early).
    pub diverged: bool,
    /// The lowest CoM height of the run, m (NaN if a sample was not finite).
    pub lowest_com_m: f64,
    /// A foot pulled the ground or lifted off while the seat did not carry the person (a foot
    /// unloading as a descent lands on the seat is no fall).
    pub foot_lifted: bool,
    /// The motion's final CoM height, m.
    pub standing_com_m: f64,
    /// The CoM height at the end, m.
    pub final_com_m: f64,
    /// The share of `standing_com_m` that counts as standing (the success rule's).
    pub standing_share: f64,
    /// The controller ended in its stopping stage.
    pub stopping: bool,
    /// The success rule's verdict.
    pub success: bool,
    /// The controller's abort, if it aborted.
    pub abort: Option<AbortMode>,
}

impl Outcome {
    /// Every outcome, in report order.
    pub const ALL: [Outcome; 7] = [
        Outcome::Success,
        Outcome::Stood,
        Outcome::AbortedSeated,
        Outcome::AbortedStanding,
        Outcome::Fell,
        Outcome::Unfinished,
        Outcome::Error,
    ];

    /// Its name in `summary.json`, the tables and the reports.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Stood => "stood",
            Outcome::AbortedSeated => "aborted_seated",
            Outcome::AbortedStanding => "aborted_standing",
            Outcome::Fell => "fell",
            Outcome::Unfinished => "unfinished",
            Outcome::Error => "error",
        }
    }

    /// The outcome named `name`.
    pub fn from_name(name: &str) -> Option<Outcome> {
        Outcome::ALL.into_iter().find(|o| o.name() == name)
    }

    /// The outcome of a run that ended so.
    pub fn of(e: &Ending) -> Outcome {
        let low = e.lowest_com_m.is_nan() || e.lowest_com_m < FELL_COM_SHARE * e.standing_com_m;
        if e.diverged || low || e.foot_lifted {
            return Outcome::Fell;
        }
        match e.abort {
            Some(AbortMode::Seated | AbortMode::Descent) => Outcome::AbortedSeated,
            Some(AbortMode::Standing) => Outcome::AbortedStanding,
            None if e.success => Outcome::Success,
            None if e.stopping || e.final_com_m >= e.standing_share * e.standing_com_m => Outcome::Stood,
            None => Outcome::Unfinished,
        }
    }
}
