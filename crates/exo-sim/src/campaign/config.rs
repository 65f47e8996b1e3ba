//! A campaign's config: one TOML table a factor, each drawn from a distribution, and the
//! users' BMI bound. Every defect is an error naming the file, the key and the value.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::scenario::TorqueDeficiency;

/// The default config: the device's designed range (issue 20).
pub const DEFAULT_CONFIG: &str = include_str!("default.toml");

/// A factor a campaign can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Key {
    /// The user's mass, kg.
    UserMassKg,
    /// The user's height, m.
    UserHeightM,
    /// The chair's height, m.
    ChairHeightM,
    /// The user's force as a share of the plan's.
    UserForceScale,
    /// The knee spasticity's torque, N m.
    SpasticityNm,
    /// Which knee: `right`, `left`, `both`.
    SpasticitySide,
    /// The missing share of the deficient motors' torque.
    TorqueDeficiency,
    /// Which motors: `right`, `left`, `all` or joint names (`r_knee,r_hip_sagittal`).
    DeficientMotors,
    /// The IMU's orientation noise, deg (its rate noise is ten times it, deg/s).
    ImuNoiseDeg,
    /// The IMU's pitch and roll bias, deg.
    ImuBiasDeg,
    /// Encoder counts a turn (0: exact encoders).
    EncoderCounts,
    /// Ticks of sensor latency.
    LatencyTicks,
    /// The plant's foot friction.
    MuFeet,
    /// The plant's chair friction.
    MuChair,
    /// The plant: `ideal`, `rapier`.
    Plant,
}

/// What values a key takes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// A real number in [min, max].
    Number(f64, f64),
    /// An integer in [min, max], drawn by `choice` only.
    Integer(u32, u32),
    /// A word, drawn by `choice` only.
    Text,
}

impl Key {
    /// Every key, in the order a case draws them.
    pub const ALL: [Key; 15] = [
        Key::UserMassKg,
        Key::UserHeightM,
        Key::ChairHeightM,
        Key::UserForceScale,
        Key::SpasticityNm,
        Key::SpasticitySide,
        Key::TorqueDeficiency,
        Key::DeficientMotors,
        Key::ImuNoiseDeg,
        Key::ImuBiasDeg,
        Key::EncoderCounts,
        Key::LatencyTicks,
        Key::MuFeet,
        Key::MuChair,
        Key::Plant,
    ];

    /// Its name in a config.
    pub fn name(self) -> &'static str {
        match self {
            Key::UserMassKg => "user_mass_kg",
            Key::UserHeightM => "user_height_m",
            Key::ChairHeightM => "chair_height_m",
            Key::UserForceScale => "user_force_scale",
            Key::SpasticityNm => "spasticity_nm",
            Key::SpasticitySide => "spasticity_side",
            Key::TorqueDeficiency => "torque_deficiency",
            Key::DeficientMotors => "deficient_motors",
            Key::ImuNoiseDeg => "imu_noise_deg",
            Key::ImuBiasDeg => "imu_bias_deg",
            Key::EncoderCounts => "encoder_counts",
            Key::LatencyTicks => "latency_ticks",
            Key::MuFeet => "mu_feet",
            Key::MuChair => "mu_chair",
            Key::Plant => "plant",
        }
    }

    /// The values it takes: the ranges are what the simulator models plausibly.
    fn kind(self) -> Kind {
        match self {
            Key::UserMassKg => Kind::Number(30.0, 200.0),
            Key::UserHeightM => Kind::Number(1.2, 2.2),
            Key::ChairHeightM => Kind::Number(0.3, 1.0),
            Key::UserForceScale => Kind::Number(0.0, 5.0),
            Key::SpasticityNm => Kind::Number(0.0, 100.0),
            Key::TorqueDeficiency => Kind::Number(0.0, 1.0),
            Key::ImuNoiseDeg => Kind::Number(0.0, 10.0),
            Key::ImuBiasDeg => Kind::Number(-10.0, 10.0),
            Key::MuFeet | Key::MuChair => Kind::Number(0.05, 3.0),
            Key::EncoderCounts => Kind::Integer(0, u32::MAX),
            Key::LatencyTicks => Kind::Integer(0, 100),
            Key::SpasticitySide | Key::DeficientMotors | Key::Plant => Kind::Text,
        }
    }

    fn from_name(name: &str) -> Option<Key> {
        Key::ALL.into_iter().find(|k| k.name() == name)
    }

    /// What a text key's words are.
    fn words(self) -> &'static str {
        match self {
            Key::SpasticitySide => "\"right\", \"left\" or \"both\"",
            Key::Plant => "\"ideal\" or \"rapier\"",
            _ => "\"right\", \"left\", \"all\" or joint names (\"r_knee,r_hip_sagittal\")",
        }
    }

    /// Whether `word` is one of this text key's values.
    fn accepts(self, word: &str) -> bool {
        match self {
            Key::SpasticitySide => matches!(word, "right" | "left" | "both"),
            Key::Plant => matches!(word, "ideal" | "rapier"),
            Key::DeficientMotors => TorqueDeficiency::parse(word).is_ok(),
            _ => false,
        }
    }
}

