//! A sampled user's model: its mass is the user's plus the exo's, and it scales sensibly.

use exo_dynamics::{center_of_mass, crba, Data, EXO_JOINT_ORDER};
use exo_model::{generate_urdf, user_model, Parameters, UserSpec};

/// Each link mass is printed to 12 significant digits (at most 5e-13 of it off), so the
/// total is off by at most 5e-13 of ~170 kg: 1e-10 kg bounds it.
const MASS_TOL: f64 = 1e-10;

fn user(mass_kg: f64, height_m: f64) -> UserSpec {
    UserSpec { mass_kg, height_m }
}

#[test]
fn total_mass_is_the_users_plus_the_exos() {
    let p = Parameters::bundled().unwrap();
    assert_eq!(p.exo_mass_kg(), 74.4);
    for u in [user(62.0, 1.58), user(88.0, 1.88), user(50.0, 1.90), user(90.0, 1.55)] {
        let model = user_model(&p, &u).unwrap();
        assert!((model.total_mass() - (u.mass_kg + 74.4)).abs() < MASS_TOL, "{u:?}: {}", model.total_mass());
        assert!(model.has_floating_base());
        assert_eq!(model.nq(), 18);
        model.check_joint_order(&EXO_JOINT_ORDER).unwrap();
        for frame in ["l_sole", "r_sole", "sitting_point", "torso_top", "imu", "r_sole_rr"] {
            assert!(model.frame_id(frame).is_some(), "{frame}");
        }
    }
}

/// At a fixed height only the user segments' masses change with the user's mass, each in
/// proportion: the mass matrix at any q is affine in the mass.
#[test]
fn the_mass_matrix_is_affine_in_the_users_mass() {
    let p = Parameters::bundled().unwrap();
    let q: Vec<f64> = (0..18).map(|i| 0.1 * ((i * 7 % 11) as f64 - 5.0) / 5.0).collect();
    let d = |mass| {
        let model = user_model(&p, &user(mass, 1.72)).unwrap();
        let mut data = Data::new(&model);
        crba(&model, &mut data, &q).unwrap().clone()
    };
    let (d50, d65, d80) = (d(50.0), d(65.0), d(80.0));
    let step = &d65 - &d50;
    let scale = d80.amax();
    // 12 printed digits: each entry within ~1e-11 of its scale.
    assert!((&d80 - &d65 - &step).amax() < 1e-9 * scale, "{}", (&d80 - &d65 - &step).amax());
    assert!(step.amax() > 1e-3 * scale, "the user's mass shows in D");
}

/// The standing CoM (q = 0) is over the soles and 0.5-0.6 H above them for every sampled size;
/// a taller user's legs, so its pelvis and CoM, are higher.
#[test]
fn the_standing_com_scales_with_the_height() {
    let p = Parameters::bundled().unwrap();
    let q0 = [0.0; 18];
    let mut previous = 0.0;
    for h in [1.55, 1.70, 1.90] {
        let model = user_model(&p, &user(70.0, h)).unwrap();
        let mut data = Data::new(&model);
        let com = center_of_mass(&model, &mut data, &q0).unwrap();
        let sole = exo_dynamics::frame_placement(&model, &mut data, &q0, model.frame_id("l_sole").unwrap()).unwrap();
        let above = com[2] - sole.translation[2];
        assert!((0.5 * h..0.6 * h).contains(&above), "H {h}: CoM {above} m above the soles");
        let ahead = com[0] - sole.translation[0];
        assert!(ahead.abs() < 0.13, "H {h}: CoM {ahead} m from the sole centre");
        assert!(above > previous);
        previous = above;
    }
}

#[test]
fn a_sampled_urdf_names_its_user() {
    let p = Parameters::bundled().unwrap();
    let text = generate_urdf(&p, &user(62.5, 1.581)).unwrap();
    assert!(text.contains("<robot name=\"exo_sampled\">"));
    assert!(text.contains("<!-- Atalante-class exo + Sampled user (62.5 kg, 1.581 m)."));
}

#[test]
fn implausible_users_are_refused_naming_the_field() {
    let p = Parameters::bundled().unwrap();
    for (u, field) in [
        (user(f64::NAN, 1.7), "mass_kg"),
        (user(-60.0, 1.7), "mass_kg"),
        (user(70.0, 3.0), "height_m"),
        (user(70.0, f64::INFINITY), "height_m"),
        (user(70.0, 0.5), "height_m"),
    ] {
        let err = user_model(&p, &u).unwrap_err().to_string();
        assert!(err.contains(field), "{u:?}: {err}");
        assert!(generate_urdf(&p, &u).is_err());
    }
}
