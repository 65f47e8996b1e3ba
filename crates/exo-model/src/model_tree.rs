//! The exo + user model of one user as the URDF lists it: links and joints in file order.
//!
//! A port of generate.py's `build` (its structure and its arithmetic, step for step): the exo
//! torso with the user's head, trunk and arms and the torso frames on it, then each leg from
//! the hip down, the user's thigh, shank and foot and the sole frames on their exo links. The
//! numbers all come from the [`ParameterFile`]; assets/README.md explains each placement.

use crate::exo_lengths::{lengths, SoleSize};
use crate::exo_solids::{exo_leg_links, torso_solids};
use crate::parameter_file::{AxisSpec, ParameterFile, Segment, LEG};
use crate::solids::{combine, diag, Inertial, Solid, Vec3};

/// A link: its inertial (none for a massless frame), visuals and the comment above it.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Its name.
    pub name: String,
    /// Mass, CoM and inertia, if it has mass.
    pub inertial: Option<Inertial>,
    /// The exo solids drawn.
    pub visuals: Vec<Solid>,
    /// The comment line the URDF puts above it.
    pub comment: Option<String>,
}

/// A revolute joint's `<limit>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Lower bound (rad).
    pub lower: f64,
    /// Upper bound (rad).
    pub upper: f64,
    /// Effort (N m).
    pub effort: f64,
    /// Velocity (rad/s).
    pub velocity: f64,
}

/// A joint: revolute (with an axis and limits) or fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// The parent link.
    pub parent: String,
    /// The child link.
    pub child: String,
    /// Origin in the parent frame (no rotation).
    pub xyz: Vec3,
    /// Axis and limits of a revolute joint; `None` for a fixed one.
    pub revolute: Option<(Vec3, Limit)>,
}

/// One element of the file.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// A `<link>`.
    Link(Link),
    /// A `<joint>`.
    Joint(Joint),
}

/// The model of one user, in URDF file order.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelTree {
    /// The robot name.
    pub name: String,
    /// Links and joints.
    pub items: Vec<Item>,
}

impl ModelTree {
    fn link(&mut self, name: &str, inertial: Option<Inertial>, visuals: Vec<Solid>, comment: Option<&str>) {
        let comment = comment.map(str::to_string);
        self.items.push(Item::Link(Link { name: name.to_string(), inertial, visuals, comment }));
    }

