//! A foot's sole as the region its own centre of pressure must stay in: the rectangle of the
//! model's corner frames (`*_sole_{fl,fr,rl,rr}`) in the sole frame's axes.
//!
//! The paper bounds only the ZMP of all the contacts together; a flat foot that cannot pull
//! needs its own CoP inside its sole too (`contact_rows`' CoP rows, the optimisation's
//! `foot_cop_margin`).

use exo_dynamics::Model;

use super::error::ControlError;
use crate::motion::Contact;

/// A sole rectangle in its sole frame's axes (x forward, y left), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoleRectangle {
    /// x min, x max.
    pub x: [f64; 2],
    /// y min, y max.
    pub y: [f64; 2],
}

impl SoleRectangle {
    /// The rectangle spanned by `foot`'s four corner frames, as seen from its sole frame
    /// (`r_sole` / `l_sole`; the corners must hang on the same body). `foot` must be a foot.
    pub fn from_model(model: &Model, foot: Contact) -> Result<Self, ControlError> {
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
        let mut rect = SoleRectangle { x: [f64::INFINITY, f64::NEG_INFINITY], y: [f64::INFINITY, f64::NEG_INFINITY] };
        for name in corners {
            let corner = frame(name)?;
            if corner.parent != sole_frame.parent {
                return Err(ControlError::Contacts { problem: "a sole corner frame is not on its sole's body" });
            }
            let p = to_sole.act_point(&corner.placement.translation);
            rect.x = [rect.x[0].min(p.x), rect.x[1].max(p.x)];
            rect.y = [rect.y[0].min(p.y), rect.y[1].max(p.y)];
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
