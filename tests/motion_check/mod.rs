//! Re-evaluation of a nominal motion file with exo-dynamics, knot by knot, against the
//! constraints the optimiser (`trajectories/exo_traj/transcription.py`) states: eq. 1
//! (dynamics), eq. 2 (contacts), eq. 7-11 (unilaterality, friction), the ZMP in the domain's
//! support polygon (eq. 12-14), Tables 7, 8, 10, 11 and 12 of Mungai & Grizzle (2021), the
//! torso-pitch acceleration bounds of Section V, and the domain guards (eq. 6).
//!
//! [`check`] loads a file and returns every [`Violation`] found, each naming the motion, the
//! domain, the knot and the quantity; [`load`] and [`check_motion`] let a test corrupt a
//! loaded motion in memory and check it again. Nothing here calls Python: the Rust loader
//! (`exo_control::Motion`) reads the file and exo-dynamics recomputes D qdd + C qdot + G,
//! the Jacobians and the placements from the URDF the file names. The bounds (Tables 7, 8,
//! 10, 12, eq. 7-11, the ZMP polygons, the comfort band) are `exo_control::motion_bounds`'s,
//! the motion report's too; this checker allows them the optimiser's tolerances below.

use std::fmt;
use std::path::{Path, PathBuf};

use exo_control::contact::Contact;
use exo_control::limits;
use exo_control::motion::{Domain, Knot, Motion};
use exo_control::motion_bounds::{self, polygon_margin, Bound, Limit, Point, Quantity};
use exo_control::plan::Guard;
use exo_control::zmp::WrenchSum;
use exo_dynamics::urdf::Base;
use exo_dynamics::{
    center_of_mass, frame_jacobian, frame_jdot_qdot, frame_placement, rnea, Data, DynError, FrameId, Model, Se3,
    EXO_JOINT_ORDER,
};
use nalgebra::{DMatrix, Vector3};

pub use exo_control::motion_bounds::G;

// -- tolerances ----------------------------------------------------------------------------

/// eq. 1 residual, as a fraction of the total weight: the optimiser states eq. 1 divided by
/// the total weight and IPOPT meets it to 1e-8 (`acceptable_constr_viol_tol`), so 1e-7 of the
/// weight leaves a factor 10 (as `tests/python/test_transcription.py`).
pub const EOM_TOL_PER_WEIGHT: f64 = 1e-7;
/// eq. 2 at acceleration level, `J qdd + Jdot qdot = 0`, m/s^2 and rad/s^2: stated unscaled
/// at every knot and met to IPOPT's 1e-8; 1e-6 as `tests/python/test_transcription.py`.
pub const CONTACT_ACC_TOL: f64 = 1e-6;
/// Contact-point drift from the first knot of the motion, m. The optimiser holds the contacts
/// at acceleration level only (position level at the first knot), so the positions drift by
/// the trapezoidal rule's O(h^2) error. 2 mm is `tests/python/test_transcription.py`'s bound
/// on its coarse grids (measured there < 1 mm, h up to 0.3 s; the fine 11 + 26 chair-to-stand
/// drifts 0.87 mm): small against the 0.13 m x 0.26 m sole.
pub const DRIFT_M: f64 = 2e-3;
/// The same drift as a rotation of the soles away from flat, rad: the tilt that moves the toe
/// or the heel by [`DRIFT_M`], i.e. `DRIFT_M / (sole.length_m / 2)` (`limits.json`; 0.038 rad).
pub fn drift_rad(limits: &Limits) -> f64 {
    DRIFT_M / (limits.sole_length_m / 2.0)
}
/// Placements stated as equalities at the first knot (soles at `feet.*_sole_m` and flat,
/// sitting point at `chair_point_m`), m and rad.
pub const PLACEMENT_TOL: f64 = 1e-6;
/// Slack on the bounds of angles (rad), rates (rad/s), accelerations (rad/s^2) and torques
/// (N m): IPOPT meets the constraints to 1e-8 (`acceptable_constr_viol_tol`). Every bound
/// also gets [`BOUND_RELAX`] of its size.
pub const BOUND_SLACK: f64 = 1e-6;
/// IPOPT's default `bound_relax_factor` (transcription.py keeps it): it relaxes every bound
/// by 1e-8 of its size, and an active bound ends exactly there (the coarse chair-to-stand:
/// the ankle's Table 7 bound 1.0e-8 rad out, the chair's 0.8 m g 1.2e-5 N short). Up to
/// 3.5e-6 N m on Table 8's 350 N m, more than [`BOUND_SLACK`]; so each bound gets this share
/// of its size on top.
pub const BOUND_RELAX: f64 = 1e-8;
/// Slack on force bounds, as a fraction of the total weight: forces are decision variables in
/// units of the weight (transcription.py), so IPOPT's 1e-8 is 1e-8 of the weight; 1e-7 leaves
/// a factor 10, as [`EOM_TOL_PER_WEIGHT`].
pub const FORCE_SLACK_PER_WEIGHT: f64 = 1e-7;
/// Left and right knee angles are equal by construction (the optimiser's decision variables
/// are the sagittal half); Table 10 asks for it, to 1e-6 rad here.
pub const KNEE_SYMMETRY_TOL: f64 = 1e-6;
/// Stored `zmp` and `com` against the values recomputed here, relative to max(1, |value|):
/// the pipeline computes both with the same exo-dynamics functions, so only rounding differs.
pub const DERIVED_REL_TOL: f64 = 1e-9;
/// ZMP and CoM inside their polygons: signed distance to each edge, m.
pub const POLYGON_SLACK_M: f64 = 1e-6;
/// The `chair_fz_zero` guard (eq. 6): the chair's Fz at the domain's last knot, as a fraction
/// of the total weight.
pub const GUARD_FZ_PER_WEIGHT: f64 = 1e-6;
/// The coordinates the feet leave free, which the optimiser holds at rest at the final knot
/// (transcription.py, `FREE_AT_REST`: the torso pitch, the hips' and the knees' sagittal
/// angles). Their rates and every acceleration must be 0 to [`BOUND_SLACK`] there.
pub const FINAL_REST_FREE: [&str; 5] = ["base_pitch", "l_hip_sagittal", "l_knee", "r_hip_sagittal", "r_knee"];
/// The final rates of the other coordinates, m/s and rad/s: the feet hold them at rest through
/// eq. 2, which the optimiser states at acceleration level, so their rates are 0 only to the
/// trapezoidal rule's O(h^2) error (transcription.py: stating rest on them too fails LICQ as
/// h shrinks). That error is largest where the posture still changes at the end: measured
/// 3.4e-4 m/s on the committed chair-to-crouch-to-stand (the hip and torso finish moving in
/// its last knot interval, h = 0.097 s), 3.6e-6 m/s on chair-to-stand (at rest for its last
/// 0.5 s). 1e-3 m/s (1 mm/s) bounds it with margin; over a 0.1 s knot interval it is 0.1 mm.
pub const FINAL_REST_HELD_TOL: f64 = 1e-3;
/// q and qdot across a domain boundary: the optimiser equates them as linear constraints.
pub const CONTINUITY_TOL: f64 = 1e-9;

