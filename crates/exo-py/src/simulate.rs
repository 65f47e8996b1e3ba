//! `exo.simulate` and its `exo.SimulationResult`: one closed-loop sit-to-stand run and its
//! metrics as `exo-sim stand` makes them (`exo_sim::run::stand`), the scenario given by the
//! same strings as `exo-sim stand` (parsed by `exo_sim::scenario`, so a string means the same
//! on both). The GIL is released while the run is computed, so runs in a thread pool go in
//! parallel.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::Arc;

use exo_sim::closed_loop::{Run, RunSettings, Sample};
use exo_sim::metrics::Summary;
use exo_sim::plants::ContactSet;
use exo_sim::scenario::faults::Faults;
use exo_sim::scenario::{MotionChoice, Scenario, Spasticity, TorqueDeficiency, UserChoice, UserForce};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::arrays::{array1, array1_bool, array1_i64, array2, str_array};
use crate::controller::status_name;
use crate::data::root_or_nominal;
use crate::errors::{panic_message, run_err, write_err, SimulationError};
use crate::motion::Motion;
use crate::settings::controller_settings;

fn value_err(e: exo_sim::error::ScenarioError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The `faults` dict of `simulate`: each value's text through the CLI option's parser.
fn faults(d: &Bound<'_, PyDict>) -> PyResult<Faults> {
    let mut f = Faults::default();
    for (key, value) in d.iter() {
        let key: String = key.extract()?;
        f.set(&key, &value.str()?.to_string()).map_err(value_err)?;
    }
    Ok(f)
}

/// `user_force`: a string of the CLI (`nominal`, `zero`, a factor) or a number (the factor).
fn user_force(v: &Bound<'_, PyAny>) -> PyResult<UserForce> {
    if v.is_instance_of::<PyString>() {
        return UserForce::parse(&v.extract::<String>()?).map_err(value_err);
    }
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err("user_force must be 'nominal', 'zero' or a number, not a bool"));
    }
    match v.extract::<f64>() {
        // The factor's shortest round-trip string, so that 0.5 and "0.5" are the same scenario.
        Ok(x) => UserForce::parse(&format!("{x}")).map_err(value_err),
        Err(_) => Err(PyTypeError::new_err("user_force must be 'nominal', 'zero' or a number")),
    }
}

/// Runs `scenario` under `root` and summarises it ([`exo_sim::run::stand`]), the GIL released;
/// a panic becomes `exo.SimulationError`.
fn run(py: Python<'_>, root: PathBuf, scenario: Scenario, settings: RunSettings) -> PyResult<(Run, Summary)> {
    py.detach(move || {
        let work = || -> PyResult<(Run, Summary)> {
            let done = exo_sim::run::stand(&root, &scenario, &settings, false, &mut |_, _| {}).map_err(run_err)?;
            Ok((done.run, done.summary))
        };
        catch_unwind(AssertUnwindSafe(work)).unwrap_or_else(|payload| {
            Err(SimulationError::new_err(format!("internal error (a panic): {}", panic_message(payload.as_ref()))))
        })
    })
}

