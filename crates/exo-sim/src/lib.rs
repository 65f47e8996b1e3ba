//! exo-sim: the closed-loop sit-to-stand simulator and the `exo-sim` command line.
//!
//! - [`plant`]: the exo-system's constrained dynamics (eq. 1-2, 6), its sensors and the
//!   contact-violation record;
//! - [`scenario`]: what a run simulates (motion, user model, chair height, user force,
//!   spasticity, torque deficiency);
//! - [`initial`]: the seated pose on a chair of any height;
//! - [`closed_loop`]: the plant under the controller at 1 kHz;
//! - [`metrics`]: Section VII-A's metrics and the success rule (`summary.json`);
//! - [`outputs`]: the run's files (`summary.json`, `report.md`, plots, `run.mcap`);
//! - [`robustness`]: the robustness study of Sections VI-C, VII and VIII (`exo-sim robustness`);
//! - [`stability`]: Section VI-C's linearisation of the closed loop under SP;
//! - [`model_summary`]: `exo-sim model`.
#![warn(missing_docs)]

pub mod closed_loop;
pub mod faults;
pub mod initial;
pub mod loop_plant;
pub mod metrics;
pub mod model_summary;
pub mod outputs;
pub mod plant;
pub mod rapier_plant;
pub mod robustness;
pub mod scenario;
pub mod stability;
