//! The algorithms checked against each other and against finite differences on seeded random
//! trees (fixed and floating base): ABA inverts CRBA + RNEA, CRBA columns are RNEA
//! differences, energies, Jacobians and their `Jdot qdot`, the centre of mass, the
//! skew-symmetry (energy) property and power balance.
//!
//! Comparisons are max-norm errors relative to `max(1, |reference|_inf)` (see
//! `common::rel_err`). Exact identities use 1e-12. Finite differences use the fourth-order
//! central stencil of `common::fd4`: with the steps below its truncation error is below
//! 1e-11 and its round-off about 1e-16 |f| / h <~ 1e-11 on these trees, so the FD
//! tolerance of 1e-8 leaves three orders of margin while any sign, frame or term error
//! shows up at order 1.

mod common;

use common::{
    assert_close, fd4, fd4_scalar, max_abs, random_a, random_q, random_tree, random_v, reference_body_poses, rel_err,
    rng, shifted, unit, vee, Tree, TreeSpec,
};
use exo_dynamics::{
    aba, center_of_mass, com_jacobian, com_jdot_qdot, crba, forward_kinematics, frame_jacobian, frame_jdot_qdot,
    frame_placement, frame_velocity, frames_jdot_qdot, gravity_torques, kinetic_energy, nonlinear_effects,
    point_jacobian, point_jdot_qdot, potential_energy, rnea, Data, FrameId, Model,
};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Random trees per test and base kind.
const TREES: u64 = 50;
/// Random states per tree.
const STATES: usize = 4;
/// Tolerance of exact identities (round-off only).
const EXACT: f64 = 1e-12;
/// Tolerance of finite-difference checks (see the module comment).
const FD: f64 = 1e-8;
/// Step of the coordinate-wise finite differences (q of order 1).
const H: f64 = 1e-3;

/// Runs `check` on `TREES` random trees of each base kind, `STATES` times each; `salt` keeps
/// the seeds of different tests apart.
fn for_each_tree(
    salt: u64,
    spec: impl Fn(bool) -> TreeSpec,
    mut check: impl FnMut(&Tree, &mut Data, &mut ChaCha8Rng, &str),
) {
    for floating in [false, true] {
        for seed in 0..TREES {
            let seed = salt * 1000 + seed + if floating { 500 } else { 0 };
            let mut r = rng(seed);
            let tree = random_tree(&mut r, &spec(floating));
            let mut data = Data::new(&tree.model);
            for s in 0..STATES {
                let ctx = format!("seed {seed} (floating {floating}, nv {}), state {s}", tree.model.nv());
                check(&tree, &mut data, &mut r, &ctx);
            }
        }
    }
    common::report();
}

fn default_spec(floating: bool) -> TreeSpec {
    TreeSpec::new(floating)
}

fn zero_gravity_spec(floating: bool) -> TreeSpec {
    TreeSpec { gravity: Some(Vector3::zeros()), ..TreeSpec::new(floating) }
}

/// The step of a finite difference along the direction `d`: H scaled down by |d| so that
/// `t d` moves q by about H whatever the length of d.
fn step_along(d: &[f64]) -> f64 {
    H / DVector::from_column_slice(d).norm().max(1.0)
}

fn mass_matrix(model: &Model, data: &mut Data, q: &[f64]) -> DMatrix<f64> {
    crba(model, data, q).unwrap().clone()
}

fn jacobian(model: &Model, data: &mut Data, q: &[f64], id: FrameId) -> DMatrix<f64> {
    let nv = model.nv();
    let mut j = DMatrix::zeros(6, nv);
    frame_jacobian(model, data, q, id, &mut j.view_mut((0, 0), (6, nv))).unwrap();
    j
}

fn point_jac(model: &Model, data: &mut Data, q: &[f64], id: FrameId, p: &Vector3<f64>) -> DMatrix<f64> {
    let nv = model.nv();
    let mut j = DMatrix::zeros(3, nv);
    point_jacobian(model, data, q, id, p, &mut j.view_mut((0, 0), (3, nv))).unwrap();
    j
}

