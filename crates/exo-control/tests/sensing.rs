//! The base-state estimate (`exo_control::sensing`): from the raw frames of the committed
//! motions' knots (joints and rates as read, the base left out) it gives back the knots' base
//! pose and twist, orientation included, whatever the IMU's noise; quantised encoders move it
//! by no more than their counts explain; the IMU takes over when it disagrees with the feet; a
//! non-finite reading reaches its own coordinate with the base kept; a tick allocates nothing.
#![cfg(feature = "std")]

mod common;

use std::path::{Path, PathBuf};

use exo_control::controller::{ControlError, Sensors};
use exo_control::motion::Motion;
use exo_control::sensing::{Anchor, BaseEstimator, RawFrame, IMU_DISAGREEMENT_RAD};
use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_placement, Data, Model, Se3};
use nalgebra::Rotation3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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

/// The largest differences between `got`'s and `truth`'s base coordinates: translation (m),
/// orientation (rad), their rates (m/s, rad/s).
fn base_error(got: &Sensors, truth: &Sensors) -> [f64; 4] {
    let worst = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    [
        worst(&got.q[..3], &truth.q[..3]),
        worst(&got.q[3..6], &truth.q[3..6]),
        worst(&got.qdot[..3], &truth.qdot[..3]),
        worst(&got.qdot[3..6], &truth.qdot[3..6]),
    ]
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
        let (mut worst, mut n) = ([0.0f64; 4], 0);
        for (_, sitting, k) in knots(&motion) {
            let truth = sensors(k, sitting);
            let got = est.sensors(&model, &raw(&truth));
            assert_eq!(got.q[6..], truth.q[6..], "{file}: the joints pass through");
            assert_eq!(got.qdot[6..], truth.qdot[6..], "{file}");
            assert_eq!(
                (got.foot_forces, got.seat_force, got.stamp),
                (truth.foot_forces, truth.seat_force, truth.stamp)
            );
            for (w, e) in worst.iter_mut().zip(base_error(&got, &truth)) {
                *w = w.max(e);
            }
            n += 1;
        }
        println!(
            "{file}: {n} knots, base within {:.2e} m, {:.2e} rad, {:.2e} m/s, {:.2e} rad/s",
            worst[0], worst[1], worst[2], worst[3]
        );
        // The motion's contact rows hold the feet to their solver's tolerance, not the last bit.
        assert!(worst.iter().all(|w| *w < 1e-9), "{file}: {worst:?}");
    }
}

