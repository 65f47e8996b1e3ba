"""The Bezier stage (bezier_stage.py) on the coarse chair-to-stand: it converges from the
trapezoidal solution, and its knots are samples of its Bezier outputs (values, rates and
accelerations), with the contacts held at position and velocity level, so that the file's
Bezier is exact at the knots."""

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj import bezier, bezier_stage, pipeline  # noqa: E402
from exo_traj import motion_file as mf  # noqa: E402
from exo_traj.virtual_constraints import make_shaping  # noqa: E402


@pytest.fixture(scope="module")
def refined(coarse_solutions, tmp_path_factory):
    problem, out = coarse_solutions["chair-to-stand"]
    p2, out2, shaping = bezier_stage.refine(problem, out, make_shaping(problem.dyn))
    path = tmp_path_factory.mktemp("bezier_stage") / "chair_to_stand.mcap"
    mf.write_motion(path, pipeline.motion_dict(p2, out2, shaping))
    return p2, out2, mf.read_motion(path, urdf=str(problem.s.urdf))


def test_it_converges(refined):
    _, out, _ = refined
    assert out["status"] == "Solve_Succeeded"


def test_the_knots_are_samples_of_the_bezier(refined):
    _, _, back = refined
    for d in back["domains"]:
        kn = d["knots"]
        q, v, a, t = (np.asarray(kn[k]) for k in ("q", "qdot", "qddot", "t"))
        h0 = np.asarray(d["virtual_constraints"]["h0"])
        bz = d["bezier"]
        s = bezier.t_bez(t, t[0], t[-1])
        h, hd, hdd = bezier.evaluate(np.asarray(bz["coefficients"]), s, t[-1] - t[0])
        # Relative 1e-6: the outputs' components off the symmetric subspace are not exactly 0
        # but the design's round-off (singular values of H0 MIRROR_Q up to 3e-7 of the first,
        # bezier_stage.RANK_TOL), and the file's Bezier has none of them.
        scale = max(1.0, np.abs(h).max())
        np.testing.assert_allclose(h0 @ q, h, atol=1e-6 * scale, err_msg=d["name"])
        np.testing.assert_allclose(h0 @ v, hd, atol=1e-5 * scale, err_msg=d["name"])
        np.testing.assert_allclose(h0 @ a, hdd, atol=1e-4 * scale, err_msg=d["name"])
        assert np.max(bz["fit_error"]) < 1e-6 * scale


def test_contacts_hold_at_every_knot(refined):
    problem, _, back = refined
    feet = np.asarray(back["feet"]["l_sole_m"])
    for d in back["domains"]:
        q, v = np.asarray(d["knots"]["q"]), np.asarray(d["knots"]["qdot"])
        for k in range(q.shape[1]):
            pose = np.asarray(problem.dyn.frame("l_sole")[0](q[:, k]))
            np.testing.assert_allclose(pose[:3, 3], feet, atol=1e-8, err_msg=f"{d['name']} knot {k}")
            np.testing.assert_allclose(pose[2, :2], 0.0, atol=1e-8)
            jv = np.asarray(problem.dyn.frame("l_sole")[1](q[:, k])) @ v[:, k]
            np.testing.assert_allclose(jv.ravel(), 0.0, atol=1e-7, err_msg=f"{d['name']} knot {k}")
