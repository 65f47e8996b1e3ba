//! The format's checks of each message: meta, knot, virtual constraints, Bezier fit.

use std::collections::BTreeMap;

use exo_dynamics::EXO_JOINT_ORDER;

use super::at::{domain_name_ok, to_usize, At};
use super::domain::{Bezier, Knot, VirtualConstraints};
use super::error::MotionError;
use super::format::{FEEDFORWARD_INTERPOLATION, FORMAT, FORMAT_VERSION, NQ, ZETA_TOL};
use super::json::Num;
use super::meta::{Feet, Meta, Solver, User};
use super::wire::{WireBezier, WireDomain, WireKnot, WireMeta, WireVc};
use crate::contact::Contact;
use crate::outputs::QuadraticTerm;
use crate::plan::{Friction, Guard, SupportPolygon, SupportPolygons, ZmpPolygon};

fn polygon(at: &At<'_>, pts: &[Vec<Num>], field: &str) -> Result<Vec<[f64; 2]>, MotionError> {
    if pts.len() < 3 {
        return Err(at.invalid(field, "expected at least 3 vertices"));
    }
    let pts: Vec<[f64; 2]> =
        pts.iter().enumerate().map(|(i, p)| at.array::<2>(p, &format!("{field}[{i}]"))).collect::<Result<_, _>>()?;
    let n = pts.len();
    let mut area = 0.0;
    let next = pts.iter().cycle().skip(1);
    let after = pts.iter().cycle().skip(2);
    for (i, ((&[x0, y0], &[x1, y1]), &[x2, y2])) in pts.iter().zip(next).zip(after).enumerate() {
        area += x0 * y1 - x1 * y0;
        if (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1) < -1e-12 {
            return Err(
                at.invalid(format!("{field}[{}]", (i + 1) % n), "the polygon is not convex and counter-clockwise")
            );
        }
    }
    if area <= 0.0 || area.is_nan() {
        return Err(at.invalid(field, "the polygon is not counter-clockwise (or has no area)"));
    }
    Ok(pts)
}

/// R = Rz(yaw) Ry(pitch) Rx(roll); returns R^T v.
pub(super) fn torso_rotation_transpose_times(q: &[f64; NQ], v: &[f64; 3]) -> [f64; 3] {
    let (sy, cy) = q[3].sin_cos();
    let (sp, cp) = q[4].sin_cos();
    let (sr, cr) = q[5].sin_cos();
    let r = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ];
    // R^T v.
    let [[a, b, c], [d, e, f], [g, h, k]] = r;
    let [v0, v1, v2] = *v;
    [a * v0 + d * v1 + g * v2, b * v0 + e * v1 + h * v2, c * v0 + f * v1 + k * v2]
}

/// The meta before its domains' channels are read.
pub(super) struct MetaParts {
    pub(super) meta: Meta,
    pub(super) domains: Vec<(WireDomain, Vec<Contact>, Guard, ZmpPolygon)>,
}

