"""Coarse optimisations of both nominal motions (few knots) converge and their knots satisfy
the constraints of Section III, re-evaluated independently with exo's Rust dynamics
(exo-py)."""

import json
from pathlib import Path

import numpy as np
import pytest

import exo

ROOT = Path(__file__).resolve().parents[2]
LIMITS = json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())["joints"]
SOLE = json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())["sole"]
JOINTS = list(exo.JOINT_ORDER[6:])
G = 9.81
MOTIONS = ["chair-to-stand", "chair-to-crouch-to-stand"]
# IPOPT meets the constraints to 1e-8 (scaled) and relaxes bounds by 1e-8 relative
# (bound_relax_factor): 1e-6 absolute on angles and torques; forces are decision variables in
# units of the total (contacts) or the user's (zeta) weight, so 1e-7 of that weight.
SLACK = 1e-6
REL = 1e-7


def _domains(problem, out):
    return [(spec, out[spec.name]) for spec in problem.spec.domains]


def _contact_frames(sitting):
    return ["r_sole", "l_sole", "sitting_point"] if sitting else ["r_sole", "l_sole"]


@pytest.mark.parametrize("name", MOTIONS)
def test_converges_to_an_optimum(coarse_solutions, name):
    _, out = coarse_solutions[name]
    assert out["status"] == "Solve_Succeeded", out["status"]
    assert out["iterations"] > 0 and np.isfinite(out["objective"])


@pytest.mark.parametrize("name", MOTIONS)
def test_equations_of_motion_hold_at_every_knot(coarse_solutions, name):
    problem, out = coarse_solutions[name]
    m = exo.Model.from_urdf(str(problem.s.urdf))
    for spec, d in _domains(problem, out):
        frames = _contact_frames(spec.sitting)
        for k in range(d["q"].shape[1]):
            q, v, a = d["q"][:, k], d["v"][:, k], d["a"][:, k]
            rows = [m.frame_jacobian(q, f) for f in frames[:2]]
            if spec.sitting:
                rows.append(m.frame_jacobian(q, frames[2])[:3])
            j = np.vstack(rows)
            j_ext = m.frame_jacobian(q, "torso_top")[:3]
            bu = np.concatenate([np.zeros(6), d["u"][:, k]])
            residual = m.rnea(q, v, a) - bu - j.T @ d["gamma"][:, k] - j_ext.T @ d["zeta"][:, k]
            # eq. 1 is stated divided by the total weight and met to IPOPT's 1e-8 there.
            assert np.max(np.abs(residual)) < 1e-7 * m.mass * G, (spec.name, k, np.max(np.abs(residual)))


@pytest.mark.parametrize("name", MOTIONS)
def test_contacts_hold(coarse_solutions, name):
    problem, out = coarse_solutions[name]
    m = exo.Model.from_urdf(str(problem.s.urdf))
    first = out[problem.spec.domains[0].name]
    sole0 = {f: m.frame_placement(first["q"][:, 0], f) for f in ("l_sole", "r_sole")}
    for f, h0 in sole0.items():  # flat on the ground at the start, at the chosen placement
        assert abs(h0[2, 3]) < 1e-9 and np.allclose(h0[:3, :3], np.eye(3), atol=1e-9), f
        assert abs(h0[0, 3] - out["feet"]["x"]) < 1e-9 and abs(abs(h0[1, 3]) - out["feet"]["width"] / 2) < 1e-9
    seat = m.frame_placement(first["q"][:, 0], "sitting_point")[:3, 3]
    assert np.allclose(seat, [out["chair_x"], 0.0, problem.s.chair_height], atol=1e-9)
    for spec, d in _domains(problem, out):
        for k in range(d["q"].shape[1]):
            q, v, a = d["q"][:, k], d["v"][:, k], d["a"][:, k]
            for f in _contact_frames(spec.sitting):
                acc = m.frame_jacobian(q, f) @ a + m.frame_jdot_qdot(q, v, f)
                if f == "sitting_point":
                    acc = acc[:3]
                assert np.max(np.abs(acc)) < 1e-6, (spec.name, k, f, acc)
            for f, h0 in sole0.items():
                # Positions drift by the trapezoidal rule's O(h^2) error: measured 4.7 mm on
                # these coarse grids (conftest.COARSE_KNOTS; 5.2 mm on the earlier models' 9 cm
                # heels with the crouch on 6, 8, 14 knots, 3.4 mm before the feet's CoP bound).
                assert np.max(np.abs(m.frame_placement(q, f) - h0)) < 6e-3, (spec.name, k, f)


