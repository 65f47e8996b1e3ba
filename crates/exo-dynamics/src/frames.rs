//! Frames and points on bodies: placement, velocity, Jacobians (6 x nv, rows
//! `[linear; angular]`, world-aligned axes at the frame origin) and the matching
//! `Jdot qdot` (the frame's classical acceleration when `qddot = 0`).

use crate::data::{at, Data};

use crate::error::{check_len, DynError};
use crate::kinematics::{body_pose, forward_kinematics, velocity_products};
use crate::model::{FrameId, Model};
use crate::spatial::Se3;
use nalgebra::{DMatrixViewMut, Vector3, Vector6};

/// The pose of frame `id` in the world (`oMf`) at `q`.
pub fn frame_placement(model: &Model, data: &mut Data, q: &[f64], id: FrameId) -> Result<Se3, DynError> {
    let frame = model.frame(id)?;
    forward_kinematics(model, data, q)?;
    Ok(body_pose(data, frame.parent)?.compose(&frame.placement))
}

/// The world position of `point` (given in the coordinates of frame `id`).
fn point_world(
    model: &Model,
    data: &Data,
    id: FrameId,
    point: &Vector3<f64>,
) -> Result<(usize, Vector3<f64>), DynError> {
    let frame = model.frame(id)?;
    let omf = body_pose(data, frame.parent)?.compose(&frame.placement);
    Ok((frame.parent, omf.act_point(point)))
}

/// The velocity `[linear; angular]` of frame `id`'s origin in world axes, `J(q) v`.
pub fn frame_velocity(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    id: FrameId,
) -> Result<Vector6<f64>, DynError> {
    velocity_products(model, data, q, v)?;
    let (body, p) = point_world(model, data, id, &Vector3::zeros())?;
    let ov = body_pose(data, body)?.act_motion(at(&data.v, body)?);
    let lin = ov.linear + ov.angular.cross(&p);
    Ok(Vector6::new(lin.x, lin.y, lin.z, ov.angular.x, ov.angular.y, ov.angular.z))
}

/// Writes the Jacobian of frame `id` into `out` (6 x nv): rows `[linear; angular]`, world
/// axes, linear velocity of the frame origin. Columns of joints that do not move the frame
/// are zero. Allocation-free.
pub fn frame_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    id: FrameId,
    out: &mut DMatrixViewMut<'_, f64>,
) -> Result<(), DynError> {
    check_shape(out, 6, model.nv())?;
    forward_kinematics(model, data, q)?;
    let (body, p) = point_world(model, data, id, &Vector3::zeros())?;
    jacobian_columns(model, data, body, &p, out, true)
}

/// Writes the 3 x nv Jacobian of the world position of `point` (coordinates in frame `id`)
/// into `out`. Allocation-free.
pub fn point_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    id: FrameId,
    point: &Vector3<f64>,
    out: &mut DMatrixViewMut<'_, f64>,
) -> Result<(), DynError> {
    check_shape(out, 3, model.nv())?;
    forward_kinematics(model, data, q)?;
    let (body, p) = point_world(model, data, id, point)?;
    jacobian_columns(model, data, body, &p, out, false)
}

/// `Jdot qdot` of frame `id`: its classical acceleration `[linear; angular]` (world axes)
/// for zero joint acceleration and no gravity, i.e. `d/dt (J v) - J qddot`.
pub fn frame_jdot_qdot(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    id: FrameId,
) -> Result<Vector6<f64>, DynError> {
    point_jdot_qdot_impl(model, data, q, v, id, &Vector3::zeros())
}

/// [`frame_jdot_qdot`] of each frame of `ids` into `out` (as long), the velocity products
/// (one pass over the tree) computed once for all of them: the same values, bit for bit, as a
/// call a frame. Allocation-free.
pub fn frames_jdot_qdot(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    ids: &[FrameId],
    out: &mut [Vector6<f64>],
) -> Result<(), DynError> {
    check_len("out", out.len(), ids.len())?;
    velocity_products(model, data, q, v)?;
    for (o, &id) in out.iter_mut().zip(ids) {
        *o = point_classical_acceleration(model, data, id, &Vector3::zeros())?;
    }
    Ok(())
}

/// `Jdot qdot` of the world position of `point` (coordinates in frame `id`), world axes.
pub fn point_jdot_qdot(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    id: FrameId,
    point: &Vector3<f64>,
) -> Result<Vector3<f64>, DynError> {
    let a = point_jdot_qdot_impl(model, data, q, v, id, point)?;
    Ok(Vector3::new(a.x, a.y, a.z))
}

fn point_jdot_qdot_impl(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    id: FrameId,
    point: &Vector3<f64>,
) -> Result<Vector6<f64>, DynError> {
    velocity_products(model, data, q, v)?;
    point_classical_acceleration(model, data, id, point)
}

/// The classical acceleration `[linear; angular]` (world axes) of `point` (coordinates in frame
/// `id`) from the velocity products in `data` ([`velocity_products`] done).
fn point_classical_acceleration(
    model: &Model,
    data: &Data,
    id: FrameId,
    point: &Vector3<f64>,
) -> Result<Vector6<f64>, DynError> {
    let (body, p) = point_world(model, data, id, point)?;
    let omi = body_pose(data, body)?;
    let ov = omi.act_motion(at(&data.v, body)?);
    let oa = omi.act_motion(at(&data.a, body)?);
    let vel = ov.linear + ov.angular.cross(&p);
    let lin = oa.linear + oa.angular.cross(&p) + ov.angular.cross(&vel);
    Ok(Vector6::new(lin.x, lin.y, lin.z, oa.angular.x, oa.angular.y, oa.angular.z))
}

/// Fills the Jacobian columns of the point `p` (world) carried by `body`: linear rows, and
/// angular rows below them when `angular`. Needs `oMi` from [`forward_kinematics`].
fn jacobian_columns(
    model: &Model,
    data: &Data,
    body: usize,
    p: &Vector3<f64>,
    out: &mut DMatrixViewMut<'_, f64>,
    angular: bool,
) -> Result<(), DynError> {
    // Column by column (each contiguous): a memset, not nalgebra's element iterator.
    for j in 0..out.ncols() {
        out.column_mut(j).as_mut_slice().fill(0.0);
    }
    let mut j = body;
    while j != 0 {
        let joint = model.joint(j).ok_or(DynError::UnknownJoint { index: j })?;
        let s = joint.world_subspace(body_pose(data, j)?);
        let lin = s.linear + s.angular.cross(p);
        set_rows(out, 0, j - 1, &lin)?;
        if angular {
            set_rows(out, 3, j - 1, &s.angular)?;
        }
        j = model.parent_of(j)?;
    }
    Ok(())
}

/// Writes `x` into rows `row..row + 3` of column `col` of `out`, whose shape the caller has
/// checked (so the error, the shape's, is unreachable).
#[inline]
pub(crate) fn set_rows(
    out: &mut DMatrixViewMut<'_, f64>,
    row: usize,
    col: usize,
    x: &Vector3<f64>,
) -> Result<(), DynError> {
    let (rows, cols) = out.shape();
    for (r, &xr) in x.iter().enumerate() {
        *out.get_mut((row + r, col)).ok_or(DynError::SizeMismatch {
            arg: "out",
            expected: (row + 3) * (col + 1),
            got: rows * cols,
        })? = xr;
    }
    Ok(())
}

pub(crate) fn check_shape(out: &DMatrixViewMut<'_, f64>, rows: usize, cols: usize) -> Result<(), DynError> {
    check_len("out (rows)", out.nrows(), rows)?;
    check_len("out (columns)", out.ncols(), cols)
}