fn com_jac(model: &Model, data: &mut Data, q: &[f64]) -> DMatrix<f64> {
    let nv = model.nv();
    let mut j = DMatrix::zeros(3, nv);
    com_jacobian(model, data, q, &mut j.view_mut((0, 0), (3, nv))).unwrap();
    j
}

fn dvec(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

#[test]
fn aba_inverts_crba_plus_nonlinear_effects() {
    for_each_tree(1, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v, a) = (random_q(r, m), random_v(r, m), random_a(r, m));
        let d = mass_matrix(m, data, &q);
        let h = nonlinear_effects(m, data, &q, &v).unwrap().clone();
        let tau = &d * dvec(&a) + h;
        let got = aba(m, data, &q, &v, tau.as_slice()).unwrap().clone();
        // ABA's forward error is the round-off of the torques amplified by cond(D).
        let cond = {
            let e = d.clone().symmetric_eigenvalues();
            e.max() / e.min()
        };
        let err = rel_err(got.as_slice(), &a);
        common::record(err / (EXACT * cond.max(1.0)));
        assert!(err <= EXACT * cond.max(1.0), "{ctx}: aba(D a + h) != a: error {err:e}, cond(D) {cond:e}");
        // The backward form, free of the conditioning: D aba(tau) + h == tau.
        let h = nonlinear_effects(m, data, &q, &v).unwrap().clone();
        let back = &d * &got + h;
        assert_close(back.as_slice(), tau.as_slice(), EXACT, &format!("{ctx}: D aba(tau) + h"));
    });
}

#[test]
fn aba_matches_cholesky_solve() {
    for_each_tree(2, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v, tau) = (random_q(r, m), random_v(r, m), random_a(r, m));
        let d = mass_matrix(m, data, &q);
        let h = nonlinear_effects(m, data, &q, &v).unwrap().clone();
        let want = d.clone().cholesky().expect("D is SPD").solve(&(dvec(&tau) - h));
        let got = aba(m, data, &q, &v, &tau).unwrap().clone();
        let cond = {
            let e = d.symmetric_eigenvalues();
            e.max() / e.min()
        };
        let err = rel_err(got.as_slice(), want.as_slice());
        common::record(err / (EXACT * cond.max(1.0)));
        assert!(err <= EXACT * cond.max(1.0), "{ctx}: aba vs D^-1 (tau - h): error {err:e}, cond(D) {cond:e}");
    });
}

#[test]
fn crba_columns_are_rnea_differences() {
    for_each_tree(3, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let nv = m.nv();
        let q = random_q(r, m);
        let d = mass_matrix(m, data, &q);
        let zero = vec![0.0; nv];
        let g = rnea(m, data, &q, &zero, &zero).unwrap().clone();
        assert_close(
            g.as_slice(),
            gravity_torques(m, data, &q).unwrap().as_slice(),
            EXACT,
            &format!("{ctx}: rnea(q,0,0) vs G"),
        );
        // The difference cancels the torques subtracted, whose round-off (eps |G|) can exceed
        // 1e-12 |D| when gravity dominates: the error is taken relative to max(1, |G|, |D_i|).
        for i in 0..nv {
            let col = rnea(m, data, &q, &zero, &unit(nv, i)).unwrap() - &g;
            let want = d.column(i).into_owned();
            let scale = g.amax().max(want.amax()).max(1.0);
            let err = (&col - &want).amax() / scale;
            common::record(err / EXACT);
            assert!(err <= EXACT, "{ctx}: column {i}: error {err:e}\n got  {col}\n want {want}");
        }
        // Inverse dynamics is affine in the acceleration at any velocity: d tau / d a = D.
        let v = random_v(r, m);
        let h = nonlinear_effects(m, data, &q, &v).unwrap().clone();
        for i in 0..nv {
            let col = rnea(m, data, &q, &v, &unit(nv, i)).unwrap() - &h;
            let want = d.column(i).into_owned();
            let scale = h.amax().max(want.amax()).max(1.0);
            let err = (&col - &want).amax() / scale;
            common::record(err / EXACT);
            assert!(err <= EXACT, "{ctx}: column {i} at v != 0: error {err:e}\n got  {col}\n want {want}");
        }
    });
}

