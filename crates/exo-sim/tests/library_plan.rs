//! Runs on the motion library: the plant sits as the scenario says, the controller estimates
//! the chair from its first sensor frame and tracks its user's cells there (blended between
//! grid heights), summary.json records the plan, and a chair the library cannot serve is a
//! typed error, not an extrapolation.

use std::path::{Path, PathBuf};

use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use exo_sim::closed_loop::{simulate, Run, RunSettings};
use exo_sim::error::{PlanError, SimError};
use exo_sim::metrics::{summarize, Summary};
use exo_sim::scenario::{MotionChoice, Scenario, UserChoice};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn stand(scenario: &Scenario) -> Result<(Run, Summary), SimError> {
    let root = root();
    let run = simulate(&root, scenario, &RunSettings::default(), &mut |_| {})?;
    let model = Model::from_urdf_file(root.join(&run.motion.meta.urdf.file), Base::Floating).expect("model");
    let s = summarize(&run, &root, &model).expect("summary");
    Ok((run, s))
}

#[test]
fn between_grid_heights_the_controller_blends_the_neighbours_it_estimates() {
    let scenario = Scenario { chair_height: Some(0.625), ..Scenario::default() };
    let (run, s) = stand(&scenario).expect("run");
    let plan = s.plan.expect("a library plan");
    assert_eq!(plan.controller_user, "nominal");
    // Exact sensors on the plant's own model: the estimate is the chair to round-off.
    assert!(plan.chair_height_estimate_error_m.abs() < 1e-9, "{}", plan.chair_height_estimate_error_m);
    let heights: Vec<f64> = plan.cells.iter().map(|c| c.chair_height_m).collect();
    assert_eq!(heights, [0.60, 0.65]);
    assert!(plan.cells.iter().all(|c| (c.weight - 0.5).abs() < 1e-6), "{:?}", plan.cells);
    assert!(plan.cells[0].file.starts_with("trajectories/library/chair_to_stand/nominal_600mm"));
    assert!((run.motion.meta.chair_height_m - 0.625).abs() < 1e-9);
    // The plant sits as its own user's motion does at the true height (the same cells, the
    // weights to the estimate's round-off).
    for (seat, c) in plan.seat_cells.iter().zip(&plan.cells) {
        assert_eq!((seat.chair_height_m, &seat.file), (c.chair_height_m, &c.file));
        assert!((seat.weight - c.weight).abs() < 1e-9);
    }
    assert!(s.success, "{:?}", s.failures);
}

#[test]
fn the_controller_is_fitted_to_the_plants_user_unless_told_otherwise() {
    let user1 = Scenario { user: UserChoice::Named("user1".into()), ..Scenario::default() };
    let (run, s) = stand(&user1).expect("fitted");
    assert_eq!(s.plan.as_ref().map(|p| p.controller_user.as_str()), Some("user1"));
    assert!(run.motion.meta.urdf.file.ends_with("exo_user1.urdf"));
    // Table 2's mismatch case: the nominal controller reads User 1's kinematics as its own.
    let mismatch = Scenario { controller_user: Some("nominal".into()), ..user1 };
    let (run, s) = stand(&mismatch).expect("mismatch");
    let plan = s.plan.expect("plan");
    assert_eq!(plan.controller_user, "nominal");
    assert!(run.motion.meta.urdf.file.ends_with("exo_nominal.urdf"));
    assert!(plan.chair_height_estimate_error_m.abs() > 1e-4, "{}", plan.chair_height_estimate_error_m);
    assert_eq!(plan.seat_cells[0].file, "trajectories/library/chair_to_stand/user1_600mm.mcap");
    println!("User 1 under the nominal controller: estimate error {:.4} m", plan.chair_height_estimate_error_m);
}

#[test]
fn a_chair_outside_the_library_is_refused_and_a_pinned_file_has_no_plan() {
    let far = Scenario { chair_height: Some(0.85), ..Scenario::default() };
    let err = stand(&far).expect_err("outside the library");
    assert!(matches!(err, SimError::Plan(PlanError::Library(_))), "{err}");
    assert!(err.to_string().contains("outside the library"), "{err}");

    let pinned = Scenario {
        motion: MotionChoice::ChairToStand,
        motion_file: Some(root().join(MotionChoice::ChairToStand.file())),
        ..Scenario::default()
    };
    let (_, s) = stand(&pinned).expect("pinned");
    assert!(s.plan.is_none());

    let unnamed = Scenario { user: UserChoice::Path(root().join("assets/urdf/exo_user2.urdf")), ..Scenario::default() };
    let err = stand(&unnamed).expect_err("a URDF path on the library needs a controller user");
    assert!(matches!(err, SimError::Plan(PlanError::UnnamedUser(_))), "{err}");
    let named = Scenario { controller_user: Some("user2".into()), ..unnamed };
    let (_, s) = stand(&named).expect("with the controller's user");
    assert_eq!(s.plan.map(|p| p.controller_user), Some("user2".into()));
}

#[test]
fn the_crouch_shift_runs_its_planned_duration_on_a_high_chair() {
    // At 0.70 m the crouch's ZMP is inside SP_feet_opt from lift-off on: stand 1 must still run
    // the standing shift to its end (it ended after one tick and the run fell, 2026-12-19).
    let scenario =
        Scenario { motion: MotionChoice::ChairToCrouchToStand, chair_height: Some(0.70), ..Scenario::default() };
    let (run, s) = stand(&scenario).expect("run");
    let shift = run.motion.domain("standing_shift").expect("the shift").duration;
    let stand1 = s.domains.iter().find(|d| d.name == "stand1").expect("stand 1");
    assert!(
        (stand1.end - stand1.start - shift).abs() < 2e-3,
        "stand 1 {:.3} s, the shift {shift:.3} s",
        stand1.end - stand1.start
    );
    assert!(s.success, "{:?}", s.failures);
}
