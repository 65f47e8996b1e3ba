//! The joint-space inertia matrix D(q) by the composite-rigid-body algorithm (Featherstone
//! 2008, Table 6.2), run in world axes about the world origin so that composite inertias add
//! without transforms and each entry is one dot product `S_j . (Ic_i S_i)`.

use crate::data::Data;

use crate::error::DynError;
use crate::kinematics::forward_kinematics;
use crate::model::Model;
use crate::spatial::OriginInertia;
use nalgebra::DMatrix;

/// The joint-space inertia matrix D(q) of eq. 1. Writes `data.mass_matrix` (nv x nv, full and
/// symmetric) and returns it. Entries of joints on different branches are never written: they
/// keep the zero of [`Data::new`]. Allocation-free.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>, DynError> {
    forward_kinematics(model, data, q)?;
    let n = model.njoints();
    let nv = model.nv();
    for i in 1..n {
        let omi = &data.o_m_i[i];
        data.o_s[i] = model.joints[i].world_subspace(omi);
        let inertia = &model.inertias[i];
        data.o_ic[i] =
            if inertia.mass > 0.0 { OriginInertia::from_body(inertia, omi) } else { OriginInertia::default() };
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (1..n).rev() {
        let f = data.o_ic[i].mul_motion(&data.o_s[i]);
        // Column i - 1, rows of i and its ancestors (the upper triangle); mirrored below.
        let col = &mut m[(i - 1) * nv..i * nv];
        let mut j = i;
        while j != 0 {
            col[j - 1] = data.o_s[j].dot(&f);
            j = model.parents[j];
        }
        let p = model.parents[i];
        if p != 0 {
            let ic = data.o_ic[i];
            data.o_ic[p] += ic;
        }
    }
    for c in 0..nv {
        for r in (c + 1)..nv {
            m[c * nv + r] = m[r * nv + c];
        }
    }
    Ok(&data.mass_matrix)
}
