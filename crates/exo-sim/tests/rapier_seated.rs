//! Seated on the rapier plant: the first knot of the chair-to-stand motion (seated at rest)
//! on a seat at the motion's chair height, the joints held by a PD around the pose with the
//! ideal plant's holding torques (sitting domain) as feed-forward. Seat and feet carry the
//! weight together, the seat force is positive and close to the ideal plant's.

mod rapier_common;

use exo_sim::plants::{ContactSet, Inputs};

use exo_sim::plants::ideal::{IdealPlant, PlantSettings};
use exo_sim::plants::rapier::RapierSettings;
use rapier_common::{holding_torques, max_diff, model, plant, seated_knot, Pd};

#[test]
fn seated_pose_rests_on_seat_and_feet() {
    let model = model();
    let (q0, chair_height) = seated_knot();
    let (u_ff, residual) = holding_torques(&model, &q0, ContactSet::Sitting);
    assert!(residual < 1e-9, "no holding torques: residual {residual}");
    let mut ideal = IdealPlant::new(model.clone(), PlantSettings::default()).unwrap();
    ideal.set_state(&q0, &[0.0; 18], 0.0).unwrap();
    ideal.set_contacts(ContactSet::Sitting).unwrap();
    let ideal_seat = ideal.evaluate(&Inputs::new(&u_ff, &[0.0; 3])).unwrap().wrenches.chair_fz();

    let settings = RapierSettings { chair_height, ..RapierSettings::default() };
    let mut plant = plant(&model, settings);
    plant.set_state(&q0, &[0.0; 18], 0.0).unwrap();
    let pd = Pd::new(&q0, u_ff, 1000.0, 20.0);
    let mut drift: f64 = 0.0;
    for _ in 0..500 {
        let u = pd.torques(plant.q(), plant.v());
        let report = plant.step(&Inputs::new(&u, &[0.0; 3])).unwrap();
        assert!(report.touching.seat && report.touching.right_foot && report.touching.left_foot);
        drift = drift.max(max_diff(&plant.q()[..3], &q0[..3]));
    }
    let s = plant.read_sensors().unwrap();
    let feet: f64 = s.feet.right.iter().chain(&s.feet.left).sum();
    let seat = s.seat_force.expect("the seat touches");
    let weight = model.total_mass() * 9.81;
    println!(
        "seat {seat:.1} N (ideal plant {ideal_seat:.1} N), feet {feet:.1} N, sum {:.2} N, weight {weight:.2} N; \
         base drift {drift:.2e} m; penetration {:.2e} m; seat slip {:.2e} m",
        seat + feet,
        plant.penetration(),
        plant.slip_distance()[2]
    );
    assert!(seat > 0.0);
    assert!((seat + feet - weight).abs() < 0.01 * weight, "seat + feet = {} N", seat + feet);
    assert!((seat - ideal_seat).abs() < 0.05 * ideal_seat, "seat {seat} N vs ideal {ideal_seat} N");
    assert!(drift < 2e-3, "the base moved {drift} m");
    assert!(plant.slip_distance()[2] < 1e-3);
}

#[test]
fn the_contact_preload_leaves_the_state_where_it_was_set() {
    let model = model();
    let (q0, chair_height) = seated_knot();
    let (u_ff, _) = holding_torques(&model, &q0, ContactSet::Sitting);
    let mut plant = plant(&model, RapierSettings { chair_height, ..RapierSettings::default() });
    plant.set_state(&q0, &[0.0; 18], 0.25).unwrap();
    plant.preload(&Inputs::new(&u_ff, &[0.0; 3]), 20).unwrap();
    assert_eq!((plant.q(), plant.v(), plant.t()), (&q0[..], &[0.0; 18][..], 0.25));
    assert_eq!(plant.slip_distance(), [0.0; 3]);
    // A bad input is refused before any engine step.
    assert!(plant.preload(&Inputs::new(&[f64::NAN; 12], &[0.0; 3]), 1).is_err());
    assert_eq!(plant.q(), &q0[..]);
}

/// A seated person whose right thigh is swung up (the sagittal hip at 2 rad/s of flexion, held
/// back to the pose by the PD) lifts the right foot off the ground while the seat carries them:
/// the loop's slip record counts the lift-off, as seated (the campaign's `fell` does not count
/// it: `exo_sim::outcome`).
#[test]
fn a_foot_raised_while_seated_is_a_seated_lift_off() {
    use exo_sim::plants::rapier::RapierLoop;
    use exo_sim::plants::LoopPlant;
    let model = model();
    let (q0, chair_height) = seated_knot();
    let (u_ff, _) = holding_torques(&model, &q0, ContactSet::Sitting);
    let mut plant = plant(&model, RapierSettings { chair_height, ..RapierSettings::default() });
    let mut v0 = [0.0; 18];
    v0[14] = -2.0; // the right sagittal hip (q index 14); flexion < 0
    plant.set_state(&q0, &v0, 0.0).unwrap();
    let mut looped = RapierLoop::new(plant, &model).unwrap();
    let pd = Pd::new(&q0, u_ff, 1000.0, 20.0);
    let mut seated_throughout = true;
    for _ in 0..300 {
        let out = looped.output().unwrap();
        let u = pd.torques(&out.q, &out.v);
        let end = looped.tick(&Inputs::new(&u, &[0.0; 3])).unwrap();
        seated_throughout &= end.contacts == ContactSet::Sitting;
    }
    let slip = looped.slip().expect("rapier's slip record");
    println!("{slip:?}");
    assert!(seated_throughout, "the seat carried them all along");
    assert!(slip.foot_lift_offs[0] >= 1, "the right foot lifted: {slip:?}");
    assert_eq!(slip.seated_lift_offs, slip.foot_lift_offs, "every lift-off while seated");
}
