//! Forward kinematics: body poses in the world (`oMi`) and, at the velocity level, body
//! twists and the velocity-product accelerations used by the `Jdot qdot` terms.

use crate::data::Data;
use crate::error::{check_input, DynError};
use crate::model::Model;
use crate::spatial::{Motion, Se3};

/// Computes every body's pose in its parent (`liMi`) and in the world (`oMi`) for `q`.
///
/// The result is cached: calling again with the same `q` (bit for bit) does no work, so
/// several frame queries at one state pay for one pass. Allocation-free.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynError> {
    check_data(model, data)?;
    check_input("q", q, model.nq())?;
    if data.kin_valid && data.kin_q.as_slice() == q {
        return Ok(());
    }
    for i in 1..model.njoints() {
        let joint = &model.joints[i];
        let li = joint.placed(&model.placements[i], model.rot_identity[i], &joint.displacement(q[i - 1]));
        let p = model.parents[i];
        data.o_m_i[i] = if p == 0 {
            li
        } else if model.world_rot_identity[p] {
            Se3::new(li.rotation, data.o_m_i[p].translation + li.translation)
        } else {
            data.o_m_i[p].compose(&li)
        };
        data.li_m_i[i] = li;
    }
    data.kin_q.copy_from_slice(q);
    data.kin_valid = true;
    Ok(())
}

/// Fills `data.li_m_i` for `q`, reusing the forward-kinematics cache when it holds this `q`.
/// When it does not, the cache is marked stale (the world poses are not recomputed here).
pub(crate) fn joint_placements(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynError> {
    check_data(model, data)?;
    check_input("q", q, model.nq())?;
    if data.kin_valid && data.kin_q.as_slice() == q {
        return Ok(());
    }
    data.kin_valid = false;
    for i in 1..model.njoints() {
        let joint = &model.joints[i];
        data.li_m_i[i] = joint.placed(&model.placements[i], model.rot_identity[i], &joint.displacement(q[i - 1]));
    }
    Ok(())
}

/// A [`Data`] must be used with the model it was built for (its buffers are sized for it).
#[inline]
fn check_data(model: &Model, data: &Data) -> Result<(), DynError> {
    if data.model_id == model.id {
        Ok(())
    } else {
        Err(DynError::DataMismatch)
    }
}

/// The pose of body `joint` in the world after [`forward_kinematics`].
pub(crate) fn body_pose(data: &Data, joint: usize) -> &Se3 {
    &data.o_m_i[joint]
}

/// Body twists `v_i` and the accelerations `a_i` the bodies would have for zero joint
/// acceleration and no gravity (both in body frames): the velocity-product terms behind
/// every `Jdot qdot`. Runs [`forward_kinematics`] first.
pub(crate) fn velocity_products(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<(), DynError> {
    check_input("v", v, model.nv())?;
    forward_kinematics(model, data, q)?;
    data.v[0] = Motion::ZERO;
    data.a[0] = Motion::ZERO;
    for i in 1..model.njoints() {
        let p = model.parents[i];
        let vj = model.joints[i].subspace().scale(v[i - 1]);
        let li = &data.li_m_i[i];
        let vi = li.act_inv_motion(&data.v[p]) + vj;
        data.a[i] = li.act_inv_motion(&data.a[p]) + vi.cross(&vj);
        data.v[i] = vi;
    }
    Ok(())
}
