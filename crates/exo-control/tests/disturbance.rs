//! The joint-torque disturbance observer (`controller::disturbance`) on readings synthesised from
//! the elimination itself at the nominal chair-to-stand's knots: a known torque d is added to the
//! command, the force sensors read the wrenches it gives (through the plants' corner-force rule)
//! and the accelerations differ from the expected by Ax_u (d - estimate).

mod common;

use exo_control::controller::disturbance::{DisturbanceObserver, DisturbanceSettings, ForceReadings};
use exo_control::controller::{ContactElimination, ControlError, SoleCorners, NQP, NV};

const NU: usize = exo_dynamics::EXO_NU;
use exo_control::contact::Contact;
use exo_control::motion::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use std::path::Path;

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

struct Fixture {
    model: Model,
    motion: Motion,
    corners: [SoleCorners; 2],
}

fn fixture() -> Fixture {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo("trajectories/chair_to_stand.mcap")).expect("motion");
    let corners = [
        SoleCorners::from_model(&model, Contact::RightFoot).expect("right"),
        SoleCorners::from_model(&model, Contact::LeftFoot).expect("left"),
    ];
    Fixture { model, motion, corners }
}

/// The four corner forces that reproduce `[Fz, Mx, My]` with the least norm (the plants' rule).
fn corner_forces(corners: &SoleCorners, b: Vector3<f64>) -> [f64; 4] {
    let a = SMatrix::<f64, 3, 4>::from_fn(|r, c| {
        let [x, y] = corners.points[c];
        [1.0, y, -x][r]
    });
    let f = a.transpose() * (a * a.transpose()).try_inverse().expect("corners span an area") * b;
    [f[0], f[1], f[2], f[3]]
}

/// What the sensors read at the elimination's state under command `x` plus torque `d`.
fn sensors(
    elim: &ContactElimination,
    fx: &Fixture,
    x: &SVector<f64, NQP>,
    d: &[f64; NU],
) -> ([[f64; 4]; 2], Option<f64>) {
    let mut xd = *x;
    for (i, v) in d.iter().enumerate() {
        xd[i] += v;
    }
    let gamma = elim.gamma(&xd);
    let mut feet = [[0.0; 4]; 2];
    let mut seat = None;
    for k in 0..elim.contacts().len() {
        let Some((contact, offset, _)) = elim.contact(k) else { break };
        let rot: Matrix3<f64> = *elim.contact_rotation(k).expect("rotation");
        match contact {
            Contact::Chair => seat = Some(gamma[offset + 2]),
            foot => {
                let f = rot.transpose() * Vector3::new(gamma[offset], gamma[offset + 1], gamma[offset + 2]);
                let m = rot.transpose() * Vector3::new(gamma[offset + 3], gamma[offset + 4], gamma[offset + 5]);
                let side = usize::from(foot == Contact::LeftFoot);
                feet[side] = corner_forces(&fx.corners[side], Vector3::new(f.z, m.x, m.y));
            }
        }
    }
    (feet, seat)
}

/// The elimination of domain `domain` at its knot `knot` and the knot's command.
fn at_knot(fx: &Fixture, domain: usize, knot: usize) -> (ContactElimination, SVector<f64, NQP>) {
    let d = &fx.motion.domains[domain];
    let k = &d.knots[knot];
    let mut elim = ContactElimination::new(&fx.model, &d.contacts).expect("elimination");
    elim.update(&fx.model, &k.q, &k.qdot).expect("update");
    let mut x = SVector::<f64, NQP>::zeros();
    x.as_mut_slice()[..NU].copy_from_slice(&k.u);
    x.as_mut_slice()[NU..].copy_from_slice(&k.zeta_torso);
    (elim, x)
}

/// A spastic knee, a weak hip and a small frontal torque, N m.
const D: [f64; NU] = [2.0, 0.0, -6.0, 15.0, 1.0, 0.0, 0.0, 0.0, 0.0, -9.0, 0.0, 0.5];

fn observe(fx: &Fixture, elim: &ContactElimination, x: &SVector<f64, NQP>, ticks: usize) -> DisturbanceObserver {
    let mut obs = DisturbanceObserver::new(DisturbanceSettings::default(), fx.corners).expect("observer");
    let (feet, seat) = sensors(elim, fx, x, &D);
    let au = elim.qddot_x().columns(0, NU).into_owned();
    for tick in 0..ticks {
        let est = SVector::<f64, NU>::from_column_slice(obs.estimate());
        let innovation: SVector<f64, NV> = &au * (SVector::<f64, NU>::from_column_slice(&D) - est);
        let readings = ForceReadings {
            foot_forces: &feet,
            seat_force: seat,
            last_command: x,
            acceleration_innovation: (tick > 0).then_some(&innovation),
        };
        obs.update(elim, &readings);
    }
    obs
}

