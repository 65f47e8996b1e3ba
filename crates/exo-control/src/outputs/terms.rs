//! The per-tick values of an output set ([`OutputTerms`]) and of its desired evolution
//! ([`DesiredOutputs`]), in fixed-capacity buffers.

use nalgebra::{Const, Dyn, SMatrix, SVector, ViewStorage};

use super::{OutputError, MAX_OUTPUTS, NQ};

/// A view of the first `ny` rows of a `MAX_OUTPUTS x NQ` matrix: the `ny x 18` J_h.
pub type JacobianView<'a> =
    nalgebra::Matrix<f64, Dyn, Const<NQ>, ViewStorage<'a, f64, Dyn, Const<NQ>, Const<1>, Const<MAX_OUTPUTS>>>;

/// An output set evaluated at (q, qdot) (eq. 19-20): h = h0(q), J_h = dh0/dq, Jdot_h qdot, and
/// J_h qdot (the outputs' rate).
///
/// The buffers hold [`MAX_OUTPUTS`] rows; the first [`OutputTerms::ny`] are the outputs and
/// the others are kept at zero, so the padded matrices can enter fixed-size arithmetic too.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputTerms {
    pub(crate) ny: usize,
    pub(crate) h: SVector<f64, MAX_OUTPUTS>,
    pub(crate) hdot: SVector<f64, MAX_OUTPUTS>,
    pub(crate) jacobian: SMatrix<f64, MAX_OUTPUTS, NQ>,
    pub(crate) jdot_qdot: SVector<f64, MAX_OUTPUTS>,
}

impl Default for OutputTerms {
    fn default() -> Self {
        Self::new()
    }
}

impl OutputTerms {
    /// Zeroed buffers with no outputs; an `evaluate` sets the number.
    pub fn new() -> Self {
        OutputTerms {
            ny: 0,
            h: SVector::zeros(),
            hdot: SVector::zeros(),
            jacobian: SMatrix::zeros(),
            jdot_qdot: SVector::zeros(),
        }
    }

    /// Number of outputs ny of the last evaluation.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// h0(q), ny.
    pub fn h(&self) -> &[f64] {
        &self.h.as_slice()[..self.ny]
    }

    /// The outputs' rate J_h(q) qdot, ny.
    pub fn hdot(&self) -> &[f64] {
        &self.hdot.as_slice()[..self.ny]
    }

    /// J_h(q) = dh0/dq, ny x 18 (a view of the padded matrix).
    pub fn jacobian(&self) -> JacobianView<'_> {
        self.jacobian.rows(0, self.ny)
    }

    /// J_h(q), padded with zero rows to `MAX_OUTPUTS x 18`.
    pub fn jacobian_padded(&self) -> &SMatrix<f64, MAX_OUTPUTS, NQ> {
        &self.jacobian
    }

    /// Jdot_h(q, qdot) qdot (eq. 20), ny.
    pub fn jdot_qdot(&self) -> &[f64] {
        &self.jdot_qdot.as_slice()[..self.ny]
    }

    /// Zeroes everything and sets the number of outputs (checked by the callers).
    pub(crate) fn reset(&mut self, ny: usize) {
        self.ny = ny;
        // Slices: a memset, not nalgebra's element iterator.
        self.h.as_mut_slice().fill(0.0);
        self.hdot.as_mut_slice().fill(0.0);
        self.jacobian.as_mut_slice().fill(0.0);
        self.jdot_qdot.as_mut_slice().fill(0.0);
    }

    /// J_h qdot from the Jacobian just written.
    pub(crate) fn finish_rate(&mut self, qdot: &[f64]) {
        for r in 0..self.ny {
            self.hdot[r] = (0..NQ).map(|c| self.jacobian[(r, c)] * qdot[c]).sum();
        }
    }
}

/// The desired evolution of the outputs at one instant: h_d, dh_d/dt, d2h_d/dt2, each ny.
///
/// Written by [`crate::bezier::BezierOutputs::evaluate`], or built as a constant set point
/// ([`DesiredOutputs::constant`]: zero rates) for the SP controller of eq. 35. Rows past `ny`
/// are zero.
#[derive(Debug, Clone, PartialEq)]
pub struct DesiredOutputs {
    pub(crate) ny: usize,
    pub(crate) h: SVector<f64, MAX_OUTPUTS>,
    pub(crate) hdot: SVector<f64, MAX_OUTPUTS>,
    pub(crate) hddot: SVector<f64, MAX_OUTPUTS>,
}

impl Default for DesiredOutputs {
    fn default() -> Self {
        Self::new()
    }
}

impl DesiredOutputs {
    /// Zeroed buffers with no outputs.
    pub fn new() -> Self {
        DesiredOutputs { ny: 0, h: SVector::zeros(), hdot: SVector::zeros(), hddot: SVector::zeros() }
    }

    /// A constant set point: h_d = `values`, dh_d/dt = d2h_d/dt2 = 0.
    pub fn constant(values: &[f64]) -> Result<Self, OutputError> {
        let mut d = Self::new();
        d.set_constant(values)?;
        Ok(d)
    }

    /// Makes this a constant set point in place (allocation-free): h_d = `values`, zero rates.
    pub fn set_constant(&mut self, values: &[f64]) -> Result<(), OutputError> {
        if values.is_empty() || values.len() > MAX_OUTPUTS {
            return Err(OutputError::OutputCount { got: values.len() });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(OutputError::NonFinite { arg: "values", index });
        }
        self.reset(values.len());
        self.h.as_mut_slice()[..values.len()].copy_from_slice(values);
        Ok(())
    }

    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// h_d, ny.
    pub fn h(&self) -> &[f64] {
        &self.h.as_slice()[..self.ny]
    }

    /// dh_d/dt, ny.
    pub fn hdot(&self) -> &[f64] {
        &self.hdot.as_slice()[..self.ny]
    }

    /// d2h_d/dt2, ny.
    pub fn hddot(&self) -> &[f64] {
        &self.hddot.as_slice()[..self.ny]
    }

    pub(crate) fn reset(&mut self, ny: usize) {
        self.ny = ny;
        self.h.fill(0.0);
        self.hdot.fill(0.0);
        self.hddot.fill(0.0);
    }
}