#[test]
fn rnea_is_mass_matrix_times_a_plus_nonlinear_effects() {
    for_each_tree(4, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v, a) = (random_q(r, m), random_v(r, m), random_a(r, m));
        let d = mass_matrix(m, data, &q);
        let h = nonlinear_effects(m, data, &q, &v).unwrap().clone();
        let want = &d * dvec(&a) + h;
        let got = rnea(m, data, &q, &v, &a).unwrap().clone();
        assert_close(got.as_slice(), want.as_slice(), EXACT, ctx);
    });
}

#[test]
fn nonlinear_effects_at_rest_are_gravity_torques() {
    for_each_tree(5, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let q = random_q(r, m);
        let g = gravity_torques(m, data, &q).unwrap().clone();
        let h = nonlinear_effects(m, data, &q, &vec![0.0; m.nv()]).unwrap().clone();
        assert_close(h.as_slice(), g.as_slice(), EXACT, ctx);
        assert!(max_abs(g.as_slice()) > 0.0, "{ctx}: gravity torques are all zero");
    });
}

#[test]
fn kinetic_energy_is_half_v_d_v_and_the_sum_over_bodies() {
    for_each_tree(6, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v) = (random_q(r, m), random_v(r, m));
        let d = mass_matrix(m, data, &q);
        let vv = dvec(&v);
        let quad = 0.5 * vv.dot(&(&d * &vv));
        let ke = kinetic_energy(m, data, &q, &v).unwrap();
        assert_close(&[ke], &[quad], EXACT, &format!("{ctx}: KE vs 0.5 v^T D v"));
        assert!(ke > 0.0, "{ctx}: kinetic energy {ke} not positive");
        // Independently, part by part (the inertias as given to the builder, not as it
        // combined them) from the frame velocities of the body origins:
        // 0.5 m |v_c|^2 + 0.5 w^T (R Ic R^T) w with v_c = v_o + w x (R c).
        let mut sum = 0.0;
        for i in 1..m.njoints() {
            let omi = frame_placement(m, data, &q, tree.body_frames[i]).unwrap();
            let tw = frame_velocity(m, data, &q, &v, tree.body_frames[i]).unwrap();
            let (lin, w) = (tw.fixed_rows::<3>(0).into_owned(), tw.fixed_rows::<3>(3).into_owned());
            for part in &tree.parts[i] {
                let vc = lin + w.cross(&(omi.rotation * part.com));
                let iw = omi.rotation * part.inertia * omi.rotation.transpose() * w;
                sum += 0.5 * part.mass * vc.norm_squared() + 0.5 * w.dot(&iw);
            }
        }
        assert_close(&[ke], &[sum], EXACT, &format!("{ctx}: KE vs sum over bodies"));
    });
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for_each_tree(7, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let q = random_q(r, m);
        let d = mass_matrix(m, data, &q);
        let scale = d.amax().max(1.0);
        let asym = (&d - d.transpose()).amax();
        assert!(asym <= EXACT * scale, "{ctx}: D not symmetric ({asym:e})");
        assert!(d.clone().cholesky().is_some(), "{ctx}: Cholesky of D failed");
        let e = d.symmetric_eigenvalues();
        assert!(e.min() > 0.0, "{ctx}: smallest eigenvalue {}", e.min());
    });
}

