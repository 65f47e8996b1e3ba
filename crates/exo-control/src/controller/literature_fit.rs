//! [`fit_outputs`]: the desired evolution of the literature's objectives (eq. 36) over a domain,
//! a least-squares Bezier through the optimal motion's knots, computed once at construction.
//!
//! Behind `std`: it solves its least squares on heap matrices (`DMatrix`) sized by the knots and
//! its Bernstein basis uses `f64::powi`, which core lacks (libm's `pow` would change its bits);
//! a baseline for the host's studies, not the firmware's controller (which tracks the motion's
//! own virtual constraints).
#![deny(clippy::indexing_slicing)]

use exo_dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector};

use super::error::ControlError;
use crate::bezier::BezierOutputs;
use crate::outputs::{OutputError, OutputSet, OutputTerms};
use crate::plan::DomainPlan;

/// The desired evolution of `set` over `domain`: the least-squares Bezier, of the degree of
/// the domain's own fit, through the outputs of the optimal motion at the domain's knots (the
/// way the motion's own outputs were fitted before the Bezier stage). Allocates: construction
/// only.
pub fn fit_outputs(model: &Model, domain: &DomainPlan, set: &OutputSet) -> Result<BezierOutputs, ControlError> {
    let own = &domain.bezier;
    let (t0, duration, degree) = (own.t_start(), own.duration(), own.degree());
    let n = domain.knots.len();
    if n < degree + 1 {
        return Err(ControlError::NoKnots);
    }
    let mut data = Data::new(model);
    let mut terms = OutputTerms::new();
    let ny = set.ny();
    let mut basis = DMatrix::zeros(n, degree + 1);
    let mut values = DMatrix::zeros(n, ny);
    for (i, k) in domain.knots.iter().enumerate() {
        let s = ((k.t - t0) / duration).clamp(0.0, 1.0);
        for (j, b) in basis.row_mut(i).iter_mut().enumerate() {
            *b = binomial(degree, j) * s.powi(j as i32) * (1.0 - s).powi((degree - j) as i32);
        }
        set.evaluate(model, &mut data, &k.q, &k.qdot, &mut terms)?;
        for (v, h) in values.row_mut(i).iter_mut().zip(terms.h().iter()) {
            *v = *h;
        }
    }
    let svd = basis.svd(true, true);
    let mut rows = Vec::with_capacity(ny);
    for r in 0..ny {
        let column: DVector<f64> = values.column(r).into_owned();
        let c = svd
            .solve(&column, 1e-12)
            .map_err(|_| ControlError::Outputs(OutputError::NonFinite { arg: "literature fit", index: r }))?;
        rows.push(c.iter().copied().collect::<Vec<f64>>());
    }
    Ok(BezierOutputs::new(&rows, t0, duration)?)
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::binomial;

    #[test]
    fn binomials() {
        assert_eq!([binomial(5, 0), binomial(5, 2), binomial(7, 3), binomial(7, 7)], [1.0, 10.0, 35.0, 1.0]);
    }
}
