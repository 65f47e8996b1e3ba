//! [`Guard`]: how a domain of the hybrid motion ends (Section II-C, eq. 6; Fig. 5).

/// How a domain ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Guard {
    /// The chair's vertical force reaches 0 (eq. 6).
    ChairFzZero,
    /// The ZMP enters the feet's support polygon.
    ZmpInFeetPolygon,
    /// The motion ends (the last domain).
    End,
}

impl Guard {
    /// The guard's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Guard::ChairFzZero => "chair_fz_zero",
            Guard::ZmpInFeetPolygon => "zmp_in_feet_polygon",
            Guard::End => "end",
        }
    }

    /// The guard of a name in the file.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "chair_fz_zero" => Some(Guard::ChairFzZero),
            "zmp_in_feet_polygon" => Some(Guard::ZmpInFeetPolygon),
            "end" => Some(Guard::End),
            _ => None,
        }
    }
}