#[test]
fn frame_placements_match_reference_kinematics() {
    for_each_tree(8, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let q = random_q(r, m);
        let poses = reference_body_poses(m, &q);
        forward_kinematics(m, data, &q).unwrap();
        for id in tree.all_frames() {
            let f = m.frame(id).unwrap().clone();
            let want = poses[f.parent].compose(&f.placement);
            let got = frame_placement(m, data, &q, id).unwrap();
            assert_close(
                got.rotation.as_slice(),
                want.rotation.as_slice(),
                EXACT,
                &format!("{ctx}: {} rotation", f.name),
            );
            assert_close(
                got.translation.as_slice(),
                want.translation.as_slice(),
                EXACT,
                &format!("{ctx}: {} position", f.name),
            );
        }
    });
}

#[test]
fn floating_base_is_translation_then_zyx_euler_angles() {
    for_each_tree(9, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        if !m.has_floating_base() {
            return;
        }
        let names: Vec<&str> = m.joint_names().take(6).collect();
        assert_eq!(names, exo_dynamics::FLOATING_BASE_JOINTS, "{ctx}");
        assert_eq!(tree.root, 6, "{ctx}");
        let q = random_q(r, m);
        let (x, y, z, yaw, pitch, roll) = (q[0], q[1], q[2], q[3], q[4], q[5]);
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), roll);
        let got = frame_placement(m, data, &q, tree.body_frames[tree.root]).unwrap();
        assert_close(got.rotation.as_slice(), rot.matrix().as_slice(), EXACT, &format!("{ctx}: root rotation"));
        assert_close(got.translation.as_slice(), &[x, y, z], EXACT, &format!("{ctx}: root position"));
        // nalgebra's roll-pitch-yaw constructor is the same ZYX product.
        let euler = Rotation3::from_euler_angles(roll, pitch, yaw);
        assert_close(got.rotation.as_slice(), euler.matrix().as_slice(), EXACT, &format!("{ctx}: from_euler_angles"));
    });
}

#[test]
fn floating_base_blocks_are_total_mass_and_weight() {
    for_each_tree(10, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        if !m.has_floating_base() {
            return;
        }
        let q = random_q(r, m);
        let mass = m.total_mass();
        let d = mass_matrix(m, data, &q);
        let block = d.view((0, 0), (3, 3)).into_owned();
        let want = DMatrix::<f64>::identity(3, 3) * mass;
        assert_close(block.as_slice(), want.as_slice(), EXACT, &format!("{ctx}: D[0..3, 0..3]"));
        let g = gravity_torques(m, data, &q).unwrap().clone();
        assert_close(&g.as_slice()[..3], &[0.0, 0.0, 9.81 * mass], EXACT, &format!("{ctx}: G[0..3]"));
        // Translating the base moves the centre of mass with it.
        let jc = com_jac(m, data, &q);
        let block = jc.view((0, 0), (3, 3)).into_owned();
        assert_close(
            block.as_slice(),
            DMatrix::<f64>::identity(3, 3).as_slice(),
            EXACT,
            &format!("{ctx}: Jcom[.., 0..3]"),
        );
    });
}

#[test]
fn frame_jacobian_matches_finite_differences_of_placement() {
    for_each_tree(11, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let q = random_q(r, m);
        for id in tree.all_frames() {
            let j = jacobian(m, data, &q, id);
            for k in 0..m.nv() {
                let e = unit(m.nv(), k);
                let pos = |data: &mut Data, t: f64| frame_placement(m, data, &shifted(&q, &e, t), id).unwrap();
                let lin = fd4(H, |t| dvec(pos(data, t).translation.as_slice()));
                let dr = fd4(H, |t| dvec(pos(data, t).rotation.as_slice()));
                let dr = nalgebra::Matrix3::from_column_slice(dr.as_slice());
                let w = vee(&(dr * pos(data, 0.0).rotation.transpose()));
                let want = [lin[0], lin[1], lin[2], w[0], w[1], w[2]];
                let got = j.column(k).into_owned();
                assert_close(got.as_slice(), &want, FD, &format!("{ctx}: frame {} column {k}", id.0));
            }
        }
    });
}

