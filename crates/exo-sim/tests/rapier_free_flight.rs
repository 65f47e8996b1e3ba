//! In free flight (no contact, zero gravity) under constant joint torques the rapier plant
//! follows the ideal plant: this checks the coordinate maps both ways (base pose and rates,
//! the free root's centre-of-mass velocity) and the joint torques as opposite body torques.
//! rapier's integrator is first order, so the difference shrinks with the engine step.

mod rapier_common;

use exo_dynamics::Data;
use exo_sim::plants::ideal::{IdealPlant, PlantSettings};
use exo_sim::plants::rapier::RapierSettings;
use exo_sim::plants::{ContactSet, Inputs};
use rapier_common::{max_diff, model, plant};

#[test]
fn free_flight_follows_the_ideal_plant() {
    let model = model();
    let mut data = Data::new(&model);
    let mut q = exo_sim::model_summary::standing_configuration(&model, &mut data).unwrap();
    q[2] += 5.0; // far above the ground
    let mut v = [0.0; 18];
    v[3..6].copy_from_slice(&[0.3, -0.2, 0.4]);
    for (k, x) in v.iter_mut().enumerate().skip(6) {
        *x = 0.5 * (0.7 * k as f64).sin();
    }
    let u: Vec<f64> = (0..12).map(|k| (1.3 * k as f64).cos()).collect();
    let inputs = Inputs::new(&u, &[0.0; 3]);
    let ticks = 300;

    let mut ideal =
        IdealPlant::new(model.clone(), PlantSettings { gravity: Some([0.0; 3]), ..Default::default() }).unwrap();
    ideal.set_state(&q, &v, 0.0).unwrap();
    ideal.set_contacts(ContactSet::None).unwrap();
    for _ in 0..ticks {
        ideal.step(&inputs).unwrap();
    }

    let mut errors = Vec::new();
    for solver_iterations in [4, 8] {
        // Without rapier's joint stops: the ideal plant has none, and the brisk motion passes
        // some joints' limits (tests/rapier_joint_stops.rs checks the stops).
        let settings = RapierSettings {
            gravity: Some([0.0; 3]),
            substeps: 1,
            solver_iterations,
            joint_stops: false,
            ..Default::default()
        };
        let mut rapier = plant(&model, settings);
        rapier.set_state(&q, &v, 0.0).unwrap();
        for _ in 0..ticks {
            let report = rapier.step(&inputs).unwrap();
            assert_eq!(report.touching, Default::default());
        }
        let (eq, ev) = (max_diff(rapier.q(), ideal.q()), max_diff(rapier.v(), ideal.v()));
        println!(
            "engine step {:.3e} s: |q - q_ideal| {eq:.2e}, |v - v_ideal| {ev:.2e} after 0.3 s",
            1e-3 / solver_iterations as f64
        );
        errors.push((eq, ev));
    }
    // First order: measured 2.1e-3 rad and 8.5e-3 rad/s at 0.25 ms.
    assert!(errors[0].0 < 4e-3 && errors[0].1 < 1.5e-2, "{errors:?}");
    for k in 0..2 {
        let (coarse, fine) = ([errors[0].0, errors[0].1][k], [errors[1].0, errors[1].1][k]);
        let ratio = coarse / fine;
        assert!((1.7..2.3).contains(&ratio), "halving the step divides the error by {ratio}, not 2");
    }
}