    /// A fixed child link `name` (a user segment or a massless frame) at `xyz` of `parent`.
    fn fixed(&mut self, name: &str, parent: &str, xyz: Vec3, inertial: Option<Inertial>, comment: &str) {
        self.items.push(Item::Joint(Joint {
            name: format!("{name}_joint"),
            parent: parent.to_string(),
            child: name.to_string(),
            xyz,
            revolute: None,
        }));
        self.link(name, inertial, Vec::new(), Some(comment));
    }
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A de Leva segment of `mass` and `length` with its CoM at `com`: inertia m (r L)^2 about
/// the CoM. Upright segments: sagittal column on x, transverse on y, longitudinal on z; the
/// foot (`long_axis_x`): longitudinal on x, transverse on y, sagittal on z.
fn segment(s: &Segment, mass: f64, length: f64, com: Vec3, long_axis_x: bool) -> Inertial {
    let i_sag = mass * (s.r_sagittal * length).powf(2.0);
    let i_tr = mass * (s.r_transverse * length).powf(2.0);
    let i_long = mass * (s.r_longitudinal * length).powf(2.0);
    let inertia = if long_axis_x { diag(i_long, i_tr, i_sag) } else { diag(i_sag, i_tr, i_long) };
    Inertial { mass, com, inertia }
}

/// The joint axes of one leg; the right leg's are the left's mirrored through y = 0 (a
/// mirror turns an axis a into -M a: x and z flip, y stays).
fn leg_axes(p: &ParameterFile, side: f64) -> Vec<Vec3> {
    p.joints
        .leg
        .iter()
        .map(|j| {
            let a = match j.axis_left {
                AxisSpec::Xyz(a) => a,
                AxisSpec::SagittalPlaneDeg(deg) => {
                    let c = deg.to_radians().cos();
                    let s = deg.to_radians().sin();
                    let n = c.hypot(s);
                    [c / n, 0.0, s / n]
                }
            };
            if side > 0.0 {
                a
            } else {
                [-a[0], a[1], -a[2]]
            }
        })
        .collect()
}

/// Python's `round(x, decimals)`: the nearest value with that many decimals.
pub(crate) fn round_decimals(x: f64, decimals: u32) -> f64 {
    format!("{:.*}", decimals as usize, x).parse().unwrap_or(x)
}

/// The hardware bounds (deg): Table 7 widened by the margin, and wide enough to hold 0.
fn hardware_bounds(p: &ParameterFile, lo_deg: f64, hi_deg: f64) -> (f64, f64) {
    let margin = p.joints.hardware_margin_deg;
    let lo = lo_deg.min(0.0) - margin;
    let hi = hi_deg.max(0.0) + margin;
    (round_decimals(lo, 9), round_decimals(hi, 9))
}

/// The model of a user of `mass` (kg) and `height` (m), named `name`, on the exo with `sole`.
pub fn build(p: &ParameterFile, name: &str, mass: f64, height: f64, sole: SoleSize) -> ModelTree {
    let g = &p.geometry;
    let dl = &p.de_leva.segments;
    let l = lengths(p, height);
    let s = height / p.de_leva.stature_m;
    let mut m = ModelTree { name: name.to_string(), items: Vec::new() };

    let solids = torso_solids(p);
    let inertial = combine(&solids.iter().map(|s| s.inertial).collect::<Vec<_>>());
    m.link(
        "torso",
        Some(inertial),
        solids,
        Some("exo torso + pelvis; origin at the pelvis centre between the hip joints"),
    );

    let head = &dl.head;
    let length = head.length_m * s;
    let vertex = 1.0 - g.thigh_ratio - g.shank_ratio - g.ankle_ratio;
    m.fixed(
        "user_head",
        "torso",
        [0.0, 0.0, vertex * height],
        Some(segment(head, head.mass_fraction * mass, length, [0.0, 0.0, -head.com_fraction * length], false)),
        "user head + neck (de Leva VERT-MIDG); origin at the vertex",
    );
    let trunk = &dl.trunk;
    let length = trunk.length_m * s;
    m.fixed(
        "user_trunk",
        "torso",
        [0.0, 0.0, 0.0],
        Some(segment(
            trunk,
            trunk.mass_fraction * mass,
            length,
            [0.0, 0.0, (1.0 - trunk.com_fraction) * length],
            false,
        )),
        "user trunk (de Leva SUPR-MIDH); origin at mid-hip",
    );
    let shoulder_z = (g.shoulder_height_ratio - (1.0 - vertex)) * height;
    for (side, tag) in [(1.0, "l"), (-1.0, "r")] {
        let mut joint_pos = [0.0, side * 0.5 * g.shoulder_width_ratio * height, shoulder_z];
        for (name, seg, origin) in
            [("upper_arm", &dl.upper_arm, "shoulder"), ("forearm", &dl.forearm, "elbow"), ("hand", &dl.hand, "wrist")]
        {
            let length = seg.length_m * s;
            m.fixed(
                &format!("user_{tag}_{name}"),
                "torso",
                joint_pos,
                Some(segment(seg, seg.mass_fraction * mass, length, [0.0, 0.0, -seg.com_fraction * length], false)),
                &format!(
                    "user {}, hanging alongside the trunk; origin at the {origin} joint centre",
                    name.replace('_', " ")
                ),
            );
            joint_pos = add(joint_pos, [0.0, 0.0, -length]);
        }
    }
    m.fixed(
        "torso_top",
        "torso",
        [0.0, 0.0, trunk.length_m * s],
        None,
        "frame: top of the user's trunk (suprasternale level), user force",
    );
    m.fixed("sitting_point", "torso", p.frames.sitting_point_m, None, "frame: seat contact point under the hips");
    m.fixed("imu", "torso", p.frames.imu_m, None, "frame: torso IMU on the back frame");

    for (side, tag) in [(1.0, "l"), (-1.0, "r")] {
        let links = exo_leg_links(p, height, side, sole);
        let axes = leg_axes(p, side);
        let origins = [
            [0.0, side * g.hip_half_width_m, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -l.thigh],
            [0.0, 0.0, -l.shank],
            [0.0, 0.0, 0.0],
        ];
        let mut parent = "torso".to_string();
        for (k, (joint, solids)) in p.joints.leg.iter().zip(links).enumerate() {
            let (suffix, child_link) = LEG[k];
            let child = format!("{tag}_{child_link}");
            let (lo, hi) = hardware_bounds(p, joint.opt_lower_deg, joint.opt_upper_deg);
            let limit = Limit {
                lower: lo.to_radians(),
                upper: hi.to_radians(),
                effort: joint.torque_max_nm,
                velocity: p.joints.velocity_limit_rad_s,
            };
            m.items.push(Item::Joint(Joint {
                name: format!("{tag}_{suffix}"),
                parent: parent.clone(),
                child: child.clone(),
                xyz: origins[k],
                revolute: Some((axes[k], limit)),
            }));
            let inertial = combine(&solids.iter().map(|s| s.inertial).collect::<Vec<_>>());
            m.link(&child, Some(inertial), solids, None);
            match suffix {
                "hip_sagittal" => {
                    let seg = &dl.thigh;
                    m.fixed(
                        &format!("user_{tag}_thigh"),
                        &child,
                        [0.0, 0.0, 0.0],
                        Some(segment(
                            seg,
                            seg.mass_fraction * mass,
                            l.thigh,
                            [0.0, 0.0, -seg.com_fraction * l.thigh],
                            false,
                        )),
                        "user thigh on the exo thigh; origin at the hip joint",
                    );
                }
                "knee" => {
                    let seg = &dl.shank;
                    m.fixed(
                        &format!("user_{tag}_shank"),
                        &child,
                        [0.0, 0.0, 0.0],
                        Some(segment(
                            seg,
                            seg.mass_fraction * mass,
                            l.shank,
                            [0.0, 0.0, -seg.com_fraction * l.shank],
                            false,
                        )),
                        "user shank on the exo shank; origin at the knee joint",
                    );
                }
                "ankle_henke" => foot_items(&mut m, p, tag, &child, mass, height, s, sole),
                _ => {}
            }
            parent = child;
        }
    }
    m
}

/// On the exo foot `child`: the user's foot, the sole centre and its four corner frames.
#[allow(clippy::too_many_arguments)]
fn foot_items(
    m: &mut ModelTree,
    p: &ParameterFile,
    tag: &str,
    child: &str,
    mass: f64,
    height: f64,
    s: f64,
    sole: SoleSize,
) {
    let g = &p.geometry;
    let seg = &p.de_leva.segments.foot;
    let l = lengths(p, height);
    let flen = seg.length_m * s;
    let foot_com =
        [(seg.com_fraction - g.user_heel_behind_ankle) * flen, 0.0, -g.user_foot_com_drop * g.ankle_ratio * height];
    m.fixed(
        &format!("user_{tag}_foot"),
        child,
        [0.0, 0.0, 0.0],
        Some(segment(seg, seg.mass_fraction * mass, flen, foot_com, true)),
        "user foot on the exo foot; origin at the ankle joint",
    );
    let centre = [sole.ahead, 0.0, -l.ankle];
    m.fixed(&format!("{tag}_sole"), child, centre, None, "frame: sole centre on the ground, axes of the foot");
    let (hl, hw) = (0.5 * sole.length, 0.5 * sole.width);
    for (corner, dx, dy) in [("fl", hl, hw), ("fr", hl, -hw), ("rl", -hl, hw), ("rr", -hl, -hw)] {
        m.fixed(
            &format!("{tag}_sole_{corner}"),
            child,
            add(centre, [dx, dy, 0.0]),
            None,
            "frame: force sensor at the sole corner",
        );
    }
}
