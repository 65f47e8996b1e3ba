//! Kinetic and potential energy of the tree (the simulator's conservation checks).

use crate::data::{at, Data};
use crate::error::DynError;
use crate::kinematics::velocity_products;
use crate::model::Model;

/// Kinetic energy `0.5 v^T D(q) v`, J, summed body by body.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<f64, DynError> {
    velocity_products(model, data, q, v)?;
    let mut e = 0.0;
    for b in model.bodies() {
        let vi = at(&data.v, b.index)?;
        e += 0.5 * vi.dot(&b.inertia.mul_motion(vi));
    }
    Ok(e)
}

/// Gravitational potential energy `-sum m_i g . c_i`, J (zero at the world origin).
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64, DynError> {
    crate::kinematics::forward_kinematics(model, data, q)?;
    let mut e = 0.0;
    for b in model.bodies() {
        let inertia = b.inertia;
        e -= inertia.mass * model.gravity.dot(&at(&data.o_m_i, b.index)?.act_point(&inertia.com));
    }

    Ok(e)
}
