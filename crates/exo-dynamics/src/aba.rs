//! Forward dynamics by the articulated-body algorithm (Featherstone 2008, Table 7.1), in
//! body frames: `qddot = D(q)^-1 (tau - C(q, v) v - G(q))`.

use crate::data::{at, at_mut, coord, Data};
use crate::error::{check_input, DynError};
use crate::kinematics::joint_placements;
use crate::model::Model;
use crate::spatial::{Force, Motion};
use nalgebra::{DVector, Vector3};

/// Joint accelerations for torques `tau`. Writes `data.ddq` (dim nv) and returns it.
/// Fails with [`DynError::SingularInertia`] where an articulated inertia along a joint axis is
/// not positive. Allocation-free.
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'d DVector<f64>, DynError> {
    check_input("v", v, model.nv())?;
    check_input("tau", tau, model.nv())?;
    joint_placements(model, data, q)?;
    // This pass writes `v` and `a`: the velocity products' cache goes.
    data.vel_valid = false;
    *at_mut(&mut data.v, 0)? = Motion::ZERO;
    for b in model.bodies() {
        let i = b.index;
        let vj = b.joint.subspace().scale(coord(v, "v", i - 1)?);
        let vi = at(&data.li_m_i, i)?.act_inv_motion(at(&data.v, b.parent)?) + vj;
        *at_mut(&mut data.c, i)? = vi.cross(&vj);
        *at_mut(&mut data.ia, i)? = b.inertia.matrix();
        *at_mut(&mut data.f, i)? = vi.cross_force(&b.inertia.mul_motion(&vi));
        *at_mut(&mut data.v, i)? = vi;
    }
    for b in model.bodies().rev() {
        let i = b.index;
        let s = b.joint.subspace().to_vector();
        let ia = at(&data.ia, i)?;
        let u_s = ia * s;
        let d = s.dot(&u_s);
        // Relative to the inertia's size, so that a near-singular pose (the ZYX Euler chain at
        // pitch = +-pi/2) fails too; written so that a NaN also fails. IA is symmetric positive
        // semi-definite, so its largest entry is on its diagonal.
        let scale = ia.m11.max(ia.m22).max(ia.m33).max(ia.m44).max(ia.m55).max(ia.m66);
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > 1e-12 * scale) {
            return Err(DynError::SingularInertia { joint: i });
        }
        let d_inv = 1.0 / d;
        let pa = at(&data.f, i)?.to_vector();
        let u = coord(tau, "tau", i - 1)? - s.dot(&pa);
        *at_mut(&mut data.u_s, i)? = u_s;
        *at_mut(&mut data.d_inv, i)? = d_inv;
        *at_mut(&mut data.u, i)? = u;
        let p = b.parent;
        if p != 0 {
            let ia = ia - u_s * (u_s.transpose() * d_inv);
            let pa = pa + ia * at(&data.c, i)?.to_vector() + u_s * (u * d_inv);
            let li = at(&data.li_m_i, i)?;
            let ia_p = li.act_inertia_matrix(&ia);
            let fp = li.act_force(&Force::from_vector(&pa));
            *at_mut(&mut data.ia, p)? += ia_p;
            *at_mut(&mut data.f, p)? += fp;
        }
    }
    *at_mut(&mut data.a, 0)? = Motion::new(Vector3::zeros(), -model.gravity);
    for b in model.bodies() {
        let i = b.index;
        let ai = at(&data.li_m_i, i)?.act_inv_motion(at(&data.a, b.parent)?) + *at(&data.c, i)?;
        let qdd = at(&data.d_inv, i)? * (at(&data.u, i)? - at(&data.u_s, i)?.dot(&ai.to_vector()));
        *at_mut(data.ddq.as_mut_slice(), i - 1)? = qdd;
        *at_mut(&mut data.a, i)? = ai + b.joint.subspace().scale(qdd);
    }
    Ok(&data.ddq)
}