#[test]
fn frame_velocity_is_jacobian_times_v() {
    for_each_tree(12, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v) = (random_q(r, m), random_v(r, m));
        for id in tree.all_frames() {
            let want = jacobian(m, data, &q, id) * dvec(&v);
            let got = frame_velocity(m, data, &q, &v, id).unwrap();
            assert_close(got.as_slice(), want.as_slice(), EXACT, &format!("{ctx}: frame {}", id.0));
        }
    });
}

#[test]
fn frame_jdot_qdot_matches_finite_differences() {
    for_each_tree(13, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v) = (random_q(r, m), random_v(r, m));
        let h = step_along(&v);
        for id in tree.all_frames() {
            // d/dt [J(q + t v) v] at t = 0.
            let want = fd4(h, |t| dvec(frame_velocity(m, data, &shifted(&q, &v, t), &v, id).unwrap().as_slice()));
            let got = frame_jdot_qdot(m, data, &q, &v, id).unwrap();
            assert_close(got.as_slice(), want.as_slice(), FD, &format!("{ctx}: frame {}", id.0));
        }
    });
}

#[test]
fn frames_jdot_qdot_is_frame_jdot_qdot_bit_for_bit() {
    for_each_tree(23, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v) = (random_q(r, m), random_v(r, m));
        let ids: Vec<FrameId> = tree.all_frames().collect();
        let mut many = vec![nalgebra::Vector6::zeros(); ids.len()];
        frames_jdot_qdot(m, data, &q, &v, &ids, &mut many).unwrap();
        for (&id, got) in ids.iter().zip(&many) {
            let one = frame_jdot_qdot(m, data, &q, &v, id).unwrap();
            let bits = |x: &nalgebra::Vector6<f64>| x.map(f64::to_bits);
            assert_eq!(bits(got), bits(&one), "{ctx}: frame {}", id.0);
        }
        assert!(frames_jdot_qdot(m, data, &q, &v, &ids, &mut many[1..]).is_err(), "{ctx}: a short output");
    });
}

#[test]
fn point_jacobian_and_jdot_qdot_match_finite_differences() {
    for_each_tree(14, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v) = (random_q(r, m), random_v(r, m));
        let h = step_along(&v);
        for id in tree.all_frames() {
            let p = Vector3::new(r.random_range(-0.5..0.5), r.random_range(-0.5..0.5), r.random_range(-0.5..0.5));
            let world = |data: &mut Data, q: &[f64]| frame_placement(m, data, q, id).unwrap().act_point(&p);
            let j = point_jac(m, data, &q, id, &p);
            for k in 0..m.nv() {
                let e = unit(m.nv(), k);
                let want = fd4(H, |t| dvec(world(data, &shifted(&q, &e, t)).as_slice()));
                let got = j.column(k).into_owned();
                assert_close(got.as_slice(), want.as_slice(), FD, &format!("{ctx}: frame {} column {k}", id.0));
            }
            // The point Jacobian is the frame Jacobian's linear rows moved to the point.
            let jf = jacobian(m, data, &q, id);
            let r_p = frame_placement(m, data, &q, id).unwrap().rotation * p;
            for k in 0..m.nv() {
                let lin = jf.fixed_view::<3, 1>(0, k).into_owned() + jf.fixed_view::<3, 1>(3, k).cross(&r_p);
                let got = j.column(k).into_owned();
                assert_close(
                    got.as_slice(),
                    lin.as_slice(),
                    EXACT,
                    &format!("{ctx}: frame {} column {k} vs frame J", id.0),
                );
            }
            let want = fd4(h, |t| &point_jac(m, data, &shifted(&q, &v, t), id, &p) * dvec(&v));
            let got = point_jdot_qdot(m, data, &q, &v, id, &p).unwrap();
            assert_close(got.as_slice(), want.as_slice(), FD, &format!("{ctx}: frame {} Jdot v", id.0));
        }
    });
}

