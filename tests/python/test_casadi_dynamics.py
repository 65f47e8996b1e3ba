"""The CasADi dynamics of the motion pipeline (trajectories/exo_traj, adam-robotics mapped to
our ZYX-Euler coordinates) against exo's own Rust dynamics (exo-py), at random states.

Tolerance: max|casadi - exo| <= 1e-9 * max(1, max|exo|) over each whole result.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

import exo

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj.dynamics import Dynamics  # noqa: E402

URDFS = sorted((ROOT / "assets" / "urdf").glob("exo_*.urdf"))
FRAMES = ["l_sole", "r_sole", "sitting_point", "torso_top", "l_sole_fl", "r_sole_rr"]
TOL = 1e-9


def close(a, b):
    a = np.asarray(a, dtype=float).reshape(np.shape(b))
    scale = max(1.0, float(np.max(np.abs(b))))
    err = float(np.max(np.abs(a - b)))
    assert err <= TOL * scale, f"max error {err:.3e} > {TOL:.0e} * {scale:.3e}"


def states(seed, n=4):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.uniform(-0.6, 0.6, 18)
        q[0:3] = rng.uniform(-1.0, 1.0, 3)
        yield q, rng.uniform(-2.0, 2.0, 18)


@pytest.fixture(scope="module", params=URDFS, ids=[p.stem for p in URDFS])
def pair(request):
    return exo.Model.from_urdf(str(request.param)), Dynamics(request.param)


def test_there_are_models():
    assert len(URDFS) == 4


def test_mass(pair):
    m, d = pair
    assert abs(d.mass - m.mass) <= TOL * m.mass


def test_joint_space_terms(pair):
    m, d = pair
    for k, (q, v) in enumerate(states(10)):
        close(d.mass_matrix(q), m.crba(q))
        close(d.bias(q, v), m.nonlinear_effects(q, v))
        close(d.gravity_torques(q), m.gravity(q))


def test_center_of_mass(pair):
    m, d = pair
    for q, v in states(11):
        close(d.com(q), m.com(q))
        close(d.com_jacobian(q), m.com_jacobian(q))
        close(d.com_jdot_v(q, v), m.com_jdot_qdot(q, v))


@pytest.mark.parametrize("frame", FRAMES)
def test_frames(pair, frame):
    m, d = pair
    placement, jacobian, jdot_v = d.frame(frame)
    for q, v in states(12):
        close(placement(q), m.frame_placement(q, frame))
        close(jacobian(q), m.frame_jacobian(q, frame))
        close(jdot_v(q, v), m.frame_jdot_qdot(q, v, frame))


def test_equations_of_motion_agree_with_aba(pair):
    """D qddot + h = B u with qddot from exo's ABA: the CasADi terms give the same dynamics."""
    m, d = pair
    rng = np.random.default_rng(13)
    for q, v in states(13, 2):
        tau = np.concatenate([np.zeros(6), rng.uniform(-50, 50, 12)])
        a = m.aba(q, v, tau)
        close(np.asarray(d.mass_matrix(q)) @ a + np.asarray(d.bias(q, v)).ravel(), tau)
