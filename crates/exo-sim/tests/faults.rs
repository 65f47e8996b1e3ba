//! The sensor and actuator faults of the closed loop (issue 8): what the sensor path reads, that
//! a run with noise repeats to the bit, and how the controller's checks answer each fault.

use std::path::PathBuf;

use exo_control::controller::Sensors;
use exo_sim::closed_loop::{simulate, Run, RunSettings, SensorPath};
use exo_sim::plants::ideal::{IdealPlant, PlantSettings};
use exo_sim::plants::{ContactSet, LoopPlant};
use exo_sim::scenario::faults::{Encoders, Faults, ImuFault, Ripple};
use exo_sim::scenario::Scenario;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(faults: Faults, duration: f64) -> Run {
    let scenario = Scenario { faults, duration: Some(duration), ..Scenario::default() };
    let mut settings = RunSettings::default();
    settings.plant.substeps = 1;
    simulate(&root(), &scenario, &settings, &mut |_| {}).expect("run")
}

/// The plant seated at the chair-to-stand's first knot.
fn seated() -> IdealPlant {
    let motion = exo_control::Motion::load(root().join("trajectories/chair_to_stand.mcap")).expect("motion");
    let mut plant =
        IdealPlant::from_urdf(root().join("assets/urdf/exo_nominal.urdf"), PlantSettings::default()).expect("plant");
    plant.set_state(&motion.domains[0].knots[0].q, &[0.0; 18], 0.0).expect("state");
    plant.set_contacts(ContactSet::Sitting).expect("contacts");
    plant
}

/// The sensor path of `faults` on `plant`.
fn path_of(plant: &IdealPlant, faults: Faults) -> SensorPath {
    SensorPath::new(plant.model(), faults, plant.feet_anchors(), plant.dt()).expect("path")
}

/// The frame the path makes of the plant's output now.
fn read(path: &mut SensorPath, plant: &mut IdealPlant) -> Sensors {
    let out = plant.output().expect("output");
    path.read(&out).sensors
}

#[test]
fn without_faults_the_frame_is_the_plant_state() {
    let mut plant = seated();
    let mut path = path_of(&plant, Faults::default());
    let f = read(&mut path, &mut plant);
    assert_eq!((&f.q[..], &f.qdot[..], f.stamp, f.seat_force), (plant.q(), plant.v(), 0.0, None));
    let s = plant.read_sensors().expect("sensors");
    assert_eq!(f.foot_forces, [s.feet.right, s.feet.left]);
}

#[test]
fn quantised_encoders_and_a_biased_imu_read_as_specified() {
    let mut plant = seated();
    let model = plant.model().clone();
    let faults = Faults {
        encoders: Some(Encoders { counts: 1 << 17, filter_hz: None }),
        imu: ImuFault { noise_deg: 0.0, gyro_noise_deg_s: 0.0, bias_deg: 1.0 },
        ..Faults::default()
    };
    let mut path = path_of(&plant, faults);
    let f = read(&mut path, &mut plant);
    let quantum = std::f64::consts::TAU / f64::from(1u32 << 17);
    for j in 6..18 {
        let counts = f.q[j] / quantum;
        assert!((counts - counts.round()).abs() < 1e-6, "joint {j} reads a whole count");
        assert!((f.q[j] - plant.q()[j]).abs() <= 0.5 * quantum + 1e-15, "joint {j} within half a count");
        assert_eq!(f.qdot[j], 0.0, "the first difference of a seated start");
    }
    assert_eq!(f.q[3], plant.q()[3], "no bias on yaw");
    for k in [4, 5] {
        assert!((f.q[k] - plant.q()[k] - 1f64.to_radians()).abs() < 1e-15, "1 deg bias on coordinate {k}");
    }
    // The estimator puts the base where the read angles hold the anchored feet.
    let mut data = exo_dynamics::Data::new(&model);
    let anchors = plant.anchors();
    let mut err = 0.0f64;
    for (name, anchor) in [("r_sole", anchors.right_foot.translation), ("l_sole", anchors.left_foot.translation)] {
        let id = model.frame_id(name).expect("sole");
        let p = exo_dynamics::frame_placement(&model, &mut data, &f.q, id).expect("placement").translation;
        err = err.max((p - anchor).norm());
    }
    // Both feet cannot sit exactly at their anchors under a tilted base: the mean is kept.
    let moved = (0..3).map(|k| (f.q[k] - plant.q()[k]).abs()).fold(0.0, f64::max);
    assert!(moved > 1e-3, "a 1 deg tilt moves the estimated base ({moved} m)");
    assert!(err < 0.01, "the feet within {err} m of their anchors");
}

#[test]
fn latency_delivers_the_previous_frame_stamped_then() {
    let mut plant = seated();
    let mut path = path_of(&plant, Faults { latency_ticks: 1, ..Faults::default() });
    let first = read(&mut path, &mut plant);
    plant.step(&exo_sim::plants::Inputs::new(&[0.0; 12], &[0.0; 3])).expect("step");
    let second = read(&mut path, &mut plant);
    assert_eq!(second, first, "one tick late");
    plant.step(&exo_sim::plants::Inputs::new(&[0.0; 12], &[0.0; 3])).expect("step");
    let third = read(&mut path, &mut plant);
    assert!((third.stamp - 1e-3).abs() < 1e-15 && third.q != first.q);
}

