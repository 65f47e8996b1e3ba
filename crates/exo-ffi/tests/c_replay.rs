//! A C program built with the system C compiler (`cc`, or `$CC`) links the static library
//! and the committed header, replays the chair-to-stand motion's knots as raw sensor frames
//! (tests/c/replay.c) and commands the Rust controller's torques on the same frames, bit for
//! bit (one machine, one build: the same arithmetic).
//!
//! The static library is the one of this test's own build: cargo builds it beside the Rust
//! library the test links (target/<profile>/deps/libexo_ffi-<hash>.a; `cargo test` uplifts
//! neither), and the target directory may hold others, of other feature sets (a
//! `cargo build -p exo-ffi` unifies fewer features than the workspace's tests); the one whose
//! `exo_build_id()` is the test's is taken.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use exo_ffi::command::ExoCommand;
use exo_ffi::status::{of_control, EXO_OK};

/// The directory of the test's build's artifacts (target/<profile>), from the test binary's
/// place (target/<profile>/deps/<test>-<hash>).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    exe.parent().and_then(Path::parent).expect("target/<profile>").to_path_buf()
}

/// Compiles and links tests/c/replay.c against `lib` into `exe`.
fn build(lib: &Path, exe: &Path) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg("-I")
        .arg(dir.join("include"))
        .arg(dir.join("tests/c/replay.c"))
        .arg(lib)
        // What the static library needs of the system (`--print native-static-libs`).
        .args(["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl", "-lc"])
        .arg("-o")
        .arg(exe)
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
    assert!(status.success(), "{cc} failed on tests/c/replay.c with {}", lib.display());
}

/// The replay program linked against this build's static library.
fn replay_program(work: &Path) -> PathBuf {
    let deps = profile_dir().join("deps");
    let mut libs: Vec<(std::time::SystemTime, PathBuf)> = std::fs::read_dir(&deps)
        .expect("target/<profile>/deps")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("libexo_ffi-") && name.ends_with(".a")
        })
        .filter_map(|p| Some((p.metadata().ok()?.modified().ok()?, p)))
        .collect();
    libs.sort();
    let want = exo_ffi::exo_build_id().to_string();
    let exe = work.join("replay");
    for (_, lib) in libs.iter().rev() {
        build(lib, &exe);
        let out = Command::new(&exe).arg("--build-id").output().expect("replay --build-id");
        if String::from_utf8_lossy(&out.stdout).trim() == want {
            println!("static library: {} ({} bytes)", lib.display(), lib.metadata().map_or(0, |m| m.len()));
            return exe;
        }
    }
    panic!("no libexo_ffi-*.a in {} is this build's ({} found)", deps.display(), libs.len());
}

#[test]
fn a_c_program_replays_the_motion_as_the_rust_controller() {
    let case = common::case();
    let work = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("exo-ffi-c-replay");
    std::fs::create_dir_all(&work).expect("work directory");
    let exe = replay_program(&work);

    let mut trace = Vec::new();
    for (t, f) in &case.ticks {
        let f = exo_ffi::ExoRawFrame::from(f);
        let fitted = f64::from(f.seat_force_fitted);
        let record = [t]
            .into_iter()
            .chain(&f.joints)
            .chain(&f.joint_rates)
            .chain(&f.imu_angles)
            .chain(&f.imu_rates)
            .chain(f.foot_forces.as_flattened())
            .chain([&f.seat_force, &f.stamp, &fitted]);
        trace.extend(record.flat_map(|v| v.to_ne_bytes()));
    }
    let (image, trace_path, out) = (work.join("image.bin"), work.join("trace.bin"), work.join("out.bin"));
    std::fs::write(&image, &case.image).expect("image");
    std::fs::write(&trace_path, &trace).expect("trace");
    let run = Command::new(&exe).arg(&image).arg(&trace_path).arg(&out).output().expect("replay");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "replay failed: {stderr}");
    println!("C replay: {}", String::from_utf8_lossy(&run.stdout).trim());
    let got: Vec<f64> = std::fs::read(&out)
        .expect("out")
        .chunks_exact(8)
        .map(|b| f64::from_ne_bytes(b.try_into().expect("8 bytes")))
        .collect();
    assert_eq!(got.len(), 15 * case.ticks.len(), "one record a tick");

    let (model, mut estimator, mut controller) = common::reference(&case);
    let mut phases = Vec::new();
    let mut codes = std::collections::BTreeMap::new();
    for ((t, f), c) in case.ticks.iter().zip(got.chunks_exact(15)) {
        let sensors = estimator.sensors(&model, f);
        let (code, command) = match controller.step(&sensors, *t) {
            Ok(cmd) => (EXO_OK, *cmd),
            Err(e) => (of_control(e), *controller.command()),
        };
        let want = ExoCommand::new(&command, code);
        assert_eq!(c[0], f64::from(code), "t {t}: status");
        assert_eq!((c[1], c[2]), (f64::from(want.phase), f64::from(want.fallback)), "t {t}: phase, fallback");
        let bits = |u: &[f64]| u.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&c[3..]), bits(&want.u), "t {t}: torques");
        phases.push(want.phase);
        *codes.entry((code, want.fallback)).or_insert(0) += 1;
    }
    println!("ticks by (status, fallback): {codes:?}");
    // The replay reaches the end of the motion (stopping), so every stage was compared.
    assert_eq!(phases.last(), Some(&exo_ffi::command::EXO_PHASE_STOPPING), "phases {phases:?}");
}
