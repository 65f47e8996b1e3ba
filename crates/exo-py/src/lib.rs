//! The `exo` Python module: thin wrappers over the Rust crates, numpy in and numpy out.
//!
//! - [`model`]: `exo.Model` (exo-dynamics);
//! - [`motion`]: `exo.Motion`, `exo.Domain` (the MCAP motion files of exo-control);
//! - [`controller`], [`settings`]: `exo.Controller` (the hybrid controller of exo-control);
//! - [`simulate`]: `exo.simulate`, `exo.SimulationResult` (the closed loop and metrics of
//!   exo-sim);
//! - [`robustness`]: `exo.robustness` (the robustness study of exo-sim);
//! - [`campaign`], [`ray_backend`]: `exo.campaign` on rayon or Ray, `exo.campaign_cases`;
//! - [`data`]: the nominal data set compiled into the module, `exo.data_root()`;
//! - [`errors`]: every Rust error converted to a Python exception, in one place.
//!
//! The type stubs are `exo.pyi` next to `Cargo.toml` (maturin ships it as
//! `exo/__init__.pyi` with `py.typed`).

mod animation;
mod arrays;
mod campaign;
mod controller;
mod data;
mod errors;
mod image;
mod model;
mod motion;
mod motion_bounds;
mod ray_backend;
mod robustness;
mod settings;
mod simulate;

use pyo3::prelude::*;

/// exo: sit-to-stand control of a lower-limb exoskeleton (Mungai & Grizzle 2021), from Python.
///
/// - `exo.Model`: rigid-body dynamics of a URDF (CRBA, RNEA, ABA, Jacobians, CoM);
/// - `exo.Motion`, `exo.Domain`: a nominal motion file (knots, virtual constraints, Bezier);
/// - `exo.Controller`: the hybrid QP controller, one `step` a tick;
/// - `exo.simulate(...)` -> `exo.SimulationResult`: a closed-loop run as `exo-sim stand`;
/// - `exo.robustness(...)`: the robustness study as `exo-sim robustness`, its JSON as a dict;
/// - `exo.export_image(motion, out)`: a motion and its model as a firmware image;
/// - `exo.campaign(out, ...)`: the Monte-Carlo campaign of `exo-sim campaign`, on the local
///   cores or Ray (`exo.campaign_cases`: runs by index, what a Ray task calls);
/// - `exo.data_root()`: the nominal URDFs and motions shipped with exo.
///
/// Bad input raises ValueError (a missing file FileNotFoundError); failures of the computation
/// raise a subclass of `exo.ExoError` (`DynamicsError`, `MotionError`, `ControlError`,
/// `SimulationError`). `exo.JOINT_ORDER` is the exo-system's coordinate order (18 names), the
/// contract between Rust, Python and the motion files.
#[pymodule]
fn exo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    m.add_class::<motion::Motion>()?;
    m.add_class::<motion::Domain>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<simulate::SimulationResult>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(data::data_root, m)?)?;
    m.add_function(wrap_pyfunction!(robustness::robustness, m)?)?;
    m.add_function(wrap_pyfunction!(image::export_image, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign_cases, m)?)?;
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("JOINT_ORDER", exo_dynamics::EXO_JOINT_ORDER.to_vec())?;
    Ok(())
}
