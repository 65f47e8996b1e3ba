//! Bezier desired outputs (eq. 45): rates against finite differences, end values equal to the
//! end coefficients, the Bernstein form, the hold past the end, re-anchoring (Appendix D) in
//! both modes, typed errors.

use exo_control::bezier::{BezierOutputs, Reanchor, MAX_BEZIER_DEGREE};
use exo_control::outputs::{DesiredOutputs, OutputError, OutputTerms, QuadraticTerm, VirtualConstraints, NQ};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// The Bernstein form, evaluated term by term as the pipeline does.
fn bernstein(coeffs: &[f64], s: f64) -> f64 {
    let m = coeffs.len() - 1;
    coeffs.iter().enumerate().map(|(k, a)| a * binomial(m, k) * s.powi(k as i32) * (1.0 - s).powi((m - k) as i32)).sum()
}

fn random_curve(rng: &mut ChaCha8Rng, degree: usize, ny: usize) -> (Vec<Vec<f64>>, f64, f64) {
    let rows = (0..ny).map(|_| (0..=degree).map(|_| rng.random_range(-1.0..1.0)).collect()).collect();
    (rows, rng.random_range(-1.0..3.0), rng.random_range(0.5..3.0))
}

#[test]
fn values_match_the_bernstein_form_and_the_end_coefficients() {
    let mut rng = ChaCha8Rng::seed_from_u64(45);
    for degree in 1..=MAX_BEZIER_DEGREE {
        let (rows, t0, dur) = random_curve(&mut rng, degree, 6);
        let bz = BezierOutputs::new(&rows, t0, dur).expect("curve");
        assert_eq!((bz.ny(), bz.degree()), (6, degree));
        let mut d = DesiredOutputs::new();
        bz.evaluate(t0, &mut d).unwrap();
        for (r, row) in rows.iter().enumerate() {
            assert_eq!(d.h()[r], row[0], "h_d(0) = alpha_0");
        }
        bz.evaluate_phase(1.0, &mut d).unwrap();
        for (r, row) in rows.iter().enumerate() {
            assert_eq!(d.h()[r], row[degree], "h_d(1) = alpha_M");
        }
        // By time, t_bez = 1 up to rounding.
        bz.evaluate(t0 + dur, &mut d).unwrap();
        for (r, row) in rows.iter().enumerate() {
            assert!((d.h()[r] - row[degree]).abs() < 1e-13, "h_d(t0 + T) = alpha_M");
        }
        for k in 0..=20 {
            let s = k as f64 / 20.0;
            bz.evaluate_phase(s, &mut d).unwrap();
            for (r, row) in rows.iter().enumerate() {
                assert!((d.h()[r] - bernstein(row, s)).abs() < 1e-14, "degree {degree}, s {s}");
            }
        }
    }
}

#[test]
fn rates_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(46);
    let h = 1e-6;
    for degree in 1..=MAX_BEZIER_DEGREE {
        let (rows, t0, dur) = random_curve(&mut rng, degree, 4);
        let bz = BezierOutputs::new(&rows, t0, dur).unwrap();
        let (mut d, mut p, mut m) = (DesiredOutputs::new(), DesiredOutputs::new(), DesiredOutputs::new());
        for k in 1..10 {
            let t = t0 + dur * k as f64 / 10.0;
            bz.evaluate(t, &mut d).unwrap();
            bz.evaluate(t + h, &mut p).unwrap();
            bz.evaluate(t - h, &mut m).unwrap();
            for r in 0..4 {
                let fd1 = (p.h()[r] - m.h()[r]) / (2.0 * h);
                let fd2 = (p.hdot()[r] - m.hdot()[r]) / (2.0 * h);
                let (a1, a2) = (d.hdot()[r], d.hddot()[r]);
                assert!((fd1 - a1).abs() <= 1e-7 * a1.abs().max(1.0), "degree {degree}: dh/dt {a1} vs {fd1}");
                assert!((fd2 - a2).abs() <= 1e-6 * a2.abs().max(1.0), "degree {degree}: d2h/dt2 {a2} vs {fd2}");
            }
        }
    }
}