// -- Table 10's symmetry (not a bound) -------------------------------------------------------

/// Table 10: left/right torque difference of each joint pair (chair-to-stand), N m.
pub const TORQUE_SYMMETRY_NM: f64 = 1.0;

/// The index of a coordinate in q, by its name in [`EXO_JOINT_ORDER`].
fn q_index(name: &str) -> usize {
    EXO_JOINT_ORDER.iter().position(|n| *n == name).unwrap_or_else(|| panic!("{name} is not in EXO_JOINT_ORDER"))
}

/// One constraint a motion breaks: where, what, by how much.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// The motion's file name (or its meta name).
    pub motion: String,
    /// The domain, `None` for the motion as a whole (problem data, loading).
    pub domain: Option<String>,
    /// The knot's index in its domain, `None` for a domain-wide or motion-wide check.
    pub knot: Option<usize>,
    /// What is checked, e.g. `eq. 1 residual`, `guard chair_fz_zero`, a bound's name
    /// (`torque l_knee`, `chair F_z rate`).
    pub quantity: String,
    /// The values found and the bound.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.motion)?;
        if let Some(d) = &self.domain {
            write!(f, ", domain {d}")?;
        }
        if let Some(k) = self.knot {
            write!(f, ", knot {k}")?;
        }
        write!(f, ": {}: {}", self.quantity, self.detail)
    }
}

/// What the checks measured, violated or not, to report how close a motion comes to the
/// tolerances above ([`check_measured`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Measures {
    /// Domain names, for the (domain index, knot) pairs below.
    pub domains: Vec<String>,
    /// Largest drift from the first knot of r_sole, l_sole and the sitting point: (m, domain
    /// index, knot), against [`DRIFT_M`].
    pub drift: [(f64, usize, usize); 3],
    /// Largest rotation away from flat of the same frames: (rad, domain index, knot), against
    /// [`drift_rad`] (the sitting point's is not checked, 0).
    pub tilt: [(f64, usize, usize); 3],
    /// Largest |qdot| at the last knot of the coordinates the feet hold: (value, index in q),
    /// against [`FINAL_REST_HELD_TOL`].
    pub final_held_rate: (f64, usize),
    /// Largest |qdot| at the last knot of [`FINAL_REST_FREE`]: (value, index in q), against
    /// [`BOUND_SLACK`].
    pub final_free_rate: (f64, usize),
    /// Largest |qddot| at the last knot: (value, index in q), against [`BOUND_SLACK`].
    pub final_acc: (f64, usize),
    /// Largest chair |dFz/dt| between knots as a share of `chair_force_rate_n_s`: (share,
    /// domain index, knot).
    pub chair_rate_share: (f64, usize, usize),
    /// The final CoM's margin in `final_com_polygon`, m (positive inside).
    pub final_com_margin_m: Option<f64>,
}

