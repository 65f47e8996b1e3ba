//! exo-sim: the closed-loop sit-to-stand simulator and the `exo-sim` command line.
//!
//! NOTE: today it holds the model summary (`exo-sim model`); the simulator proper arrives
//! with the exo-sim issue.
#![warn(missing_docs)]

pub mod model_summary;
pub mod plant;
