//! Shared by exo-ffi's tests: the committed chair-to-stand motion as a firmware image and as the
//! raw sensor frames of a 1 kHz loop through its knots, the Rust controller the C ABI must match, and an aligned
//! buffer for a controller.
#![allow(dead_code)] // each test file uses part of it

use std::alloc::{alloc_zeroed, dealloc, Layout};
use std::path::{Path, PathBuf};

use exo_control::controller::Controller;
use exo_control::image::{ImageWriter, Tag};
use exo_control::motion::{Knot, Motion};
use exo_control::plan::image::encode;
use exo_control::sensing::{BaseEstimator, RawFrame};
use exo_dynamics::urdf::Base;
use exo_dynamics::{model_image, Model, EXO_NU as NU};
use exo_ffi::{exo_controller_align, exo_controller_size, exo_drop, ExoController};

/// A path in the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// The motion the tests replay.
pub const MOTION: &str = "trajectories/chair_to_stand.mcap";

/// A motion's image and its knots as raw frames.
pub struct Case {
    /// The model the image holds (from the committed URDF).
    pub model: Model,
    /// The motion.
    pub motion: Motion,
    /// The firmware image of model and motion.
    pub image: Vec<u8>,
    /// (t, frame) at every tick of a 1 kHz loop over the motion, in time order.
    pub ticks: Vec<(f64, RawFrame)>,
}

/// The committed URDF and `MOTION` as a [`Case`].
pub fn case() -> Case {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo(MOTION)).expect("motion");
    let plan = motion.plan().expect("plan");
    let image = ImageWriter::new()
        .section(Tag::Model, model_image::encode(&model))
        .section(Tag::Motion, encode(&plan))
        .finish()
        .expect("image");
    let mut ticks = Vec::new();
    for d in &motion.domains {
        let sitting = d.wrench_len() == 15;
        let Some(first) = d.knots.first() else { continue };
        // 1 kHz from the domain's start; its end is the next domain's first tick (the last
        // domain's end its last).
        for pair in d.knots.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let k0 = ((a.t - first.t) / TICK_S).ceil() as usize;
            let mut k = k0;
            while first.t + k as f64 * TICK_S < b.t {
                let t = first.t + k as f64 * TICK_S;
                let (q, qdot, wrench) = between(a, b, t);
                ticks.push((t, frame(&q, &qdot, &wrench, sitting, t)));
                k += 1;
            }
        }
    }
    if let Some(k) = motion.domains.last().and_then(|d| d.knots.last()) {
        ticks.push((k.t, frame(&k.q, &k.qdot, &k.wrench, false, k.t)));
    }
    Case { model, motion, image, ticks }
}

/// The control period of the trace, s.
pub const TICK_S: f64 = 1e-3;

/// The state at `t` between knots `a` and `b`: q and qdot on the cubic Hermite curve through
/// both knots' q and qdot (so the rates explain the positions, as the watchdog checks), the
/// wrench linear.
fn between(a: &Knot, b: &Knot, t: f64) -> ([f64; 18], [f64; 18], Vec<f64>) {
    let h = b.t - a.t;
    let s = (t - a.t) / h;
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
    let (d00, d10, d01, d11) = (6.0 * s2 - 6.0 * s, 3.0 * s2 - 4.0 * s + 1.0, -6.0 * s2 + 6.0 * s, 3.0 * s2 - 2.0 * s);
    let (mut q, mut qdot) = ([0.0; 18], [0.0; 18]);
    for i in 0..18 {
        q[i] = h00 * a.q[i] + h10 * h * a.qdot[i] + h01 * b.q[i] + h11 * h * b.qdot[i];
        qdot[i] = (d00 * a.q[i] + d10 * h * a.qdot[i] + d01 * b.q[i] + d11 * h * b.qdot[i]) / h;
    }
    let wrench = a.wrench.iter().zip(&b.wrench).map(|(x, y)| x + s * (y - x)).collect();
    (q, qdot, wrench)
}

