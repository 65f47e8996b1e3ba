//! The bounds a nominal motion keeps, evaluated at its knots from the file's own values (Mungai
//! & Grizzle 2021): Table 7's joint angles, Table 8's torques, Table 10 (knee, user force,
//! chair-force rate, feet distance, the ZMP in each domain's polygon), Table 12's boundary
//! inequalities, eq. 7-11 on the contact wrenches and Section V-1's torso-pitch comfort band.
//!
//! [`bounds`] gives each bound side with its value and limit wherever it applies; what counts
//! as kept is the caller's: the motion tests (`tests/motion_check/`) allow the optimiser's
//! tolerances, the motion report (`trajectories/exo_traj/report.py`, through the wheel's
//! `exo.Motion.bounds`) lists the sides within a relative distance of their limit.
//!
//! ```no_run
//! use exo_control::motion::Motion;
//! use exo_control::limits::Limits;
//! use exo_control::motion_bounds::bounds;
//! let motion = Motion::load("trajectories/chair_to_stand.mcap")?;
//! let limits = Limits::load("assets/urdf/limits.json")?;
//! for b in bounds(&motion, &limits, 147.4) {
//!     let worst = b.points.iter().map(|p| b.margin(p)).fold(f64::INFINITY, f64::min);
//!     println!("{} {:?} ({}): margin {worst:e} {}", b.name, b.side, b.source, b.quantity.unit());
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use exo_dynamics::EXO_JOINT_ORDER;

use crate::contact::Contact;
use crate::limits::{is_ankle, Limits};
use crate::motion::{Domain, Knot, Motion, NQ, NU};

/// Gravity, m/s^2 (9.81 everywhere in exo, the optimiser included).
pub const G: f64 = 9.81;
/// Table 10: minimum knee angle, deg (every knot; Table 7's upper bound is the other side).
pub const KNEE_MIN_DEG: f64 = 15.0;
/// Table 10: knee rate off the chair, deg/s (extension only, at most 240 deg/s).
pub const KNEE_RATE_DEG_S: (f64, f64) = (-240.0, 0.0);
/// Section V-1: torso-pitch accelerations the nominal user finds comfortable, deg/s^2.
pub const PITCH_ACC_DEG_S2: (f64, f64) = (-660.0, 494.0);
/// Table 10: distance between the sole centres, m.
pub const FEET_DISTANCE_M: (f64, f64) = (0.32, 0.5);
/// eq. 8: the feet carry at least this share of the weight while sitting (0.2, not the paper's
/// 0.3, which contradicts Table 12: trajectories/README.md, "Readings of the paper").
pub const FEET_MIN_SHARE: f64 = 0.2;
/// Table 12: knee angle at the first knot, deg.
pub const INITIAL_KNEE_DEG: (f64, f64) = (60.0, 110.0);
/// Table 12: knee angle at the last knot, deg (with [`KNEE_MIN_DEG`]: exactly 15).
pub const FINAL_KNEE_DEG: (f64, f64) = (0.0, 15.0);
/// Table 12: torso pitch at the last knot, deg (0 at the first).
pub const FINAL_PITCH_DEG: (f64, f64) = (0.0, 15.0);
/// Table 12: the chair's vertical force at the first knot, in units of the total weight.
pub const INITIAL_CHAIR_SHARE: (f64, f64) = (0.8, 2.0);

/// Which side of its limit a bound keeps the value on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// value >= limit.
    Lower,
    /// value <= limit.
    Upper,
}

impl Side {
    /// `lower` or `upper`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Lower => "lower",
            Side::Upper => "upper",
        }
    }
}

/// What a bound bounds; gives its SI unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// rad.
    Angle,
    /// rad/s.
    AngularRate,
    /// rad/s^2.
    AngularAcceleration,
    /// N m (joint torques).
    Torque,
    /// N.
    Force,
    /// N m (contact moments).
    Moment,
    /// N/s.
    ForceRate,
    /// m (distances and polygon margins).
    Length,
}

