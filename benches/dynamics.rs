//! Dynamics algorithms on the nominal 18-DoF model (criterion).
//!
//! Fixture as Pinocchio's benchmark: the model, its Data and 256 random states are built
//! once; each iteration takes the next state, so the forward-kinematics cache never hits.
//! `EXO_BENCH_URDF=path` benchmarks another floating-base URDF.
//! `scripts/bench-pinocchio` runs this and Pinocchio's C++ on the same URDF and prints the
//! ratios; the figures are in benches/README.md.

use criterion::{criterion_group, criterion_main, Criterion};
use exo_dynamics::urdf::Base;
use exo_dynamics::{Data, Model};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use std::hint::black_box;

const STATES: usize = 256;

struct Fixture {
    model: Model,
    data: Data,
    q: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
}

fn fixture() -> Fixture {
    // EXO_BENCH_URDF (set by scripts/bench-pinocchio --urdf) picks another model.
    let path = std::env::var("EXO_BENCH_URDF")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/assets/urdf/exo_nominal.urdf").to_string());
    let model = Model::from_urdf_file(&path, Base::Floating).expect("benchmark URDF loads");
    let data = Data::new(&model);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut draw = |scale: f64| -> Vec<Vec<f64>> {
        (0..STATES).map(|_| (0..model.nv()).map(|_| rng.random_range(-scale..scale)).collect()).collect()
    };
    let (q, v, a) = (draw(1.0), draw(2.0), draw(5.0));
    Fixture { model, data, q, v, a }
}

fn bench(c: &mut Criterion) {
    let mut f = fixture();
    let mut g = c.benchmark_group("dynamics");
    let nv = f.model.nv();
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) % STATES;
        k
    };
    g.bench_function("forward_kinematics", |b| {
        b.iter(|| exo_dynamics::forward_kinematics(&f.model, &mut f.data, black_box(&f.q[next()])).map(|_| ()))
    });
    g.bench_function("crba", |b| {
        b.iter(|| exo_dynamics::crba(&f.model, &mut f.data, black_box(&f.q[next()])).map(|m| m[(0, 0)]))
    });
    g.bench_function("crba_cached_kinematics", |b| {
        b.iter(|| exo_dynamics::crba(&f.model, &mut f.data, black_box(&f.q[0])).map(|m| m[(0, 0)]))
    });
    g.bench_function("rnea", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::rnea(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i], &f.a[i]).map(|t| t[0])
        })
    });
    g.bench_function("nonlinear_effects", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::nonlinear_effects(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i]).map(|t| t[0])
        })
    });
    g.bench_function("aba", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::aba(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i], &f.a[i]).map(|t| t[0])
        })
    });
    let sole = f.model.frame_id("l_sole").expect("l_sole frame");
    let mut jac = DMatrix::zeros(6, nv);
    g.bench_function("frame_jacobian", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::frame_jacobian(
                &f.model,
                &mut f.data,
                black_box(&f.q[i]),
                sole,
                &mut jac.view_mut((0, 0), (6, nv)),
            )
        })
    });
    g.bench_function("frame_jdot_qdot", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::frame_jdot_qdot(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i], sole)
        })
    });
    g.bench_function("gravity_torques", |b| {
        b.iter(|| exo_dynamics::gravity_torques(&f.model, &mut f.data, black_box(&f.q[next()])).map(|t| t[0]))
    });
    g.bench_function("frame_placement", |b| {
        b.iter(|| exo_dynamics::frame_placement(&f.model, &mut f.data, black_box(&f.q[next()]), sole))
    });
    g.bench_function("frame_velocity", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::frame_velocity(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i], sole)
        })
    });
    let point = nalgebra::Vector3::new(0.1, 0.05, 0.0);
    let mut jp = DMatrix::zeros(3, nv);
    g.bench_function("point_jacobian", |b| {
        b.iter(|| {
            let i = next();
            let out = &mut jp.view_mut((0, 0), (3, nv));
            exo_dynamics::point_jacobian(&f.model, &mut f.data, black_box(&f.q[i]), sole, &point, out)
        })
    });
    g.bench_function("point_jdot_qdot", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::point_jdot_qdot(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i], sole, &point)
        })
    });
    g.bench_function("center_of_mass", |b| {
        b.iter(|| exo_dynamics::center_of_mass(&f.model, &mut f.data, black_box(&f.q[next()])))
    });
    g.bench_function("com_jdot_qdot", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::com_jdot_qdot(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i])
        })
    });
    g.bench_function("kinetic_energy", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::kinetic_energy(&f.model, &mut f.data, black_box(&f.q[i]), &f.v[i])
        })
    });
    g.bench_function("potential_energy", |b| {
        b.iter(|| exo_dynamics::potential_energy(&f.model, &mut f.data, black_box(&f.q[next()])))
    });
    let mut jcom = DMatrix::zeros(3, nv);
    g.bench_function("com_jacobian", |b| {
        b.iter(|| {
            let i = next();
            exo_dynamics::com_jacobian(&f.model, &mut f.data, black_box(&f.q[i]), &mut jcom.view_mut((0, 0), (3, nv)))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
