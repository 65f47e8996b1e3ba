//! What a sample needs of the plant's geometry: the centre of mass, the ZMP of the plant's
//! wrenches and the user force ([`exo_control::zmp`], the controller's function), and how far
//! each foot's own centre of pressure lies outside its sole.

use exo_control::contact::Contact;
use exo_control::controller::{ControlError, SoleRectangle};
use exo_control::zmp::WrenchSum;
use exo_dynamics::{center_of_mass, frame_placement, Data, FrameId, Model};
use nalgebra::Vector3;

use super::record::Sample;
use crate::error::SimError;
use crate::plants::ContactSet;

/// The frames a sample's ZMP and CoM need.
pub(super) struct Geometry {
    data: Data,
    /// Right sole, left sole, sitting point, torso top.
    frames: [FrameId; 4],
    /// Each sole's rectangle in its own axes (the corner frames).
    soles: [SoleRectangle; 2],
}

impl Geometry {
    /// The frames of the plant model `model`.
    pub fn new(model: &Model) -> Result<Self, SimError> {
        let id = |n: &'static str| model.frame_id(n).ok_or(SimError::Control(ControlError::MissingFrame { name: n }));
        let soles = [
            SoleRectangle::from_model(model, Contact::RightFoot)?,
            SoleRectangle::from_model(model, Contact::LeftFoot)?,
        ];
        Ok(Geometry {
            data: Data::new(model),
            frames: [id("r_sole")?, id("l_sole")?, id("sitting_point")?, id("torso_top")?],
            soles,
        })
    }

    /// Fills the sample's CoM, ZMP (of the contact wrenches and the applied user force; NaN
    /// when the vertical force is not positive) and the feet's CoP excess from its q, gamma
    /// and contacts.
    pub fn fill(&mut self, model: &Model, s: &mut Sample) -> Result<(), SimError> {
        let d = &mut self.data;
        s.com.copy_from_slice(center_of_mass(model, d, &s.q)?.as_slice());
        let mut sum = WrenchSum::new();
        for (k, frame) in self.frames[..2].iter().enumerate() {
            let pose = frame_placement(model, d, &s.q, *frame)?;
            let w = &s.gamma[6 * k..6 * k + 6];
            let force = Vector3::new(w[0], w[1], w[2]);
            let moment = Vector3::new(w[3], w[4], w[5]);
            sum.add_wrench(&pose.translation, &force, &moment);
            // The foot's own centre of pressure, sole axes (moment about the sole origin).
            let (fs, ms) = (pose.rotation.transpose() * force, pose.rotation.transpose() * moment);
            if fs.z > 1.0 {
                s.foot_cop_outside_m[k] = self.soles[k].outside([-ms.y / fs.z, ms.x / fs.z]);
            }
        }
        if s.contacts == ContactSet::Sitting {
            let p = frame_placement(model, d, &s.q, self.frames[2])?.translation;
            sum.add_force(&p, &Vector3::new(s.gamma[12], s.gamma[13], s.gamma[14]));
        }
        let top = frame_placement(model, d, &s.q, self.frames[3])?;
        sum.add_force(&top.translation, &(top.rotation * Vector3::from(s.zeta_applied)));
        s.zmp = sum.zmp().unwrap_or([f64::NAN; 2]);
        Ok(())
    }
}
