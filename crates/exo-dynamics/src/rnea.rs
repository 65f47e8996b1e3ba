//! Inverse dynamics by the recursive Newton-Euler algorithm (Featherstone 2008, Table 5.1),
//! in body frames: `tau = D(q) a + C(q, v) v + G(q)` (the paper's eq. 1 without contacts).

use crate::data::{at, at_mut, coord, Data};
use crate::error::{check_input, DynError};
use crate::kinematics::joint_placements;
use crate::model::Model;
use crate::spatial::{Force, Motion};
use nalgebra::DVector;

/// Full inverse dynamics `D(q) a + C(q, v) v + G(q)`. Writes `data.tau` (dim nv) and returns
/// it. Allocation-free.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'d DVector<f64>, DynError> {
    check_input("v", v, model.nv())?;
    check_input("a", a, model.nv())?;
    rnea_impl(model, data, q, Some(v), Some(a))
}

/// The nonlinear effects `C(q, v) v + G(q)` (RNEA with zero acceleration). Writes `data.tau`.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<&'d DVector<f64>, DynError> {
    check_input("v", v, model.nv())?;
    rnea_impl(model, data, q, Some(v), None)
}

/// The generalised gravity `G(q)` (RNEA with zero velocity and acceleration). Writes `data.tau`.
pub fn gravity_torques<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DVector<f64>, DynError> {
    rnea_impl(model, data, q, None, None)
}

fn rnea_impl<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
) -> Result<&'d DVector<f64>, DynError> {
    joint_placements(model, data, q)?;
    // This pass writes `v` and `a`: the velocity products' cache goes.
    data.vel_valid = false;
    *at_mut(&mut data.v, 0)? = Motion::ZERO;
    // Gravity enters as an upward acceleration of the universe.
    *at_mut(&mut data.a, 0)? = Motion::new(nalgebra::Vector3::zeros(), -model.gravity);
    for b in model.bodies() {
        let (i, p) = (b.index, b.parent);
        let s = b.joint.subspace();
        let li = at(&data.li_m_i, i)?;
        let mut ai = li.act_inv_motion(at(&data.a, p)?);
        let mut vi = li.act_inv_motion(at(&data.v, p)?);
        if let Some(v) = v {
            let vj = s.scale(coord(v, "v", i - 1)?);
            vi += vj;
            ai += vi.cross(&vj);
        }
        if let Some(a) = a {
            ai += s.scale(coord(a, "a", i - 1)?);
        }
        let inertia = b.inertia;
        *at_mut(&mut data.f, i)? = if inertia.mass > 0.0 {
            inertia.mul_motion(&ai) + vi.cross_force(&inertia.mul_motion(&vi))
        } else {
            Force::ZERO
        };
        *at_mut(&mut data.v, i)? = vi;
        *at_mut(&mut data.a, i)? = ai;
    }
    for b in model.bodies().rev() {
        let (i, p) = (b.index, b.parent);
        let fi = *at(&data.f, i)?;
        *at_mut(data.tau.as_mut_slice(), i - 1)? = b.joint.subspace().dot(&fi);
        if p != 0 {
            let fp = at(&data.li_m_i, i)?.act_force(&fi);
            *at_mut(&mut data.f, p)? += fp;
        }
    }
    Ok(&data.tau)
}
