"""exo: sit-to-stand control of a lower-limb exoskeleton (Mungai & Grizzle 2021), from Python.

Type stubs of the compiled module (maturin ships this file as ``exo/__init__.pyi`` with
``py.typed``). The docstrings of the module itself (``help(exo.X)``) say the same at more length.
"""

import os
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
JOINT_ORDER: List[str]
"""The 18 coordinate names of the exo-system, the order of ``q`` everywhere."""

_ArrayLike = npt.ArrayLike
_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]
_BoolArray = npt.NDArray[np.bool_]
_StrArray = npt.NDArray[np.str_]
_PathLike = Union[str, "os.PathLike[str]"]

class ExoError(Exception):
    """Base class of exo's own errors (not bad input: see ValueError)."""

class DynamicsError(ExoError):
    """A dynamics computation failed (e.g. singular inertia)."""

class MotionError(ExoError):
    """A motion file is not a valid exo motion; the message names file, channel, message, field."""

class ControlError(ExoError):
    """The controller could not be built from a motion or failed in a tick."""

class SimulationError(ExoError):
    """A closed-loop simulation failed (plant, seated pose, metrics, output files)."""

def data_root() -> str:
    """The directory of the nominal data shipped with exo (assets/urdf/, trajectories/)."""

class Model:
    """A rigid-body model loaded from a URDF, with its preallocated workspace."""

    @staticmethod
    def from_urdf(path: _PathLike, floating_base: bool = True) -> "Model":
        """Loads a URDF file. ``floating_base=True`` adds the six virtual base joints."""
    @staticmethod
    def nominal(user: str = "nominal") -> "Model":
        """A shipped exo-system model: ``nominal``, ``user1``, ``user2`` or ``user3``."""
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def frame_names(self) -> List[str]: ...
    @property
    def mass(self) -> float: ...
    @property
    def lower_limits(self) -> _FloatArray: ...
    @property
    def upper_limits(self) -> _FloatArray: ...
    @property
    def effort_limits(self) -> _FloatArray: ...
    def crba(self, q: _ArrayLike) -> _FloatArray:
        """Joint-space inertia matrix D(q), (nv, nv)."""
    def rnea(self, q: _ArrayLike, v: _ArrayLike, a: _ArrayLike) -> _FloatArray:
        """Inverse dynamics D(q) a + C(q, v) v + G(q), (nv,)."""
    def nonlinear_effects(self, q: _ArrayLike, v: _ArrayLike) -> _FloatArray:
        """C(q, v) v + G(q), (nv,)."""
    def gravity(self, q: _ArrayLike) -> _FloatArray:
        """Generalised gravity G(q), (nv,)."""
    def aba(self, q: _ArrayLike, v: _ArrayLike, tau: _ArrayLike) -> _FloatArray:
        """Forward dynamics (ABA): accelerations for torques ``tau``, (nv,)."""
    def frame_placement(self, q: _ArrayLike, name: str) -> _FloatArray:
        """Pose of frame ``name`` in the world, 4x4 homogeneous."""
    def frame_velocity(self, q: _ArrayLike, v: _ArrayLike, name: str) -> _FloatArray:
        """Velocity [linear; angular] of the frame's origin, world axes, (6,)."""
    def frame_jacobian(self, q: _ArrayLike, name: str) -> _FloatArray:
        """Jacobian of frame ``name``, (6, nv), rows [linear; angular], world axes."""
    def frame_jdot_qdot(self, q: _ArrayLike, v: _ArrayLike, name: str) -> _FloatArray:
        """Jdot qdot of frame ``name``, (6,)."""
    def com(self, q: _ArrayLike) -> _FloatArray:
        """Centre of mass in the world, (3,)."""
    def com_jacobian(self, q: _ArrayLike) -> _FloatArray:
        """Jacobian of the centre of mass, (3, nv)."""
    def com_jdot_qdot(self, q: _ArrayLike, v: _ArrayLike) -> _FloatArray:
        """Jdot qdot of the centre of mass, (3,)."""
    def kinetic_energy(self, q: _ArrayLike, v: _ArrayLike) -> float: ...
    def potential_energy(self, q: _ArrayLike) -> float: ...

