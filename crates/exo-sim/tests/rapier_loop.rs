//! The closed loop on the rapier plant (issue 9): it follows the ideal plant while every contact
//! can hold, its seat slips where the ideal plant reports a chair friction violation, and its
//! feet roll where the ideal plant's feet pull (the nominal motions' feet centres of pressure
//! leave the soles before lift-off).

use std::path::PathBuf;

use exo_sim::closed_loop::{simulate, Run, RunSettings};
use exo_sim::loop_plant::PlantKind;
use exo_sim::metrics::{summarize, Summary};
use exo_sim::plant::Friction;
use exo_sim::scenario::{MotionChoice, Scenario};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(plant_kind: PlantKind, motion: MotionChoice, duration: Option<f64>, mu_chair: Option<f64>) -> Run {
    let mut settings = RunSettings { plant_kind, ..RunSettings::default() };
    let scenario = Scenario { motion, duration, ..Scenario::default() };
    if let Some(mu_chair) = mu_chair {
        // The motion's own feet friction and torsion, another chair.
        let f = exo_control::Motion::load(scenario.motion_path(&root())).expect("motion").meta.friction;
        settings.plant.friction = Friction { mu_feet: f.mu_feet, mu_chair, gamma_feet: f.gamma_feet_m };
    }
    simulate(&root(), &scenario, &settings, &mut |_| {}).expect("run")
}

fn summary(r: &Run) -> Summary {
    let model = exo_dynamics::Model::from_urdf_file(
        root().join("assets/urdf/exo_nominal.urdf"),
        exo_dynamics::urdf::Base::Floating,
    )
    .expect("model");
    summarize(r, &root(), &model).expect("summary")
}

/// The first 1.2 s of sitting: each foot's centre of pressure stays inside its sole on the ideal
/// plant until 1.37 s (chair-to-stand) and 1.79 s (the crouch), so both plants can hold it.
const HOLDING_S: f64 = 1.2;

#[test]
fn the_rapier_plant_follows_the_ideal_one_while_the_contacts_hold() {
    for motion in [MotionChoice::ChairToStand, MotionChoice::ChairToCrouchToStand] {
        let ideal = run(PlantKind::Ideal, motion, Some(HOLDING_S), None);
        let rapier = run(PlantKind::Rapier, motion, Some(HOLDING_S), None);
        assert_eq!(ideal.samples.len(), rapier.samples.len());
        let (mut com, mut joints, mut feet, mut seat) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (a, b) in ideal.samples.iter().zip(&rapier.samples) {
            com = com.max((0..3).map(|k| (a.com[k] - b.com[k]).powi(2)).sum::<f64>().sqrt());
            joints = joints.max((6..18).map(|k| (a.q[k] - b.q[k]).abs()).fold(0.0, f64::max));
            feet = feet.max((a.gamma[2] - b.gamma[2]).abs().max((a.gamma[8] - b.gamma[8]).abs()));
            seat = seat.max((a.gamma[14] - b.gamma[14]).abs());
        }
        println!(
            "{}: CoM {com:.2e} m, joints {joints:.2e} rad, feet Fz {feet:.1} N, seat Fz {seat:.1} N",
            motion.name()
        );
        // Measured: CoM 0.8 / 0.6 mm, joints 4.2e-3 / 3.0e-3 rad, feet 10 / 11 N, seat 7 / 8 N
        // (rapier's soft contacts and first-order integrator against the ideal plant's RK4).
        assert!(com < 2e-3, "{}: CoM paths {com} m apart", motion.name());
        assert!(joints < 1e-2, "{}: joints {joints} rad apart", motion.name());
        assert!(feet < 25.0 && seat < 20.0, "{}: feet {feet} N, seat {seat} N apart", motion.name());
        let slip = summary(&rapier).slip.expect("rapier's slip record");
        assert!(slip.distance_m.iter().all(|d| *d < 1e-3), "{:?}", slip);
        assert_eq!((slip.foot_lift_offs, slip.foot_rolls), ([0, 0], [0, 0]));
        assert!(summary(&ideal).slip.is_none());
    }
}

#[test]
fn a_chair_the_ideal_plant_says_slips_slips_on_rapier() {
    let m = MotionChoice::ChairToStand;
    let excess = |mu| summary(&run(PlantKind::Ideal, m, Some(HOLDING_S), Some(mu))).violations.friction_chair_n.max();
    let slid = |mu| summary(&run(PlantKind::Rapier, m, Some(HOLDING_S), Some(mu))).slip.expect("slip").distance_m[2];
    let (low, nominal) = (0.2, 0.5);
    // Measured: the ideal plant's chair cone exceeded by 74 N at mu 0.2, not at all at 0.5;
    // rapier's seat slides 14 mm at mu 0.2, 0.1 mm at 0.5.
    assert!(excess(low) > 30.0 && excess(nominal) <= 0.0);
    let (s_low, s_nominal) = (slid(low), slid(nominal));
    assert!(s_low > 5e-3 && s_nominal < 1e-3, "seat slip {s_low} m at mu {low}, {s_nominal} m at {nominal}");
}

#[test]
fn where_the_ideal_feet_pull_the_rapier_feet_roll() {
    // The nominal chair-to-stand: on the ideal plant each foot's centre of pressure leaves its
    // sole behind the heel from 1.37 s (late sitting) into stand 1, by up to 9.6 cm; the
    // bilateral feet hold it. On rapier the feet roll back there, and the run fails.
    let m = MotionChoice::ChairToStand;
    let ideal = summary(&run(PlantKind::Ideal, m, None, None));
    assert!(ideal.success, "{:?}", ideal.failures);
    assert!(ideal.violations.foot_cop_m > 0.05, "{}", ideal.violations.foot_cop_m);
    let rapier = summary(&run(PlantKind::Rapier, m, None, None));
    let slip = rapier.slip.expect("slip");
    assert!(slip.foot_rolls.iter().all(|n| *n > 0), "{slip:?}");
    assert!(!rapier.success);
    assert_eq!(rapier.plant, "rapier");
}
