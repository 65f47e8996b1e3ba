"""The Bezier stage: the motion re-optimised on its own virtual constraints (the FROST way).

The first solve (transcription.py, trapezoidal rule) leaves h0(q(t)) a free trajectory, which
a degree 5-6 Bezier fits poorly in acceleration (up to the accelerations' whole range on the
standing domains): a controller tracking the fit then asks for other torques than the optimum's
and, where the optimum rides a bound, for infeasible ones. So, as FROST does:

1. design the virtual constraints of every domain on the first solution (virtual_constraints);
2. solve again, warm-started, with each domain's outputs equal to a Bezier polynomial whose
   coefficients are decision variables: at every knot h0(q), its rate and its acceleration
   equal the Bezier's (transcription.HybridProblem's `bezier` argument). The knots are then
   samples of the Bezier motion itself, and the file's Bezier is exact at them.

Symmetry: the problem is solved on the sagittal half q = MIRROR_Q q_r. On such q the outputs
H0 q span only r directions (r = 1 sitting, 3 standing: the designs are mirror-equivariant),
H0 MIRROR_Q = U S V^T; the stage poses the r outputs P q_r = U_r^T H0 MIRROR_Q q_r on a Bezier
B_r, and the file gets the full outputs' Bezier U_r B_r (the other directions are 0 on a
symmetric motion). Linear outputs only (quadratic terms would need the same on q^2 terms).
"""

from __future__ import annotations

import numpy as np

from . import bezier as bz
from .transcription import MIRROR_Q, HybridProblem

RANK_TOL = 1e-4
"""Relative singular-value cut of H0 MIRROR_Q: the symmetric directions are above 0.04, the
others (zero but for the design's round-off) below 3e-7 on the committed designs."""


def output_rows(h0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(P, U_r) of the outputs H0 (ny x 18) on the reduced coordinates (module docs)."""
    m = np.asarray(h0, dtype=float) @ MIRROR_Q
    u, sv, vt = np.linalg.svd(m)
    r = int(np.sum(sv > RANK_TOL * sv[0]))
    u_r = u[:, :r]
    return u_r.T @ m, u_r


def refine(problem: HybridProblem, out: dict, shaping, print_level: int = 0):
    """The Bezier stage from the solution `out` of `problem`. `shaping` designs the virtual
    constraints (virtual_constraints.make_shaping). Returns (problem, solution, shaping) for
    pipeline.motion_dict: the refined problem, its solution and a shaping that hands out the
    designed constraints with the solved Bezier."""
    designs, bezier = {}, {}
    t_start = 0.0
    for spec in problem.spec.domains:
        d = out[spec.name]
        n = d["q"].shape[1]
        knots = {"t": t_start + d["T"] * np.arange(n) / (n - 1), "q": d["q"], "qdot": d["v"]}
        vc, _ = shaping(spec.name, spec.sitting, knots)
        if vc["quadratic"]:
            raise ValueError(f"{spec.name}: the Bezier stage takes linear outputs only")
        p, u_r = output_rows(vc["h0"])
        degree = bz.DEGREE["sitting" if spec.sitting else "standing"]
        designs[spec.name] = (vc, u_r, degree)
        bezier[spec.name] = {"P": p, "degree": degree}
        t_start += d["T"]
    refined = HybridProblem(problem.spec, problem.s, bezier=bezier)
    solution = refined.solve(warm=out, print_level=print_level)

    def solved_shaping(domain: str, sitting: bool, knots: dict):
        vc, u_r, degree = designs[domain]
        coeffs = u_r @ solution[domain]["bezier_reduced"]
        t = np.asarray(knots["t"], dtype=float)
        values = np.asarray(vc["h0"]) @ np.asarray(knots["q"])
        msg = {"degree": degree, "coefficients": coeffs, "fit_error": bz.fit_error(coeffs, t, values)["max"]}
        return vc, msg

    return refined, solution, solved_shaping
