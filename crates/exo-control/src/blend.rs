//! The motion between two neighbouring cells of a motion library (trajectories/README.md,
//! "The motion library"): every number the controller tracks (the Bezier coefficients of
//! h_d, the domains' durations, the knots' u*, zeta* and wrenches, the feet and the chair
//! point) interpolated linearly in the chair height.
//!
//! Two cells blend only if they share what the controller does not interpolate: the domains
//! (names, contacts, guards, ZMP polygons, knot counts, Bezier degrees), the virtual
//! constraints (H0 and the quadratic terms exactly: a library chain's cells share its root's
//! design), the model file and the friction. The blend of two optima is not itself an
//! optimum; the controller's re-anchoring (eq. 45) and feedback take up the difference.

#![deny(clippy::indexing_slicing)]

use crate::motion::{Domain, Knot, Motion};

/// Why two motions do not blend.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the motions do not share {0}")]
pub struct Unblendable(pub String);

fn lerp(a: f64, b: f64, w: f64) -> f64 {
    a + w * (b - a)
}

fn lerp_slice(out: &mut [f64], a: &[f64], b: &[f64], w: f64) {
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = lerp(*x, *y, w);
    }
}

fn same<T: PartialEq>(a: &T, b: &T, what: &str) -> Result<(), Unblendable> {
    if a == b {
        Ok(())
    } else {
        Err(Unblendable(what.to_string()))
    }
}

/// Checks that `a` and `b` blend (module docs).
pub fn check_blendable(a: &Motion, b: &Motion) -> Result<(), Unblendable> {
    same(&a.meta.name, &b.meta.name, "the motion's name")?;
    same(&a.meta.urdf, &b.meta.urdf, "the model file")?;
    same(&a.meta.friction, &b.meta.friction, "the friction")?;
    same(&a.meta.final_com_polygon, &b.meta.final_com_polygon, "the final CoM polygon")?;
    same(&a.domains.len(), &b.domains.len(), "the number of domains")?;
    for (da, db) in a.domains.iter().zip(&b.domains) {
        let at = |what: &str| format!("domain {}'s {what}", da.name);
        same(&da.name, &db.name, &at("name"))?;
        same(&da.contacts, &db.contacts, &at("contacts"))?;
        same(&da.guard, &db.guard, &at("guard"))?;
        same(&da.zmp_polygon, &db.zmp_polygon, &at("ZMP polygon"))?;
        same(&da.knots.len(), &db.knots.len(), &at("knot count"))?;
        same(&da.bezier.degree, &db.bezier.degree, &at("Bezier degree"))?;
        same(&da.virtual_constraints.outputs, &db.virtual_constraints.outputs, &at("outputs"))?;
        same(&da.virtual_constraints.h0, &db.virtual_constraints.h0, &at("H0"))?;
        same(&da.virtual_constraints.quadratic, &db.virtual_constraints.quadratic, &at("quadratic terms"))?;
    }
    Ok(())
}

/// The motion a fraction `w` (0: `a`, 1: `b`) of the way from `a` to `b`; `a`'s file name
/// and solver record are kept.
pub fn blend(a: &Motion, b: &Motion, w: f64) -> Result<Motion, Unblendable> {
    check_blendable(a, b)?;
    let mut out = a.clone();
    let m = &mut out.meta;
    m.chair_height_m = lerp(a.meta.chair_height_m, b.meta.chair_height_m, w);
    lerp_slice(&mut m.chair_point_m, &a.meta.chair_point_m, &b.meta.chair_point_m, w);
    lerp_slice(&mut m.feet.r_sole_m, &a.meta.feet.r_sole_m, &b.meta.feet.r_sole_m, w);
    lerp_slice(&mut m.feet.l_sole_m, &a.meta.feet.l_sole_m, &b.meta.feet.l_sole_m, w);
    m.chair_force_rate_n_s = lerp(a.meta.chair_force_rate_n_s, b.meta.chair_force_rate_n_s, w);
    let polygons = [
        (&mut m.support_polygons.sp_both, &a.meta.support_polygons.sp_both, &b.meta.support_polygons.sp_both),
        (
            &mut m.support_polygons.sp_both_opt,
            &a.meta.support_polygons.sp_both_opt,
            &b.meta.support_polygons.sp_both_opt,
        ),
        (&mut m.support_polygons.sp_feet, &a.meta.support_polygons.sp_feet, &b.meta.support_polygons.sp_feet),
        (
            &mut m.support_polygons.sp_feet_opt,
            &a.meta.support_polygons.sp_feet_opt,
            &b.meta.support_polygons.sp_feet_opt,
        ),
        (&mut m.support_polygons.sp_feet_ss, &a.meta.support_polygons.sp_feet_ss, &b.meta.support_polygons.sp_feet_ss),
    ];
    for (o, pa, pb) in polygons {
        same(&pa.len(), &pb.len(), "the support polygons' vertex counts")?;
        for ((v, x), y) in o.iter_mut().zip(pa).zip(pb) {
            lerp_slice(v, x, y, w);
        }
    }
    let mut t_start = 0.0;
    for ((d, da), db) in out.domains.iter_mut().zip(&a.domains).zip(&b.domains) {
        blend_domain(d, da, db, w, t_start);
        t_start += d.duration;
    }
    Ok(out)
}

/// One domain of the blend, starting at `t_start` (the blended durations before it).
fn blend_domain(d: &mut Domain, a: &Domain, b: &Domain, w: f64, t_start: f64) {
    d.t_start = t_start;
    d.duration = lerp(a.duration, b.duration, w);
    let n = d.knots.len();
    for (k, ((kn, ka), kb)) in d.knots.iter_mut().zip(&a.knots).zip(&b.knots).enumerate() {
        blend_knot(kn, ka, kb, w);
        // The knots stay equally spaced over the blended domain (both cells' are).
        kn.t = if k + 1 == n { t_start + d.duration } else { t_start + d.duration * k as f64 / (n - 1).max(1) as f64 };
    }
    d.bezier.t_start = t_start;
    d.bezier.duration = d.duration;
    for ((row, ra), rb) in d.bezier.coefficients.iter_mut().zip(&a.bezier.coefficients).zip(&b.bezier.coefficients) {
        lerp_slice(row, ra, rb, w);
    }
    for ((e, ea), eb) in d.bezier.fit_error.iter_mut().zip(&a.bezier.fit_error).zip(&b.bezier.fit_error) {
        *e = ea.max(*eb);
    }
}

fn blend_knot(k: &mut Knot, a: &Knot, b: &Knot, w: f64) {
    lerp_slice(&mut k.q, &a.q, &b.q, w);
    lerp_slice(&mut k.qdot, &a.qdot, &b.qdot, w);
    lerp_slice(&mut k.qddot, &a.qddot, &b.qddot, w);
    lerp_slice(&mut k.u, &a.u, &b.u, w);
    lerp_slice(&mut k.zeta_world, &a.zeta_world, &b.zeta_world, w);
    lerp_slice(&mut k.zeta_torso, &a.zeta_torso, &b.zeta_torso, w);
    lerp_slice(&mut k.wrench, &a.wrench, &b.wrench, w);
    lerp_slice(&mut k.zmp, &a.zmp, &b.zmp, w);
    lerp_slice(&mut k.com, &a.com, &b.com, w);
}
