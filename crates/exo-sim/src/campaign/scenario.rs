//! A drawn [`Case`] as a closed-loop run: the plant is the sampled user's own model (the
//! `assets/` generator's, [`exo_model`]), the controller is fitted as a clinic would fit it, by
//! the user's mass and height entered: the library's nearest Table 1 user.

use std::path::Path;

use exo_control::plan::Friction;

use super::Case;
use crate::closed_loop::RunSettings;
use crate::error::ScenarioError;
use crate::plants::ideal::DEFAULT_FRICTION;
use crate::plants::PlantKind;
use crate::robustness::STUDY_SUBSTEPS;
use crate::scenario::faults::{Encoders, Faults};
use crate::scenario::{Scenario, Spasticity, TorqueDeficiency, UserChoice, UserForce};

/// The library's users (Table 1): name, mass kg, height m.
pub const LIBRARY_USERS: [(&str, f64, f64); 4] =
    [("user1", 54.0, 1.62), ("user2", 68.0, 1.80), ("nominal", 73.0, 1.73), ("user3", 90.0, 1.80)];

/// The IMU's rate noise per degree of orientation noise, deg/s (the robustness study's
/// 0.05 deg with 0.2 deg/s).
pub const GYRO_NOISE_PER_DEG: f64 = 4.0;

/// The library user nearest to a user of `mass_kg` and `height_m`, each axis scaled by the
/// designed range's span (40 kg, 0.35 m).
pub fn nearest_user(mass_kg: f64, height_m: f64) -> &'static str {
    let d = |(_, m, h): &(&str, f64, f64)| ((mass_kg - m) / 40.0).powi(2) + ((height_m - h) / 0.35).powi(2);
    LIBRARY_USERS.iter().min_by(|a, b| d(a).total_cmp(&d(b))).map_or("nominal", |u| u.0)
}

/// The run of `case` on the plant model at `plant_urdf` (the case's user's, written by the
/// caller).
pub fn scenario(case: &Case, plant_urdf: &Path) -> Result<(Scenario, RunSettings), ScenarioError> {
    let mut faults = Faults { latency_ticks: case.latency_ticks, seed: case.seed, ..Faults::default() };
    faults.imu.noise_deg = case.imu_noise_deg;
    faults.imu.gyro_noise_deg_s = GYRO_NOISE_PER_DEG * case.imu_noise_deg;
    faults.imu.bias_deg = case.imu_bias_deg;
    if case.encoder_counts > 0 {
        faults.encoders = Some(Encoders { counts: case.encoder_counts, filter_hz: None });
    }
    let spasticity = (case.spasticity_nm > 0.0)
        .then(|| Spasticity::parse(&format!("{}:{}", case.spasticity_side, case.spasticity_nm)))
        .transpose()?;
    let torque_deficiency = (case.torque_deficiency > 0.0)
        .then(|| TorqueDeficiency::parse(&format!("{}:{}", case.deficient_motors, case.torque_deficiency)))
        .transpose()?;
    let scenario = Scenario {
        user: UserChoice::Path(plant_urdf.to_path_buf()),
        controller_user: Some(nearest_user(case.user_mass_kg, case.user_height_m).to_string()),
        chair_height: Some(case.chair_height_m),
        user_force: UserForce::Scaled(case.user_force_scale),
        spasticity,
        torque_deficiency,
        faults,
        ..Scenario::default()
    };
    let plant_kind = PlantKind::from_name(&case.plant).ok_or_else(|| ScenarioError::Option {
        option: "plant",
        value: case.plant.clone(),
        expected: "ideal or rapier",
    })?;
    let mut settings = RunSettings { plant_kind, ..RunSettings::default() };
    settings.plant.substeps = STUDY_SUBSTEPS;
    settings.plant.friction = plant_friction(case.mu_feet, case.mu_chair);
    Ok((scenario, settings))
}

/// The plant's friction of `mu_feet` and `mu_chair` (the controller keeps its motion's): neither
/// given, `None` (the motion's); one given, the other is the plants' default.
pub fn plant_friction(mu_feet: Option<f64>, mu_chair: Option<f64>) -> Option<Friction> {
    (mu_feet.is_some() || mu_chair.is_some()).then(|| Friction {
        mu_feet: mu_feet.unwrap_or(DEFAULT_FRICTION.mu_feet),
        mu_chair: mu_chair.unwrap_or(DEFAULT_FRICTION.mu_chair),
        ..DEFAULT_FRICTION
    })
}

/// The one `exo-sim stand` line that runs `case` again, bit for bit (every number printed to
/// round-trip exactly).
pub fn stand_command(case: &Case) -> String {
    let mut line = format!(
        "exo-sim stand --user-mass-kg {} --user-height-m {} --controller-user {} --chair-height {} --user-force {}",
        case.user_mass_kg,
        case.user_height_m,
        nearest_user(case.user_mass_kg, case.user_height_m),
        case.chair_height_m,
        case.user_force_scale
    );
    let mut add = |flag: &str, value: String| {
        line.push_str(&format!(" --{flag} {value}"));
    };
    if case.spasticity_nm > 0.0 {
        add("spasticity", format!("{}:{}", case.spasticity_side, case.spasticity_nm));
    }
    if case.torque_deficiency > 0.0 {
        add("torque-deficiency", format!("{}:{}", case.deficient_motors, case.torque_deficiency));
    }
    if case.imu_noise_deg > 0.0 {
        add("imu-noise", format!("{}:{}", case.imu_noise_deg, GYRO_NOISE_PER_DEG * case.imu_noise_deg));
    }
    if case.imu_bias_deg != 0.0 {
        add("imu-bias", case.imu_bias_deg.to_string());
    }
    if case.encoder_counts > 0 {
        add("encoders", case.encoder_counts.to_string());
    }
    if case.latency_ticks > 0 {
        add("latency", case.latency_ticks.to_string());
    }
    if let Some(mu) = case.mu_feet {
        add("mu-feet", mu.to_string());
    }
    if let Some(mu) = case.mu_chair {
        add("mu-chair", mu.to_string());
    }
    add("fault-seed", case.seed.to_string());
    add("substeps", STUDY_SUBSTEPS.to_string());
    add("plant", case.plant.clone());
    line
}
