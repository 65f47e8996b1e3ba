"""The motion library: both motions optimised over a grid of chair heights for every Table 1
user (trajectories/README.md, "The motion library").

A chain is one (motion, user): its root cell, at ROOT_HEIGHT, is solved as `optimise` does
(the trapezoidal stage from the interpolated guess, the virtual-constraint design, the Bezier
stage); every other height is the same Bezier-stage NLP posed at that height
(`HybridProblem.set_cell`), warm-started from its neighbour towards the root. The cells of a
chain share the root's virtual constraints, so a controller can interpolate neighbouring
cells (their Bezier coefficients, durations, u* and zeta* on the same outputs).

Where the physical floor with the motion's margins (statics.py) is zero, the cell plans no
user force at all (the exoskeleton stands its user up alone, and a user who does not push
changes nothing), else the comfort cap. Elsewhere each hand's force is capped at the paper's
comfort figure, 25.5 N (Sec. V), where the floor is below it; where it is not, or where IPOPT
fails under that cap, at FLOOR_FACTOR times the floor; a cell that fails under every cap is
solved under Table 10's bound alone. Its record says which caps were tried and which held
(None: none).
Chains run on `jobs` local processes, or as Ray tasks (`backend="ray"`: a local instance or a
cluster's, each chain a task retried RAY_RETRIES times if its worker dies; the library
directory must be one every node writes to); a cell's record is journalled as soon as its file
is written, so an interrupted build resumes where it stopped.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from . import bezier_stage, motion_file, motions, pipeline, poses, statics
from .coordinates import ACTUATED_JOINTS
from .transcription import INITIAL_KNEE_DEG, KNEE_MIN, REDUCED, ROOT, HybridProblem, Settings
from .virtual_constraints import make_shaping

FORMAT_VERSION = 1
LIBRARY_DIR = ROOT / "trajectories" / "library"
INDEX = "index.json"
HEIGHTS = (0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75)
"""The grid (m); its spacing was chosen by measurement (trajectories/README.md)."""
ROOT_HEIGHT = 0.60
COMFORT_CAP_N = 25.5
"""Sec. V: the paper's motions keep each hand's force below 25.5 N."""
FLOOR_FACTOR = 1.2
"""Where the floor exceeds the comfort cap, each hand may use this much more than the floor."""
ZERO_FLOOR_N = 0.1
"""A floor below this (a hand, N) is zero: the statics NLP's tolerance leaves 0.002-0.003 N
where the exoskeleton can hold the lift-off alone; the smallest positive floor is 0.27 N."""
ACTIVE_JOINT_RAD = math.radians(0.01)
ACTIVE_SHARE = 1e-3


@dataclass(frozen=True)
class Cell:
    motion: str
    user: str
    chair_height_m: float

    @property
    def file(self) -> str:
        """The cell's MCAP file, relative to the library directory."""
        return f"{self.motion.replace('-', '_')}/{self.user}_{round(1000 * self.chair_height_m):d}mm.mcap"


def chain_order(heights, root: float = ROOT_HEIGHT) -> list[float]:
    """The root, then the heights above it upwards, then those below it downwards: each cell
    after the root has its warm start (the previous cell above or below) solved before it."""
    heights = sorted(heights)
    if root not in heights:
        raise ValueError(f"the grid {heights} must contain the root height {root}")
    return [root] + [h for h in heights if h > root] + sorted((h for h in heights if h < root), reverse=True)


def toward_root(h: float, heights=HEIGHTS, root: float = ROOT_HEIGHT) -> list[float]:
    """The heights between `h` (excluded) and the root (included), nearest first."""
    side = [x for x in sorted(heights) if (root <= x < h) or (h < x <= root)]
    return sorted(side, key=lambda x: abs(x - h))


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def settings_key(settings: Settings, knots) -> dict:
    """What a cell's file depends on beyond its cell: the margins, weights and knots."""
    d = asdict(settings)
    for k in ("urdf", "user_name", "user_mass", "user_height", "chair_height", "user_force_cap_n"):
        d.pop(k)
    d["knots"] = list(knots) if knots else None
    return json.loads(json.dumps(d))


