//! The `/motion/meta` message: the model, user, chair, friction, feet, optimiser and units.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::plan::{Friction, SupportPolygon, SupportPolygons};

/// The model a motion was made from.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct UrdfRef {
    /// Repository-relative path with `/`.
    pub file: String,
    /// SHA-256 of the file's bytes, lowercase hex.
    pub sha256: String,
}

/// The user of the motion's model.
#[derive(Debug, Clone, PartialEq)]
pub struct User {
    /// Name (e.g. the Table 1 user).
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Height, m.
    pub height_m: f64,
}

/// Feet placement: the sole centres in the world, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feet {
    /// Right sole centre.
    pub r_sole_m: [f64; 3],
    /// Left sole centre.
    pub l_sole_m: [f64; 3],
}

/// The optimiser's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Solver {
    /// E.g. `ipopt`.
    pub name: String,
    /// The solver's return status.
    pub status: String,
    /// Final objective.
    pub objective: f64,
    /// Iterations.
    pub iterations: u64,
    /// Wall time, s.
    pub solve_time_s: f64,
}

/// The `/motion/meta` message.
#[derive(Debug, Clone, PartialEq)]
pub struct Meta {
    /// Motion name, e.g. `chair_to_stand`.
    pub name: String,
    /// Version of the pipeline that wrote the file.
    pub pipeline_version: String,
    /// Format version ([`FORMAT_VERSION`](super::format::FORMAT_VERSION)).
    pub format_version: u64,
    /// The 18 coordinate names, equal to [`EXO_JOINT_ORDER`](exo_dynamics::EXO_JOINT_ORDER).
    pub q_names: Vec<String>,
    /// The model.
    pub urdf: UrdfRef,
    /// The user.
    pub user: User,
    /// Chair height, m.
    pub chair_height_m: f64,
    /// Friction.
    pub friction: Friction,
    /// Support polygons.
    pub support_polygons: SupportPolygons,
    /// Feet placement.
    pub feet: Feet,
    /// The sitting point on the chair, world, m.
    pub chair_point_m: [f64; 3],
    /// Table 10's bound on the chair's |dF_z/dt| for this motion, N/s (> 0).
    pub chair_force_rate_n_s: f64,
    /// Table 12's polygon for the CoM at the last knot.
    pub final_com_polygon: SupportPolygon,
    /// The optimiser's result.
    pub solver: Solver,
    /// [`FEEDFORWARD_INTERPOLATION`](super::format::FEEDFORWARD_INTERPOLATION).
    pub feedforward_interpolation: String,
    /// Field -> unit, as the file states them.
    pub units: BTreeMap<String, String>,
}
