//! Bad input is a typed error, never a panic, and leaves the plant's state as it was.

mod plant_common;

use exo_sim::plants::{BuildError, ContactSet, Inputs, PlantError};

use exo_sim::plants::ideal::{IdealPlant, PlantSettings};
use plant_common::{nominal, standing, NOMINAL};

fn standing_plant() -> IdealPlant {
    let mut p = nominal(PlantSettings::default());
    let q = standing(p.model());
    p.set_state(&q, &[0.0; 18], 0.0).unwrap();
    p.set_contacts(ContactSet::Standing).unwrap();
    p
}

#[test]
fn bad_inputs_are_typed_errors_and_change_nothing() {
    let mut p = standing_plant();
    let (u, zeta) = ([0.0; 12], [0.0; 3]);
    p.step(&Inputs::new(&u, &zeta)).unwrap();
    let (q, v, t) = (p.q().to_vec(), p.v().to_vec(), p.t());

    let mut nan_u = u;
    nan_u[7] = f64::NAN;
    let e = p.step(&Inputs::new(&nan_u, &zeta)).unwrap_err();
    assert_eq!(e, PlantError::NonFinite { arg: "u", index: 7 });
    let inf_zeta = [0.0, f64::INFINITY, 0.0];
    assert_eq!(p.step(&Inputs::new(&u, &inf_zeta)).unwrap_err(), PlantError::NonFinite { arg: "zeta", index: 1 });
    let extra = [f64::NEG_INFINITY; 12];
    let e = p.step(&Inputs::new(&u, &zeta).with_joint_torque(&extra)).unwrap_err();
    assert_eq!(e, PlantError::NonFinite { arg: "joint_torque", index: 0 });

    assert_eq!(
        p.step(&Inputs::new(&u[..11], &zeta)).unwrap_err(),
        PlantError::Length { arg: "u", expected: 12, got: 11 }
    );
    assert_eq!(
        p.step(&Inputs::new(&u, &[0.0; 4])).unwrap_err(),
        PlantError::Length { arg: "zeta", expected: 3, got: 4 }
    );
    let e = p.evaluate(&Inputs::new(&u, &zeta).with_joint_torque(&[0.0; 18])).unwrap_err();
    assert_eq!(e, PlantError::Length { arg: "joint_torque", expected: 12, got: 18 });
    for d in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(p.advance(&Inputs::new(&u, &zeta), d), Err(PlantError::Argument { arg: "duration", .. })));
    }

    assert_eq!(p.set_state(&q[..17], &v, t).unwrap_err(), PlantError::Length { arg: "q", expected: 18, got: 17 });
    let mut nan_v = v.clone();
    nan_v[3] = f64::NAN;
    assert_eq!(p.set_state(&q, &nan_v, t).unwrap_err(), PlantError::NonFinite { arg: "v", index: 3 });
    assert!(matches!(p.set_state(&q, &v, f64::NAN), Err(PlantError::Argument { arg: "t", .. })));

    // Nothing changed, and the plant still steps.
    assert_eq!((p.q(), p.v(), p.t()), (&q[..], &v[..], t));
    p.step(&Inputs::new(&u, &zeta)).unwrap();
    // Errors display as sentences naming the input.
    let msg = PlantError::NonFinite { arg: "u", index: 7 }.to_string();
    assert!(msg.contains("`u`") && msg.contains("index 7"), "{msg}");
}

#[test]
fn a_singular_mass_matrix_is_a_typed_error() {
    // A massless right foot (exo and user parts): the Henke joint moves no mass, D is
    // singular, the free plant's dynamics are undefined.
    let text = std::fs::read_to_string(NOMINAL).unwrap();
    let massless = massless_link(&massless_link(&text, "r_foot"), "user_r_foot");
    let model = exo_dynamics::Model::from_urdf_str(&massless, exo_dynamics::urdf::Base::Floating).unwrap();
    let mut p = IdealPlant::new(model, PlantSettings::default()).unwrap();
    let q = standing(p.model());
    p.set_state(&q, &[0.0; 18], 0.0).unwrap();
    let (u, zeta) = ([0.0; 12], [0.0; 3]);
    let e = p.step(&Inputs::new(&u, &zeta)).unwrap_err();
    assert!(matches!(e, PlantError::Singular { .. }), "{e:?}");
    assert!(e.to_string().contains("mass matrix"), "{e}");
    assert_eq!(p.t(), 0.0);
}

/// `text` with the mass of link `name` set to 0.
fn massless_link(text: &str, name: &str) -> String {
    let start = text.find(&format!("<link name=\"{name}\">")).expect("link");
    let mass = start + text[start..].find("<mass value=\"").unwrap();
    let end = mass + text[mass..].find("/>").unwrap();
    format!("{}<mass value=\"0.0\"{}", &text[..mass], &text[end..])
}

#[test]
fn divergence_is_a_typed_error() {
    // A huge torque blows the state up; the step that produces non-finite numbers fails.
    let mut p = standing_plant();
    let u = [1e300; 12];
    let zeta = [0.0; 3];
    let r = (0..100).map(|_| p.step(&Inputs::new(&u, &zeta))).find(|r| r.is_err());
    assert!(matches!(r, Some(Err(PlantError::Diverged { .. } | PlantError::Singular { .. }))), "{r:?}");
    assert!(p.q().iter().all(|x| x.is_finite()));
}

#[test]
fn bad_models_and_settings_are_build_errors() {
    let text = std::fs::read_to_string(NOMINAL).unwrap();
    let renamed = text.replace("sitting_point", "seat_point");
    let model = exo_dynamics::Model::from_urdf_str(&renamed, exo_dynamics::urdf::Base::Floating).unwrap();
    assert!(matches!(IdealPlant::new(model, PlantSettings::default()), Err(BuildError::MissingFrame("sitting_point"))));
    let fixed = exo_dynamics::Model::from_urdf_file(NOMINAL, exo_dynamics::urdf::Base::Fixed).unwrap();
    assert!(matches!(IdealPlant::new(fixed, PlantSettings::default()), Err(BuildError::Model(_))));
    assert!(matches!(IdealPlant::from_urdf("/no/such.urdf", PlantSettings::default()), Err(BuildError::Urdf(_))));
    for s in [
        PlantSettings { dt: 0.0, ..PlantSettings::default() },
        PlantSettings { substeps: 0, ..PlantSettings::default() },
        PlantSettings { baumgarte_omega: Some(1e4), ..PlantSettings::default() },
        PlantSettings { gravity: Some([0.0, f64::NAN, 0.0]), ..PlantSettings::default() },
        PlantSettings { event_time_tolerance: -1.0, ..PlantSettings::default() },
        PlantSettings {
            friction: Some(exo_control::plan::Friction {
                gamma_feet_m: -0.01,
                ..exo_sim::plants::ideal::DEFAULT_FRICTION
            }),
            ..PlantSettings::default()
        },
    ] {
        let e = IdealPlant::from_urdf(NOMINAL, s).unwrap_err();
        assert!(matches!(e, BuildError::Setting { .. }), "{e:?}");
    }
}