def out_from_motion(problem: HybridProblem, motion: dict) -> dict:
    """A solution dict of `problem` (transcription.HybridProblem.solve's form, both stages)
    read back from a motion file of the same motion and knots: a warm start."""
    out = {"domains": [ds.name for ds in problem.spec.domains]}
    for ds, dom in zip(problem.spec.domains, motion["domains"]):
        if dom["name"] != ds.name or np.shape(dom["knots"]["q"])[1] != ds.knots:
            raise ValueError(f"domain {dom['name']} does not match {ds.name} with {ds.knots} knots")
        kn = {k: np.asarray(v, dtype=float) for k, v in dom["knots"].items()}
        g = kn["wrench"]
        gr = np.vstack([g[6:12], g[12:13], g[14:15]]) if ds.sitting else g[6:12]
        reduced = [
            kn["q"][REDUCED],
            kn["qdot"][REDUCED],
            kn["qddot"][REDUCED],
            kn["u"][:6] / problem._u_scale[:, None],
            kn["zeta_world"][[0, 2]] / problem.user_weight,
            gr / problem.weight,
        ]
        d = {"T": float(dom["duration"]), "reduced": reduced}
        bz = problem.bezier.get(ds.name)
        if bz is not None:
            _, u_r = bezier_stage.output_rows(dom["virtual_constraints"]["h0"])
            d["bezier_reduced"] = u_r.T @ np.asarray(dom["bezier"]["coefficients"], dtype=float)
        out[ds.name] = d
    out["feet"] = {"x": 0.0, "width": 2.0 * float(motion["feet"]["l_sole_m"][1])}
    out["chair_x"] = float(motion["chair_point_m"][0])
    return out


def cell_summary(problem: HybridProblem, motion: dict) -> dict:
    """The index row of a solved cell: duration, pitch acceleration, user force and the
    bounds the motion rides (within 0.01 deg of a joint bound, 0.1 % of a torque or cone)."""
    s, lim = problem.s, problem.limits["joints"]
    active, peak, acc, duration = set(), 0.0, 0.0, 0.0
    for dom, ds in zip(motion["domains"], problem.spec.domains):
        kn = {k: np.asarray(v, dtype=float) for k, v in dom["knots"].items()}
        duration += float(dom["duration"])
        acc = max(acc, float(np.max(np.abs(kn["qddot"][4]))))
        peak = max(peak, float(np.max(np.linalg.norm(kn["zeta_world"], axis=0))) / 2.0)
        for j, jn in enumerate(ACTUATED_JOINTS):
            lo, hi = lim[jn]["opt_lower_rad"] + s.joint_margin, lim[jn]["opt_upper_rad"] - s.joint_margin
            q = kn["q"][6 + j]
            if np.any(q <= lo + ACTIVE_JOINT_RAD) or np.any(q >= hi - ACTIVE_JOINT_RAD):
                active.add(f"joint {jn}")
            t = s.torque_share * (lim[jn]["torque_nominal_nm"] if "ankle" in jn else lim[jn]["torque_max_nm"])
            if np.any(np.abs(kn["u"][j]) >= t * (1 - ACTIVE_SHARE)):
                active.add(f"torque {jn}")
        g = kn["wrench"]
        for foot, base in (("right", 0), ("left", 6)):
            fz = g[base + 2]
            cone = s.friction_share * s.mu_feet * fz / math.sqrt(2)
            if np.any(np.maximum(np.abs(g[base]), np.abs(g[base + 1])) >= cone * (1 - ACTIVE_SHARE) - 1e-9):
                active.add(f"friction {foot} foot")
        if ds.sitting:
            fz = g[14]
            cone = s.friction_share * s.mu_chair * fz / math.sqrt(2)
            live = fz > 1e-6 * problem.weight
            if np.any(np.abs(g[12][live]) >= cone[live] * (1 - ACTIVE_SHARE)):
                active.add("friction chair")
    return {
        "duration_s": duration,
        "max_abs_pitch_acc_deg_s2": math.degrees(acc),
        "peak_user_force_hand_n": peak,
        "active_bounds": sorted(active),
    }


def floors(settings: Settings, heights) -> dict:
    """The physical floor a hand at each height with the motion's CoP and joint margins, N
    (None where no seated posture satisfies the bounds); one statics NLP."""
    problem = statics.Statics(settings, settings.foot_cop_margin, settings.joint_margin)
    out = {}
    for h in heights:
        try:
            out[h] = problem.solve(h).per_hand_n
        except RuntimeError:
            out[h] = None
    return out