/// The largest gaps between what the sensors read under `D` and what they would read under
/// `estimate`: corner forces (N), seat force (N), accelerations (rad/s^2 or m/s^2).
fn gaps(fx: &Fixture, elim: &ContactElimination, x: &SVector<f64, NQP>, estimate: &[f64; NU]) -> [f64; 3] {
    let (feet, seat) = sensors(elim, fx, x, &D);
    let (feet_est, seat_est) = sensors(elim, fx, x, estimate);
    let corner = feet.iter().flatten().zip(feet_est.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let seat = match (seat, seat_est) {
        (Some(a), Some(b)) => (a - b).abs(),
        _ => 0.0,
    };
    let au = elim.qddot_x().columns(0, NU).into_owned();
    let dd = SVector::<f64, NU>::from_column_slice(&D) - SVector::<f64, NU>::from_column_slice(estimate);
    [corner, seat, (&au * dd).amax()]
}

#[test]
fn the_estimate_comes_to_explain_what_the_sensors_see() {
    // Neither seated (15 contact rows) nor standing (12) do four vertical forces a foot, the
    // seat and the free accelerations see every direction of d: a torque pattern that only
    // squeezes the closed chains (horizontal internal forces) reads nothing. What they see,
    // the estimate comes to reproduce: every gap falls 1e4-fold from the estimate 0's.
    let fx = fixture();
    let last = fx.motion.domains.len() - 1;
    let n = fx.motion.domains[last].knots.len();
    for (domain, knot) in [(0, 0), (0, fx.motion.domains[0].knots.len() - 1), (last, 0), (last, n / 2), (last, n - 1)] {
        let (elim, x) = at_knot(&fx, domain, knot);
        let before = gaps(&fx, &elim, &x, &[0.0; NU]);
        let obs = observe(&fx, &elim, &x, 3000);
        let after = gaps(&fx, &elim, &x, obs.estimate());
        for (what, (a, b)) in ["corner force", "seat force", "acceleration"].iter().zip(after.iter().zip(before)) {
            assert!(*a <= 1e-4 * b + 1e-9, "domain {domain}, knot {knot}: {what} gap {a} (at estimate 0: {b})");
        }
    }
}

#[test]
fn seated_a_spastic_knee_is_found_from_the_first_frame_in_part() {
    // The first frame alone (the person seated at rest) carries no accelerations: the estimate
    // of a pure 15 N m knee flexion from it is what the start of a run gets.
    let fx = fixture();
    let (elim, x) = at_knot(&fx, 0, 0);
    let mut d = [0.0; NU];
    d[3] = 15.0;
    let mut obs = DisturbanceObserver::new(DisturbanceSettings::default(), fx.corners).expect("observer");
    let (feet, seat) = sensors(&elim, &fx, &x, &d);
    let readings =
        ForceReadings { foot_forces: &feet, seat_force: seat, last_command: &x, acceleration_innovation: None };
    let knee = obs.update(&elim, &readings)[3];
    eprintln!("first-frame knee estimate {knee:.2} N m of 15");
    assert!(knee > 5.0 && knee < 15.0 + 1e-6, "first-frame knee estimate {knee}");
}

#[test]
fn a_dead_foot_or_a_loaded_seat_outside_the_model_holds_the_estimate() {
    let fx = fixture();
    let (elim, x) = at_knot(&fx, 0, 0);
    let mut obs = DisturbanceObserver::new(DisturbanceSettings::default(), fx.corners).expect("observer");
    let (mut feet, seat) = sensors(&elim, &fx, &x, &D);
    feet[1] = [0.0; 4];
    let readings =
        ForceReadings { foot_forces: &feet, seat_force: seat, last_command: &x, acceleration_innovation: None };
    assert_eq!(obs.update(&elim, &readings), &[0.0; NU]);
    // A standing stage while the seat still reads a load.
    let last = fx.motion.domains.len() - 1;
    let (stand, xs) = at_knot(&fx, last, 0);
    let (feet, _) = sensors(&stand, &fx, &xs, &D);
    let readings =
        ForceReadings { foot_forces: &feet, seat_force: Some(80.0), last_command: &xs, acceleration_innovation: None };
    assert_eq!(obs.update(&stand, &readings), &[0.0; NU]);
}

#[test]
fn disabled_the_observer_estimates_nothing() {
    let fx = fixture();
    let (elim, x) = at_knot(&fx, 0, 0);
    let settings = DisturbanceSettings { enabled: false, ..DisturbanceSettings::default() };
    let mut obs = DisturbanceObserver::new(settings, fx.corners).expect("observer");
    let (feet, seat) = sensors(&elim, &fx, &x, &D);
    let readings =
        ForceReadings { foot_forces: &feet, seat_force: seat, last_command: &x, acceleration_innovation: None };
    assert_eq!(obs.update(&elim, &readings), &[0.0; NU]);
}

#[test]
fn the_update_allocates_nothing() {
    let fx = fixture();
    let (elim, x) = at_knot(&fx, 0, 0);
    let mut obs = DisturbanceObserver::new(DisturbanceSettings::default(), fx.corners).expect("observer");
    let (feet, seat) = sensors(&elim, &fx, &x, &D);
    let innovation = SVector::<f64, NV>::zeros();
    let readings = ForceReadings {
        foot_forces: &feet,
        seat_force: seat,
        last_command: &x,
        acceleration_innovation: Some(&innovation),
    };
    let n = common::allocations(|| {
        for _ in 0..10 {
            obs.update(&elim, &readings);
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn bad_settings_are_named() {
    let fx = fixture();
    let cases: [(DisturbanceSettings, &str); 5] = [
        (DisturbanceSettings { gain: 0.0, ..Default::default() }, "disturbance.gain"),
        (DisturbanceSettings { gain: 1.5, ..Default::default() }, "disturbance.gain"),
        (DisturbanceSettings { ridge: f64::NAN, ..Default::default() }, "disturbance.ridge"),
        (DisturbanceSettings { acceleration_weight: -1.0, ..Default::default() }, "disturbance.acceleration_weight"),
        (DisturbanceSettings { max_nm: 0.0, ..Default::default() }, "disturbance.max_nm"),
    ];
    for (settings, field) in cases {
        match DisturbanceObserver::new(settings, fx.corners) {
            Err(ControlError::BadSetting { field: f }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}