/// One value of a `choice`.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number (integer keys hold whole numbers).
    Number(f64),
    /// A word.
    Text(String),
}

/// A factor's distribution.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Uniform on [min, max].
    Uniform {
        /// Lower end.
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// Normal, truncated to [min, max] (the key's own range where not given) by redrawing.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (0: always the mean).
        std: f64,
        /// Lower truncation.
        min: f64,
        /// Upper truncation.
        max: f64,
    },
    /// One of the values, by weight (equal where not given).
    Choice {
        /// The values.
        values: Vec<Value>,
        /// Their weights, normalised to sum 1.
        weights: Vec<f64>,
    },
}

/// How a factor is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Its distribution.
    pub dist: Dist,
    /// The share of runs it is drawn in; in the others it is off (0, none). 1 by default.
    pub probability: f64,
}

/// A campaign's config.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The factors drawn (absent ones keep the nominal scenario's value).
    pub factors: BTreeMap<Key, Draw>,
    /// The users' BMI bound, kg/m^2 (default 17-35): a drawn (mass, height) outside is redrawn.
    pub bmi: (f64, f64),
}

/// The default BMI bound, kg/m^2.
pub const DEFAULT_BMI: (f64, f64) = (17.0, 35.0);

/// A config's defect: the file, the key (dotted: `user_mass_kg.max`), the value, what it
/// must be.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("campaign config {}: `{key}` = {value}: {expected}", file.display())]
pub struct ConfigError {
    /// The config file (`<default>` for the built-in one).
    pub file: PathBuf,
    /// The key.
    pub key: String,
    /// The value found (`(missing)` where none).
    pub value: String,
    /// What it must be.
    pub expected: String,
}

impl Config {
    /// The built-in default.
    pub fn default_config() -> Result<Config, ConfigError> {
        Config::parse(DEFAULT_CONFIG, Path::new("<default>"))
    }

    /// Parses `text`, read from `file` (named in errors).
    pub fn parse(text: &str, file: &Path) -> Result<Config, ConfigError> {
        let err = |key: &str, value: &dyn std::fmt::Display, expected: &str| ConfigError {
            file: file.to_path_buf(),
            key: key.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        };
        let table: toml::Table =
            text.parse().map_err(|e: toml::de::Error| err("(file)", &"(not TOML)", e.message()))?;
        let mut config = Config { factors: BTreeMap::new(), bmi: DEFAULT_BMI };
        for (name, item) in &table {
            let toml::Value::Table(t) = item else {
                return Err(err(name, item, "a table (one a factor, or `bmi`)"));
            };
            if name == "bmi" {
                let get = |k: &str| {
                    number(t, name, k, &err)?.ok_or_else(|| err(&format!("bmi.{k}"), &"(missing)", "a number"))
                };
                let (lo, hi) = (get("min")?, get("max")?);
                if !(lo > 0.0 && lo <= hi) {
                    return Err(err("bmi.max", &hi, &format!("a number >= bmi.min = {lo} > 0")));
                }
                only(t, name, &["min", "max"], &err)?;
                config.bmi = (lo, hi);
                continue;
            }
            let key = Key::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = Key::ALL.iter().map(|k| k.name()).collect();
                err(name, &"(table)", &format!("a factor: one of {}, or bmi", names.join(", ")))
            })?;
            config.factors.insert(key, draw(key, t, &err)?);
        }
        Ok(config)
    }
}

type Err<'a> = dyn Fn(&str, &dyn std::fmt::Display, &str) -> ConfigError + 'a;

/// The number at `table.k` (`None`: absent), finite.
fn number(table: &toml::Table, name: &str, k: &str, err: &Err<'_>) -> Result<Option<f64>, ConfigError> {
    match table.get(k) {
        None => Ok(None),
        Some(toml::Value::Float(x)) if x.is_finite() => Ok(Some(*x)),
        Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
        Some(v) => Err(err(&format!("{name}.{k}"), v, "a finite number")),
    }
}

/// Refuses keys of `table` outside `allowed`.
fn only(table: &toml::Table, name: &str, allowed: &[&str], err: &Err<'_>) -> Result<(), ConfigError> {
    match table.iter().find(|(k, _)| !allowed.contains(&k.as_str())) {
        Some((k, v)) => Err(err(&format!("{name}.{k}"), v, &format!("not a key here (keys: {})", allowed.join(", ")))),
        None => Ok(()),
    }
}

