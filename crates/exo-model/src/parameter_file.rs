//! The layout of `assets/model_parameters.json`, one struct a block, as serde reads it.
//!
//! Every number of the exo + user models is in that file (assets/README.md gives each one's
//! source); `assets/generate.py` reads the same file. Unknown fields are refused, so a typo in
//! a name is an error rather than a silently ignored value. Values are checked afterwards
//! ([`crate::validation`]).

use serde::Deserialize;

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterFile {
    /// The layout's version; this crate reads [`FORMAT_VERSION`].
    pub format_version: u32,
    /// What the file is.
    pub about: String,
    /// The users of the paper's Table 1 and the naming of a sampled one.
    pub users: Users,
    /// The leg joints, their Table 7 bounds and Table 8 torques.
    pub joints: Joints,
    /// Ratios of stature and the lengths the exo and the user share.
    pub geometry: Geometry,
    /// The exo sole plate.
    pub sole: Sole,
    /// Massless frames on the torso.
    pub frames: Frames,
    /// de Leva's segment parameters.
    pub de_leva: DeLeva,
    /// The exo's solids.
    pub exo: Exo,
    /// Visual materials, in the order the URDF lists them.
    pub materials: Vec<Material>,
}

/// The layout version this crate reads.
pub const FORMAT_VERSION: u32 = 1;

/// The leg joints and their child links, in the order `joints.leg` must list them and the generator builds them: the joint
/// placements (the knee at the thigh's length, ...) and the user segments hang on these names.
pub const LEG: [(&str, &str); 6] = [
    ("hip_frontal", "hip_frontal_link"),
    ("hip_transverse", "hip_transverse_link"),
    ("hip_sagittal", "thigh"),
    ("knee", "shank"),
    ("ankle_sagittal", "ankle_link"),
    ("ankle_henke", "foot"),
];

/// The `users` block.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Users {
    /// Where the numbers come from.
    pub source: String,
    /// Table 1's users, in the order `generate.py` writes them.
    pub table: Vec<TableUser>,
    /// The model name and header title of a sampled user's URDF.
    pub sampled: Naming,
    /// The user masses the model is meant for (kg), `[low, high]`.
    pub plausible_mass_kg: [f64; 2],
    /// The user heights the model is meant for (m), `[low, high]`.
    pub plausible_height_m: [f64; 2],
}

/// One user of Table 1.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableUser {
    /// The URDF file stem and robot name, e.g. `exo_nominal`.
    pub stem: String,
    /// The name in the URDF's header comment, e.g. `Nominal`.
    pub title: String,
    /// User mass (kg).
    pub mass_kg: f64,
    /// User height (m).
    pub height_m: f64,
}

/// A URDF's robot name and the user's name in its header comment.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Naming {
    /// The robot name.
    pub stem: String,
    /// The name in the header comment.
    pub title: String,
}

/// The `joints` block.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joints {
    /// Where the numbers come from.
    pub source: String,
    /// The joints of one leg, from the pelvis down (DESIGN.md's q order).
    pub leg: Vec<LegJoint>,
    /// The hardware bounds are Table 7's widened by this on each side (deg).
    pub hardware_margin_deg: f64,
    /// The URDF velocity limit of every joint (rad/s).
    pub velocity_limit_rad_s: f64,
}

/// One leg joint.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegJoint {
    /// The joint's name without its side, e.g. `knee`.
    pub name: String,
    /// The link it moves, without its side, e.g. `shank`.
    pub child_link: String,
    /// The left leg's axis (the right one is mirrored).
    pub axis_left: AxisSpec,
    /// Table 7 lower bound (deg).
    pub opt_lower_deg: f64,
    /// Table 7 upper bound (deg).
    pub opt_upper_deg: f64,
    /// Table 8 maximum torque (N m), the URDF's effort.
    pub torque_max_nm: f64,
    /// Table 8 nominal torque (N m).
    pub torque_nominal_nm: f64,
}

/// A joint axis in its parent link's frame.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum AxisSpec {
    /// A unit vector.
    Xyz([f64; 3]),
    /// In the foot's sagittal plane, this many degrees above its x axis, rising forward (the
    /// Henke axis).
    SagittalPlaneDeg(f64),
}

/// The `geometry` block: ratios are of the user's stature H.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Where the numbers come from.
    pub source: String,
    /// Hip joint to the pelvis centre (m).
    pub hip_half_width_m: f64,
    /// Hip to knee, of H.
    pub thigh_ratio: f64,
    /// Knee to ankle, of H.
    pub shank_ratio: f64,
    /// Ankle joint above the user's sole, of H.
    pub ankle_ratio: f64,
    /// The exo sole under the user's shoe (m).
    pub sole_thickness_m: f64,
    /// Shoulder (acromion) height above the floor, of H.
    pub shoulder_height_ratio: f64,
    /// Bi-acromial breadth, of H.
    pub shoulder_width_ratio: f64,
    /// The user's heel behind the ankle, of the foot's length.
    pub user_heel_behind_ankle: f64,
    /// The user's foot CoM below the ankle, of the ankle height.
    pub user_foot_com_drop: f64,
}