/// The raw frame of `truth` with the IMU's white noise (std `deg` on the angles, `deg_s` on
/// the rates, as exo-sim's `--imu-noise`).
fn noisy(truth: &Sensors, deg: f64, deg_s: f64, rng: &mut ChaCha8Rng) -> RawFrame {
    // Box-Muller: two standard normal draws from two uniform ones.
    let mut normal = || {
        let (u, v): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let mut f = raw(truth);
    for (q, v) in f.imu_angles.iter_mut().zip(&mut f.imu_rates) {
        *q += (deg * normal()).to_radians();
        *v += (deg_s * normal()).to_radians();
    }
    f
}

/// The angle of the rotation between the ZYX angles `a` and `b` (rad).
fn rotation_between(a: &[f64], b: &[f64]) -> f64 {
    let r = |x: &[f64]| Rotation3::from_euler_angles(x[2], x[1], x[0]);
    (r(a).inverse() * r(b)).angle()
}

#[test]
fn the_imus_noise_does_not_reach_the_estimate() {
    // The campaign's largest IMU noise (0.2 deg, 0.8 deg/s): the estimate is the noiseless one,
    // bit for bit, while the IMU alone is off by its noise.
    let model = model();
    let motion = Motion::load(repo(MOTIONS[0])).expect("motion");
    let plan = motion.plan().expect("plan");
    let (mut clean, mut est) = (
        BaseEstimator::from_plan(&model, &plan).expect("estimator"),
        BaseEstimator::from_plan(&model, &plan).expect("estimator"),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let (mut imu, mut got) = (0.0f64, 0.0f64);
    for (_, sitting, k) in knots(&motion) {
        let truth = sensors(k, sitting);
        let f = noisy(&truth, 0.2, 0.8, &mut rng);
        let e = est.sensors(&model, &f);
        assert_eq!(e, clean.sensors(&model, &raw(&truth)));
        imu = imu.max(rotation_between(&f.imu_angles, &truth.q[3..6]));
        got = got.max(rotation_between(&e.q[3..6], &truth.q[3..6]));
    }
    println!("orientation: the IMU within {imu:.2e} rad, the estimate within {got:.2e} rad");
    assert!(imu > 0.1f64.to_radians() && got < 1e-9, "{imu:e} {got:e}");
}

#[test]
fn quantised_encoders_move_the_estimate_by_what_their_counts_explain() {
    // 2^17 counts a turn: each joint off by at most half a count, q / 2. A rotation's angle is
    // at most the sum of its factors', so each foot's chain of six joints turns the sole by at
    // most 6 q / 2 = 3 q, and the base's rotation, the mean of the two chains', is within 3 q
    // of the truth (to second order). Its translation, anchor minus R_b p_s, moves by at most
    // 3 q |p_s| for the rotation and 3 q |p_s| for the chain's own point: 6 q x 1.2 m (the
    // soles are within 1.2 m of the base).
    let model = model();
    let quantum = std::f64::consts::TAU / f64::from(1u32 << 17);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut angle, mut position, mut imu) = (0.0f64, 0.0f64, 0.0f64);
    for file in MOTIONS {
        let motion = Motion::load(repo(file)).expect("motion");
        let plan = motion.plan().expect("plan");
        let mut est = BaseEstimator::from_plan(&model, &plan).expect("estimator");
        for (_, sitting, k) in knots(&motion) {
            let truth = sensors(k, sitting);
            let mut f = noisy(&truth, 0.2, 0.8, &mut rng);
            f.joints = f.joints.map(|q| (q / quantum).round() * quantum);
            let got = est.sensors(&model, &f);
            angle = angle.max(rotation_between(&got.q[3..6], &truth.q[3..6]));
            position = position.max((0..3).map(|i| (got.q[i] - truth.q[i]).powi(2)).sum::<f64>().sqrt());
            imu = imu.max(rotation_between(&f.imu_angles, &truth.q[3..6]));
        }
    }
    println!(
        "2^17 counts: the estimate within {angle:.2e} rad, {position:.2e} m; the IMU (0.2 deg) within {imu:.2e} rad"
    );
    assert!(angle <= 3.0 * quantum * (1.0 + 1e-3), "{angle:e} rad > 3 counts ({:e})", 3.0 * quantum);
    assert!(position <= 6.0 * quantum * 1.2, "{position:e} m");
    assert!(angle * 10.0 < imu, "the feet's orientation beats the IMU's tenfold: {angle:e} vs {imu:e}");
}

#[test]
fn an_imu_that_disagrees_with_the_feet_takes_over() {
    // A foot that tipped or slipped: the feet no longer give the base; the read orientation
    // then does, and the cross-check reports how far the two are apart.
    let model = model();
    let motion = Motion::load(repo(MOTIONS[0])).expect("motion");
    let plan = motion.plan().expect("plan");
    let mut est = BaseEstimator::from_plan(&model, &plan).expect("estimator");
    let (_, sitting, k) = knots(&motion)[10];
    let truth = sensors(k, sitting);
    for (offset_deg, trusted) in [(1.0, true), (10.0, false)] {
        let mut f = raw(&truth);
        f.imu_angles[1] += f64::to_radians(offset_deg);
        let (d, angles) = est.imu_disagreement(&model, &f).expect("finite");
        assert!((d - f64::to_radians(offset_deg)).abs() < 1e-9, "{d}");
        assert!(angles.iter().zip(&truth.q[3..6]).all(|(a, b)| (a - b).abs() < 1e-9));
        let got = est.sensors(&model, &f);
        assert_eq!(trusted, d <= IMU_DISAGREEMENT_RAD);
        if trusted {
            assert!(base_error(&got, &truth).iter().all(|e| *e < 1e-9), "{offset_deg} deg: the feet's");
        } else {
            assert_eq!(got.q[3..6], f.imu_angles, "{offset_deg} deg: the IMU's");
            assert_eq!(got.qdot[3..6], f.imu_rates);
        }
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
            let pose = frame_placement(&model, &mut data, &truth.q, model.frame_id(name).expect("sole")).expect("fk");
            Anchor::flat(&pose).expect("flat")
        };
        let mut est = BaseEstimator::new(&model, [sole("r_sole"), sole("l_sole")]).expect("estimator");
        let got = est.sensors(&model, &raw(&truth));
        for i in 0..6 {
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
    let zero = Anchor { position: [0.0; 3], yaw: 0.0 };
    let nan = Anchor { yaw: f64::NAN, ..zero };
    let err = BaseEstimator::new(&model, [zero, nan]).expect_err("NaN anchor");
    assert_eq!(err, ControlError::NonFinite { arg: "anchors", index: 7 });
    let fixed = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Fixed).expect("fixed");
    assert!(matches!(BaseEstimator::new(&fixed, [zero; 2]), Err(ControlError::ModelDof { got: 12 })));
    // A sole tilted by 1e-3 rad about x is not flat.
    let (s, c) = 1e-3f64.sin_cos();
    let tilted = Se3 { rotation: nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c), ..Se3::IDENTITY };
    assert!(matches!(Anchor::flat(&tilted), Err(ControlError::Contacts { .. })));
    assert_eq!(Anchor::flat(&Se3::IDENTITY), Ok(zero));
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
            std::hint::black_box(est.imu_disagreement(&model, f));
        }
    });
    assert_eq!(n, 0);
}
