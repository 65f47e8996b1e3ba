//! The robustness study on a reduced set of cases (a few per table, both motions): it runs, its
//! JSON has the documented fields, and the paper's conclusions that hold on our model hold.

use std::path::PathBuf;
use std::sync::OnceLock;

use exo_sim::closed_loop::{simulate, RunSettings};
use exo_sim::metrics::summarize;
use exo_sim::robustness::analysis::{conclusions, json, Verdict};
use exo_sim::robustness::cases::{Selection, Test};
use exo_sim::robustness::worst::worst_failed;
use exo_sim::robustness::{run, Study, StudyOptions, STUDY_SUBSTEPS};
use exo_sim::scenario::{MotionChoice, Scenario, Spasticity};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The reduced study, run once for all the tests of this file.
fn study() -> &'static Study {
    static STUDY: OnceLock<Study> = OnceLock::new();
    STUDY.get_or_init(|| {
        let options = StudyOptions { selection: Selection::Reduced, ..StudyOptions::default() };
        run(&root(), &options, &|_, _| {}).expect("study")
    })
}

#[test]
fn every_reduced_case_runs_once_and_lands_in_the_json() {
    let s = study();
    // Per motion: user1, two heights, zero force, right spasticity, knee deficiency,
    // Section VIII at 0.62 m (lit1, ours under the baseline, ours under SU = Table 3's 0.62 m),
    // two faults (one tick of latency, the right foot's sensors stuck at zero), and user1 on both
    // plants (on the ideal one the Table 2 run).
    assert_eq!(s.runs.len(), 2 * 13);
    assert_eq!(s.simulated, 2 * 12);
    let j = json(s);
    for motion in ["chair-to-stand", "chair-to-crouch-to-stand"] {
        for (test, case) in [
            ("users", "user1"),
            ("chair_height", "0.50"),
            ("zero_user_force", "zero"),
            ("spasticity", "right"),
            ("torque_deficiency", "r_knee"),
            ("baseline", "lit1/0.62"),
            ("baseline", "ours/0.62"),
            ("baseline", "ours_su/0.62"),
            ("sensor_faults", "latency_1_tick"),
            ("sensor_faults", "right_foot_stuck"),
            ("real_contacts", "user1/ideal"),
            ("real_contacts", "user1/rapier"),
        ] {
            let summary = &j["runs"][test][motion][case];
            assert!(summary["success"].is_boolean(), "{test}/{motion}/{case}: {summary}");
        }
        assert!(j["ranges"][motion]["chair_height_m"]["tested"].is_array());
        assert!(j["ranges"][motion]["user_mass_kg"]["succeed"].is_array());
        assert!(j["baseline"][motion]["lit1"]["0.62"]["feet_friction_n"].is_number());
        let eig = j["stability"][motion]["eigenvalues"].as_array().expect("eigenvalues");
        assert_eq!(eig.len(), 12, "{motion}");
        assert!(j["stability"][motion]["max_real_part"].is_number());
    }
    assert_eq!(j["conclusions"].as_array().map(Vec::len), Some(9));
}

#[test]
fn conclusions_that_hold_on_our_model() {
    let c = conclusions(study());
    let verdict = |key: &str| c.iter().find(|c| c.key == key).map(|c| (c.verdict, c.evidence.clone())).expect(key);
    // Table 4: with feet that cannot pull (the motions' and the QP's CoP bounds), neither motion
    // stands up without the user's force: the motions expect 20-25 N a hand just after lift-off
    // and the physical floor with the CoP margins is 9.5 N a hand at 0.60 m
    // (trajectories/REPORT.md); without it both fall in stand 2.
    let (v, e) = verdict("zero_user_force");
    assert_eq!(v, Verdict::NotReproduced, "{e}");
    // Section VI-C: SP's equilibrium is exponentially stable for both motions.
    let (v, e) = verdict("stability");
    assert_eq!(v, Verdict::Reproduced, "{e}");
    // The comparisons across cases need the full study.
    for key in [
        "users",
        "chair_height",
        "spasticity",
        "torque_deficiency",
        "baseline_contacts",
        "baseline_pitch",
        "baseline_users",
    ] {
        assert_eq!(verdict(key).0, Verdict::NotTested, "{key}");
    }
}