/// Simulates one closed-loop sit-to-stand: the plant (`user`'s model) seated on a chair, the
/// hybrid controller on the nominal model at 1 kHz, the perturbations of Section VII. The same
/// run as `exo-sim stand` with the same options, without writing files (see
/// `SimulationResult.write`).
///
/// ## Parameters
/// - `motion`: `"chair-to-stand"` (default) or `"chair-to-crouch-to-stand"`;
/// - `user`: the plant's model, `"nominal"` (default), `"user1"`, `"user2"`, `"user3"`
///   (Table 1) or a path to a URDF ending in `.urdf`;
/// - `chair_height`: m (default: the pinned motion's, or 0.60), between 0.2 and 1.2; the
///   controller is not told it: it estimates it from its first sensor frame and takes its
///   motion from the motion library (`trajectories/library/`) at that estimate;
/// - `controller_user`: the user the controller is fitted to (default: the plant's user;
///   `"nominal"` on another user is Table 2's mismatch case);
/// - `user_force`: the user's arm force, `"nominal"` (zeta*), `"zero"`, or a factor on zeta*
///   (a number or its string);
/// - `spasticity`: knee spasticity, `"left"`, `"right"` or `"both"`, optionally `":NM"`
///   (default 15 N m of flexion), e.g. `"right:15"`;
/// - `torque_deficiency`: motors delivering less torque, `"right"`, `"left"`, `"all"` or
///   joint names (`"r_knee,r_hip_sagittal"`), optionally `":FRACTION"` (default 0.15);
/// - `duration`: simulated time, s (default: the motion's duration + 1 s), in (0, 600];
/// - `motion_file`: pin one motion MCAP file instead of the library (the controller on its
///   model), e.g. the committed `trajectories/chair_to_stand.mcap`;
/// - `root`: a directory laid out as the repository (`assets/urdf/`, `trajectories/`) to read
///   the motions, URDFs and `limits.json` from instead of the data shipped with exo
///   (`exo.data_root()`);
/// - `controller_settings`: a dict of `exo.Controller` settings (default: its defaults);
/// - `faults`: sensor and actuator faults, a dict with the keys of the `exo-sim stand` options
///   and their string syntax (numbers also accepted): `encoders` (`"N[:HZ]"`, counts a turn
///   and the rate filter's cutoff, e.g. `"131072:200"`), `imu_noise` (`"DEG[:DEG_S]"`), `imu_bias` (deg on pitch and roll), `latency`
///   (ticks), `foot_fault` (`"right:stuck@T"`, `"left:dropout@T+D"`), `torque_ripple`
///   (`"A[@HZ]"`), `seed` (of the noise);
/// - `plant`: `"ideal"` (default: every contact held, violations counted) or `"rapier"` (the
///   feet and the seat can slip, tip and lift off).
///
/// Returns an `exo.SimulationResult` (`.summary`: the content of the CLI's `summary.json`;
/// the time series as numpy arrays). Bad strings or values raise ValueError, a missing file
/// FileNotFoundError, a failed run exo.SimulationError (or exo.MotionError, exo.ControlError).
/// The GIL is released while it runs: runs in threads go in parallel.
#[pyfunction]
#[pyo3(signature = (
    motion = "chair-to-stand",
    user = PathBuf::from("nominal"),
    chair_height = None,
    user_force = None,
    spasticity = None,
    torque_deficiency = None,
    duration = None,
    *,
    controller_user = None,
    motion_file = None,
    root = None,
    controller_settings = None,
    faults = None,
    plant = "ideal",
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate(
    py: Python<'_>,
    motion: &str,
    user: PathBuf,
    chair_height: Option<f64>,
    user_force: Option<&Bound<'_, PyAny>>,
    spasticity: Option<&str>,
    torque_deficiency: Option<&str>,
    duration: Option<f64>,
    controller_user: Option<&str>,
    motion_file: Option<PathBuf>,
    root: Option<PathBuf>,
    controller_settings: Option<&Bound<'_, PyDict>>,
    faults: Option<&Bound<'_, PyDict>>,
    plant: &str,
) -> PyResult<SimulationResult> {
    let user = user.to_str().ok_or_else(|| PyValueError::new_err("user: the path is not valid UTF-8"))?;
    let scenario = Scenario {
        motion: MotionChoice::parse(motion).map_err(value_err)?,
        motion_file,
        user: UserChoice::parse(user).map_err(value_err)?,
        controller_user: controller_user.map(Scenario::parse_controller_user).transpose().map_err(value_err)?,
        chair_height,
        user_force: user_force.map_or(Ok(UserForce::Nominal), self::user_force)?,
        spasticity: spasticity.map(Spasticity::parse).transpose().map_err(value_err)?,
        torque_deficiency: torque_deficiency.map(TorqueDeficiency::parse).transpose().map_err(value_err)?,
        duration,
        faults: faults.map_or(Ok(Faults::default()), self::faults)?,
    };
    scenario.validate().map_err(value_err)?;
    let settings = RunSettings {
        controller: self::controller_settings("simulate()", controller_settings)?,
        plant_kind: exo_sim::scenario::parse_plant(plant).map_err(value_err)?,
        ..RunSettings::default()
    };
    let root = root_or_nominal(root)?;
    let (run, summary) = self::run(py, root.clone(), scenario, settings)?;
    let summary_json =
        serde_json::to_string(&summary).map_err(|e| SimulationError::new_err(format!("summary.json: {e}")))?;
    let motion = Arc::new(run.motion.clone());
    Ok(SimulationResult { run: Arc::new(run), summary: Arc::new(summary), summary_json, root, motion })
}

