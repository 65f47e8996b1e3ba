//! What a run's controller tracks and where its plant sits.
//!
//! - A pinned motion file (`Scenario::motion_file`): the controller runs on the file's model
//!   and the plant sits in the file's first knot (re-solved at another chair height).
//! - The motion library (the default, `trajectories/library/`): the plant sits as the
//!   scenario's user sits on the scenario's chair (the first knot of that user's library motion
//!   at that height); the controller, on its user's model (the plant's unless
//!   `Scenario::controller_user` says otherwise: Table 2's mismatch case), estimates the chair
//!   height from the first sensor frame ([`exo_control::chair_estimate`]) and takes its user's
//!   library motion at that estimate ([`exo_control::library::Library::select`]). It is never
//!   told the plant's chair.

use std::path::{Path, PathBuf};

use exo_control::library::{CellUse, Library};
use exo_control::Motion;
use serde::Serialize;

use crate::error::PlanError;
use crate::scenario::{Scenario, UserChoice};

/// The library's directory under the repository root.
pub const LIBRARY_DIR: &str = "trajectories/library";
/// The chair height of a library run whose scenario names none, m (the library's root cell,
/// the paper's nominal chair).
pub const DEFAULT_CHAIR_HEIGHT_M: f64 = 0.60;
/// An estimate farther than this from the plant's chair is refused, m: the controller would
/// track a motion for another chair (the grid's spacing).
pub const MAX_ESTIMATE_ERROR_M: f64 = 0.05;

/// How the controller's motion was chosen from the library (summary.json's `plan`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LibraryPlan {
    /// The user the controller is fitted to.
    pub controller_user: String,
    /// The chair height the controller estimated from its first sensor frame, m.
    pub chair_height_estimate_m: f64,
    /// The estimate less the plant's chair height, m.
    pub chair_height_estimate_error_m: f64,
    /// The cells the controller's motion came from, with their weights.
    pub cells: Vec<PlanCell>,
    /// The cells of the plant's seated pose (its user's motion at its chair).
    pub seat_cells: Vec<PlanCell>,
}

/// One library cell of a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanCell {
    /// The cell's chair height, m.
    pub chair_height_m: f64,
    /// Its weight in the blend.
    pub weight: f64,
    /// Its file, relative to the repository root.
    pub file: String,
}

fn cells(uses: &[CellUse]) -> Vec<PlanCell> {
    uses.iter()
        .map(|c| PlanCell {
            chair_height_m: c.chair_height_m,
            weight: c.weight,
            file: format!("{LIBRARY_DIR}/{}", c.file),
        })
        .collect()
}

/// The library of a repository root.
pub fn library(root: &Path) -> Result<Library, PlanError> {
    Ok(Library::load(root.join(LIBRARY_DIR))?)
}

/// The library user name of the plant (`None` for a URDF path).
fn plant_user(scenario: &Scenario) -> Option<&str> {
    match &scenario.user {
        UserChoice::Named(n) => Some(n.as_str()),
        UserChoice::Path(_) => None,
    }
}

/// The user the controller is fitted to: the scenario's `controller_user`, else the plant's.
pub fn controller_user(scenario: &Scenario) -> Result<String, PlanError> {
    match (&scenario.controller_user, plant_user(scenario)) {
        (Some(u), _) => Ok(u.clone()),
        (None, Some(u)) => Ok(u.to_string()),
        (None, None) => Err(PlanError::UnnamedUser(scenario.user.name())),
    }
}

/// The plant's seat: its user's library motion at the scenario's chair (the controller's user
/// for a plant given as a URDF path). Returns the motion and the cells.
pub fn seat(lib: &Library, scenario: &Scenario, chair_height: f64) -> Result<(Motion, Vec<PlanCell>), PlanError> {
    let user = match plant_user(scenario) {
        Some(u) => u.to_string(),
        None => controller_user(scenario)?,
    };
    let s = lib.select(scenario.motion.name(), &user, chair_height)?;
    Ok((s.motion, cells(&s.cells)))
}

/// The controller's motion at its estimate of the chair (`estimate`, m) on a plant whose chair
/// is `actual` m high.
pub fn controller_motion(
    lib: &Library,
    scenario: &Scenario,
    estimate: f64,
    actual: f64,
    seat_cells: Vec<PlanCell>,
) -> Result<(Motion, LibraryPlan), PlanError> {
    if !estimate.is_finite() || (estimate - actual).abs() > MAX_ESTIMATE_ERROR_M {
        return Err(PlanError::Estimate { estimate, actual, bound: MAX_ESTIMATE_ERROR_M });
    }
    let user = controller_user(scenario)?;
    let s = lib.select(scenario.motion.name(), &user, estimate)?;
    let plan = LibraryPlan {
        controller_user: user,
        chair_height_estimate_m: estimate,
        chair_height_estimate_error_m: estimate - actual,
        cells: cells(&s.cells),
        seat_cells,
    };
    Ok((s.motion, plan))
}

/// The controller's model file of a library plan: its user's URDF under `root`.
pub fn controller_urdf(root: &Path, user: &str) -> PathBuf {
    UserChoice::Named(user.to_string()).urdf(root)
}
