//! What the controller allocates, once, at construction: the bytes a firmware's one-time init
//! arena must hold (lib.rs docs, "Allocation"), for both nominal motions on the embedded QP
//! backend, counted by the counting allocator; and the tick after it allocates nothing.
//!
//! Counted: the [`Plan`] decoded from a firmware image (its bytes live: what the motion section
//! unpacks into beside the knots it borrows in place) and
//! `Controller::new` on it: every byte it allocates (a bump arena that never frees must hold
//! them all), the most live at once (an arena that frees) and what stays live. The counts are
//! deterministic for one build; the bound (2 %) leaves room for a toolchain whose `Vec` growth
//! or nalgebra's storage differ, and is small against the figures reported. What the plan and the
//! controller keep must fit the firmware's RAM budget (DESIGN.md: 256 KiB for static, heap and
//! stack) together with the `Controller` itself (its inline size).
#![cfg(feature = "std")]

use std::path::{Path, PathBuf};

use exo_control::controller::{Controller, ControllerSettings};
use exo_control::motion::Motion;
use exo_control::plan::image::{decode, encode};
use exo_control::plan::Plan;
use exo_control::qp::QpBackend;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

mod common;
use common::{allocations, bytes, replay, Bytes};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// The bytes of the plan and of the controller built on it; asserts the ticks over every knot
/// allocate nothing.
fn arena(file: &str) -> (Bytes, Bytes) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo(file)).expect("motion");
    // The plan as firmware holds it: decoded from the image's motion section in memory aligned as
    // flash is (its knots borrowed in place).
    let section = encode(&motion.plan().expect("plan"));
    let mut buf = vec![0u8; section.len() + 8];
    let at = buf.as_ptr().align_offset(8);
    buf[at..at + section.len()].copy_from_slice(&section);
    let (plan, plan_bytes): (Plan, _) = bytes(|| decode(&buf[at..at + section.len()]).expect("plan").0);
    let mut settings = ControllerSettings::default();
    settings.domain.backend = QpBackend::Embedded;
    let (ctrl, ctrl_bytes) = bytes(|| Controller::new(&model, &plan, &settings).expect("controller"));
    let mut ctrl = ctrl;
    for (_, sitting, k) in replay::knots(&motion) {
        let s = replay::sensors(k, sitting);
        let n = allocations(|| ctrl.step(&s, k.t).map(|c| c.u));
        assert_eq!(n, 0, "{file}: tick at {}", k.t);
    }
    println!(
        "{file}: plan {plan_bytes:?}, controller {ctrl_bytes:?}, inline {} bytes",
        std::mem::size_of::<Controller>()
    );
    (plan_bytes, ctrl_bytes)
}

/// The firmware's RAM, bytes (DESIGN.md's budgets).
const RAM_BUDGET: usize = 256 * 1024;

/// The plan, what the controller keeps and the `Controller` itself fit the RAM budget (the
/// stack besides is the firmware's).
fn fits(what: &str, plan: Bytes, ctrl: Bytes) {
    let ram = plan.live + ctrl.live + std::mem::size_of::<Controller>();
    assert!(ram <= RAM_BUDGET, "{what}: {ram} bytes kept, over the {RAM_BUDGET} of the budget");
}

/// `got` is `want` within 2 %.
fn near(what: &str, got: usize, want: usize) {
    let err = got.abs_diff(want) as f64 / want as f64;
    assert!(err <= 0.02, "{what}: {got} bytes, reported {want} (off by {:.1} %)", 100.0 * err);
}

#[test]
fn chair_to_stand_init_arena() {
    let (plan, ctrl) = arena("trajectories/chair_to_stand.mcap");
    near("chair_to_stand plan, live", plan.live, 4_421);
    near("chair_to_stand controller, total", ctrl.total, 682_921);
    near("chair_to_stand controller, peak", ctrl.peak, 242_836);
    near("chair_to_stand controller, live", ctrl.live, 206_740);
    fits("chair_to_stand", plan, ctrl);
}

#[test]
fn chair_to_crouch_to_stand_init_arena() {
    let (plan, ctrl) = arena("trajectories/chair_to_crouch_to_stand.mcap");
    near("chair_to_crouch_to_stand plan, live", plan.live, 6_471);
    near("chair_to_crouch_to_stand controller, total", ctrl.total, 682_937);
    near("chair_to_crouch_to_stand controller, peak", ctrl.peak, 242_852);
    near("chair_to_crouch_to_stand controller, live", ctrl.live, 206_740);
    fits("chair_to_crouch_to_stand", plan, ctrl);
}