impl Quantity {
    /// The SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Angle => "rad",
            Quantity::AngularRate => "rad/s",
            Quantity::AngularAcceleration => "rad/s^2",
            Quantity::Torque | Quantity::Moment => "N m",
            Quantity::Force => "N",
            Quantity::ForceRate => "N/s",
            Quantity::Length => "m",
        }
    }
}

/// A bound's limit: one number, or a multiple of each knot's contact force F_z (the friction
/// cones and the torsion of eq. 9-11).
#[derive(Debug, Clone, PartialEq)]
pub enum Limit {
    /// The same limit at every point, SI.
    Fixed(f64),
    /// `per_fz` F_z at each point; `text` says it, e.g. `-0.9 F_z / sqrt(2)`.
    PerFz {
        /// The limit per newton of F_z (signed: negative for a lower side).
        per_fz: f64,
        /// The limit as the paper writes it.
        text: String,
    },
}

/// The value and limit of a bound at one knot (or between two, or in the meta).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The domain's index in the motion, `None` for the meta.
    pub domain: Option<usize>,
    /// The knot's index in its domain (the first of the two for a rate between knots).
    pub knot: Option<usize>,
    /// `domain[k]`, `domain[k-k+1]` for a rate between knots, `meta feet`.
    pub label: String,
    /// The value, SI.
    pub value: f64,
    /// The limit there, SI.
    pub limit: f64,
}

/// One side of one bound of a motion, at every point it applies to.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// e.g. `joint angle l_knee`, `chair F_z rate`, `ZMP in sp_both_opt (sitting)`.
    pub name: String,
    /// Where the paper (or exo) states it, e.g. `Table 7`, `eq. 9-10`.
    pub source: &'static str,
    /// Lower or upper.
    pub side: Side,
    /// What it bounds.
    pub quantity: Quantity,
    /// The limit.
    pub limit: Limit,
    /// The bound's natural size, SI (the width of a range, the weight, a polygon's size): a
    /// scale for a distance to a limit of 0.
    pub scale: f64,
    /// The points, in the motion's order.
    pub points: Vec<Point>,
}

impl Bound {
    /// How far `p` is inside its limit (negative: beyond it), SI.
    pub fn margin(&self, p: &Point) -> f64 {
        match self.side {
            Side::Lower => p.value - p.limit,
            Side::Upper => p.limit - p.value,
        }
    }
}

/// Smallest signed distance of `p` to the edges of the counter-clockwise polygon (positive
/// inside), m.
pub fn polygon_margin(polygon: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let next = polygon.iter().cycle().skip(1);
    polygon
        .iter()
        .zip(next)
        .map(|(a, b)| {
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / ex.hypot(ey)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The larger extent of a polygon along x or y, m.
fn polygon_size(polygon: &[[f64; 2]]) -> f64 {
    let extent = |i: usize| {
        let (lo, hi) =
            polygon.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[i]), hi.max(p[i])));
        hi - lo
    };
    extent(0).max(extent(1))
}

fn rad(deg: f64) -> f64 {
    deg.to_radians()
}

fn q_index(name: &str) -> usize {
    EXO_JOINT_ORDER.iter().position(|n| *n == name).unwrap_or(NQ)
}

/// The index of `contact`'s first wrench component in a domain's knots, if it is one of its
/// contacts.
fn contact_base(d: &Domain, contact: Contact) -> Option<usize> {
    let mut base = 0;
    for &c in &d.contacts {
        if c == contact {
            return Some(base);
        }
        base += c.dim();
    }
    None
}

/// A point of a bound whose limit is not set yet.
fn point(domain: Option<usize>, knot: Option<usize>, label: String, value: f64) -> Point {
    Point { domain, knot, label, value, limit: f64::NAN }
}

/// A point at knot `k` of domain `di`.
fn at_knot(di: usize, d: &Domain, k: usize, value: f64) -> Point {
    point(Some(di), Some(k), format!("{}[{k}]", d.name), value)
}

