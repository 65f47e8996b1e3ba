//! The controller on its two QP backends (issue 19): the same sensor frames through a
//! controller on Clarabel at tight tolerances and one on the embedded dual active-set solver
//! give the same torques (max |du| / max(1 N m, |u|) <= 1e-6), the same QP status, fallback and
//! stage, at every knot of both committed motions replayed as sensor frames, including the
//! stopping stage's SP ticks after the last knot.
#![cfg(feature = "std")]

mod common;

use std::path::{Path, PathBuf};

use exo_control::controller::{Command, Controller, ControllerSettings, DomainSettings, Phase, Sensors};
use exo_control::motion::Motion;
use exo_control::qp::{QpBackend, QpSettings, QpStatus};
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

use common::replay::{knots, sensors};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn controller(model: &Model, motion: &Motion, backend: QpBackend) -> Controller {
    // Clarabel as the reference: gaps and feasibility far below the 1e-6 compared.
    let qp = QpSettings {
        max_iter: 200,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-11,
        iterative_refinement: true,
        ..DomainSettings::default().qp
    };
    let domain = DomainSettings { qp, backend, ..DomainSettings::default() };
    let settings = ControllerSettings { domain, ..ControllerSettings::default() };
    Controller::new(model, &motion.plan().expect("plan"), &settings).expect("controller")
}

/// A status as the fallbacks see it: solved (Clarabel's AlmostSolved is solved to its reduced
/// tolerances) or how it failed.
fn outcome(s: QpStatus) -> QpStatus {
    match s {
        QpStatus::AlmostSolved => QpStatus::Solved,
        other => other,
    }
}

fn compare(file: &str) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = Motion::load(repo(file)).expect("motion");
    let mut clarabel = controller(&model, &motion, QpBackend::Clarabel);
    let mut embedded = controller(&model, &motion, QpBackend::Embedded);
    let mut frames: Vec<_> = knots(&motion).into_iter().map(|(_, sitting, k)| (k, sitting, k.t)).collect();
    // 200 ticks of the last knot after the motion's end: the SP stage.
    let last = frames.last().copied().expect("knots");
    frames.extend((1..=200).map(|j| (last.0, false, last.2 + 1e-3 * f64::from(j))));
    let (mut worst, mut stopping) = (0.0f64, 0);
    for (k, sitting, t) in frames {
        let s = Sensors { stamp: t, ..sensors(k, sitting) };
        let a: Command = *clarabel.step(&s, t).expect("clarabel step");
        let b: Command = *embedded.step(&s, t).expect("embedded step");
        assert_eq!((a.phase, a.domain, a.fallback), (b.phase, b.domain, b.fallback), "{file} t {t}");
        assert_eq!(outcome(a.status), outcome(b.status), "{file} t {t}");
        for (ua, ub) in a.u.iter().zip(&b.u) {
            worst = worst.max((ua - ub).abs() / ua.abs().max(1.0));
        }
        stopping += usize::from(a.phase == Phase::Stopping);
    }
    println!("{file}: max |du| / max(1, |u|) = {worst:.2e} over the replay ({stopping} SP ticks)");
    assert!(stopping >= 200, "{file}: the replay reaches the SP stage");
    assert!(worst <= 1e-6, "{file}: the backends' torques differ by {worst:.2e}");
}

#[test]
fn chair_to_stand_on_both_backends() {
    compare("trajectories/chair_to_stand.mcap");
}

#[test]
fn chair_to_crouch_to_stand_on_both_backends() {
    compare("trajectories/chair_to_crouch_to_stand.mcap");
}