/// The raw frame of a knot's state: encoders and IMU as the state says, the feet's Fz spread
/// evenly over their corners, a seat sensor reading the chair's Fz (0 standing).
fn frame(q: &[f64; 18], qdot: &[f64; 18], wrench: &[f64], sitting: bool, stamp: f64) -> RawFrame {
    let mut joints = [0.0; NU];
    let mut joint_rates = [0.0; NU];
    joints.copy_from_slice(&q[6..]);
    joint_rates.copy_from_slice(&qdot[6..]);
    let fz = |k: usize| wrench.get(k).copied().unwrap_or(0.0) / 4.0;
    RawFrame {
        joints,
        joint_rates,
        imu_angles: [q[3], q[4], q[5]],
        imu_rates: [qdot[3], qdot[4], qdot[5]],
        foot_forces: [[fz(2); 4], [fz(8); 4]],
        seat_force: Some(if sitting { wrench[14] } else { 0.0 }),
        stamp,
    }
}

/// The Rust controller the C ABI wraps, built from the image's sections as `exo_init` builds
/// it, and its estimator.
pub fn reference(case: &Case) -> (Model, BaseEstimator, Controller) {
    let plan = case.motion.plan().expect("plan");
    let settings = exo_ffi::controller_settings();
    let estimator = BaseEstimator::from_plan(&case.model, &plan).expect("estimator");
    let controller = Controller::new(&case.model, &plan, &settings).expect("controller");
    (case.model.clone(), estimator, controller)
}

/// A zeroed heap buffer of `exo_controller_size()` bytes (or `len`) aligned to
/// `exo_controller_align()`; dropping it drops a live controller in it first.
pub struct Buffer {
    ptr: *mut u8,
    layout: Layout,
}

impl Buffer {
    /// The buffer a controller needs.
    pub fn new() -> Buffer {
        Buffer::with_len(exo_controller_size())
    }

    /// A buffer of `len` bytes, aligned to `exo_controller_align()`.
    pub fn with_len(len: usize) -> Buffer {
        let layout = Layout::from_size_align(len.max(1) + 64, exo_controller_align().max(64)).expect("layout");
        // SAFETY: a non-zero size.
        let ptr = unsafe { alloc_zeroed(layout) };
        assert!(!ptr.is_null());
        Buffer { ptr, layout }
    }

    /// The controller pointer (offset `at` bytes from the aligned start).
    pub fn at(&self, at: usize) -> *mut ExoController {
        self.ptr.wrapping_add(at).cast()
    }

    /// The controller pointer.
    pub fn ctrl(&self) -> *mut ExoController {
        self.at(0)
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the buffer is the controller's size; a not-live one reports it and stays.
        unsafe { exo_drop(self.ctrl()) };
        // SAFETY: allocated with this layout.
        unsafe { dealloc(self.ptr, self.layout) };
    }
}

/// `exo_init` on `buf` with `image`.
pub fn init(buf: &Buffer, image: &[u8], deadline_s: f64) -> i32 {
    // SAFETY: the buffer has `exo_controller_size()` bytes; the image is a live slice.
    unsafe { exo_ffi::exo_init(buf.ctrl(), exo_controller_size(), image.as_ptr(), image.len(), deadline_s) }
}

/// `exo_step` on `buf`: the code and the command (zeroed where it was not written).
pub fn step(buf: &Buffer, frame: &RawFrame, t: f64, last_tick_s: f64) -> (i32, exo_ffi::ExoCommand) {
    let frame = exo_ffi::ExoRawFrame::from(frame);
    // SAFETY: zero is a valid `ExoCommand` (plain numbers).
    let mut out: exo_ffi::ExoCommand = unsafe { std::mem::zeroed() };
    // SAFETY: the buffer's size; frame and out are live locals.
    let code = unsafe { exo_ffi::exo_step(buf.ctrl(), &frame, t, last_tick_s, &mut out) };
    (code, out)
}

/// The bits of torques, for exact comparisons.
pub fn bits(u: &[f64]) -> Vec<u64> {
    u.iter().map(|v| v.to_bits()).collect()
}