/// The points at every knot of the domains `keep` selects (by index and domain), with `value`
/// where it gives one.
fn knots(
    motion: &Motion,
    keep: impl Fn(usize, &Domain) -> bool,
    value: impl Fn(&Domain, &Knot) -> Option<f64>,
) -> Vec<Point> {
    let mut out = Vec::new();
    for (di, d) in motion.domains.iter().enumerate().filter(|(di, d)| keep(*di, d)) {
        for (k, knot) in d.knots.iter().enumerate() {
            if let Some(v) = value(d, knot) {
                out.push(at_knot(di, d, k, v));
            }
        }
    }
    out
}

/// What a bound's sides share.
struct Family {
    name: String,
    source: &'static str,
    quantity: Quantity,
}

fn family(name: impl Into<String>, source: &'static str, quantity: Quantity) -> Family {
    Family { name: name.into(), source, quantity }
}

/// Collects the bound sides in order.
#[derive(Default)]
struct Sides(Vec<Bound>);

impl Sides {
    /// One side with a fixed limit at `points`; nothing if there are none.
    fn side(&mut self, f: &Family, side: Side, limit: f64, scale: f64, points: &[Point]) {
        if points.is_empty() {
            return;
        }
        let points = points.iter().map(|p| Point { limit, ..p.clone() }).collect();
        let (name, source, quantity) = (f.name.clone(), f.source, f.quantity);
        self.0.push(Bound { name, source, side, quantity, limit: Limit::Fixed(limit), scale, points });
    }

    /// Both sides of `lo <= value <= hi`; the scale is the width unless given.
    fn range(&mut self, f: &Family, (lo, hi): (f64, f64), scale: Option<f64>, points: &[Point]) {
        let scale = scale.unwrap_or((hi - lo).abs());
        self.side(f, Side::Lower, lo, scale, points);
        self.side(f, Side::Upper, hi, scale, points);
    }

    /// Both sides of `|value| <= per_fz F_z` at `points`, each given with its F_z; `text` the
    /// upper limit as the paper writes it.
    fn cone(&mut self, f: &Family, per_fz: f64, text: &str, points: &[(Point, f64)]) {
        if points.is_empty() {
            return;
        }
        for (side, sign, text) in [(Side::Lower, -1.0, format!("-{text}")), (Side::Upper, 1.0, text.to_string())] {
            let per_fz = sign * per_fz;
            let points = points.iter().map(|(p, fz)| Point { limit: per_fz * fz, ..p.clone() }).collect();
            let (name, source, quantity) = (f.name.clone(), f.source, f.quantity);
            let limit = Limit::PerFz { per_fz, text };
            self.0.push(Bound { name, source, side, quantity, limit, scale: 0.0, points });
        }
    }
}

