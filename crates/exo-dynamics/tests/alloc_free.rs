//! After `Model` and `Data` are built, no public algorithm allocates, on its success path or
//! on its error paths (wrong lengths, unknown frame, singular inertia); and what building the
//! exo's `Model` (from its firmware image) and a `Data` holds: the one-time arena firmware
//! gives them.
//!
//! A counting global allocator wraps `System`; the count is per thread (a `const`
//! thread-local `Cell`, which needs no allocation or destructor), so the test harness and
//! tests running on other threads cannot disturb a measurement.

mod common;

use common::{random_a, random_q, random_tree, random_v, rng, TreeSpec};
use exo_dynamics::{
    aba, center_of_mass, com_jacobian, com_jdot_qdot, crba, forward_kinematics, frame_jacobian, frame_jdot_qdot,
    frame_placement, frame_velocity, gravity_torques, kinetic_energy, nonlinear_effects, point_jacobian,
    point_jdot_qdot, potential_energy, rnea, Data, DynError, FrameId, Inertia, Joint, JointKind, JointLimits,
    ModelBuilder, Se3,
};
use nalgebra::{DMatrix, Vector3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
    /// Bytes live (allocated and not freed) on this thread.
    static LIVE: Cell<isize> = const { Cell::new(0) };
}

fn bump(grow: isize) {
    // `try_with`: never panic inside the allocator, even during thread teardown.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
    let _ = LIVE.try_with(|c| c.set(c.get() + grow));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump(layout.size() as isize);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump(new_size as isize - layout.size() as isize);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        let _ = LIVE.try_with(|c| c.set(c.get() - layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// `f`'s result and the bytes it leaves live on this thread (its result's included).
fn kept<R>(f: impl FnOnce() -> R) -> (R, isize) {
    let before = LIVE.with(Cell::get);
    let r = f();
    (r, LIVE.with(Cell::get) - before)
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The number of allocations this thread makes while running `f`.
fn allocations<R>(f: impl FnOnce() -> R) -> usize {
    let before = ALLOCS.with(Cell::get);
    black_box(f());
    ALLOCS.with(Cell::get) - before
}

#[test]
fn the_counter_sees_allocations() {
    // The instrument works: a Vec allocates once, a Box once, arithmetic not at all.
    assert_eq!(allocations(|| vec![1.0_f64; 16]), 1);
    assert_eq!(allocations(|| Box::new(3_u64)), 1);
    assert_eq!(allocations(|| black_box(2.0_f64).sqrt()), 0);
}

/// What the exo's model and one workspace keep on the heap: the arena a firmware's init gives
/// exo-dynamics (lib.rs, "Allocation"). Decoding from the firmware image is the firmware's
/// path; the bound fails a change that grows them.
#[test]
fn the_exo_models_one_time_arena() {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/urdf/exo_nominal.urdf");
    let model = exo_dynamics::Model::from_urdf_file(urdf, exo_dynamics::urdf::Base::Floating).expect("model");
    let image = exo_dynamics::model_image::encode(&model);
    let ((decoded, used), model_bytes) = kept(|| exo_dynamics::model_image::decode(&image).expect("decode"));
    assert_eq!(used, image.len());
    let (data, data_bytes) = kept(|| Data::new(&decoded));
    println!(
        "exo model: {} joints, {} frames; image {} bytes; Model keeps {model_bytes} bytes, Data {data_bytes}",
        decoded.njoints(),
        decoded.frames().len(),
        image.len()
    );
    black_box(data);
    assert!(model_bytes > 0 && model_bytes < 21_000, "Model: {model_bytes} bytes");
    assert!(data_bytes > 0 && data_bytes < 22_000, "Data: {data_bytes} bytes");
}

#[test]
fn every_algorithm_is_allocation_free() {
    for seed in 0..10 {
        let mut r = rng(7000 + seed);
        let tree = random_tree(&mut r, &TreeSpec::new(true));
        let m = &tree.model;
        let nv = m.nv();
        let mut data = Data::new(m);
        let mut j6 = DMatrix::zeros(6, nv);
        let mut j3 = DMatrix::zeros(3, nv);
        let ids: Vec<FrameId> = tree.all_frames().collect();
        let point = Vector3::new(0.1, -0.2, 0.3);
        for s in 0..4 {
            let (q, v, a) = (random_q(&mut r, m), random_v(&mut r, m), random_a(&mut r, m));
            let d = &mut data;
            let ctx = format!("seed {seed}, state {s}");
            let check = |name: &str, n: usize| assert_eq!(n, 0, "{ctx}: {name} allocated {n} times");
            check("forward_kinematics", allocations(|| forward_kinematics(m, d, &q).unwrap()));
            check("rnea", allocations(|| rnea(m, d, &q, &v, &a).unwrap()[0]));
            check("nonlinear_effects", allocations(|| nonlinear_effects(m, d, &q, &v).unwrap()[0]));
            check("gravity_torques", allocations(|| gravity_torques(m, d, &q).unwrap()[0]));
            check("crba", allocations(|| crba(m, d, &q).unwrap()[(0, 0)]));
            check("aba", allocations(|| aba(m, d, &q, &v, &a).unwrap()[0]));
            check("center_of_mass", allocations(|| center_of_mass(m, d, &q).unwrap()));
            check("com_jacobian", allocations(|| com_jacobian(m, d, &q, &mut j3.view_mut((0, 0), (3, nv))).unwrap()));
            check("com_jdot_qdot", allocations(|| com_jdot_qdot(m, d, &q, &v).unwrap()));
            check("kinetic_energy", allocations(|| kinetic_energy(m, d, &q, &v).unwrap()));
            check("potential_energy", allocations(|| potential_energy(m, d, &q).unwrap()));
            for &id in &ids {
                check("frame_placement", allocations(|| frame_placement(m, d, &q, id).unwrap()));
                check("frame_velocity", allocations(|| frame_velocity(m, d, &q, &v, id).unwrap()));
                check(
                    "frame_jacobian",
                    allocations(|| frame_jacobian(m, d, &q, id, &mut j6.view_mut((0, 0), (6, nv))).unwrap()),
                );
                check(
                    "point_jacobian",
                    allocations(|| point_jacobian(m, d, &q, id, &point, &mut j3.view_mut((0, 0), (3, nv))).unwrap()),
                );
                check("frame_jdot_qdot", allocations(|| frame_jdot_qdot(m, d, &q, &v, id).unwrap()));
                check("point_jdot_qdot", allocations(|| point_jdot_qdot(m, d, &q, &v, id, &point).unwrap()));
            }
            // Accessors of the results.
            check("Data results", allocations(|| d.tau()[0] + d.mass_matrix()[(0, 0)] + d.ddq()[0]));
        }
    }
}

#[test]
fn error_paths_are_allocation_free() {
    let mut r = rng(7100);
    let tree = random_tree(&mut r, &TreeSpec::new(true));
    let m = &tree.model;
    let nv = m.nv();
    let mut data = Data::new(m);
    let d = &mut data;
    let (q, v, a) = (random_q(&mut r, m), random_v(&mut r, m), random_a(&mut r, m));
    let short = vec![0.0; nv - 1];
    let id = tree.frames[0];
    let bad_frame = FrameId(m.frames().len());
    let mut j6 = DMatrix::zeros(6, nv);
    let mut j3 = DMatrix::zeros(3, nv);
    let mut j_wide = DMatrix::zeros(6, nv + 1);
    let point = Vector3::zeros();
    let check = |name: &str, f: &mut dyn FnMut() -> bool| {
        let mut is_err = false;
        let n = allocations(|| is_err = f());
        assert!(is_err, "{name}: expected an error");
        assert_eq!(n, 0, "{name}: error path allocated {n} times");
    };
    check("forward_kinematics q", &mut || forward_kinematics(m, d, &short).is_err());
    check("rnea q", &mut || rnea(m, d, &short, &v, &a).is_err());
    check("rnea v", &mut || rnea(m, d, &q, &short, &a).is_err());
    check("rnea a", &mut || rnea(m, d, &q, &v, &short).is_err());
    check("nonlinear_effects v", &mut || nonlinear_effects(m, d, &q, &short).is_err());
    check("gravity_torques q", &mut || gravity_torques(m, d, &short).is_err());
    check("crba q", &mut || crba(m, d, &short).is_err());
    check("aba tau", &mut || aba(m, d, &q, &v, &short).is_err());
    check("aba q", &mut || aba(m, d, &short, &v, &a).is_err());
    check("center_of_mass q", &mut || center_of_mass(m, d, &short).is_err());
    check("com_jacobian out", &mut || com_jacobian(m, d, &q, &mut j6.view_mut((0, 0), (6, nv))).is_err());
    check("com_jdot_qdot v", &mut || com_jdot_qdot(m, d, &q, &short).is_err());
    check("kinetic_energy v", &mut || kinetic_energy(m, d, &q, &short).is_err());
    check("potential_energy q", &mut || potential_energy(m, d, &short).is_err());
    check("frame_placement frame", &mut || frame_placement(m, d, &q, bad_frame).is_err());
    check("frame_velocity v", &mut || frame_velocity(m, d, &q, &short, id).is_err());
    check("frame_jacobian frame", &mut || {
        frame_jacobian(m, d, &q, bad_frame, &mut j6.view_mut((0, 0), (6, nv))).is_err()
    });
    check("frame_jacobian out", &mut || {
        frame_jacobian(m, d, &q, id, &mut j_wide.view_mut((0, 0), (6, nv + 1))).is_err()
    });
    check("point_jacobian out", &mut || {
        point_jacobian(m, d, &q, id, &point, &mut j6.view_mut((0, 0), (6, nv))).is_err()
    });
    check("point_jacobian frame", &mut || {
        point_jacobian(m, d, &q, bad_frame, &point, &mut j3.view_mut((0, 0), (3, nv))).is_err()
    });
    check("frame_jdot_qdot frame", &mut || frame_jdot_qdot(m, d, &q, &v, bad_frame).is_err());
    check("point_jdot_qdot q", &mut || point_jdot_qdot(m, d, &short, &v, id, &point).is_err());
}

#[test]
fn singular_inertia_error_is_allocation_free() {
    // A massless leaf makes ABA's articulated inertia zero along its axis.
    let mut b = ModelBuilder::new();
    let j1 = b.add_joint(
        0,
        "a",
        Joint::new(JointKind::Revolute, Vector3::z()).unwrap(),
        Se3::IDENTITY,
        JointLimits::default(),
    );
    let j1 = j1.unwrap();
    b.add_inertia(j1, &Inertia::new(1.0, Vector3::new(0.3, 0.0, 0.0), nalgebra::Matrix3::identity() * 0.01)).unwrap();
    let leaf = b.add_joint(
        j1,
        "b",
        Joint::new(JointKind::Prismatic, Vector3::x()).unwrap(),
        Se3::IDENTITY,
        JointLimits::default(),
    );
    let leaf = leaf.unwrap();
    let m = b.build();
    let mut data = Data::new(&m);
    let mut result = Ok(());
    let n = allocations(|| result = aba(&m, &mut data, &[0.1, 0.2], &[0.0, 0.0], &[0.0, 0.0]).map(|_| ()));
    assert_eq!(result, Err(DynError::SingularInertia { joint: leaf }));
    assert_eq!(n, 0, "SingularInertia path allocated {n} times");
}