def initial_knee_min(h: float) -> float | None:
    """The initial knee's lower bound at chair height `h` (rad; None: Table 12's 60 deg).

    Table 12's 60-110 deg is the start on the paper's chair (0.60 m, the root). On a higher
    chair a seated person's knee opens, and holding it at 60 deg pins the start to the joint
    bounds: on the nominal model at 0.65 m the seated pose with the knee at 60 deg or more has
    the ankle on its Table 7 bound (less the margin), and the motion then needed 42.7 N a hand
    against a floor of 0 (chair-to-stand; no cap held), User 3's 40.7 N against 9.3; from 0.70 m
    (User 1: 0.65 m) no such pose exists at all. Above the root the chair sets the knee: its
    minimum is Table 10's 15 deg."""
    return float(KNEE_MIN) if h > ROOT_HEIGHT + 1e-9 else None


def caps_for(floor_hand_n: float | None) -> list[float]:
    """The caps on each hand's force to try, in order, at a cell whose floor is
    `floor_hand_n` (module docs): none at all where the floor is zero, the comfort cap where
    the floor is below it, then FLOOR_FACTOR times the floor where that is above the comfort
    cap."""
    caps = [0.0] if floor_hand_n is not None and floor_hand_n < ZERO_FLOOR_N else []
    if not (floor_hand_n is not None and floor_hand_n >= COMFORT_CAP_N):
        caps.append(COMFORT_CAP_N)
    if floor_hand_n is not None and FLOOR_FACTOR * floor_hand_n > COMFORT_CAP_N:
        caps.append(FLOOR_FACTOR * floor_hand_n)
    return caps


def _journal(directory: Path, cell: Cell) -> Path:
    return directory / ".journal" / (cell.file[: -len(".mcap")] + ".json")


def done_record(directory: Path, cell: Cell, key: dict, index: dict | None) -> dict | None:
    """The record of `cell` if its file is built with `key` and unchanged since (journal or
    index); else None."""
    candidates = []
    j = _journal(directory, cell)
    if j.is_file():
        candidates.append(json.loads(j.read_text()))
    if index is not None and index.get("settings") == key:
        candidates += [r for r in index["cells"] if (r["motion"], r["user"], r["chair_height_m"]) == (cell.motion, cell.user, cell.chair_height_m)]
    path = directory / cell.file
    for rec in candidates:
        if rec.get("settings", key) != key:
            continue
        if rec["status"] != "solved":
            return rec  # it failed under Table 10's bound alone, the loosest of any rule
        # Solved under today's cap rule: the caps it tried are the rule's, up to the one that held.
        tried, rule = rec.get("caps_tried"), caps_for(rec.get("floor_hand_n")) + [None]
        if tried is None or tried != rule[: len(tried)] or tried[-1] != rec.get("user_force_cap_hand_n"):
            continue
        if path.is_file() and _sha256(path) == rec["sha256"]:
            return rec
    return None


def _write_journal(directory: Path, cell: Cell, record: dict) -> None:
    j = _journal(directory, cell)
    j.parent.mkdir(parents=True, exist_ok=True)
    tmp = j.with_suffix(".tmp")
    tmp.write_text(json.dumps(record, indent=1))
    os.replace(tmp, j)


