//! The contacts of the hybrid plant (eq. 4-5): which are active, where they are anchored,
//! the contact wrench vector Gamma and the position-level constraint error.
//!
//! Gamma is ordered as DESIGN.md fixes it: right foot (6: force, then moment about the sole
//! centre, world axes), left foot (6, likewise), chair (3: force at the sitting point, world
//! axes); it acts on the exo-system. A foot is a flat 6-D contact, the chair a 3-D point
//! contact.

use exo_dynamics::{FrameId, Model, Se3};
use nalgebra::{Matrix3, Vector3};

use super::error::BuildError;

/// Rows of Gamma (and of the contact Jacobian J) when every contact is active.
pub const GAMMA_LEN: usize = 15;

/// Which contacts hold the exo-system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactSet {
    /// No contact: a free-floating multibody (for checks such as energy conservation).
    None,
    /// The standing domain: both feet (12 constraints).
    Standing,
    /// The sitting domain: both feet and the chair (15 constraints).
    Sitting,
}

impl ContactSet {
    /// The number of contact constraints (rows of J).
    pub fn rows(self) -> usize {
        match self {
            ContactSet::None => 0,
            ContactSet::Standing => 12,
            ContactSet::Sitting => 15,
        }
    }

    /// Whether the feet are held.
    pub fn feet(self) -> bool {
        self != ContactSet::None
    }

    /// Whether the chair is held.
    pub fn chair(self) -> bool {
        self == ContactSet::Sitting
    }
}

/// The frames of the contacts and of the user force, looked up once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactFrames {
    pub right_sole: FrameId,
    pub left_sole: FrameId,
    pub sitting_point: FrameId,
    pub torso_top: FrameId,
}

impl ContactFrames {
    pub fn new(model: &Model) -> Result<Self, BuildError> {
        Ok(Self {
            right_sole: frame(model, "r_sole")?,
            left_sole: frame(model, "l_sole")?,
            sitting_point: frame(model, "sitting_point")?,
            torso_top: frame(model, "torso_top")?,
        })
    }
}

/// The frame called `name`, or [`BuildError::MissingFrame`].
pub(crate) fn frame(model: &Model, name: &'static str) -> Result<FrameId, BuildError> {
    model.frame_id(name).ok_or(BuildError::MissingFrame(name))
}

/// Where the contacts are held: the contact frames' placements at the moment the contact set
/// was (re)activated. The chair guard's switch to standing keeps the feet's anchors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchors {
    /// Pose of `r_sole` in the world.
    pub right_foot: Se3,
    /// Pose of `l_sole` in the world.
    pub left_foot: Se3,
    /// Position of `sitting_point` in the world.
    pub chair: Vector3<f64>,
}

/// The contact wrenches Gamma of one evaluation, in the order of the module docs. Rows of
/// inactive contacts are zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrenches {
    /// Gamma: `[right foot F, M; left foot F, M; chair F]`, N and N m, world axes.
    pub gamma: [f64; GAMMA_LEN],
    /// The contact set they belong to.
    pub contacts: ContactSet,
}

impl Wrenches {
    /// The right foot's wrench `[Fx, Fy, Fz, Mx, My, Mz]` at the sole centre, world axes.
    pub fn right_foot(&self) -> [f64; 6] {
        self.part(0)
    }

    /// The left foot's wrench `[Fx, Fy, Fz, Mx, My, Mz]` at the sole centre, world axes.
    pub fn left_foot(&self) -> [f64; 6] {
        self.part(6)
    }

    /// The chair's force `[Fx, Fy, Fz]` at the sitting point, world axes (zero when standing).
    pub fn chair(&self) -> [f64; 3] {
        [self.gamma[12], self.gamma[13], self.gamma[14]]
    }

    /// The chair's vertical force, the guard function of eq. 6.
    pub fn chair_fz(&self) -> f64 {
        self.gamma[14]
    }

    fn part(&self, start: usize) -> [f64; 6] {
        let mut out = [0.0; 6];
        out.copy_from_slice(&self.gamma[start..start + 6]);
        out
    }
}

/// How far the active contacts have drifted from their anchors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Drift {
    /// The largest distance of a contact point (sole centres, sitting point) from its
    /// anchor, m.
    pub position_m: f64,
    /// The largest rotation of a sole from its anchored orientation, rad.
    pub orientation_rad: f64,
}

/// The constraint error of a flat foot: `[p - p_anchor; log(R R_anchor^T)]`, world axes. Its
/// time derivative is the foot's `[linear; angular]` velocity (to first order in the error),
/// matching the rows of its Jacobian.
pub(crate) fn foot_error(anchor: &Se3, now: &Se3) -> [f64; 6] {
    let dp = now.translation - anchor.translation;
    let w = rotation_log(&(now.rotation * anchor.rotation.transpose()));
    [dp.x, dp.y, dp.z, w.x, w.y, w.z]
}

/// The rotation vector (axis times angle) of the rotation matrix `r`, accurate for small
/// angles: the angle is `atan2(sin, cos)` of the skew and trace parts, where an `acos` of the
/// trace alone would lose half the digits (1e-8 rad of noise) near the identity and can
/// return NaN when round-off puts the trace above 3.
pub(crate) fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    // 0.5 vee(R - R^T) = sin(theta) * axis.
    let w = 0.5 * Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let s = w.norm();
    let c = 0.5 * (r.trace() - 1.0);
    let theta = s.atan2(c);
    if s > 1e-300 {
        w * (theta / s)
    } else {
        w
    }
}