pub(super) fn check_meta(at: &At<'_>, w: WireMeta) -> Result<MetaParts, MotionError> {
    if w.format != FORMAT {
        return Err(at.invalid("format", format!("expected `{FORMAT}`, found `{}`", w.format)));
    }
    if w.format_version != FORMAT_VERSION {
        let reason = format!("this loader reads version {FORMAT_VERSION}, found {}", w.format_version);
        return Err(at.invalid("format_version", reason));
    }
    at.nonempty(&w.name, "name")?;
    at.nonempty(&w.pipeline_version, "pipeline_version")?;
    if w.q_names.len() != NQ {
        return Err(at.length("q_names", NQ, w.q_names.len()));
    }
    for (index, (found, &expected)) in w.q_names.iter().zip(EXO_JOINT_ORDER.iter()).enumerate() {
        if found != expected {
            return Err(MotionError::JointNames { file: at.file.to_path_buf(), index, expected, found: found.clone() });
        }
    }
    if w.domains.is_empty() {
        return Err(at.invalid("domains", "expected a non-empty array"));
    }
    let n_domains = w.domains.len();
    let mut t_next = 0.0;
    let mut domains = Vec::with_capacity(n_domains);
    let mut seen: Vec<String> = Vec::new();
    for (i, d) in w.domains.into_iter().enumerate() {
        let p = format!("domains[{i}]");
        if !domain_name_ok(&d.name) {
            let reason = format!("`{}` is not a channel-safe name ([a-z][a-z0-9_]*)", d.name);
            return Err(at.invalid(format!("{p}.name"), reason));
        }
        if seen.contains(&d.name) {
            return Err(at.invalid(format!("{p}.name"), format!("duplicate domain `{}`", d.name)));
        }
        seen.push(d.name.clone());
        if to_usize(d.index) != i {
            return Err(at.invalid(format!("{p}.index"), format!("expected {i} (the domain's position)")));
        }
        let t_start = at.number(d.t_start, &format!("{p}.t_start"))?;
        let what = if i == 0 { "the motion start" } else { "the end of the previous domain" };
        at.close(t_start, t_next, &format!("{p}.t_start"), what)?;
        let duration = at.positive(d.duration, &format!("{p}.duration"))?;
        t_next = t_start + duration;
        if d.knots < 2 {
            return Err(at.invalid(format!("{p}.knots"), format!("must be >= 2, found {}", d.knots)));
        }
        at.names(&d.contacts, &format!("{p}.contacts"))?;
        let mut contacts = Vec::with_capacity(d.contacts.len());
        for (j, c) in d.contacts.iter().enumerate() {
            let c = Contact::from_name(c).ok_or_else(|| {
                at.invalid(
                    format!("{p}.contacts[{j}]"),
                    format!("unknown contact `{c}` (known: right_foot, left_foot, chair)"),
                )
            })?;
            contacts.push(c);
        }
        let guard = Guard::from_name(&d.guard).ok_or_else(|| {
            let reason = format!("unknown guard `{}` (known: chair_fz_zero, zmp_in_feet_polygon, end)", d.guard);
            at.invalid(format!("{p}.guard"), reason)
        })?;
        if (guard == Guard::End) != (i == n_domains - 1) {
            return Err(at.invalid(format!("{p}.guard"), "the last domain, and only it, has the guard 'end'"));
        }
        let zmp_polygon = ZmpPolygon::from_name(&d.zmp_polygon).ok_or_else(|| {
            let reason = format!("unknown ZMP polygon `{}` (known: sp_both_opt, sp_feet_opt)", d.zmp_polygon);
            at.invalid(format!("{p}.zmp_polygon"), reason)
        })?;
        if d.bezier_degree < 1 {
            return Err(at.invalid(format!("{p}.bezier_degree"), "must be >= 1, found 0"));
        }
        domains.push((d, contacts, guard, zmp_polygon));
    }

    let f = &w.urdf.file;
    let b = f.as_bytes();
    let drive = matches!(b, [d, b':', ..] if d.is_ascii_alphabetic());
    if f.is_empty() || f.starts_with('/') || f.contains('\\') || drive {
        return Err(at.invalid("urdf.file", format!("expected a repository-relative path with '/', found `{f}`")));
    }
    let sha = &w.urdf.sha256;
    if sha.len() != 64 || !sha.bytes().all(|c| c.is_ascii_digit() || (b'a'..=b'f').contains(&c)) {
        return Err(at.invalid("urdf.sha256", format!("expected 64 lowercase hex digits, found `{sha}`")));
    }
    at.nonempty(&w.user.name, "user.name")?;
    let user = User {
        name: w.user.name,
        mass_kg: at.positive(w.user.mass_kg, "user.mass_kg")?,
        height_m: at.positive(w.user.height_m, "user.height_m")?,
    };
    let chair_height_m = at.positive(w.chair_height_m, "chair_height_m")?;
    let friction = Friction {
        mu_feet: at.nonnegative(w.friction.mu_feet, "friction.mu_feet")?,
        mu_chair: at.nonnegative(w.friction.mu_chair, "friction.mu_chair")?,
        gamma_feet_m: at.nonnegative(w.friction.gamma_feet_m, "friction.gamma_feet_m")?,
    };
    let sp = &w.support_polygons;
    let support_polygons = SupportPolygons {
        sp_both: polygon(at, &sp.sp_both, "support_polygons.sp_both")?,
        sp_both_opt: polygon(at, &sp.sp_both_opt, "support_polygons.sp_both_opt")?,
        sp_feet: polygon(at, &sp.sp_feet, "support_polygons.sp_feet")?,
        sp_feet_opt: polygon(at, &sp.sp_feet_opt, "support_polygons.sp_feet_opt")?,
        sp_feet_ss: polygon(at, &sp.sp_feet_ss, "support_polygons.sp_feet_ss")?,
    };
    let chair_force_rate_n_s = at.positive(w.chair_force_rate_n_s, "chair_force_rate_n_s")?;
    let final_com_polygon = SupportPolygon::from_name(&w.final_com_polygon).ok_or_else(|| {
        let known = SupportPolygon::ALL.map(SupportPolygon::name).join(", ");
        at.invalid("final_com_polygon", format!("unknown support polygon `{}` (known: {known})", w.final_com_polygon))
    })?;
    let feet = Feet {
        r_sole_m: at.array::<3>(&w.feet.r_sole_m, "feet.r_sole_m")?,
        l_sole_m: at.array::<3>(&w.feet.l_sole_m, "feet.l_sole_m")?,
    };
    let chair_point_m = at.array::<3>(&w.chair_point_m, "chair_point_m")?;
    at.nonempty(&w.solver.name, "solver.name")?;
    at.nonempty(&w.solver.status, "solver.status")?;
    let solver = Solver {
        name: w.solver.name,
        status: w.solver.status,
        objective: at.number(w.solver.objective, "solver.objective")?,
        iterations: w.solver.iterations,
        solve_time_s: at.nonnegative(w.solver.solve_time_s, "solver.solve_time_s")?,
    };
    if w.feedforward_interpolation != FEEDFORWARD_INTERPOLATION {
        let reason = format!("expected `{FEEDFORWARD_INTERPOLATION}`, found `{}`", w.feedforward_interpolation);
        return Err(at.invalid("feedforward_interpolation", reason));
    }
    let meta = Meta {
        name: w.name,
        pipeline_version: w.pipeline_version,
        format_version: w.format_version,
        q_names: w.q_names,
        urdf: w.urdf,
        user,
        chair_height_m,
        friction,
        support_polygons,
        feet,
        chair_point_m,
        chair_force_rate_n_s,
        final_com_polygon,
        solver,
        feedforward_interpolation: w.feedforward_interpolation,
        units: w.units,
    };
    Ok(MetaParts { meta, domains })
}

