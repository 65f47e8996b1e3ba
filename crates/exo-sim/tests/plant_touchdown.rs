//! The ideal plant's touchdown on the seat: standing over a seat with the motors off, the
//! exo-system sinks; the instant the `sitting_point` reaches the seat's top is located inside
//! the step (to well within 1e-6 s), the plant switches to sitting there with the chair
//! anchored at the touched point, the impact stops the point (and takes energy, never adds
//! it), and the seat then carries load. No touchdown beside the seat or with the guard off.

mod plant_common;

use exo_dynamics::{frame_placement, frame_velocity, Data};
use exo_sim::plants::ideal::{IdealPlant, PlantSettings};
use exo_sim::plants::{ContactSet, Inputs, Seat};
use nalgebra::Vector3;
use plant_common::{energy, nominal, seated};

/// The sitting point's world position and velocity.
fn sitting_point(p: &IdealPlant) -> (Vector3<f64>, Vector3<f64>) {
    let (model, mut data) = (p.model(), Data::new(p.model()));
    let id = model.frame_id("sitting_point").expect("sitting_point");
    let x = frame_placement(model, &mut data, p.q(), id).expect("placement");
    let v = frame_velocity(model, &mut data, p.q(), p.v(), id).expect("velocity");
    (x.translation, Vector3::new(v[0], v[1], v[2]))
}

/// Kinetic plus potential energy, J.
fn total_energy(p: &IdealPlant) -> f64 {
    let (k, u) = energy(p);
    k + u
}

/// The seated posture standing on its feet only, the seat's top `drop` m below the sitting
/// point and its front edge `ahead` m in front of it.
fn over_seat(drop: f64, ahead: f64, settings: PlantSettings) -> (IdealPlant, Seat) {
    let mut p = nominal(settings);
    let q = seated(p.model());
    p.set_state(&q, &[0.0; 18], 0.0).unwrap();
    p.set_contacts(ContactSet::Standing).unwrap();
    let (x, _) = sitting_point(&p);
    let seat = Seat { top_z: x.z - drop, front_x: x.x + ahead };
    p.set_seat(Some(seat)).unwrap();
    (p, seat)
}

#[test]
fn sinking_onto_the_seat_touches_down_where_and_when_the_point_reaches_it() {
    let (mut p, seat) = over_seat(0.01, 0.2, PlantSettings::default());
    let (u, zeta) = ([0.0; 12], [0.0; 3]);
    let mut event = None;
    for _ in 0..1000 {
        let before = p.clone();
        let r = p.step(&Inputs::new(&u, &zeta)).unwrap();
        if let Some(t) = r.touchdown {
            event = Some((t, before));
            break;
        }
        assert_eq!(r.contacts, ContactSet::Standing);
    }
    let (t, before) = event.expect("it touches down within 1 s");
    let t0 = before.t();
    let (x0, v0) = sitting_point(&before);
    println!("touchdown at t = {t:.9} s, the point at {:?} m/s before its step", v0);
    assert!(t > t0 && t < t0 + before.settings().dt, "inside the step: {t} in [{t0}, +1 ms]");
    assert!(x0.z > seat.top_z && v0.z < 0.0, "coming down onto it");
    assert_eq!(p.contacts(), ContactSet::Sitting);
    // Anchored where it touched: on the top, to the event's time tolerance times the speed.
    let anchor = p.anchors().chair;
    assert!((anchor.z - seat.top_z).abs() < 1e-6, "anchor {anchor:?}, top {}", seat.top_z);
    assert!(seat.is_over(&anchor));
    // An independent check with the standing dynamics and no seat (substeps of their own): the
    // point is above the top 1 us before the event and below it 1 us after.
    let gap_after = |dt: f64| {
        let mut q = before.clone();
        q.set_seat(None).unwrap();
        q.advance(&Inputs::new(&u, &zeta), dt).unwrap();
        sitting_point(&q).0.z - seat.top_z
    };
    let (before_gap, after_gap) = (gap_after(t - 1e-6 - t0), gap_after(t + 1e-6 - t0));
    println!("gap 1 us before {before_gap:e} m, 1 us after {after_gap:e} m");
    assert!(before_gap > 0.0 && after_gap < 0.0, "{before_gap} {after_gap}");
    // The plastic impact stops the point and takes energy; the seat then carries the person.
    let (_, v) = sitting_point(&p);
    assert!(v.norm() < 1e-3, "the point moves at {v:?} m/s after the step");
    assert!(
        total_energy(&p) < total_energy(&before),
        "{} J after, {} J before",
        total_energy(&p),
        total_energy(&before)
    );
    let w = p.last_evaluation().unwrap().wrenches;
    assert!(w.chair_fz() > 0.0, "the seat pushes: {} N", w.chair_fz());
    let r = p.step(&Inputs::new(&u, &zeta)).unwrap();
    assert!(r.touchdown.is_none() && r.lift_off.is_none() && r.contacts == ContactSet::Sitting);
}

#[test]
fn no_touchdown_beside_the_seat_or_with_the_guard_off() {
    let (u, zeta) = ([0.0; 12], [0.0; 3]);
    // The seat's front edge 5 cm behind the point: it sinks past the seat's top.
    let (mut beside, seat) = over_seat(0.01, -0.05, PlantSettings::default());
    let (mut off, _) = over_seat(0.01, 0.2, PlantSettings { chair_guard: false, ..PlantSettings::default() });
    for p in [&mut beside, &mut off] {
        for _ in 0..300 {
            let r = p.step(&Inputs::new(&u, &zeta)).unwrap();
            assert!(r.touchdown.is_none() && r.contacts == ContactSet::Standing);
        }
        assert!(sitting_point(p).0.z < seat.top_z - 0.01, "it sank below the top: {:?}", sitting_point(p).0);
    }
}
