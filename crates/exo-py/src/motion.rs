//! `exo.Motion` and `exo.Domain`: a nominal motion file (`exo_control::motion::Motion`, format
//! in `trajectories/README.md`) with its content as numpy arrays. Both are immutable and share
//! one loaded motion; every array is built on access.

use std::path::PathBuf;
use std::sync::Arc;

use exo_control::limits::Limits;
use exo_control::motion::{self, Knot};
use exo_control::motion_bounds::bounds;
use exo_control::outputs::DesiredOutputs;
use exo_sim::scenario::MotionChoice;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::{array1, array2, finite, ArrayLike};
use crate::data::nominal_root;
use crate::errors::{control_err, limits_err, motion_err};

/// Three 1-D arrays (h_d and its two derivatives).
type Vector3Tuple<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A nominal sit-to-stand motion loaded from its MCAP file (`trajectories/README.md`).
///
/// `Motion.load(path)` reads and checks a file, `Motion.from_bytes(data, name)` the bytes of
/// one; `Motion.nominal("chair-to-stand")` loads one of the two nominal motions shipped with
/// exo. `meta` is the file's meta message as a dict, `domains` its hybrid domains in order
/// (`exo.Domain`: knots, virtual constraints, Bezier fit as numpy arrays). Coordinates follow
/// `exo.JOINT_ORDER`; SI units, radians.
#[pyclass(module = "exo", frozen)]
pub struct Motion {
    pub(crate) inner: Arc<motion::Motion>,
}

impl Motion {
    pub(crate) fn from_arc(inner: Arc<motion::Motion>) -> Self {
        Motion { inner }
    }
}

