//! The closed loop on the rapier plant (issue 9): both nominal motions stand up on it and it
//! follows the ideal plant, and its seat slips where the ideal plant reports a chair friction
//! violation.

use std::path::PathBuf;

use exo_sim::closed_loop::{simulate, Run, RunSettings};
use exo_sim::metrics::{summarize, Summary};
use exo_sim::outputs::comparison::Comparison;
use exo_sim::plants::rapier::RapierSettings;
use exo_sim::plants::PlantKind;
use exo_sim::scenario::{MotionChoice, Scenario};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(plant_kind: PlantKind, motion: MotionChoice, duration: Option<f64>, mu_chair: Option<f64>) -> Run {
    let mut settings = RunSettings { plant_kind, ..RunSettings::default() };
    let scenario = Scenario { motion, duration, ..Scenario::default() };
    if let Some(mu_chair) = mu_chair {
        // The motion's own feet friction and torsion, another chair.
        let f = exo_control::Motion::load(root().join(motion.file())).expect("motion").meta.friction;
        settings.plant.friction = Some(exo_control::plan::Friction { mu_chair, ..f });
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

/// The low-friction chair runs last the whole sitting domain (its chair friction peaks late).
const SITTING_S: f64 = 1.5;

#[test]
fn the_nominal_motions_stand_up_on_rapier_and_follow_the_ideal_plant() {
    for motion in [MotionChoice::ChairToStand, MotionChoice::ChairToCrouchToStand] {
        let ideal = run(PlantKind::Ideal, motion, None, None);
        let rapier = run(PlantKind::Rapier, motion, None, None);
        let s = summary(&rapier);
        assert!(s.success, "{} on rapier: {:?}", motion.name(), s.failures);
        assert_eq!(s.plant, "rapier");
        assert!(summary(&ideal).success && summary(&ideal).slip.is_none());
        let slip = s.slip.expect("rapier's slip record");
        assert!(slip.distance_m.iter().all(|d| *d < 1e-3), "{slip:?}");
        assert_eq!((slip.foot_lift_offs, slip.foot_rolls), ([0, 0], [0, 0]));
        assert!(s.violations.foot_cop_m == 0.0, "{}", s.violations.foot_cop_m);
        // The report's comparison, over the whole run (both plants end at the same tick).
        assert_eq!(ideal.samples.len(), rapier.samples.len());
        let m = Comparison::of(&rapier, &ideal).maxima();
        println!("{}: {m:?}", motion.name());
        // Measured: CoM 2.1 / 2.1 mm, joints 1.0e-2 / 9.7e-3 rad, feet 9.9 / 9.9 N, seat 8.7 / 8.6 N
        // (rapier's soft contacts and first-order integrator against the ideal plant's RK4; the
        // largest differences late in sitting, where the seat unloads).
        assert!(m.com_m < 5e-3, "{}: CoM paths {} m apart", motion.name(), m.com_m);
        assert!(m.joints_rad < 2e-2, "{}: joints {} rad apart", motion.name(), m.joints_rad);
        assert!(m.feet_fz_n < 25.0 && m.seat_fz_n < 20.0, "{}: {m:?}", motion.name());
        if motion == MotionChoice::ChairToStand {
            // The report's section (the plot needs a font: plots.rs's tests).
            let dir = std::env::temp_dir().join(format!("exo-rapier-report-{}", std::process::id()));
            exo_sim::outputs::write_all(&rapier, &s, Some(&ideal), &dir, &root(), false).expect("outputs");
            let report = std::fs::read_to_string(dir.join("report.md")).expect("report");
            assert!(report.contains("## Against the other plant") && report.contains("rapier minus ideal"));
            std::fs::remove_dir_all(&dir).ok();
        }
    }
}

#[test]
fn a_chair_the_ideal_plant_says_slips_slips_on_rapier() {
    let m = MotionChoice::ChairToStand;
    let excess = |mu| summary(&run(PlantKind::Ideal, m, Some(SITTING_S), Some(mu))).violations.friction_chair_n.max();
    let slid = |mu| summary(&run(PlantKind::Rapier, m, Some(SITTING_S), Some(mu))).slip.expect("slip").distance_m[2];
    let (low, nominal) = (0.2, 0.5);
    // Measured: the ideal plant's chair cone exceeded by 74 N at mu 0.2, not at all at 0.5;
    // rapier's seat slides 14 mm at mu 0.2, 0.1 mm at 0.5.
    assert!(excess(low) > 30.0 && excess(nominal) <= 0.0);
    let (s_low, s_nominal) = (slid(low), slid(nominal));
    assert!(s_low > 5e-3 && s_nominal < 1e-3, "seat slip {s_low} m at mu {low}, {s_nominal} m at {nominal}");
}

/// The nominal user on a 0.50 m chair (a library cell), chair-to-stand, for `duration` s.
fn low_chair(plant_kind: PlantKind, preload: usize, duration: Option<f64>) -> Run {
    let mut settings = RunSettings { plant_kind, ..RunSettings::default() };
    settings.rapier.contact_preload_steps = preload;
    let scenario = Scenario { chair_height: Some(0.50), duration, ..Scenario::default() };
    simulate(&root(), &scenario, &settings, &mut |_| {}).expect("run")
}

#[test]
fn a_seated_start_on_preloaded_contacts_follows_the_ideal_plant_and_stands_up() {
    // The first 10 ticks' sole wrenches against the ideal plant's: from zero contact impulses
    // rapier's contacts ring (the sole torsion then left eq. 11's cone by 1.4 N m, failing the
    // run); preloaded, they start where the ideal plant's are.
    let ideal = low_chair(PlantKind::Ideal, 0, Some(0.01));
    let gap = |preload| {
        let r = low_chair(PlantKind::Rapier, preload, Some(0.01));
        let pairs = r.samples.iter().zip(&ideal.samples);
        pairs.flat_map(|(a, b)| (0..12).map(move |i| (a.gamma[i] - b.gamma[i]).abs())).fold(0.0, f64::max)
    };
    let (cold, warm) = (gap(0), gap(20));
    println!(
        "first 10 ticks, largest sole wrench gap to the ideal plant: cold {cold:.2}, preloaded {warm:.2} (N, N m)"
    );
    assert!(warm < 3.0 && cold > 2.0 * warm, "cold {cold}, preloaded {warm}");
    let s = summary(&low_chair(PlantKind::Rapier, RapierSettings::default().contact_preload_steps, None));
    assert!(s.success, "{:?}", s.failures);
    assert!(s.violations.torsion_feet_nm <= 0.0, "{}", s.violations.torsion_feet_nm);
}