#[test]
fn a_noisy_run_repeats_to_the_bit_and_the_seed_matters() {
    let noisy = |seed| Faults {
        encoders: Some(Encoders { counts: 1 << 17, filter_hz: Some(200.0) }),
        imu: ImuFault { noise_deg: 0.05, gyro_noise_deg_s: 0.2, bias_deg: 0.0 },
        torque_ripple: Some(Ripple { amplitude: 0.05, hz: 50.0 }),
        seed,
        ..Faults::default()
    };
    let (a, b, c) = (run(noisy(7), 0.3), run(noisy(7), 0.3), run(noisy(8), 0.3));
    assert_eq!(format!("{:?}", a.samples), format!("{:?}", b.samples));
    assert_ne!(format!("{:?}", a.samples), format!("{:?}", c.samples));
    // The ripple: the delivered torque is within 5 % of the command.
    for s in &a.samples {
        for (ua, u) in s.u_applied.iter().zip(&s.u) {
            assert!((ua - u).abs() <= 0.05 * u.abs() + 1e-12);
        }
    }
}

#[test]
fn a_foot_dropout_is_refused_for_its_window_and_the_run_goes_on() {
    let r = run(
        Faults { foot: Some(Faults::parse_foot("right:dropout@0.1+0.02").expect("fault")), ..Faults::default() },
        0.3,
    );
    let faulted: Vec<f64> = r.samples.iter().filter(|s| s.fault).map(|s| s.t).collect();
    // The frames read at t in [0.1, 0.12) hold NaN: 20 ticks, each given the safe command.
    assert_eq!(faulted.len(), 20, "{faulted:?}");
    assert!(faulted.iter().all(|t| (0.1..=0.121).contains(t)), "{faulted:?}");
    assert!(r.first_fault.as_deref().is_some_and(|f| f.starts_with("at t = 0.100 s") && f.contains("foot_forces")));
    assert!(r.samples.iter().filter(|s| s.fault).all(|s| s.fallback == exo_control::controller::Fallback::Hold));
    assert!(r.stopped.is_none());
}

#[test]
fn a_dead_foot_while_sitting_degrades_the_guard_and_the_user_still_stands() {
    let scenario = Scenario {
        faults: Faults { foot: Some(Faults::parse_foot("right:stuck").expect("fault")), ..Faults::default() },
        ..Scenario::default()
    };
    let mut settings = RunSettings::default();
    settings.plant.substeps = 1;
    let r = simulate(&root(), &scenario, &settings, &mut |_| {}).expect("run");
    let model = exo_dynamics::Model::from_urdf_file(
        root().join("assets/urdf/exo_nominal.urdf"),
        exo_dynamics::urdf::Base::Floating,
    )
    .expect("model");
    let s = exo_sim::metrics::summarize(&r, &root(), &model).expect("summary");
    // Found after the watchdog's 5 ticks, then reported every tick while the foot reads nothing.
    assert!(
        s.first_fault.as_deref().is_some_and(|f| f.starts_with("at t = 0.005 s") && f.contains("foot check")),
        "{s:?}"
    );
    assert!(s.qp.sensor_faults > 1000);
    assert_eq!(s.qp.holds, 0, "the state feedback never stopped");
    assert!(s.success, "{:?}", s.failures);
}

#[test]
fn a_fault_set_by_key_is_the_options_parse_in_either_spelling() {
    let pairs = [
        ("encoders", "131072:200"),
        ("imu-noise", "0.05:0.1"),
        ("imu_bias", "1"),
        ("latency", "2"),
        ("foot_fault", "right:dropout@0.5+0.03"),
        ("torque-ripple", "0.05@60"),
        ("seed", "7"),
    ];
    let mut f = Faults::default();
    for (key, text) in pairs {
        f.set(key, text).expect(key);
    }
    let expected = Faults {
        encoders: Some(Faults::parse_encoders("131072:200").unwrap()),
        imu: ImuFault { noise_deg: 0.05, gyro_noise_deg_s: 0.1, bias_deg: 1.0 },
        latency_ticks: 2,
        foot: Some(Faults::parse_foot("right:dropout@0.5+0.03").unwrap()),
        torque_ripple: Some(Ripple { amplitude: 0.05, hz: 60.0 }),
        seed: 7,
    };
    assert_eq!(f, expected);
    let mut g = Faults::default();
    g.set("fault-seed", "7").unwrap();
    assert_eq!(g.seed, 7);
    // a bad value names the option, an unknown key lists the known ones; nothing is set
    let err = g.set("latency", "-1").unwrap_err().to_string();
    assert!(err.contains("--latency"), "{err}");
    assert!(g.set("seed", "1.5").unwrap_err().to_string().contains("--fault-seed"));
    let err = g.set("gremlins", "1").unwrap_err().to_string();
    assert!(err.contains("unknown key \"gremlins\"") && err.contains("torque_ripple"), "{err}");
    assert_eq!(g, Faults { seed: 7, ..Faults::default() });
}
