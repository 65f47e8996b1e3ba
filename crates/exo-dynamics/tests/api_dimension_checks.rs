//! Bad input gives the specific typed error, never a panic: wrong lengths and shapes name the
//! argument and both lengths, unknown frames and joints their index, unphysical inertias and
//! singular forward dynamics the joint; and the model's accessors answer out-of-range
//! indices with `None`.

mod common;

use common::{random_a, random_q, random_tree, random_v, rng, TreeSpec};
use exo_dynamics::{
    aba, center_of_mass, com_jacobian, com_jdot_qdot, crba, forward_kinematics, frame_jacobian, frame_jdot_qdot,
    frame_placement, frame_velocity, gravity_torques, kinetic_energy, nonlinear_effects, point_jacobian,
    point_jdot_qdot, potential_energy, rnea, Data, DynError, FrameId, Inertia, Joint, JointKind, JointLimits,
    ModelBuilder, Se3,
};
use nalgebra::{DMatrix, Matrix3, Vector3};

fn size(arg: &'static str, expected: usize, got: usize) -> DynError {
    DynError::SizeMismatch { arg, expected, got }
}

#[test]
fn wrong_lengths_name_the_argument() {
    for floating in [false, true] {
        let mut r = rng(8000 + floating as u64);
        let tree = random_tree(&mut r, &TreeSpec::new(floating));
        let m = &tree.model;
        let n = m.nv();
        let mut data = Data::new(m);
        let d = &mut data;
        let (q, v, a) = (random_q(&mut r, m), random_v(&mut r, m), random_a(&mut r, m));
        let id = tree.frames[0];
        let p = Vector3::zeros();
        for bad in [n - 1, n + 1, 0] {
            let x = vec![0.1; bad];
            assert_eq!(forward_kinematics(m, d, &x), Err(size("q", n, bad)));
            assert_eq!(rnea(m, d, &x, &v, &a).unwrap_err(), size("q", n, bad));
            assert_eq!(rnea(m, d, &q, &x, &a).unwrap_err(), size("v", n, bad));
            assert_eq!(rnea(m, d, &q, &v, &x).unwrap_err(), size("a", n, bad));
            assert_eq!(nonlinear_effects(m, d, &x, &v).unwrap_err(), size("q", n, bad));
            assert_eq!(nonlinear_effects(m, d, &q, &x).unwrap_err(), size("v", n, bad));
            assert_eq!(gravity_torques(m, d, &x).unwrap_err(), size("q", n, bad));
            assert_eq!(crba(m, d, &x).unwrap_err(), size("q", n, bad));
            assert_eq!(aba(m, d, &x, &v, &a).unwrap_err(), size("q", n, bad));
            assert_eq!(aba(m, d, &q, &x, &a).unwrap_err(), size("v", n, bad));
            assert_eq!(aba(m, d, &q, &v, &x).unwrap_err(), size("tau", n, bad));
            assert_eq!(center_of_mass(m, d, &x).unwrap_err(), size("q", n, bad));
            assert_eq!(com_jdot_qdot(m, d, &x, &v).unwrap_err(), size("q", n, bad));
            assert_eq!(com_jdot_qdot(m, d, &q, &x).unwrap_err(), size("v", n, bad));
            assert_eq!(kinetic_energy(m, d, &x, &v).unwrap_err(), size("q", n, bad));
            assert_eq!(kinetic_energy(m, d, &q, &x).unwrap_err(), size("v", n, bad));
            assert_eq!(potential_energy(m, d, &x).unwrap_err(), size("q", n, bad));
            assert_eq!(frame_placement(m, d, &x, id).unwrap_err(), size("q", n, bad));
            assert_eq!(frame_velocity(m, d, &x, &v, id).unwrap_err(), size("q", n, bad));
            assert_eq!(frame_velocity(m, d, &q, &x, id).unwrap_err(), size("v", n, bad));
            assert_eq!(frame_jdot_qdot(m, d, &q, &x, id).unwrap_err(), size("v", n, bad));
            assert_eq!(point_jdot_qdot(m, d, &x, &v, id, &p).unwrap_err(), size("q", n, bad));
            let mut j6 = DMatrix::zeros(6, n);
            assert_eq!(frame_jacobian(m, d, &x, id, &mut j6.view_mut((0, 0), (6, n))), Err(size("q", n, bad)));
            let mut j3 = DMatrix::zeros(3, n);
            assert_eq!(point_jacobian(m, d, &x, id, &p, &mut j3.view_mut((0, 0), (3, n))), Err(size("q", n, bad)));
            assert_eq!(com_jacobian(m, d, &x, &mut j3.view_mut((0, 0), (3, n))), Err(size("q", n, bad)));
            // Wrongly shaped outputs.
            let mut w = DMatrix::zeros(6, bad);
            assert_eq!(
                frame_jacobian(m, d, &q, id, &mut w.view_mut((0, 0), (6, bad))),
                Err(size("out (columns)", n, bad))
            );
            let mut w = DMatrix::zeros(3, bad);
            assert_eq!(com_jacobian(m, d, &q, &mut w.view_mut((0, 0), (3, bad))), Err(size("out (columns)", n, bad)));
            assert_eq!(
                point_jacobian(m, d, &q, id, &p, &mut w.view_mut((0, 0), (3, bad))),
                Err(size("out (columns)", n, bad))
            );
        }
        let mut j3 = DMatrix::zeros(3, n);
        assert_eq!(frame_jacobian(m, d, &q, id, &mut j3.view_mut((0, 0), (3, n))), Err(size("out (rows)", 6, 3)));
        let mut j6 = DMatrix::zeros(6, n);
        assert_eq!(point_jacobian(m, d, &q, id, &p, &mut j6.view_mut((0, 0), (6, n))), Err(size("out (rows)", 3, 6)));
        assert_eq!(com_jacobian(m, d, &q, &mut j6.view_mut((0, 0), (6, n))), Err(size("out (rows)", 3, 6)));
        // After all these errors the workspace still gives the right answers.
        let want = rnea(m, &mut Data::new(m), &q, &v, &a).unwrap().clone();
        assert_eq!(rnea(m, d, &q, &v, &a).unwrap(), &want);
    }
}

