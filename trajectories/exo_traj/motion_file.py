"""The MCAP motion files: one nominal motion a file, written by the pipeline, loaded by
exo-control (Rust) and readable in Foxglove.

Every channel carries JSON messages (message encoding "json") with a JSON Schema (schema
encoding "jsonschema"). Channels (the contract; `trajectories/README.md` documents each
field with its unit):

- ``/motion/meta`` (one message, schema ``exo.motion.Meta``): what the motion is, where it
  comes from, its domains in order and the problem data (support polygons, friction, the
  chair-force rate bound ``chair_force_rate_n_s``, the final CoM's ``final_com_polygon``).
- ``/motion/<domain>/knot`` (one message a knot, log time = knot time in ns, schema
  ``exo.motion.Knot``): the state, torques, user force and contact wrenches at the knot.
- ``/motion/<domain>/virtual_constraints`` (one message, ``exo.motion.VirtualConstraints``):
  h0(q) = H0 q + quadratic terms (eq. 29).
- ``/motion/<domain>/bezier`` (one message, ``exo.motion.Bezier``): h_d(t) as a Bezier
  polynomial in t_bez = (t - t_start) / duration (eq. 45).

``write_motion(path, motion)`` validates before it writes; ``read_motion(path)`` validates
what it reads. Both raise ``MotionFileError`` naming the file, the channel, the message index
and the field. The writer is deterministic (no time stamps): the same motion gives the same
bytes.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from pathlib import Path, PurePosixPath

import numpy as np
from mcap.exceptions import EndOfFile, InvalidMagic
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

import exo

from . import PIPELINE_VERSION

FORMAT = "exo.motion"
FORMAT_VERSION = 1
Q_NAMES = list(exo.JOINT_ORDER)
NQ = len(Q_NAMES)  # 18
NU = NQ - 6  # 12: u is ordered as q_names[6:]
CONTACT_DIMS = {"right_foot": 6, "left_foot": 6, "chair": 3}
"""Contact name -> number of wrench components: the feet are flat 6-D contacts (force, moment
at the sole centre, world axes), the chair a 3-D point contact (force at the sitting point)."""
CONTACT_FRAMES = {"right_foot": "r_sole", "left_foot": "l_sole", "chair": "sitting_point"}
GUARDS = ("chair_fz_zero", "zmp_in_feet_polygon", "end")
FEEDFORWARD_INTERPOLATION = "piecewise linear in t between knots"
POLYGONS = ("sp_both", "sp_both_opt", "sp_feet", "sp_feet_opt", "sp_feet_ss")
"""The ``support_polygons`` keys: SP_both and SP_feet (Fig. 4), the optimisation's shrunk
``_opt`` polygons, and Table 12's SP_feet_SS (``sp_feet_ss``: SP_feet_opt cut to the soles'
inner edges in y, "a smaller polygon between the feet"). ``final_com_polygon`` names one."""
ZMP_POLYGONS = ("sp_both_opt", "sp_feet_opt")
"""The support polygons a domain may constrain its ZMP to (``domains[i].zmp_polygon``): the
optimisation's shrunk polygons, by their ``support_polygons`` key."""
UNITS = {
    "t": "s",
    "t_start": "s",
    "duration": "s",
    "q": "m for x, y, z (indices 0-2), rad for the angles (3-17)",
    "qdot": "m/s (0-2), rad/s (3-17)",
    "qddot": "m/s^2 (0-2), rad/s^2 (3-17)",
    "u": "N m",
    "zeta_world": "N",
    "zeta_torso": "N",
    "wrench": "N for forces, N m for moments",
    "zmp": "m",
    "com": "m",
    "support_polygons": "m",
    "feet": "m",
    "chair_point_m": "m",
    "chair_height_m": "m",
    "chair_force_rate_n_s": "N/s",
    "user.mass_kg": "kg",
    "user.height_m": "m",
    "friction.mu_feet": "1",
    "friction.mu_chair": "1",
    "friction.gamma_feet_m": "m",
    "solver.solve_time_s": "s",
    "h0, quadratic.coef, coefficients, fit_error": "those of the q combination (rad for angles)",
}

MCAP_MAGIC = b"\x89MCAP0\r\n"
META_TOPIC = "/motion/meta"
SCHEMA_META = "exo.motion.Meta"
SCHEMA_KNOT = "exo.motion.Knot"
SCHEMA_VC = "exo.motion.VirtualConstraints"
SCHEMA_BEZIER = "exo.motion.Bezier"
SCHEMA_ENCODING = "jsonschema"
MESSAGE_ENCODING = "json"
DOMAIN_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
TIME_TOL = 1e-9
"""Relative tolerance on times that must agree (knot ends against the domain's t_start and
duration, domains against each other), scaled by max(1, |t|)."""
ZETA_TOL = 1e-9
"""zeta_torso must equal R(q)^T zeta_world to this, scaled by max(1, |zeta|)."""


def knot_topic(domain: str) -> str:
    return f"/motion/{domain}/knot"


def vc_topic(domain: str) -> str:
    return f"/motion/{domain}/virtual_constraints"


def bezier_topic(domain: str) -> str:
    return f"/motion/{domain}/bezier"


