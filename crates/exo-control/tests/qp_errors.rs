//! Bad input gets a typed error naming what is wrong, never a panic, and leaves a built
//! solver's data as they were.
#![cfg(feature = "std")]

use exo_control::qp::{PatternDefect, Qp, QpData, QpError, QpPattern, QpSettings};

/// min 1/2 |x|^2 - x0 - x1 s.t. x0 + x1 = 1, x0 <= 0.2: x = [0.2, 0.8].
fn pattern() -> QpPattern {
    QpPattern::new(2, 1, 1).with_p_diagonal().with_a_eq([(0, 0), (0, 1)]).with_a_in([(0, 0)])
}

const P: [f64; 2] = [1.0, 1.0];
const Q: [f64; 2] = [-1.0, -1.0];
const A_EQ: [f64; 2] = [1.0, 1.0];

fn data() -> QpData<'static> {
    QpData { p: &P, q: &Q, a_eq: &A_EQ, b_eq: &[1.0], a_in: &[1.0], b_in: &[0.2] }
}

fn built() -> Qp {
    Qp::new(&pattern(), &data(), &QpSettings::default()).unwrap()
}

fn assert_original_solution(qp: &mut Qp) {
    let x = qp.solve().unwrap().x;
    assert!((x[0] - 0.2).abs() < 1e-6 && (x[1] - 0.8).abs() < 1e-6, "{x:?}");
}

#[test]
fn wrong_lengths_name_the_slice() {
    let mut qp = built();
    let long = [1.0; 3];
    let cases: [(QpData, &str, usize, usize); 6] = [
        (QpData { p: &long, ..data() }, "p", 2, 3),
        (QpData { q: &long[..1], ..data() }, "q", 2, 1),
        (QpData { a_eq: &long, ..data() }, "a_eq", 2, 3),
        (QpData { b_eq: &[], ..data() }, "b_eq", 1, 0),
        (QpData { a_in: &long[..2], ..data() }, "a_in", 1, 2),
        (QpData { b_in: &long, ..data() }, "b_in", 1, 3),
    ];
    for (d, arg, expected, got) in cases {
        assert_eq!(qp.update(&d), Err(QpError::SizeMismatch { arg, expected, got }));
        assert_eq!(
            Qp::new(&pattern(), &d, &QpSettings::default()).unwrap_err(),
            QpError::SizeMismatch { arg, expected, got }
        );
    }
    assert_eq!(qp.set_p(&long), Err(QpError::SizeMismatch { arg: "p", expected: 2, got: 3 }));
    assert_eq!(qp.set_q(&[]), Err(QpError::SizeMismatch { arg: "q", expected: 2, got: 0 }));
    assert_eq!(qp.set_a_eq(&long), Err(QpError::SizeMismatch { arg: "a_eq", expected: 2, got: 3 }));
    assert_eq!(qp.set_b_eq(&long), Err(QpError::SizeMismatch { arg: "b_eq", expected: 1, got: 3 }));
    assert_eq!(qp.set_a_in(&[]), Err(QpError::SizeMismatch { arg: "a_in", expected: 1, got: 0 }));
    assert_eq!(qp.set_b_in(&long), Err(QpError::SizeMismatch { arg: "b_in", expected: 1, got: 3 }));
    assert_original_solution(&mut qp);
}

#[test]
fn nan_and_infinity_are_refused_where_they_are() {
    let mut qp = built();
    let e = qp.update(&QpData { a_eq: &[1.0, f64::NAN], ..data() }).unwrap_err();
    assert!(matches!(e, QpError::NonFinite { arg: "a_eq", index: 1, value } if value.is_nan()), "{e:?}");
    assert_eq!(
        qp.update(&QpData { b_in: &[f64::INFINITY], ..data() }),
        Err(QpError::NonFinite { arg: "b_in", index: 0, value: f64::INFINITY })
    );
    assert_eq!(
        qp.set_q(&[0.0, f64::NEG_INFINITY]),
        Err(QpError::NonFinite { arg: "q", index: 1, value: f64::NEG_INFINITY })
    );
    assert!(matches!(qp.set_p(&[f64::NAN, 1.0]), Err(QpError::NonFinite { arg: "p", index: 0, .. })));
    assert!(matches!(qp.set_b_eq(&[f64::NAN]), Err(QpError::NonFinite { arg: "b_eq", index: 0, .. })));
    assert!(matches!(qp.set_a_in(&[f64::NAN]), Err(QpError::NonFinite { arg: "a_in", index: 0, .. })));
    assert!(matches!(
        Qp::new(&pattern(), &QpData { q: &[f64::NAN, 0.0], ..data() }, &QpSettings::default()),
        Err(QpError::NonFinite { arg: "q", index: 0, .. })
    ));
    assert_original_solution(&mut qp);
}

