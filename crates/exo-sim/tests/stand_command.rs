//! `exo-sim stand`: bad input exits non-zero with a clear message and no panic; a short run
//! writes every output with the documented summary fields.

use std::path::PathBuf;
use std::process::{Command, Output};

fn exo_sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_exo-sim")).args(args).output().expect("run exo-sim")
}

fn refused(args: &[&str], needle: &str) {
    let out = exo_sim(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(stderr.contains(needle), "{args:?}: stderr lacks {needle:?}:\n{stderr}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked:\n{stderr}");
}

#[test]
fn bad_input_is_refused_with_a_message() {
    refused(&["stand", "--user", "user9"], "nominal, user1, user2, user3");
    refused(&["stand", "--chair-height", "-0.5"], "--chair-height");
    refused(&["stand", "--motion", "chair"], "chair-to-stand or chair-to-crouch-to-stand");
    refused(&["stand", "--spasticity", "middle"], "left, right or both");
    refused(&["stand", "--torque-deficiency", "r_elbow"], "joint names");
    refused(&["stand", "--motion-file", "no/such/motion.mcap"], "no/such/motion.mcap");
    refused(&["stand", "--user", "no/such/model.urdf"], "no/such/model.urdf");
    refused(&["stand", "--encoders", "8"], "--encoders");
    refused(&["stand", "--imu-noise", "0.1:-1"], "--imu-noise");
    refused(&["stand", "--latency", "1000"], "--latency");
    refused(&["stand", "--foot-fault", "middle:stuck"], "right|left");
    refused(&["stand", "--torque-ripple", "1.5"], "--torque-ripple");
    refused(&["stand", "--plant", "mujoco"], "ideal or rapier");
    refused(&["stand", "--user-mass-kg", "70"], "--user-height-m");
    refused(&["stand", "--user-mass-kg", "700", "--user-height-m", "1.7"], "mass");
    refused(&["stand", "--substeps", "0"], "substeps");
    refused(&["stand", "--mu-feet", "-1"], "mu");
}

/// `exo-sim campaign`: a bad config names its file, key and value; a missing one its path.
#[test]
fn a_bad_campaign_config_is_named() {
    let dir = std::env::temp_dir().join(format!("exo-campaign-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let config = dir.join("bad.toml");
    std::fs::write(&config, "[user_mass_kg]\ndist = \"uniform\"\nmin = 90\nmax = 50\n").expect("write");
    let out = dir.join("out");
    let (c, o) = (config.display().to_string(), out.display().to_string());
    refused(&["campaign", "--config", &c, "--runs", "1", "--out", &o], "`user_mass_kg.max` = 50");
    refused(&["campaign", "--config", "no/such.toml", "--out", &o], "no/such.toml");
}

#[test]
fn the_rapier_plant_is_an_option() {
    let dir: PathBuf = std::env::temp_dir().join(format!("exo-rapier-{}", std::process::id()));
    let out = exo_sim(&["stand", "--plant", "rapier", "--duration", "0.1", "--out", dir.to_str().expect("utf-8 path")]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("rapier plant") && stdout.contains("slip right foot"), "{stdout}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("read")).expect("json");
    assert_eq!(s["plant"], "rapier");
    assert_eq!(s["slip"]["distance_m"].as_array().map(Vec::len), Some(3));
    assert!(s["violations"]["foot_cop_m"].is_number());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn faults_are_options_and_the_summary_repeats_to_the_byte() {
    let dirs: Vec<PathBuf> =
        (0..2).map(|k| std::env::temp_dir().join(format!("exo-faults-{}-{k}", std::process::id()))).collect();
    let summaries: Vec<String> = dirs
        .iter()
        .map(|dir| {
            let out = exo_sim(&[
                "stand",
                "--duration",
                "0.2",
                "--encoders",
                "131072:200",
                "--imu-noise",
                "0.05:0.2",
                "--imu-bias",
                "0.5",
                "--latency",
                "1",
                "--foot-fault",
                "right:dropout@0.05+0.01",
                "--torque-ripple",
                "0.05@50",
                "--fault-seed",
                "3",
                "--out",
                dir.to_str().expect("utf-8 path"),
            ]);
            assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
            std::fs::read_to_string(dir.join("summary.json")).expect("summary.json")
        })
        .collect();
    assert_eq!(summaries[0], summaries[1], "summary.json differs between two runs");
    let s: serde_json::Value = serde_json::from_str(&summaries[0]).expect("json");
    let faults: Vec<&str> = s["faults"].as_array().expect("faults").iter().filter_map(|f| f.as_str()).collect();
    assert_eq!(
        faults,
        [
            "encoders:131072:200",
            "imu-noise:0.05:0.2",
            "imu-bias:0.5",
            "latency:1",
            "foot:right:dropout@0.05+0.01",
            "torque-ripple:0.05@50"
        ]
    );
    // The dropout's 10 frames, one tick late.
    assert_eq!(s["qp"]["sensor_faults"], 10);
    assert!(s["first_fault"].as_str().is_some_and(|f| f.starts_with("at t = 0.051 s")), "{}", s["first_fault"]);
    for dir in dirs {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn a_short_run_writes_every_output() {
    let dir: PathBuf = std::env::temp_dir().join(format!("exo-stand-{}", std::process::id()));
    let out = exo_sim(&["stand", "--duration", "0.3", "--out", dir.to_str().expect("utf-8 path")]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    // 0.3 s does not stand up: the run ends FAILED (exit 3) with the reason.
    assert_eq!(out.status.code(), Some(3), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.lines().last().is_some_and(|l| l.starts_with("FAILED: stage sequence")), "{stdout}");
    for f in ["summary.json", "report.md", "run.mcap"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("read")).expect("json");
    for key in [
        "motion",
        "success",
        "domains",
        "max_tracking_error",
        "max_steady_state_error_pos_m",
        "max_steady_state_error_angle_rad",
        "max_pitch_acc_deg_s2",
        "min_pitch_acc_deg_s2",
        "max_user_force_n",
        "violations",
        "qp",
        "faults",
        "first_fault",
        "final_com_height_m",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    for key in ["joint_deg", "friction_feet_n", "friction_chair_n", "zmp_m", "torque_nm", "foot_lift_off"] {
        assert!(s["violations"].get(key).is_some(), "violations lacks {key}");
    }
    for key in ["ticks", "fallbacks", "max_iterations"] {
        assert!(s["qp"].get(key).is_some(), "qp lacks {key}");
    }
    assert_eq!(s["success"], false);
    assert_eq!(s["qp"]["ticks"], 300);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_pinned_motion_file_names_the_motion_it_ran() {
    let dir: PathBuf = std::env::temp_dir().join(format!("exo-stand-pinned-{}", std::process::id()));
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../trajectories/chair_to_crouch_to_stand.mcap");
    let out =
        exo_sim(&["stand", "--motion-file", root, "--duration", "0.01", "--out", dir.to_str().expect("utf-8 path")]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("chair-to-crouch-to-stand on the nominal model"), "{stdout}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("read")).expect("json");
    assert_eq!(s["motion"], "chair-to-crouch-to-stand");
    let _ = std::fs::remove_dir_all(dir);
}
