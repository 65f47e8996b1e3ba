//! The messages as serde reads them, before any check.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::json::Num;
use super::meta::UrdfRef;

#[derive(Deserialize)]
pub(super) struct WireDomain {
    pub(super) name: String,
    pub(super) index: u64,
    pub(super) t_start: Num,
    pub(super) duration: Num,
    pub(super) knots: u64,
    pub(super) contacts: Vec<String>,
    pub(super) guard: String,
    pub(super) zmp_polygon: String,
    pub(super) bezier_degree: u64,
}

#[derive(Deserialize)]
pub(super) struct WireUser {
    pub(super) name: String,
    pub(super) mass_kg: Num,
    pub(super) height_m: Num,
}

#[derive(Deserialize)]
pub(super) struct WireFriction {
    pub(super) mu_feet: Num,
    pub(super) mu_chair: Num,
    pub(super) gamma_feet_m: Num,
}

#[derive(Deserialize)]
pub(super) struct WirePolygons {
    pub(super) sp_both: Vec<Vec<Num>>,
    pub(super) sp_both_opt: Vec<Vec<Num>>,
    pub(super) sp_feet: Vec<Vec<Num>>,
    pub(super) sp_feet_opt: Vec<Vec<Num>>,
    pub(super) sp_feet_ss: Vec<Vec<Num>>,
}

#[derive(Deserialize)]
pub(super) struct WireFeet {
    pub(super) r_sole_m: Vec<Num>,
    pub(super) l_sole_m: Vec<Num>,
}

#[derive(Deserialize)]
pub(super) struct WireSolver {
    pub(super) name: String,
    pub(super) status: String,
    pub(super) objective: Num,
    pub(super) iterations: u64,
    pub(super) solve_time_s: Num,
}

#[derive(Deserialize)]
pub(super) struct WireMeta {
    pub(super) format: String,
    pub(super) format_version: u64,
    pub(super) name: String,
    pub(super) pipeline_version: String,
    pub(super) q_names: Vec<String>,
    pub(super) domains: Vec<WireDomain>,
    pub(super) urdf: UrdfRef,
    pub(super) user: WireUser,
    pub(super) chair_height_m: Num,
    pub(super) friction: WireFriction,
    pub(super) support_polygons: WirePolygons,
    pub(super) feet: WireFeet,
    pub(super) chair_point_m: Vec<Num>,
    pub(super) chair_force_rate_n_s: Num,
    pub(super) final_com_polygon: String,
    pub(super) solver: WireSolver,
    pub(super) feedforward_interpolation: String,
    pub(super) units: BTreeMap<String, String>,
}

#[derive(Deserialize)]
pub(super) struct WireKnot {
    pub(super) index: u64,
    pub(super) t: Num,
    pub(super) q: Vec<Num>,
    pub(super) qdot: Vec<Num>,
    pub(super) qddot: Vec<Num>,
    pub(super) u: Vec<Num>,
    pub(super) zeta_world: Vec<Num>,
    pub(super) zeta_torso: Vec<Num>,
    pub(super) wrench: Vec<Num>,
    pub(super) zmp: Vec<Num>,
    pub(super) com: Vec<Num>,
}

#[derive(Deserialize)]
pub(super) struct WireTerm {
    pub(super) row: u64,
    pub(super) i: u64,
    pub(super) j: u64,
    pub(super) coef: Num,
}

#[derive(Deserialize)]
pub(super) struct WireVc {
    pub(super) outputs: Vec<String>,
    pub(super) h0: Vec<Vec<Num>>,
    pub(super) quadratic: Vec<WireTerm>,
    pub(super) metrics: BTreeMap<String, Num>,
}

#[derive(Deserialize)]
pub(super) struct WireBezier {
    pub(super) outputs: Vec<String>,
    pub(super) degree: u64,
    pub(super) coefficients: Vec<Vec<Num>>,
    pub(super) t_start: Num,
    pub(super) duration: Num,
    pub(super) fit_error: Vec<Num>,
}