#[test]
fn the_baseline_controller_violates_the_contacts_where_su_does_not() {
    // Section VIII at a 0.62 m chair: the baseline QP (no contact rows) on y_lit1 lets the chair
    // slip (our model: ~21 N over the cone; the paper's slips at the feet); SU keeps the feet's
    // cones and comes within 1 N of the chair's (0.34 N over it on the library's blend of the
    // 0.60 and 0.65 m cells, 2026-12-19; 0 on the one 0.60 m motion before the library).
    let s = study();
    let v = |key: &str| s.case(MotionChoice::ChairToStand, Test::Baseline, key).expect(key).summary.violations;
    let (lit1, su) = (v("lit1/0.62"), v("ours_su/0.62"));
    let contact = |x: &exo_sim::metrics::ViolationSummary| {
        x.friction_feet_n.max().max(x.torsion_feet_nm).max(x.friction_chair_n.max()).max(0.0)
    };
    assert!(contact(&su) <= 1.0, "SU at 0.62 m: {:?}", su);
    assert!(su.friction_feet_n.max().max(su.torsion_feet_nm) <= 1e-3, "SU's feet at 0.62 m: {:?}", su);
    assert!(contact(&lit1) > 10.0, "lit1 at 0.62 m: {:?}", lit1);
}

#[test]
fn the_controller_survives_latency_and_a_dead_foot_and_reports_the_foot() {
    let s = study();
    for m in [MotionChoice::ChairToStand, MotionChoice::ChairToCrouchToStand] {
        let case = |key: &str| &s.case(m, Test::SensorFaults, key).expect(key).summary;
        let late = case("latency_1_tick");
        assert!(late.success && late.qp.sensor_faults == 0, "{}: {:?}", m.name(), late.failures);
        let dead = case("right_foot_stuck");
        assert!(dead.success, "{}: {:?}", m.name(), dead.failures);
        assert!(
            dead.first_fault.as_deref().is_some_and(|f| f.contains("foot check, index 0")),
            "{:?}",
            dead.first_fault
        );
        assert_eq!(dead.faults, ["foot:right:stuck@0"]);
    }
}

#[test]
fn one_substep_gives_the_summary_of_four() {
    // Both knees spastic on chair-to-stand: the feet's and the chair's cones exceeded by 48 N and
    // 85 N, the joints by 1.7 deg (User 1, the most violent case before the motions' CoP bound,
    // now collapses: a diverging run is not one step size's approximation of the other's).
    let root = root();
    let spasticity = Some(Spasticity::parse("both").expect("both"));
    let scenario = Scenario { spasticity, ..Scenario::default() };
    let model = exo_dynamics::Model::from_urdf_file(
        root.join("assets/urdf/exo_nominal.urdf"),
        exo_dynamics::urdf::Base::Floating,
    )
    .expect("model");
    let summary = |substeps| {
        let mut settings = RunSettings::default();
        settings.plant.substeps = substeps;
        let run = simulate(&root, &scenario, &settings, &mut |_| {}).expect("run");
        summarize(&run, &root, &model).expect("summary")
    };
    let (one, four) = (summary(STUDY_SUBSTEPS), summary(4));
    assert_eq!((one.success, &one.failures.len()), (four.success, &four.failures.len()));
    let close = |a: f64, b: f64, what: &str| {
        assert!((a - b).abs() <= 1e-4 * b.abs().max(1.0), "{what}: {a} (1 substep) against {b} (4)");
    };
    close(one.max_pitch_acc_deg_s2, four.max_pitch_acc_deg_s2, "max pitch acc");
    close(one.min_pitch_acc_deg_s2, four.min_pitch_acc_deg_s2, "min pitch acc");
    close(one.violations.friction_feet_n.max(), four.violations.friction_feet_n.max(), "feet friction");
    close(one.violations.friction_chair_n.max(), four.violations.friction_chair_n.max(), "chair friction");
    close(one.violations.joint_deg, four.violations.joint_deg, "joints");
    close(one.max_tracking_error, four.max_tracking_error, "tracking");
    close(one.final_com_height_m, four.final_com_height_m, "final CoM");
}

