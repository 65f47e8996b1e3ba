//! Every failure of the C ABI is its code, never undefined behaviour or a panic: bad images
//! (checksum, magic, truncation, a bad section, a model the controller refuses), buffers too
//! small, misaligned or not initialised, NULL pointers, bad scalars; a non-finite frame and a
//! deadline overrun give the safe command (the last torques held, within bounds), and the
//! controller goes on afterwards as if the refused tick had not been.

mod common;

use std::ffi::CStr;
use std::ptr;

use common::{bits, case, init, reference, step, Buffer};
use exo_control::image::{ImageWriter, Tag};
use exo_control::plan::image::encode;
use exo_dynamics::urdf::Base;
use exo_dynamics::{model_image, Model};
use exo_ffi::command::{EXO_FALLBACK_HOLD, EXO_QP_UNSOLVED};
use exo_ffi::status::*;
use exo_ffi::{exo_controller_size, exo_drop, exo_init, exo_status_name, exo_step, ExoCommand, ExoRawFrame};

/// The image's CRC-32 recomputed after a patch (the container is then valid, its section not).
fn reseal(bytes: &mut [u8]) {
    let crc = crc32(&bytes[20..]);
    bytes[16..20].copy_from_slice(&crc.to_le_bytes());
}

/// CRC-32 (IEEE), bit by bit: the container's checksum.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0xedb8_8320 } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn bad_images_are_codes_and_leave_no_controller() {
    let case = case();
    let plan = case.motion.plan().expect("plan");
    let good = case.image.clone();
    let section = |tag: Tag, patch: &dyn Fn(&mut Vec<u8>)| {
        let (mut model, mut motion) = (model_image::encode(&case.model), encode(&plan));
        patch(if tag == Tag::Model { &mut model } else { &mut motion });
        ImageWriter::new().section(Tag::Model, model).section(Tag::Motion, motion).finish().expect("image")
    };
    let mut flipped = good.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x10;
    let mut magic = good.clone();
    magic[0] = b'X';
    // The exo on a fixed base: a valid section, not the controller's 18-coordinate model.
    let fixed = Model::from_urdf_file(common::repo("assets/urdf/exo_nominal.urdf"), Base::Fixed).expect("model");
    let fixed = ImageWriter::new()
        .section(Tag::Model, model_image::encode(&fixed))
        .section(Tag::Motion, encode(&plan))
        .finish()
        .expect("image");
    let mut trailing = section(Tag::Motion, &|m| m.push(0));
    reseal(&mut trailing);
    let cases: Vec<(&str, Vec<u8>, i32)> = vec![
        ("a flipped bit", flipped, EXO_ERR_IMAGE_CHECKSUM),
        ("a foreign magic", magic, EXO_ERR_IMAGE_FORMAT),
        ("truncated", good[..good.len() - 1].to_vec(), EXO_ERR_IMAGE_FORMAT),
        ("empty", Vec::new(), EXO_ERR_IMAGE_FORMAT),
        (
            "no motion section",
            ImageWriter::new().section(Tag::Model, model_image::encode(&case.model)).finish().expect("image"),
            EXO_ERR_IMAGE_FORMAT,
        ),
        ("a model section cut short", section(Tag::Model, &|m| m.truncate(m.len() / 2)), EXO_ERR_MODEL_SECTION),
        ("no domains", section(Tag::Motion, &|m| m[..4].copy_from_slice(&0u32.to_le_bytes())), EXO_ERR_MOTION_SECTION),
        ("a byte after the motion", trailing, EXO_ERR_MOTION_SECTION),
        ("a fixed-base model", fixed, EXO_ERR_INCOMPATIBLE),
    ];
    let frame = case.ticks[0].1;
    for (what, image, code) in cases {
        let buf = Buffer::new();
        assert_eq!(init(&buf, &image, 1e-3), code, "{what}");
        assert_eq!(step(&buf, &frame, 0.0, 0.0).0, EXO_ERR_NOT_INITIALISED, "{what}: no controller");
    }
    // A failed init over a buffer leaves it empty, and a good one then builds.
    let buf = Buffer::new();
    assert_eq!(init(&buf, &good[..10], 1e-3), EXO_ERR_IMAGE_FORMAT);
    assert_eq!(init(&buf, &good, 1e-3), EXO_OK);
}