impl Measures {
    fn add_chair_rate(&mut self, share: f64, di: usize, k: usize) {
        if share > self.chair_rate_share.0 {
            self.chair_rate_share = (share, di, k);
        }
    }

    fn at(&self, di: usize, k: usize) -> String {
        format!("{}[{k}]", self.domains.get(di).map_or("?", String::as_str))
    }
}

impl fmt::Display for Measures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (s, frame) in ["r_sole", "l_sole", "sitting_point"].into_iter().enumerate() {
            let (p, di, k) = self.drift[s];
            write!(f, "drift {frame} {:.4} mm at {}", p * 1e3, self.at(di, k))?;
            if s < 2 {
                let (a, di, k) = self.tilt[s];
                write!(f, ", tilt {a:.3e} rad at {}", self.at(di, k))?;
            }
            writeln!(f)?;
        }
        let name = |i: usize| EXO_JOINT_ORDER.get(i).copied().unwrap_or("?");
        let (v, i) = self.final_held_rate;
        writeln!(
            f,
            "final |qdot| held by the feet {v:.3e} ({}), FINAL_REST_HELD_TOL {FINAL_REST_HELD_TOL:e}",
            name(i)
        )?;
        let (v, i) = self.final_free_rate;
        writeln!(f, "final |qdot| of FINAL_REST_FREE {v:.3e} ({})", name(i))?;
        let (v, i) = self.final_acc;
        writeln!(f, "final |qddot| {v:.3e} ({})", name(i))?;
        let (r, di, k) = self.chair_rate_share;
        writeln!(f, "chair |dFz/dt| up to {r:.4} of chair_force_rate_n_s at {}", self.at(di, k))?;
        match self.final_com_margin_m {
            Some(m) => write!(f, "final CoM margin in final_com_polygon {:.4} mm", m * 1e3),
            None => write!(f, "final CoM margin not computed"),
        }
    }
}

/// The limits the checks take from `assets/urdf/limits.json` (keys in assets/README.md).
#[derive(Debug, Clone)]
pub struct Limits {
    /// The joints' bounds (Table 7, Table 8).
    pub joints: limits::Limits,
    /// `sole.length_m`, m.
    pub sole_length_m: f64,
}

impl Limits {
    /// Reads `limits.json`.
    pub fn load(path: &Path) -> Result<Limits, String> {
        let joints = limits::Limits::load(path).map_err(|e| e.to_string())?;
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let sole_length_m = json["sole"]["length_m"]
            .as_f64()
            .ok_or_else(|| format!("{}: sole.length_m is not a number", path.display()))?;
        Ok(Limits { joints, sole_length_m })
    }
}

/// The repository root (the umbrella package's directory).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Loads a motion, checks that its model file is the one it records (SHA-256), and loads
/// that model (floating base) and the limits. A failure is a [`Violation`] of quantity `load`.
pub fn load(motion_path: &Path) -> Result<(Motion, Model, Limits), Box<Violation>> {
    let fail = |detail: String| {
        Box::new(Violation {
            motion: motion_path.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned()),
            domain: None,
            knot: None,
            quantity: "load".into(),
            detail,
        })
    };
    let motion = Motion::load(motion_path).map_err(|e| fail(e.to_string()))?;
    let urdf = repo_root().join(&motion.meta.urdf.file);
    motion.check_urdf(&urdf).map_err(|e| fail(e.to_string()))?;
    let model = Model::from_urdf_file(&urdf, Base::Floating).map_err(|e| fail(e.to_string()))?;
    model.check_joint_order(&EXO_JOINT_ORDER).map_err(|e| fail(format!("{}: {e}", urdf.display())))?;
    let limits = Limits::load(&repo_root().join("assets/urdf/limits.json")).map_err(fail)?;
    Ok((motion, model, limits))
}

/// Every violation of the motion file at `motion_path` (a file that does not load is one).
pub fn check(motion_path: &Path) -> Vec<Violation> {
    check_measured(motion_path).0
}

/// [`check`] with what the checks measured (default [`Measures`] for a file that does not
/// load).
pub fn check_measured(motion_path: &Path) -> (Vec<Violation>, Measures) {
    match load(motion_path) {
        Ok((motion, model, limits)) => check_motion_measured(&motion, &model, &limits),
        Err(v) => (vec![*v], Measures::default()),
    }
}

