//! The safe abort (issue 20) in the closed loop on the ideal plant: a lasting sensor fault
//! before lift-off returns the user to the seat (`aborted_seated`), one in stand 2 holds the
//! standing set point (`aborted_standing`), one in stand 1 descends (straight back down near
//! the seat, through the lift-off pose higher up) and the plant touches down on the seat again
//! (`aborted_seated`); the run goes on until the abort's path has ended; a
//! nominal run never aborts and is the same with the triggers off, bit for bit. exo-control's
//! tests/abort.rs forces each trigger on the controller alone.

use std::path::PathBuf;

use exo_control::controller::{AbortMode, AbortReason, Phase};
use exo_sim::closed_loop::{simulate, Run, RunSettings};
use exo_sim::metrics::{summarize, Summary};
use exo_sim::plants::ContactSet;
use exo_sim::scenario::faults::Faults;
use exo_sim::scenario::{MotionChoice, Scenario, SETTLE_S};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run_with(scenario: &Scenario, settings: &RunSettings) -> (Run, Summary) {
    let run = simulate(&root(), scenario, settings, &mut |_| {}).expect("run");
    let model_file = root().join(&run.motion.meta.urdf.file);
    let model = exo_dynamics::Model::from_urdf_file(model_file, exo_dynamics::urdf::Base::Floating).expect("model");
    let summary = summarize(&run, &root(), &model).expect("summary");
    (run, summary)
}

/// The nominal chair-to-stand with the right foot's sensors dropping out (NaN) at `at` for
/// `for_s`, over `duration` (default: the motion's and the settling).
fn dropout(at: f64, for_s: f64, duration: Option<f64>) -> (Run, Summary) {
    let foot = Faults::parse_foot(&format!("right:dropout@{at}+{for_s}")).expect("fault");
    let faults = Faults { foot: Some(foot), ..Faults::default() };
    let scenario = Scenario { faults, duration, ..Scenario::default() };
    run_with(&scenario, &RunSettings::default())
}

#[test]
fn a_lasting_fault_before_lift_off_returns_the_user_to_the_seat() {
    let (run, s) = dropout(0.5, 0.2, None);
    let a = run.samples.iter().find_map(|x| x.abort).expect("aborted");
    assert_eq!((a.reason, a.mode), (AbortReason::SensorFault, AbortMode::Seated), "{a:?}");
    // 50 refused ticks, 0.500 s to 0.549 s, begun on the next one.
    assert!((a.t - 0.55).abs() < 1e-9, "{a:?}");
    assert_eq!(s.outcome, "aborted_seated", "{:?}", s.failures);
    assert!(run.lift_off.is_none(), "it never left the chair");
    let first = run.samples.first().expect("samples").com;
    let last = run.samples.last().expect("samples").com;
    assert!((last[2] - first[2]).abs() < 0.02, "seated again: CoM z {:.3} from {:.3}", last[2], first[2]);
    assert!(!s.success && s.failures.iter().any(|f| f.starts_with("aborted at")), "{:?}", s.failures);
}

#[test]
fn a_lasting_fault_in_stand_2_holds_the_standing_set_point() {
    let (run, s) = dropout(3.0, 0.3, None);
    let a = run.samples.iter().find_map(|x| x.abort).expect("aborted");
    assert_eq!((a.reason, a.mode), (AbortReason::SensorFault, AbortMode::Standing), "{a:?}");
    assert_eq!(s.outcome, "aborted_standing", "{:?}", s.failures);
    assert!(s.final_com_height_m > 0.95 * s.nominal_final_com_height_m, "{}", s.final_com_height_m);
    assert!(!s.success, "an aborted run is not a success");
}

/// A fault at `at` in stand 1: the descent, the plant touching down on the seat again and the
/// person resting there as seated at the start; the stage the first aborted tick ran.
fn descends_back_onto_the_seat(at: f64) -> Phase {
    let (run, s) = dropout(at, 0.2, None);
    let (k, a) = run.samples.iter().enumerate().find_map(|(k, x)| x.abort.map(|a| (k, a))).expect("aborted");
    assert_eq!((a.reason, a.mode), (AbortReason::SensorFault, AbortMode::Descent), "{a:?}");
    assert!(run.lift_off.is_some_and(|t| t < a.t), "after lift-off: {:?} {a:?}", run.lift_off);
    let last = run.samples.last().expect("samples");
    assert_eq!(last.contacts, ContactSet::Sitting);
    let first = run.samples.first().expect("samples").com;
    assert!((last.com[2] - first[2]).abs() < 0.02, "seated again: CoM z {:.3} from {:.3}", last.com[2], first[2]);
    assert_eq!(s.outcome, "aborted_seated", "{:?}", s.failures);
    run.samples[k].phase
}

#[test]
fn a_lasting_fault_in_stand_1_near_the_seat_sits_straight_back_down() {
    // Aborted at 1.85 s, the sitting point 1.7 cm above the seat: the sitting stage at once.
    assert_eq!(descends_back_onto_the_seat(1.8), Phase::Sitting);
}

#[test]
fn a_lasting_fault_in_stand_1_higher_up_runs_the_way_up_back_first() {
    // Aborted at 2.35 s, the sitting point 12 cm above the seat: stand 1's curve back first.
    assert_eq!(descends_back_onto_the_seat(2.3), Phase::Stand1);
}

#[test]
fn an_abort_late_in_the_run_extends_it_until_its_path_has_ended() {
    // A 2 s run, a fault at 1.2 s (sitting): the return to the seat takes 1.5 s from 1.25 s;
    // the run covers it and its settling.
    let (run, s) = dropout(1.2, 0.1, Some(2.0));
    let a = run.samples.iter().find_map(|x| x.abort).expect("aborted");
    assert_eq!(a.mode, AbortMode::Seated);
    let end = run.samples.last().expect("samples").t;
    assert!(a.path_end + SETTLE_S > 2.0, "{a:?}");
    assert!((end - (a.path_end + SETTLE_S)).abs() < 2e-3, "ended at {end}, {a:?}");
    assert_eq!(s.outcome, "aborted_seated", "{:?}", s.failures);
}

#[test]
fn nominal_runs_never_abort_and_the_triggers_change_nothing() {
    for motion in [MotionChoice::ChairToStand, MotionChoice::ChairToCrouchToStand] {
        let scenario = Scenario { motion, ..Scenario::default() };
        let (on, s) = run_with(&scenario, &RunSettings::default());
        let mut off_settings = RunSettings::default();
        off_settings.controller.abort.enabled = false;
        let (off, _) = run_with(&scenario, &off_settings);
        assert_eq!(s.outcome, "success", "{}: {:?}", motion.name(), s.failures);
        assert!(on.samples.iter().all(|x| x.abort.is_none()), "{}", motion.name());
        // Debug text: NaN fields (t_bez while stopping) compare equal, every number to the bit.
        assert_eq!(format!("{:?}", on.samples), format!("{:?}", off.samples), "{}: bit for bit", motion.name());
    }
}
