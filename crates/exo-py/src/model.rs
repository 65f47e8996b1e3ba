//! `exo.Model`: an exo-dynamics model and its workspace, with numpy in and out.

use crate::errors::{dyn_err, urdf_err};
use exo_dynamics as dynamics;
use exo_dynamics::urdf::Base;
use exo_dynamics::{Data, FrameId};
use nalgebra::DMatrix;
use numpy::ndarray::{Array1, Array2};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Vector<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// A rigid-body model loaded from a URDF, with its preallocated workspace.
///
/// Coordinates: with `floating_base=True` the first six entries of `q` are the root link's
/// x, y, z and ZYX Euler angles yaw, pitch, roll; then the URDF's movable joints in
/// depth-first file order (`joint_names`). Every joint is 1-DoF, so `nq == nv`.
#[pyclass(module = "exo")]
pub struct Model {
    model: dynamics::Model,
    data: Data,
}

/// Copies a 1-D array-like of length `n` into a Vec, or raises ValueError naming `arg`.
fn vector(arg: &str, x: &Vector<'_>, n: usize) -> PyResult<Vec<f64>> {
    let a = x.as_array();
    if a.ndim() != 1 || a.len() != n {
        return Err(PyValueError::new_err(format!("{arg} must have shape ({n},), got {:?}", a.shape())));
    }
    Ok(a.iter().copied().collect())
}

fn to_numpy_matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(r, c)| m[(r, c)]).into_pyarray(py)
}

fn to_numpy_vector<'py>(py: Python<'py>, v: impl Iterator<Item = f64>) -> Bound<'py, PyArray1<f64>> {
    Array1::from_iter(v).into_pyarray(py)
}

impl Model {
    /// The exo-dynamics model.
    pub(crate) fn dynamics(&self) -> &dynamics::Model {
        &self.model
    }

    fn frame(&self, name: &str) -> PyResult<FrameId> {
        self.model.frame_id(name).ok_or_else(|| PyValueError::new_err(format!("unknown frame '{name}'")))
    }

    fn q(&self, q: &Vector<'_>) -> PyResult<Vec<f64>> {
        vector("q", q, self.model.nq())
    }

    fn v(&self, arg: &str, v: &Vector<'_>) -> PyResult<Vec<f64>> {
        vector(arg, v, self.model.nv())
    }
}

#[pymethods]
impl Model {
    /// Loads a URDF file. `floating_base=True` adds the six virtual base joints.
    #[staticmethod]
    #[pyo3(signature = (path, floating_base = true))]
    fn from_urdf(path: std::path::PathBuf, floating_base: bool) -> PyResult<Self> {
        let base = if floating_base { Base::Floating } else { Base::Fixed };
        let model = dynamics::Model::from_urdf_file(&path, base).map_err(urdf_err)?;
        let data = Data::new(&model);
        Ok(Self { model, data })
    }

    /// One of the exo-system models shipped with exo (floating base): `"nominal"` (default; the
    /// controller's model and the nominal plant), `"user1"`, `"user2"` or `"user3"` (Table 1;
    /// the names of `exo.simulate(user=...)`).
    #[staticmethod]
    #[pyo3(signature = (user = "nominal"))]
    fn nominal(user: &str) -> PyResult<Self> {
        let choice = exo_sim::scenario::UserChoice::parse(user).map_err(|e| PyValueError::new_err(e.to_string()))?;
        if matches!(choice, exo_sim::scenario::UserChoice::Path(_)) {
            return Err(PyValueError::new_err(format!(
                "user {user:?}: expected nominal, user1, user2 or user3 (for a file, use Model.from_urdf)"
            )));
        }
        Self::from_urdf(choice.urdf(&crate::data::nominal_root()?), true)
    }