class MotionFileError(ValueError):
    """A motion file (or a motion to write) is malformed. ``file``, ``channel`` (topic),
    ``index`` (the message's position in its channel) and ``field`` (a path such as
    ``q[3]`` or ``domains[1].guard``) say where; any of the last three may be None."""

    def __init__(self, file, problem, channel=None, index=None, field=None):
        self.file = str(file)
        self.channel = channel
        self.index = index
        self.field = field
        self.problem = problem
        where = []
        if channel is not None:
            where.append(f"channel {channel}")
        if index is not None:
            where.append(f"message {index}")
        if field is not None:
            where.append(f"field {field}")
        super().__init__(f"{self.file}: {', '.join(where) + ': ' if where else ''}{problem}")


# -- JSON Schemas (what Foxglove shows; the checks below are stricter) ---------------------
def _num():
    return {"type": "number"}


def _vec(n=None, description=None):
    s = {"type": "array", "items": _num()}
    if n is not None:
        s["minItems"] = s["maxItems"] = n
    if description:
        s["description"] = description
    return s


def _obj(props, description=None):
    s = {"type": "object", "properties": props, "required": list(props)}
    if description:
        s["description"] = description
    return s


_POLYGON = {"type": "array", "items": _vec(2), "minItems": 3, "description": "vertices [x, y], world, m, counter-clockwise"}

JSON_SCHEMAS = {
    SCHEMA_META: _obj(
        {
            "format": {"type": "string", "const": FORMAT},
            "format_version": {"type": "integer", "const": FORMAT_VERSION},
            "name": {"type": "string"},
            "pipeline_version": {"type": "string"},
            "q_names": {"type": "array", "items": {"type": "string"}, "minItems": NQ, "maxItems": NQ},
            "domains": {
                "type": "array",
                "minItems": 1,
                "items": _obj(
                    {
                        "name": {"type": "string"},
                        "index": {"type": "integer"},
                        "t_start": _num(),
                        "duration": _num(),
                        "knots": {"type": "integer"},
                        "contacts": {"type": "array", "items": {"type": "string", "enum": list(CONTACT_DIMS)}},
                        "guard": {"type": "string", "enum": list(GUARDS)},
                        "zmp_polygon": {"type": "string", "enum": list(ZMP_POLYGONS)},
                        "bezier_degree": {"type": "integer"},
                    }
                ),
            },
            "urdf": _obj({"file": {"type": "string"}, "sha256": {"type": "string"}}),
            "user": _obj({"name": {"type": "string"}, "mass_kg": _num(), "height_m": _num()}),
            "chair_height_m": _num(),
            "friction": _obj({"mu_feet": _num(), "mu_chair": _num(), "gamma_feet_m": _num()}),
            "support_polygons": _obj({k: _POLYGON for k in POLYGONS}),
            "chair_force_rate_n_s": {
                "type": "number",
                "exclusiveMinimum": 0,
                "description": "Table 10's bound on |dF_chair^z/dt|, N/s",
            },
            "final_com_polygon": {
                "type": "string",
                "enum": list(POLYGONS),
                "description": "the support polygon of the CoM at the last knot (Table 12)",
            },
            "feet": _obj({"r_sole_m": _vec(3), "l_sole_m": _vec(3)}),
            "chair_point_m": _vec(3),
            "solver": _obj(
                {
                    "name": {"type": "string"},
                    "status": {"type": "string"},
                    "objective": _num(),
                    "iterations": {"type": "integer"},
                    "solve_time_s": _num(),
                }
            ),
            "feedforward_interpolation": {"type": "string", "const": FEEDFORWARD_INTERPOLATION},
            "units": {"type": "object", "additionalProperties": {"type": "string"}},
        },
        "The motion: its origin, domains in order, problem data.",
    ),
    SCHEMA_KNOT: _obj(
        {
            "index": {"type": "integer", "description": "knot index in its domain"},
            "t": {"type": "number", "description": "time from the start of the motion, s"},
            "q": _vec(NQ, "generalised coordinates, q_names order"),
            "qdot": _vec(NQ),
            "qddot": _vec(NQ),
            "u": _vec(NU, "joint torques, N m, q_names[6:] order"),
            "zeta_world": _vec(3, "user force at the torso top, world axes, N"),
            "zeta_torso": _vec(3, "the same force in torso axes, N"),
            "wrench": _vec(None, "contact wrenches in the domain's contact order, world axes"),
            "zmp": _vec(2, "ZMP/CoP on the ground, world x, y, m"),
            "com": _vec(3, "centre of mass, world, m"),
        },
        "One collocation knot.",
    ),
    SCHEMA_VC: _obj(
        {
            "outputs": {"type": "array", "items": {"type": "string"}},
            "h0": {"type": "array", "items": _vec(NQ), "description": "H0, ny rows of 18"},
            "quadratic": {
                "type": "array",
                "items": _obj({"row": {"type": "integer"}, "i": {"type": "integer"}, "j": {"type": "integer"}, "coef": _num()}),
                "description": "h0[row] += coef * q[i] * q[j]",
            },
            "metrics": {"type": "object", "additionalProperties": _num()},
        },
        "Virtual constraints h0(q) = H0 q + quadratic terms (eq. 29).",
    ),
    SCHEMA_BEZIER: _obj(
        {
            "outputs": {"type": "array", "items": {"type": "string"}},
            "degree": {"type": "integer"},
            "coefficients": {"type": "array", "items": _vec(), "description": "ny rows of degree + 1"},
            "t_start": _num(),
            "duration": _num(),
            "fit_error": _vec(None, "max over the knots of |h0(q_k) - h_d(t_k)| per output"),
        },
        "h_d(t) = sum_k coefficients[:, k] C(M, k) s^k (1 - s)^(M - k), s = (t - t_start) / duration (eq. 45).",
    ),
}