/// The centre of mass and total mass are those of the moving bodies: mass welded to the
/// universe (body 0) has no dynamics and is left out, as in Pinocchio.
#[test]
fn center_of_mass_is_the_mass_weighted_sum() {
    for_each_tree(15, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let q = random_q(r, m);
        let poses = reference_body_poses(m, &q);
        let (mut mass, mut mc) = (0.0, Vector3::zeros());
        for (pose, parts) in poses.iter().zip(&tree.parts).skip(1) {
            for part in parts {
                mass += part.mass;
                mc += pose.act_point(&part.com) * part.mass;
            }
        }
        assert_close(&[m.total_mass()], &[mass], EXACT, &format!("{ctx}: total mass"));
        let got = center_of_mass(m, data, &q).unwrap();
        assert_close(got.as_slice(), (mc / mass).as_slice(), EXACT, ctx);
    });
}

#[test]
fn com_jacobian_and_jdot_qdot_match_finite_differences() {
    for_each_tree(16, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v) = (random_q(r, m), random_v(r, m));
        let j = com_jac(m, data, &q);
        for k in 0..m.nv() {
            let e = unit(m.nv(), k);
            let want = fd4(H, |t| dvec(center_of_mass(m, data, &shifted(&q, &e, t)).unwrap().as_slice()));
            let got = j.column(k).into_owned();
            assert_close(got.as_slice(), want.as_slice(), FD, &format!("{ctx}: column {k}"));
        }
        let want = fd4(step_along(&v), |t| &com_jac(m, data, &shifted(&q, &v, t)) * dvec(&v));
        let got = com_jdot_qdot(m, data, &q, &v).unwrap();
        assert_close(got.as_slice(), want.as_slice(), FD, &format!("{ctx}: Jdot v"));
    });
}

#[test]
fn gravity_torques_are_the_gradient_of_potential_energy() {
    for_each_tree(17, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let q = random_q(r, m);
        // Potential energy directly: -sum m_i g . c_i over the moving bodies (mass welded to
        // the universe only adds a constant, and is left out).
        let poses = reference_body_poses(m, &q);
        let direct: f64 = poses
            .iter()
            .zip(&tree.parts)
            .skip(1)
            .flat_map(|(pose, parts)| parts.iter().map(move |part| (pose, part)))
            .map(|(pose, part)| -part.mass * m.gravity().dot(&pose.act_point(&part.com)))
            .sum();
        let pe = potential_energy(m, data, &q).unwrap();
        assert_close(&[pe], &[direct], EXACT, &format!("{ctx}: PE vs direct sum"));
        let g = gravity_torques(m, data, &q).unwrap().clone();
        let grad: Vec<f64> = (0..m.nv())
            .map(|k| fd4_scalar(H, |t| potential_energy(m, data, &shifted(&q, &unit(m.nv(), k), t)).unwrap()))
            .collect();
        assert_close(g.as_slice(), &grad, FD, ctx);
    });
}