/// The frames of the model the checks need.
struct Frames {
    r_sole: FrameId,
    l_sole: FrameId,
    sitting_point: FrameId,
    torso_top: FrameId,
}

/// What one knot gives once re-evaluated.
struct KnotEval {
    /// Sole placements, right then left.
    soles: [Se3; 2],
    sitting_point: Vector3<f64>,
}

/// Running maximum of a contact point's drift.
#[derive(Default)]
struct Drift {
    /// (drift, domain index, knot index) of the worst knot.
    position: (f64, usize, usize),
    angle: (f64, usize, usize),
}

impl Drift {
    fn add_position(&mut self, d: f64, di: usize, k: usize) {
        if d > self.position.0 {
            self.position = (d, di, k);
        }
    }
    fn add_angle(&mut self, a: f64, di: usize, k: usize) {
        if a > self.angle.0 {
            self.angle = (a, di, k);
        }
    }
}

struct Checker<'a> {
    motion: &'a Motion,
    model: &'a Model,
    limits: &'a Limits,
    data: Data,
    frames: Frames,
    weight: f64,
    violations: Vec<Violation>,
    measures: Measures,
    name: String,
    /// Indices in q of the knees (left, right).
    knees: [usize; 2],
}

/// Every violation of a loaded motion, with its model and limits.
pub fn check_motion(motion: &Motion, model: &Model, limits: &Limits) -> Vec<Violation> {
    check_motion_measured(motion, model, limits).0
}

/// [`check_motion`] with what the checks measured.
pub fn check_motion_measured(motion: &Motion, model: &Model, limits: &Limits) -> (Vec<Violation>, Measures) {
    let name = motion.file.file_name().map_or_else(|| motion.meta.name.clone(), |f| f.to_string_lossy().into_owned());
    let frame = |n: &str| model.frame_id(n);
    let frames = match (frame("r_sole"), frame("l_sole"), frame("sitting_point"), frame("torso_top")) {
        (Some(r_sole), Some(l_sole), Some(sitting_point), Some(torso_top)) => {
            Frames { r_sole, l_sole, sitting_point, torso_top }
        }
        _ => {
            let detail = "the model lacks one of the frames r_sole, l_sole, sitting_point, torso_top".to_string();
            let v = Violation { motion: name, domain: None, knot: None, quantity: "load".into(), detail };
            return (vec![v], Measures::default());
        }
    };
    let mut c = Checker {
        motion,
        model,
        limits,
        data: Data::new(model),
        frames,
        weight: model.total_mass() * G,
        violations: Vec::new(),
        measures: Measures { domains: motion.domains.iter().map(|d| d.name.clone()).collect(), ..Measures::default() },
        name,
        knees: [q_index("l_knee"), q_index("r_knee")],
    };
    c.run();
    (c.violations, c.measures)
}

fn max_abs(xs: impl IntoIterator<Item = f64>) -> (f64, usize) {
    xs.into_iter().enumerate().fold((0.0, 0), |(m, im), (i, x)| if x.abs() > m { (x.abs(), i) } else { (m, im) })
}

/// Rotation angle of `r` away from the identity, rad.
fn rotation_angle(r: &nalgebra::Matrix3<f64>) -> f64 {
    let s = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]).norm() / 2.0;
    s.atan2((r.trace() - 1.0) / 2.0)
}