#[test]
fn end_rates_are_the_hodograph_and_the_curve_holds_past_its_end() {
    // dh_d/dt(0) = M (alpha_1 - alpha_0) / T, d2h_d/dt2(0) = M (M-1) (alpha_2 - 2 alpha_1 + alpha_0) / T^2.
    let rows = [[0.1, 0.4, -0.2, 0.3, 0.5, 0.9]];
    let (t0, dur) = (1.5, 2.0);
    let bz = BezierOutputs::new(&rows, t0, dur).unwrap();
    let mut d = DesiredOutputs::new();
    bz.evaluate(t0, &mut d).unwrap();
    assert!((d.hdot()[0] - 5.0 * 0.3 / 2.0).abs() < 1e-15);
    assert!((d.hddot()[0] - 20.0 * (-0.2 - 0.8 + 0.1) / 4.0).abs() < 1e-14);
    bz.evaluate(t0 + dur, &mut d).unwrap();
    assert!((d.hdot()[0] - 5.0 * 0.4 / 2.0).abs() < 1e-14);
    // Past the end: hold alpha_M with zero rates; before the start: alpha_0, zero rates.
    for (t, value) in [(t0 + dur + 1e-9, 0.9), (t0 + 10.0, 0.9), (t0 - 0.1, 0.1)] {
        bz.evaluate(t, &mut d).unwrap();
        assert_eq!((d.h()[0], d.hdot()[0], d.hddot()[0]), (value, 0.0, 0.0), "t = {t}");
    }
    assert!((bz.phase(t0 + 0.95 * dur) - 0.95).abs() < 1e-15);
}

#[test]
fn reanchoring_matches_the_actual_state_or_keeps_the_rate() {
    let mut rng = ChaCha8Rng::seed_from_u64(47);
    for degree in 2..=MAX_BEZIER_DEGREE {
        let (rows, t0, dur) = random_curve(&mut rng, degree, 3);
        let mut bz = BezierOutputs::new(&rows, t0, dur).unwrap();
        let mut nominal = DesiredOutputs::new();
        bz.evaluate(t0, &mut nominal).unwrap();
        let h0: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let hdot: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let start = t0 + rng.random_range(-0.2..0.2); // the actual domain start
        let mut d = DesiredOutputs::new();

        bz.reanchor(start, &h0, &hdot, Reanchor::MatchState).unwrap();
        assert_eq!(bz.t_start(), start);
        bz.evaluate(start, &mut d).unwrap();
        for r in 0..3 {
            assert_eq!(d.h()[r], h0[r], "h_d(t0) = h0");
            assert!((d.hdot()[r] - hdot[r]).abs() < 1e-13, "dh_d/dt(t0) = J_h qdot");
            assert_eq!(bz.coefficients(r)[1], h0[r] + hdot[r] * dur / degree as f64);
            assert_eq!(&bz.coefficients(r)[2..], &rows[r][2..], "alpha_2.. kept");
        }
        bz.evaluate(start + dur, &mut d).unwrap();
        for (r, row) in rows.iter().enumerate() {
            assert!((d.h()[r] - row[degree]).abs() < 1e-13, "end kept");
        }

        // KeepRate: h_d(t0) = h0 with the nominal initial rate (the pipeline's bezier.reanchor).
        bz.reanchor(start, &h0, &hdot, Reanchor::KeepRate).unwrap();
        bz.evaluate(start, &mut d).unwrap();
        for r in 0..3 {
            assert_eq!(d.h()[r], h0[r]);
            assert!((d.hdot()[r] - nominal.hdot()[r]).abs() < 1e-13, "nominal rate kept");
            assert!((bz.coefficients(r)[1] - (rows[r][1] + h0[r] - rows[r][0])).abs() < 1e-15);
        }

        bz.reset();
        assert_eq!(bz.t_start(), t0);
        assert_eq!(bz.coefficients(0), rows[0].as_slice());
        assert_eq!(bz.nominal_coefficients(0), rows[0].as_slice());
    }
}

#[test]
fn reanchoring_on_evaluated_outputs_zeroes_the_tracking_error() {
    use exo_control::outputs::{TrackingError, TrackingGains};
    let mut row = [[0.0; NQ], [0.0; NQ]];
    row[0][4] = 1.0;
    row[1][9] = 0.5;
    row[1][15] = 0.5;
    let vc = VirtualConstraints::new(&row, &[QuadraticTerm { row: 1, i: 9, j: 9, coef: 0.2 }]).unwrap();
    let mut bz = BezierOutputs::new(&[[0.0, 0.1, 0.3, 0.2], [1.0, 0.9, 0.5, 0.2]], 0.0, 1.5).unwrap();
    let (mut q, mut v) = ([0.0; NQ], [0.0; NQ]);
    q[4] = 0.3;
    q[9] = 1.4;
    q[15] = 1.3;
    v[4] = -0.2;
    v[9] = 0.4;
    let mut terms = OutputTerms::new();
    vc.evaluate(&q, &v, &mut terms).unwrap();
    bz.reanchor_to(0.02, &terms, Reanchor::MatchState).unwrap();
    let mut d = DesiredOutputs::new();
    bz.evaluate(0.02, &mut d).unwrap();
    let mut err = TrackingError::new();
    err.update(&terms, &d, &TrackingGains::default()).unwrap();
    for r in 0..2 {
        assert_eq!(err.y()[r], 0.0);
        assert!(err.ydot()[r].abs() < 1e-15);
        assert!((err.command()[r] - d.hddot()[r]).abs() < 1e-12, "Y = d2h_d/dt2 at the re-anchored start");
    }
}

