"""Shared pytest setup for the Python tests.

OpenBLAS threads: the design code (trajectories/exo_traj/virtual_constraints.py) does many
small dense factorisations (about 100 x 100). On a loaded 2-core machine, multi-threaded
OpenBLAS made them 10-20x slower than one thread. This runs before any test module imports
numpy; an explicit setting in the environment still wins.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
