//! exo-sim: the closed-loop sit-to-stand simulator and the `exo-sim` command line.
//!
//! - [`plant`]: the exo-system's constrained dynamics (eq. 1-2, 6), its sensors and the
//!   contact-violation record;
//! - [`scenario`]: what a run simulates (motion, user model, chair height, user force,
//!   spasticity, torque deficiency);
//! - [`initial`]: the seated pose on a chair of any height;
//! - [`plan`]: the controller's motion (a pinned file, or the motion library at the chair it
//!   estimates) and the plant's seat;
//! - [`closed_loop`]: the plant under the controller at 1 kHz;
//! - [`metrics`]: Section VII-A's metrics and the success rule (`summary.json`);
//! - [`outputs`]: the run's files (`summary.json`, `report.md`, plots, `run.mcap`);
//! - [`robustness`]: the robustness study of Sections VI-C, VII and VIII (`exo-sim robustness`);
//! - [`envelope`]: success by chair height x user x motion on both plants (`exo-sim envelope`);
//! - [`stability`]: Section VI-C's linearisation of the closed loop under SP;
//! - [`model_summary`]: `exo-sim model`.
#![warn(missing_docs)]

pub mod closed_loop;
pub mod envelope;
pub mod error;
pub mod faults;
pub mod initial;
pub mod loop_plant;
pub mod metrics;
pub mod model_summary;
pub mod outputs;
pub mod plan;
pub mod plant;
pub mod rapier_plant;
pub mod robustness;
pub mod run;
pub mod scenario;
pub mod stability;