/// The skew-symmetry of Ddot - 2C in the form that does not depend on the choice of C:
/// without gravity, `v^T h(q, v) == 0.5 v^T Ddot v` (the unforced motion keeps its kinetic
/// energy: d/dt KE = v^T D a + 0.5 v^T Ddot v = -v^T h + 0.5 v^T Ddot v = 0 for
/// a = aba(q, v, 0)). Ddot = d/dt D(q + t v) by finite differences.
#[test]
fn skew_symmetry_energy_form() {
    for_each_tree(18, zero_gravity_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v) = (random_q(r, m), random_v(r, m));
        let vv = dvec(&v);
        let nv = m.nv();
        let h = nonlinear_effects(m, data, &q, &v).unwrap().clone();
        let ddot = fd4(step_along(&v), |t| dvec(mass_matrix(m, data, &shifted(&q, &v, t)).as_slice()));
        let ddot = DMatrix::from_column_slice(nv, nv, ddot.as_slice());
        let lhs = vv.dot(&h);
        let rhs = 0.5 * vv.dot(&(&ddot * &vv));
        assert_close(&[lhs], &[rhs], FD, ctx);
        // The same along the unforced motion: d/dt KE = 0.
        let a = aba(m, data, &q, &v, &vec![0.0; nv]).unwrap().clone();
        let d = mass_matrix(m, data, &q);
        let dke = vv.dot(&(&d * &a)) + rhs;
        assert_close(&[dke], &[0.0], FD, &format!("{ctx}: d/dt KE"));
    });
}

/// Power balance: along the forced motion a = aba(q, v, tau), d/dt (KE + PE) == v^T tau.
/// The energy is differentiated along q(t) = q + t v + t^2/2 a, v(t) = v + t a (any curve
/// with q' = v, v' = a at t = 0 gives the same derivative).
#[test]
fn power_balance_along_forward_dynamics() {
    for_each_tree(19, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v, tau) = (random_q(r, m), random_v(r, m), random_a(r, m));
        let a = aba(m, data, &q, &v, &tau).unwrap().clone();
        let h = step_along(&v).min(step_along(a.as_slice()));
        let de = fd4_scalar(h, |t| {
            let qt: Vec<f64> = (0..m.nv()).map(|k| q[k] + t * v[k] + 0.5 * t * t * a[k]).collect();
            let vt: Vec<f64> = (0..m.nv()).map(|k| v[k] + t * a[k]).collect();
            kinetic_energy(m, data, &qt, &vt).unwrap() + potential_energy(m, data, &qt).unwrap()
        });
        let power = dvec(&v).dot(&dvec(&tau));
        // The rates of KE and PE nearly cancel when gravity dominates, so the error is taken
        // relative to the size of the terms summed, max(1, |v^T G|, |v^T tau|), not to their sum.
        let gv = dvec(&v).dot(gravity_torques(m, data, &q).unwrap());
        let scale = gv.abs().max(power.abs()).max(1.0);
        let err = (de - power).abs() / scale;
        common::record(err / FD);
        assert!(err <= FD, "{ctx}: d/dt(KE + PE) = {de:e}, v^T tau = {power:e}, v^T G = {gv:e}");
    });
}

