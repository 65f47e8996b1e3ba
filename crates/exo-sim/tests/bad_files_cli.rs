//! `exo-sim` on the bad files of `tests/data/bad/` (listed in its README): each exits 1 with
//! `error: <message>` on stderr, the message naming what is wrong and where, and no panic.

use std::path::PathBuf;
use std::process::Command;

fn bad(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/bad")).join(name)
}

/// Runs exo-sim with `args`; asserts exit status 1, one `error:` line naming each of `parts`,
/// and no panic.
#[track_caller]
fn refused(args: &[&str], parts: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_exo-sim")).args(args).output().expect("run exo-sim");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: exit status {:?}, stderr:\n{stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{args:?} panicked:\n{stderr}");
    let line = stderr.lines().find(|l| l.starts_with("error: ")).unwrap_or_else(|| panic!("no error line:\n{stderr}"));
    for p in parts {
        assert!(line.contains(p), "{args:?}: {line:?} does not name {p:?}");
    }
}

/// `exo-sim stand --motion-file FILE --duration 0.01` on a bad motion file.
#[track_caller]
fn stand_refuses(name: &str, parts: &[&str]) {
    let file = bad(name);
    let file = file.to_str().expect("UTF-8 path");
    let out = std::env::temp_dir().join(format!("exo-bad-files-cli-{}", std::process::id()));
    let mut parts = parts.to_vec();
    parts.push(file);
    refused(
        &["stand", "--motion-file", file, "--duration", "0.01", "--out", out.to_str().expect("UTF-8 path")],
        &parts,
    );
    assert!(!out.join("summary.json").exists(), "a refused run wrote outputs");
}

#[test]
fn stand_refuses_each_bad_motion_file() {
    stand_refuses("not_mcap.mcap", &["not an MCAP file"]);
    stand_refuses("truncated.mcap", &["truncated MCAP file"]);
    stand_refuses("wrong_schema.mcap", &["channel /motion/sitting/knot", "exo.motion.Knot", "exo.motion.Meta"]);
    stand_refuses("wrong_encoding.mcap", &["channel /motion/standing/bezier", "schema encoding", "protobuf"]);
    stand_refuses("missing_channel.mcap", &["channel /motion/standing/virtual_constraints: missing"]);
    stand_refuses("knot_q17.mcap", &["channel /motion/sitting/knot, message 1, field q: expected 18 values, found 17"]);
    stand_refuses("knot_nan.mcap", &["channel /motion/standing/knot, message 1, field u[3]: not finite (NaN)"]);
    stand_refuses("unsorted_times.mcap", &["channel /motion/standing/knot, message 2, field t: knot times are not"]);
    stand_refuses("urdf_hash_mismatch.mcap", &["field urdf.sha256", "assets/urdf/exo_nominal.urdf has"]);
}

#[test]
fn model_refuses_each_bad_urdf() {
    let model = |name: &str, parts: &[&str]| {
        let file = bad(name);
        refused(&["model", "--urdf", file.to_str().expect("UTF-8 path")], parts)
    };
    model("not_xml.urdf", &["URDF is not well-formed XML", "1:1"]);
    model("truncated.urdf", &["URDF is not well-formed XML", "never closed"]);
    model("nan_inertia.urdf", &["link 'r_knee_link' <inertia>", "iyy=\"NaN\""]);
    model("nan_origin.urdf", &["joint 'l_knee' <origin>", "xyz=\"0 NaN -0.45\""]);
    model("missing_joint.urdf", &["q index 9", "`l_knee`"]);
}

#[test]
fn stand_refuses_a_user_model_without_the_exo_joints() {
    let file = bad("missing_joint.urdf");
    let out = std::env::temp_dir().join(format!("exo-bad-files-cli-user-{}", std::process::id()));
    let args = [
        "stand",
        "--user",
        file.to_str().expect("UTF-8 path"),
        "--duration",
        "0.01",
        "--out",
        out.to_str().expect("UTF-8 path"),
    ];
    refused(&args, &["q index 9", "`l_knee`"]);
}
