//! The per-tick path of the outputs layer allocates nothing: evaluating virtual constraints and
//! the CoM-based fixed sets on the nominal model, the Bezier h_d(t), the tracking error, and a
//! re-anchoring, and their error paths.
//!
//! Counted by the shared counting allocator of tests/common (per thread).

use std::path::Path;

use exo_control::bezier::{BezierOutputs, Reanchor};
use exo_control::exo_dynamics::urdf::Base;
use exo_control::exo_dynamics::{Data, Model};
use exo_control::outputs::{
    DesiredOutputs, OutputSet, OutputTerms, QuadraticTerm, TrackingError, TrackingGains, VirtualConstraints, NQ,
};

mod common;
use common::allocations;

#[test]
fn a_tick_of_the_outputs_layer_allocates_nothing() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/urdf/exo_nominal.urdf");
    let model = Model::from_urdf_file(urdf, Base::Floating).expect("nominal model");
    let mut data = Data::new(&model);
    let mut rows = [[0.0; NQ]; 6];
    for (r, row) in rows.iter_mut().enumerate() {
        row[4 + 2 * r] = 1.0;
        row[9] = 0.1 * r as f64;
    }
    let quad = [QuadraticTerm { row: 2, i: 9, j: 15, coef: 0.3 }, QuadraticTerm { row: 5, i: 4, j: 4, coef: -0.2 }];
    let sets = [
        OutputSet::from(VirtualConstraints::new(&rows, &quad).unwrap()),
        OutputSet::SetPoint,
        OutputSet::Literature1,
        OutputSet::Literature2,
    ];
    let coeffs: Vec<Vec<f64>> = (0..6).map(|r| (0..7).map(|k| 0.1 * (r + k) as f64).collect()).collect();
    let mut bz = BezierOutputs::new(&coeffs, 1.5, 2.0).unwrap();
    let gains = TrackingGains::default();
    let (mut terms, mut desired, mut err) = (OutputTerms::new(), DesiredOutputs::new(), TrackingError::new());
    let mut q = [0.0; NQ];
    let qdot = [0.1; NQ];
    q[2] = 0.9;
    q[9] = 1.2;
    q[15] = 1.1;
    assert!(allocations(|| vec![1u8; 16]) >= 1, "the counter counts");
    // Warm up once (lazy statics, if any, are not per tick).
    sets[1].evaluate(&model, &mut data, &q, &qdot, &mut terms).unwrap();

    let n = allocations(|| {
        for tick in 0..2000 {
            let t = 1.5 + 0.001 * tick as f64;
            for set in &sets {
                set.evaluate(&model, &mut data, &q, &qdot, &mut terms).unwrap();
                bz.evaluate(t, &mut desired).unwrap();
                err.update(&terms, &desired, &gains).unwrap();
            }
            if tick % 500 == 0 {
                bz.reanchor_to(t, &terms, Reanchor::MatchState).unwrap();
                bz.reanchor_to(t, &terms, Reanchor::KeepRate).unwrap();
            }
            // Error paths too.
            let mut bad = q;
            bad[3] = f64::NAN;
            assert!(sets[1].evaluate(&model, &mut data, &bad, &qdot, &mut terms).is_err());
            assert!(bz.evaluate(f64::INFINITY, &mut desired).is_err());
            assert!(desired.set_constant(&[0.0; 7]).is_err());
        }
        err.command()[0]
    });
    assert_eq!(n, 0, "the outputs layer allocated {n} times over 2000 ticks");
}