#[test]
fn bad_curves_and_arguments_give_typed_errors() {
    let ok = [[0.0, 1.0, 2.0]];
    let none: [[f64; 3]; 0] = [];
    assert!(matches!(BezierOutputs::new(&none, 0.0, 1.0), Err(OutputError::OutputCount { got: 0 })));
    assert!(matches!(BezierOutputs::new(&[[1.0]], 0.0, 1.0), Err(OutputError::BezierDegree { degree: 0, .. })));
    assert!(matches!(BezierOutputs::new(&[[0.0; 12]], 0.0, 1.0), Err(OutputError::BezierDegree { degree: 11, .. })));
    let ragged: [&[f64]; 2] = [&[0.0, 1.0, 2.0], &[0.0, 1.0]];
    assert!(matches!(BezierOutputs::new(&ragged, 0.0, 1.0), Err(OutputError::SizeMismatch { .. })));
    assert!(matches!(BezierOutputs::new(&[[0.0, f64::NAN]], 0.0, 1.0), Err(OutputError::NonFinite { .. })));
    for dur in [0.0, -1.0, f64::INFINITY, f64::NAN] {
        assert!(matches!(BezierOutputs::new(&ok, 0.0, dur), Err(OutputError::Duration { .. })));
    }
    let mut bz = BezierOutputs::new(&ok, 0.0, 1.0).unwrap();
    let mut d = DesiredOutputs::new();
    assert!(matches!(bz.evaluate(f64::NAN, &mut d), Err(OutputError::NonFinite { arg: "t", .. })));
    let e = bz.reanchor(0.0, &[0.0, 0.0], &[0.0], Reanchor::MatchState);
    assert!(matches!(e, Err(OutputError::OutputsDiffer { arg: "h0", expected: 1, got: 2 })));
    let e = bz.reanchor(0.0, &[0.0], &[f64::INFINITY], Reanchor::KeepRate);
    assert!(matches!(e, Err(OutputError::NonFinite { arg: "hdot", index: 0 })));
    assert_eq!(bz.coefficients(0), &ok[0], "a failed re-anchoring changes nothing");
    let mut linear = BezierOutputs::new(&[[0.0, 1.0]], 0.0, 1.0).unwrap();
    let e = linear.reanchor(0.0, &[0.0], &[0.0], Reanchor::MatchState);
    assert!(matches!(e, Err(OutputError::BezierDegree { degree: 1, min: 2, .. })));
    assert!(bz.coefficients(1).is_empty());
}

#[test]
fn the_reversed_sub_curve_retraces_the_way_up() {
    // The safe abort's way back: h_back(sigma) = h(s (1 - sigma)) over s T (at least the
    // minimum), the curve's start at its end.
    let mut rng = ChaCha8Rng::seed_from_u64(48);
    for degree in 1..=MAX_BEZIER_DEGREE {
        let (rows, t0, dur) = random_curve(&mut rng, degree, 6);
        let up = BezierOutputs::new(&rows, t0, dur).expect("curve");
        for s in [0.0, 0.3, 0.7, 1.0, 1.4] {
            let mut back = up.clone();
            let reached = f64::min(s, 1.0);
            let took = back.reverse_to_start(s, 0.2).expect("reverse");
            assert_eq!(took, (reached * dur).max(0.2), "degree {degree}, s {s}");
            let (mut a, mut b) = (DesiredOutputs::new(), DesiredOutputs::new());
            for k in 0..=10 {
                let sigma = k as f64 / 10.0;
                back.evaluate_phase(sigma, &mut a).unwrap();
                up.evaluate_phase(reached * (1.0 - sigma), &mut b).unwrap();
                for r in 0..6 {
                    assert!((a.h()[r] - b.h()[r]).abs() < 1e-12, "degree {degree}, s {s}, sigma {sigma}");
                }
            }
            back.evaluate_phase(1.0, &mut a).unwrap();
            for (r, row) in rows.iter().enumerate() {
                assert_eq!(a.h()[r], row[0], "the way back ends at the curve's start");
            }
        }
        let mut bad = up.clone();
        assert!(bad.reverse_to_start(f64::NAN, 0.2).is_err());
        assert!(bad.reverse_to_start(0.5, 0.0).is_err());
        assert_eq!(bad, up, "on error nothing changes");
    }
}