#[test]
fn the_report_and_its_files_are_written() {
    let dir = std::env::temp_dir().join(format!("exo-robustness-{}", std::process::id()));
    // Two worst cases animated (each a full-fidelity re-run; the CLI's default is three).
    let mut study = study().clone();
    study.options.worst = 2;
    let files = study.write(&dir, &root()).expect("write");
    let report = std::fs::read_to_string(dir.join("REPORT.md")).expect("REPORT.md");
    for heading in [
        "## The paper's conclusions on our model",
        "## Table 2: users",
        "## Section VIII",
        "## Sensor and actuator faults (not in the paper)",
        "## Real contacts: the friction cases on the rapier plant (not in the paper)",
        "## Section VI-C",
    ] {
        assert!(report.contains(heading), "{heading}");
    }
    let text = std::fs::read_to_string(dir.join("robustness.json")).expect("json");
    let j: serde_json::Value = serde_json::from_str(&text).expect("parse");
    assert_eq!(j["study"]["selection"], "reduced");
    assert!(files.iter().all(|f| f.exists()));
    // The worst failed cases, animated and shown: as many as failed (at most three), their
    // GIFs in the report in the order of their ranking.
    let worst = worst_failed(&study.runs, 2);
    assert_eq!(worst.len(), 2.min(study.runs.iter().filter(|r| !r.summary.success).count()));
    assert!(report.contains("## The worst failed cases, animated"));
    let mut at = 0;
    for (k, r) in worst.iter().enumerate() {
        let gif = files
            .iter()
            .find(|f| f.file_name().is_some_and(|n| n.to_string_lossy().starts_with(&format!("worst_{}_", k + 1))));
        let gif = gif.expect("the case's GIF");
        assert_eq!(std::fs::read(gif).expect("gif")[..6], *b"GIF89a");
        let shown = report[at..]
            .find(&format!("]({})", gif.file_name().expect("name").to_string_lossy()))
            .expect("in the report");
        at += shown;
        assert!(report[..at].contains(&r.name()), "{}", r.name());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A summary as JSON (every field: none depends on the wall clock).
fn deterministic(summary: &exo_sim::metrics::Summary) -> serde_json::Value {
    serde_json::to_value(summary).expect("json")
}

#[test]
fn the_study_is_bit_identical_across_thread_counts() {
    // The chair-to-stand half of the shared (2-thread) study again on one thread: every
    // summary is identical to the bit.
    let options = StudyOptions {
        motions: vec![MotionChoice::ChairToStand],
        selection: Selection::Reduced,
        jobs: 1,
        ..StudyOptions::default()
    };
    let one = run(&root(), &options, &|_, _| {}).expect("study");
    assert_eq!(one.threads, 1);
    let shared = study();
    for r in &one.runs {
        let other = shared.case(MotionChoice::ChairToStand, r.case.test, &r.case.key).expect("same case");
        assert_eq!(deterministic(&r.summary).to_string(), deterministic(&other.summary).to_string(), "{}", r.name());
        // Debug prints every f64 to round trip (NaN as NaN, which == would not match).
        assert_eq!(format!("{:?}", r.trace), format!("{:?}", other.trace), "{}", r.name());
    }
    assert_eq!(
        one.stability[&MotionChoice::ChairToStand].eigenvalues,
        shared.stability[&MotionChoice::ChairToStand].eigenvalues
    );
}

#[test]
fn a_run_repeats_to_the_bit() {
    let root = root();
    let scenario = Scenario {
        spasticity: Some(exo_sim::scenario::Spasticity::parse("right").expect("parse")),
        duration: Some(1.0),
        ..Scenario::default()
    };
    let a = simulate(&root, &scenario, &RunSettings::default(), &mut |_| {}).expect("run");
    let b = simulate(&root, &scenario, &RunSettings::default(), &mut |_| {}).expect("run");
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        let bits = |s: &exo_sim::closed_loop::Sample| s.u.map(f64::to_bits);
        assert_eq!(bits(x), bits(y), "torques at t = {}", x.t);
        assert_eq!(x.q.map(f64::to_bits), y.q.map(f64::to_bits), "state at t = {}", x.t);
    }
}
