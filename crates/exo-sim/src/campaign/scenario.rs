//! A drawn [`Case`] as a closed-loop run: the plant is the sampled user's own model (the
//! `assets/` generator's, [`exo_model`]), the controller is fitted as a clinic would fit it, by
//! the user's mass and height entered: the library's nearest Table 1 user.

use std::path::Path;

use exo_control::plan::Friction;
use exo_control::qp::QpBackend;
use exo_model::parameter_file::TableUser;
use exo_model::Parameters;

use super::Case;
use crate::closed_loop::RunSettings;
use crate::error::ScenarioError;
use crate::plants::ideal::DEFAULT_FRICTION;
use crate::plants::PlantKind;
use crate::robustness::STUDY_SUBSTEPS;
use crate::scenario::faults::{Encoders, Faults};
use crate::scenario::{Scenario, Spasticity, TorqueDeficiency, UserChoice, UserForce};

/// The IMU's rate noise per degree of orientation noise, deg/s (the robustness study's
/// 0.05 deg with 0.2 deg/s).
pub const GYRO_NOISE_PER_DEG: f64 = 4.0;

/// The controller's QP solver in a campaign: the embedded one, which the device's firmware runs
/// (crates/exo-control/src/embedded_qp; Clarabel, the std build's reference, agrees to 1e-6 on
/// the torques and gives the same robustness verdicts, benches/README.md).
pub const CAMPAIGN_QP_BACKEND: QpBackend = QpBackend::Embedded;

/// The library user nearest to a user of `mass_kg` and `height_m` among Table 1's users of the
/// model parameters (`exo_nominal` is the library's `nominal`), each axis scaled by the designed
/// range's span (40 kg, 0.35 m).
pub fn nearest_user(params: &Parameters, mass_kg: f64, height_m: f64) -> String {
    let d = |u: &TableUser| ((mass_kg - u.mass_kg) / 40.0).powi(2) + ((height_m - u.height_m) / 0.35).powi(2);
    let table = &params.file().users.table;
    let nearest = table.iter().min_by(|a, b| d(a).total_cmp(&d(b)));
    nearest.map_or("nominal", |u| u.stem.strip_prefix("exo_").unwrap_or(&u.stem)).to_string()
}

/// The `--spasticity` text of `case` (`None`: none).
fn spasticity(case: &Case) -> Option<String> {
    (case.spasticity_nm > 0.0).then(|| format!("{}:{}", case.spasticity_side, case.spasticity_nm))
}

/// The `--torque-deficiency` text of `case` (`None`: none).
fn deficiency(case: &Case) -> Option<String> {
    (case.torque_deficiency > 0.0).then(|| format!("{}:{}", case.deficient_motors, case.torque_deficiency))
}

/// The run of `case` on the plant model at `plant_urdf` (the case's user's, written by the
/// caller), the controller fitted to the nearest of `params`' Table 1 users.
pub fn scenario(params: &Parameters, case: &Case, plant_urdf: &Path) -> Result<(Scenario, RunSettings), ScenarioError> {
    let mut faults = Faults { latency_ticks: case.latency_ticks, seed: case.seed, ..Faults::default() };
    faults.imu.noise_deg = case.imu_noise_deg;
    faults.imu.gyro_noise_deg_s = GYRO_NOISE_PER_DEG * case.imu_noise_deg;
    faults.imu.bias_deg = case.imu_bias_deg;
    if case.encoder_counts > 0 {
        faults.encoders = Some(Encoders { counts: case.encoder_counts, filter_hz: None });
    }
    let spasticity = spasticity(case).map(|s| Spasticity::parse(&s)).transpose()?;
    let torque_deficiency = deficiency(case).map(|s| TorqueDeficiency::parse(&s)).transpose()?;
    let scenario = Scenario {
        user: UserChoice::Path(plant_urdf.to_path_buf()),
        controller_user: Some(nearest_user(params, case.user_mass_kg, case.user_height_m)),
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
    settings.controller.domain.backend = CAMPAIGN_QP_BACKEND;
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

/// The one `exo-sim stand` line that runs `case`, whose controller was fitted to
/// `controller_user`, again, bit for bit (every number printed to round-trip exactly).
pub fn stand_command(case: &Case, controller_user: &str) -> String {
    let mut line = format!(
        "exo-sim stand --user-mass-kg {} --user-height-m {} --controller-user {} --chair-height {} --user-force {}",
        case.user_mass_kg, case.user_height_m, controller_user, case.chair_height_m, case.user_force_scale
    );
    let mut add = |flag: &str, value: String| {
        line.push_str(&format!(" --{flag} {value}"));
    };
    if let Some(s) = spasticity(case) {
        add("spasticity", s);
    }
    if let Some(d) = deficiency(case) {
        add("torque-deficiency", d);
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
    add("qp-backend", CAMPAIGN_QP_BACKEND.name().to_string());
    line
}