impl Checker<'_> {
    fn fail(&mut self, domain: Option<&Domain>, knot: Option<usize>, quantity: impl Into<String>, detail: String) {
        self.violations.push(Violation {
            motion: self.name.clone(),
            domain: domain.map(|d| d.name.clone()),
            knot,
            quantity: quantity.into(),
            detail,
        });
    }

    fn dyn_fail(&mut self, d: &Domain, k: usize, e: DynError) {
        self.fail(Some(d), Some(k), "dynamics", format!("exo-dynamics failed: {e:?}"));
    }

    /// How far beyond a bound's limit a point may be: the optimiser meets its constraints to
    /// IPOPT's tolerance in its scaled variables ([`BOUND_SLACK`], [`FORCE_SLACK_PER_WEIGHT`],
    /// [`POLYGON_SLACK_M`]; the chair rate's relative to its limit), and a fixed limit also
    /// [`BOUND_RELAX`] of its size.
    fn tolerance(&self, b: &Bound, p: &Point) -> f64 {
        let relax = match b.limit {
            Limit::Fixed(limit) => BOUND_RELAX * limit.abs(),
            Limit::PerFz { .. } => 0.0,
        };
        match b.quantity {
            Quantity::ForceRate => BOUND_SLACK * p.limit.abs(),
            Quantity::Force | Quantity::Moment => self.force_slack() + relax,
            Quantity::Length => POLYGON_SLACK_M + relax,
            Quantity::Angle | Quantity::AngularRate | Quantity::AngularAcceleration | Quantity::Torque => {
                BOUND_SLACK + relax
            }
        }
    }

    /// Every point of every bound of the motion (`motion_bounds::bounds`) within its
    /// [`tolerance`](Self::tolerance); the chair rate's share of its bound and the final CoM's
    /// margin measured.
    fn bounds(&mut self) {
        let motion = self.motion;
        for b in motion_bounds::bounds(motion, &self.limits.joints, self.model.total_mass()) {
            for p in &b.points {
                let margin = b.margin(p);
                if let (Quantity::ForceRate, Some(di), Some(k)) = (b.quantity, p.domain, p.knot) {
                    self.measures.add_chair_rate(p.value.abs() / p.limit.abs(), di, k);
                }
                if b.name.starts_with("final CoM") {
                    self.measures.final_com_margin_m = Some(margin);
                }
                let tol = self.tolerance(&b, p);
                if margin.is_nan() || margin < -tol {
                    let detail = format!(
                        "{} = {:.9e} {}, {} limit {:.9e} ({}; tolerance {tol:e})",
                        p.label,
                        p.value,
                        b.quantity.unit(),
                        b.side.name(),
                        p.limit,
                        b.source
                    );
                    let domain = p.domain.and_then(|di| motion.domains.get(di));
                    self.fail(domain, p.knot, b.name.clone(), detail);
                }
            }
        }
    }

    fn run(&mut self) {
        let motion = self.motion;
        self.bounds();
        self.domain_structure();
        let mut drift = [Drift::default(), Drift::default(), Drift::default()];
        let mut first: Option<KnotEval> = None;
        for (di, d) in motion.domains.iter().enumerate() {
            for (k, knot) in d.knots.iter().enumerate() {
                let Some(e) = self.knot(d, k, knot) else { continue };
                if let Some(f) = &first {
                    for (dr, (now, then)) in drift.iter_mut().zip(e.soles.iter().zip(&f.soles)) {
                        dr.add_position((now.translation - then.translation).norm(), di, k);
                        dr.add_angle(rotation_angle(&now.rotation), di, k);
                    }
                    if d.contacts.contains(&Contact::Chair) {
                        drift[2].add_position((e.sitting_point - f.sitting_point).norm(), di, k);
                    }
                } else {
                    self.first_knot(d, &e);
                    first = Some(e);
                }
            }
            self.guard(d);
        }
        for (s, frame) in ["r_sole", "l_sole", "sitting_point"].into_iter().enumerate() {
            self.measures.drift[s] = drift[s].position;
            self.measures.tilt[s] = drift[s].angle;
            let (p, di, k) = drift[s].position;
            if p > DRIFT_M {
                let detail = format!(
                    "{frame} drifts up to {:.4} mm from its first-knot position (measured maximum over the motion, \
                     at this knot; DRIFT_M = {:.3} mm)",
                    p * 1e3,
                    DRIFT_M * 1e3
                );
                self.fail(Some(&motion.domains[di]), Some(k), "contact drift", detail);
            }
            let (a, di, k) = drift[s].angle;
            let tol = drift_rad(self.limits);
            if a > tol {
                let detail = format!(
                    "{frame} turns {a:.3e} rad away from flat (max over the motion; drift_rad = {tol:.3e} rad)"
                );
                self.fail(Some(&motion.domains[di]), Some(k), "contact drift", detail);
            }
        }
        self.boundaries();
    }

    /// The chair only in the first domain; q, qdot continuous across the boundaries.
    fn domain_structure(&mut self) {
        let motion = self.motion;
        for (i, d) in motion.domains.iter().enumerate() {
            if d.contacts.contains(&Contact::Chair) != (i == 0) {
                let detail = format!("contacts {:?}: the chair is a contact of the first domain only", d.contacts);
                self.fail(Some(d), None, "contacts", detail);
            }
        }
        for pair in motion.domains.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let (Some(last), Some(first)) = (a.knots.last(), b.knots.first()) else { continue };
            for (what, x, y) in [("q", &last.q, &first.q), ("qdot", &last.qdot, &first.qdot)] {
                let (err, i) = max_abs(x.iter().zip(y.iter()).map(|(x, y)| x - y));
                if err > CONTINUITY_TOL {
                    let detail = format!(
                        "{what}[{i}] jumps by {err:.3e} from the end of {} (tolerance {CONTINUITY_TOL:e})",
                        a.name
                    );
                    self.fail(Some(b), Some(0), "continuity", detail);
                }
            }
        }
    }

    /// The Jacobian of a frame (6 x 18, rows [linear; angular], world axes).
    fn jacobian(&mut self, q: &[f64], id: FrameId) -> Result<DMatrix<f64>, DynError> {
        let mut j = DMatrix::zeros(6, self.model.nv());
        let nv = self.model.nv();
        frame_jacobian(self.model, &mut self.data, q, id, &mut j.view_mut((0, 0), (6, nv)))?;
        Ok(j)
    }

    fn contact_frame(&self, c: Contact) -> FrameId {
        match c {
            Contact::RightFoot => self.frames.r_sole,
            Contact::LeftFoot => self.frames.l_sole,
            Contact::Chair => self.frames.sitting_point,
        }
    }

    /// All per-knot checks; the placements for the drift and boundary checks.
    fn knot(&mut self, d: &Domain, k: usize, knot: &Knot) -> Option<KnotEval> {
        if knot.wrench.len() != d.wrench_len() {
            let detail = format!("{} values, the contacts need {}", knot.wrench.len(), d.wrench_len());
            self.fail(Some(d), Some(k), "wrench", detail);
            return None;
        }
        match self.knot_inner(d, k, knot) {
            Ok(e) => Some(e),
            Err(e) => {
                self.dyn_fail(d, k, e);
                None
            }
        }
    }

    fn knot_inner(&mut self, d: &Domain, k: usize, knot: &Knot) -> Result<KnotEval, DynError> {
        let (q, v, a) = (&knot.q[..], &knot.qdot[..], &knot.qddot[..]);
        let nv = self.model.nv();

        // eq. 1: D qdd + C qdot + G - B u - J^T Gamma - J_ext^T zeta_world = 0.
        let mut residual = rnea(self.model, &mut self.data, q, v, a)?.clone();
        for i in 0..12 {
            residual[6 + i] -= knot.u[i];
        }
        let mut base = 0;
        for &c in &d.contacts {
            let id = self.contact_frame(c);
            let j = self.jacobian(q, id)?;
            let w = &knot.wrench[base..base + c.dim()];
            for col in 0..nv {
                residual[col] -= (0..c.dim()).map(|r| j[(r, col)] * w[r]).sum::<f64>();
            }
            // eq. 2 at acceleration level: the contact's rows of J qdd + Jdot qdot.
            let jdot = frame_jdot_qdot(self.model, &mut self.data, q, v, id)?;
            let acc = (0..c.dim()).map(|r| (0..nv).map(|col| j[(r, col)] * a[col]).sum::<f64>() + jdot[r]);
            let (err, i) = max_abs(acc);
            if err > CONTACT_ACC_TOL {
                let detail =
                    format!("{}: row {i} of J qdd + Jdot qdot is {err:.3e} (tolerance {CONTACT_ACC_TOL:e})", c.name());
                self.fail(Some(d), Some(k), "eq. 2 contact acceleration", detail);
            }
            base += c.dim();
        }
        let j_ext = self.jacobian(q, self.frames.torso_top)?;
        for col in 0..nv {
            residual[col] -= (0..3).map(|r| j_ext[(r, col)] * knot.zeta_world[r]).sum::<f64>();
        }
        let (err, i) = max_abs(residual.iter().copied());
        if err > EOM_TOL_PER_WEIGHT * self.weight {
            let detail = format!(
                "row {i} ({}) is {err:.3e} N (N m), tolerance {:.3e} = {EOM_TOL_PER_WEIGHT:e} x weight",
                EXO_JOINT_ORDER[i],
                EOM_TOL_PER_WEIGHT * self.weight
            );
            self.fail(Some(d), Some(k), "eq. 1 residual", detail);
        }

        // ZMP (eq. 12-14) and CoM: the stored ones (which `bounds` checks) are the recomputed ones.
        match self.zmp(d, knot)? {
            Err(fz) => self.fail(Some(d), Some(k), "zmp", format!("total Fz {fz:.3e} N is not positive")),
            Ok(p) => {
                let (err, _) = max_abs(p.iter().zip(&knot.zmp).map(|(a, b)| (a - b) / b.abs().max(1.0)));
                if err > DERIVED_REL_TOL {
                    let detail = format!("stored {:?}, recomputed {p:?} (relative {err:.3e})", knot.zmp);
                    self.fail(Some(d), Some(k), "zmp", detail);
                }
            }
        }
        let com = center_of_mass(self.model, &mut self.data, q)?;
        let (err, _) = max_abs(com.iter().zip(&knot.com).map(|(a, b)| (a - b) / b.abs().max(1.0)));
        if err > DERIVED_REL_TOL {
            let detail = format!("stored {:?}, recomputed {:?} (relative {err:.3e})", knot.com, com.as_slice());
            self.fail(Some(d), Some(k), "com", detail);
        }

        self.symmetry(d, k, knot);
        let soles = [
            frame_placement(self.model, &mut self.data, q, self.frames.r_sole)?,
            frame_placement(self.model, &mut self.data, q, self.frames.l_sole)?,
        ];
        let sitting_point = frame_placement(self.model, &mut self.data, q, self.frames.sitting_point)?.translation;
        Ok(KnotEval { soles, sitting_point })
    }

    fn force_slack(&self) -> f64 {
        FORCE_SLACK_PER_WEIGHT * self.weight
    }

    /// Table 10's symmetry at one knot: the knees equal, and for chair-to-stand the left and
    /// right torques within [`TORQUE_SYMMETRY_NM`].
    fn symmetry(&mut self, d: &Domain, k: usize, knot: &Knot) {
        let diff = knot.q[self.knees[0]] - knot.q[self.knees[1]];
        if diff.abs() > KNEE_SYMMETRY_TOL {
            let detail = format!("l_knee - r_knee = {diff:.3e} rad (tolerance {KNEE_SYMMETRY_TOL:e})");
            self.fail(Some(d), Some(k), "knee symmetry (Table 10)", detail);
        }
        if self.motion.meta.name == "chair_to_stand" {
            for i in 0..6 {
                let diff = knot.u[i] - knot.u[6 + i];
                if diff.abs() > TORQUE_SYMMETRY_NM {
                    let detail = format!(
                        "{} - {} = {diff:.3e} N m (at most {TORQUE_SYMMETRY_NM} N m)",
                        EXO_JOINT_ORDER[6 + i],
                        EXO_JOINT_ORDER[12 + i]
                    );
                    self.fail(Some(d), Some(k), "torque symmetry (Table 10)", detail);
                }
            }
        }
    }

    /// The placements the first knot fixes: soles at the meta's feet and flat, sitting point
    /// at the meta's chair point.
    fn first_knot(&mut self, d: &Domain, e: &KnotEval) {
        let meta = &self.motion.meta;
        let targets = [("r_sole", meta.feet.r_sole_m), ("l_sole", meta.feet.l_sole_m)];
        for (s, (frame, want)) in targets.into_iter().enumerate() {
            let err = (e.soles[s].translation - Vector3::from(want)).norm();
            if err > PLACEMENT_TOL {
                let detail = format!("{frame} is {err:.3e} m from feet.{frame}_m {want:?}");
                self.fail(Some(d), Some(0), "contact placement", detail);
            }
            let angle = rotation_angle(&e.soles[s].rotation);
            if angle > PLACEMENT_TOL {
                self.fail(Some(d), Some(0), "contact placement", format!("{frame} is {angle:.3e} rad from flat"));
            }
        }
        if d.contacts.contains(&Contact::Chair) {
            let want = meta.chair_point_m;
            let err = (e.sitting_point - Vector3::from(want)).norm();
            if err > PLACEMENT_TOL {
                let detail = format!("sitting_point is {err:.3e} m from chair_point_m {want:?}");
                self.fail(Some(d), Some(0), "contact placement", detail);
            }
        }
    }

    /// Index of the chair's Fz in a domain's wrench, if the chair is a contact.
    fn chair_fz_index(d: &Domain) -> Option<usize> {
        let mut base = 0;
        for &c in &d.contacts {
            if c == Contact::Chair {
                return Some(base + 2);
            }
            base += c.dim();
        }
        None
    }

    /// How the domain ends (eq. 6 and the ZMP guard).
    fn guard(&mut self, d: &Domain) {
        let Some(last) = d.knots.last() else { return };
        let k = d.knots.len() - 1;
        match d.guard {
            Guard::ChairFzZero => match Self::chair_fz_index(d) {
                None => self.fail(Some(d), None, "guard chair_fz_zero", "the domain has no chair contact".into()),
                Some(iz) => {
                    let Some(&fz) = last.wrench.get(iz) else { return };
                    if fz.abs() > GUARD_FZ_PER_WEIGHT * self.weight {
                        let detail = format!(
                            "chair Fz = {fz:.6e} N at the last knot, not 0 (tolerance {:.3e} N)",
                            GUARD_FZ_PER_WEIGHT * self.weight
                        );
                        self.fail(Some(d), Some(k), "guard chair_fz_zero", detail);
                    }
                }
            },
            // A wrench of the wrong length is reported by the knot checks.
            Guard::ZmpInFeetPolygon if last.wrench.len() != d.wrench_len() => {}
            Guard::ZmpInFeetPolygon => match self.zmp(d, last) {
                Err(e) => self.dyn_fail(d, k, e),
                Ok(Err(fz)) => {
                    let detail = format!("no ZMP at the last knot: total Fz {fz:.3e} N");
                    self.fail(Some(d), Some(k), "guard zmp_in_feet_polygon", detail);
                }
                Ok(Ok(p)) => {
                    // The optimiser states the guard in sp_feet_opt (transcription.py), a strict
                    // subset of Fig. 4b's SP_feet (sp_feet shrunk by the ZMP margin): a ZMP in
                    // sp_feet_opt is in SP_feet with that margin to spare.
                    let margin = polygon_margin(&self.motion.meta.support_polygons.sp_feet_opt, p);
                    if margin < -POLYGON_SLACK_M {
                        let detail = format!("ZMP {p:?} is {:.3e} m outside sp_feet_opt at the last knot", -margin);
                        self.fail(Some(d), Some(k), "guard zmp_in_feet_polygon", detail);
                    }
                }
            },
            Guard::End => {}
        }
    }

    /// The ZMP of a knot recomputed from its wrenches ([`exo_control::zmp`], eq. 12-14): the
    /// total wrench reaching the ground about the world origin, the contacts' forces at their
    /// frames, the feet's moments and the user's force at the torso top, `P = (-n_y / f_z,
    /// n_x / f_z)`; `Err(f_z)` when the total vertical force is not positive. The wrench must
    /// have the contacts' length.
    fn zmp(&mut self, d: &Domain, knot: &Knot) -> Result<Result<[f64; 2], f64>, DynError> {
        let mut sum = WrenchSum::new();
        let top = frame_placement(self.model, &mut self.data, &knot.q, self.frames.torso_top)?.translation;
        sum.add_force(&top, &Vector3::from(knot.zeta_world));
        let mut base = 0;
        for &c in &d.contacts {
            let id = self.contact_frame(c);
            let p = frame_placement(self.model, &mut self.data, &knot.q, id)?.translation;
            let w = &knot.wrench[base..base + c.dim()];
            let force = Vector3::new(w[0], w[1], w[2]);
            if c.dim() == 6 {
                sum.add_wrench(&p, &force, &Vector3::new(w[3], w[4], w[5]));
            } else {
                sum.add_force(&p, &force);
            }
            base += c.dim();
        }
        Ok(sum.zmp().ok_or(sum.force().z))
    }

    /// Table 11 at the first and the last knot of the motion: at rest, no user force (Table
    /// 12's inequalities there are bounds).
    fn boundaries(&mut self) {
        let motion = self.motion;
        if let Some(d) = motion.domains.first() {
            if let Some(knot) = d.knots.first() {
                self.at_rest(d, 0, knot, false);
                self.no_user_force(d, 0, knot, "initial user force (Table 11)");
            }
        }
        if let Some(d) = motion.domains.last() {
            if let Some(knot) = d.knots.last() {
                let k = d.knots.len() - 1;
                self.at_rest(d, k, knot, true);
                self.no_user_force(d, k, knot, "final user force (Table 11)");
            }
        }
    }

    /// Tables 11/12: qdot = 0 and qddot = 0 to [`BOUND_SLACK`]; at the final knot the
    /// velocities of the coordinates the feet hold only to [`FINAL_REST_HELD_TOL`].
    fn at_rest(&mut self, d: &Domain, k: usize, knot: &Knot, last: bool) {
        let which = if last { "final" } else { "initial" };
        let free = FINAL_REST_FREE.map(q_index);
        for (what, x) in [("qdot", &knot.qdot), ("qddot", &knot.qddot)] {
            for (i, &value) in x.iter().enumerate() {
                let held = last && what == "qdot" && !free.contains(&i);
                let tol = if held { FINAL_REST_HELD_TOL } else { BOUND_SLACK };
                if last {
                    let slot = match (what, held) {
                        ("qdot", true) => &mut self.measures.final_held_rate,
                        ("qdot", false) => &mut self.measures.final_free_rate,
                        _ => &mut self.measures.final_acc,
                    };
                    if value.abs() > slot.0 {
                        *slot = (value.abs(), i);
                    }
                }
                if value.abs() > tol {
                    let detail = format!(
                        "{which} knot not at rest: {what}[{i}] ({}) = {value:.3e} (tolerance {tol:e})",
                        EXO_JOINT_ORDER[i]
                    );
                    self.fail(Some(d), Some(k), "at rest (Table 11)", detail);
                }
            }
        }
    }

    fn no_user_force(&mut self, d: &Domain, k: usize, knot: &Knot, quantity: &'static str) {
        let (err, i) = max_abs(knot.zeta_world.iter().copied());
        if err > self.force_slack() {
            self.fail(Some(d), Some(k), quantity, format!("|zeta_world[{i}]| = {err:.3e} N, not 0"));
        }
    }
}