    /// Number of position coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Number of velocity coordinates (equal to `nq`).
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// Joint names in `q` order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(String::from).collect()
    }

    /// Names of all frames (every URDF link).
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// Total mass of the moving bodies, kg (with a fixed base, mass welded to the world is
    /// left out, as Pinocchio does).
    #[getter]
    fn mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Lower position limits in `q` order (-inf where none).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy_vector(py, (0..self.model.nv()).map(|k| self.model.limits(k).map_or(f64::NAN, |l| l.lower)))
    }

    /// Upper position limits in `q` order (+inf where none).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy_vector(py, (0..self.model.nv()).map(|k| self.model.limits(k).map_or(f64::NAN, |l| l.upper)))
    }

    /// Effort (torque or force) limits in `q` order (+inf where none).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy_vector(py, (0..self.model.nv()).map(|k| self.model.limits(k).map_or(f64::NAN, |l| l.effort)))
    }

    /// Joint-space inertia matrix D(q), (nv, nv).
    fn crba<'py>(&mut self, py: Python<'py>, q: Vector<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(&q)?;
        let d = dynamics::crba(&self.model, &mut self.data, &q).map_err(dyn_err)?;
        Ok(to_numpy_matrix(py, d))
    }

    /// Inverse dynamics D(q) a + C(q, v) v + G(q), (nv,).
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
        a: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v, a) = (self.q(&q)?, self.v("v", &v)?, self.v("a", &a)?);
        let tau = dynamics::rnea(&self.model, &mut self.data, &q, &v, &a).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, tau.iter().copied()))
    }

    /// Nonlinear effects C(q, v) v + G(q), (nv,).
    fn nonlinear_effects<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v) = (self.q(&q)?, self.v("v", &v)?);
        let h = dynamics::nonlinear_effects(&self.model, &mut self.data, &q, &v).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, h.iter().copied()))
    }

    /// Generalised gravity G(q), (nv,).
    fn gravity<'py>(&mut self, py: Python<'py>, q: Vector<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(&q)?;
        let g = dynamics::gravity_torques(&self.model, &mut self.data, &q).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, g.iter().copied()))
    }

    /// Forward dynamics (ABA): joint accelerations for torques `tau`, (nv,).
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
        tau: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v, tau) = (self.q(&q)?, self.v("v", &v)?, self.v("tau", &tau)?);
        let a = dynamics::aba(&self.model, &mut self.data, &q, &v, &tau).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, a.iter().copied()))
    }

    /// Pose of frame `name` in the world as a 4x4 homogeneous matrix.
    fn frame_placement<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, id) = (self.q(&q)?, self.frame(name)?);
        let x = dynamics::frame_placement(&self.model, &mut self.data, &q, id).map_err(dyn_err)?;
        let mut h = DMatrix::identity(4, 4);
        h.view_mut((0, 0), (3, 3)).copy_from(&x.rotation);
        h.view_mut((0, 3), (3, 1)).copy_from(&x.translation);
        Ok(to_numpy_matrix(py, &h))
    }

    /// Velocity `[linear; angular]` of frame `name`'s origin in world axes, (6,).
    fn frame_velocity<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v, id) = (self.q(&q)?, self.v("v", &v)?, self.frame(name)?);
        let x = dynamics::frame_velocity(&self.model, &mut self.data, &q, &v, id).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, x.iter().copied()))
    }

    /// Jacobian of frame `name`, (6, nv): rows `[linear; angular]`, world axes at the frame origin.
    fn frame_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, id) = (self.q(&q)?, self.frame(name)?);
        let mut j = DMatrix::zeros(6, self.model.nv());
        dynamics::frame_jacobian(&self.model, &mut self.data, &q, id, &mut j.view_mut((0, 0), (6, self.model.nv())))
            .map_err(dyn_err)?;
        Ok(to_numpy_matrix(py, &j))
    }

    /// `Jdot qdot` of frame `name`: its classical acceleration `[linear; angular]` at zero
    /// joint acceleration, (6,).
    fn frame_jdot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v, id) = (self.q(&q)?, self.v("v", &v)?, self.frame(name)?);
        let a = dynamics::frame_jdot_qdot(&self.model, &mut self.data, &q, &v, id).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, a.iter().copied()))
    }

    /// Centre of mass in the world, (3,).
    fn com<'py>(&mut self, py: Python<'py>, q: Vector<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(&q)?;
        let c = dynamics::center_of_mass(&self.model, &mut self.data, &q).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, c.iter().copied()))
    }

    /// Jacobian of the centre of mass, (3, nv).
    fn com_jacobian<'py>(&mut self, py: Python<'py>, q: Vector<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(&q)?;
        let mut j = DMatrix::zeros(3, self.model.nv());
        dynamics::com_jacobian(&self.model, &mut self.data, &q, &mut j.view_mut((0, 0), (3, self.model.nv())))
            .map_err(dyn_err)?;
        Ok(to_numpy_matrix(py, &j))
    }

    /// `Jdot qdot` of the centre of mass, (3,).
    fn com_jdot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: Vector<'py>,
        v: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v) = (self.q(&q)?, self.v("v", &v)?);
        let a = dynamics::com_jdot_qdot(&self.model, &mut self.data, &q, &v).map_err(dyn_err)?;
        Ok(to_numpy_vector(py, a.iter().copied()))
    }

    /// Kinetic energy 0.5 v^T D(q) v, J.
    fn kinetic_energy(&mut self, q: Vector<'_>, v: Vector<'_>) -> PyResult<f64> {
        let (q, v) = (self.q(&q)?, self.v("v", &v)?);
        dynamics::kinetic_energy(&self.model, &mut self.data, &q, &v).map_err(dyn_err)
    }

    /// Gravitational potential energy, J.
    fn potential_energy(&mut self, q: Vector<'_>) -> PyResult<f64> {
        let q = self.q(&q)?;
        dynamics::potential_energy(&self.model, &mut self.data, &q).map_err(dyn_err)
    }

    fn __repr__(&self) -> String {
        format!(
            "exo.Model(nq={}, frames={}, mass={:.3} kg)",
            self.model.nq(),
            self.model.frames().len(),
            self.model.total_mass()
        )
    }
}