@pytest.mark.parametrize("name", MOTIONS)
def test_path_bounds(coarse_solutions, name):
    """Tables 7, 8 and 10, eq. 7-11 and the ZMP in each domain's polygon."""
    problem, out = coarse_solutions[name]
    s = problem.s
    m = exo.Model.from_urdf(str(s.urdf))
    weight, user_weight = m.mass * G, s.user_mass * G
    lo = np.array([LIMITS[j]["opt_lower_rad"] for j in JOINTS])
    hi = np.array([LIMITS[j]["opt_upper_rad"] for j in JOINTS])
    tmax = np.array([LIMITS[j]["torque_nominal_nm" if "ankle" in j else "torque_max_nm"] for j in JOINTS])
    polys = problem.polygons(out)
    fs, zs = REL * weight, REL * user_weight
    for spec, d in _domains(problem, out):
        (x0, _), (x1, _) = polys[spec.zmp_polygon][0], polys[spec.zmp_polygon][1]
        for k in range(d["q"].shape[1]):
            q, v, u, g, z = d["q"][:, k], d["v"][:, k], d["u"][:, k], d["gamma"][:, k], d["zeta"][:, k]
            assert np.all(q[6:] >= lo - SLACK) and np.all(q[6:] <= hi + SLACK), (spec.name, k)
            assert np.all(np.abs(u) <= tmax * (1 + REL)), (spec.name, k)  # u in units of Table 8
            assert abs(q[9] - q[15]) < 1e-12 and np.all(np.abs(u[:6] - u[6:]) <= 1.0)  # Table 10
            assert q[9] >= np.radians(15) - SLACK  # Table 10, minimum knee
            assert np.radians(-660) - SLACK <= d["a"][4, k] <= np.radians(494) + SLACK  # comfort band
            if spec.knee_rate_bounded:
                assert np.radians(-240) - SLACK <= v[9] <= SLACK, (spec.name, k, v[9])
            for base in (0, 6):  # eq. 9-11 on each foot, Fz >= 0, its own CoP in its sole
                fz = g[base + 2]
                assert fz >= -fs
                assert abs(g[base]) <= s.mu_feet * fz / np.sqrt(2) + fs
                assert abs(g[base + 1]) <= s.mu_feet * fz / np.sqrt(2) + fs
                assert abs(g[base + 5]) <= s.torsion_share * s.gamma_feet * fz + fs
                # The wrench is at the sole centre: CoP = (-My, Mx) / Fz from it.
                assert abs(g[base + 4]) <= (SOLE["length_m"] / 2 - s.foot_cop_margin) * fz + fs, (spec.name, k)
                assert abs(g[base + 3]) <= (SOLE["width_m"] / 2 - s.foot_cop_margin) * fz + fs, (spec.name, k)
            if spec.sitting:
                assert g[14] >= -fs and abs(g[12]) <= s.mu_chair * g[14] / np.sqrt(2) + fs  # eq. 7, 10
                assert g[2] + g[8] >= s.feet_min_share * weight - fs  # eq. 8 (see Settings)
            assert abs(z[1]) < 1e-9 and -zs <= z[0] <= user_weight + zs and -zs <= z[2] <= user_weight + zs
            if not spec.user_force:
                assert np.all(np.abs(z) < 1e-9)  # Table 9
            # ZMP (eq. 12-14), recomputed from exo's kinematics, in the domain's polygon.
            zmp = exo_zmp(m, q, g, z, spec.sitting)
            assert x0 - 1e-7 <= zmp[0] <= x1 + 1e-7, (spec.name, k, zmp, x0, x1)
        if spec.sitting:  # Table 10, chair force rate (N/s, see the README)
            rate = np.abs(np.diff(d["gamma"][14])) / (d["T"] / (d["q"].shape[1] - 1))
            assert np.all(rate <= problem.spec.chair_rate_kg_s * G * (1 + 1e-7))
    assert 0.32 - SLACK <= out["feet"]["width"] <= 0.5 + SLACK  # Table 10


