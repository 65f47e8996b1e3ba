//! The campaign's config and draws (`exo_sim::campaign`): the default config is the device's
//! designed range, a run is drawn again alone from its seed, each factor from its own stream,
//! every bad config names its key and value, and the Wilson interval's closed forms.

use std::path::Path;

use exo_sim::campaign::{wilson, Case, Config, ConfigError, Key, Z95};

fn parse(text: &str) -> Result<Config, ConfigError> {
    Config::parse(text, Path::new("test.toml"))
}

#[test]
fn the_default_draws_the_designed_range() {
    let config = Config::default_config().expect("default");
    assert_eq!(config.factors.len(), 13, "every factor of the issue but the IMU bias and the encoders");
    let n = 4000;
    let cases: Vec<Case> = (0..n).map(|i| Case::draw(&config, 11, i).expect("draw")).collect();
    let share = |f: &dyn Fn(&Case) -> bool| cases.iter().filter(|c| f(c)).count() as f64 / n as f64;
    for c in &cases {
        let bmi = c.user_mass_kg / (c.user_height_m * c.user_height_m);
        assert!((50.0..=90.0).contains(&c.user_mass_kg) && (1.55..=1.90).contains(&c.user_height_m), "{c:?}");
        assert!((17.0..=35.0).contains(&bmi), "{c:?}");
        assert!((0.45..=0.75).contains(&c.chair_height_m) && (0.5..=1.5).contains(&c.user_force_scale));
        assert!((0.0..=8.0).contains(&c.spasticity_nm) && (0.0..=0.1).contains(&c.torque_deficiency));
        assert!((0.0..=0.2).contains(&c.imu_noise_deg) && c.latency_ticks <= 2 && c.plant == "ideal");
        assert!(c.mu_feet.is_some_and(|m| (0.6..=1.0).contains(&m)));
        assert!(c.mu_chair.is_some_and(|m| (0.4..=0.8).contains(&m)));
        assert!(c.spasticity_side == "right" || c.spasticity_side == "left");
    }
    // 20 % of runs each, to 4 standard deviations of a binomial of 4000 (0.0063).
    let spastic = share(&|c| c.spasticity_nm > 0.0);
    let deficient = share(&|c| c.torque_deficiency > 0.0);
    assert!((spastic - 0.2).abs() < 0.026 && (deficient - 0.2).abs() < 0.026, "{spastic} {deficient}");
    let late = share(&|c| c.latency_ticks == 2);
    assert!((late - 1.0 / 3.0).abs() < 0.03, "{late}");
}

#[test]
fn a_run_is_drawn_again_from_its_seed_alone() {
    let config = Config::default_config().expect("default");
    let a = Case::draw(&config, 5, 123).expect("draw");
    assert_eq!(a, Case::draw(&config, 5, 123).expect("again"));
    assert_ne!(a, Case::draw(&config, 5, 124).expect("next"));
    assert_ne!(a, Case::draw(&config, 6, 123).expect("other seed"));
    assert_ne!(a.seed, Case::draw(&config, 5, 124).expect("next").seed);
}

#[test]
fn a_factor_added_leaves_the_others_as_they_were() {
    let base = Config::default_config().expect("default");
    let text =
        format!("{}\n[imu_bias_deg]\ndist = \"normal\"\nmean = 0.0\nstd = 0.5\n", exo_sim::campaign::DEFAULT_CONFIG);
    let more = parse(&text).expect("with the bias");
    for i in 0..50 {
        let (a, b) = (Case::draw(&base, 3, i).expect("a"), Case::draw(&more, 3, i).expect("b"));
        assert_eq!(a.imu_bias_deg, 0.0);
        assert!(b.imu_bias_deg != 0.0 && (-10.0..=10.0).contains(&b.imu_bias_deg));
        assert_eq!(Case { imu_bias_deg: 0.0, ..b }, a, "run {i}");
    }
}

#[test]
fn a_truncated_normal_stays_in_its_window() {
    let c = parse("[chair_height_m]\ndist = \"normal\"\nmean = 0.6\nstd = 0.1\nmin = 0.55\nmax = 0.7\n").expect("cfg");
    let draws: Vec<f64> = (0..2000).map(|i| Case::draw(&c, 1, i).expect("draw").chair_height_m).collect();
    assert!(draws.iter().all(|h| (0.55..=0.7).contains(h)));
    let mean = draws.iter().sum::<f64>() / 2000.0;
    // The window is not symmetric about the mean: the truncated mean lies above 0.6.
    assert!(mean > 0.605 && mean < 0.63, "{mean}");
}

