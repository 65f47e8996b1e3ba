//! Umbrella package of the exo workspace: owns the cross-crate tests and benches.
pub use exo_dynamics;
