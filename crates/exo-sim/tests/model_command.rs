//! `exo-sim model`: the summary of the nominal model, and bad input as a clear error.

use std::process::Command;

const NOMINAL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/urdf/exo_nominal.urdf");

fn exo_sim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_exo-sim")).args(args).output().expect("exo-sim runs")
}

#[test]
fn nominal_summary_has_the_model_facts() {
    let s = exo_sim_lib_summary();
    assert!(s.contains("nq = 18, nv = 18 (6 floating-base + 12 actuated)"), "{s}");
    assert!(s.contains("total mass   147.400 kg"), "{s}");
    let com_line = s.lines().find(|l| l.starts_with("standing CoM height")).expect("CoM line");
    let z: f64 = com_line.split_whitespace().nth(3).and_then(|t| t.parse().ok()).expect("CoM height number");
    assert!((0.7..1.1).contains(&z), "standing CoM height {z}");
    for name in exo_dynamics::EXO_JOINT_ORDER {
        assert!(s.contains(name), "joint {name} missing");
    }
    for frame in ["l_sole", "r_sole", "sitting_point", "torso_top", "imu", "l_sole_fl", "user_trunk"] {
        assert!(s.lines().any(|l| l.trim_start().starts_with(frame)), "frame {frame} missing");
    }
    // Table 8 maximum and nominal torques of the knee, Table 7 bounds.
    let knee = s.lines().find(|l| l.contains(" l_knee ")).expect("knee row");
    assert!(knee.contains(" 219 ") && knee.contains(" 124 ") && knee.contains("[5.9, 104.1]"), "{knee}");
}

fn exo_sim_lib_summary() -> String {
    exo_sim::model_summary::summary(std::path::Path::new(NOMINAL)).expect("nominal summary")
}

#[test]
fn cli_prints_the_summary_from_any_directory() {
    let out = Command::new(env!("CARGO_BIN_EXE_exo-sim"))
        .arg("model")
        .current_dir(std::env::temp_dir())
        .output()
        .expect("exo-sim runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("total mass   147.400 kg"));
}

#[test]
fn missing_urdf_exits_non_zero_with_a_clear_message() {
    let out = exo_sim(&["model", "--urdf", "/nonexistent/exo.urdf"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot read URDF file /nonexistent/exo.urdf"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_urdf_without_the_exo_joints_is_refused() {
    let dir = std::env::temp_dir().join(format!("exo-sim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("pendulum.urdf");
    std::fs::write(
        &path,
        r#"<robot name="p"><link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <link name="l_sole"/><joint name="j" type="fixed"><parent link="a"/><child link="l_sole"/></joint></robot>"#,
    )
    .expect("write urdf");
    let out = exo_sim(&["model", "--urdf", path.to_str().expect("utf-8 path")]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("q index 6"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