#[test]
fn buffers_and_scalars_are_checked_before_anything_is_built() {
    let case = case();
    let image = &case.image;
    let size = exo_controller_size();
    let buf = Buffer::new();
    // SAFETY: every pointer is NULL or a live buffer of the lengths given.
    unsafe {
        assert_eq!(exo_init(ptr::null_mut(), size, image.as_ptr(), image.len(), 1e-3), EXO_ERR_NULL_POINTER);
        assert_eq!(exo_init(buf.ctrl(), size, ptr::null(), image.len(), 1e-3), EXO_ERR_NULL_POINTER);
        assert_eq!(exo_init(buf.at(1), size, image.as_ptr(), image.len(), 1e-3), EXO_ERR_MISALIGNED);
        assert_eq!(exo_init(buf.ctrl(), size - 1, image.as_ptr(), image.len(), 1e-3), EXO_ERR_BUFFER_TOO_SMALL);
        assert_eq!(exo_init(buf.ctrl(), 0, image.as_ptr(), image.len(), 1e-3), EXO_ERR_BUFFER_TOO_SMALL);
        for deadline in [0.0, -1e-3, f64::NAN, f64::NEG_INFINITY] {
            assert_eq!(
                exo_init(buf.ctrl(), size, image.as_ptr(), image.len(), deadline),
                EXO_ERR_BAD_ARGUMENT,
                "deadline {deadline}"
            );
        }
    }
    // A buffer never initialised; then dropped twice.
    let (t, frame) = case.ticks[0];
    assert_eq!(step(&buf, &frame, t, 0.0).0, EXO_ERR_NOT_INITIALISED);
    // SAFETY: the buffer's size.
    unsafe {
        assert_eq!(exo_drop(buf.ctrl()), EXO_ERR_NOT_INITIALISED);
        assert_eq!(exo_drop(ptr::null_mut()), EXO_ERR_NULL_POINTER);
        assert_eq!(exo_drop(buf.at(4)), EXO_ERR_MISALIGNED);
    }
    assert_eq!(init(&buf, image, f64::INFINITY), EXO_OK, "an infinite deadline: no check");
    // SAFETY: the buffer's size.
    unsafe {
        assert_eq!(exo_drop(buf.ctrl()), EXO_OK);
        assert_eq!(exo_drop(buf.ctrl()), EXO_ERR_NOT_INITIALISED);
    }
    assert_eq!(step(&buf, &frame, t, 0.0).0, EXO_ERR_NOT_INITIALISED, "after drop");
}

#[test]
fn null_and_misaligned_pointers_at_a_tick_write_nothing() {
    let case = case();
    let buf = Buffer::new();
    assert_eq!(init(&buf, &case.image, 1e-3), EXO_OK);
    let (t, raw) = case.ticks[0];
    let frame = ExoRawFrame::from(&raw);
    // SAFETY: zero is a valid command.
    let mut out: ExoCommand = unsafe { std::mem::zeroed() };
    out.t = -7.0;
    // Frames and commands 8-aligned inside byte buffers, and 4 bytes off.
    let mut frames = vec![0u64; std::mem::size_of::<ExoRawFrame>() / 8 + 1];
    let mut outs = vec![0u64; std::mem::size_of::<ExoCommand>() / 8 + 1];
    let frame_off = frames.as_mut_ptr().cast::<u8>().wrapping_add(4).cast::<ExoRawFrame>();
    let out_off = outs.as_mut_ptr().cast::<u8>().wrapping_add(4).cast::<ExoCommand>();
    // SAFETY: every pointer is NULL, misaligned inside a live buffer (never dereferenced: the
    // checks refuse it), or live.
    unsafe {
        assert_eq!(exo_step(ptr::null_mut(), &frame, t, 0.0, &mut out), EXO_ERR_NULL_POINTER);
        assert_eq!(exo_step(buf.ctrl(), ptr::null(), t, 0.0, &mut out), EXO_ERR_NULL_POINTER);
        assert_eq!(exo_step(buf.ctrl(), &frame, t, 0.0, ptr::null_mut()), EXO_ERR_NULL_POINTER);
        assert_eq!(exo_step(buf.ctrl(), frame_off, t, 0.0, &mut out), EXO_ERR_MISALIGNED);
        assert_eq!(exo_step(buf.ctrl(), &frame, t, 0.0, out_off), EXO_ERR_MISALIGNED);
        assert_eq!(exo_step(buf.at(8), &frame, t, 0.0, &mut out), EXO_ERR_NOT_INITIALISED);
    }
    assert_eq!(out.t, -7.0, "not written");
    assert!(outs.iter().all(|&w| w == 0), "not written");
    // The controller is intact: its first tick runs.
    assert_eq!(step(&buf, &raw, t, 0.0).0, EXO_OK);
}

