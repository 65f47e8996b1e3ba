//! The perturbations of Section VII act as stated: the seated pose re-solved for another chair
//! height, the user force scaled or removed, spasticity as an extra knee torque the controller
//! must fight, torque deficiency as a factor on the delivered torques, another plant model.
//! Short runs (the sitting domain) so that the checks stay cheap; the full robustness study is
//! the robustness issue's.

use std::path::{Path, PathBuf};

use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_placement, Data, Model};
use exo_sim::closed_loop::{simulate, Run, RunSettings};
use exo_sim::initial::{seated_pose, Soles};
use exo_sim::scenario::{joint_slot, Scenario, Spasticity, TorqueDeficiency, UserChoice, UserForce};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run_for(duration: f64, scenario: Scenario) -> Run {
    simulate(&root(), &Scenario { duration: Some(duration), ..scenario }, &RunSettings::default(), &mut |_| {})
        .expect("run")
}

fn run(scenario: Scenario) -> Run {
    run_for(0.5, scenario)
}

#[test]
fn the_seated_pose_is_resolved_for_the_chair_height() {
    let model = Model::from_urdf_file(root().join("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let mut data = Data::new(&model);
    let pose = |q: &[f64], name: &str, data: &mut Data| {
        frame_placement(&model, data, q, model.frame_id(name).expect("frame")).expect("placement")
    };
    // Table 3's extremes too: near full leg extension on the highest chairs.
    let crouch = exo_control::Motion::load(root().join("trajectories/chair_to_crouch_to_stand.mcap")).expect("motion");
    for h in [0.45, 0.75, 0.74] {
        let q = seated_pose(&model, &crouch.domains[0].knots[0].q, h, Soles::AsInKnot).expect("crouch pose");
        assert!((pose(&q, "sitting_point", &mut data).translation.z - h).abs() < 1e-9, "crouch h {h}");
    }
    let motion = exo_control::Motion::load(root().join("trajectories/chair_to_stand.mcap")).expect("motion");
    let q0 = motion.domains[0].knots[0].q;
    for h in [0.45, 0.5, 0.6, 0.7, 0.74, 0.75] {
        let q = seated_pose(&model, &q0, h, Soles::AsInKnot).expect("pose");
        assert!((pose(&q, "sitting_point", &mut data).translation.z - h).abs() < 1e-9, "h {h}");
        for sole in ["l_sole", "r_sole"] {
            let (a, b) = (pose(&q, sole, &mut data), pose(&q0, sole, &mut data));
            assert!((a.translation - b.translation).norm() < 1e-9, "h {h}: {sole} moved");
            assert!((a.rotation - b.rotation).norm() < 1e-9, "h {h}: {sole} turned");
        }
        assert!((q[4] - q0[4]).abs() < 1e-12, "h {h}: the torso pitch is the motion's");
    }
    // The motion's own height gives its own first knot back.
    let q = seated_pose(&model, &q0, motion.meta.chair_height_m, Soles::AsInKnot).expect("pose");
    assert!(q.iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-9));
    // Out of the legs' reach: a typed error, no panic.
    assert!(seated_pose(&model, &q0, 1.5, Soles::AsInKnot).is_err());
    // Another user's model at the motion's knot: User 1's soles hang 4.4 cm above the ground;
    // on the ground, flat, heading kept, the seat at the height.
    let user1 = Model::from_urdf_file(root().join("assets/urdf/exo_user1.urdf"), Base::Floating).expect("user1");
    let mut d1 = Data::new(&user1);
    let at = |q: &[f64], name: &str, d: &mut Data| {
        frame_placement(&user1, d, q, user1.frame_id(name).expect("frame")).expect("placement")
    };
    assert!(at(&q0, "l_sole", &mut d1).translation.z > 0.04);
    let q = seated_pose(&user1, &q0, 0.6, Soles::OnGround).expect("user1 pose");
    assert!((at(&q, "sitting_point", &mut d1).translation.z - 0.6).abs() < 1e-9);
    for sole in ["l_sole", "r_sole"] {
        let (a, b) = (at(&q, sole, &mut d1), at(&q0, sole, &mut d1));
        assert!(
            a.translation.z.abs() < 1e-9 && (a.rotation[(2, 2)] - 1.0).abs() < 1e-9,
            "{sole} not flat on the ground"
        );
        assert!((a.translation.xy() - b.translation.xy()).norm() < 1e-9, "{sole} moved along the ground");
    }
}

#[test]
fn the_user_force_is_scaled_or_removed() {
    // 2 s: into standing, where the optimum's user force is largest.
    let nominal = run_for(2.0, Scenario::default());
    let zero = run_for(2.0, Scenario { user_force: UserForce::Zero, ..Scenario::default() });
    let half = run_for(2.0, Scenario { user_force: UserForce::Scaled(0.5), ..Scenario::default() });
    assert!(zero.samples.iter().all(|s| s.zeta_applied == [0.0; 3]));
    let peak =
        |r: &Run| r.samples.iter().map(|s| s.zeta_applied[0].abs() + s.zeta_applied[2].abs()).fold(0.0, f64::max);
    assert!(peak(&nominal) > 1.0, "the nominal user pushes");
    // Identical until the runs part (the first tick), then each applies its own fraction of zeta*.
    for (a, b) in nominal.samples.iter().zip(&half.samples).take(1) {
        for i in 0..3 {
            assert!((b.zeta_applied[i] - 0.5 * a.zeta_applied[i]).abs() < 1e-9);
        }
    }
    // The controller still expects the nominal force.
    assert!(zero.samples.iter().any(|s| s.zeta_expected.iter().any(|z| z.abs() > 1.0)));
}

#[test]
fn spasticity_and_torque_deficiency_act_on_the_knees() {
    let nominal = run(Scenario::default());
    let both = Spasticity::parse("both:15").expect("spasticity");
    let spastic = run(Scenario { spasticity: Some(both), ..Scenario::default() });
    let (l, r) = (joint_slot("l_knee").expect("l_knee"), joint_slot("r_knee").expect("r_knee"));
    // The controller, which does not model the spasticity, answers the tracking error it causes
    // with extension torque (part of the flexion torque the contacts' internal forces take
    // while seated).
    let last = |run: &Run| *run.samples.last().expect("samples");
    let (a, b) = (last(&nominal), last(&spastic));
    for k in [l, r] {
        let du = b.u[k] - a.u[k];
        assert!(du < -1.0, "knee {k}: the command moved by {du:.2} N m");
    }
    let weak = TorqueDeficiency::parse("r_knee:0.15").expect("deficiency");
    let deficient = run(Scenario { torque_deficiency: Some(weak), ..Scenario::default() });
    for s in &deficient.samples {
        assert!((s.u_applied[r] - 0.85 * s.u[r]).abs() < 1e-12);
        assert_eq!(s.u_applied[l], s.u[l]);
    }
}

#[test]
fn another_plant_model_and_chair_height_run() {
    let heavy =
        run(Scenario { user: UserChoice::Named("user3".into()), chair_height: Some(0.65), ..Scenario::default() });
    assert!(heavy.plant_urdf.ends_with("exo_user3.urdf"));
    assert_eq!(heavy.chair_height, 0.65);
    assert!(heavy.samples.iter().all(|s| s.u.iter().all(|u| u.is_finite())));
}
