//! A foot's sole as the region its own centre of pressure must stay in: the rectangle of the
//! model's corner frames (`*_sole_{fl,fr,rl,rr}`) in the sole frame's axes.
//!
//! The paper bounds only the ZMP of all the contacts together; a flat foot that cannot pull
//! needs its own CoP inside its sole too (`contact_rows`' CoP rows, the optimisation's
//! `foot_cop_margin`).

use exo_dynamics::Model;

use super::error::ControlError;
use crate::contact::Contact;

/// A sole rectangle in its sole frame's axes (x forward, y left), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoleRectangle {
    /// x min, x max.
    pub x: [f64; 2],
    /// y min, y max.
    pub y: [f64; 2],
}

/// A sole's four force sensors: their positions in the sole frame's axes (x forward, y left),
/// m, in the order of [`super::Sensors::foot_forces`] (front-left, front-right, rear-left,
/// rear-right).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoleCorners {
    /// (x, y) of each corner.
    pub points: [[f64; 2]; 4],
}

impl SoleCorners {
    /// The corners of `foot` from its corner frames (`*_sole_{fl,fr,rl,rr}`), as seen from its
    /// sole frame. `foot` must be a foot.
    pub fn from_model(model: &Model, foot: Contact) -> Result<Self, ControlError> {
        let mut points = [[0.0; 2]; 4];
        for (p, c) in points.iter_mut().zip(corner_points(model, foot)?) {
            *p = c;
        }
        Ok(SoleCorners { points })
    }

    /// The foot's `[Fz, Mx, My]` (sole axes, about the sole frame's origin) of the four vertical
    /// corner forces `f`: the sum, `sum f_i y_i` and `-sum f_i x_i`.
    pub fn wrench(&self, f: &[f64; 4]) -> [f64; 3] {
        let mut w = [0.0; 3];
        for (fi, [x, y]) in f.iter().zip(self.points) {
            w[0] += fi;
            w[1] += fi * y;
            w[2] -= fi * x;
        }
        w
    }
}

/// The four corner frames of `foot` in its sole frame's axes, in sensor order.
fn corner_points(model: &Model, foot: Contact) -> Result<[[f64; 2]; 4], ControlError> {
    let (sole, corners) = match foot {
        Contact::RightFoot => ("r_sole", ["r_sole_fl", "r_sole_fr", "r_sole_rl", "r_sole_rr"]),
        Contact::LeftFoot => ("l_sole", ["l_sole_fl", "l_sole_fr", "l_sole_rl", "l_sole_rr"]),
        Contact::Chair => return Err(ControlError::Contacts { problem: "the chair has no sole" }),
    };
    let frame = |name: &'static str| {
        let id = model.frame_id(name).ok_or(ControlError::MissingFrame { name })?;
        model.frame(id).map_err(ControlError::from)
    };
    let sole_frame = frame(sole)?;
    let to_sole = sole_frame.placement.inverse();
    let mut points = [[0.0; 2]; 4];
    for (p, name) in points.iter_mut().zip(corners) {
        let corner = frame(name)?;
        if corner.parent != sole_frame.parent {
            return Err(ControlError::Contacts { problem: "a sole corner frame is not on its sole's body" });
        }
        let c = to_sole.act_point(&corner.placement.translation);
        *p = [c.x, c.y];
    }
    Ok(points)
}

impl SoleRectangle {
    /// The rectangle spanned by `foot`'s four corner frames, as seen from its sole frame
    /// (`r_sole` / `l_sole`; the corners must hang on the same body). `foot` must be a foot.
    pub fn from_model(model: &Model, foot: Contact) -> Result<Self, ControlError> {
        let mut rect = SoleRectangle { x: [f64::INFINITY, f64::NEG_INFINITY], y: [f64::INFINITY, f64::NEG_INFINITY] };
        for [x, y] in corner_points(model, foot)? {
            rect.x = [rect.x[0].min(x), rect.x[1].max(x)];
            rect.y = [rect.y[0].min(y), rect.y[1].max(y)];
        }
        if !(rect.x[1] - rect.x[0] > 0.0 && rect.y[1] - rect.y[0] > 0.0) {
            return Err(ControlError::Contacts { problem: "a sole's corner frames span no area" });
        }
        Ok(rect)
    }

    /// The rectangle shrunk by `margin` on every side (`field` names the setting in the error
    /// when the margin is negative, not finite, or leaves nothing).
    pub fn shrunk(&self, margin: f64, field: &'static str) -> Result<Self, ControlError> {
        let s =
            SoleRectangle { x: [self.x[0] + margin, self.x[1] - margin], y: [self.y[0] + margin, self.y[1] - margin] };
        if !(margin.is_finite() && margin >= 0.0 && s.x[0] < s.x[1] && s.y[0] < s.y[1]) {
            return Err(ControlError::BadSetting { field });
        }
        Ok(s)
    }

    /// How far `p` (sole axes) lies outside the rectangle, m (0 inside).
    pub fn outside(&self, p: [f64; 2]) -> f64 {
        (self.x[0] - p[0]).max(p[0] - self.x[1]).max(self.y[0] - p[1]).max(p[1] - self.y[1]).max(0.0)
    }
}