/// Every bound side of `motion` with its points, in the report's order (Table 7 and 8 joint by
/// joint, Table 10's knee, the comfort band, Table 10's user force, eq. 7-11 contact by contact,
/// Table 10's chair rate and feet distance, the ZMP and final-CoM polygons, Table 12);
/// `limits` are `limits.json`'s, `total_mass_kg` the exo-system's mass (eq. 8, Table 12's
/// chair force, the forces' scale). Values are the file's: the knots' q, qdot, qddot, u,
/// zeta_world, wrench, zmp and com, the meta's feet and polygons. A bound without points (the
/// knee rate of a motion that never leaves the chair) is left out.
pub fn bounds(motion: &Motion, limits: &Limits, total_mass_kg: f64) -> Vec<Bound> {
    let mut b = Sides::default();
    let weight = total_mass_kg * G;
    let all = |_: usize, _: &Domain| true;
    let q = |j: usize| move |_: &Domain, k: &Knot| k.q.get(j).copied();
    let joints = EXO_JOINT_ORDER.iter().skip(NQ - NU).zip(limits.lower.iter().zip(&limits.upper).zip(&limits.torque));
    for (i, (&name, ((&lo, &hi), &t))) in joints.enumerate() {
        let angles = knots(motion, all, q(NQ - NU + i));
        b.range(&family(format!("joint angle {name}"), "Table 7", Quantity::Angle), (lo, hi), None, &angles);
        let source = if is_ankle(name) { "Table 8 nominal" } else { "Table 8 max" };
        let u = knots(motion, all, |_, k| k.u.get(i).copied());
        b.range(&family(format!("torque {name}"), source, Quantity::Torque), (-t, t), Some(t), &u);
    }
    let knees = ["l_knee", "r_knee"].map(|name| (name, q_index(name)));
    for (name, j) in knees {
        let width = limits.upper.get(j.wrapping_sub(NQ - NU)).map_or(0.0, |hi| hi - rad(KNEE_MIN_DEG));
        let f = family(format!("knee min {name}"), "Table 10", Quantity::Angle);
        b.side(&f, Side::Lower, rad(KNEE_MIN_DEG), width, &knots(motion, all, q(j)));
    }
    let off_chair = |_: usize, d: &Domain| !d.contacts.contains(&Contact::Chair);
    for (name, j) in knees {
        let rate = knots(motion, off_chair, |_, k| k.qdot.get(j).copied());
        let range = (rad(KNEE_RATE_DEG_S.0), rad(KNEE_RATE_DEG_S.1));
        b.range(&family(format!("knee rate {name}"), "Table 10", Quantity::AngularRate), range, None, &rate);
    }
    let pitch = q_index("base_pitch");
    let acc = knots(motion, all, |_, k| k.qddot.get(pitch).copied());
    let f = family("torso pitch acceleration", "Sec. V-1 comfort band", Quantity::AngularAcceleration);
    b.range(&f, (rad(PITCH_ACC_DEG_S2.0), rad(PITCH_ACC_DEG_S2.1)), None, &acc);
    let user_weight = motion.meta.user.mass_kg * G;
    for (axis, row, hi) in [("x", 0, user_weight), ("y", 1, 0.0), ("z", 2, user_weight)] {
        let z = knots(motion, all, |_, k| k.zeta_world.get(row).copied());
        b.range(&family(format!("user force {axis}"), "Table 10", Quantity::Force), (0.0, hi), Some(user_weight), &z);
    }
    contacts(&mut b, motion, weight);
    chair_rate(&mut b, motion);
    let feet = motion.meta.feet;
    let distance = (feet.l_sole_m[0] - feet.r_sole_m[0]).hypot(feet.l_sole_m[1] - feet.r_sole_m[1]);
    let meta = [point(None, None, "meta feet".into(), distance)];
    b.range(&family("feet distance", "Table 10", Quantity::Length), FEET_DISTANCE_M, None, &meta);
    polygons(&mut b, motion);
    boundaries(&mut b, motion, weight);
    b.0
}

