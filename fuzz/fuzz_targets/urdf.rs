//! URDF text to a model: `Model::from_urdf_str` with a fixed and with a floating base must
//! return a model or a typed error, never panic; a model that loads must then survive the
//! dynamics at q = 0 (any `Err` is fine, a panic is not).
//!
//! The bytes are read as UTF-8 when they are, else lossily (invalid sequences become U+FFFD),
//! so that every input reaches the XML parser.
#![no_main]

use exo_dynamics::urdf::Base;
use exo_dynamics::{
    aba, center_of_mass, com_jacobian, crba, forward_kinematics, frame_jacobian, frame_placement, gravity_torques,
    kinetic_energy, potential_energy, rnea, Data, FrameId, Model, EXO_JOINT_ORDER,
};
use libfuzzer_sys::fuzz_target;
use nalgebra::DMatrix;

fuzz_target!(|bytes: &[u8]| {
    let text = String::from_utf8_lossy(bytes);
    for base in [Base::Fixed, Base::Floating] {
        if let Ok(model) = Model::from_urdf_str(&text, base) {
            dynamics_at_zero(&model);
        }
    }
});

/// Every algorithm once at q = v = a = tau = 0; results are discarded.
fn dynamics_at_zero(model: &Model) {
    let nv = model.nv();
    let zero = vec![0.0; nv];
    let mut data = Data::new(model);
    let _ = forward_kinematics(model, &mut data, &zero);
    let _ = rnea(model, &mut data, &zero, &zero, &zero);
    let _ = gravity_torques(model, &mut data, &zero);
    let _ = crba(model, &mut data, &zero);
    let _ = aba(model, &mut data, &zero, &zero, &zero);
    let _ = center_of_mass(model, &mut data, &zero);
    let _ = kinetic_energy(model, &mut data, &zero, &zero);
    let _ = potential_energy(model, &mut data, &zero);
    let mut j = DMatrix::zeros(6, nv);
    let _ = com_jacobian(model, &mut data, &zero, &mut j.view_mut((0, 0), (3, nv)));
    for k in 0..model.frames().len() {
        let _ = frame_placement(model, &mut data, &zero, FrameId(k));
        let _ = frame_jacobian(model, &mut data, &zero, FrameId(k), &mut j.view_mut((0, 0), (6, nv)));
    }
    let _ = model.check_joint_order(&EXO_JOINT_ORDER);
}
