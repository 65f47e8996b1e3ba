//! The `exo` Python module: thin wrappers over the Rust crates, numpy in and numpy out.
//! Every Rust error is converted to a Python exception in `errors`.

mod errors;
mod model;

use pyo3::prelude::*;

/// exo: sit-to-stand control of a lower-limb exoskeleton.
///
/// `exo.JOINT_ORDER` is the exo-system's coordinate order (18 names), the contract between
/// Rust, Python and the motion files.
#[pymodule]
fn exo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("JOINT_ORDER", exo_dynamics::EXO_JOINT_ORDER.to_vec())?;
    Ok(())
}
