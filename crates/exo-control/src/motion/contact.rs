//! A domain's contacts and how it ends.

/// A contact of a domain, in the order of its wrench in Gamma.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// The right sole: flat 6-D contact, `[force; moment]` at the sole centre, world axes.
    RightFoot,
    /// The left sole: flat 6-D contact.
    LeftFoot,
    /// The chair: 3-D point contact, force at the sitting point, world axes.
    Chair,
}

impl Contact {
    /// The contact's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Contact::RightFoot => "right_foot",
            Contact::LeftFoot => "left_foot",
            Contact::Chair => "chair",
        }
    }

    /// Number of wrench components (6 for a foot, 3 for the chair).
    pub fn dim(self) -> usize {
        match self {
            Contact::RightFoot | Contact::LeftFoot => 6,
            Contact::Chair => 3,
        }
    }

    /// The contact of a name in the file.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "right_foot" => Some(Contact::RightFoot),
            "left_foot" => Some(Contact::LeftFoot),
            "chair" => Some(Contact::Chair),
            _ => None,
        }
    }
}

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
