"""The physical floor of the user force at lift-off (trajectories/exo_traj/statics.py): the
posture it returns satisfies the contacts, the bounds and the statics of eq. 1 as exo-dynamics
computes them (not CasADi's adam), no seated start finds less, and the command line."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import exo

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj import __main__ as cli  # noqa: E402
from exo_traj import statics  # noqa: E402
from exo_traj.transcription import Settings  # noqa: E402

LIMITS = json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())
SOLE = LIMITS["sole"]
MODEL = exo.Model.from_urdf(str(ROOT / "assets" / "urdf" / "exo_nominal.urdf"))


@pytest.fixture(scope="module")
def floors():
    """margin -> {chair height: Floor} on the nominal model."""
    out = {}
    for margin in (0.0, 0.02):
        problem = statics.Statics(Settings(), margin)
        out[margin] = {h: problem.solve(h) for h in (0.55, 0.60, 0.70)}
    return out


@pytest.mark.parametrize("margin", [0.0, 0.02])
@pytest.mark.parametrize("height", [0.55, 0.60, 0.70])
def test_the_floor_posture_is_a_lift_off_at_rest(floors, margin, height):
    f = floors[margin][height]
    q, u, w, zeta = f.q, f.torques_nm, f.feet_wrench, f.zeta_world_n
    assert f.status == "Solve_Succeeded"
    # eq. 1 at rest, with the chair's force 0: G = B u + J_feet^T Gamma + J_ext^T zeta.
    rhs = np.concatenate([np.zeros(6), u])
    rhs += MODEL.frame_jacobian(q, "r_sole").T @ w[:6] + MODEL.frame_jacobian(q, "l_sole").T @ w[6:]
    rhs += MODEL.frame_jacobian(q, "torso_top")[:3].T @ zeta
    np.testing.assert_allclose(MODEL.gravity(q), rhs, atol=1e-6 * MODEL.mass * 9.81)
    # Soles flat on the ground, the left one centred at x = 0; the seat on the chair, far
    # enough behind the heels.
    for name in ("l_sole", "r_sole"):
        h = MODEL.frame_placement(q, name)
        assert abs(h[2, 3]) < 1e-9 and np.allclose(h[:3, 2], [0, 0, 1], atol=1e-9), name
    heel = -SOLE["length_m"] / 2
    seat = MODEL.frame_placement(q, "sitting_point")[:3, 3]
    assert seat[2] == pytest.approx(height, abs=1e-9) and seat[0] <= heel - 0.10 + 1e-9
    # Table 7 and Table 8 (IPOPT relaxes no bound here: statics.py).
    for k, name in enumerate(exo.JOINT_ORDER[6:]):
        j = LIMITS["joints"][name]
        assert j["opt_lower_rad"] - 1e-9 <= q[6 + k] <= j["opt_upper_rad"] + 1e-9, name
        assert abs(u[k]) <= j["torque_max_nm"] + 1e-9, name
    # Each foot's CoP inside its sole less the margin; the cones; Table 10's user force.
    for foot in (w[:6], w[6:]):
        fx, fy, fz, mx, my, mz = foot
        assert fz > 0
        assert abs(-my / fz) <= SOLE["length_m"] / 2 - margin + 1e-9
        assert abs(mx / fz) <= SOLE["width_m"] / 2 - margin + 1e-9
        assert max(abs(fx), abs(fy)) <= 0.9 * fz / np.sqrt(2) + 1e-9 and abs(mz) <= 0.03 * fz + 1e-9
    assert abs(zeta[1]) < 1e-9 and zeta[0] >= -1e-9 and zeta[2] >= -1e-9
    assert f.user_force_n == pytest.approx(np.linalg.norm(zeta))
    # The CoM the model computes is the one reported.
    assert heel - MODEL.com(q)[0] == pytest.approx(f.com_behind_heel_m, abs=1e-9)


def test_no_seated_start_finds_less(floors):
    """Each start alone reaches the floor or a worse local optimum, never less."""
    problem = statics.Statics(Settings(), 0.02)
    best = floors[0.02][0.60].user_force_n
    found = [problem.solve_from(start, 0.60) for start in statics.STARTS]
    assert all(f is not None and f.user_force_n >= best - 1e-6 for f in found), [f and f.user_force_n for f in found]


def test_the_floor_falls_with_the_chair_and_rises_with_the_margin(floors):
    """Non-increasing with the chair height and zero once the CoM can come over the soles
    (IPOPT's minimum of |zeta|^2 at tol 1e-10: a few mN); where it is above zero the CoP sits on
    its limit behind the CoM's ground point, so a CoP margin adds to it."""
    zero = 0.01  # N
    for margin in (0.0, 0.02):
        f = [floors[margin][h].user_force_n for h in (0.55, 0.60, 0.70)]
        assert all(a > b or b < zero for a, b in zip(f, f[1:])), (margin, f)
        assert f[0] > 1.0, (margin, f)  # the lowest chair needs the arms on these models
    for h in (0.55, 0.60, 0.70):
        phys, own = floors[0.0][h], floors[0.02][h]
        assert own.user_force_n > phys.user_force_n or own.user_force_n < zero
        if phys.user_force_n > zero:  # the CoM behind the heels' edge: the arms hold it
            assert phys.com_behind_heel_m > 0.0


def test_statics_command_line(capsys):
    assert cli.main(["statics", "--chair-height", "0.6", "--cop-margin", "0.02"]) == 0
    out = capsys.readouterr().out
    assert "| chair (m) | floor a hand (N)" in out and "| 0.60 |" in out
    assert cli.main(["statics", "--user", "nobody"]) == 1
    assert "unknown user 'nobody'" in capsys.readouterr().err
    assert cli.main(["statics", "--chair-height", "0.2"]) == 1
    assert "--chair-height 0.2 m is outside" in capsys.readouterr().err
    assert cli.main(["statics", "--cop-margin", "0.1"]) == 1
    assert "--cop-margin 0.1 m is outside" in capsys.readouterr().err
    assert cli.main(["statics", "--joint-margin", "9"]) == 1
    assert "--joint-margin 9.0 deg is outside" in capsys.readouterr().err
    assert cli.main(["statics", "--urdf", "nowhere.urdf"]) == 1
    assert "--urdf nowhere.urdf: no such file" in capsys.readouterr().err


def test_the_sole_is_measured_on_the_model():
    """The sole's size comes from the URDF's corner frames (so a variant model is measured as
    it is) and agrees with limits.json on the committed models."""
    size = statics.sole_size(statics.Statics(Settings()).dyn)
    assert size["length_m"] == pytest.approx(SOLE["length_m"]) and size["width_m"] == pytest.approx(SOLE["width_m"])


def test_the_report_compares_a_motion_with_its_floor(floors):
    """REPORT.md's section: the user force at lift-off is the chair domain's last knot, and
    the verdict says whether the motion passes lift-off below the floor (momentum)."""
    from dataclasses import replace

    from exo_traj import motion_file as mf
    from exo_traj import report

    motion = mf.read_motion(ROOT / "trajectories" / "chair_to_stand.mcap")
    sitting = motion["domains"][0]
    at_lift_off = np.linalg.norm(np.asarray(sitting["knots"]["zeta_world"])[:, -1]) / 2
    assert sitting["guard"] == "chair_fz_zero"
    assert report.lift_off_user_force_per_hand_n(motion) == pytest.approx(at_lift_off)
    m = report.metrics(motion)
    floor = floors[0.02][0.60]
    for per_hand, word in ((at_lift_off + 5.0, "less than the floor"), (at_lift_off - 5.0, "above the floor")):
        scaled = replace(floor, user_force_n=2 * per_hand)
        text = "\n".join(report._floor_section(motion, m, {"physical": floors[0.0][0.60], "margin": scaled, "margin_m": 0.02}))
        assert f"| user force a hand at lift-off (N) | {at_lift_off:.2f} |" in text
        assert f"5.0 N a hand {word}" in text, text
        assert ("carries momentum" in text) == (word == "less than the floor")


def test_a_joint_margin_raises_the_floor_and_moves_its_active_bounds(floors):
    """The floor with the joints a degree inside Table 7 (the margins a motion may keep): above
    the floor without it where the floor rides the bounds, with the active bounds 1 deg in."""
    base = floors[0.02][0.55]
    one = statics.Statics(Settings(), 0.02, np.radians(1.0)).solve(0.55)
    assert one.user_force_n > base.user_force_n + 1.0
    assert "ankle_sagittal >= -9.3 deg" in one.active_bounds, one.active_bounds
    assert one.joint_deg("ankle_sagittal") == pytest.approx(-9.3, abs=1e-6)