/// The result of `exo.simulate`: the summary (`summary`, the CLI's `summary.json` as a dict)
/// and the run's time series, one row a 1 ms controller tick, sampled at the tick's end, as
/// numpy arrays built on access: `t` (N,), `q`, `qdot`, `qddot` (N, 18), `u` (commanded) and
/// `u_applied` (after the torque deficiency) (N, 12), `zeta_expected` and `zeta_applied`
/// (N, 3, torso axes), `gamma` (N, 15: the plant's contact wrenches, right foot, left foot,
/// chair, world axes; the chair's zero when standing), `zmp` (N, 2), `com` (N, 3), `y` (N, 6,
/// tracking errors, zero past `ny`), `ny`, `tracking_error` (N, max |y|), `t_bez`, `domain`
/// (index of the motion domain tracked), `phase` (`sitting`, `stand1`, `stand2`,
/// `stopping`), `contacts` (the plant's: `sitting` or `standing`), `status`, `iterations`,
/// `fallback`, `fault`.
///
/// `write(out_dir)` writes the files of `exo-sim stand --out out_dir` (`summary.json`,
/// `report.md`, `animation.gif`, the PNG plots, `run.mcap`); `animate(path)` the animation
/// alone.
#[pyclass(module = "exo", frozen)]
pub struct SimulationResult {
    run: Arc<Run>,
    summary: Arc<Summary>,
    summary_json: String,
    root: PathBuf,
    motion: Arc<exo_control::Motion>,
}

impl SimulationResult {
    fn rows<'py, R: AsRef<[f64]>>(
        &self,
        py: Python<'py>,
        ncols: usize,
        f: impl Fn(&Sample) -> R,
    ) -> Bound<'py, PyArray2<f64>> {
        array2(py, self.run.samples.iter().map(f), ncols)
    }

    fn column<'py>(&self, py: Python<'py>, f: impl Fn(&Sample) -> f64) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.run.samples.iter().map(f))
    }
}

