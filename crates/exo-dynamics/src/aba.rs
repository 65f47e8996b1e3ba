//! Forward dynamics by the articulated-body algorithm (Featherstone 2008, Table 7.1), in
//! body frames: `qddot = D(q)^-1 (tau - C(q, v) v - G(q))`.

use crate::data::Data;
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
    let n = model.njoints();
    data.v[0] = Motion::ZERO;
    for i in 1..n {
        let p = model.parents[i];
        let vj = model.joints[i].subspace().scale(v[i - 1]);
        let vi = data.li_m_i[i].act_inv_motion(&data.v[p]) + vj;
        data.c[i] = vi.cross(&vj);
        let inertia = &model.inertias[i];
        data.ia[i] = inertia.matrix();
        data.f[i] = vi.cross_force(&inertia.mul_motion(&vi));
        data.v[i] = vi;
    }
    for i in (1..n).rev() {
        let s = model.joints[i].subspace().to_vector();
        let u_s = data.ia[i] * s;
        let d = s.dot(&u_s);
        // Relative to the inertia's size, so that a near-singular pose (the ZYX Euler chain at
        // pitch = +-pi/2) fails too; written so that a NaN also fails. IA is symmetric positive
        // semi-definite, so its largest entry is on its diagonal.
        let ia = &data.ia[i];
        let scale = ia[(0, 0)].max(ia[(1, 1)]).max(ia[(2, 2)]).max(ia[(3, 3)]).max(ia[(4, 4)]).max(ia[(5, 5)]);
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > 1e-12 * scale) {
            return Err(DynError::SingularInertia { joint: i });
        }
        let d_inv = 1.0 / d;
        let pa = data.f[i].to_vector();
        let u = tau[i - 1] - s.dot(&pa);
        data.u_s[i] = u_s;
        data.d_inv[i] = d_inv;
        data.u[i] = u;
        let p = model.parents[i];
        if p != 0 {
            let ia = data.ia[i] - u_s * (u_s.transpose() * d_inv);
            let pa = pa + ia * data.c[i].to_vector() + u_s * (u * d_inv);
            let li = &data.li_m_i[i];
            let ia_p = li.act_inertia_matrix(&ia);
            data.ia[p] += ia_p;
            let fp = li.act_force(&Force::from_vector(&pa));
            data.f[p] += fp;
        }
    }
    data.a[0] = Motion::new(Vector3::zeros(), -model.gravity);
    for i in 1..n {
        let p = model.parents[i];
        let ai = data.li_m_i[i].act_inv_motion(&data.a[p]) + data.c[i];
        let qdd = data.d_inv[i] * (data.u[i] - data.u_s[i].dot(&ai.to_vector()));
        data.ddq[i - 1] = qdd;
        data.a[i] = ai + model.joints[i].subspace().scale(qdd);
    }
    Ok(&data.ddq)
}