# -- helpers for the pipeline ---------------------------------------------------------
def urdf_sha256(path) -> str:
    """SHA-256 (lowercase hex) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def urdf_ref(path, root) -> dict:
    """The meta's ``urdf`` entry for a model file: its path relative to ``root`` (the
    repository) with forward slashes, and its hash."""
    path, root = Path(path).resolve(), Path(root).resolve()
    return {"file": path.relative_to(root).as_posix(), "sha256": urdf_sha256(path)}


def torso_rotation(q) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of the torso, q[3:6] = yaw, pitch, roll."""
    y, p, r = float(q[3]), float(q[4]), float(q[5])
    cy, sy, cp, sp, cr, sr = math.cos(y), math.sin(y), math.cos(p), math.sin(p), math.cos(r), math.sin(r)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def knot_fields(model, q, zeta_world, wrench, contacts) -> dict:
    """The derived knot fields from the optimiser's variables: ``zeta_torso`` (3, N),
    ``zmp`` (2, N), ``com`` (3, N).

    ``model`` is an ``exo.Model`` of the motion's URDF; ``q`` (18, N), ``zeta_world`` (3, N),
    ``wrench`` (nc, N) in ``contacts`` order. The ZMP (eq. 12-14) is that of the total wrench
    reaching the ground about the world origin: each contact's force at its frame plus its
    moment, and the user's force zeta_world at the torso top (the user's arms pass it to the
    chair), P = (-n_y / f_z, n_x / f_z).
    """
    q, zeta_world, wrench = np.asarray(q, float), np.asarray(zeta_world, float), np.asarray(wrench, float)
    n = q.shape[1]
    out = {"zeta_torso": np.zeros((3, n)), "zmp": np.zeros((2, n)), "com": np.zeros((3, n))}
    for k in range(n):
        qk, zk = q[:, k], zeta_world[:, k]
        out["zeta_torso"][:, k] = torso_rotation(qk).T @ zk
        out["com"][:, k] = model.com(qk)
        f_tot = zk.copy()
        n_tot = np.cross(model.frame_placement(qk, "torso_top")[:3, 3], zk)
        base = 0
        for c in contacts:
            dim = CONTACT_DIMS[c]
            w = wrench[base : base + dim, k]
            p = model.frame_placement(qk, CONTACT_FRAMES[c])[:3, 3]
            f_tot += w[:3]
            n_tot += np.cross(p, w[:3]) + (w[3:6] if dim == 6 else 0.0)
            base += dim
        if not f_tot[2] > 0:
            raise ValueError(f"knot {k}: the total vertical force {f_tot[2]} N is not positive; no ZMP")
        out["zmp"][:, k] = (-n_tot[1] / f_tot[2], n_tot[0] / f_tot[2])
    return out


