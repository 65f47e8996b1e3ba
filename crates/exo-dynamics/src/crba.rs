//! The joint-space inertia matrix D(q) by the composite-rigid-body algorithm (Featherstone
//! 2008, Table 6.2), run in world axes about the world origin so that composite inertias add
//! without transforms and each entry is one dot product `S_j . (Ic_i S_i)`.

use crate::data::{at, at_mut, Data};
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
    let nv = model.nv();
    for b in model.bodies() {
        let omi = at(&data.o_m_i, b.index)?;
        let os = b.joint.world_subspace(omi);
        let inertia = b.inertia;
        let oic = if inertia.mass > 0.0 { OriginInertia::from_body(inertia, omi) } else { OriginInertia::default() };
        *at_mut(&mut data.o_s, b.index)? = os;
        *at_mut(&mut data.o_ic, b.index)? = oic;
    }
    // Rows below `stop` are the floating base's translations, filled without dot products.
    let stop = if model.has_floating_base() { 3 } else { 0 };
    let m = data.mass_matrix.as_mut_slice();
    for b in model.bodies().rev() {
        let i = b.index;
        let f = at(&data.o_ic, i)?.mul_motion(at(&data.o_s, i)?);
        // Row and column i - 1 at i and its ancestors.
        let mut j = i;
        while j > stop {
            let dij = at(&data.o_s, j)?.dot(&f);
            *at_mut(m, (i - 1) * nv + j - 1)? = dij;
            *at_mut(m, (j - 1) * nv + i - 1)? = dij;
            j = model.parent_of(j)?;
        }
        // Floating base: the subspaces of base_x, base_y, base_z are the world axes, so
        // their rows are the components of the world force (j <= 3 here).
        for (k, &fk) in f.force.iter().enumerate().take(j) {
            *at_mut(m, (i - 1) * nv + k)? = fk;
            *at_mut(m, k * nv + i - 1)? = fk;
        }
        if b.parent != 0 {
            let ic = *at(&data.o_ic, i)?;
            *at_mut(&mut data.o_ic, b.parent)? += ic;
        }
    }
    Ok(&data.mass_matrix)
}