/// eq. 7-8 (F_z >= 0), eq. 9-10 (friction cones), eq. 11 (the feet's torsion), contact by
/// contact in Gamma order; eq. 8's share of the feet while sitting.
fn contacts(b: &mut Sides, motion: &Motion, weight: f64) {
    let fr = motion.meta.friction;
    for c in [Contact::RightFoot, Contact::LeftFoot, Contact::Chair] {
        let has = |_: usize, d: &Domain| contact_base(d, c).is_some();
        let component = |row: usize| move |d: &Domain, k: &Knot| k.wrench.get(contact_base(d, c)? + row).copied();
        let fz = knots(motion, has, component(2));
        b.side(&family(format!("{} F_z >= 0", c.name()), "eq. 7-8", Quantity::Force), Side::Lower, 0.0, weight, &fz);
        // Each knot's component `row` with its F_z.
        let with_fz = |row: usize| -> Vec<(Point, f64)> {
            let mut out = Vec::new();
            for (di, d) in motion.domains.iter().enumerate() {
                let Some(base) = contact_base(d, c) else { continue };
                for (k, knot) in d.knots.iter().enumerate() {
                    if let (Some(&v), Some(&fz)) = (knot.wrench.get(base + row), knot.wrench.get(base + 2)) {
                        out.push((at_knot(di, d, k, v), fz));
                    }
                }
            }
            out
        };
        let mu = if c == Contact::Chair { fr.mu_chair } else { fr.mu_feet };
        for (axis, row) in [("x", 0), ("y", 1)] {
            let f = family(format!("{} friction F_{axis}", c.name()), "eq. 9-10", Quantity::Force);
            b.cone(&f, mu / 2f64.sqrt(), &format!("{mu} F_z / sqrt(2)"), &with_fz(row));
        }
        if c.dim() == 6 {
            let (f, g) = (family(format!("{} torsion M_z", c.name()), "eq. 11", Quantity::Moment), fr.gamma_feet_m);
            b.cone(&f, g, &format!("{g} m F_z"), &with_fz(5));
        }
    }
    let sitting = |_: usize, d: &Domain| d.contacts.contains(&Contact::Chair);
    let feet = knots(motion, sitting, |d, k| {
        let fz = |c| k.wrench.get(contact_base(d, c)? + 2).copied();
        Some(fz(Contact::RightFoot)? + fz(Contact::LeftFoot)?)
    });
    let f = family("feet F_z while sitting", "eq. 8 (0.2 m g)", Quantity::Force);
    b.side(&f, Side::Lower, FEET_MIN_SHARE * weight, weight, &feet);
}

/// Table 10: the chair's dF_z/dt between consecutive knots against the meta's
/// `chair_force_rate_n_s`, domain by domain.
fn chair_rate(b: &mut Sides, motion: &Motion) {
    let limit = motion.meta.chair_force_rate_n_s;
    let f = family("chair F_z rate", "Table 10 (meta chair_force_rate_n_s)", Quantity::ForceRate);
    for (di, d) in motion.domains.iter().enumerate() {
        let Some(base) = contact_base(d, Contact::Chair) else { continue };
        let pairs = d.knots.iter().zip(d.knots.iter().skip(1)).enumerate();
        let points: Vec<Point> = pairs
            .filter_map(|(k, (k0, k1))| {
                let (f0, f1) = (k0.wrench.get(base + 2)?, k1.wrench.get(base + 2)?);
                let label = format!("{}[{k}-{}]", d.name, k + 1);
                Some(point(Some(di), Some(k), label, (f1 - f0) / (k1.t - k0.t)))
            })
            .collect();
        b.range(&f, (-limit, limit), Some(limit), &points);
    }
}

/// Table 10: the ZMP in each domain's `zmp_polygon`; Table 12: the last knot's CoM in the
/// meta's `final_com_polygon` (margins, m, positive inside).
fn polygons(b: &mut Sides, motion: &Motion) {
    let polys = &motion.meta.support_polygons;
    for (di, d) in motion.domains.iter().enumerate() {
        let poly = polys.zmp(d.zmp_polygon);
        let points = knots(motion, |i, _| i == di, |_, k| Some(polygon_margin(poly, k.zmp)));
        let f = family(format!("ZMP in {} ({})", d.zmp_polygon.name(), d.name), "Table 10", Quantity::Length);
        b.side(&f, Side::Lower, 0.0, polygon_size(poly), &points);
    }
    let which = motion.meta.final_com_polygon;
    let poly = polys.get(which);
    let Some((di, d)) = motion.domains.iter().enumerate().next_back() else { return };
    let Some((k, knot)) = d.knots.iter().enumerate().next_back() else { return };
    let points = [at_knot(di, d, k, polygon_margin(poly, [knot.com[0], knot.com[1]]))];
    let f = family(format!("final CoM in {}", which.name()), "Table 12", Quantity::Length);
    b.side(&f, Side::Lower, 0.0, polygon_size(poly), &points);
}

