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
from .virtual_constraints import remeasured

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


class BezierStage:
    """The Bezier-stage NLP of a motion on fixed virtual-constraint designs.

    `designs`: domain name -> the motion file's virtual_constraints message (linear outputs).
    Built once, it is solved again at other chair heights (`problem.set_cell`) on the same
    outputs, which is what lets a controller interpolate between neighbouring cells of a
    motion library (library.py)."""

    def __init__(self, spec, settings, designs: dict):
        self.designs, bezier = {}, {}
        for ds in spec.domains:
            vc = designs[ds.name]
            if vc["quadratic"]:
                raise ValueError(f"{ds.name}: the Bezier stage takes linear outputs only")
            p, u_r = output_rows(vc["h0"])
            degree = bz.DEGREE["sitting" if ds.sitting else "standing"]
            self.designs[ds.name] = (vc, u_r, degree, ds.sitting)
            bezier[ds.name] = {"P": p, "degree": degree}
        self.problem = HybridProblem(spec, settings, bezier=bezier)

    def solve(self, warm: dict, print_level: int = 0, max_iter: int = 3000) -> dict:
        """The stage's solution from `warm`, a solution of either stage of the same motion."""
        return self.problem.solve(warm=warm, print_level=print_level, max_iter=max_iter)

    def shaping(self, solution: dict, remeasure: bool = False):
        """pipeline.motion_dict's shaping of `solution`: the designs with its Bezier. With
        `remeasure` the designs' metrics are evaluated on this solution's knots (a design
        made on another cell's motion)."""

        def solved_shaping(domain: str, sitting: bool, knots: dict):
            vc, u_r, degree, _ = self.designs[domain]
            if remeasure:
                t = np.asarray(knots["t"], dtype=float)
                vc = remeasured(self.problem.dyn, vc, knots["q"], knots["qdot"], float(t[-1] - t[0]), sitting)
            coeffs = u_r @ solution[domain]["bezier_reduced"]
            t = np.asarray(knots["t"], dtype=float)
            values = np.asarray(vc["h0"]) @ np.asarray(knots["q"])
            msg = {"degree": degree, "coefficients": coeffs, "fit_error": bz.fit_error(coeffs, t, values)["max"]}
            return vc, msg

        return solved_shaping


def designs_of(problem: HybridProblem, out: dict, shaping) -> dict:
    """The virtual constraints `shaping` designs on each domain of a first-stage solution."""
    designs, t_start = {}, 0.0
    for spec in problem.spec.domains:
        d = out[spec.name]
        n = d["q"].shape[1]
        knots = {"t": t_start + d["T"] * np.arange(n) / (n - 1), "q": d["q"], "qdot": d["v"]}
        designs[spec.name], _ = shaping(spec.name, spec.sitting, knots)
        t_start += d["T"]
    return designs


def refine(problem: HybridProblem, out: dict, shaping, print_level: int = 0):
    """The Bezier stage from the first-stage solution `out` of `problem`. `shaping` designs
    the virtual constraints (virtual_constraints.make_shaping). Returns (problem, solution,
    shaping) for pipeline.motion_dict: the refined NLP, its solution and a shaping that hands
    out the designed constraints with the solved Bezier."""
    stage = BezierStage(problem.spec, problem.s, designs_of(problem, out, shaping))
    solution = stage.solve(out, print_level=print_level)
    return stage.problem, solution, stage.shaping(solution)