/// Runs the trace's first `n` ticks through the C ABI, returning the last command.
fn run(buf: &Buffer, ticks: &[(f64, exo_control::sensing::RawFrame)]) -> ExoCommand {
    let mut last = None;
    for (t, f) in ticks {
        let (code, c) = step(buf, f, *t, 1e-5);
        assert_eq!(code, EXO_OK, "t {t}");
        last = Some(c);
    }
    last.expect("ticks")
}

/// The safe command's promises: the held torques of `last`, finite, no QP, the fault `code`.
fn assert_safe(c: &ExoCommand, last: &ExoCommand, code: i32, what: &str) {
    assert_eq!(bits(&c.u), bits(&last.u), "{what}: the last torques held");
    assert!(c.u.iter().all(|u| u.is_finite()), "{what}");
    assert_eq!(
        (c.fallback, c.qp_status, c.iterations, c.fault),
        (EXO_FALLBACK_HOLD, EXO_QP_UNSOLVED, 0, code),
        "{what}"
    );
    let bounds = exo_ffi::controller_settings().domain.torque_max_nm;
    assert!(c.u.iter().zip(bounds).all(|(u, m)| u.abs() <= m), "{what}: within bounds");
}

#[test]
fn a_non_finite_frame_gives_the_safe_command_and_the_next_tick_runs() {
    let case = case();
    let buf = Buffer::new();
    assert_eq!(init(&buf, &case.image, 1e-3), EXO_OK);
    let n = 600; // into the sitting domain's QP with torques well away from zero
    let last = run(&buf, &case.ticks[..n]);
    assert!(last.u.iter().any(|u| u.abs() > 1.0), "torques to hold");
    let (t, good) = case.ticks[n];
    let bad_frames = [
        ("a NaN joint", {
            let mut f = good;
            f.joints[3] = f64::NAN;
            f
        }),
        ("an infinite IMU rate", {
            let mut f = good;
            f.imu_rates[1] = f64::INFINITY;
            f
        }),
        ("a NaN foot force", {
            let mut f = good;
            f.foot_forces[1][2] = f64::NAN;
            f
        }),
        ("a NaN seat force", {
            let mut f = good;
            f.seat_force = Some(f64::NAN);
            f
        }),
        ("a NaN stamp", {
            let mut f = good;
            f.stamp = f64::NAN;
            f
        }),
    ];
    for (what, f) in bad_frames {
        let (code, c) = step(&buf, &f, t, 1e-5);
        assert_eq!(code, EXO_ERR_NON_FINITE, "{what}");
        assert_safe(&c, &last, EXO_ERR_NON_FINITE, what);
        assert_eq!(c.t, t, "{what}");
    }
    let (code, c) = step(&buf, &good, f64::NAN, 1e-5);
    assert_eq!(code, EXO_ERR_NON_FINITE, "a NaN t");
    assert_safe(&c, &last, EXO_ERR_NON_FINITE, "a NaN t");
    // The next good frame runs the tick, as the Rust controller does after the same refusals.
    let (code, c) = step(&buf, &good, t, 1e-5);
    assert_eq!((code, c.fault), (EXO_OK, EXO_OK));
    let (model, mut est, mut ctrl) = reference(&case);
    for (t, f) in &case.ticks[..n] {
        ctrl.step(&est.sensors(&model, f), *t).expect("reference");
    }
    let mut bad = good;
    bad.joints[3] = f64::NAN;
    assert!(ctrl.step(&est.sensors(&model, &bad), t).is_err());
    let want = *ctrl.step(&est.sensors(&model, &good), t).expect("reference");
    assert_eq!(bits(&c.u), bits(&want.u), "after the refusal, as the Rust controller");
    // A seat sensor not fitted is not read, NaN or not: the controller estimates the chair.
    let (t, next) = case.ticks[n + 1];
    let mut unfitted = ExoRawFrame::from(&next);
    (unfitted.seat_force, unfitted.seat_force_fitted) = (f64::NAN, 0);
    assert_eq!(unfitted.raw().seat_force, None);
    assert_eq!(step(&buf, &unfitted.raw(), t, 1e-5).0, EXO_OK);
}