#[pymethods]
impl Motion {
    /// Loads and checks a motion file (MCAP, `trajectories/README.md`).
    ///
    /// Raises FileNotFoundError if it does not exist and exo.MotionError naming the channel,
    /// message and field if it is not a valid motion.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let m = py.detach(move || motion::Motion::load(&path)).map_err(motion_err)?;
        Ok(Motion { inner: Arc::new(m) })
    }

    /// Checks a motion file already in memory (the bytes of an MCAP file); `name` stands for
    /// the file in errors.
    ///
    /// Raises exo.MotionError naming `name`, the channel, message and field if the bytes are
    /// not a valid motion.
    #[staticmethod]
    #[pyo3(signature = (data, name = "(bytes)"))]
    fn from_bytes(py: Python<'_>, data: &[u8], name: &str) -> PyResult<Self> {
        let (data, name) = (data.to_vec(), PathBuf::from(name));
        let m = py.detach(move || motion::Motion::from_bytes(&data, &name)).map_err(motion_err)?;
        Ok(Motion { inner: Arc::new(m) })
    }

    /// One of the nominal motions shipped with exo: `"chair-to-stand"` (default) or
    /// `"chair-to-crouch-to-stand"` (the names of `exo.simulate(motion=...)`).
    #[staticmethod]
    #[pyo3(signature = (name = "chair-to-stand"))]
    fn nominal(py: Python<'_>, name: &str) -> PyResult<Self> {
        let choice = MotionChoice::parse(name).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Self::load(py, nominal_root()?.join(choice.file()))
    }

    /// The file it was loaded from (the `name` given to `from_bytes`).
    #[getter]
    fn file(&self) -> String {
        self.inner.file.display().to_string()
    }

    /// The motion's name, e.g. `chair_to_stand`.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.meta.name
    }

    /// Total duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// The model the motion was made from, repository-relative (`meta["urdf"]["file"]`).
    #[getter]
    fn urdf_file(&self) -> &str {
        &self.inner.meta.urdf.file
    }

    /// The domains in the order the motion runs (`exo.Domain`).
    #[getter]
    fn domains(&self) -> Vec<Domain> {
        (0..self.inner.domains.len()).map(|index| Domain { motion: self.inner.clone(), index }).collect()
    }

    /// The domain names in order.
    #[getter]
    fn domain_names(&self) -> Vec<String> {
        self.inner.domains.iter().map(|d| d.name.clone()).collect()
    }

    /// The domain of a name; KeyError if there is none.
    fn domain(&self, name: &str) -> PyResult<Domain> {
        match self.inner.domains.iter().position(|d| d.name == name) {
            Some(index) => Ok(Domain { motion: self.inner.clone(), index }),
            None => Err(pyo3::exceptions::PyKeyError::new_err(format!(
                "no domain {name:?} (domains: {})",
                self.domain_names().join(", ")
            ))),
        }
    }

    /// The meta message as a dict: `name`, `pipeline_version`, `format_version`, `q_names`,
    /// `urdf` (`file`, `sha256`), `user` (`name`, `mass_kg`, `height_m`), `chair_height_m`,
    /// `friction` (`mu_feet`, `mu_chair`, `gamma_feet_m`), `support_polygons` (name -> (n, 2)
    /// array of vertices, counter-clockwise), `feet` (`r_sole_m`, `l_sole_m`),
    /// `chair_point_m`, `chair_force_rate_n_s`, `final_com_polygon`, `solver` (`name`,
    /// `status`, `objective`, `iterations`, `solve_time_s`), `feedforward_interpolation`,
    /// `units`, and `domains` (per domain: `name`, `index`, `t_start`, `duration`, `knots`,
    /// `contacts`, `guard`, `zmp_polygon`, `bezier_degree`).
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.inner.meta;
        let d = PyDict::new(py);
        d.set_item("name", &m.name)?;
        d.set_item("pipeline_version", &m.pipeline_version)?;
        d.set_item("format_version", m.format_version)?;
        d.set_item("q_names", &m.q_names)?;
        let urdf = PyDict::new(py);
        urdf.set_item("file", &m.urdf.file)?;
        urdf.set_item("sha256", &m.urdf.sha256)?;
        d.set_item("urdf", urdf)?;
        let user = PyDict::new(py);
        user.set_item("name", &m.user.name)?;
        user.set_item("mass_kg", m.user.mass_kg)?;
        user.set_item("height_m", m.user.height_m)?;
        d.set_item("user", user)?;
        d.set_item("chair_height_m", m.chair_height_m)?;
        let friction = PyDict::new(py);
        friction.set_item("mu_feet", m.friction.mu_feet)?;
        friction.set_item("mu_chair", m.friction.mu_chair)?;
        friction.set_item("gamma_feet_m", m.friction.gamma_feet_m)?;
        d.set_item("friction", friction)?;
        let polygons = PyDict::new(py);
        for p in exo_control::plan::SupportPolygon::ALL {
            polygons.set_item(p.name(), array2(py, m.support_polygons.get(p), 2))?;
        }
        d.set_item("support_polygons", polygons)?;
        let feet = PyDict::new(py);
        feet.set_item("r_sole_m", array1(py, m.feet.r_sole_m))?;
        feet.set_item("l_sole_m", array1(py, m.feet.l_sole_m))?;
        d.set_item("feet", feet)?;
        d.set_item("chair_point_m", array1(py, m.chair_point_m))?;
        d.set_item("chair_force_rate_n_s", m.chair_force_rate_n_s)?;
        d.set_item("final_com_polygon", m.final_com_polygon.name())?;
        let solver = PyDict::new(py);
        solver.set_item("name", &m.solver.name)?;
        solver.set_item("status", &m.solver.status)?;
        solver.set_item("objective", m.solver.objective)?;
        solver.set_item("iterations", m.solver.iterations)?;
        solver.set_item("solve_time_s", m.solver.solve_time_s)?;
        d.set_item("solver", solver)?;
        d.set_item("feedforward_interpolation", &m.feedforward_interpolation)?;
        let units = PyDict::new(py);
        for (k, v) in &m.units {
            units.set_item(k, v)?;
        }
        d.set_item("units", units)?;
        let domains = PyList::empty(py);
        for dm in &self.inner.domains {
            let e = PyDict::new(py);
            e.set_item("name", &dm.name)?;
            e.set_item("index", dm.index)?;
            e.set_item("t_start", dm.t_start)?;
            e.set_item("duration", dm.duration)?;
            e.set_item("knots", dm.knots.len())?;
            e.set_item("contacts", dm.contacts.iter().map(|c| c.name()).collect::<Vec<_>>())?;
            e.set_item("guard", dm.guard.name())?;
            e.set_item("zmp_polygon", dm.zmp_polygon.name())?;
            e.set_item("bezier_degree", dm.bezier_degree)?;
            domains.append(e)?;
        }
        d.set_item("domains", domains)?;
        Ok(d)
    }

    /// Checks that `urdf` is the model file the motion was made from (its SHA-256); raises
    /// exo.MotionError if not, FileNotFoundError if it does not exist.
    fn check_urdf(&self, py: Python<'_>, urdf: PathBuf) -> PyResult<()> {
        let m = self.inner.clone();
        py.detach(move || m.check_urdf(&urdf)).map_err(motion_err)
    }

    /// The bounds the motion keeps (Tables 7, 8, 10, 12, eq. 7-11, the ZMP and final-CoM
    /// polygons, Section V-1's comfort band; `exo_control::motion_bounds`), at its knots from
    /// the file's values: one dict a bound side, in order, with `name`, `source`, `side`
    /// (`lower` or `upper`), `unit` (SI), `limit` (a number, None for a limit of `per_fz` F_z
    /// at each knot, which `limit_text` writes as the paper does), `scale` (the bound's
    /// natural size, SI), `labels` (`domain[k]`, `domain[k-k+1]` for a rate between knots,
    /// `meta feet`) and, one a label, `values` and `limits` (SI arrays).
    ///
    /// `total_mass_kg` is the exo-system's mass; `limits` the `limits.json` of Tables 7 and 8
    /// (default: the shipped one). Raises FileNotFoundError or ValueError for a bad limits file.
    #[pyo3(signature = (total_mass_kg, limits = None))]
    fn bounds<'py>(
        &self,
        py: Python<'py>,
        total_mass_kg: f64,
        limits: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyList>> {
        let path = match limits {
            Some(p) => p,
            None => nominal_root()?.join("assets/urdf/limits.json"),
        };
        let limits = Limits::load(&path).map_err(limits_err)?;
        crate::motion_bounds::to_list(py, &bounds(&self.inner, &limits, total_mass_kg))
    }

    /// Writes an animation of the motion's nominal knots to `path` (a `.gif`), without a run:
    /// the model the motion names at each knot's q (knots interpolated linearly between, at 25
    /// frames a second from the first knot to the last), the chair and sitting point of its
    /// meta, the knots' ZMP and CoM and contact forces, each domain's own ZMP polygon, the
    /// domain and time in the caption; the views of `exo-sim stand`'s `animation.gif`. The
    /// model is read under `root` (a directory laid out as the repository; default the data
    /// shipped with exo). Returns `{"path", "frames", "width", "height", "fps"}`. The GIL is
    /// released while it draws. Raises ValueError for a path not ending in `.gif`,
    /// FileNotFoundError for a missing directory or model file.
    #[pyo3(signature = (path, root = None))]
    fn animate<'py>(&self, py: Python<'py>, path: PathBuf, root: Option<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
        let (motion, root) = (self.inner.clone(), crate::data::root_or_nominal(root)?);
        crate::animation::animate(py, path, move |p| exo_sim::outputs::animation::write_motion(&motion, &root, p))
    }

    fn __repr__(&self) -> String {
        format!(
            "exo.Motion({:?}, domains=[{}], duration={:.3} s)",
            self.inner.meta.name,
            self.domain_names().join(", "),
            self.inner.duration()
        )
    }
}