/// The draw of `key` from its table.
fn draw(key: Key, t: &toml::Table, err: &Err<'_>) -> Result<Draw, ConfigError> {
    let name = key.name();
    let field = |k: &str| format!("{name}.{k}");
    let num = |k: &str| number(t, name, k, err);
    let need = |k: &str| num(k)?.ok_or_else(|| err(&field(k), &"(missing)", "a number"));
    let probability = num("probability")?.unwrap_or(1.0);
    if !(0.0..=1.0).contains(&probability) {
        return Err(err(&field("probability"), &probability, "a number in [0, 1]"));
    }
    let in_range = |k: &str, x: f64| -> Result<f64, ConfigError> {
        match key.kind() {
            Kind::Number(lo, hi) if (lo..=hi).contains(&x) => Ok(x),
            Kind::Number(lo, hi) => Err(err(&field(k), &x, &format!("a number in [{lo}, {hi}]"))),
            _ => Err(err(&field("dist"), &"(number)", "`choice` (this factor takes whole numbers or words)")),
        }
    };
    let dist = match t.get("dist").and_then(toml::Value::as_str) {
        Some("uniform") => {
            only(t, name, &["dist", "min", "max", "probability"], err)?;
            let (min, max) = (in_range("min", need("min")?)?, in_range("max", need("max")?)?);
            if min > max {
                return Err(err(&field("max"), &max, &format!("a number >= min = {min}")));
            }
            Dist::Uniform { min, max }
        }
        Some("normal") => {
            only(t, name, &["dist", "mean", "std", "min", "max", "probability"], err)?;
            let (mean, std) = (in_range("mean", need("mean")?)?, need("std")?);
            if std < 0.0 {
                return Err(err(&field("std"), &std, "a number >= 0"));
            }
            // `mean` passed `in_range`: the key takes real numbers.
            let (lo, hi) = match key.kind() {
                Kind::Number(lo, hi) => (lo, hi),
                _ => (f64::NEG_INFINITY, f64::INFINITY),
            };
            let min = in_range("min", num("min")?.unwrap_or(lo))?;
            let max = in_range("max", num("max")?.unwrap_or(hi))?;
            if !(min <= mean && mean <= max) {
                return Err(err(&field("mean"), &mean, &format!("a number in the truncation [{min}, {max}]")));
            }
            // Redrawing needs the window to hold a fair share of the distribution.
            let z =
                |x: f64| if std > 0.0 { 0.5 * libm::erfc(-(x - mean) / (std * std::f64::consts::SQRT_2)) } else { 0.5 };
            if std > 0.0 && z(max) - z(min) < 0.01 {
                return Err(err(&field("std"), &std, "a spread whose [min, max] holds >= 1 % of the normal"));
            }
            Dist::Normal { mean, std, min, max }
        }
        Some("choice") => {
            only(t, name, &["dist", "values", "weights", "probability"], err)?;
            let Some(toml::Value::Array(items)) = t.get("values") else {
                return Err(err(&field("values"), &"(missing)", "an array of values"));
            };
            if items.is_empty() {
                return Err(err(&field("values"), &"[]", "at least one value"));
            }
            let values = items.iter().map(|v| choice_value(key, v, err)).collect::<Result<Vec<_>, _>>()?;
            let weights = match t.get("weights") {
                None => vec![1.0; values.len()],
                Some(toml::Value::Array(w)) if w.len() == values.len() => w
                    .iter()
                    .map(|x| match x {
                        toml::Value::Float(f) if f.is_finite() && *f >= 0.0 => Ok(*f),
                        toml::Value::Integer(i) if *i >= 0 => Ok(*i as f64),
                        v => Err(err(&field("weights"), v, "numbers >= 0")),
                    })
                    .collect::<Result<Vec<_>, _>>()?,
                Some(v) => return Err(err(&field("weights"), v, &format!("an array of {} numbers", values.len()))),
            };
            let sum: f64 = weights.iter().sum();
            if sum <= 0.0 {
                return Err(err(&field("weights"), &sum, "a positive sum"));
            }
            Dist::Choice { values, weights: weights.iter().map(|w| w / sum).collect() }
        }
        other => {
            let found = other.map_or_else(|| "(missing)".to_string(), |d| format!("\"{d}\""));
            return Err(err(&field("dist"), &found, "\"uniform\", \"normal\" or \"choice\""));
        }
    };
    Ok(Draw { dist, probability })
}

/// A `choice` value of `key`, checked.
fn choice_value(key: Key, v: &toml::Value, err: &Err<'_>) -> Result<Value, ConfigError> {
    let field = format!("{}.values", key.name());
    match (key.kind(), v) {
        (Kind::Number(lo, hi), toml::Value::Float(_) | toml::Value::Integer(_)) => {
            let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap_or(f64::NAN);
            if (lo..=hi).contains(&x) {
                Ok(Value::Number(x))
            } else {
                Err(err(&field, v, &format!("numbers in [{lo}, {hi}]")))
            }
        }
        (Kind::Integer(lo, hi), toml::Value::Integer(i)) if (i64::from(lo)..=i64::from(hi)).contains(i) => {
            Ok(Value::Number(*i as f64))
        }
        (Kind::Integer(lo, hi), _) => Err(err(&field, v, &format!("whole numbers in [{lo}, {hi}]"))),
        (Kind::Text, toml::Value::String(s)) if key.accepts(s) => Ok(Value::Text(s.clone())),
        (Kind::Text, _) => Err(err(&field, v, key.words())),
        (Kind::Number(..), _) => Err(err(&field, v, "numbers")),
    }
}