#[test]
fn unknown_frames_are_errors() {
    let mut r = rng(8100);
    let tree = random_tree(&mut r, &TreeSpec::new(true));
    let m = &tree.model;
    let n = m.nv();
    let mut data = Data::new(m);
    let d = &mut data;
    let (q, v) = (random_q(&mut r, m), random_v(&mut r, m));
    let p = Vector3::zeros();
    for index in [m.frames().len(), m.frames().len() + 7, usize::MAX] {
        let bad = FrameId(index);
        let e = DynError::UnknownFrame { index };
        assert_eq!(m.frame(bad).unwrap_err(), e);
        assert_eq!(frame_placement(m, d, &q, bad).unwrap_err(), e);
        assert_eq!(frame_velocity(m, d, &q, &v, bad).unwrap_err(), e);
        assert_eq!(frame_jdot_qdot(m, d, &q, &v, bad).unwrap_err(), e);
        assert_eq!(point_jdot_qdot(m, d, &q, &v, bad, &p).unwrap_err(), e);
        let mut j6 = DMatrix::zeros(6, n);
        assert_eq!(frame_jacobian(m, d, &q, bad, &mut j6.view_mut((0, 0), (6, n))), Err(e));
        let mut j3 = DMatrix::zeros(3, n);
        assert_eq!(point_jacobian(m, d, &q, bad, &p, &mut j3.view_mut((0, 0), (3, n))), Err(e));
    }
    assert_eq!(m.frame_id("no such frame"), None);
    assert_eq!(m.frame_id("body_0"), Some(tree.body_frames[0]));
}

fn revolute_z() -> Joint {
    Joint::new(JointKind::Revolute, Vector3::z()).unwrap()
}

fn inertia() -> Inertia {
    Inertia::new(1.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.02)))
}

#[test]
fn builder_rejects_unknown_joints() {
    let mut b = ModelBuilder::new();
    let limits = JointLimits::default();
    assert_eq!(b.add_joint(1, "orphan", revolute_z(), Se3::IDENTITY, limits), Err(DynError::UnknownJoint { index: 1 }));
    assert_eq!(b.njoints(), 1, "a rejected joint is not added");
    let j = b.add_joint(0, "a", revolute_z(), Se3::IDENTITY, limits).unwrap();
    assert_eq!(j, 1);
    assert_eq!(b.add_inertia(5, &inertia()), Err(DynError::UnknownJoint { index: 5 }));
    assert_eq!(b.add_frame("f", 2, Se3::IDENTITY), Err(DynError::UnknownJoint { index: 2 }));
    // A floating base must come first.
    assert_eq!(b.floating_base(), Err(DynError::FloatingBaseNotFirst));
    let mut fresh = ModelBuilder::new();
    assert_eq!(fresh.floating_base(), Ok(6));
    assert_eq!(fresh.floating_base(), Err(DynError::FloatingBaseNotFirst), "a second floating base");
}