/// Table 12's inequalities at the first and the last knot: the knees, the torso pitch, the
/// chair's support at the start.
fn boundaries(b: &mut Sides, motion: &Motion, weight: f64) {
    let first = motion.domains.first().map(|d| (0, d, 0));
    let last = motion.domains.iter().enumerate().next_back().map(|(di, d)| (di, d, d.knots.len().saturating_sub(1)));
    let q = |at: Option<(usize, &Domain, usize)>, j: usize| -> Vec<Point> {
        let Some((di, d, k)) = at else { return Vec::new() };
        d.knots.get(k).and_then(|knot| knot.q.get(j)).map_or_else(Vec::new, |&v| vec![at_knot(di, d, k, v)])
    };
    for name in ["l_knee", "r_knee"] {
        let j = q_index(name);
        let (initial, fin) =
            ((rad(INITIAL_KNEE_DEG.0), rad(INITIAL_KNEE_DEG.1)), (rad(FINAL_KNEE_DEG.0), rad(FINAL_KNEE_DEG.1)));
        b.range(&family(format!("initial knee {name}"), "Table 12", Quantity::Angle), initial, None, &q(first, j));
        b.range(&family(format!("final knee {name}"), "Table 12", Quantity::Angle), fin, None, &q(last, j));
    }
    let pitch = q_index("base_pitch");
    let (lo, hi) = (rad(FINAL_PITCH_DEG.0), rad(FINAL_PITCH_DEG.1));
    b.range(&family("initial torso pitch", "Table 12", Quantity::Angle), (0.0, 0.0), Some(hi - lo), &q(first, pitch));
    b.range(&family("final torso pitch", "Table 12", Quantity::Angle), (lo, hi), None, &q(last, pitch));
    let Some(d) = motion.domains.first() else { return };
    let chair = contact_base(d, Contact::Chair).and_then(|base| d.knots.first()?.wrench.get(base + 2));
    if let Some(&fz) = chair {
        let range = (INITIAL_CHAIR_SHARE.0 * weight, INITIAL_CHAIR_SHARE.1 * weight);
        let f = family("initial chair support F_z", "Table 12", Quantity::Force);
        b.range(&f, range, None, &[at_knot(0, d, 0, fz)]);
    }
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use super::*;

    fn repo(rel: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
    }

    #[test]
    fn polygon_margin_of_a_box() {
        let bx = [[0.0, -1.0], [2.0, -1.0], [2.0, 1.0], [0.0, 1.0]];
        for (p, want) in [([0.5, 0.0], 0.5), ([1.9, 0.2], 0.1), ([3.0, 0.0], -1.0)] {
            assert!((polygon_margin(&bx, p) - want).abs() < 1e-15, "{p:?}");
        }
        assert_eq!(polygon_size(&bx), 2.0);
    }

    #[test]
    fn each_bound_side_once_with_its_points() {
        let motion = Motion::load(repo("trajectories/chair_to_stand.mcap")).expect("the committed motion");
        let limits = Limits::load(repo("assets/urdf/limits.json")).expect("the limits");
        let all = bounds(&motion, &limits, 147.4);
        let knots: usize = motion.domains.iter().map(|d| d.knots.len()).sum();
        let first = all.first().expect("bounds");
        assert_eq!(
            (first.name.as_str(), first.side, first.points.len()),
            ("joint angle l_hip_frontal", Side::Lower, knots)
        );
        let mut seen: Vec<(&str, Side)> = all.iter().map(|b| (b.name.as_str(), b.side)).collect();
        let n = seen.len();
        seen.sort_by(|a, b| a.0.cmp(b.0).then((a.1 == Side::Upper).cmp(&(b.1 == Side::Upper))));
        seen.dedup();
        assert_eq!(seen.len(), n, "a bound side twice");
        let rate = all.iter().find(|b| b.name == "chair F_z rate" && b.side == Side::Upper).expect("the chair rate");
        assert_eq!(rate.points.len(), motion.domains[0].knots.len() - 1);
        assert_eq!(rate.points[0].label, "sitting[0-1]");
        assert!(all.iter().all(|b| b.points.iter().all(|p| b.margin(p).is_finite())));
    }
}