#[test]
fn an_overrun_holds_the_last_torques_and_the_controller_resumes() {
    let case = case();
    let deadline = 1e-3;
    let buf = Buffer::new();
    assert_eq!(init(&buf, &case.image, deadline), EXO_OK);
    let n = 600;
    let last = run(&buf, &case.ticks[..n]);
    let (t, f) = case.ticks[n];
    // The previous tick took 1.5 ms of a 1 ms deadline: this one is not computed.
    for late in [1.5e-3, f64::INFINITY] {
        let (code, c) = step(&buf, &f, t, late);
        assert_eq!(code, EXO_DEADLINE_OVERRUN, "{late}");
        assert_safe(&c, &last, EXO_DEADLINE_OVERRUN, "overrun");
    }
    for nonsense in [-1e-6, f64::NAN] {
        let (code, c) = step(&buf, &f, t, nonsense);
        assert_eq!(code, EXO_ERR_BAD_ARGUMENT, "{nonsense}");
        assert_safe(&c, &last, EXO_ERR_BAD_ARGUMENT, "a bad last_tick_s");
    }
    // Exactly the deadline is not an overrun.
    let (code, _) = step(&buf, &f, t, deadline);
    assert_eq!(code, EXO_OK);
    // From there on the commands are the Rust controller's that never saw the refused calls.
    let (model, mut est, mut ctrl) = reference(&case);
    for (t, f) in &case.ticks[..=n] {
        ctrl.step(&est.sensors(&model, f), *t).expect("reference");
    }
    for (t, f) in &case.ticks[n + 1..n + 200] {
        let (code, c) = step(&buf, f, *t, 1e-5);
        let want = *ctrl.step(&est.sensors(&model, f), *t).expect("reference");
        assert_eq!(code, EXO_OK, "t {t}");
        assert_eq!(bits(&c.u), bits(&want.u), "t {t}");
    }
}

#[test]
fn every_code_has_its_name() {
    let codes = [
        (EXO_OK, "EXO_OK"),
        (EXO_DEADLINE_OVERRUN, "EXO_DEADLINE_OVERRUN"),
        (EXO_ERR_NULL_POINTER, "EXO_ERR_NULL_POINTER"),
        (EXO_ERR_MISALIGNED, "EXO_ERR_MISALIGNED"),
        (EXO_ERR_BUFFER_TOO_SMALL, "EXO_ERR_BUFFER_TOO_SMALL"),
        (EXO_ERR_NOT_INITIALISED, "EXO_ERR_NOT_INITIALISED"),
        (EXO_ERR_BAD_ARGUMENT, "EXO_ERR_BAD_ARGUMENT"),
        (EXO_ERR_IMAGE_FORMAT, "EXO_ERR_IMAGE_FORMAT"),
        (EXO_ERR_IMAGE_CHECKSUM, "EXO_ERR_IMAGE_CHECKSUM"),
        (EXO_ERR_MODEL_SECTION, "EXO_ERR_MODEL_SECTION"),
        (EXO_ERR_MOTION_SECTION, "EXO_ERR_MOTION_SECTION"),
        (EXO_ERR_INCOMPATIBLE, "EXO_ERR_INCOMPATIBLE"),
        (EXO_ERR_NON_FINITE, "EXO_ERR_NON_FINITE"),
        (EXO_ERR_SENSOR_RANGE, "EXO_ERR_SENSOR_RANGE"),
        (EXO_ERR_STALE_SENSORS, "EXO_ERR_STALE_SENSORS"),
        (EXO_ERR_INCONSISTENT_SENSORS, "EXO_ERR_INCONSISTENT_SENSORS"),
        (EXO_ERR_NUMERICAL, "EXO_ERR_NUMERICAL"),
        (EXO_ERR_PANIC, "EXO_ERR_PANIC"),
        (EXO_ERR_OTHER, "EXO_ERR_OTHER"),
        (42, "EXO_UNKNOWN"),
    ];
    for (code, name) in codes {
        // SAFETY: a static NUL-terminated string.
        assert_eq!(unsafe { CStr::from_ptr(exo_status_name(code)) }.to_str(), Ok(name));
    }
}
