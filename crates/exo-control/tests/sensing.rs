//! The base-state estimate (`exo_control::sensing`): from the raw frames of the committed
//! motions' knots (joints, rates and orientation as read, the base left out) it gives back the
//! knots' base pose and rate; a non-finite reading reaches its own coordinate with the base
//! kept; a tick allocates nothing.
#![cfg(feature = "std")]

mod common;

use std::path::{Path, PathBuf};

use exo_control::controller::{ControlError, Sensors};
use exo_control::motion::Motion;
use exo_control::sensing::{BaseEstimator, RawFrame};
use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_placement, Data, Model};

use common::replay::{knots, sensors};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

const MOTIONS: [&str; 2] = ["trajectories/chair_to_stand.mcap", "trajectories/chair_to_crouch_to_stand.mcap"];

fn model() -> Model {
    Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model")
}

/// What the sensors read of the state in `s`: everything but the base translation and rate.
fn raw(s: &Sensors) -> RawFrame {
    let mut f = RawFrame {
        joints: [0.0; 12],
        joint_rates: [0.0; 12],
        imu_angles: [0.0; 3],
        imu_rates: [0.0; 3],
        foot_forces: s.foot_forces,
        seat_force: s.seat_force,
        stamp: s.stamp,
    };
    f.joints.copy_from_slice(&s.q[6..]);
    f.joint_rates.copy_from_slice(&s.qdot[6..]);
    f.imu_angles.copy_from_slice(&s.q[3..6]);
    f.imu_rates.copy_from_slice(&s.qdot[3..6]);
    f
}

#[test]
fn the_knots_bases_come_back_from_the_anchored_feet() {
    let model = model();
    for file in MOTIONS {
        let motion = Motion::load(repo(file)).expect("motion");
        let plan = motion.plan().expect("plan");
        let mut est = BaseEstimator::from_plan(&model, &plan).expect("estimator");
        // The plan's feet stay where its first knot put them (flat on the floor), so every
        // knot's base is where the anchors put it.
        let (mut worst_p, mut worst_v, mut n) = (0.0f64, 0.0f64, 0);
        for (_, sitting, k) in knots(&motion) {
            let truth = sensors(k, sitting);
            let got = est.sensors(&model, &raw(&truth));
            assert_eq!(got.q[3..], truth.q[3..], "{file}: the read coordinates pass through");
            assert_eq!(got.qdot[3..], truth.qdot[3..], "{file}");
            assert_eq!(
                (got.foot_forces, got.seat_force, got.stamp),
                (truth.foot_forces, truth.seat_force, truth.stamp)
            );
            for i in 0..3 {
                worst_p = worst_p.max((got.q[i] - truth.q[i]).abs());
                worst_v = worst_v.max((got.qdot[i] - truth.qdot[i]).abs());
            }
            n += 1;
        }
        println!("{file}: {n} knots, base position within {worst_p:.2e} m, rate within {worst_v:.2e} m/s");
        // The motion's contact rows hold the feet to their solver's tolerance, not the last bit.
        assert!(worst_p < 1e-10 && worst_v < 1e-10, "{file}: {worst_p:e} m, {worst_v:e} m/s");
    }
}

#[test]
fn anchors_at_a_state_give_that_state_to_rounding() {
    let model = model();
    let motion = Motion::load(repo(MOTIONS[0])).expect("motion");
    let mut data = Data::new(&model);
    for (_, sitting, k) in knots(&motion) {
        let truth = sensors(k, sitting);
        let mut sole = |name| {
            let p = frame_placement(&model, &mut data, &truth.q, model.frame_id(name).expect("sole")).expect("fk");
            [p.translation.x, p.translation.y, p.translation.z]
        };
        let mut est = BaseEstimator::new(&model, [sole("r_sole"), sole("l_sole")]).expect("estimator");
        let got = est.sensors(&model, &raw(&truth));
        for i in 0..3 {
            assert!((got.q[i] - truth.q[i]).abs() <= 1e-14, "q[{i}]: {} vs {}", got.q[i], truth.q[i]);
        }
    }
}

#[test]
fn a_bad_reading_reaches_its_own_coordinate_and_the_base_is_kept() {
    let model = model();
    let motion = Motion::load(repo(MOTIONS[0])).expect("motion");
    let plan = motion.plan().expect("plan");
    let mut est = BaseEstimator::from_plan(&model, &plan).expect("estimator");
    let (_, sitting, k) = knots(&motion)[3];
    let good = raw(&sensors(k, sitting));
    let base = est.sensors(&model, &good).q;
    let mut bad = good;
    bad.joints[4] = f64::NAN;
    bad.imu_rates[1] = f64::INFINITY;
    let got = est.sensors(&model, &bad);
    assert!(got.q[10].is_nan() && got.qdot[4].is_infinite());
    assert_eq!(got.q[..3], base[..3], "the base keeps its last finite estimate");
    assert!(got.q.iter().enumerate().all(|(i, x)| i == 10 || x.is_finite()));
}

#[test]
fn bad_models_and_anchors_are_named() {
    let model = model();
    let err = BaseEstimator::new(&model, [[0.0, f64::NAN, 0.0], [0.0; 3]]).expect_err("NaN anchor");
    assert_eq!(err, ControlError::NonFinite { arg: "anchors", index: 1 });
    let fixed = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Fixed).expect("fixed");
    assert!(matches!(BaseEstimator::new(&fixed, [[0.0; 3]; 2]), Err(ControlError::ModelDof { got: 12 })));
}

#[test]
fn a_tick_allocates_nothing() {
    let model = model();
    let motion = Motion::load(repo(MOTIONS[1])).expect("motion");
    let plan = motion.plan().expect("plan");
    let mut est = BaseEstimator::from_plan(&model, &plan).expect("estimator");
    let frames: Vec<RawFrame> = knots(&motion).into_iter().map(|(_, s, k)| raw(&sensors(k, s))).collect();
    let n = common::allocations(|| {
        for f in &frames {
            std::hint::black_box(est.sensors(&model, f));
        }
    });
    assert_eq!(n, 0);
}
