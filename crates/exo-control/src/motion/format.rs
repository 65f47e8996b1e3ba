//! The motion file format's names and numbers (`trajectories/README.md`, "MCAP motion
//! files"): the meta's format tag and version, topics, schema names, encodings, tolerances.

/// The `format` field of the meta message.
pub const FORMAT: &str = "exo.motion";
/// The format version this loader reads.
pub const FORMAT_VERSION: u64 = 1;
/// Number of generalised coordinates (q, qdot, qddot).
pub const NQ: usize = exo_dynamics::EXO_NQ;
/// Number of joint torques (u, ordered as `q_names[6..]`).
pub const NU: usize = exo_dynamics::EXO_NU;
/// The meta channel's topic.
pub const META_TOPIC: &str = "/motion/meta";
/// Schema name of the meta message.
pub const SCHEMA_META: &str = "exo.motion.Meta";
/// Schema name of a knot message.
pub const SCHEMA_KNOT: &str = "exo.motion.Knot";
/// Schema name of a virtual-constraints message.
pub const SCHEMA_VC: &str = "exo.motion.VirtualConstraints";
/// Schema name of a Bezier message.
pub const SCHEMA_BEZIER: &str = "exo.motion.Bezier";
/// Every channel's schema encoding.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// Every channel's message encoding.
pub const MESSAGE_ENCODING: &str = "json";
/// How the feedforward terms are interpolated between knots; the meta must say exactly this.
pub const FEEDFORWARD_INTERPOLATION: &str = "piecewise linear in t between knots";
/// Relative tolerance, scaled by `max(1, |t|)`, on times that must agree.
pub const TIME_TOL: f64 = 1e-9;
/// `zeta_torso` must equal `R(q)^T zeta_world` to this, scaled by `max(1, |zeta|)`.
pub const ZETA_TOL: f64 = 1e-9;
/// The longest MCAP record accepted, in a chunk or not, bytes (16 MiB; a motion file's largest
/// record, its meta message, is a few kB). A longer declared length is [`MotionError::Corrupt`](super::MotionError::Corrupt)
/// before anything is allocated for it.
pub const MAX_RECORD_BYTES: usize = 16 << 20;

/// The topic of a domain's knots.
pub fn knot_topic(domain: &str) -> String {
    format!("/motion/{domain}/knot")
}

/// The topic of a domain's virtual constraints.
pub fn vc_topic(domain: &str) -> String {
    format!("/motion/{domain}/virtual_constraints")
}

/// The topic of a domain's Bezier fit.
pub fn bezier_topic(domain: &str) -> String {
    format!("/motion/{domain}/bezier")
}
