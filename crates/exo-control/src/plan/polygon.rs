//! The support polygons of a motion (eq. 12-14, Fig. 4; DESIGN.md "ZMP"), and which one a domain
//! keeps its ZMP in. Their vertices are sized once, when a plan is filled.

use alloc::vec::Vec;

/// The support polygon a domain keeps its ZMP in (`domains[i].zmp_polygon`): one of the
/// optimisation's shrunk polygons of [`SupportPolygons`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZmpPolygon {
    /// `sp_both_opt`: the soles and the chair, shrunk.
    SpBothOpt,
    /// `sp_feet_opt`: the soles, shrunk.
    SpFeetOpt,
}

impl ZmpPolygon {
    /// The polygon's name in the file (its `support_polygons` key).
    pub fn name(self) -> &'static str {
        match self {
            ZmpPolygon::SpBothOpt => "sp_both_opt",
            ZmpPolygon::SpFeetOpt => "sp_feet_opt",
        }
    }

    /// The polygon of a name in the file.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "sp_both_opt" => Some(ZmpPolygon::SpBothOpt),
            "sp_feet_opt" => Some(ZmpPolygon::SpFeetOpt),
            _ => None,
        }
    }
}

/// One of the five support polygons of [`SupportPolygons`], by its `support_polygons` key
/// (the meta's `final_com_polygon` names one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SupportPolygon {
    /// `sp_both`: the soles and the chair (Fig. 4a).
    SpBoth,
    /// `sp_both_opt`: `sp_both` shrunk.
    SpBothOpt,
    /// `sp_feet`: the soles (Fig. 4b).
    SpFeet,
    /// `sp_feet_opt`: `sp_feet` shrunk.
    SpFeetOpt,
    /// `sp_feet_ss`: Table 12's SP_feet_SS, `sp_feet_opt` cut to the soles' inner edges in y.
    SpFeetSs,
}

impl SupportPolygon {
    /// Every support polygon, in the order of the file's `support_polygons`.
    pub const ALL: [SupportPolygon; 5] = [
        SupportPolygon::SpBoth,
        SupportPolygon::SpBothOpt,
        SupportPolygon::SpFeet,
        SupportPolygon::SpFeetOpt,
        SupportPolygon::SpFeetSs,
    ];

    /// The polygon's name in the file (its `support_polygons` key).
    pub fn name(self) -> &'static str {
        match self {
            SupportPolygon::SpBoth => "sp_both",
            SupportPolygon::SpBothOpt => "sp_both_opt",
            SupportPolygon::SpFeet => "sp_feet",
            SupportPolygon::SpFeetOpt => "sp_feet_opt",
            SupportPolygon::SpFeetSs => "sp_feet_ss",
        }
    }

    /// The polygon of a name in the file.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl From<ZmpPolygon> for SupportPolygon {
    fn from(p: ZmpPolygon) -> Self {
        match p {
            ZmpPolygon::SpBothOpt => SupportPolygon::SpBothOpt,
            ZmpPolygon::SpFeetOpt => SupportPolygon::SpFeetOpt,
        }
    }
}

/// Support polygons: vertices `[x, y]` in the world, m, convex and counter-clockwise.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportPolygons {
    /// Hull of both soles and the chair's footprint.
    pub sp_both: Vec<[f64; 2]>,
    /// `sp_both` shrunk by the optimisation margin.
    pub sp_both_opt: Vec<[f64; 2]>,
    /// Hull of the soles.
    pub sp_feet: Vec<[f64; 2]>,
    /// `sp_feet` shrunk by the optimisation margin.
    pub sp_feet_opt: Vec<[f64; 2]>,
    /// Table 12's SP_feet_SS: `sp_feet_opt` cut to the soles' inner edges in y ("a smaller
    /// polygon between the feet"; the chair-to-crouch-to-stand's final CoM).
    pub sp_feet_ss: Vec<[f64; 2]>,
}

impl SupportPolygons {
    /// The vertices of the polygon a domain's [`ZmpPolygon`] names.
    pub fn zmp(&self, polygon: ZmpPolygon) -> &[[f64; 2]] {
        self.get(polygon.into())
    }

    /// The vertices of a support polygon.
    pub fn get(&self, polygon: SupportPolygon) -> &[[f64; 2]] {
        match polygon {
            SupportPolygon::SpBoth => &self.sp_both,
            SupportPolygon::SpBothOpt => &self.sp_both_opt,
            SupportPolygon::SpFeet => &self.sp_feet,
            SupportPolygon::SpFeetOpt => &self.sp_feet_opt,
            SupportPolygon::SpFeetSs => &self.sp_feet_ss,
        }
    }
}