class Domain:
    """One domain of a motion: contacts, guard, knots (numpy, one row a knot), virtual
    constraints h0(q) = H0 q + quadratic terms (eq. 29) and the Bezier fit (eq. 45)."""

    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int: ...
    @property
    def t_start(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def contacts(self) -> List[str]:
        """Gamma order: ``right_foot`` (6), ``left_foot`` (6), ``chair`` (3)."""
    @property
    def guard(self) -> str:
        """``chair_fz_zero``, ``zmp_in_feet_polygon`` or ``end``."""
    @property
    def zmp_polygon(self) -> str: ...
    @property
    def num_knots(self) -> int: ...
    @property
    def t(self) -> _FloatArray:
        """(K,) knot times, s."""
    @property
    def q(self) -> _FloatArray:
        """(K, 18)."""
    @property
    def qdot(self) -> _FloatArray:
        """(K, 18)."""
    @property
    def qddot(self) -> _FloatArray:
        """(K, 18)."""
    @property
    def u(self) -> _FloatArray:
        """(K, 12) optimal torques u*, N m."""
    @property
    def zeta_world(self) -> _FloatArray:
        """(K, 3) optimal user force, world axes, N."""
    @property
    def zeta_torso(self) -> _FloatArray:
        """(K, 3) the same in torso axes, N."""
    @property
    def wrench(self) -> _FloatArray:
        """(K, 15) sitting or (K, 12): contact wrenches, ``contacts`` order, world axes."""
    @property
    def zmp(self) -> _FloatArray:
        """(K, 2)."""
    @property
    def com(self) -> _FloatArray:
        """(K, 3)."""
    @property
    def outputs(self) -> List[str]: ...
    @property
    def H0(self) -> _FloatArray:
        """(ny, 18)."""
    @property
    def quadratic(self) -> List[Tuple[int, int, int, float]]:
        """``(row, i, j, coef)``: h0[row] += coef q[i] q[j]."""
    @property
    def vc_metrics(self) -> Dict[str, float]: ...
    def h0(self, q: _ArrayLike) -> _FloatArray:
        """The virtual constraints at ``q`` (18,), (ny,)."""
    @property
    def bezier_degree(self) -> int: ...
    @property
    def bezier_coefficients(self) -> _FloatArray:
        """(ny, M + 1)."""
    @property
    def bezier_fit_error(self) -> _FloatArray:
        """(ny,)."""
    def desired_outputs(self, t: float) -> Tuple[_FloatArray, _FloatArray, _FloatArray]:
        """``(h_d, dh_d/dt, d2h_d/dt2)`` at ``t`` on the nominal Bezier curve, each (ny,)."""

class Motion:
    """A nominal sit-to-stand motion loaded from its MCAP file (trajectories/README.md)."""

    @staticmethod
    def load(path: _PathLike) -> "Motion":
        """Loads and checks a motion file (FileNotFoundError, exo.MotionError)."""
    @staticmethod
    def from_bytes(data: bytes, name: str = "(bytes)") -> "Motion":
        """Checks the bytes of a motion file; ``name`` stands for the file in errors (exo.MotionError)."""
    @staticmethod
    def nominal(name: str = "chair-to-stand") -> "Motion":
        """A shipped motion: ``chair-to-stand`` or ``chair-to-crouch-to-stand``."""
    @property
    def file(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def urdf_file(self) -> str: ...
    @property
    def domains(self) -> List[Domain]: ...
    @property
    def domain_names(self) -> List[str]: ...
    def domain(self, name: str) -> Domain:
        """The domain of a name (KeyError if none)."""
    @property
    def meta(self) -> Dict[str, Any]:
        """The meta message as a dict (support polygons as (n, 2) arrays)."""
    def check_urdf(self, urdf: _PathLike) -> None:
        """Checks the model file's SHA-256 against the motion's (exo.MotionError)."""
    def bounds(self, total_mass_kg: float, limits: Optional[_PathLike] = None) -> List[Dict[str, Any]]:
        """The bounds the motion keeps at its knots (Tables 7, 8, 10, 12, eq. 7-11, polygons):
        one dict a bound side (name, source, side, unit, limit, per_fz, limit_text, scale,
        labels, values, limits)."""
    def animate(self, path: _PathLike, root: Optional[_PathLike] = None) -> Dict[str, Any]:
        """Writes an animation of the nominal knots (no run) to ``path`` (``.gif``): the
        model at the knots' q (interpolated at 25 frames a second), the meta's chair, the
        knots' ZMP, CoM and forces, each domain's ZMP polygon; the model read under ``root``
        (default the shipped data). The GIL is released; returns ``path``, ``frames``,
        ``width``, ``height``, ``fps``. ValueError for a path not ending in ``.gif``,
        FileNotFoundError for a missing directory or model."""

class Controller:
    """The hybrid sit-to-stand controller of a motion (Fig. 5): one ``step`` a tick.

    ``Controller(model, motion, **settings)``; ``Controller.default_settings()`` lists the
    settings and their defaults. Unknown settings raise TypeError, bad values ValueError.
    """

    def __init__(self, model: Model, motion: Motion, **settings: Any) -> None: ...
    @staticmethod
    def default_settings() -> Dict[str, Any]: ...
    @property
    def settings(self) -> Dict[str, Any]: ...
    def step(
        self,
        q: _ArrayLike,
        qdot: _ArrayLike,
        foot_forces: _ArrayLike,
        t: float,
        seat_force: Optional[float] = None,
        stamp: Optional[float] = None,
    ) -> Dict[str, Any]:
        """One tick: ``u`` (12), ``zeta`` (3), ``phase``, ``domain``, ``domain_name``, ``t_bez``,
        ``status``, ``iterations``, ``fallback``, ``ny``, ``y``, ``ydot``, ``gamma`` (15),
        ``zmp``, ``chair_force``, ``fault``, ``abort`` (None, or the safe abort's ``reason``,
        ``mode``, ``t``, ``path_end``). ``stamp`` is when the readings were taken (default
        ``t``). Bad sensors, a stale frame or inconsistent readings raise ValueError;
        ``command`` then holds the safe command."""
    @property
    def command(self) -> Dict[str, Any]:
        """The last command (after a fault, the safe one)."""
    @property
    def phase(self) -> str: ...
    @property
    def weight(self) -> float: ...
    @property
    def motion(self) -> Motion: ...
    def feedforward(self, t: float) -> Tuple[_FloatArray, _FloatArray]:
        """The active stage's ``(u*, zeta*)`` at ``t``."""

class SimulationResult:
    """A closed-loop run: ``summary`` (the CLI's summary.json as a dict) and the time series,
    one row a 1 ms tick, as numpy arrays."""

    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def success(self) -> bool: ...
    @property
    def failures(self) -> List[str]: ...
    @property
    def motion(self) -> Motion: ...
    @property
    def plant_urdf(self) -> str: ...
    @property
    def chair_height(self) -> float: ...
    @property
    def lift_off(self) -> Optional[float]: ...
    @property
    def wall_time(self) -> float: ...
    @property
    def sim_time(self) -> float: ...
    @property
    def t(self) -> _FloatArray:
        """(N,)."""
    @property
    def q(self) -> _FloatArray:
        """(N, 18)."""
    @property
    def qdot(self) -> _FloatArray:
        """(N, 18)."""
    @property
    def qddot(self) -> _FloatArray:
        """(N, 18); column 4 is the torso pitch acceleration, rad/s^2."""
    @property
    def u(self) -> _FloatArray:
        """(N, 12) commanded torques, N m."""
    @property
    def u_applied(self) -> _FloatArray:
        """(N, 12) delivered torques (deficiency applied)."""
    @property
    def zeta_expected(self) -> _FloatArray:
        """(N, 3)."""
    @property
    def zeta_applied(self) -> _FloatArray:
        """(N, 3)."""
    @property
    def gamma(self) -> _FloatArray:
        """(N, 15) contact wrenches: right foot (6), left foot (6), chair (3), world axes."""
    @property
    def zmp(self) -> _FloatArray:
        """(N, 2)."""
    @property
    def com(self) -> _FloatArray:
        """(N, 3)."""
    @property
    def y(self) -> _FloatArray:
        """(N, 6) tracking errors, zero past ``ny``."""
    @property
    def ny(self) -> _IntArray: ...
    @property
    def tracking_error(self) -> _FloatArray:
        """(N,) max |y| of the stage's outputs."""
    @property
    def t_bez(self) -> _FloatArray: ...
    @property
    def domain(self) -> _IntArray: ...
    @property
    def phase(self) -> _StrArray:
        """(N,) ``sitting``, ``stand1``, ``stand2``, ``stopping``."""
    @property
    def contacts(self) -> _StrArray:
        """(N,) the plant's contacts: ``sitting`` or ``standing``."""
    @property
    def status(self) -> _StrArray: ...
    @property
    def iterations(self) -> _IntArray: ...
    @property
    def fallback(self) -> _StrArray: ...
    @property
    def fault(self) -> _BoolArray: ...
    def write(self, out_dir: _PathLike) -> List[str]:
        """Writes the files of ``exo-sim stand --out out_dir``; returns the paths."""
    def animate(self, path: _PathLike) -> Dict[str, Any]:
        """Writes the run's ``animation.gif`` (as ``exo-sim stand``; on rapier without the
        ideal plant's ghost) to ``path`` (``.gif``; ValueError otherwise, FileNotFoundError for
        a missing directory), the GIL released; returns ``path``, ``frames``, ``width``,
        ``height``, ``fps``."""
    def __len__(self) -> int: ...

def simulate(
    motion: str = "chair-to-stand",
    user: _PathLike = "nominal",
    chair_height: Optional[float] = None,
    user_force: Union[str, float, None] = None,
    spasticity: Optional[str] = None,
    torque_deficiency: Optional[str] = None,
    duration: Optional[float] = None,
    *,
    controller_user: Optional[str] = None,
    motion_file: Optional[_PathLike] = None,
    root: Optional[_PathLike] = None,
    controller_settings: Optional[Dict[str, Any]] = None,
    faults: Optional[Dict[str, Any]] = None,
    plant: str = "ideal",
) -> SimulationResult:
    """One closed-loop sit-to-stand run, as ``exo-sim stand`` with the same option strings
    (``faults``: ``encoders``, ``imu_noise``, ``imu_bias``, ``latency``, ``foot_fault``,
    ``torque_ripple``, ``seed``; ``plant``: ``"ideal"`` or ``"rapier"``). By default the
    controller is fitted to ``user`` and takes its motion from the motion library at the chair
    height it estimates (``summary["plan"]``); ``controller_user="nominal"`` is Table 2's
    mismatch case, ``motion_file`` pins one motion. The GIL is released while it runs."""

def robustness(
    motions: Optional[List[str]] = None,
    *,
    reduced: bool = False,
    jobs: int = 0,
    out: Optional[_PathLike] = None,
    root: Optional[_PathLike] = None,
    worst: int = 3,
) -> Dict[str, Any]:
    """The robustness study of ``exo-sim robustness`` (Sections VI-C, VII, VIII): every case of
    Tables 2-6 and Section VIII for ``motions`` (default both), ``reduced``: a few per table;
    ``jobs`` worker threads (0: one per core); ``out``: also write robustness.json, REPORT.md,
    the plots and the animations of the ``worst`` worst failed cases (re-run at full fidelity)
    there. Returns the robustness.json content. The GIL is released while it
    runs."""

def campaign(
    out: _PathLike,
    *,
    config: Optional[_PathLike] = None,
    runs: int = 1000,
    seed: int = 1,
    jobs: int = 0,
    root: Optional[_PathLike] = None,
    backend: str = "rayon",
    address: Optional[str] = None,
) -> Dict[str, Any]:
    """Run a Monte-Carlo campaign into ``out`` as ``exo-sim campaign``: ``runs`` runs drawn
    from the TOML ``config`` (default the device's designed range) by ``seed``, each on its
    sampled user's own model, the GIL released. ``backend``: ``"rayon"`` (``jobs`` threads, 0:
    one per core) or ``"ray"`` (chunks of runs as Ray tasks calling ``campaign_cases`` on the
    instance at ``address``: None the process's own, else a new local one; or
    ``"ray://host:port"``; a task whose worker dies is retried 3 times, then its runs are
    ``error`` rows). Both journal the same rows and resume the journal in ``out``. Writes
    ``config.toml``, ``runs.jsonl``, ``runs.parquet`` (a row a run, typed columns),
    ``campaign.json`` and ``REPORT.md`` with ``success_map.png`` and ``failure_modes.png``;
    returns the ``campaign.json`` content (``runs``, ``outcomes``, ``success_rate``,
    ``success_wilson95``, ``wall_s``, ``runs_per_min``, ...). ValueError for a bad config, an
    unknown backend or another campaign's journal; exo.SimulationError otherwise."""
    ...

def campaign_cases(config_text: str, seed: int, indices: List[int], *, root: Optional[_PathLike] = None) -> List[str]:
    """Run the runs ``indices`` of the campaign of the TOML text ``config_text`` seeded
    ``seed`` (what a Ray task of ``campaign(backend="ray")`` calls), the GIL released; returns
    each run's journal line (JSON), in the order given. A run that fails is an ``error`` row.
    ValueError for a bad config; exo.SimulationError where the runs could not start."""
    ...

def export_image(motion: _PathLike, out: _PathLike, *, root: Optional[_PathLike] = None) -> Dict[str, int]:
    """Write the firmware image of the motion file ``motion`` (and of its model, the URDF its
    meta names under ``root``, default the shipped data, checked by hash) to ``out``, as
    ``exo-sim export-image``: versioned, CRC-32 checksummed, read in place from flash by the
    controller core. Returns ``bytes``, ``model_bytes``, ``motion_bytes``, ``domains`` and
    ``knots``. FileNotFoundError for a missing file, exo.MotionError for a bad motion."""
