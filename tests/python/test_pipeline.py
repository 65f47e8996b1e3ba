"""End to end on the coarse motions: optimise, design the virtual constraints, fit the
Bezier polynomials, write the MCAP motion file and read it back."""

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj import bezier, pipeline  # noqa: E402
from exo_traj.virtual_constraints import make_shaping  # noqa: E402
from exo_traj import motion_file as mf  # noqa: E402


@pytest.fixture(scope="module")
def written(coarse_solutions, tmp_path_factory):
    problem, out = coarse_solutions["chair-to-stand"]
    motion = pipeline.motion_dict(problem, out, make_shaping(problem.dyn))
    path = tmp_path_factory.mktemp("motion") / "chair_to_stand.mcap"
    mf.write_motion(path, motion)
    return problem, out, motion, mf.read_motion(path, urdf=str(problem.s.urdf))


def test_domains_and_guards(written):
    _, out, _, back = written
    assert [d["name"] for d in back["domains"]] == ["sitting", "standing"]
    assert [d["guard"] for d in back["domains"]] == ["chair_fz_zero", "end"]
    assert [d["zmp_polygon"] for d in back["domains"]] == ["sp_both_opt", "sp_both_opt"]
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


def test_crouch_motion_file(coarse_solutions, tmp_path):
    problem, out = coarse_solutions["chair-to-crouch-to-stand"]
    path = tmp_path / "chair_to_crouch_to_stand.mcap"
    mf.write_motion(path, pipeline.motion_dict(problem, out, make_shaping(problem.dyn)))
    back = mf.read_motion(path, urdf=str(problem.s.urdf))
    assert back["name"] == "chair_to_crouch_to_stand"
    assert [d["name"] for d in back["domains"]] == ["sitting", "standing_shift", "standing_extend"]
    assert [d["guard"] for d in back["domains"]] == ["chair_fz_zero", "zmp_in_feet_polygon", "end"]
    assert [d["zmp_polygon"] for d in back["domains"]] == ["sp_both_opt", "sp_both_opt", "sp_feet_opt"]
    assert [d["bezier"]["degree"] for d in back["domains"]] == [5, 6, 6]
    assert [len(d["virtual_constraints"]["outputs"]) for d in back["domains"]] == [3, 6, 6]


@pytest.mark.parametrize("name", ["chair_to_stand", "chair_to_crouch_to_stand"])
def test_committed_motions_are_current(name):
    """The committed nominal motions read cleanly, match their model file and were written by
    this pipeline version (regenerate with `python -m exo_traj optimise`, trajectories/README)."""
    from exo_traj import PIPELINE_VERSION

    path = ROOT / "trajectories" / f"{name}.mcap"
    motion = mf.read_motion(path, urdf=str(ROOT / "assets" / "urdf" / "exo_nominal.urdf"))
    assert motion["name"] == name
    assert motion["pipeline_version"] == PIPELINE_VERSION
    assert motion["solver"]["status"] == "Solve_Succeeded"
    assert motion["user"] == {"name": "nominal", "mass_kg": 73.0, "height_m": 1.73} and motion["chair_height_m"] == 0.6