/// One domain of a hybrid motion: its contacts and guard, its collocation knots (one row a
/// knot, numpy arrays), its virtual constraints h0(q) = H0 q + quadratic terms (eq. 29) and
/// the Bezier fit of h_d(t) (eq. 45).
///
/// Knot arrays (K knots, times increasing, the first at `t_start`, the last at
/// `t_start + duration`): `t` (K,), `q`, `qdot`, `qddot` (K, 18), `u` (K, 12, joint order
/// `exo.JOINT_ORDER[6:]`), `zeta_world`, `zeta_torso` (K, 3; the user force at the torso top),
/// `wrench` (K, 15 or 12: contact wrenches in `contacts` order, world axes), `zmp` (K, 2),
/// `com` (K, 3).
#[pyclass(module = "exo", frozen)]
pub struct Domain {
    motion: Arc<motion::Motion>,
    index: usize,
}

impl Domain {
    fn d(&self) -> &motion::Domain {
        // `index` is always a valid position: Domains are only made from their motion's list.
        &self.motion.domains[self.index]
    }

    fn knot_rows<'py, R: AsRef<[f64]>>(
        &self,
        py: Python<'py>,
        ncols: usize,
        f: impl Fn(&Knot) -> R,
    ) -> Bound<'py, PyArray2<f64>> {
        array2(py, self.d().knots.iter().map(f), ncols)
    }
}

#[pymethods]
impl Domain {
    /// The domain's name, e.g. `sitting`, `standing`.
    #[getter]
    fn name(&self) -> &str {
        &self.d().name
    }

    /// Its position in the motion.
    #[getter]
    fn index(&self) -> usize {
        self.index
    }

    /// Start time, s (from the start of the motion).
    #[getter]
    fn t_start(&self) -> f64 {
        self.d().t_start
    }

