//! The exo's lengths that follow its user (the adjustable thigh and shank, the ankle's height
//! over the ground) and the size of its sole plate.

use crate::parameter_file::ParameterFile;

/// The sole plate: length, width (m) and its centre ahead of the ankle (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoleSize {
    /// Along the foot.
    pub length: f64,
    /// Across the foot.
    pub width: f64,
    /// The centre ahead of the ankle joint.
    pub ahead: f64,
}

/// The user-dependent lengths of the exo: thigh, shank (adjustable) and the ankle's height.
pub(crate) struct Lengths {
    /// Hip to knee (m).
    pub(crate) thigh: f64,
    /// Knee to ankle (m).
    pub(crate) shank: f64,
    /// The ankle joint over the ground: over the user's sole, plus the exo sole (m).
    pub(crate) ankle: f64,
}

/// The lengths of the exo fitted to a user `height` (m) tall.
pub(crate) fn lengths(p: &ParameterFile, height: f64) -> Lengths {
    let g = &p.geometry;
    Lengths {
        thigh: g.thigh_ratio * height,
        shank: g.shank_ratio * height,
        ankle: g.ankle_ratio * height + g.sole_thickness_m,
    }
}