#[pymethods]
impl SimulationResult {
    /// The run's summary as a dict: the content of `summary.json` of `exo-sim stand` (its
    /// fields are documented in the README, "summary.json"). A new dict on each access.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.summary_json,))
    }

    /// Whether the run succeeded (the success rule; `summary["failures"]` says why not).
    #[getter]
    fn success(&self) -> bool {
        self.summary.success
    }

    /// The criteria that failed (empty on success).
    #[getter]
    fn failures(&self) -> Vec<String> {
        self.summary.failures.clone()
    }

    /// The motion the controller tracked (`exo.Motion`).
    #[getter]
    fn motion(&self) -> Motion {
        Motion::from_arc(self.motion.clone())
    }

    /// The plant's URDF.
    #[getter]
    fn plant_urdf(&self) -> String {
        self.run.plant_urdf.display().to_string()
    }

    /// The chair height, m.
    #[getter]
    fn chair_height(&self) -> f64 {
        self.run.chair_height
    }

    /// When the plant left the chair (eq. 6), s, or None.
    #[getter]
    fn lift_off(&self) -> Option<f64> {
        self.run.lift_off
    }

    /// Wall time of the loop, s.
    #[getter]
    fn wall_time(&self) -> f64 {
        self.run.wall_s
    }

    /// Simulated time, s.
    #[getter]
    fn sim_time(&self) -> f64 {
        self.run.sim_s
    }

    /// Time at each sample (a tick's end), s, (N,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.t)
    }

    /// The plant's generalised coordinates, (N, 18), `exo.JOINT_ORDER`.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 18, |s| s.q)
    }

    /// Their rates, (N, 18).
    #[getter]
    fn qdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 18, |s| s.qdot)
    }

    /// Their accelerations under the held inputs, (N, 18); column 4 is the torso pitch
    /// acceleration, rad/s^2.
    #[getter]
    fn qddot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 18, |s| s.qddot)
    }

    /// Commanded joint torques, N m, (N, 12).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 12, |s| s.u)
    }

    /// Torques the motors delivered (deficiency applied, spasticity not included), (N, 12).
    #[getter]
    fn u_applied<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 12, |s| s.u_applied)
    }

    /// The user force the controller expected, torso axes, N, (N, 3).
    #[getter]
    fn zeta_expected<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 3, |s| s.zeta_expected)
    }

    /// The user force applied, torso axes, N, (N, 3).
    #[getter]
    fn zeta_applied<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 3, |s| s.zeta_applied)
    }

    /// The plant's contact wrenches, (N, 15): right foot (Fx, Fy, Fz, Mx, My, Mz), left foot,
    /// chair (Fx, Fy, Fz); world axes, N and N m; the chair's zero when standing.
    #[getter]
    fn gamma<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, exo_sim::plants::GAMMA_LEN, |s| s.gamma)
    }

    /// The ZMP of the plant's wrenches and the applied user force, world x, y, m, (N, 2).
    #[getter]
    fn zmp<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 2, |s| s.zmp)
    }

    /// Centre of mass, world, m, (N, 3).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 3, |s| s.com)
    }

    /// Tracking errors y of the stage's outputs, (N, 6), zero past `ny`.
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 6, |s| s.y)
    }

    /// Number of outputs of the stage at each sample, (N,).
    #[getter]
    fn ny<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        array1_i64(py, self.run.samples.iter().map(|s| s.ny as i64))
    }

    /// The largest |y| of the stage's outputs at each sample, (N,).
    #[getter]
    fn tracking_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.y.iter().take(s.ny).fold(0.0, |m, v| m.max(v.abs())))
    }

    /// t_bez of the tracked domain (NaN while stopping), (N,).
    #[getter]
    fn t_bez<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.t_bez)
    }

    /// Index of the motion domain tracked (the number of domains while stopping), (N,).
    #[getter]
    fn domain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        array1_i64(py, self.run.samples.iter().map(|s| s.domain as i64))
    }

    /// The controller's stage at each sample: `sitting`, `stand1`, `stand2`, `stopping`, (N,).
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        str_array(py, self.run.samples.iter().map(|s| s.phase.name()))
    }

    /// The plant's contacts at each sample: `sitting` (feet and chair) or `standing`, (N,).
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        str_array(
            py,
            self.run.samples.iter().map(|s| match s.contacts {
                ContactSet::Sitting => "sitting",
                ContactSet::Standing => "standing",
                ContactSet::None => "none",
            }),
        )
    }

    /// The QP's status at each sample (e.g. `solved`), (N,).
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        str_array(py, self.run.samples.iter().map(|s| status_name(s.status)))
    }

    /// Interior-point iterations at each tick, (N,).
    #[getter]
    fn iterations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        array1_i64(py, self.run.samples.iter().map(|s| i64::from(s.iterations)))
    }

    /// The controller's fallback at each tick (`none`, `last_output`, `soft_equality`, `hold`),
    /// (N,).
    #[getter]
    fn fallback<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        str_array(py, self.run.samples.iter().map(|s| s.fallback.name()))
    }

    /// Whether the controller reported a sensor fault at each tick, (N,).
    #[getter]
    fn fault<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        array1_bool(py, self.run.samples.iter().map(|s| s.fault))
    }

    /// Writes the files of `exo-sim stand --out out_dir` into `out_dir` (created if needed):
    /// `summary.json`, `report.md`, `animation.gif`, the PNG plots and `run.mcap` (Foxglove). Returns the paths
    /// written. The GIL is released while it writes.
    fn write(&self, py: Python<'_>, out_dir: PathBuf) -> PyResult<Vec<String>> {
        let (run, summary, root) = (self.run.clone(), self.summary.clone(), self.root.clone());
        let files = py
            .detach(move || {
                catch_unwind(AssertUnwindSafe(|| {
                    exo_sim::outputs::write_all(&run, &summary, None, &out_dir, &root, true)
                }))
                .map_err(|p| panic_message(p.as_ref()))
            })
            .map_err(|m| SimulationError::new_err(format!("internal error (a panic): {m}")))?
            .map_err(write_err)?;
        Ok(files.iter().map(|f| f.display().to_string()).collect())
    }

    /// Writes the run's animation to `path` (a `.gif`): the `animation.gif` of
    /// `exo-sim stand` for this run (25 frames a second at real speed, side and front views;
    /// a rapier run without the ideal plant's ghost, which `stand` adds from its own reference
    /// run). Returns `{"path", "frames", "width", "height", "fps"}`. The GIL is released while
    /// it draws. Raises ValueError for a path not ending in `.gif`, FileNotFoundError for a
    /// missing directory.
    fn animate<'py>(&self, py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
        let run = self.run.clone();
        crate::animation::animate(py, path, move |p| exo_sim::outputs::animation::write(&run, None, p))
    }

    fn __len__(&self) -> usize {
        self.run.samples.len()
    }

    fn __repr__(&self) -> String {
        let s = &self.summary;
        format!(
            "exo.SimulationResult({} on {}, chair {:.2} m, {:.2} s, {} samples, {})",
            s.motion,
            s.user,
            s.chair_height_m,
            s.duration_s,
            self.run.samples.len(),
            if s.success { "SUCCESS".to_string() } else { format!("FAILED: {}", s.failures.join("; ")) }
        )
    }
}
