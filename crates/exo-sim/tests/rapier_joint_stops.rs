//! The rapier plant's joints stop at the model's limits (the device's hardware bounds) with
//! [`RapierSettings::joint_stops`], and pass them without: a knee driven by a constant torque
//! in free flight.

mod rapier_common;

use exo_dynamics::Data;
use exo_sim::plants::rapier::RapierSettings;
use exo_sim::plants::Inputs;
use rapier_common::{model, plant};

/// The left knee's `q` index.
const KNEE: usize = 9;

/// The knee's angle after 0.5 s of +-40 N m on it alone, in free flight from standing.
fn knee_after_push(joint_stops: bool, torque: f64) -> f64 {
    let model = model();
    let mut data = Data::new(&model);
    let mut q = exo_sim::model_summary::standing_configuration(&model, &mut data).unwrap();
    q[2] += 5.0; // far above the ground
    let mut u = [0.0; 12];
    u[KNEE - 6] = torque;
    let inputs = Inputs::new(&u, &[0.0; 3]);
    let settings = RapierSettings { gravity: Some([0.0; 3]), joint_stops, ..Default::default() };
    let mut rapier = plant(&model, settings);
    rapier.set_state(&q, &[0.0; 18], 0.0).unwrap();
    for _ in 0..500 {
        rapier.step(&inputs).unwrap();
    }
    rapier.q()[KNEE]
}

#[test]
fn a_driven_joint_stops_at_its_limit() {
    let limits = *model().limits(KNEE).unwrap();
    for (torque, bound) in [(40.0, limits.upper), (-40.0, limits.lower)] {
        let stopped = knee_after_push(true, torque);
        let free = knee_after_push(false, torque);
        println!("{torque} N m: knee {stopped:.5} rad with stops, {free:.3} without, bound {bound:.5}");
        // Held at the stop (rapier's limit is a soft constraint: a few mrad past it under load).
        assert!((stopped - bound).abs() < 5e-3, "{stopped} vs the bound {bound}");
        // Without stops the same push carries it far past.
        assert!((free - bound) * torque.signum() > 0.5, "{free} vs the bound {bound}");
    }
}