/// The `sole` block.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sole {
    /// Where the numbers come from.
    pub source: String,
    /// Length along the foot (m).
    pub length_m: f64,
    /// Width (m).
    pub width_m: f64,
    /// The Table 1 user (stem) whose standing CoM the sole centre sits under.
    pub centre_under_user: String,
    /// Fixed-point iterations of that placement.
    pub centre_iterations: u32,
    /// Decimals (of a metre) it is rounded to.
    pub centre_decimals: u32,
}

/// The `frames` block (torso frame, m).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frames {
    /// Where the numbers come from.
    pub source: String,
    /// The seat contact point.
    pub sitting_point_m: [f64; 3],
    /// The IMU.
    pub imu_m: [f64; 3],
}

/// The `de_leva` block.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeLeva {
    /// Where the numbers come from.
    pub source: String,
    /// The reference subject's stature (m); lengths scale by H / this.
    pub stature_m: f64,
    /// The segments the model uses.
    pub segments: Segments,
}

/// de Leva's segments, by name.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segments {
    /// Head + neck.
    pub head: Segment,
    /// Trunk.
    pub trunk: Segment,
    /// Upper arm.
    pub upper_arm: Segment,
    /// Forearm.
    pub forearm: Segment,
    /// Hand.
    pub hand: Segment,
    /// Thigh.
    pub thigh: Segment,
    /// Shank.
    pub shank: Segment,
    /// Foot.
    pub foot: Segment,
}

/// One de Leva segment (fractions of the segment's length unless named otherwise).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// de Leva's endpoint names, origin first.
    pub endpoints: String,
    /// Of the body mass.
    pub mass_fraction: f64,
    /// The reference subject's segment length (m).
    pub length_m: f64,
    /// The CoM from the origin endpoint.
    pub com_fraction: f64,
    /// Radius of gyration, sagittal column.
    pub r_sagittal: f64,
    /// Radius of gyration, transverse column.
    pub r_transverse: f64,
    /// Radius of gyration, longitudinal column.
    pub r_longitudinal: f64,
}

/// The `exo` block: the solids of each exo link, centres in the link frame (the left leg's).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Exo {
    /// Where the numbers come from.
    pub source: String,
    /// The exo's total, which the solids must sum to (kg).
    pub mass_kg: f64,
    /// Torso + pelvis.
    pub torso: Torso,
    /// Above the hip.
    pub hip_frontal_link: Bracket,
    /// Beside the hip.
    pub hip_transverse_link: HipMotor,
    /// The adjustable thigh.
    pub thigh: Limb,
    /// The adjustable shank.
    pub shank: Limb,
    /// Between the two ankle axes.
    pub ankle_link: Cross,
    /// Sole + ankle upright.
    pub foot: Foot,
}

/// The torso's solids.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Torso {
    /// Back frame, battery, electronics.
    pub back_unit: BoxSolid,
    /// Pelvis frame and the two frontal-hip motors.
    pub pelvis_frame: BoxSolid,
}

/// The hip frontal link's solid.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bracket {
    /// Bracket + transverse-hip motor.
    pub bracket: BoxSolid,
}

/// The hip transverse link's solid.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HipMotor {
    /// Bracket + sagittal-hip motor.
    pub motor: CylinderSolid,
}

/// An adjustable limb link: a beam from its joint to the next, and a motor on it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limb {
    /// The beam (a box the link's length long).
    pub beam: Beam,
    /// The motor, on the link's axis.
    pub motor: LimbMotor,
}

/// The ankle link's solid.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cross {
    /// The cross-piece.
    pub cross: BoxSolid,
}

/// The foot's solids.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Foot {
    /// The sole plate (its size is the sole's, its thickness the geometry's).
    pub sole_plate: SolePlate,
    /// The upright from the sole plate to the ankle.
    pub upright: Beam,
}

/// A box of fixed size and place.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSolid {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Edges along the link's x, y, z (m).
    pub box_m: [f64; 3],
    /// Centre in the link frame (m).
    pub centre_m: [f64; 3],
    /// A name of `materials`.
    pub material: String,
}

/// A solid cylinder of fixed size and place.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderSolid {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Radius (m).
    pub radius_m: f64,
    /// Length (m).
    pub length_m: f64,
    /// Its symmetry axis, a link axis.
    pub axis: LinkAxis,
    /// Centre in the link frame (m).
    pub centre_m: [f64; 3],
    /// A name of `materials`.
    pub material: String,
}

/// A box along the link's z axis whose length is set by the user's size.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Beam {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Its x and y edges (m).
    pub section_m: [f64; 2],
    /// A name of `materials`.
    pub material: String,
}

/// A cylinder on a limb's axis, a fraction of the limb's length below its joint.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimbMotor {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Radius (m).
    pub radius_m: f64,
    /// Length (m).
    pub length_m: f64,
    /// Its symmetry axis, a link axis.
    pub axis: LinkAxis,
    /// Its centre below the joint, of the limb's length.
    pub down_fraction: f64,
    /// A name of `materials`.
    pub material: String,
}

/// The sole plate: only its mass and look are its own.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolePlate {
    /// Mass (kg).
    pub mass_kg: f64,
    /// A name of `materials`.
    pub material: String,
}

/// A link axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinkAxis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

/// A visual material.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Its name.
    pub name: String,
    /// Its colour, as the URDF writes it.
    pub rgba: String,
}