@pytest.mark.parametrize("name", MOTIONS)
def test_boundary_conditions_and_guards(coarse_solutions, name):
    """Tables 11 and 12, the eq. 6 guard, the ZMP guard and continuity between domains."""
    problem, out = coarse_solutions[name]
    m = exo.Model.from_urdf(str(problem.s.urdf))
    weight = m.mass * G
    domains = _domains(problem, out)
    (_, first), (_, last) = domains[0], domains[-1]
    assert np.all(np.abs(first["v"][:, 0]) < 1e-9) and np.all(np.abs(first["a"][:, 0]) < 1e-9)
    assert abs(first["q"][4, 0]) < 1e-9 and np.all(np.abs(first["zeta"][:, 0]) < 1e-9)
    assert np.radians(60) - SLACK <= first["q"][9, 0] <= np.radians(110) + SLACK
    assert first["gamma"][14, 0] >= 0.8 * weight * (1 - 1e-7)
    # At rest at the end: exactly in the free coordinates; the contacts give the others to the
    # trapezoidal rule's accuracy (measured: 1.5e-3 m/s on these coarse grids; the committed
    # motions' Bezier stage rests exactly).
    free = [4, 8, 9, 14, 15]
    assert np.all(np.abs(last["v"][free, -1]) < 1e-9) and np.all(np.abs(last["a"][free, -1]) < 1e-9)
    assert np.all(np.abs(last["v"][:, -1]) < 2e-3) and np.all(np.abs(last["a"][:, -1]) < 1e-6)
    assert np.all(np.abs(last["zeta"][:, -1]) < 1e-9)
    assert abs(last["q"][9, -1] - np.radians(15)) < 1e-9
    assert -SLACK <= last["q"][4, -1] <= np.radians(15) + SLACK
    (x0, _), (x1, _) = (poly := problem.polygons(out)[problem.spec.final_com_polygon])[0], poly[1]
    com = m.com(last["q"][:, -1])
    assert x0 - 1e-7 <= com[0] <= x1 + 1e-7 and abs(com[1]) < 1e-9
    feet = problem.polygons(out)["sp_feet"]
    for (spec, d), (_, nxt) in zip(domains, domains[1:] + [(None, None)]):
        if spec.guard == "chair_fz_zero":
            assert np.max(np.abs(d["gamma"][12:, -1])) < 1e-6  # eq. 6
        if spec.guard == "zmp_in_feet_polygon":
            zmp = exo_zmp(m, d["q"][:, -1], d["gamma"][:, -1], d["zeta"][:, -1], False)
            assert feet[0][0] <= zmp[0] <= feet[1][0], zmp
        if spec.user_force_zero_at_end:
            assert np.all(np.abs(d["zeta"][:, -1]) < 1e-9)
        if nxt is not None:
            assert np.allclose(d["q"][:, -1], nxt["q"][:, 0], atol=1e-12)
            assert np.allclose(d["v"][:, -1], nxt["v"][:, 0], atol=1e-12)


def test_crouch_shifts_before_it_extends(coarse_solutions):
    """The point of chair-to-crouch-to-stand (Section II-C): eq. 16 keeps the knees bent while
    the CoM moves over the feet; they extend in the last domain."""
    problem, out = coarse_solutions["chair-to-crouch-to-stand"]
    shift, extend = out["standing_shift"], out["standing_extend"]
    shift_extension = shift["q"][9, 0] - shift["q"][9, -1]
    extend_extension = extend["q"][9, 0] - extend["q"][9, -1]
    assert extend_extension > 2 * shift_extension > 0


def exo_zmp(m, q, g, z, sitting):
    """ZMP of the feet's and chair's wrenches and the user's force (eq. 12-14), from exo."""
    f_tot, n_tot = np.zeros(3), np.zeros(3)
    frames = [("r_sole", 0, 6), ("l_sole", 6, 6)] + ([("sitting_point", 12, 3)] if sitting else [])
    for frame, base, size in frames:
        p = m.frame_placement(q, frame)[:3, 3]
        f = g[base : base + 3]
        f_tot += f
        n_tot += np.cross(p, f) + (g[base + 3 : base + 6] if size == 6 else 0)
    p = m.frame_placement(q, "torso_top")[:3, 3]
    f_tot += z
    n_tot += np.cross(p, z)
    return np.array([-n_tot[1] / f_tot[2], n_tot[0] / f_tot[2]])
