//! exo-sim: the closed-loop sit-to-stand simulator and the `exo-sim` command line.
//!
//! - [`error`]: the errors of a run (a leaf: every layer imports it, it imports none of them);
//! - [`scenario`]: what a run simulates (motion, user model, chair height, user force,
//!   spasticity, torque deficiency, the sensor and actuator [`scenario::faults`]) and the
//!   option parsers;
//! - [`plants`]: the exo-system's two plants behind one trait: the ideal plant (constrained
//!   dynamics, eq. 1-2, 6) and the rapier plant (contacts that slip and lift off);
//! - [`initial`]: the seated pose on a chair of any height;
//! - [`plan`]: the controller's motion (a pinned file, or the motion library at the chair it
//!   estimates) and the plant's seat;
//! - [`closed_loop`]: the plant, the sensing, the controller, the actuation and the user
//!   wired at 1 kHz;
//! - [`metrics`]: Section VII-A's metrics and the success rule (`summary.json`);
//! - [`outcome`]: how a run ended (stood, aborted safely, fell), from its summary;
//! - [`outputs`]: the run's files (`summary.json`, `report.md`, plots, `run.mcap`);
//! - [`run`]: one run from a scenario to its files, what `exo-sim stand` and `exo.simulate` call;
//! - [`robustness`]: the robustness study of Sections VI-C, VII and VIII (`exo-sim robustness`);
//! - [`envelope`]: success by chair height x user x motion on both plants (`exo-sim envelope`);
//! - [`stability`]: Section VI-C's linearisation of the closed loop under SP;
//! - [`model_summary`]: `exo-sim model`;
//! - [`image_export`]: a motion and its model as a firmware image (`exo-sim export-image`).
#![warn(missing_docs)]

pub mod campaign;
pub mod closed_loop;
pub mod envelope;
pub mod error;
pub mod image_export;
pub mod initial;
pub mod metrics;
pub mod model_summary;
pub mod outcome;
pub mod outputs;
pub mod plan;
pub mod plants;
pub mod robustness;
pub mod run;
pub mod scenario;
pub mod stability;
