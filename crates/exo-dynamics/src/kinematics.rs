//! Forward kinematics: body poses in the world (`oMi`) and, at the velocity level, body
//! twists and the velocity-product accelerations used by the `Jdot qdot` terms.

use crate::data::{at, at_mut, coord, Data};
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
    if data.kin_valid && data.kin_q.get(..q.len()) == Some(q) {
        return Ok(());
    }
    // Stale until the pass completes (it cannot fail past the checks above, but an early
    // return must not leave a half-written cache marked valid).
    data.kin_valid = false;
    data.vel_valid = false;
    // `q` has one coordinate per body (checked above).
    for (b, &qi) in model.bodies().zip(q) {
        let li = b.joint.placed(b.placement, b.rot_identity, &b.joint.displacement(qi));
        let p = b.parent;
        let omi = if p == 0 {
            li
        } else {
            let omp = at(&data.o_m_i, p)?;
            if model.world_rot_identity(p)? {
                Se3::new(li.rotation, omp.translation + li.translation)
            } else {
                omp.compose(&li)
            }
        };
        *at_mut(&mut data.o_m_i, b.index)? = omi;
        *at_mut(&mut data.li_m_i, b.index)? = li;
    }
    if let Some(at) = data.kin_q.get_mut(..q.len()) {
        at.copy_from_slice(q);
    }
    data.kin_valid = true;
    Ok(())
}

/// Fills `data.li_m_i` for `q`, reusing the forward-kinematics cache when it holds this `q`.
/// When it does not, the cache is marked stale (the world poses are not recomputed here).
pub(crate) fn joint_placements(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynError> {
    check_data(model, data)?;
    check_input("q", q, model.nq())?;
    if data.kin_valid && data.kin_q.get(..q.len()) == Some(q) {
        return Ok(());
    }
    data.kin_valid = false;
    data.vel_valid = false;
    // `q` has one coordinate per body (checked above).
    for (b, &qi) in model.bodies().zip(q) {
        *at_mut(&mut data.li_m_i, b.index)? = b.joint.placed(b.placement, b.rot_identity, &b.joint.displacement(qi));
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
#[inline]
pub(crate) fn body_pose(data: &Data, joint: usize) -> Result<&Se3, DynError> {
    at(&data.o_m_i, joint)
}

/// Body twists `v_i` and the accelerations `a_i` the bodies would have for zero joint
/// acceleration and no gravity (both in body frames): the velocity-product terms behind
/// every `Jdot qdot`. Runs [`forward_kinematics`] first; reuses the last pass when it was at
/// this (q, v) and nothing has written `v` or `a` since (the same numbers: a tick asks for them
/// several times, from the contacts' and the outputs' `Jdot qdot` and the estimator's frames).
pub(crate) fn velocity_products(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<(), DynError> {
    check_input("v", v, model.nv())?;
    forward_kinematics(model, data, q)?;
    if data.vel_valid && data.kin_q.get(v.len()..) == Some(v) {
        return Ok(());
    }
    data.vel_valid = false;
    *at_mut(&mut data.v, 0)? = Motion::ZERO;
    *at_mut(&mut data.a, 0)? = Motion::ZERO;
    for b in model.bodies() {
        let (i, p) = (b.index, b.parent);
        let vj = b.joint.subspace().scale(coord(v, "v", i - 1)?);
        let li = at(&data.li_m_i, i)?;
        let vi = li.act_inv_motion(at(&data.v, p)?) + vj;
        let ai = li.act_inv_motion(at(&data.a, p)?) + vi.cross(&vj);
        *at_mut(&mut data.a, i)? = ai;
        *at_mut(&mut data.v, i)? = vi;
    }
    if let Some(at) = data.kin_q.get_mut(v.len()..) {
        at.copy_from_slice(v);
    }
    data.vel_valid = true;
    Ok(())
}