pub(super) struct DomainInfo<'a> {
    pub(super) t_start: f64,
    pub(super) duration: f64,
    pub(super) n_knots: usize,
    pub(super) wrench_len: usize,
    pub(super) bezier_degree: usize,
    pub(super) _name: &'a str,
}

pub(super) fn check_knot(
    at: &At<'_>,
    w: WireKnot,
    d: &DomainInfo<'_>,
    log_time: u64,
    previous: Option<f64>,
) -> Result<Knot, MotionError> {
    if to_usize(w.index) != at.index {
        let reason = format!("expected {} (the knot's position in its channel), found {}", at.index, w.index);
        return Err(at.invalid("index", reason));
    }
    let t = at.number(w.t, "t")?;
    let (q, qdot, qddot, u) =
        (at.array(&w.q, "q")?, at.array(&w.qdot, "qdot")?, at.array(&w.qddot, "qddot")?, at.array(&w.u, "u")?);
    let (zeta_world, zeta_torso) = (at.array(&w.zeta_world, "zeta_world")?, at.array(&w.zeta_torso, "zeta_torso")?);
    if w.wrench.len() != d.wrench_len {
        return Err(at.length("wrench", d.wrench_len, w.wrench.len()));
    }
    let wrench = at.vector(&w.wrench, "wrench")?;
    let knot = Knot {
        index: at.index,
        t,
        q,
        qdot,
        qddot,
        u,
        zeta_world,
        zeta_torso,
        wrench,
        zmp: at.array(&w.zmp, "zmp")?,
        com: at.array(&w.com, "com")?,
    };
    if let Some(previous) = previous {
        if t <= previous {
            return Err(MotionError::UnsortedKnots {
                file: at.file.to_path_buf(),
                channel: at.channel.to_string(),
                index: at.index,
                t,
                previous,
            });
        }
    }
    if at.index == 0 {
        at.close(t, d.t_start, "t", "the domain's t_start")?;
    }
    if at.index + 1 == d.n_knots {
        at.close(t, d.t_start + d.duration, "t", "the domain's t_start + duration")?;
    }
    if (log_time as f64 - t * 1e9).abs() > 1e3 {
        return Err(at.invalid("t", format!("the log time {log_time} ns is not the knot time {t} s")));
    }
    let expected = torso_rotation_transpose_times(&knot.q, &knot.zeta_world);
    let scale = knot.zeta_world.iter().fold(1f64, |m, z| m.max(z.abs()));
    let err = expected.iter().zip(&knot.zeta_torso).fold(0f64, |m, (a, b)| m.max((a - b).abs()));
    if err > ZETA_TOL * scale {
        return Err(at.invalid("zeta_torso", "is not R(q)^T zeta_world (R = Rz(yaw) Ry(pitch) Rx(roll))"));
    }
    Ok(knot)
}

