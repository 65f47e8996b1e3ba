//! The summary of a model that `exo-sim model` prints: degrees of freedom, the joint table
//! with limits (hardware from the URDF, optimisation bounds of Table 7 from the sidecar),
//! body masses, total mass, standing CoM height and frames.

use exo_dynamics::urdf::{Base, UrdfError};
use exo_dynamics::{center_of_mass, frame_placement, Data, JointKind, Model};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why the summary could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SummaryError {
    /// The URDF did not load.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The limits sidecar could not be read or parsed.
    #[error("limits sidecar {path}: {message}")]
    Sidecar {
        /// Its path.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The model lacks a frame the summary needs.
    #[error("model has no frame '{0}'")]
    MissingFrame(&'static str),
    /// A dynamics call failed, or the model does not have the exo's joints in order.
    #[error("dynamics: {0}")]
    Dynamics(#[from] exo_dynamics::DynError),
}

/// One joint's optimisation bounds (Table 7) and torque limits (Table 8) from `limits.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct SidecarJoint {
    /// Table 7 lower bound, rad.
    pub opt_lower_rad: f64,
    /// Table 7 upper bound, rad.
    pub opt_upper_rad: f64,
    /// Table 8 maximum torque, N m.
    pub torque_max_nm: f64,
    /// Table 8 nominal torque, N m.
    pub torque_nominal_nm: f64,
}

#[derive(Debug, Deserialize)]
struct Sidecar {
    joints: BTreeMap<String, SidecarJoint>,
}

/// Reads the limits sidecar (`limits.json` beside the URDFs).
pub fn read_sidecar(path: &Path) -> Result<BTreeMap<String, SidecarJoint>, SummaryError> {
    let err = |message: String| SummaryError::Sidecar { path: path.to_path_buf(), message };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let s: Sidecar = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    Ok(s.joints)
}

/// The standing configuration: all joints at zero, the base raised so the soles touch z = 0.
pub fn standing_configuration(model: &Model, data: &mut Data) -> Result<Vec<f64>, SummaryError> {
    let mut q = vec![0.0; model.nq()];
    let sole = model.frame_id("l_sole").ok_or(SummaryError::MissingFrame("l_sole"))?;
    let z = frame_placement(model, data, &q, sole)?.translation.z;
    if model.has_floating_base() {
        q[2] = -z;
    }
    Ok(q)
}

/// The summary text of the floating-base model in `urdf` (with the sidecar beside it, if any).
/// The model must have the exo-system's coordinates ([`exo_dynamics::EXO_JOINT_ORDER`]).
pub fn summary(urdf: &Path) -> Result<String, SummaryError> {
    let model = Model::from_urdf_file(urdf, Base::Floating)?;
    model.check_joint_order(&exo_dynamics::EXO_JOINT_ORDER)?;
    let sidecar_path = urdf.with_file_name("limits.json");
    let sidecar = if sidecar_path.exists() { Some(read_sidecar(&sidecar_path)?) } else { None };
    let mut data = Data::new(&model);
    let q = standing_configuration(&model, &mut data)?;
    let com = center_of_mass(&model, &mut data, &q)?;

    let mut s = String::new();
    let deg = f64::to_degrees;
    let _ = writeln!(s, "model        {}", urdf.display());
    let _ = writeln!(
        s,
        "DoF          nq = {}, nv = {} (6 floating-base + {} actuated)",
        model.nq(),
        model.nv(),
        model.nv() - 6
    );
    let _ = writeln!(s, "total mass   {:.3} kg", model.total_mass());
    let _ = writeln!(s, "standing CoM height {:.4} m (all joints 0, soles on z = 0)", com.z);
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>2}  {:<18} {:<9} {:>24} {:>9} {:>21} {:>9} {:>9} {:>15}",
        "q", "joint", "type", "axis", "body kg", "hardware deg", "max N m", "nom N m", "opt deg"
    );
    for (k, name) in model.joint_names().enumerate() {
        let i = k + 1;
        let joint = model.joint(i).copied();
        let (kind, axis) = match joint {
            Some(j) => (if j.kind() == JointKind::Revolute { "revolute" } else { "prismatic" }, *j.axis()),
            None => continue,
        };
        let mass = model.inertia(i).map_or(0.0, |b| b.mass);
        let lim = model.limits(k).copied().unwrap_or_default();
        let hw = if lim.lower.is_finite() {
            format!("[{:7.1}, {:6.1}]", deg(lim.lower), deg(lim.upper))
        } else {
            "free".to_string()
        };
        let effort = if lim.effort.is_finite() { format!("{:.0}", lim.effort) } else { "-".to_string() };
        let side = sidecar.as_ref().and_then(|m| m.get(name));
        let opt =
            side.map_or("-".to_string(), |j| format!("[{:.1}, {:.1}]", deg(j.opt_lower_rad), deg(j.opt_upper_rad)));
        let nominal = side.map_or("-".to_string(), |j| format!("{:.0}", j.torque_nominal_nm));
        let _ = writeln!(
            s,
            "{k:>2}  {name:<18} {kind:<9} [{:7.4}, {:7.4}, {:7.4}] {mass:>9.3} {hw:>21} {effort:>9} {nominal:>9} {opt:>15}",
            axis.x, axis.y, axis.z
        );
    }
    let _ = writeln!(s, "(Table 8 maximum torque from the URDF effort, nominal and Table 7 bounds from limits.json)");
    let _ = writeln!(s);
    let _ =
        writeln!(s, "frames ({}): every URDF link, its own mass and its position standing (m):", model.frames().len());
    for (k, f) in model.frames().iter().enumerate() {
        let p = frame_placement(&model, &mut data, &q, exo_dynamics::FrameId(k))?.translation;
        let body = model.joint_names().nth(f.parent.wrapping_sub(1)).unwrap_or("universe");
        let _ =
            writeln!(s, "  {:<22} {:>8.3} kg  on {:<17} [{:8.4}, {:8.4}, {:8.4}]", f.name, f.mass, body, p.x, p.y, p.z);
    }
    Ok(s)
}
