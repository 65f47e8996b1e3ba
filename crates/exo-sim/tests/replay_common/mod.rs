//! Closed-loop runs recorded as their controller's inputs, and controllers to replay them into:
//! the frames `Controller::step` read each tick (`Sample::input`), the controller's model and
//! motion (the library's blend for the run's chair and user).
#![allow(dead_code)] // each test file uses part of it

use std::path::{Path, PathBuf};

use exo_control::controller::{Controller, ControllerSettings, DomainSettings};
use exo_control::qp::{QpBackend, QpSettings};
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;
use exo_sim::closed_loop::{simulate, Run, RunSettings};
use exo_sim::scenario::Scenario;

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Clarabel as the reference: gaps and feasibility far below the 1e-6 the backends are compared
/// to (1000 times tighter than exo-control's tests/qp_backends.rs: with the QP's friction rows
/// active where the plan's are, 1e-10 left a spastic run's first tick 1e-5 apart).
pub fn tight_qp() -> QpSettings {
    QpSettings {
        max_iter: 200,
        tol_gap_abs: 1e-13,
        tol_gap_rel: 1e-14,
        tol_feas: 1e-13,
        iterative_refinement: true,
        ..DomainSettings::default().qp
    }
}

/// The controller's settings on `backend`, Clarabel's tolerances `qp`.
pub fn settings(backend: QpBackend, qp: QpSettings) -> ControllerSettings {
    let domain = DomainSettings { qp, backend, ..DomainSettings::default() };
    ControllerSettings { domain, ..ControllerSettings::default() }
}

/// A run and its controller's model.
pub struct Recording {
    pub run: Run,
    pub model: Model,
}

impl Recording {
    /// The closed loop of `scenario` on the ideal plant with the controller at `controller`.
    pub fn of(scenario: &Scenario, controller: ControllerSettings) -> Recording {
        let settings = RunSettings { controller, ..RunSettings::default() };
        let run = simulate(&root(), scenario, &settings, &mut |_| {}).expect("run");
        let urdf = root().join(&run.motion.meta.urdf.file);
        run.motion.check_urdf(&urdf).expect("the controller's model is its motion's");
        let model = Model::from_urdf_file(&urdf, Base::Floating).expect("model");
        Recording { run, model }
    }

    /// A fresh controller of the run's motion with `settings`.
    pub fn controller(&self, settings: &ControllerSettings) -> Controller {
        Controller::new(&self.model, &self.run.motion.plan().expect("plan"), settings).expect("controller")
    }
}