#[test]
fn builder_rejects_unphysical_inertias() {
    let mut b = ModelBuilder::new();
    let j = b.add_joint(0, "a", revolute_z(), Se3::IDENTITY, JointLimits::default()).unwrap();
    let bad = [
        Inertia::new(-1.0, Vector3::zeros(), Matrix3::identity() * 0.01),
        Inertia::new(f64::NAN, Vector3::zeros(), Matrix3::identity() * 0.01),
        Inertia::new(f64::INFINITY, Vector3::zeros(), Matrix3::identity() * 0.01),
        Inertia::new(1.0, Vector3::new(f64::NAN, 0.0, 0.0), Matrix3::identity() * 0.01),
        // Not symmetric.
        Inertia::new(1.0, Vector3::zeros(), Matrix3::new(0.1, 0.05, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.1)),
        // Symmetric, indefinite.
        Inertia::new(1.0, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(0.1, -0.1, 0.1))),
    ];
    for i in &bad {
        assert_eq!(b.add_inertia(j, i), Err(DynError::InvalidInertia { joint: j }), "{i:?}");
    }
    b.add_inertia(j, &inertia()).unwrap();
    let m = b.build();
    assert_eq!(m.total_mass(), 1.0, "rejected inertias add nothing");
    assert_eq!(m.inertia(j).unwrap(), &inertia());
}

#[test]
fn massless_leaf_makes_aba_singular() {
    let mut b = ModelBuilder::new();
    let a = b.add_joint(0, "a", revolute_z(), Se3::IDENTITY, JointLimits::default()).unwrap();
    b.add_inertia(a, &inertia()).unwrap();
    let placement = Se3::new(Matrix3::identity(), Vector3::new(0.3, 0.0, 0.0));
    let leaf = b.add_joint(a, "leaf", revolute_z(), placement, JointLimits::default()).unwrap();
    let m = b.build();
    let mut data = Data::new(&m);
    assert_eq!(
        aba(&m, &mut data, &[0.2, -0.1], &[0.0; 2], &[0.0; 2]).unwrap_err(),
        DynError::SingularInertia { joint: leaf }
    );
    // The other algorithms are defined (D is singular but exists).
    let d = crba(&m, &mut data, &[0.2, -0.1]).unwrap();
    assert_eq!(d[(1, 1)], 0.0);
}

#[test]
fn non_finite_inputs_name_the_argument_and_index() {
    let mut r = rng(8100);
    let tree = random_tree(&mut r, &TreeSpec::new(true));
    let m = &tree.model;
    let mut data = Data::new(m);
    let d = &mut data;
    let (q, v, a) = (random_q(&mut r, m), random_v(&mut r, m), random_a(&mut r, m));
    let id = tree.frames[0];
    for bad_value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let k = m.nv() / 2;
        let mut x = q.clone();
        x[k] = bad_value;
        let e = |arg| DynError::NonFinite { arg, index: k };
        assert_eq!(forward_kinematics(m, d, &x), Err(e("q")));
        assert_eq!(rnea(m, d, &x, &v, &a).unwrap_err(), e("q"));
        assert_eq!(rnea(m, d, &q, &x, &a).unwrap_err(), e("v"));
        assert_eq!(rnea(m, d, &q, &v, &x).unwrap_err(), e("a"));
        assert_eq!(aba(m, d, &q, &v, &x).unwrap_err(), e("tau"));
        assert_eq!(crba(m, d, &x).unwrap_err(), e("q"));
        assert_eq!(frame_jdot_qdot(m, d, &q, &x, id).unwrap_err(), e("v"));
        assert_eq!(kinetic_energy(m, d, &q, &x).unwrap_err(), e("v"));
    }
}

