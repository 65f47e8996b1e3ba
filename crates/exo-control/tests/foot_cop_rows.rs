//! The QP's foot CoP rows (contact_rows): at a wrench, a foot's four rows divided by its normal
//! force are the signed distances of its own centre of pressure past the four edges of its
//! shrunk sole, the CoP computed here independently from the sole's placement; flat and tilted
//! feet. And the sole rectangle is the model's corner frames.
#![cfg(feature = "std")]

use std::path::{Path, PathBuf};

use exo_control::contact::Contact;
use exo_control::controller::contact_rows::{ContactRows, HalfPlanes};
use exo_control::controller::{ContactElimination, ControlError, SoleRectangle};
use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_placement, Data, Model};
use nalgebra::Vector3;

fn model() -> Model {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/urdf/exo_nominal.urdf");
    Model::from_urdf_file(p, Base::Floating).expect("model")
}

/// A tiny deterministic generator (xorshift), values in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

#[test]
fn the_sole_is_the_corner_frames_and_a_bad_margin_is_named() {
    let m = model();
    let r = SoleRectangle::from_model(&m, Contact::RightFoot).expect("right sole");
    // assets/urdf/limits.json: a 0.26 m x 0.13 m sole centred on the sole frame.
    assert!((r.x[1] - r.x[0] - 0.26).abs() < 1e-9 && (r.y[1] - r.y[0] - 0.13).abs() < 1e-9, "{r:?}");
    assert!((r.x[0] + r.x[1]).abs() < 1e-9 && (r.y[0] + r.y[1]).abs() < 1e-9, "{r:?}");
    let s = r.shrunk(0.01, "foot_cop_margin_m").expect("1 cm");
    assert!((s.x[1] - 0.12).abs() < 1e-9 && (s.y[0] + 0.055).abs() < 1e-9);
    for bad in [-0.01, 0.07, f64::NAN] {
        assert!(matches!(
            r.shrunk(bad, "foot_cop_margin_m"),
            Err(ControlError::BadSetting { field: "foot_cop_margin_m" })
        ));
    }
    assert!(SoleRectangle::from_model(&m, Contact::Chair).is_err());
    assert_eq!(s.outside([0.0, 0.0]), 0.0);
    assert!((s.outside([-0.15, 0.0]) - 0.03).abs() < 1e-12);
}

#[test]
fn cop_rows_are_the_signed_distances_past_the_sole_edges() {
    let m = model();
    let mut data = Data::new(&m);
    let margin = 0.01;
    let soles = [Contact::RightFoot, Contact::LeftFoot]
        .map(|f| SoleRectangle::from_model(&m, f).and_then(|s| s.shrunk(margin, "m")).expect("sole"));
    let polygon = HalfPlanes::from_polygon(&[[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]).expect("box");
    let mut elim = ContactElimination::new(&m, &[Contact::RightFoot, Contact::LeftFoot, Contact::Chair]).expect("elim");
    let mut rows = ContactRows::new(&elim, 0.9, 0.5, 0.03, soles, polygon).expect("rows");
    let sole_ids = [m.frame_id("r_sole").expect("r_sole"), m.frame_id("l_sole").expect("l_sole")];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut checked = 0;
    for trial in 0..200 {
        // Joint angles within +-0.3 rad (feet tilted up to a few tenths of a radian) and a base
        // pose; the first trial with every joint at zero (flat soles).
        let mut q = [0.0; 18];
        if trial > 0 {
            for (k, v) in q.iter_mut().enumerate().skip(3) {
                *v = 0.3 * rng.next() * if k < 6 { 0.5 } else { 1.0 };
            }
        }
        q[2] = 0.9;
        elim.update(&m, &q, &[0.0; 18]).expect("terms");
        rows.update(&elim);
        let mut gamma = [0.0; 15];
        for v in gamma.iter_mut() {
            *v = 40.0 * rng.next();
        }
        for k in 0..2 {
            gamma[6 * k + 2] = 200.0 + 100.0 * rng.next(); // loaded
        }
        let s = rows.gamma_coefficients();
        for (k, id) in sole_ids.iter().enumerate() {
            let pose = frame_placement(&m, &mut data, &q, *id).expect("placement");
            let rt = pose.rotation.transpose();
            let f = rt * Vector3::new(gamma[6 * k], gamma[6 * k + 1], gamma[6 * k + 2]);
            let mo = rt * Vector3::new(gamma[6 * k + 3], gamma[6 * k + 4], gamma[6 * k + 5]);
            let cop = [-mo.y / f.z, mo.x / f.z];
            let sole = soles[k];
            let expected = [cop[0] - sole.x[1], sole.x[0] - cop[0], cop[1] - sole.y[1], sole.y[0] - cop[1]];
            for (i, e) in expected.iter().enumerate() {
                let r = rows.cop_start() + 4 * k + i;
                let value: f64 = (0..15).map(|c| s[(r, c)] * gamma[c]).sum();
                assert!((value / f.z - e).abs() < 1e-12, "trial {trial}, foot {k}, row {i}: {} vs {e}", value / f.z);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 200 * 2 * 4);
    assert_eq!(rows.zmp_start(), rows.cop_start() + 8);
}
