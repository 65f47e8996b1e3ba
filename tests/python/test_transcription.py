"""A coarse chair-to-stand optimisation (few knots) converges and its knots satisfy the
constraints, re-evaluated independently with exo's Rust dynamics (exo-py)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import exo

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj import poses  # noqa: E402
from exo_traj.chair_to_stand import ChairToStand, Settings  # noqa: E402

LIMITS = json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())["joints"]
JOINTS = list(exo.JOINT_ORDER[6:])
G = 9.81


@pytest.fixture(scope="module")
def solved():
    settings = Settings(knots_sit=6, knots_stand=10)
    problem = ChairToStand(settings)
    bounds = [(LIMITS[j]["opt_lower_rad"], LIMITS[j]["opt_upper_rad"]) for j in JOINTS]
    out = problem.solve(poses.seated(problem.dyn, settings.chair_height, bounds), poses.standing(problem.dyn, bounds))
    return settings, out


def test_converges(solved):
    _, out = solved
    assert out["iterations"] > 0 and np.isfinite(out["objective"])


def test_equations_of_motion_hold_at_every_knot(solved):
    settings, out = solved
    m = exo.Model.from_urdf(str(settings.urdf))
    for name, frames in (("sitting", ["r_sole", "l_sole", "sitting_point"]), ("standing", ["r_sole", "l_sole"])):
        d = out[name]
        for k in range(d["q"].shape[1]):
            q, v, a = d["q"][:, k], d["v"][:, k], d["a"][:, k]
            rows = [m.frame_jacobian(q, f) for f in frames[:2]]
            if len(frames) == 3:
                rows.append(m.frame_jacobian(q, frames[2])[:3])
            j = np.vstack(rows)
            j_ext = m.frame_jacobian(q, "torso_top")[:3]
            bu = np.concatenate([np.zeros(6), d["u"][:, k]])
            residual = m.rnea(q, v, a) - bu - j.T @ d["gamma"][:, k] - j_ext.T @ d["zeta"][:, k]
            # The optimiser states eq. 1 divided by the total weight and meets it to IPOPT's
            # tolerance (1e-8 there), so 1e-7 of the weight here.
            assert np.max(np.abs(residual)) < 1e-7 * m.mass * G, (name, k, np.max(np.abs(residual)))


def test_contacts_bounds_and_guards(solved):
    settings, out = solved
    m = exo.Model.from_urdf(str(settings.urdf))
    weight = m.mass * G
    lo = np.array([LIMITS[j]["opt_lower_rad"] for j in JOINTS])
    hi = np.array([LIMITS[j]["opt_upper_rad"] for j in JOINTS])
    tmax = np.array([LIMITS[j]["torque_nominal_nm" if "ankle" in j else "torque_max_nm"] for j in JOINTS])
    sole0 = {f: m.frame_placement(out["sitting"]["q"][:, 0], f) for f in ("l_sole", "r_sole")}
    for f, h0 in sole0.items():  # flat on the ground at the start
        assert abs(h0[2, 3]) < 1e-9 and np.allclose(h0[:3, :3], np.eye(3), atol=1e-9), f
    for name in ("sitting", "standing"):
        d = out[name]
        for k in range(d["q"].shape[1]):
            q = d["q"][:, k]
            v, a = d["v"][:, k], d["a"][:, k]
            for f, h0 in sole0.items():
                # eq. 2 holds exactly at every knot; positions drift by the trapezoidal rule's
                # O(h^2) error (measured: < 5 mm on this coarse grid, h = 0.22 s standing).
                acc = m.frame_jacobian(q, f) @ a + m.frame_jdot_qdot(q, v, f)
                assert np.max(np.abs(acc)) < 1e-6, (name, k, f, acc)
                assert np.max(np.abs(m.frame_placement(q, f) - h0)) < 6e-3, (name, k, f)
            assert np.all(q[6:] >= lo - 1e-7) and np.all(q[6:] <= hi + 1e-7), (name, k)
            assert np.all(np.abs(d["u"][:, k]) <= tmax + 1e-6), (name, k)
            g = d["gamma"][:, k]
            for base in (0, 6):  # eq. 9-11 on each foot, Fz >= 0
                fz = g[base + 2]
                assert fz >= -1e-6
                assert abs(g[base]) <= settings.mu_feet * fz / np.sqrt(2) + 1e-6
                assert abs(g[base + 1]) <= settings.mu_feet * fz / np.sqrt(2) + 1e-6
                assert abs(g[base + 5]) <= settings.gamma_feet * fz + 1e-6
            z = d["zeta"][:, k]
            assert abs(z[1]) < 1e-9 and -1e-6 <= z[0] and -1e-6 <= z[2]
    sit = out["sitting"]
    chair_fz = sit["gamma"][14]
    # IPOPT relaxes bounds by 1e-8 relative (bound_relax_factor), hence the relative margin.
    assert chair_fz[0] >= 0.8 * weight * (1 - 1e-7)  # Table 12
    assert abs(chair_fz[-1]) < 1e-6  # eq. 6 guard
    assert np.all(np.abs(sit["v"][:, 0]) < 1e-9) and np.all(np.abs(out["standing"]["v"][:, -1]) < 1e-9)
    assert np.allclose(sit["q"][:, -1], out["standing"]["q"][:, 0])  # continuity