/// One workspace reused across algorithms and states (exercising the kinematics cache and
/// its invalidation) gives the results of a fresh workspace per call, bit for bit: a random
/// sequence of calls, each at one of two configurations.
#[test]
fn reused_data_matches_fresh_data() {
    for_each_tree(20, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let qs = [random_q(r, m), random_q(r, m)];
        let (v, a) = (random_v(r, m), random_a(r, m));
        let id = tree.frames[0];
        let fresh = || Data::new(m);
        for step in 0..40 {
            let q = &qs[r.random_range(0..2)];
            let which = r.random_range(0..11);
            let c = format!("{ctx}, step {step}, call {which}");
            let (got, want): (Vec<f64>, Vec<f64>) = match which {
                0 => (
                    rnea(m, data, q, &v, &a).unwrap().as_slice().to_vec(),
                    rnea(m, &mut fresh(), q, &v, &a).unwrap().as_slice().to_vec(),
                ),
                1 => (
                    gravity_torques(m, data, q).unwrap().as_slice().to_vec(),
                    gravity_torques(m, &mut fresh(), q).unwrap().as_slice().to_vec(),
                ),
                2 => (
                    crba(m, data, q).unwrap().as_slice().to_vec(),
                    crba(m, &mut fresh(), q).unwrap().as_slice().to_vec(),
                ),
                3 => (
                    aba(m, data, q, &v, &a).unwrap().as_slice().to_vec(),
                    aba(m, &mut fresh(), q, &v, &a).unwrap().as_slice().to_vec(),
                ),
                4 => {
                    let (x, y) =
                        (frame_placement(m, data, q, id).unwrap(), frame_placement(m, &mut fresh(), q, id).unwrap());
                    (
                        [x.rotation.as_slice(), x.translation.as_slice()].concat(),
                        [y.rotation.as_slice(), y.translation.as_slice()].concat(),
                    )
                }
                5 => (
                    frame_jdot_qdot(m, data, q, &v, id).unwrap().as_slice().to_vec(),
                    frame_jdot_qdot(m, &mut fresh(), q, &v, id).unwrap().as_slice().to_vec(),
                ),
                6 => (
                    frame_velocity(m, data, q, &v, id).unwrap().as_slice().to_vec(),
                    frame_velocity(m, &mut fresh(), q, &v, id).unwrap().as_slice().to_vec(),
                ),
                7 => {
                    (jacobian(m, data, q, id).as_slice().to_vec(), jacobian(m, &mut fresh(), q, id).as_slice().to_vec())
                }
                8 => (com_jac(m, data, q).as_slice().to_vec(), com_jac(m, &mut fresh(), q).as_slice().to_vec()),
                9 => (
                    com_jdot_qdot(m, data, q, &v).unwrap().as_slice().to_vec(),
                    com_jdot_qdot(m, &mut fresh(), q, &v).unwrap().as_slice().to_vec(),
                ),
                _ => (
                    vec![kinetic_energy(m, data, q, &v).unwrap(), center_of_mass(m, data, q).unwrap()[2]],
                    vec![
                        kinetic_energy(m, &mut fresh(), q, &v).unwrap(),
                        center_of_mass(m, &mut fresh(), q).unwrap()[2],
                    ],
                ),
            };
            assert_eq!(got, want, "{c}");
        }
    });
}

/// The velocity products one pass leaves in `Data` serve the next `Jdot qdot` at the same
/// (q, v) and no other: after another v, another q, RNEA or ABA (which write the same buffers),
/// every result is bit for bit a fresh workspace's.
#[test]
fn velocity_products_are_reused_only_at_their_own_state() {
    for_each_tree(31, default_spec, |tree, data, r, ctx| {
        let m = &tree.model;
        let (q, v, v2, a) = (random_q(r, m), random_v(r, m), random_v(r, m), random_a(r, m));
        let q2 = random_q(r, m);
        let id = tree.all_frames().last().expect("a frame");
        let bits = |x: nalgebra::Vector6<f64>| x.map(f64::to_bits);
        let fresh = |q: &[f64], v: &[f64]| bits(frame_jdot_qdot(m, &mut Data::new(m), q, v, id).unwrap());
        let com_fresh = com_jdot_qdot(m, &mut Data::new(m), &q, &v).unwrap().map(f64::to_bits);
        let check = |data: &mut Data, q: &[f64], v: &[f64], what: &str| {
            assert_eq!(bits(frame_jdot_qdot(m, data, q, v, id).unwrap()), fresh(q, v), "{ctx}: {what}");
        };
        check(data, &q, &v, "first");
        check(data, &q, &v, "again");
        assert_eq!(com_jdot_qdot(m, data, &q, &v).unwrap().map(f64::to_bits), com_fresh, "{ctx}: CoM after a frame");
        check(data, &q, &v2, "another v");
        check(data, &q2, &v2, "another q");
        check(data, &q, &v, "back");
        rnea(m, data, &q, &v2, &a).unwrap();
        check(data, &q, &v, "after RNEA");
        // (A random tree's articulated inertia may be singular: the pass has written v either way.)
        let _ = aba(m, data, &q, &v2, &a);
        check(data, &q, &v, "after ABA");
        nonlinear_effects(m, data, &q, &v).unwrap();
        check(data, &q, &v, "after the nonlinear effects");
    });
}
