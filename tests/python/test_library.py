"""The motion library (trajectories/exo_traj/library.py) on a coarse chain of two cells:
the cells share their root's virtual constraints, keep the hands' cap, are indexed with their
summaries, and a second build resumes instead of solving again."""

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))

from exo_traj import library, motion_file  # noqa: E402
from exo_traj.transcription import Settings  # noqa: E402

from conftest import COARSE_KNOTS  # noqa: E402

KNOTS = COARSE_KNOTS["chair-to-stand"]
HEIGHTS = (0.55, 0.60)  # below the root: no cell of a zero floor (whose first, failing try costs time)


def root_and_other(index):
    """The chain's root record and its other cell's."""
    by_height = {c["chair_height_m"]: c for c in index["cells"]}
    return by_height[0.60], by_height[0.55]


def test_chains_start_at_the_root_and_walk_outwards():
    assert library.chain_order(library.HEIGHTS) == [0.60, 0.65, 0.70, 0.75, 0.55, 0.50, 0.45]
    assert library.toward_root(0.45) == [0.50, 0.55, 0.60]
    assert library.toward_root(0.70) == [0.65, 0.60]
    assert library.toward_root(0.60) == []
    with pytest.raises(ValueError, match="root height"):
        library.chain_order([0.5, 0.55])


def test_caps_follow_the_comfort_figure_and_the_floor():
    assert library.caps_for(9.5) == [25.5]
    assert library.caps_for(22.0) == [25.5, pytest.approx(26.4)]
    assert library.caps_for(30.0) == [pytest.approx(36.0)]
    assert library.caps_for(None) == [25.5]
    # a zero floor (the statics NLP leaves a few mN): no user force at all, else the comfort cap
    assert library.caps_for(0.002) == [0.0, 25.5]
    assert library.caps_for(0.27) == [25.5]


def test_a_record_says_which_caps_were_tried():
    assert library.caps_tried([0.0, 25.5], 0.0) == [0.0]
    assert library.caps_tried([0.0, 25.5], 25.5) == [0.0, 25.5]
    assert library.caps_tried([25.5, 26.4], None) == [25.5, 26.4, None]


def test_a_zero_cap_bounds_the_force_and_leaves_the_quadratic_row_slack():
    from exo_traj.transcription import HybridProblem

    problem = HybridProblem(library.motions.chair_to_stand(KNOTS), Settings())
    value = problem.opti.value
    assert value(problem._user_force_max) == 1.0 and value(problem._user_force_cap) == 25.5
    problem.set_cell(0.70, 0.0)
    assert value(problem._user_force_max) == 0.0 and value(problem._user_force_cap) == pytest.approx(problem.user_weight / 2)
    assert problem.s.user_force_cap_n == 0.0


def test_the_initial_knee_is_table_12s_up_to_the_root_and_free_above():
    assert library.initial_knee_min(0.45) is None and library.initial_knee_min(0.60) is None
    assert library.initial_knee_min(0.65) == pytest.approx(np.radians(15))


def test_cell_files_are_named_by_motion_user_and_millimetres():
    assert library.Cell("chair-to-crouch-to-stand", "user1", 0.45).file == "chair_to_crouch_to_stand/user1_450mm.mcap"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("library")
    lines = []
    index = library.build([("chair-to-stand", Settings())], out, jobs=1, heights=HEIGHTS, knots=KNOTS, log=lines.append)
    return out, index, lines


def test_every_cell_is_solved_and_indexed(built):
    out, index, _ = built
    assert index["heights_m"] == list(HEIGHTS)
    assert [(c["motion"], c["user"], c["chair_height_m"]) for c in index["cells"]] == [("chair-to-stand", "nominal", h) for h in HEIGHTS]
    for c in index["cells"]:
        assert c["status"] == "solved", c
        assert (out / c["file"]).is_file()
        assert c["peak_user_force_hand_n"] <= (c["user_force_cap_hand_n"] or np.inf) * (1 + 1e-6)
        assert c["duration_s"] > 0 and c["max_abs_pitch_acc_deg_s2"] > 0
    root, other = root_and_other(index)
    assert root["warm_start_from_m"] is None and other["warm_start_from_m"] == 0.60
    assert not (out / ".journal").exists()


def test_the_cells_share_the_roots_outputs_and_sit_at_their_heights(built):
    out, index, _ = built
    root, other = (motion_file.read_motion(out / c["file"]) for c in root_and_other(index))
    assert other["chair_height_m"] == 0.55 and other["chair_point_m"][2] == pytest.approx(0.55)
    for a, b in zip(root["domains"], other["domains"]):
        assert a["name"] == b["name"]
        np.testing.assert_array_equal(a["virtual_constraints"]["h0"], b["virtual_constraints"]["h0"])
        # the metrics are the design's on this cell's own knots
        assert a["virtual_constraints"]["metrics"]["cond_M_max"] != b["virtual_constraints"]["metrics"]["cond_M_max"]
    sit_root, sit_other = root["domains"][0]["knots"]["q"], other["domains"][0]["knots"]["q"]
    assert not np.allclose(sit_root, sit_other)


