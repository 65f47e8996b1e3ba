"""Virtual-constraint design (Section IV-D, Appendix B) and the Bezier fits of h_d(t) (eq. 45).

The motion is synthetic: the static seated and standing poses of exo_traj.poses, and
configurations blended between them, so the test needs no optimised motion. The design
code only needs configurations; it does not assume they satisfy the contacts.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj import bezier  # noqa: E402
from exo_traj import virtual_constraints as vc  # noqa: E402
from exo_traj.coordinates import ACTUATED_JOINTS  # noqa: E402
from exo_traj.dynamics import Dynamics  # noqa: E402
from exo_traj.poses import seated, standing  # noqa: E402


@pytest.fixture(scope="module")
def dyn():
    return Dynamics(ROOT / "assets" / "urdf" / "exo_nominal.urdf")


@pytest.fixture(scope="module")
def poses(dyn):
    limits = json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())["joints"]
    bounds = [(limits[n]["opt_lower_rad"], limits[n]["opt_upper_rad"]) for n in ACTUATED_JOINTS]
    return seated(dyn, 0.6, bounds), standing(dyn, bounds)


def blend(poses, lo, hi, n):
    """n configurations from lo to hi along the straight line seated -> standing."""
    a, b = poses
    return np.stack([(1 - s) * a + s * b for s in np.linspace(lo, hi, n)], axis=1)


# -- QR construction (Appendix B) -------------------------------------------------------------
def test_qr_construction_standing_is_orthogonal_with_six_outputs(dyn, poses):
    q = blend(poses, 0.5, 0.5, 1)
    t = vc.knot_terms(dyn, q, "standing")[0]
    assert t["J_r"].shape == (12, 18) and t["J_v"].shape == (0, 18)
    qr = vc.qr_construction(t["D"], t["J_r"], t["J_v"])
    jh = qr["J_h"]
    assert qr["ny"] == 6 and jh.shape == (6, 18)
    # Eq. 40: J_h D^-1 J^T = 0 and J_h D^-1 B = R22 (up to the orthonormal change of outputs).
    coupling = jh @ t["Dinv"] @ t["J_r"].T
    assert np.abs(coupling).max() <= 1e-10 * np.abs(t["J_r"] @ t["Dinv"] @ t["J_r"].T).max()
    m = jh @ t["Dinv"] @ vc.B
    assert np.allclose(np.linalg.svd(m, compute_uv=False), qr["singular_values"], rtol=1e-10)
    assert np.linalg.matrix_rank(m) == 6


def test_qr_construction_sitting_has_three_outputs_independent_of_all_contacts(dyn, poses):
    q = blend(poses, 0.0, 0.0, 1)
    t = vc.knot_terms(dyn, q, "sitting")[0]
    assert t["J_r"].shape == (14, 18) and t["J_v"].shape == (1, 18) and t["J"].shape == (15, 18)
    qr = vc.qr_construction(t["D"], t["J_r"], t["J_v"])
    jh = qr["J_h"]
    assert qr["ny"] == 3
    scale = np.abs(t["J"] @ t["Dinv"] @ t["J"].T).max()
    assert np.abs(jh @ t["Dinv"] @ t["J_r"].T).max() <= 1e-10 * scale
    # Remark 2: M = [J_chair^z D^-1 B; J_h D^-1 B] has full row rank 4.
    m = np.vstack([t["J_v"] @ t["Dinv"] @ vc.B, jh @ t["Dinv"] @ vc.B])
    assert np.linalg.matrix_rank(m) == 4


def test_qr_construction_rejects_dependent_contact_rows(dyn, poses):
    t = vc.knot_terms(dyn, blend(poses, 0.5, 0.5, 1), "standing")[0]
    with pytest.raises(ValueError, match="linearly dependent"):
        vc.qr_construction(t["D"], np.vstack([t["J_r"], t["J_r"][:1]]))


# -- optimisation (eq. 30-32) -------------------------------------------------------------
def check_design(res, q, dyn, domain, ny):
    m = res["metrics"]
    assert res["H0"].shape == (ny, 18) and m["ny"] == ny
    # The bounds (31)-(32) hold at every knot, recomputed here from scratch.
    for k, t in enumerate(vc.knot_terms(dyn, q, domain)):
        jh = vc.J_h(res, q[:, k])
        mk = jh @ t["Dinv"] @ vc.B
        if domain == "sitting":
            mk = np.vstack([res["s_z"] * (t["J_v"] @ t["Dinv"] @ vc.B), mk])
        ev = np.linalg.eigvalsh(mk @ mk.T)
        assert ev[0] >= 1.0 - 1e-9
        assert ev[-1] <= m["kappa"] ** 2 * (1 + 1e-9)
    # The QR start meets (31) with equality and the optimum does not do worse on (30).
    start = res["start"]["metrics"]
    assert start["lambda_min"]["min"] == pytest.approx(1.0, abs=1e-9)
    assert m["objective"] <= start["objective"]
    assert all(c["feasible"] for c in res["candidates"])


def test_design_standing_linear_keeps_the_bounds_and_lowers_the_objective(dyn, poses):
    q = blend(poses, 0.35, 1.0, 5)
    res = vc.design(dyn, q, "standing", construction_knots=[0, 4])
    check_design(res, q, dyn, "standing", 6)
    assert res["quadratic"] == []
    assert res["metrics"]["objective"] < 0.1 * res["start"]["metrics"]["objective"]
    assert res["metrics"]["solver"]["converged"]
    # The choice of Section V: the smallest worst-case condition number of eq. 22.
    best = min(c["cond_I_max"] for c in res["candidates"])
    assert res["metrics"]["cond_I"]["max"] == pytest.approx(best)


def test_design_standing_quadratic_does_better_than_linear(dyn, poses):
    q = blend(poses, 0.35, 1.0, 5)
    lin = vc.design(dyn, q, "standing", construction_knots=[2])
    coords = vc.moving_coordinates(q)
    assert 9 in coords and 15 in coords  # the knees move
    quad = vc.design(dyn, q, "standing", construction_knots=[2], quadratic_coords=coords)
    check_design(quad, q, dyn, "standing", 6)
    assert len(quad["quadratic"]) == 6 * len(coords) * (len(coords) + 1) // 2
    assert quad["metrics"]["objective"] < lin["metrics"]["objective"]


def test_design_sitting_three_outputs_not_orthogonal_to_the_chair_z_row(dyn, poses):
    q = blend(poses, 0.0, 0.1, 4)
    mid = 0.5 * (q[:, 1:] + q[:, :-1])
    res = vc.design(dyn, q, "sitting", validation_q=mid)
    check_design(res, q, dyn, "sitting", 3)
    assert res["s_z"] > 1.0  # the chair row's gain is < 1 in SI units (see module doc)
    assert res["metrics"]["chair_z_coupling"]["min"] > 0.0
    assert res["metrics"]["validation"]["ortho_fro"]["max"] > 0.0
    assert len(res["candidates"]) == 4


def test_barrier_newton_agrees_with_ipopt(dyn, poses):
    q = blend(poses, 0.0, 0.1, 3)
    terms = vc.knot_terms(dyn, q, "sitting")
    res = vc.design(dyn, q, "sitting", construction_knots=[0])
    prob = vc.BarrierProblem(terms, q, [], res["s_z"], 1e-6, 3)
    h_start = (1 + vc.INTERIOR) * res["start"]["H0"]
    kappa = res["metrics"]["kappa"]
    h_newton, _ = prob.solve(h_start, kappa)
    h_ipopt, _ = vc.solve_ipopt(prob, h_start, kappa)
    f_newton, f_ipopt = prob.objective(h_newton), prob.objective(h_ipopt)
    assert f_newton == pytest.approx(f_ipopt, rel=1e-6)
    assert prob.feasible(h_newton, kappa * (1 + 1e-12)) and f_newton < prob.objective(h_start)


@pytest.mark.parametrize("domain", ["sitting", "standing"])
def test_barrier_gradient_and_hessian_match_finite_differences(dyn, poses, domain):
    q = blend(poses, 0.0, 0.6, 2)
    terms = vc.knot_terms(dyn, q, domain)
    t = terms[0]
    jh = vc.qr_construction(t["D"], t["J_r"], t["J_v"])["J_h"]
    ny = jh.shape[0]
    # Sitting: the chair row scaled so that (31) can hold (see the module doc on s_z).
    s_z = 2.0 / min(np.linalg.norm(t["J_v"] @ t["Dinv"] @ vc.B) for t in terms) if domain == "sitting" else 1.0
    prob = vc.BarrierProblem(terms, q, [(9, 9), (8, 15)], s_z, 0.0, ny)
    rng = np.random.default_rng(4)
    h = np.hstack([jh, 0.01 * rng.normal(size=(ny, 2))])
    m_all = [prob.m(h, k) for k in range(2)]
    h *= 2.0 / np.sqrt(min(np.linalg.eigvalsh(m[-ny:] @ m[-ny:].T)[0] for m in m_all))  # inside (31)
    kappa = 2.0 * max(np.sqrt(np.linalg.eigvalsh(m @ m.T)[-1]) for m in (prob.m(h, k) for k in range(2)))
    val, grad, hess = prob.barrier_terms(h, kappa)
    eps = 1e-6
    for _ in range(3):
        d = rng.normal(size=h.shape) * np.abs(h).mean()
        plus, minus = prob.barrier_terms(h + eps * d, kappa), prob.barrier_terms(h - eps * d, kappa)
        assert (plus[0] - minus[0]) / (2 * eps) == pytest.approx(grad @ d.ravel(), rel=1e-5)
        fd = (plus[1] - minus[1]) / (2 * eps)
        assert np.allclose(fd, hess @ d.ravel(), rtol=1e-4, atol=1e-6 * np.abs(fd).max())
    # Outside (32) the barrier is undefined.
    assert prob.barrier_terms(h, 0.4 * kappa) is None


def test_kappa_below_the_start_bound_is_rejected(dyn, poses):
    q = blend(poses, 0.35, 1.0, 3)
    with pytest.raises(ValueError, match="kappa"):
        vc.design(dyn, q, "standing", construction_knots=[0], kappa=1.0)


# -- h0, J_h, Jdot_h v (eq. 19-20) -------------------------------------------------------------
def random_outputs(seed):
    rng = np.random.default_rng(seed)
    quad = [(r, i, j, rng.normal()) for r in range(4) for i, j in [(0, 2), (4, 4), (9, 15), (8, 10)]]
    return {"H0": rng.normal(size=(4, 18)), "quadratic": quad}, rng


def test_jacobians_match_finite_differences():
    out, rng = random_outputs(1)
    q, v = rng.uniform(-1, 1, 18), rng.uniform(-2, 2, 18)
    eps = 1e-6
    fd = np.stack([(vc.h0(out, q + eps * e) - vc.h0(out, q - eps * e)) / (2 * eps) for e in np.eye(18)], axis=1)
    assert np.allclose(vc.J_h(out, q), fd, atol=1e-8)
    # Along q(t) = q + t v (qddot = 0): d2/dt2 h0 = Jdot_h v, and d/dt (J_h v) = Jdot_h v.
    second = (vc.h0(out, q + eps * v) - 2 * vc.h0(out, q) + vc.h0(out, q - eps * v)) / eps**2
    assert np.allclose(vc.Jdot_h_v(out, q, v), second, atol=1e-3)
    rate = (vc.J_h(out, q + eps * v) - vc.J_h(out, q - eps * v)) @ v / (2 * eps)
    assert np.allclose(vc.Jdot_h_v(out, q, v), rate, atol=1e-7)
    assert np.abs(vc.Jdot_h_v(out, q, v)).max() > 1e-2  # the quadratic terms are exercised
    # Linear outputs: Jdot_h v = 0, and h0 evaluates columns of a batch.
    lin = {"H0": out["H0"], "quadratic": []}
    assert np.all(vc.Jdot_h_v(lin, q, v) == 0)
    qs = rng.uniform(-1, 1, (18, 3))
    assert np.allclose(vc.h0(out, qs)[:, 1], vc.h0(out, qs[:, 1]))


def test_outputs_reject_wrong_lengths():
    out, _ = random_outputs(2)
    with pytest.raises(ValueError):
        vc.h0(out, np.zeros(17))
    with pytest.raises(ValueError):
        vc.knot_terms(None, np.zeros((18, 1)), "crouching")


# -- Bezier (eq. 45) ----------------------------------------------------------------------------
def poly(coef, t):
    """sum coef_j t^j per row (power basis), with first and second derivatives."""
    coef = np.atleast_2d(coef)
    j = np.arange(coef.shape[1])
    p0 = coef @ t[None, :] ** j[:, None]
    p1 = (coef[:, 1:] * j[1:]) @ t[None, :] ** (j[1:, None] - 1)
    p2 = (coef[:, 2:] * j[2:] * (j[2:] - 1)) @ t[None, :] ** (j[2:, None] - 2)
    return p0, p1, p2


@pytest.mark.parametrize("degree", [5, 6])
def test_bezier_reproduces_a_polynomial_of_its_degree(degree):
    rng = np.random.default_rng(degree)
    coef = rng.normal(size=(3, degree + 1))
    t0, t1 = 0.7, 2.9
    t = np.linspace(t0, t1, 12)
    c = bezier.fit(t, poly(coef, t)[0], degree)
    assert c.shape == (3, degree + 1)
    tt = np.linspace(t0, t1, 31)
    for got, want in zip(bezier.evaluate(c, bezier.t_bez(tt, t0, t1), t1 - t0), poly(coef, tt)):
        assert np.allclose(got, want, rtol=1e-9, atol=1e-9)
    err = bezier.fit_error(c, t, poly(coef, t)[0])
    assert err["max"].shape == (3,) and err["max"].max() < 1e-10


def test_bezier_derivatives_match_finite_differences():
    rng = np.random.default_rng(7)
    c = rng.normal(size=(2, 7))
    duration, s, ds = 1.7, np.array([0.0, 0.3, 0.8, 1.0]), 1e-5
    h, h1, h2 = bezier.evaluate(c, s, duration)
    hp, hm = bezier.evaluate(c, s + ds)[0], bezier.evaluate(c, s - ds)[0]
    assert np.allclose(h1, (hp - hm) / (2 * ds) / duration, atol=1e-7)
    assert np.allclose(h2, (hp - 2 * h + hm) / ds**2 / duration**2, atol=1e-3)
    # End values are the first and last coefficients.
    assert np.allclose(h[:, 0], c[:, 0]) and np.allclose(h[:, -1], c[:, -1])


def test_bezier_least_squares_fit_and_rates():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 40)
    values = np.sin(3 * t)[None, :] + 0.01 * rng.normal(size=(1, 40))
    c = bezier.fit(t, values, 5)
    err = bezier.fit_error(c, t, values)
    assert 0 < err["rms"][0] <= err["max"][0] < 0.05
    # Rates join the fit: a degree-6 polynomial from only 4 samples of value and rate (8 rows).
    coef = rng.normal(size=(2, 7))
    ts = np.linspace(1.0, 3.0, 4)
    p0, p1, _ = poly(coef, ts)
    c6 = bezier.fit(ts, p0, 6, rates=p1)
    assert np.allclose(bezier.evaluate(c6, [0.5], 2.0)[0][:, 0], poly(coef, np.array([2.0]))[0][:, 0])
    with pytest.raises(ValueError, match="do not determine"):
        bezier.fit(ts, p0, 6)


def test_reanchor_zeroes_y_keeps_ydot_and_the_end():
    rng = np.random.default_rng(11)
    c = rng.normal(size=(3, 7))
    duration = 2.0
    h_actual = rng.normal(size=3)  # h0(q(t0)) of a perturbed start
    hdot_actual = rng.normal(size=3)  # J_h(q(t0)) qdot(t0)
    new = bezier.reanchor(c, h_actual)
    h_old, h1_old, _ = bezier.evaluate(c, [0.0, 1.0], duration)
    h_new, h1_new, _ = bezier.evaluate(new, [0.0, 1.0], duration)
    assert np.allclose(h_actual - h_new[:, 0], 0.0, atol=1e-14)  # y(t0) = 0
    assert np.allclose(hdot_actual - h1_new[:, 0], hdot_actual - h1_old[:, 0])  # ydot(t0) kept
    assert np.allclose(h_new[:, 1], h_old[:, 1]) and np.allclose(h1_new[:, 1], h1_old[:, 1])
    assert np.array_equal(new[:, 2:], c[:, 2:])
    with pytest.raises(ValueError):
        bezier.reanchor(c[:, :2], h_actual)


def test_hermite_midpoints_are_exact_for_cubic_motions():
    rng = np.random.default_rng(5)
    coef = rng.normal(size=(18, 4))
    t = np.linspace(0.0, 1.5, 4)
    q, v, _ = poly(coef, t)
    mid = vc.hermite_midpoints(q, v, 1.5)
    assert np.allclose(mid, poly(coef, 0.5 * (t[1:] + t[:-1]))[0])
    assert vc.moving_coordinates(q, threshold=np.inf) == []


def test_shaping_gives_the_motion_file_fields(dyn, poses):
    q = blend(poses, 0.35, 1.0, 7)
    t = np.linspace(1.0, 3.0, 7)
    qdot = np.gradient(q, t, axis=1)
    shaping = vc.make_shaping(dyn, quadratic={"standing": ()}, construction_knots=[0])
    vc_msg, bz_msg = shaping("standing", False, {"q": q, "qdot": qdot, "t": t})
    assert len(vc_msg["outputs"]) == 6 and np.shape(vc_msg["h0"]) == (6, 18) and vc_msg["quadratic"] == []
    assert all(isinstance(x, float) and np.isfinite(x) for x in vc_msg["metrics"].values())
    assert vc_msg["metrics"]["ny"] == 6.0
    assert bz_msg["degree"] == 6 and np.shape(bz_msg["coefficients"]) == (6, 7)
    h = vc.h0({"H0": vc_msg["h0"], "quadratic": []}, q)
    fitted = bezier.evaluate(bz_msg["coefficients"], bezier.t_bez(t, t[0], t[-1]))[0]
    assert np.allclose(np.max(np.abs(fitted - h), axis=1), bz_msg["fit_error"])
