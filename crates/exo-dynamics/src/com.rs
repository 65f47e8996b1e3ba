//! Centre of mass of the whole tree, its Jacobian (3 x nv) and its `Jdot qdot`.

use crate::data::{at, at_mut, Data};
use crate::error::DynError;
use crate::frames::{check_shape, set_rows};

use crate::kinematics::{forward_kinematics, velocity_products};
use crate::model::Model;
use nalgebra::{DMatrixViewMut, Vector3};

/// The centre of mass of the moving bodies in the world at `q`, m.
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> Result<Vector3<f64>, DynError> {
    forward_kinematics(model, data, q)?;
    let mut mc = Vector3::zeros();
    for b in model.bodies() {
        mc += at(&data.o_m_i, b.index)?.act_point(&b.inertia.com) * b.inertia.mass;
    }
    Ok(mc / total_mass(model)?)
}

/// Writes the Jacobian of the centre of mass (3 x nv, world axes) into `out`: column j is
/// the subtree's share of the mass times the velocity of the subtree's centre of mass
/// per unit joint velocity. Allocation-free.
pub fn com_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    out: &mut DMatrixViewMut<'_, f64>,
) -> Result<(), DynError> {
    check_shape(out, 3, model.nv())?;
    forward_kinematics(model, data, q)?;
    // Every body, the universe's too (its mass is not summed into the total).
    for (i, inertia) in model.inertias().enumerate() {
        *at_mut(&mut data.subtree_mass, i)? = inertia.mass;
        *at_mut(&mut data.subtree_mc, i)? = at(&data.o_m_i, i)?.act_point(&inertia.com) * inertia.mass;
    }

    let total = total_mass(model)?;
    for b in model.bodies().rev() {
        let (i, p) = (b.index, b.parent);
        let s = b.joint.world_subspace(at(&data.o_m_i, i)?);
        let (m, mc) = (*at(&data.subtree_mass, i)?, *at(&data.subtree_mc, i)?);
        let col = (s.linear * m + s.angular.cross(&mc)) / total;
        set_rows(out, 0, i - 1, &col)?;
        *at_mut(&mut data.subtree_mass, p)? += m;
        *at_mut(&mut data.subtree_mc, p)? += mc;
    }
    Ok(())
}

/// `Jdot qdot` of the centre of mass: its acceleration (world axes) for zero joint
/// acceleration and no gravity.
pub fn com_jdot_qdot(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<Vector3<f64>, DynError> {
    velocity_products(model, data, q, v)?;
    let mut acc = Vector3::zeros();
    for b in model.bodies() {
        let (i, inertia) = (b.index, b.inertia);
        if inertia.mass == 0.0 {
            continue;
        }
        // Classical acceleration of the body's centre of mass, in the body frame.
        let (vi, ai, c) = (at(&data.v, i)?, at(&data.a, i)?, &inertia.com);
        let vel = vi.linear + vi.angular.cross(c);
        let a_c = ai.linear + ai.angular.cross(c) + vi.angular.cross(&vel);
        acc += at(&data.o_m_i, i)?.rotation * a_c * inertia.mass;
    }
    Ok(acc / total_mass(model)?)
}

/// The total mass, or [`DynError::Massless`] where there is none to average over.
fn total_mass(model: &Model) -> Result<f64, DynError> {
    let m = model.total_mass();
    if m > 0.0 {
        Ok(m)
    } else {
        Err(DynError::Massless)
    }
}
