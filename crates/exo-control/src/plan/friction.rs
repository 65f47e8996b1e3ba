//! [`Friction`]: the contacts' friction coefficients (eq. 9-11).

/// Friction coefficients (eq. 9-11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// Feet, |Fx|, |Fy| <= mu Fz / sqrt(2).
    pub mu_feet: f64,
    /// Chair.
    pub mu_chair: f64,
    /// Feet torsion, |Mz| <= gamma Fz, m.
    pub gamma_feet_m: f64,
}