#[test]
fn an_update_with_one_bad_slice_writes_none() {
    // p and q are fine, b_in is not: nothing changes, not even p and q.
    let mut qp = built();
    let e = qp.update(&QpData { p: &[5.0, 5.0], q: &[3.0, 3.0], b_in: &[f64::NAN], ..data() });
    assert!(e.is_err());
    assert_original_solution(&mut qp);
}

#[test]
fn bad_patterns_name_the_entry() {
    let d = data();
    let s = QpSettings::default();
    let cases = [
        (pattern().with_p([(0, 0), (1, 0)]), "P", 1, (1, 0), PatternDefect::BelowDiagonal),
        (pattern().with_p([(0, 0), (0, 2)]), "P", 1, (0, 2), PatternDefect::OutOfRange),
        (pattern().with_p([(1, 1), (1, 1)]), "P", 1, (1, 1), PatternDefect::Duplicate),
        (pattern().with_a_eq([(0, 0), (1, 1)]), "A_eq", 1, (1, 1), PatternDefect::OutOfRange),
        (pattern().with_a_eq([(0, 1), (0, 1)]), "A_eq", 1, (0, 1), PatternDefect::Duplicate),
        (pattern().with_a_in([(0, 2)]), "A_in", 0, (0, 2), PatternDefect::OutOfRange),
    ];
    for (pat, matrix, index, (row, col), defect) in cases {
        let p_len = pat.nnz_p();
        let p = vec![1.0; p_len];
        let e = Qp::new(&pat, &QpData { p: &p, ..d }, &s).unwrap_err();
        assert_eq!(e, QpError::BadPattern { matrix, index, row, col, defect });
    }
    assert_eq!(Qp::new(&QpPattern::new(0, 0, 0), &d, &s).unwrap_err(), QpError::NoVariables);
}

#[test]
fn bad_settings_name_the_field() {
    let cases = [
        (QpSettings { max_iter: 0, ..QpSettings::default() }, "max_iter"),
        (QpSettings { time_limit: 0.0, ..QpSettings::default() }, "time_limit"),
        (QpSettings { time_limit: f64::NAN, ..QpSettings::default() }, "time_limit"),
        (QpSettings { tol_gap_abs: -1e-6, ..QpSettings::default() }, "tol_gap_abs"),
        (QpSettings { tol_feas: f64::NAN, ..QpSettings::default() }, "tol_feas"),
        (QpSettings { tol_infeas_rel: f64::INFINITY, ..QpSettings::default() }, "tol_infeas_rel"),
    ];
    for (s, field) in cases {
        assert_eq!(Qp::new(&pattern(), &data(), &s).unwrap_err(), QpError::BadSetting { field });
    }
    assert_eq!(QpSettings::default().validate(), Ok(()));
    assert_eq!(QpSettings::clarabel_defaults().validate(), Ok(()));
}

#[test]
fn errors_display_what_is_wrong() {
    let e = QpError::SizeMismatch { arg: "a_in", expected: 150, got: 149 };
    assert_eq!(e.to_string(), "a_in: expected 150 values, got 149");
    let e = QpError::BadPattern { matrix: "P", index: 3, row: 2, col: 1, defect: PatternDefect::BelowDiagonal };
    assert_eq!(e.to_string(), "pattern of P: entry 3 at (2, 1): BelowDiagonal");
}

#[test]
fn a_qp_without_constraints_or_with_zero_values_in_its_pattern_solves() {
    // No rows at all: x = -q / p.
    let pat = QpPattern::new(2, 0, 0).with_p_diagonal();
    let d = QpData { p: &[2.0, 4.0], q: &[-2.0, 2.0], a_eq: &[], b_eq: &[], a_in: &[], b_in: &[] };
    let mut qp = Qp::new(&pat, &d, &QpSettings::default()).unwrap();
    let x = qp.solve().unwrap().x.to_vec();
    assert!((x[0] - 1.0).abs() < 1e-6 && (x[1] + 0.5).abs() < 1e-6, "{x:?}");
    // A pattern entry whose value is zero at setup stays in the pattern and takes a value later.
    let mut qp = Qp::new(&pattern(), &QpData { a_in: &[0.0], b_in: &[1.0], ..data() }, &QpSettings::default()).unwrap();
    let x = qp.solve().unwrap().x.to_vec();
    assert!((x[0] - 0.5).abs() < 1e-6, "{x:?}");
    qp.set_a_in(&[1.0]).unwrap();
    qp.set_b_in(&[0.2]).unwrap();
    assert_original_solution(&mut qp);
}