#[test]
fn bad_configs_name_the_key_and_the_value() {
    let cases: [(&str, &str, &str); 12] = [
        ("[user_mass_kg]\ndist = \"uniform\"\nmin = 90\nmax = 50\n", "user_mass_kg.max", "50"),
        ("[user_mass_kg]\ndist = \"uniform\"\nmin = 10\nmax = 50\n", "user_mass_kg.min", "10"),
        ("[user_weight]\ndist = \"uniform\"\nmin = 1\nmax = 2\n", "user_weight", "(table)"),
        ("[mu_feet]\ndist = \"beta\"\n", "mu_feet.dist", "\"beta\""),
        ("[mu_feet]\nmin = 0.5\nmax = 0.9\n", "mu_feet.dist", "(missing)"),
        ("[mu_feet]\ndist = \"uniform\"\nmin = 0.5\nmax = 0.9\nprobability = 1.5\n", "mu_feet.probability", "1.5"),
        ("[plant]\ndist = \"choice\"\nvalues = [\"ideal\", \"mujoco\"]\n", "plant.values", "\"mujoco\""),
        ("[latency_ticks]\ndist = \"uniform\"\nmin = 0\nmax = 2\n", "latency_ticks.dist", "(number)"),
        ("[latency_ticks]\ndist = \"choice\"\nvalues = [0, 1]\nweights = [1]\n", "latency_ticks.weights", "[1]"),
        (
            "[chair_height_m]\ndist = \"normal\"\nmean = 0.6\nstd = 5.0\nmin = 0.5\nmax = 0.51\n",
            "chair_height_m.mean",
            "0.6",
        ),
        ("[bmi]\nmin = 30\nmax = 20\n", "bmi.max", "20"),
        ("[mu_feet]\ndist = \"uniform\"\nmin = 0.5\nmax = 0.9\nmean = 0.7\n", "mu_feet.mean", "0.7"),
    ];
    for (text, key, value) in cases {
        let e = parse(text).expect_err(text);
        assert_eq!((e.key.as_str(), e.value.as_str()), (key, value), "{text}: {e}");
        assert!(e.to_string().starts_with("campaign config test.toml: `"), "{e}");
    }
    let tail = parse("[chair_height_m]\ndist = \"normal\"\nmean = 0.6\nstd = 5.0\nmin = 0.55\nmax = 0.6\n");
    assert_eq!(tail.expect_err("tail").key, "chair_height_m.std");
    assert_eq!(parse("[mu_feet\n").expect_err("toml").key, "(file)");
    assert_eq!(parse("mu_feet = 0.7\n").expect_err("not a table").key, "mu_feet");
    let motors = parse("[deficient_motors]\ndist = \"choice\"\nvalues = [\"r_knee,r_ankle\"]\n");
    assert_eq!(motors.expect_err("motors").value, "\"r_knee,r_ankle\"");
    assert!(Key::ALL.iter().all(|k| !k.name().is_empty()));
}

#[test]
fn an_unreachable_bmi_is_a_draw_error() {
    let c = parse("[user_mass_kg]\ndist = \"uniform\"\nmin = 50\nmax = 55\n[bmi]\nmin = 40\nmax = 45\n").expect("cfg");
    let e = Case::draw(&c, 1, 0).expect_err("no such user");
    assert!(e.to_string().contains("BMI"), "{e}");
}

#[test]
fn wilson_meets_its_closed_forms() {
    let z2 = Z95 * Z95;
    // None of n: [0, z^2 / (n + z^2)]; all of n: [n / (n + z^2), 1].
    let (lo, hi) = wilson(0, 10, Z95).expect("0/10");
    assert!(lo.abs() < 1e-15 && (hi - z2 / (10.0 + z2)).abs() < 1e-15, "{lo} {hi}");
    let (lo, hi) = wilson(10, 10, Z95).expect("10/10");
    assert!((lo - 10.0 / (10.0 + z2)).abs() < 1e-15 && (hi - 1.0).abs() < 1e-15, "{lo} {hi}");
    // Symmetric under success <-> failure.
    let (a, b) = wilson(9_912, 10_000, Z95).expect("a");
    let (c, d) = wilson(88, 10_000, Z95).expect("b");
    assert!((a - (1.0 - d)).abs() < 1e-14 && (b - (1.0 - c)).abs() < 1e-14);
    assert!(a < 0.9912 && 0.9912 < b && b - a < 0.005);
    assert_eq!(wilson(0, 0, Z95), None);
    assert_eq!(wilson(3, 2, Z95), None);
}
