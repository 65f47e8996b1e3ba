"""From a solved transcription to the writer's dict of `motion_file.write_motion`: knots with
their derived fields (torso-frame user force, ZMP, CoM), the problem data, and the
virtual constraints and Bezier fits of each domain."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import exo

from . import motion_file as mf
from .dynamics import GRAVITY

ROOT = Path(__file__).resolve().parents[2]
SITTING_CONTACTS = ["right_foot", "left_foot", "chair"]
STANDING_CONTACTS = ["right_foot", "left_foot"]


def motion_dict(problem, out: dict, shaping) -> dict:
    """The writer's dict for the solution `out` of `problem` (a `transcription.HybridProblem`).

    `shaping(domain_name, sitting, knots) -> (virtual_constraints, bezier)` supplies the
    virtual-constraint design and the Bezier fit of a domain
    (`virtual_constraints.make_shaping`)."""
    s = problem.s
    model = exo.Model.from_urdf(str(s.urdf))
    domains = []
    t_start = 0.0
    for spec in problem.spec.domains:
        dname = spec.name
        d = out[dname]
        n = d["q"].shape[1]
        duration = float(d["T"])
        contacts = SITTING_CONTACTS if spec.sitting else STANDING_CONTACTS
        knots = {
            "t": t_start + duration * np.arange(n) / (n - 1),
            "q": d["q"],
            "qdot": d["v"],
            "qddot": d["a"],
            "u": d["u"],
            "zeta_world": d["zeta"],
            "wrench": d["gamma"],
        }
        knots.update(mf.knot_fields(model, d["q"], d["zeta"], d["gamma"], contacts))
        vc, bezier = shaping(dname, spec.sitting, knots)
        domains.append(
            {
                "name": dname,
                "t_start": t_start,
                "duration": duration,
                "contacts": contacts,
                "guard": spec.guard,
                "zmp_polygon": spec.zmp_polygon,
                "knots": knots,
                "virtual_constraints": vc,
                "bezier": bezier,
            }
        )
        t_start += duration
    feet = out["feet"]
    return {
        "name": problem.spec.name,
        "urdf": mf.urdf_ref(s.urdf, ROOT),
        "user": {"name": s.user_name, "mass_kg": s.user_mass, "height_m": s.user_height},
        "chair_height_m": s.chair_height,
        "friction": {"mu_feet": s.mu_feet, "mu_chair": s.mu_chair, "gamma_feet_m": s.gamma_feet},
        "support_polygons": problem.polygons(out),
        "feet": {
            "r_sole_m": [feet["x"], -feet["width"] / 2, 0.0],
            "l_sole_m": [feet["x"], feet["width"] / 2, 0.0],
        },
        "chair_point_m": [out["chair_x"], 0.0, s.chair_height],
        "chair_force_rate_n_s": problem.spec.chair_rate_kg_s * GRAVITY,
        "final_com_polygon": problem.spec.final_com_polygon,
        "solver": {
            "name": "ipopt",
            "status": out["status"],
            "objective": out["objective"],
            "iterations": out["iterations"],
            "solve_time_s": out["solve_time_s"],
        },
        "domains": domains,
    }

