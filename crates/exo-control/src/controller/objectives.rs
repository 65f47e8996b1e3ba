//! Which outputs the SU stages track: the motion file's virtual constraints (ours, Section
//! IV-C) or the literature's objectives of eq. 36, whose desired evolution
//! [`super::literature_fit`] fits (std builds).

use crate::outputs::OutputSet;

/// The objectives of the SU stages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Objectives {
    /// The motion file's virtual constraints and their Bezier fits (ours).
    #[default]
    Motion,
    /// y_lit1 of eq. 36: CoM x, CoM y, yaw, CoM z, half knee difference, mean sagittal ankle.
    Literature1,
    /// y_lit2 of eq. 36: pitch, roll, yaw, mean knee, half knee difference, mean sagittal ankle.
    Literature2,
}

impl Objectives {
    /// The output set of a literature choice (None: the motion's own).
    pub fn literature_set(self) -> Option<OutputSet> {
        match self {
            Objectives::Motion => None,
            Objectives::Literature1 => Some(OutputSet::Literature1),
            Objectives::Literature2 => Some(OutputSet::Literature2),
        }
    }
}