    /// Duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.d().duration
    }

    /// Contacts in Gamma order: `right_foot` (6), `left_foot` (6), `chair` (3).
    #[getter]
    fn contacts(&self) -> Vec<&'static str> {
        self.d().contacts.iter().map(|c| c.name()).collect()
    }

    /// How the domain ends: `chair_fz_zero`, `zmp_in_feet_polygon` or `end`.
    #[getter]
    fn guard(&self) -> &'static str {
        self.d().guard.name()
    }

    /// The support polygon the domain keeps its ZMP in (`sp_both_opt` or `sp_feet_opt`).
    #[getter]
    fn zmp_polygon(&self) -> &'static str {
        self.d().zmp_polygon.name()
    }

    /// Number of knots K.
    #[getter]
    fn num_knots(&self) -> usize {
        self.d().knots.len()
    }

    /// Knot times, s, (K,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.d().knots.iter().map(|k| k.t))
    }

    /// Generalised coordinates at the knots, (K, 18).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, motion::NQ, |k| k.q)
    }

    /// Their rates, (K, 18).
    #[getter]
    fn qdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, motion::NQ, |k| k.qdot)
    }

    /// Their accelerations, (K, 18).
    #[getter]
    fn qddot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, motion::NQ, |k| k.qddot)
    }

    /// Optimal joint torques u*, N m, (K, 12).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, motion::NU, |k| k.u)
    }

    /// Optimal user force zeta* at the torso top, world axes, N, (K, 3).
    #[getter]
    fn zeta_world<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, 3, |k| k.zeta_world)
    }

    /// The same force in torso axes, N, (K, 3).
    #[getter]
    fn zeta_torso<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, 3, |k| k.zeta_torso)
    }

    /// Contact wrenches in `contacts` order, world axes, N and N m, (K, 15) sitting or (K, 12).
    #[getter]
    fn wrench<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.d().wrench_len();
        self.knot_rows(py, n, |k| k.wrench.clone())
    }

    /// ZMP on the ground, world x, y, m, (K, 2).
    #[getter]
    fn zmp<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, 2, |k| k.zmp)
    }

    /// Centre of mass, world, m, (K, 3).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.knot_rows(py, 3, |k| k.com)
    }

    /// The virtual constraints' output names (ny).
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.d().virtual_constraints.outputs.clone()
    }

    /// H0 of h0(q) = H0 q + quadratic terms (eq. 29), (ny, 18).
    #[getter(H0)]
    fn h0_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, self.d().virtual_constraints.h0.iter(), motion::NQ)
    }

    /// The quadratic terms of h0 as `(row, i, j, coef)` tuples: h0[row] += coef q[i] q[j].
    #[getter]
    fn quadratic(&self) -> Vec<(usize, usize, usize, f64)> {
        self.d().virtual_constraints.quadratic.iter().map(|t| (t.row, t.i, t.j, t.coef)).collect()
    }

    /// The virtual constraints' free-form design metrics (name -> number).
    #[getter]
    fn vc_metrics(&self) -> std::collections::BTreeMap<String, f64> {
        self.d().virtual_constraints.metrics.clone()
    }

    /// The virtual constraints h0(q) = H0 q + quadratic terms at `q` (18,), (ny,).
    fn h0<'py>(&self, py: Python<'py>, q: ArrayLike<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = finite::<{ motion::NQ }>("q", &q)?;
        let vc = &self.d().virtual_constraints;
        let mut h: Vec<f64> = vc.h0.iter().map(|row| row.iter().zip(&q).map(|(a, b)| a * b).sum()).collect();
        for t in &vc.quadratic {
            if let (Some(hr), Some(qi), Some(qj)) = (h.get_mut(t.row), q.get(t.i), q.get(t.j)) {
                *hr += t.coef * qi * qj;
            }
        }
        Ok(array1(py, h))
    }

    /// Degree M of the Bezier fit.
    #[getter]
    fn bezier_degree(&self) -> usize {
        self.d().bezier.degree
    }

    /// Bezier coefficients alpha of h_d (eq. 45), (ny, M + 1):
    /// h_d = sum_k alpha[:, k] C(M, k) s^k (1 - s)^(M - k), s = (t - t_start) / duration.
    #[getter]
    fn bezier_coefficients<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let b = &self.d().bezier;
        array2(py, b.coefficients.iter(), b.degree + 1)
    }

    /// Per output, the largest |h0(q_k) - h_d(t_k)| over the knots, (ny,).
    #[getter]
    fn bezier_fit_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.d().bezier.fit_error.iter().copied())
    }

    /// The desired outputs at time `t` (s, the motion's clock) on the nominal Bezier curve:
    /// `(h_d, dh_d/dt, d2h_d/dt2)`, each (ny,). Outside the domain the curve holds its end
    /// (zero rates), as the controller does.
    fn desired_outputs<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Vector3Tuple<'py>> {
        if !t.is_finite() {
            return Err(PyValueError::new_err("t must be finite"));
        }
        let bz = self.d().bezier.to_outputs().map_err(|e| control_err(e.into()))?;
        let mut out = DesiredOutputs::new();
        bz.evaluate(t, &mut out).map_err(|e| control_err(e.into()))?;
        Ok((
            array1(py, out.h().iter().copied()),
            array1(py, out.hdot().iter().copied()),
            array1(py, out.hddot().iter().copied()),
        ))
    }

    fn __repr__(&self) -> String {
        let d = self.d();
        format!(
            "exo.Domain({:?}, t_start={:.3}, duration={:.3}, knots={}, contacts=[{}], guard={})",
            d.name,
            d.t_start,
            d.duration,
            d.knots.len(),
            self.contacts().join(", "),
            d.guard.name()
        )
    }
}
