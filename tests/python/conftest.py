"""Shared pytest setup for the Python tests.

OpenBLAS threads: the design code (trajectories/exo_traj/virtual_constraints.py) does many
small dense factorisations (about 100 x 100). On a loaded 2-core machine, multi-threaded
OpenBLAS made them 10-20x slower than one thread. This runs before any test module imports
numpy; an explicit setting in the environment still wins.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# Coarse grids: each motion solves in CI time (about 10-20 s here). The crouch's standing
# domains need 12 and 22 knots for the trapezoidal rule's O(h^2) contact drift to stay within
# test_transcription's bounds on the soles centred under the standing CoM (6, 8, 14 knots:
# 8.2 mm and 2.7e-3 m/s; 6, 12, 22: 4.7 mm and 1.5e-3 m/s).
COARSE_KNOTS = {"chair-to-stand": (6, 14), "chair-to-crouch-to-stand": (6, 12, 22)}


@pytest.fixture(scope="session")
def coarse_solutions():
    """motion name -> (problem, solution) of the coarse nominal optimisations, solved once."""
    sys.path.insert(0, str(ROOT / "trajectories"))
    from exo_traj import motions, poses
    from exo_traj.coordinates import ACTUATED_JOINTS
    from exo_traj.transcription import HybridProblem

    limits = json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())["joints"]
    bounds = [(limits[j]["opt_lower_rad"], limits[j]["opt_upper_rad"]) for j in ACTUATED_JOINTS]
    solved = {}
    for name, knots in COARSE_KNOTS.items():
        problem = HybridProblem(motions.MOTIONS[name](knots))
        seated = poses.seated(problem.dyn, problem.s.chair_height, bounds)
        out = problem.solve(seated, poses.standing(problem.dyn, bounds))
        solved[name] = (problem, out)
    return solved