pub(super) fn check_vc(at: &At<'_>, w: WireVc) -> Result<VirtualConstraints, MotionError> {
    at.names(&w.outputs, "outputs")?;
    let ny = w.outputs.len();
    if w.h0.len() != ny {
        return Err(at.length("h0", ny, w.h0.len()));
    }
    let h0 =
        w.h0.iter().enumerate().map(|(r, row)| at.array::<NQ>(row, &format!("h0[{r}]"))).collect::<Result<_, _>>()?;
    let mut quadratic = Vec::with_capacity(w.quadratic.len());
    for (n, term) in w.quadratic.iter().enumerate() {
        let p = format!("quadratic[{n}]");
        let row = to_usize(term.row);
        if row >= ny {
            return Err(at.invalid(format!("{p}.row"), format!("{row} is not an output index (ny = {ny})")));
        }
        let (i, j) = (to_usize(term.i), to_usize(term.j));
        for (k, v) in [("i", i), ("j", j)] {
            if v >= NQ {
                return Err(at.invalid(format!("{p}.{k}"), format!("{v} is not a coordinate index (< {NQ})")));
            }
        }
        quadratic.push(QuadraticTerm { row, i, j, coef: at.number(term.coef, &format!("{p}.coef"))? });
    }
    let mut metrics = BTreeMap::new();
    for (k, &v) in &w.metrics {
        metrics.insert(k.clone(), at.number(v, &format!("metrics.{k}"))?);
    }
    Ok(VirtualConstraints { outputs: w.outputs, h0, quadratic, metrics })
}

pub(super) fn check_bezier(
    at: &At<'_>,
    w: WireBezier,
    d: &DomainInfo<'_>,
    outputs: &[String],
) -> Result<Bezier, MotionError> {
    if w.outputs != outputs {
        let reason = format!("expected the virtual constraints' outputs {outputs:?}, found {:?}", w.outputs);
        return Err(at.invalid("outputs", reason));
    }
    let degree = to_usize(w.degree);
    if degree != d.bezier_degree {
        return Err(at.invalid("degree", format!("{degree} is not the meta's bezier_degree {}", d.bezier_degree)));
    }
    if w.coefficients.len() != outputs.len() {
        return Err(at.length("coefficients", outputs.len(), w.coefficients.len()));
    }
    let mut coefficients = Vec::with_capacity(outputs.len());
    for (r, row) in w.coefficients.iter().enumerate() {
        let field = format!("coefficients[{r}]");
        if row.len() != degree + 1 {
            return Err(at.length(field, degree + 1, row.len()));
        }
        coefficients.push(at.vector(row, &field)?);
    }
    let t_start = at.number(w.t_start, "t_start")?;
    at.close(t_start, d.t_start, "t_start", "the domain's t_start")?;
    let duration = at.number(w.duration, "duration")?;
    at.close(duration, d.duration, "duration", "the domain's duration")?;
    if w.fit_error.len() != outputs.len() {
        return Err(at.length("fit_error", outputs.len(), w.fit_error.len()));
    }
    let fit_error = w
        .fit_error
        .iter()
        .enumerate()
        .map(|(i, &e)| at.nonnegative(e, &format!("fit_error[{i}]")))
        .collect::<Result<_, _>>()?;
    Ok(Bezier { outputs: w.outputs, degree, coefficients, t_start, duration, fit_error })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_transpose_matches_the_zyx_product() {
        let mut q = [0.0; NQ];
        q[3] = 0.3;
        q[4] = -0.2;
        q[5] = 0.1;
        // R^T e_z is the third row of R: [-sin(pitch), cos(pitch) sin(roll), cos(pitch) cos(roll)].
        let v = torso_rotation_transpose_times(&q, &[0.0, 0.0, 1.0]);
        let want = [-(-0.2f64).sin(), (-0.2f64).cos() * 0.1f64.sin(), (-0.2f64).cos() * 0.1f64.cos()];
        for (a, b) in v.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
