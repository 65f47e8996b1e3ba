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
    // Rows below `stop` are the floating base's translations, filled without dot products.
    let stop = if model.has_floating_base() { 3 } else { 0 };
    let m = data.mass_matrix.as_mut_slice();
    for i in (1..n).rev() {
        let f = data.o_ic[i].mul_motion(&data.o_s[i]);
        // Row and column i - 1 at i and its ancestors.
        let mut j = i;
        while j > stop {
            let dij = data.o_s[j].dot(&f);
            m[(i - 1) * nv + j - 1] = dij;
            m[(j - 1) * nv + i - 1] = dij;
            j = model.parents[j];
        }
        // Floating base: the subspaces of base_x, base_y, base_z are the world axes, so
        // their rows are the components of the world force.
        for k in 0..j {
            m[(i - 1) * nv + k] = f.force[k];
            m[k * nv + i - 1] = f.force[k];
        }
        let p = model.parents[i];
        if p != 0 {
            let ic = data.o_ic[i];
            data.o_ic[p] += ic;
        }
    }
    Ok(&data.mass_matrix)
}