# -- validation (shared by the writer and the reader) ----------------------------------
class _Check:
    """Validation of one message; errors name the file, the channel, the index and the field."""

    def __init__(self, file, channel, index):
        self.file, self.channel, self.index = file, channel, index

    def fail(self, field, problem):
        raise MotionFileError(self.file, problem, self.channel, self.index, field)

    def get(self, obj, field, path=None):
        path = path or field
        if not isinstance(obj, dict):
            self.fail(path.rsplit(".", 1)[0] if "." in path else path, "expected an object")
        if field not in obj:
            self.fail(path, "missing")
        return obj[field]

    def number(self, value, path, positive=False, nonnegative=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(path, f"expected a number, found {type(value).__name__}")
        if not math.isfinite(value):
            self.fail(path, f"not finite ({value})")
        if positive and not value > 0:
            self.fail(path, f"must be > 0, found {value}")
        if nonnegative and not value >= 0:
            self.fail(path, f"must be >= 0, found {value}")
        return float(value)

    def integer(self, value, path, minimum=0):
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(path, f"expected an integer, found {type(value).__name__}")
        if value < minimum:
            self.fail(path, f"must be >= {minimum}, found {value}")
        return value

    def string(self, value, path, nonempty=True):
        if not isinstance(value, str):
            self.fail(path, f"expected a string, found {type(value).__name__}")
        if nonempty and not value:
            self.fail(path, "empty")
        return value

    def vector(self, value, path, n=None, positive=False, nonnegative=False):
        if not isinstance(value, list):
            self.fail(path, f"expected an array, found {type(value).__name__}")
        if n is not None and len(value) != n:
            self.fail(path, f"expected {n} values, found {len(value)}")
        return [self.number(x, f"{path}[{i}]", positive, nonnegative) for i, x in enumerate(value)]

    def strings(self, value, path, unique=True, nonempty=True):
        if not isinstance(value, list):
            self.fail(path, f"expected an array, found {type(value).__name__}")
        if nonempty and not value:
            self.fail(path, "empty")
        out = [self.string(x, f"{path}[{i}]") for i, x in enumerate(value)]
        if unique:
            for i, x in enumerate(out):
                if x in out[:i]:
                    self.fail(f"{path}[{i}]", f"duplicate name {x!r}")
        return out

    def close(self, a, b, path, what):
        if abs(a - b) > TIME_TOL * max(1.0, abs(a), abs(b)):
            self.fail(path, f"{a!r} does not match {what} {b!r}")


def _polygon(c, value, path):
    if not isinstance(value, list) or len(value) < 3:
        c.fail(path, "expected at least 3 vertices")
    pts = [c.vector(v, f"{path}[{i}]", 2) for i, v in enumerate(value)]
    n = len(pts)
    area = 0.0
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        area += x0 * y1 - x1 * y0
        if (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1) < -1e-12:
            c.fail(f"{path}[{(i + 1) % n}]", "the polygon is not convex and counter-clockwise")
    if not area > 0:
        c.fail(path, "the polygon is not counter-clockwise (or has no area)")
    return pts


def _check_meta(file, meta):
    c = _Check(file, META_TOPIC, 0)
    if not isinstance(meta, dict):
        c.fail(None, "expected a JSON object")
    fmt = c.get(meta, "format")
    if fmt != FORMAT:
        c.fail("format", f"expected {FORMAT!r}, found {fmt!r}")
    version = c.get(meta, "format_version")
    if version != FORMAT_VERSION:
        c.fail("format_version", f"this reader knows version {FORMAT_VERSION}, found {version!r}")
    c.string(c.get(meta, "name"), "name")
    c.string(c.get(meta, "pipeline_version"), "pipeline_version")
    names = c.strings(c.get(meta, "q_names"), "q_names", unique=False)
    if len(names) != NQ:
        c.fail("q_names", f"expected {NQ} values, found {len(names)}")
    for i, (got, want) in enumerate(zip(names, Q_NAMES)):
        if got != want:
            c.fail(f"q_names[{i}]", f"expected {want!r} (exo.JOINT_ORDER), found {got!r}")

    domains = c.get(meta, "domains")
    if not isinstance(domains, list) or not domains:
        c.fail("domains", "expected a non-empty array")
    t_next = 0.0
    seen = []
    for i, d in enumerate(domains):
        p = f"domains[{i}]"
        name = c.string(c.get(d, "name", f"{p}.name"), f"{p}.name")
        if not DOMAIN_NAME.match(name):
            c.fail(f"{p}.name", f"{name!r} is not a channel-safe name ([a-z][a-z0-9_]*)")
        if name in seen:
            c.fail(f"{p}.name", f"duplicate domain {name!r}")
        seen.append(name)
        if c.integer(c.get(d, "index", f"{p}.index"), f"{p}.index") != i:
            c.fail(f"{p}.index", f"expected {i} (the domain's position)")
        t_start = c.number(c.get(d, "t_start", f"{p}.t_start"), f"{p}.t_start")
        c.close(t_start, t_next, f"{p}.t_start", "the end of the previous domain" if i else "the motion start")
        duration = c.number(c.get(d, "duration", f"{p}.duration"), f"{p}.duration", positive=True)
        t_next = t_start + duration
        c.integer(c.get(d, "knots", f"{p}.knots"), f"{p}.knots", minimum=2)
        contacts = c.strings(c.get(d, "contacts", f"{p}.contacts"), f"{p}.contacts")
        for j, name_c in enumerate(contacts):
            if name_c not in CONTACT_DIMS:
                c.fail(f"{p}.contacts[{j}]", f"unknown contact {name_c!r} (known: {', '.join(CONTACT_DIMS)})")
        guard = c.string(c.get(d, "guard", f"{p}.guard"), f"{p}.guard")
        if guard not in GUARDS:
            c.fail(f"{p}.guard", f"unknown guard {guard!r} (known: {', '.join(GUARDS)})")
        last = i == len(domains) - 1
        if (guard == "end") != last:
            c.fail(f"{p}.guard", "the last domain, and only it, has the guard 'end'")
        zmp_polygon = c.string(c.get(d, "zmp_polygon", f"{p}.zmp_polygon"), f"{p}.zmp_polygon")
        if zmp_polygon not in ZMP_POLYGONS:
            c.fail(f"{p}.zmp_polygon", f"unknown ZMP polygon {zmp_polygon!r} (known: {', '.join(ZMP_POLYGONS)})")
        c.integer(c.get(d, "bezier_degree", f"{p}.bezier_degree"), f"{p}.bezier_degree", minimum=1)

    urdf = c.get(meta, "urdf")
    f = c.string(c.get(urdf, "file", "urdf.file"), "urdf.file")
    if f.startswith("/") or "\\" in f or re.match(r"^[A-Za-z]:", f) or PurePosixPath(f).is_absolute():
        c.fail("urdf.file", f"expected a repository-relative path with '/', found {f!r}")
    sha = c.string(c.get(urdf, "sha256", "urdf.sha256"), "urdf.sha256")
    if not re.fullmatch(r"[0-9a-f]{64}", sha):
        c.fail("urdf.sha256", f"expected 64 lowercase hex digits, found {sha!r}")
    user = c.get(meta, "user")
    c.string(c.get(user, "name", "user.name"), "user.name")
    c.number(c.get(user, "mass_kg", "user.mass_kg"), "user.mass_kg", positive=True)
    c.number(c.get(user, "height_m", "user.height_m"), "user.height_m", positive=True)
    c.number(c.get(meta, "chair_height_m"), "chair_height_m", positive=True)
    fr = c.get(meta, "friction")
    for k in ("mu_feet", "mu_chair", "gamma_feet_m"):
        c.number(c.get(fr, k, f"friction.{k}"), f"friction.{k}", nonnegative=True)
    sp = c.get(meta, "support_polygons")
    for k in POLYGONS:
        _polygon(c, c.get(sp, k, f"support_polygons.{k}"), f"support_polygons.{k}")
    c.number(c.get(meta, "chair_force_rate_n_s"), "chair_force_rate_n_s", positive=True)
    final = c.string(c.get(meta, "final_com_polygon"), "final_com_polygon")
    if final not in POLYGONS:
        c.fail("final_com_polygon", f"unknown support polygon {final!r} (known: {', '.join(POLYGONS)})")
    feet = c.get(meta, "feet")
    for k in ("r_sole_m", "l_sole_m"):
        c.vector(c.get(feet, k, f"feet.{k}"), f"feet.{k}", 3)
    c.vector(c.get(meta, "chair_point_m"), "chair_point_m", 3)
    s = c.get(meta, "solver")
    c.string(c.get(s, "name", "solver.name"), "solver.name")
    c.string(c.get(s, "status", "solver.status"), "solver.status")
    c.number(c.get(s, "objective", "solver.objective"), "solver.objective")
    c.integer(c.get(s, "iterations", "solver.iterations"), "solver.iterations")
    c.number(c.get(s, "solve_time_s", "solver.solve_time_s"), "solver.solve_time_s", nonnegative=True)
    ff = c.get(meta, "feedforward_interpolation")
    if ff != FEEDFORWARD_INTERPOLATION:
        c.fail("feedforward_interpolation", f"expected {FEEDFORWARD_INTERPOLATION!r}, found {ff!r}")
    units = c.get(meta, "units")
    if not isinstance(units, dict) or not all(isinstance(v, str) for v in units.values()):
        c.fail("units", "expected an object of strings")


def _check_knots(file, domain, knots, log_times=None):
    """``knots``: the domain's knot messages in file order; ``log_times``: their MCAP log times
    in ns (None when writing: the writer sets them from t)."""
    topic = knot_topic(domain["name"])
    if len(knots) != domain["knots"]:
        raise MotionFileError(file, f"expected {domain['knots']} knots (meta), found {len(knots)}", topic)
    nc = sum(CONTACT_DIMS[n] for n in domain["contacts"])
    sizes = {"q": NQ, "qdot": NQ, "qddot": NQ, "u": NU, "zeta_world": 3, "zeta_torso": 3, "wrench": nc, "zmp": 2, "com": 3}
    previous = None
    for k, m in enumerate(knots):
        c = _Check(file, topic, k)
        if not isinstance(m, dict):
            c.fail(None, "expected a JSON object")
        if c.integer(c.get(m, "index"), "index") != k:
            c.fail("index", f"expected {k} (the knot's position in its channel), found {m['index']}")
        t = c.number(c.get(m, "t"), "t")
        for field, n in sizes.items():
            c.vector(c.get(m, field), field, n)
        if previous is not None and not t > previous:
            c.fail("t", f"knot times are not increasing: {t!r} after {previous!r}")
        previous = t
        if k == 0:
            c.close(t, domain["t_start"], "t", "the domain's t_start")
        if k == len(knots) - 1:
            c.close(t, domain["t_start"] + domain["duration"], "t", "the domain's t_start + duration")
        if log_times is not None and abs(log_times[k] - t * 1e9) > 1e3:
            c.fail("t", f"the log time {log_times[k]} ns is not the knot time {t!r} s")
        zeta = np.asarray(m["zeta_world"])
        expected = torso_rotation(m["q"]).T @ zeta
        if np.max(np.abs(expected - np.asarray(m["zeta_torso"]))) > ZETA_TOL * max(1.0, float(np.max(np.abs(zeta)))):
            c.fail("zeta_torso", "is not R(q)^T zeta_world (R = Rz(yaw) Ry(pitch) Rx(roll))")


def _check_vc(file, domain, m):
    c = _Check(file, vc_topic(domain["name"]), 0)
    if not isinstance(m, dict):
        c.fail(None, "expected a JSON object")
    outputs = c.strings(c.get(m, "outputs"), "outputs")
    ny = len(outputs)
    h0 = c.get(m, "h0")
    if not isinstance(h0, list) or len(h0) != ny:
        c.fail("h0", f"expected {ny} rows (one per output), found {len(h0) if isinstance(h0, list) else type(h0).__name__}")
    for r, row in enumerate(h0):
        c.vector(row, f"h0[{r}]", NQ)
    quad = c.get(m, "quadratic")
    if not isinstance(quad, list):
        c.fail("quadratic", "expected an array")
    for n, term in enumerate(quad):
        p = f"quadratic[{n}]"
        row = c.integer(c.get(term, "row", f"{p}.row"), f"{p}.row")
        if row >= ny:
            c.fail(f"{p}.row", f"{row} is not an output index (ny = {ny})")
        for k in ("i", "j"):
            v = c.integer(c.get(term, k, f"{p}.{k}"), f"{p}.{k}")
            if v >= NQ:
                c.fail(f"{p}.{k}", f"{v} is not a coordinate index (< {NQ})")
        c.number(c.get(term, "coef", f"{p}.coef"), f"{p}.coef")
    metrics = c.get(m, "metrics")
    if not isinstance(metrics, dict):
        c.fail("metrics", "expected an object of numbers")
    for k, v in metrics.items():
        c.number(v, f"metrics.{k}")
    return outputs


def _check_bezier(file, domain, m, outputs):
    c = _Check(file, bezier_topic(domain["name"]), 0)
    if not isinstance(m, dict):
        c.fail(None, "expected a JSON object")
    got = c.strings(c.get(m, "outputs"), "outputs")
    if got != outputs:
        c.fail("outputs", f"expected the virtual constraints' outputs {outputs}, found {got}")
    degree = c.integer(c.get(m, "degree"), "degree", minimum=1)
    if degree != domain["bezier_degree"]:
        c.fail("degree", f"{degree} is not the meta's bezier_degree {domain['bezier_degree']}")
    coef = c.get(m, "coefficients")
    if not isinstance(coef, list) or len(coef) != len(outputs):
        c.fail("coefficients", f"expected {len(outputs)} rows (one per output)")
    for r, row in enumerate(coef):
        c.vector(row, f"coefficients[{r}]", degree + 1)
    c.close(c.number(c.get(m, "t_start"), "t_start"), domain["t_start"], "t_start", "the domain's t_start")
    c.close(c.number(c.get(m, "duration"), "duration"), domain["duration"], "duration", "the domain's duration")
    c.vector(c.get(m, "fit_error"), "fit_error", len(outputs), nonnegative=True)


def _check_all(file, messages, log_times=None):
    """``messages``: topic -> list of decoded messages (file order)."""
    meta = messages[META_TOPIC][0]
    _check_meta(file, meta)
    for d in meta["domains"]:
        name = d["name"]
        _check_knots(file, d, messages[knot_topic(name)], None if log_times is None else log_times[knot_topic(name)])
        outputs = _check_vc(file, d, messages[vc_topic(name)][0])
        _check_bezier(file, d, messages[bezier_topic(name)][0], outputs)


# -- writer -----------------------------------------------------------------------------
def _plain(value):
    """numpy -> plain Python (lists, floats, ints) for JSON."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


KNOT_FIELDS = ("q", "qdot", "qddot", "u", "zeta_world", "zeta_torso", "wrench", "zmp", "com")


def _messages(file, motion):
    """The writer's dict -> topic -> list of messages (plain JSON values)."""
    c = _Check(file, None, None)
    if not isinstance(motion, dict):
        c.fail(None, "the motion must be a dict")
    domains = c.get(motion, "domains")
    if not isinstance(domains, list) or not domains:
        c.fail("domains", "expected a non-empty list")
    meta = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "name": c.get(motion, "name"),
        "pipeline_version": motion.get("pipeline_version", PIPELINE_VERSION),
        "q_names": Q_NAMES,
        "domains": [],
        "urdf": c.get(motion, "urdf"),
        "user": c.get(motion, "user"),
        "chair_height_m": c.get(motion, "chair_height_m"),
        "friction": c.get(motion, "friction"),
        "support_polygons": c.get(motion, "support_polygons"),
        "feet": c.get(motion, "feet"),
        "chair_point_m": c.get(motion, "chair_point_m"),
        "chair_force_rate_n_s": c.get(motion, "chair_force_rate_n_s"),
        "final_com_polygon": c.get(motion, "final_com_polygon"),
        "solver": c.get(motion, "solver"),
        "feedforward_interpolation": FEEDFORWARD_INTERPOLATION,
        "units": UNITS,
    }
    out = {META_TOPIC: [meta]}
    for i, d in enumerate(domains):
        p = f"domains[{i}]"
        name = c.get(d, "name", f"{p}.name")
        knots = c.get(d, "knots", f"{p}.knots")
        t = np.asarray(c.get(knots, "t", f"{p}.knots.t"), dtype=float)
        if t.ndim != 1:
            c.fail(f"{p}.knots.t", f"expected a 1-D array, found shape {t.shape}")
        n = t.shape[0]
        arrays = {}
        for f in KNOT_FIELDS:
            a = np.asarray(c.get(knots, f, f"{p}.knots.{f}"), dtype=float)
            if a.ndim != 2 or a.shape[1] != n:
                c.fail(f"{p}.knots.{f}", f"expected shape (rows, {n}) with one column a knot, found {a.shape}")
            arrays[f] = a
        vc = c.get(d, "virtual_constraints", f"{p}.virtual_constraints")
        bz = c.get(d, "bezier", f"{p}.bezier")
        meta["domains"].append(
            {
                "name": name,
                "index": i,
                "t_start": c.get(d, "t_start", f"{p}.t_start"),
                "duration": c.get(d, "duration", f"{p}.duration"),
                "knots": n,
                "contacts": c.get(d, "contacts", f"{p}.contacts"),
                "guard": c.get(d, "guard", f"{p}.guard"),
                "zmp_polygon": c.get(d, "zmp_polygon", f"{p}.zmp_polygon"),
                "bezier_degree": c.get(bz, "degree", f"{p}.bezier.degree"),
            }
        )
        if not isinstance(name, str) or not DOMAIN_NAME.match(name):
            c.fail(f"{p}.name", f"{name!r} is not a channel-safe name ([a-z][a-z0-9_]*)")
        out[knot_topic(name)] = [
            {"index": k, "t": float(t[k]), **{f: arrays[f][:, k] for f in KNOT_FIELDS}} for k in range(n)
        ]
        out[vc_topic(name)] = [
            {
                "outputs": c.get(vc, "outputs", f"{p}.virtual_constraints.outputs"),
                "h0": c.get(vc, "h0", f"{p}.virtual_constraints.h0"),
                "quadratic": c.get(vc, "quadratic", f"{p}.virtual_constraints.quadratic"),
                "metrics": vc.get("metrics", {}),
            }
        ]
        out[bezier_topic(name)] = [
            {
                "outputs": c.get(vc, "outputs"),
                "degree": c.get(bz, "degree", f"{p}.bezier.degree"),
                "coefficients": c.get(bz, "coefficients", f"{p}.bezier.coefficients"),
                "t_start": d["t_start"],
                "duration": d["duration"],
                "fit_error": c.get(bz, "fit_error", f"{p}.bezier.fit_error"),
            }
        ]
    return {topic: [_plain(m) for m in msgs] for topic, msgs in out.items()}