#[test]
fn massless_model_has_no_center_of_mass() {
    let mut b = ModelBuilder::new();
    b.add_joint(0, "a", revolute_z(), Se3::IDENTITY, JointLimits::default()).unwrap();
    let m = b.build();
    let mut data = Data::new(&m);
    assert_eq!(center_of_mass(&m, &mut data, &[0.1]).unwrap_err(), DynError::Massless);
    assert_eq!(potential_energy(&m, &mut data, &[0.1]), Ok(0.0), "no mass, no energy");
    assert_eq!(com_jdot_qdot(&m, &mut data, &[0.1], &[0.2]).unwrap_err(), DynError::Massless);
    let mut j = DMatrix::zeros(3, 1);
    assert_eq!(com_jacobian(&m, &mut data, &[0.1], &mut j.view_mut((0, 0), (3, 1))).unwrap_err(), DynError::Massless);
}

#[test]
fn data_of_another_model_is_rejected() {
    let mut r = rng(8200);
    let (a, b) = (random_tree(&mut r, &TreeSpec::new(true)).model, random_tree(&mut r, &TreeSpec::new(true)).model);
    let mut data_a = Data::new(&a);
    let (q, v) = (random_q(&mut r, &b), random_v(&mut r, &b));
    assert_eq!(forward_kinematics(&b, &mut data_a, &q), Err(DynError::DataMismatch));
    assert_eq!(rnea(&b, &mut data_a, &q, &v, &v).unwrap_err(), DynError::DataMismatch);
    assert_eq!(aba(&b, &mut data_a, &q, &v, &v).unwrap_err(), DynError::DataMismatch);
    assert_eq!(crba(&b, &mut data_a, &q).unwrap_err(), DynError::DataMismatch);
    assert_eq!(kinetic_energy(&b, &mut data_a, &q, &v).unwrap_err(), DynError::DataMismatch);
    // A clone of a model is the same model.
    let a2 = a.clone();
    assert!(crba(&a2, &mut data_a, &random_q(&mut r, &a)).is_ok());
}

#[test]
fn euler_singularity_is_an_error_in_aba() {
    let mut r = rng(8300);
    let tree = random_tree(&mut r, &TreeSpec::new(true));
    let m = &tree.model;
    let mut data = Data::new(m);
    let mut q = random_q(&mut r, m);
    q[4] = std::f64::consts::FRAC_PI_2;
    let v = random_v(&mut r, m);
    let tau = vec![0.0; m.nv()];
    assert!(matches!(aba(m, &mut data, &q, &v, &tau), Err(DynError::SingularInertia { .. })));
}

#[test]
fn accessors_answer_out_of_range_with_none() {
    let mut r = rng(8200);
    let tree = random_tree(&mut r, &TreeSpec::new(false));
    let m = &tree.model;
    let n = m.njoints();
    assert_eq!(m.nq(), n - 1);
    assert!(m.joint(0).is_none(), "the universe is not a joint");
    assert!(m.joint(n).is_none());
    assert!(m.parent(0).is_none());
    assert!(m.parent(n).is_none());
    assert!(m.placement(n).is_none());
    assert!(m.inertia(n).is_none());
    assert!(m.limits(n - 1).is_none());
    assert!(m.limits(n - 2).is_some());
    assert_eq!(m.joint_names().len(), n - 1);
    for (k, name) in m.joint_names().enumerate() {
        assert_eq!(m.joint_index(name), Some(k));
    }
    assert_eq!(m.joint_index("universe"), None);
}

#[test]
fn error_messages_name_what_is_wrong() {
    let msg = size("tau", 18, 17).to_string();
    assert!(msg.contains("`tau`") && msg.contains("18") && msg.contains("17"), "{msg}");
    let msg = DynError::UnknownFrame { index: 42 }.to_string();
    assert!(msg.contains("frame") && msg.contains("42"), "{msg}");
    let msg = DynError::UnknownJoint { index: 9 }.to_string();
    assert!(msg.contains("joint") && msg.contains('9'), "{msg}");
    let msg = DynError::InvalidInertia { joint: 3 }.to_string();
    assert!(msg.contains("joint 3"), "{msg}");
    let msg = DynError::SingularInertia { joint: 4 }.to_string();
    assert!(msg.contains("joint 4"), "{msg}");
    let msg = DynError::ZeroAxis { joint: 5 }.to_string();
    assert!(msg.contains("joint 5"), "{msg}");
}