def test_a_file_reads_back_as_the_warm_start_it_was_solved_from(built):
    out, index, _ = built
    root, other = root_and_other(index)
    motion = motion_file.read_motion(out / other["file"])
    stage = library._stage_from_file(library.motions.chair_to_stand(KNOTS), Settings(user_force_cap_n=25.5), out / root["file"])
    warm = library.out_from_motion(stage.problem, motion)
    for ds, dom in zip(stage.problem.spec.domains, motion["domains"]):
        np.testing.assert_allclose(warm[ds.name]["reduced"][0], np.asarray(dom["knots"]["q"])[library.REDUCED], atol=0)
        _, u_r = library.bezier_stage.output_rows(dom["virtual_constraints"]["h0"])
        np.testing.assert_allclose(u_r @ warm[ds.name]["bezier_reduced"], dom["bezier"]["coefficients"], atol=1e-9)
        assert warm[ds.name]["T"] == dom["duration"]
    assert warm["chair_x"] == motion["chair_point_m"][0] and warm["feet"]["width"] == 2 * motion["feet"]["l_sole_m"][1]
    # (solving from it is the resume test's rebuild of a lost cell, below)


def test_a_second_build_resumes_and_rebuilds_only_what_is_missing(built, tmp_path):
    out, index, _ = built
    copy = tmp_path / "library"
    shutil.copytree(out, copy)
    lines = []
    again = library.build([("chair-to-stand", Settings())], copy, jobs=1, heights=HEIGHTS, knots=KNOTS, log=lines.append)
    assert all("done" in line for line in lines), lines
    assert [c["sha256"] for c in again["cells"]] == [c["sha256"] for c in index["cells"]]
    # an interrupted build: one cell's file lost
    _, other = root_and_other(index)
    (copy / other["file"]).unlink()
    lines = []
    library.build([("chair-to-stand", Settings())], copy, jobs=1, heights=HEIGHTS, knots=KNOTS, log=lines.append)
    assert "done" in lines[0] and "Solve_Succeeded" in lines[1], lines
    # rebuilt from the root's file (no duals), the cell is the same optimum to IPOPT's tolerance
    first, rebuilt = (motion_file.read_motion(d / other["file"]) for d in (out, copy))
    for a, b in zip(first["domains"], rebuilt["domains"]):
        np.testing.assert_allclose(np.asarray(b["knots"]["q"]), np.asarray(a["knots"]["q"]), atol=1e-4)
    # other margins are another library: nothing of this one is reused
    cell = library.Cell("chair-to-stand", "nominal", 0.60)
    same = library.settings_key(Settings(), KNOTS)
    assert library.done_record(out, cell, same, index) is not None
    other = library.settings_key(Settings(joint_margin=0.01), KNOTS)
    assert library.done_record(out, cell, other, index) is None
    # a cell solved under another cap rule (here: as if its floor had been zero) is built again
    moved = {**index, "cells": [{**c, "floor_hand_n": 0.0} for c in index["cells"]]}
    assert library.done_record(out, cell, same, moved) is None


def test_the_command_refuses_bad_arguments_before_solving(tmp_path, capsys):
    from exo_traj.__main__ import main

    assert main(["library", "--out", str(tmp_path), "--chair-height", "0.5", "--chair-height", "0.55"]) == 1
    assert "root" in capsys.readouterr().err
    assert main(["library", "--out", str(tmp_path), "--jobs", "0"]) == 1
    assert "--jobs 0" in capsys.readouterr().err
    assert main(["library", "--out", str(tmp_path), "--user", "user9"]) == 1
    assert "unknown user" in capsys.readouterr().err
    assert main(["library", "--out", str(tmp_path), "--joint-margin", "7"]) == 1
    assert "--joint-margin" in capsys.readouterr().err
    assert main(["optimise", "chair-to-stand", "--out", str(tmp_path / "m.mcap"), "--torque-share", "0.3"]) == 1
    assert "--torque-share 0.3 is outside 0.5-1" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("motion", ["chair-to-stand", "chair-to-crouch-to-stand"])
def test_the_committed_nominal_motions_are_the_librarys_nominal_root_cells(motion):
    index = library.read_index()
    cell = library.Cell(motion, "nominal", library.ROOT_HEIGHT)
    record = next(c for c in index["cells"] if c["file"] == cell.file)
    assert record["status"] == "solved"
    committed = ROOT / "trajectories" / f"{motion.replace('-', '_')}.mcap"
    assert committed.read_bytes() == (library.LIBRARY_DIR / cell.file).read_bytes()
    assert index["settings"] == library.settings_key(Settings(), None)


def test_the_committed_cells_under_a_zero_cap_plan_no_user_force():
    index = library.read_index()
    zero = [c for c in index["cells"] if c["status"] == "solved" and c["user_force_cap_hand_n"] == 0.0]
    assert zero, "no committed cell plans without the user"
    for c in zero:
        assert c["floor_hand_n"] < library.ZERO_FLOOR_N and c["caps_tried"] == [0.0]
        motion = motion_file.read_motion(library.LIBRARY_DIR / c["file"])
        peak = max(float(np.max(np.abs(d["knots"]["zeta_world"]))) for d in motion["domains"])
        assert peak < 1e-6, (c["file"], peak)
