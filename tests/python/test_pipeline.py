"""End to end on the coarse chair-to-stand: optimise, design the virtual constraints, fit the
Bezier polynomials, write the MCAP motion file and read it back."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import exo

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj import bezier, pipeline, poses  # noqa: E402
from exo_traj.virtual_constraints import make_shaping  # noqa: E402
from exo_traj import motion_file as mf  # noqa: E402
from exo_traj.chair_to_stand import ChairToStand, Settings  # noqa: E402

LIMITS = json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())["joints"]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    problem = ChairToStand(Settings(knots_sit=6, knots_stand=10))
    bounds = [(LIMITS[j]["opt_lower_rad"], LIMITS[j]["opt_upper_rad"]) for j in exo.JOINT_ORDER[6:]]
    out = problem.solve(poses.seated(problem.dyn, 0.6, bounds), poses.standing(problem.dyn, bounds))
    motion = pipeline.motion_dict("chair_to_stand", problem, out, make_shaping(problem.dyn))
    path = tmp_path_factory.mktemp("motion") / "chair_to_stand.mcap"
    mf.write_motion(path, motion)
    return problem, out, motion, mf.read_motion(path, urdf=str(problem.s.urdf))


def test_domains_and_guards(written):
    _, out, _, back = written
    assert [d["name"] for d in back["domains"]] == ["sitting", "standing"]
    assert [d["guard"] for d in back["domains"]] == ["chair_fz_zero", "end"]
    assert back["domains"][0]["duration"] == pytest.approx(float(out["sitting"]["T"]))
    assert back["domains"][1]["t_start"] == pytest.approx(float(out["sitting"]["T"]))


def test_knots_round_trip(written):
    _, out, _, back = written
    for d in back["domains"]:
        sol = out[d["name"]]
        np.testing.assert_array_equal(np.asarray(d["knots"]["q"]), sol["q"])
        np.testing.assert_array_equal(np.asarray(d["knots"]["u"]), sol["u"])
        np.testing.assert_array_equal(np.asarray(d["knots"]["wrench"]), sol["gamma"])


def test_virtual_constraints_and_bezier(written):
    _, _, _, back = written
    counts = {"sitting": 3, "standing": 6}  # rank of R22 (Appendix B) in each domain
    for d in back["domains"]:
        vc, bz = d["virtual_constraints"], d["bezier"]
        h0 = np.asarray(vc["h0"])
        assert h0.shape == (counts[d["name"]], 18)
        q = np.asarray(d["knots"]["q"])
        values = h0 @ q
        for row in vc["quadratic"]:
            values[row["row"]] += row["coef"] * q[row["i"]] * q[row["j"]]
        s = bezier.t_bez(np.asarray(d["knots"]["t"]), d["t_start"], d["t_start"] + d["duration"])
        fitted, _, _ = bezier.evaluate(np.asarray(bz["coefficients"]), s, d["duration"])
        err = np.max(np.abs(fitted - values), axis=1)
        np.testing.assert_allclose(err, np.asarray(bz["fit_error"]), rtol=1e-9, atol=1e-12)
        assert bz["degree"] == (5 if d["name"] == "sitting" else 6)
