//! One run of a campaign: its scenario's values, drawn from the config by the run's own seed,
//! so that any run is drawn again alone, in any order, on any machine.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::config::{Config, Dist, Draw, Key, Value};

/// Draws of one factor before a redraw counts as a failure (a truncated normal's window or the
/// BMI bound holds a share too small to reach).
const MAX_REDRAWS: usize = 100_000;

/// The values of one run (absent factors at the nominal scenario's).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// The run's index in the campaign.
    pub index: u64,
    /// Its seed: the draw of every value below and of the sensor noise.
    pub seed: u64,
    /// The user's mass, kg.
    pub user_mass_kg: f64,
    /// The user's height, m.
    pub user_height_m: f64,
    /// The chair's height, m.
    pub chair_height_m: f64,
    /// The user's force as a share of the plan's.
    pub user_force_scale: f64,
    /// Knee spasticity, N m (0: none).
    pub spasticity_nm: f64,
    /// Which knee.
    pub spasticity_side: String,
    /// The deficient motors' missing share (0: none).
    pub torque_deficiency: f64,
    /// Which motors.
    pub deficient_motors: String,
    /// IMU orientation noise, deg.
    pub imu_noise_deg: f64,
    /// IMU pitch and roll bias, deg.
    pub imu_bias_deg: f64,
    /// Encoder counts a turn (0: exact).
    pub encoder_counts: u32,
    /// Ticks of latency.
    pub latency_ticks: u32,
    /// The plant's foot friction (`None`: the motion's).
    pub mu_feet: Option<f64>,
    /// The plant's chair friction (`None`: the motion's).
    pub mu_chair: Option<f64>,
    /// The plant: `ideal` or `rapier`.
    pub plant: String,
}

/// Why a case could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("campaign run {index}: no {what} within its bound after {MAX_REDRAWS} draws")]
pub struct DrawError {
    /// The run.
    pub index: u64,
    /// What was redrawn.
    pub what: &'static str,
}

/// The seed of run `index` of a campaign seeded `seed` (SplitMix64 of the pair: neighbouring
/// runs get unrelated streams).
pub fn run_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(0x6A09_E667_F3BC_C909);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Case {
    /// The nominal scenario's values (chair 0.60 m, the nominal user, no faults, ideal plant).
    pub fn nominal(index: u64, seed: u64) -> Case {
        Case {
            index,
            seed,
            user_mass_kg: 73.0,
            user_height_m: 1.73,
            chair_height_m: 0.60,
            user_force_scale: 1.0,
            spasticity_nm: 0.0,
            spasticity_side: "right".into(),
            torque_deficiency: 0.0,
            deficient_motors: "right".into(),
            imu_noise_deg: 0.0,
            imu_bias_deg: 0.0,
            encoder_counts: 0,
            latency_ticks: 0,
            mu_feet: None,
            mu_chair: None,
            plant: "ideal".into(),
        }
    }

    /// Run `index` of the campaign of `config` seeded `seed`.
    pub fn draw(config: &Config, seed: u64, index: u64) -> Result<Case, DrawError> {
        let seed = run_seed(seed, index);
        let mut case = Case::nominal(index, seed);
        let fail = |what| DrawError { index, what };
        // Each factor draws from its own stream of the run's seed, so a factor added to a
        // config, or redrawn, leaves the others' values as they were.
        let stream = |key: Key| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(key as u64);
            rng
        };
        let (mut masses, mut heights) = (stream(Key::UserMassKg), stream(Key::UserHeightM));
        let mut user = None;
        for _ in 0..MAX_REDRAWS {
            let m = factor(config, Key::UserMassKg, &mut masses).map_err(|_| fail("user mass"))?;
            let h = factor(config, Key::UserHeightM, &mut heights).map_err(|_| fail("user height"))?;
            let (m, h) = (m.map_or(case.user_mass_kg, |v| number(&v)), h.map_or(case.user_height_m, |v| number(&v)));
            let bmi = m / (h * h);
            if (config.bmi.0..=config.bmi.1).contains(&bmi) {
                user = Some((m, h));
                break;
            }
        }
        (case.user_mass_kg, case.user_height_m) = user.ok_or_else(|| fail("user (mass, height) with its BMI"))?;
        for key in &Key::ALL[2..] {
            let Some(v) = factor(config, *key, &mut stream(*key)).map_err(|_| fail(key.name()))? else { continue };
            match (key, v) {
                (Key::ChairHeightM, v) => case.chair_height_m = number(&v),
                (Key::UserForceScale, v) => case.user_force_scale = number(&v),
                (Key::SpasticityNm, v) => case.spasticity_nm = number(&v),
                (Key::SpasticitySide, v) => case.spasticity_side = text(v),
                (Key::TorqueDeficiency, v) => case.torque_deficiency = number(&v),
                (Key::DeficientMotors, v) => case.deficient_motors = text(v),
                (Key::ImuNoiseDeg, v) => case.imu_noise_deg = number(&v),
                (Key::ImuBiasDeg, v) => case.imu_bias_deg = number(&v),
                (Key::EncoderCounts, v) => case.encoder_counts = number(&v) as u32,
                (Key::LatencyTicks, v) => case.latency_ticks = number(&v) as u32,
                (Key::MuFeet, v) => case.mu_feet = Some(number(&v)),
                (Key::MuChair, v) => case.mu_chair = Some(number(&v)),
                (Key::Plant, v) => case.plant = text(v),
                (Key::UserMassKg | Key::UserHeightM, _) => {}
            }
        }
        Ok(case)
    }
}

fn number(v: &Value) -> f64 {
    match v {
        Value::Number(x) => *x,
        Value::Text(_) => f64::NAN,
    }
}

fn text(v: Value) -> String {
    match v {
        Value::Text(s) => s,
        Value::Number(x) => x.to_string(),
    }
}

/// One factor's draw from its stream: `Ok(None)` where the config lacks it or its probability
/// left it off; `Err` where a truncated normal found no value in its window.
fn factor(config: &Config, key: Key, rng: &mut ChaCha8Rng) -> Result<Option<Value>, ()> {
    let on: f64 = rng.random();
    let Some(Draw { dist, probability }) = config.factors.get(&key) else { return Ok(None) };
    if on >= *probability {
        return Ok(None);
    }
    match dist {
        Dist::Uniform { min, max } => Ok(Some(Value::Number(min + (max - min) * rng.random::<f64>()))),
        Dist::Normal { mean, std, min, max } => {
            for _ in 0..MAX_REDRAWS {
                let z: f64 = StandardNormal.sample(rng);
                let x = mean + std * z;
                if (*min..=*max).contains(&x) {
                    return Ok(Some(Value::Number(x)));
                }
            }
            Err(())
        }
        Dist::Choice { values, weights } => {
            let u: f64 = rng.random();
            let mut acc = 0.0;
            for (v, w) in values.iter().zip(weights) {
                acc += w;
                if u < acc {
                    return Ok(Some(v.clone()));
                }
            }
            Ok(values.last().cloned())
        }
    }
}