def build_chain(motion: str, user: str, settings: Settings, directory: Path, heights=HEIGHTS, knots=None, log=print) -> list[dict]:
    """Builds (or resumes) the chain of `motion` for `user` (`settings` carries the user and
    the margins); returns its cells' records in chain order."""
    directory = Path(directory)
    key = settings_key(settings, knots)
    index = read_index(directory) if (directory / INDEX).is_file() else None
    spec = motions.MOTIONS[motion](knots) if knots else motions.MOTIONS[motion]()
    records, stage, previous, solved, floor_of = [], None, {}, {}, None
    capped = replace(settings, user_force_cap_n=COMFORT_CAP_N)
    for h in chain_order(heights):
        cell = Cell(motion, user, h)
        rec = done_record(directory, cell, key, index)
        if rec is not None:
            log(f"{motion} {user} {h:.2f} m: done ({rec['status']})")
            records.append(rec)
            if rec["status"] == "solved":
                solved[h] = directory / cell.file
            continue
        t0 = time.perf_counter()
        if floor_of is None:
            floor_of = floors(settings, heights)
        floor, knee0 = floor_of[h], initial_knee_min(h)
        caps = caps_for(floor)
        # The warm start: the nearest solved cell towards the root.
        src = next((x for x in toward_root(h, heights) if x in solved), None)
        path = directory / cell.file
        path.parent.mkdir(parents=True, exist_ok=True)
        rec = {
            "motion": motion,
            "user": user,
            "chair_height_m": h,
            "file": cell.file,
            "settings": key,
            "floor_hand_n": floor,
            "initial_knee_min_deg": math.degrees(knee0) if knee0 is not None else INITIAL_KNEE_DEG[0],
        }
        try:
            if stage is None:  # the root, or a resumed chain's first cell to build
                if h == ROOT_HEIGHT:
                    stage, out, cap_used = _solve_root(spec, replace(capped, chair_height=h), caps, knee0)
                    rec["warm_start_from_m"] = None
                elif ROOT_HEIGHT not in solved:
                    raise RuntimeError("the chain's root cell failed")
                else:
                    stage = _stage_from_file(spec, capped, solved[ROOT_HEIGHT])
                    previous = _previous(stage, solved, src)
            if h != ROOT_HEIGHT:
                warm = previous.get(src) or _previous(stage, solved, src)[src]
                out, cap_used = _solve_cell(stage, h, caps, warm, knee0)
                rec["warm_start_from_m"] = src
            motion_dict = pipeline.motion_dict(stage.problem, out, stage.shaping(out, remeasure=h != ROOT_HEIGHT))
            motion_file.write_motion(path, motion_dict)
            previous[h] = out
            solved[h] = path
            rec.update(
                status="solved",
                sha256=_sha256(path),
                ipopt_status=out["status"],
                iterations=out["iterations"],
                solve_time_s=out["solve_time_s"],
                build_time_s=time.perf_counter() - t0,
                user_force_cap_hand_n=cap_used,
                caps_tried=caps_tried(caps, cap_used),
                **cell_summary(stage.problem, motion_dict),
            )
            log(f"{motion} {user} {h:.2f} m: {out['status']}, {out['iterations']} iterations, {rec['build_time_s']:.1f} s")
        except RuntimeError as err:
            rec.update(status="failed", reason=_reason(err), build_time_s=time.perf_counter() - t0)
            log(f"{motion} {user} {h:.2f} m: failed: {rec['reason']}")
            if stage is None:  # the root failed: the chain cannot go on
                records.append(rec)
                _write_journal(directory, cell, rec)
                for rest in chain_order(heights)[len(records) :]:
                    r = {"motion": motion, "user": user, "chair_height_m": rest, "file": Cell(motion, user, rest).file, "settings": key}
                    r.update(status="failed", reason="the chain's root cell failed", build_time_s=0.0)
                    records.append(r)
                    _write_journal(directory, Cell(motion, user, rest), r)
                return records
        records.append(rec)
        _write_journal(directory, cell, rec)
    return records


def _solve_root(spec, settings: Settings, caps: list[float], knee0: float | None):
    """The root cell as `optimise` solves it (its first stage under the loosest cap);
    returns (stage, solution, the cap used)."""
    problem = HybridProblem(spec, replace(settings, user_force_cap_n=caps[-1] if caps else COMFORT_CAP_N))
    problem.set_cell(settings.chair_height, caps[-1] if caps else problem.user_weight, knee0)
    bounds = [(problem.limits["joints"][j]["opt_lower_rad"], problem.limits["joints"][j]["opt_upper_rad"]) for j in ACTUATED_JOINTS]
    seated = poses.seated(problem.dyn, settings.chair_height, bounds)
    standing = poses.standing(problem.dyn, bounds)
    stage1 = problem.solve(seated, standing)
    designs = bezier_stage.designs_of(problem, stage1, make_shaping(problem.dyn))
    stage = bezier_stage.BezierStage(spec, replace(settings, user_force_cap_n=COMFORT_CAP_N), designs)
    out, cap = _solve_cell(stage, settings.chair_height, caps, stage1, knee0)
    return stage, out, cap


WARM_MAX_ITER = 1000
"""IPOPT's iteration limit on a Bezier-stage solve of the library (a cold first stage has
3000): the committed cells took 9-43 iterations (95 once); an infeasible one should not take
minutes to say so."""


def _solve_cell(stage, h: float, caps: list[float], warm: dict, knee0: float | None):
    """The stage at height h under the first of `caps` (each hand, N) IPOPT solves, else
    with the cap at the user's whole weight (Table 10's bound alone). Returns (solution,
    the cap used, None for none)."""
    for cap in caps:
        stage.problem.set_cell(h, cap, knee0)
        try:
            return stage.solve(warm, max_iter=WARM_MAX_ITER), cap
        except RuntimeError:
            pass
    stage.problem.set_cell(h, stage.problem.user_weight, knee0)
    return stage.solve(warm, max_iter=WARM_MAX_ITER), None


def caps_tried(caps: list[float], cap_used: float | None) -> list:
    """The caps `_solve_cell` tried, in order, to the one that held (None: Table 10's bound)."""
    return caps[: caps.index(cap_used) + 1] if cap_used in caps else caps + [None]