def _schema_of(topic):
    if topic == META_TOPIC:
        return SCHEMA_META
    return {"knot": SCHEMA_KNOT, "virtual_constraints": SCHEMA_VC, "bezier": SCHEMA_BEZIER}[topic.rsplit("/", 1)[1]]


def _log_time(messages, topic, m) -> int:
    """Log time in ns: knots at their time, a domain's virtual constraints and Bezier at its
    start, the meta at 0."""
    if topic == META_TOPIC:
        return 0
    if "t" in m:
        return round(m["t"] * 1e9)
    domain = topic.split("/")[2]
    starts = {d["name"]: d["t_start"] for d in messages[META_TOPIC][0]["domains"]}
    return round(starts[domain] * 1e9)


def write_motion(path, motion: dict) -> None:
    """Validate ``motion`` and write it to ``path`` (zstd-compressed chunks).

    ``motion`` (numpy arrays or lists; knots are columns, as the optimiser returns them)::

        {
          "name": str,                           # e.g. "chair_to_stand"
          "pipeline_version": str,               # optional, default exo_traj.PIPELINE_VERSION
          "urdf": {"file": str, "sha256": str},  # repo-relative path; see urdf_ref()
          "user": {"name": str, "mass_kg": float, "height_m": float},
          "chair_height_m": float,
          "friction": {"mu_feet": float, "mu_chair": float, "gamma_feet_m": float},
          "support_polygons": {"sp_both", "sp_both_opt", "sp_feet", "sp_feet_opt",
                               "sp_feet_ss": (n, 2) vertices, world x y,
                               counter-clockwise, convex},   # see POLYGONS
          "feet": {"r_sole_m": (3,), "l_sole_m": (3,)},   # sole centres, world
          "chair_point_m": (3,),                  # the sitting point on the chair, world
          "chair_force_rate_n_s": float,          # > 0, Table 10's bound on |dF_chair^z/dt|
          "final_com_polygon": str,               # one of POLYGONS: the last knot's CoM
                                                  # (Table 12)
          "solver": {"name": str, "status": str, "objective": float, "iterations": int,
                     "solve_time_s": float},
          "domains": [                            # in the order the motion runs
            {
              "name": str,                        # [a-z][a-z0-9_]*, e.g. "sitting"
              "t_start": float, "duration": float,   # t_start of domain 0 is 0
              "contacts": [str],                  # Gamma order, from CONTACT_DIMS' names
              "guard": str,                       # one of GUARDS; "end" for the last only
              "zmp_polygon": str,                 # one of ZMP_POLYGONS: where the ZMP stays
              "knots": {
                "t": (N,),                        # s from the motion start, increasing,
                                                  # t[0] = t_start, t[-1] = t_start + duration
                "q", "qdot", "qddot": (18, N), "u": (12, N),
                "zeta_world": (3, N), "zeta_torso": (3, N),   # see knot_fields()
                "wrench": (nc, N),                # nc = sum of the contacts' dimensions
                "zmp": (2, N), "com": (3, N),
              },
              "virtual_constraints": {
                "outputs": [str] (ny), "h0": (ny, 18),
                "quadratic": [{"row": int, "i": int, "j": int, "coef": float}],
                "metrics": {str: float},          # optional
              },
              "bezier": {"degree": int, "coefficients": (ny, degree + 1), "fit_error": (ny,)},
            },
          ],
        }

    Raises ``MotionFileError`` naming the channel and field that is wrong.
    """
    path = Path(path)
    messages = _messages(path, motion)
    _check_all(path, messages)
    with open(path, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        w.start(profile="", library=f"exo_traj.motion_file {PIPELINE_VERSION}")
        schema_ids = {
            name: w.register_schema(name, SCHEMA_ENCODING, json.dumps(schema, sort_keys=True).encode())
            for name, schema in JSON_SCHEMAS.items()
        }
        for topic, msgs in messages.items():
            cid = w.register_channel(topic, MESSAGE_ENCODING, schema_ids[_schema_of(topic)])
            for seq, m in enumerate(msgs):
                ns = _log_time(messages, topic, m)
                data = json.dumps(m, allow_nan=False, separators=(",", ":")).encode()
                w.add_message(cid, log_time=ns, data=data, publish_time=ns, sequence=seq)
        w.finish()


# -- reader -----------------------------------------------------------------------------
def _read_records(path):
    """Schemas, channels and messages (file order) of an MCAP file; MotionFileError if it is
    not one, is truncated or corrupt. An unreadable file (missing, no permission) raises the
    OSError from open()."""
    schemas, channels, messages = {}, {}, []
    with open(path, "rb") as f:
        size = os.fstat(f.fileno()).st_size
        if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise MotionFileError(path, "not an MCAP file (no MCAP magic at its start)")
        f.seek(0)
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append(record)
        except Exception as e:  # whatever the mcap library or a decompressor raises on bad bytes
            # A stream that ran out (EndOfFile, or a short read of the end magic) is truncated;
            # an error before the end of the file is corruption.
            if isinstance(e, EndOfFile) or f.tell() >= size:
                raise MotionFileError(path, "truncated MCAP file (it ends inside a record or before its end magic)") from e
            if isinstance(e, InvalidMagic):
                raise MotionFileError(path, "corrupt MCAP file: no MCAP magic at its end") from e
            raise MotionFileError(path, f"corrupt MCAP file: {type(e).__name__}: {e}") from e
    return schemas, channels, messages


def _decode_file(path):
    schemas, channels, records = _read_records(path)
    by_topic = {}
    for cid, ch in channels.items():
        if ch.topic in by_topic and by_topic[ch.topic] != cid:
            raise MotionFileError(path, "more than one channel has this topic", ch.topic)
        by_topic[ch.topic] = cid
    messages, log_times = {}, {}
    for r in records:
        ch = channels.get(r.channel_id)
        if ch is None:
            raise MotionFileError(path, f"a message refers to the unknown channel id {r.channel_id}")
        messages.setdefault(ch.topic, []).append(r)

    def channel(topic, schema_name, count=None):
        if topic not in by_topic:
            raise MotionFileError(path, "missing channel", topic)
        ch = channels[by_topic[topic]]
        schema = schemas.get(ch.schema_id)
        found = schema.name if schema is not None else "(none)"
        if found != schema_name:
            raise MotionFileError(path, f"expected schema {schema_name!r}, found {found!r}", topic, field="schema")
        if schema.encoding != SCHEMA_ENCODING:
            raise MotionFileError(path, f"expected schema encoding {SCHEMA_ENCODING!r}, found {schema.encoding!r}", topic, field="schema")
        if ch.message_encoding != MESSAGE_ENCODING:
            raise MotionFileError(path, f"expected message encoding {MESSAGE_ENCODING!r}, found {ch.message_encoding!r}", topic, field="message_encoding")
        recs = messages.get(topic, [])
        if count is not None and len(recs) != count:
            raise MotionFileError(path, f"expected {count} message(s), found {len(recs)}", topic)
        decoded = []
        for i, r in enumerate(recs):
            try:
                decoded.append(json.loads(r.data))
            except (ValueError, UnicodeDecodeError) as e:
                raise MotionFileError(path, f"invalid JSON: {e}", topic, i) from e
        messages_out[topic] = decoded
        log_times[topic] = [r.log_time for r in recs]
        return decoded

    messages_out = {}
    meta = channel(META_TOPIC, SCHEMA_META, 1)[0]
    _check_meta(path, meta)
    for d in meta["domains"]:
        channel(knot_topic(d["name"]), SCHEMA_KNOT)
        channel(vc_topic(d["name"]), SCHEMA_VC, 1)
        channel(bezier_topic(d["name"]), SCHEMA_BEZIER, 1)
    _check_all(path, messages_out, log_times)
    return messages_out


def read_motion(path, urdf=None) -> dict:
    """Read and validate a motion file; the dict ``write_motion`` takes (numpy arrays, knots
    as columns), plus ``format_version``, ``q_names``, ``feedforward_interpolation``,
    ``units`` and each domain's ``index``. With ``urdf`` (a path), also check that the file
    was made from that model (its SHA-256). Raises ``MotionFileError``."""
    path = Path(path)
    msgs = _decode_file(path)
    meta = msgs[META_TOPIC][0]
    motion = {
        k: meta[k]
        for k in (
            "name", "pipeline_version", "urdf", "user", "chair_height_m", "friction", "solver",
            "format_version", "q_names", "feedforward_interpolation", "units",
            "chair_force_rate_n_s", "final_com_polygon",
        )
    }
    motion["support_polygons"] = {k: np.asarray(v, dtype=float) for k, v in meta["support_polygons"].items()}
    motion["feet"] = {k: np.asarray(v, dtype=float) for k, v in meta["feet"].items()}
    motion["chair_point_m"] = np.asarray(meta["chair_point_m"], dtype=float)
    motion["domains"] = []
    for d in meta["domains"]:
        knots = msgs[knot_topic(d["name"])]
        vc = msgs[vc_topic(d["name"])][0]
        bz = msgs[bezier_topic(d["name"])][0]
        motion["domains"].append(
            {
                "name": d["name"],
                "index": d["index"],
                "t_start": d["t_start"],
                "duration": d["duration"],
                "contacts": d["contacts"],
                "guard": d["guard"],
                "zmp_polygon": d["zmp_polygon"],
                "knots": {
                    "t": np.array([k["t"] for k in knots]),
                    **{f: np.array([k[f] for k in knots], dtype=float).T for f in KNOT_FIELDS},
                },
                "virtual_constraints": {
                    "outputs": vc["outputs"],
                    "h0": np.asarray(vc["h0"], dtype=float),
                    "quadratic": vc["quadratic"],
                    "metrics": vc["metrics"],
                },
                "bezier": {
                    "degree": bz["degree"],
                    "coefficients": np.asarray(bz["coefficients"], dtype=float),
                    "fit_error": np.asarray(bz["fit_error"], dtype=float),
                    "t_start": bz["t_start"],
                    "duration": bz["duration"],
                },
            }
        )
    if urdf is not None:
        check_urdf(motion, urdf, path)
    return motion


def check_urdf(motion: dict, urdf, file="(motion)") -> None:
    """MotionFileError unless the model file ``urdf`` has the SHA-256 the motion records."""
    found = urdf_sha256(urdf)
    expected = motion["urdf"]["sha256"]
    if found != expected:
        raise MotionFileError(
            file, f"the motion was made from a model with SHA-256 {expected}, {urdf} has {found}", META_TOPIC, 0, "urdf.sha256"
        )
