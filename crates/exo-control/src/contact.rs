//! [`Contact`]: the contacts of the hybrid model (DESIGN.md, "Contacts"): two flat feet and the
//! chair's point, in the order of their wrenches in Gamma (eq. 4-5).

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