def _reason(err: Exception) -> str:
    """IPOPT's return status out of casadi's message, else the message's first line."""
    text = str(err)
    marker = "return_status is '"
    if marker in text:
        return "IPOPT: " + text.split(marker, 1)[1].split("'", 1)[0]
    return text.splitlines()[0][:200] if text else type(err).__name__


def _stage_from_file(spec, settings: Settings, root_file: Path):
    """The chain's Bezier stage rebuilt from its root cell's file (a resumed chain)."""
    root = motion_file.read_motion(root_file)
    designs = {d["name"]: d["virtual_constraints"] for d in root["domains"]}
    return bezier_stage.BezierStage(spec, replace(settings, chair_height=float(root["chair_height_m"])), designs)


def _previous(stage, solved: dict, h: float) -> dict:
    return {h: out_from_motion(stage.problem, motion_file.read_motion(solved[h]))}


def read_index(directory: Path = LIBRARY_DIR) -> dict:
    return json.loads((Path(directory) / INDEX).read_text())


def write_index(directory: Path, settings_keys: dict, records: list[dict], heights) -> Path:
    """index.json: the grid, the settings and one record a cell (sorted)."""
    keys = {json.dumps(k, sort_keys=True) for k in settings_keys.values()}
    if len(keys) != 1:
        raise ValueError("the chains were built with different settings")
    cells = sorted(records, key=lambda r: (r["motion"], r["user"], r["chair_height_m"]))
    index = {
        "format_version": FORMAT_VERSION,
        "generator": "python -m exo_traj library",
        "heights_m": sorted(heights),
        "root_height_m": ROOT_HEIGHT,
        "comfort_cap_hand_n": COMFORT_CAP_N,
        "floor_factor": FLOOR_FACTOR,
        "zero_floor_hand_n": ZERO_FLOOR_N,
        "settings": next(iter(settings_keys.values())),
        "cells": [{k: v for k, v in r.items() if k != "settings"} for r in cells],
    }
    path = Path(directory) / INDEX
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(index, indent=1) + "\n")
    os.replace(tmp, path)
    return path


def _chain_job(args):
    motion, user, settings, directory, heights, knots = args
    lines = []
    records = build_chain(motion, user, settings, directory, heights, knots, log=lines.append)
    return motion, user, settings_key(settings, knots), records, lines


RAY_RETRIES = 3
"""Retries of a chain's Ray task whose worker died."""


def _ray_results(work, address):
    """Each chain's result as its Ray task finishes, on the instance at `address` (None: this
    process's own, else a new local one, which is shut down at the end)."""
    import ray

    started = not ray.is_initialized()
    if started:
        # The workers import this package from the driver's copy, with one BLAS thread (see
        # __main__.py), on a cluster too.
        env = {"py_modules": [str(Path(__file__).resolve().parent)], "env_vars": {v: "1" for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}}
        ray.init(address=address, runtime_env=env)
    try:
        task = ray.remote(max_retries=RAY_RETRIES)(_chain_job)
        pending = [task.remote(w) for w in work]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()


def build(
    chains: list[tuple[str, Settings]],
    directory: Path,
    jobs: int,
    heights=HEIGHTS,
    knots=None,
    log=print,
    backend: str = "local",
    address: str | None = None,
) -> dict:
    """Builds every chain (motion, settings of its user) on `jobs` local processes, or on Ray
    (`backend="ray"`, the instance at `address`), and writes the index; returns it."""
    if backend not in ("local", "ray"):
        raise ValueError(f"backend {backend!r}: expected 'local' or 'ray'")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    work = [(m, s.user_name, s, directory, tuple(heights), knots) for m, s in chains]
    keys, records = {}, []
    pool = None
    if backend == "ray":
        results = _ray_results(work, address)
    elif jobs <= 1:
        results = (_chain_job(w) for w in work)
    else:
        pool = ProcessPoolExecutor(max_workers=jobs)
        results = (f.result() for f in as_completed([pool.submit(_chain_job, w) for w in work]))
    for motion, user, key, recs, lines in results:
        for line in lines:
            log(line)
        keys[(motion, user)] = key
        records += recs
    if pool is not None:
        pool.shutdown()
    write_index(directory, keys, records, heights)
    journal = directory / ".journal"
    if journal.is_dir():
        for f in sorted(journal.rglob("*.json"), reverse=True):
            f.unlink()
        for d in sorted((p for p in journal.rglob("*") if p.is_dir()), reverse=True):
            d.rmdir()
        journal.rmdir()
    return read_index(directory)
