"""Virtual-constraint design of Section IV-D and Appendix B (Mungai & Grizzle 2021).

Outputs h0(q) = H0 q + sum c q_i q_j (eq. 29), one set per domain, designed along a motion
given at knots q(t_k):

1. Start (Appendix B, eq. 37-40): at one knot q0, with Jbar = J D^-1/2, Bbar = D^-1/2 B
   (D^1/2 the symmetric square root of D(q0)), the QR factorisation
   [Jbar_r^T  Jbar_v^T  Bbar] = [Q1 Q2 Q3] R gives Jbar_h = Q3^T, i.e. J_h = Q3^T D^1/2, with
   J_h D^-1 J_r^T = 0 and J_h D^-1 B = R33 at q0 (eq. 40). The number of outputs is the row
   rank of R33 (the paper's R22 when there is no J_v):
   - standing: J_r = J_stand = [J_rfoot (6); J_lfoot (6)], no J_v: 18 - 12 = 6 outputs.
   - sitting (remark 2): J_r = [J_stand; J_chair^x; J_chair^y] (14 rows), J_v = J_chair^z.
     Of the 18 - 14 = 4 directions J_r leaves, the chair's z row takes one (Q2): 3 outputs,
     independent of all 15 contact rows (M below has full row rank 4). The QR start is
     orthogonal to J_chair^z as well; the optimisation is free not to be (remark 2).
   The start is scaled so that min_k lambda_min(M M^T) = 1: it meets (31) with equality.
2. Optimisation (eq. 30-32) over H = [H0, quadratic coefficients]:
       min_H  (1/N) sum_k ||J_h(q_k) D^-1 J_r^T||_F^2
       s.t.   lambda_min(M M^T) >= 1,  lambda_max(M M^T) <= kappa^2   at every knot,
   M = J_h D^-1 B (eq. 28) when standing and M = [s_z J_chair^z D^-1 B; J_h D^-1 B] when
   sitting (remark 2). The two matrix inequalities are handled with a log-det barrier (the
   interior-point treatment of semidefinite constraints) minimised by Newton's method with
   exact derivatives (BarrierProblem); solve_ipopt solves the same barrier problem with
   IPOPT as an independent cross-check (the tests compare them).
3. Choice (Section V, steps 1-4): the design is repeated from the QR start taken at every
   knot in `construction_knots`; the one whose constraint interaction matrix (eq. 22, with
   the domain's full contact Jacobian and J_h(q)) has the smallest worst-case condition
   number along the motion is returned.

Deviations from the paper, all deliberate:
- The matrix norm of eq. 30 is the Frobenius norm (smooth; it bounds the spectral norm the
  paper writes from above). The spectral norm is reported as well.
- Sitting: ||J_chair^z D^-1 B|| is about 0.08 (SI units) on the nominal model, so with the
  chair row as written lambda_min(M M^T) >= 1 could not hold for any H (lambda_min is at most
  the Rayleigh quotient on the chair row, that norm squared). The chair row is scaled by a
  constant s_z (a contact row can be scaled freely; only its direction matters): first to
  unit norm at its worst knot, then together with the outputs until (31) holds. s_z is
  returned and must be used with the design.
- kappa is not given in the paper. Default: KAPPA_MARGIN times the bound the (normalised)
  QR start itself meets, sqrt(max_k lambda_max(M M^T)), so the start is feasible and the
  optimum is never worse conditioned than that. An explicit kappa below it raises.
- Quadratic terms (eq. 29) are optional: `quadratic_coords` lists the coordinates whose
  pairwise products enter h0 (moving_coordinates(q) picks those that move along the motion).
  The paper uses linear outputs for the sitting domain; the default here is linear for every
  domain (make_shaping's quadratic="moving" adds them when standing). A small ridge penalty (weight
  `ridge` relative to the start) keeps the quadratic coefficients bounded where the knots do
  not determine them.

Everything returned is plain numpy / Python data.
"""

from __future__ import annotations

from itertools import combinations_with_replacement

import casadi as cs
import numpy as np

NQ = 18
NU = 12
B = np.vstack([np.zeros((6, NU)), np.eye(NU)])
"""Actuation matrix B = [0_{6x12}; I_12]."""
DOMAINS = ("sitting", "standing")
RANK_TOL = 1e-9
KAPPA_MARGIN = 1.05
"""Default kappa: this factor times the bound sqrt(max lambda_max) met by the QR start."""
MAX_BARRIER_STAGES = 30
INTERIOR = 1e-3
"""The barrier starts from the QR start scaled by 1 + INTERIOR (strictly inside (31))."""


# -- model terms at the knots --------------------------------------------------------------
def knot_terms(dyn, q: np.ndarray, domain: str) -> list[dict]:
    """Numeric D, D^-1 and the contact rows at each column of q (18 x N).

    Per knot: "D", "Dinv", "J_r" (rows the outputs are made orthogonal to), "J_v" (rows
    they must stay independent of: the chair's z row when sitting, else 0 x 18) and "J"
    (the full contact Jacobian of the domain in DESIGN.md's order: right foot, left foot,
    chair x y z).
    """
    if domain not in DOMAINS:
        raise ValueError(f"domain must be one of {DOMAINS}, got {domain!r}")
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.shape[0] != NQ:
        raise ValueError(f"q must be 18 x N, got {q.shape}")
    jr, jl = dyn.frame("r_sole")[1], dyn.frame("l_sole")[1]
    jc = dyn.frame("sitting_point")[1] if domain == "sitting" else None
    out = []
    for k in range(q.shape[1]):
        qk = q[:, k]
        d = np.array(dyn.mass_matrix(qk))
        j_stand = np.vstack([np.array(jr(qk)), np.array(jl(qk))])
        if jc is None:
            j_r, j_v, j = j_stand, np.zeros((0, NQ)), j_stand
        else:
            chair = np.array(jc(qk))[:3]
            j_r, j_v, j = np.vstack([j_stand, chair[:2]]), chair[2:3], np.vstack([j_stand, chair])
        out.append({"D": d, "Dinv": np.linalg.inv(d), "J_r": j_r, "J_v": j_v, "J": j})
    return out


def _sqrt_spd(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    w, v = np.linalg.eigh(d)
    if w.min() <= 0:
        raise ValueError("mass matrix is not positive definite")
    return (v * np.sqrt(w)) @ v.T, (v / np.sqrt(w)) @ v.T


def qr_construction(d: np.ndarray, j_r: np.ndarray, j_v: np.ndarray | None = None) -> dict:
    """Appendix B at one configuration: J_h with J_h D^-1 J_r^T = 0 (eq. 37-40).

    Returns {"J_h": (ny, 18), "ny": rank of the last diagonal block of R (R22 in eq. 37,
    R33 with J_v), "R_last": that block, "singular_values": its singular values}.
    J_h = Qbar^T D^1/2 where Qbar^T spans the range of R_last's left singular vectors in Q3
    (= Q3^T up to an orthonormal change of outputs, remark 3, when R_last has full row rank).
    """
    j_v = np.zeros((0, NQ)) if j_v is None else np.atleast_2d(j_v)
    nr, nv = j_r.shape[0], j_v.shape[0]
    if np.linalg.matrix_rank(np.vstack([j_r, j_v])) < nr + nv:
        raise ValueError("contact rows are linearly dependent; the QR construction needs full row rank")
    d_half, d_mhalf = _sqrt_spd(d)
    a = np.hstack([(j_r @ d_mhalf).T, (j_v @ d_mhalf).T, d_mhalf @ B])
    q_full, r = np.linalg.qr(a, mode="complete")
    n = nr + nv
    q3, r_last = q_full[:, n:], r[n:, n:]
    u, s, _ = np.linalg.svd(r_last, full_matrices=False)
    ny = int(np.sum(s > RANK_TOL * s[0])) if s.size and s[0] > 0 else 0
    jbar_h = (q3 @ u[:, :ny]).T
    return {"J_h": jbar_h @ d_half, "ny": ny, "R_last": r_last, "singular_values": s}


# -- outputs h0(q) = H phi(q) ---------------------------------------------------------------
def _pairs(coords) -> list[tuple[int, int]]:
    coords = sorted(set(int(c) for c in coords))
    return list(combinations_with_replacement(coords, 2))


def _phi_jac(q: np.ndarray, pairs) -> np.ndarray:
    """d phi / d q, phi = [q; q_i q_j for (i, j) in pairs]: (18 + len(pairs)) x 18."""
    out = np.zeros((NQ + len(pairs), NQ))
    out[:NQ] = np.eye(NQ)
    for r, (i, j) in enumerate(pairs):
        out[NQ + r, i] += q[j]
        out[NQ + r, j] += q[i]
    return out


def _to_dict(h: np.ndarray, pairs) -> tuple[np.ndarray, list]:
    quad = [(row, i, j, float(h[row, NQ + p])) for p, (i, j) in enumerate(pairs) for row in range(h.shape[0])]
    return h[:, :NQ].copy(), sorted(quad)


def moving_coordinates(q: np.ndarray, threshold: float = 0.05) -> list[int]:
    """Coordinates whose range over the knots q (18 x N) exceeds threshold (m or rad)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    return [int(i) for i in np.flatnonzero(np.ptp(q, axis=1) > threshold)]


def _check_q(q, name="q"):
    q = np.asarray(q, dtype=float)
    if q.shape[0] != NQ:
        raise ValueError(f"{name} must have 18 rows, got shape {q.shape}")
    return q


def h0(vc: dict, q: np.ndarray) -> np.ndarray:
    """h0(q) = H0 q + sum c q_i q_j (eq. 29); q of 18 or 18 x N; returns ny or ny x N."""
    q = _check_q(q)
    out = vc["H0"] @ q
    for row, i, j, c in vc["quadratic"]:
        out[row] += c * q[i] * q[j]
    return out


def J_h(vc: dict, q: np.ndarray) -> np.ndarray:  # noqa: N802 (the paper's name)
    """J_h(q) = d h0 / d q (ny x 18) at one configuration."""
    q = _check_q(q)
    out = np.array(vc["H0"], dtype=float, copy=True)
    for row, i, j, c in vc["quadratic"]:
        out[row, i] += c * q[j]
        out[row, j] += c * q[i]
    return out


def Jdot_h_v(vc: dict, q: np.ndarray, v: np.ndarray) -> np.ndarray:  # noqa: N802
    """Jdot_h(q, v) v (eq. 20): ny; a quadratic term c q_i q_j contributes 2 c v_i v_j."""
    _check_q(q)
    v = _check_q(v, "v")
    out = np.zeros(np.shape(vc["H0"])[0])
    for row, i, j, c in vc["quadratic"]:
        out[row] += 2.0 * c * v[i] * v[j]
    return out


# -- metrics -------------------------------------------------------------------------------
def _chair_rows(terms) -> list[np.ndarray]:
    return [t["J_v"] @ t["Dinv"] @ B for t in terms]


def _m_matrix(jh: np.ndarray, t: dict, s_z: float) -> np.ndarray:
    m = jh @ t["Dinv"] @ B
    if t["J_v"].shape[0]:
        m = np.vstack([s_z * (t["J_v"] @ t["Dinv"] @ B), m])
    return m


def _cond(a: np.ndarray) -> float:
    s = np.linalg.svd(a, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def _max_cosine(jh: np.ndarray, t: dict) -> float:
    """Largest cosine between the row spaces of J_h and J_r in the D^-1 metric (0: orthogonal)."""
    _, dmh = _sqrt_spd(t["D"])
    qa = np.linalg.qr((jh @ dmh).T)[0]
    qb = np.linalg.qr((t["J_r"] @ dmh).T)[0]
    return float(np.linalg.svd(qa.T @ qb, compute_uv=False)[0])


def _stats(x) -> dict:
    x = np.asarray(x, dtype=float)
    return {"min": float(x.min()), "mean": float(x.mean()), "max": float(x.max())}


def evaluate_design(vc: dict, terms: list[dict], q: np.ndarray, s_z: float = 1.0) -> dict:
    """Per-knot metrics of a design along configurations q (18 x N) with their knot_terms.

    "objective": eq. 30 (Frobenius); "ortho_fro", "ortho_spectral": ||J_h D^-1 J_r^T|| stats;
    "ortho_cosine": largest principal cosine between the row spaces of J_h and J_r in the
    D^-1 metric (geometric, scale-free; eq. 30 does not minimise it, and the optimum can
    trade a larger angle in directions where J D^-1 J^T is small for a smaller coupling);
    "lambda_min", "lambda_max": of M M^T; "cond_M"; "cond_I": condition number of the
    constraint interaction matrix of eq. 22 with the domain's full contact Jacobian;
    "cond_contact_rows": that of its top block row [J D^-1 J^T, J D^-1 B] alone (fixed by
    the model and the contacts, whatever J_h is);
    "chair_z_coupling" (sitting): ||J_h D^-1 J_chair^z^T||, which should not vanish.
    """
    q = np.atleast_2d(q)
    fro, spec, cosine, lmin, lmax, cm, ci, cc, cz = [], [], [], [], [], [], [], [], []
    for k, t in enumerate(terms):
        jh = J_h(vc, q[:, k])
        res = jh @ t["Dinv"] @ t["J_r"].T
        fro.append(np.linalg.norm(res))
        spec.append(np.linalg.norm(res, 2))
        cosine.append(_max_cosine(jh, t))
        m = _m_matrix(jh, t, s_z)
        ev = np.linalg.eigvalsh(m @ m.T)
        lmin.append(ev[0])
        lmax.append(ev[-1])
        cm.append(_cond(m))
        top = np.hstack([t["J"] @ t["Dinv"] @ t["J"].T, t["J"] @ t["Dinv"] @ B])
        bottom = np.hstack([jh @ t["Dinv"] @ t["J"].T, jh @ t["Dinv"] @ B])
        ci.append(_cond(np.vstack([top, bottom])))
        cc.append(_cond(top))
        if t["J_v"].shape[0]:
            cz.append(np.linalg.norm(jh @ t["Dinv"] @ t["J_v"].T))
    out = {
        "objective": float(np.mean(np.square(fro))),
        "ortho_fro": _stats(fro),
        "ortho_spectral": _stats(spec),
        "ortho_cosine": _stats(cosine),
        "lambda_min": _stats(lmin),
        "lambda_max": _stats(lmax),
        "cond_M": _stats(cm),
        "cond_I": _stats(ci),
        "cond_contact_rows": _stats(cc),
    }
    if cz:
        out["chair_z_coupling"] = _stats(cz)
    return out


def hermite_midpoints(q: np.ndarray, v: np.ndarray, duration: float) -> np.ndarray:
    """Configurations half-way between equally spaced knots (cubic Hermite from q and v):
    held-out points to check a design between the knots it was fitted on."""
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    h = duration / (q.shape[1] - 1)
    return 0.5 * (q[:, :-1] + q[:, 1:]) + h / 8.0 * (v[:, :-1] - v[:, 1:])


# -- optimisation --------------------------------------------------------------------------
class BarrierProblem:
    """Eq. 30-32 on the knots of one domain, in the variables H = [H0, quadratic] (ny x p).

    With phi(q) = [q; q_i q_j for the pairs] and Phi_k = d phi / d q at q_k (p x 18),
    J_h(q_k) = H Phi_k, so the objective is f(H) = tr(H W H^T), W = mean_k G_k G_k^T with
    G_k = Phi_k D^-1 J_r^T, and M_k = E_k + P H F_k with F_k = Phi_k D^-1 B, E_k the (scaled)
    chair row on top when sitting and P = [0; I] the selector of the outputs' rows.

    The matrix inequalities I <= M M^T <= kappa^2 I are handled by a log-det barrier (the
    standard interior-point treatment of semidefinite constraints):
        phi(H) = f(H)/f0 + ridge |H_quad|^2 / h2
                 - mu sum_k [log det(M_k M_k^T - I) + log det(kappa^2 I - M_k M_k^T)],
    f0 and h2 the start's objective and squared norm (so mu and ridge are relative).
    """

    def __init__(self, terms, q, pairs, s_z, ridge, ny):
        self.ny, self.p = ny, NQ + len(pairs)
        phis = [_phi_jac(q[:, k], pairs) for k in range(len(terms))]
        g = [phi @ t["Dinv"] @ t["J_r"].T for phi, t in zip(phis, terms)]
        self.f = [phi @ t["Dinv"] @ B for phi, t in zip(phis, terms)]
        self.chair = [s_z * (t["J_v"] @ t["Dinv"] @ B) for t in terms]
        self.w = sum(gk @ gk.T for gk in g) / len(terms)
        self.ridge = ridge
        self.quad = np.zeros((ny, self.p))
        self.quad[:, NQ:] = 1.0

    def objective(self, h: np.ndarray) -> float:
        """Eq. 30 (Frobenius): mean_k ||J_h(q_k) D^-1 J_r^T||_F^2."""
        return float(np.sum((h @ self.w) * h))

    def m(self, h, k):
        mk = h @ self.f[k]
        return np.vstack([self.chair[k], mk]) if self.chair[k].shape[0] else mk

    def feasible(self, h, kappa) -> bool:
        """(31)-(32) strictly at every knot."""
        for k in range(len(self.f)):
            mm = self.m(h, k) @ self.m(h, k).T
            ev = np.linalg.eigvalsh(mm)
            if ev[0] <= 1.0 or ev[-1] >= kappa**2:
                return False
        return True

    def barrier_terms(self, h, kappa, with_derivatives=True):
        """sum_k [log det(MM^T - I) + log det(kappa^2 I - MM^T)], its gradient and Hessian
        (over vec(H), row-major), or None outside the feasible set."""
        ny, p = self.ny, self.p
        val, grad, hess = 0.0, np.zeros((ny, p)), np.zeros((ny, p, ny, p))
        for k, fk in enumerate(self.f):
            mk = self.m(h, k)
            n = mk.shape[0]
            o = n - ny
            mm = mk @ mk.T
            for sigma, x in ((1.0, mm - np.eye(n)), (-1.0, kappa**2 * np.eye(n) - mm)):
                try:
                    low = np.linalg.cholesky(x)
                except np.linalg.LinAlgError:
                    return None
                val += 2.0 * float(np.sum(np.log(np.diag(low))))
                if not with_derivatives:
                    continue
                # d log det X = 2 sigma tr(M^T Y dM), Y = X^-1; dM = P dH F.
                y = np.linalg.inv(x)
                ym = (y @ mk)[o:]
                grad += 2.0 * sigma * ym @ fk.T
                # Hessian in M: 2 sigma Y_ia d_jb - 2 Y_ia N_bj - 2 (YM)_ib (YM)_aj, N = M^T Y M;
                # chained through dM = P dH F.
                ys = y[o:, o:]
                n_mat = mk.T @ y @ mk
                s1 = fk @ fk.T
                s2 = fk @ n_mat @ fk.T
                a = fk @ ym.T  # (p, ny): A_cr = sum_j F_cj (YM)_rj
                hess += 2.0 * sigma * np.einsum("rs,cd->rcsd", ys, s1)
                hess -= 2.0 * np.einsum("rs,cd->rcsd", ys, s2)
                hess -= 2.0 * np.einsum("cs,dr->rcsd", a, a)
        return val, grad.ravel(), hess.reshape(ny * p, ny * p)

    def solve(self, h_start, kappa, mu0=1e-2, rel_gap=1e-6, max_iter=200):
        """Minimise phi from a strictly feasible h_start by damped Newton steps (_newton_step,
        with a backtracking line search that stays strictly feasible), for mu decreasing 10x at a time
        from mu0, each stage warm-started. A stage stops when the Newton decrement is below
        1e-3 mu m (m = sum of the matrix sizes under the barrier, so mu m bounds the
        suboptimality of a barrier minimiser); the path stops once mu m <= rel_gap f/f0.

        Returns (H, {"stages": [(mu, Newton iterations, final Newton decrement)],
        "converged": every stage reached its tolerance}).
        """
        if not self.feasible(h_start, kappa):
            raise ValueError("the start must satisfy (31)-(32) strictly (is kappa below the start's bound?)")
        ny, p = self.ny, self.p
        h2 = float(np.sum(h_start**2))
        f0 = max(self.objective(h_start), 1e-12 * float(np.linalg.norm(self.w)) * h2, 1e-300)
        hess_f = np.kron(np.eye(ny), 2.0 * self.w / f0) + np.diag((2.0 * self.ridge / h2) * self.quad.ravel())

        def phi(x, mu_k, derivatives=True):
            hm = x.reshape(ny, p)
            b = self.barrier_terms(hm, kappa, derivatives)
            if b is None:
                return None
            val = self.objective(hm) / f0 + self.ridge * float(np.sum((hm * self.quad) ** 2)) / h2 - mu_k * b[0]
            if not derivatives:
                return val
            grad = (2.0 * hm @ self.w / f0).ravel() + (2.0 * self.ridge / h2) * (hm * self.quad).ravel() - mu_k * b[1]
            return val, grad, hess_f - mu_k * b[2]

        x = h_start.ravel().copy()
        stages, converged = [], True
        m_total = 2 * sum(self.m(h_start, k).shape[0] for k in range(len(self.f)))
        mu_k = mu0
        for _ in range(MAX_BARRIER_STAGES):
            tol = 1e-3 * mu_k * m_total
            done = False
            iterations = 0
            for _ in range(max_iter):
                val, grad, hess = phi(x, mu_k)
                step = _newton_step(hess, grad, _gauge_basis(x.reshape(ny, p)))
                decrement = float(-grad @ step)
                iterations += 1
                if decrement < tol:
                    done = True
                    break
                t = 1.0
                while t > 1e-12:
                    trial = phi(x + t * step, mu_k, derivatives=False)
                    if trial is not None and trial <= val - 0.25 * t * decrement:
                        break
                    t *= 0.5
                else:  # no decrease left at machine precision
                    done = decrement < 1e3 * tol
                    break
                x = x + t * step
            converged &= done
            stages.append((mu_k, iterations, decrement))
            if mu_k * m_total <= rel_gap * self.objective(x.reshape(ny, p)) / f0:
                break
            mu_k *= 0.1
        return x.reshape(ny, p), {"stages": stages, "converged": bool(converged)}


def _newton_step(hess: np.ndarray, grad: np.ndarray, gauge: np.ndarray) -> np.ndarray:
    """A descent step: -sum over the eigenpairs (lambda, e) of P hess P of e e^T P grad / |lambda|.

    phi(U H) = phi(H) for orthonormal U (remark 3), so the Hessian is singular along the
    tangent of that orbit, spanned by the orthonormal columns G of `gauge`; P = I - G G^T
    takes it out. Negative eigenvalues (phi is not convex) are flipped, and eigenvalues below
    1e-13 of the largest are left out: at small mu the barrier makes the Hessian too badly
    conditioned for a factorisation in double precision (curvature ~ 1/mu across active
    bounds, ~ mu along directions neither the objective nor an active bound sees), and the
    directions left out are the ones that do not change the objective.
    """
    h = 0.5 * (hess + hess.T)
    hg = h @ gauge
    h = h - gauge @ hg.T - hg @ gauge.T + gauge @ (gauge.T @ hg) @ gauge.T
    g = grad - gauge @ (gauge.T @ grad)
    ev, vec = np.linalg.eigh(h)
    keep = np.abs(ev) > 1e-13 * max(1e-300, float(np.abs(ev).max()))
    step = -vec[:, keep] @ ((vec[:, keep].T @ g) / np.abs(ev[keep]))
    return step - gauge @ (gauge.T @ step)


def _gauge_basis(h: np.ndarray) -> np.ndarray:
    """Orthonormal basis of {vec(A H) : A skew} (row-major vec), the directions along which
    H -> U H leaves the design problem unchanged."""
    ny = h.shape[0]
    cols = []
    for a in range(ny):
        for b in range(a + 1, ny):
            d = np.zeros_like(h)
            d[a], d[b] = h[b], -h[a]
            cols.append(d.ravel())
    if not cols:
        return np.zeros((h.size, 0))
    q, r = np.linalg.qr(np.array(cols).T)
    return q[:, np.abs(np.diag(r)) > 1e-12 * max(1.0, float(np.abs(r).max()))]


def _logdet_chol_sx(a):
    """log det(a) of a symmetric SX matrix through its Cholesky factor: NaN unless a > 0,
    so IPOPT's line search cuts back any trial step that leaves the feasible set."""
    n = a.shape[0]
    low = [[None] * n for _ in range(n)]
    out = 0
    for j in range(n):
        d = a[j, j] - sum(low[j][k] ** 2 for k in range(j))
        low[j][j] = cs.sqrt(d)
        out += cs.log(d)
        for i in range(j + 1, n):
            low[i][j] = (a[i, j] - sum(low[i][k] * low[j][k] for k in range(j))) / low[j][j]
    return out


def solve_ipopt(prob: BarrierProblem, h_start, kappa, mu=(1e-2, 1e-10), max_iter=300):
    """The same barrier problem solved by IPOPT (exact Hessian from CasADi): an independent
    cross-check of BarrierProblem.solve, much slower (its symbolic Hessian is dense)."""
    ny, p = prob.ny, prob.p
    h2 = float(np.sum(h_start**2))
    f0 = max(prob.objective(h_start), 1e-12 * float(np.linalg.norm(prob.w)) * h2, 1e-300)
    hv = cs.SX.sym("H", ny, p)
    muv = cs.SX.sym("mu")
    cost = cs.sum1(cs.sum2((hv @ cs.DM(prob.w)) * hv)) / f0
    cost += prob.ridge * cs.sumsqr(hv * cs.DM(prob.quad)) / h2
    barrier = 0
    for k, fk in enumerate(prob.f):
        m = hv @ cs.DM(fk)
        if prob.chair[k].shape[0]:
            m = cs.vertcat(cs.DM(prob.chair[k]), m)
        mm = m @ m.T
        eye = cs.DM.eye(mm.shape[0])
        barrier += _logdet_chol_sx(mm - eye) + _logdet_chol_sx(kappa**2 * eye - mm)
    opts = {
        "print_time": False,
        "show_eval_warnings": False,
        "ipopt": {"print_level": 0, "max_iter": max_iter, "tol": 1e-10, "sb": "yes"},
    }
    solver = cs.nlpsol("vc", "ipopt", {"x": cs.vec(hv.T), "p": muv, "f": cost - muv * barrier}, opts)
    x = h_start.ravel()
    statuses = []
    mu_k = mu[0]
    while mu_k >= mu[1] * (1 - 1e-9):
        sol = solver(x0=x, p=mu_k)
        statuses.append(solver.stats()["return_status"])
        x_new = np.asarray(sol["x"]).ravel()
        if np.all(np.isfinite(x_new)):
            x = x_new
        mu_k *= 0.1
    return x.reshape(ny, p), statuses


def design(
    dyn,
    q: np.ndarray,
    domain: str,
    *,
    kappa: float | None = None,
    quadratic_coords=(),
    construction_knots=None,
    validation_q: np.ndarray | None = None,
    ridge: float = 1e-6,
    max_iter: int = 200,
) -> dict:
    """Design the virtual constraints of one domain along the motion q (18 x N knots).

    kappa: bound of eq. 32 (None: KAPPA_MARGIN times each candidate's QR-start value).
    quadratic_coords: coordinates whose pairwise products enter h0 (eq. 29); () is linear.
    construction_knots: knot indices tried as the QR construction point (None: all).
    validation_q: extra configurations (e.g. hermite_midpoints) used for metrics only.
    ridge: weight of the quadratic coefficients' penalty; max_iter: Newton iterations per
    barrier stage.

    Returns {"domain", "H0" (ny x 18), "quadratic" [(row, i, j, coef): coef q_i q_j added to
    output row, i <= j], "s_z" (the chair row's scale in M, 1 when standing), "metrics",
    "start", "candidates"}. "start" is the chosen candidate's normalised QR start in the same
    form ({"H0", "quadratic": [], "metrics"}); "candidates" has one summary per construction
    knot (construction_knot, kappa, feasible, converged, objective_start, objective,
    cond_I_max, cond_M_max). metrics: "ny", "kappa", "s_z", "construction_knot", "solver"
    (BarrierProblem.solve's report), "n_knots", "quadratic_coords", evaluate_design's fields
    at the knots and, with validation_q, "validation" (the same fields there).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    terms = knot_terms(dyn, q, domain)
    pairs = _pairs(quadratic_coords)
    chair = _chair_rows(terms)
    val_terms = knot_terms(dyn, validation_q, domain) if validation_q is not None else None
    knots = range(q.shape[1]) if construction_knots is None else construction_knots
    candidates, best = [], None
    for k0 in knots:
        t0 = terms[k0]
        qr = qr_construction(t0["D"], t0["J_r"], t0["J_v"])
        # Normalise: the outputs' smallest gain sigma_min(J_h D^-1 B) and (sitting) the chair
        # row's norm are both 1 at their worst knot; then both are scaled together so that
        # min_k lambda_min(M M^T) = 1: the QR start meets (31) with equality.
        jh = qr["J_h"] / min(np.linalg.svd(qr["J_h"] @ t["Dinv"] @ B, compute_uv=False)[-1] for t in terms)
        s_z = 1.0 / min(float(np.linalg.norm(c)) for c in chair) if domain == "sitting" else 1.0
        c = 1.0 / np.sqrt(min(np.linalg.eigvalsh(m @ m.T)[0] for m in (_m_matrix(jh, t, s_z) for t in terms)))
        jh, s_z = jh * c, s_z * c
        start = {"H0": jh, "quadratic": []}
        m_start = evaluate_design(start, terms, q, s_z)
        kap_start = float(np.sqrt(m_start["lambda_max"]["max"]))
        kap = kappa if kappa is not None else KAPPA_MARGIN * kap_start
        if kap <= (1.0 + INTERIOR) * kap_start:
            raise ValueError(
                f"kappa = {kap:.4g} is below the bound the QR start at knot {k0} meets "
                f"({(1.0 + INTERIOR) * kap_start:.4g}); raise kappa or leave it None"
            )
        prob = BarrierProblem(terms, q, pairs, s_z, ridge, jh.shape[0])
        # The barrier needs a strictly feasible start: the QR start pushed just inside (31).
        h_start = np.hstack([(1.0 + INTERIOR) * jh, np.zeros((jh.shape[0], len(pairs)))])
        h, status = prob.solve(h_start, kap, max_iter=max_iter)
        h0_mat, quad = _to_dict(h, pairs)
        vc = {"H0": h0_mat, "quadratic": quad}
        metrics = evaluate_design(vc, terms, q, s_z)
        feasible = metrics["lambda_min"]["min"] >= 1.0 - 1e-6 and metrics["lambda_max"]["max"] <= kap**2 * (1 + 1e-6)
        candidates.append(
            {
                "construction_knot": int(k0),
                "kappa": kap,
                "feasible": feasible,
                "converged": status["converged"],
                "objective_start": m_start["objective"],
                "objective": metrics["objective"],
                "cond_I_max": metrics["cond_I"]["max"],
                "cond_M_max": metrics["cond_M"]["max"],
            }
        )
        key = (not feasible, metrics["cond_I"]["max"])
        if best is None or key < best[0]:
            metrics.update(
                ny=int(qr["ny"]),
                kappa=kap,
                s_z=s_z,
                construction_knot=int(k0),
                solver=status,
                n_knots=int(q.shape[1]),
                quadratic_coords=sorted(set(int(i) for i in quadratic_coords)),
            )
            if val_terms is not None:
                metrics["validation"] = evaluate_design(vc, val_terms, validation_q, s_z)
                m_start["validation"] = evaluate_design(start, val_terms, validation_q, s_z)
            best = (key, vc, metrics, {"H0": jh.copy(), "quadratic": [], "metrics": m_start}, s_z)
    if best is None:
        raise ValueError("no construction knot given")
    _, vc, metrics, start, s_z = best
    return {
        "domain": domain,
        "H0": vc["H0"],
        "quadratic": vc["quadratic"],
        "s_z": s_z,
        "metrics": metrics,
        "start": start,
        "candidates": candidates,
    }


def flat_metrics(res: dict) -> dict:
    """The headline numbers of a design as a flat {name: float} (the motion file's
    virtual_constraints.metrics)."""
    m = res["metrics"]
    out = {
        "ny": float(m["ny"]),
        "kappa": float(m["kappa"]),
        "s_z": float(m["s_z"]),
        "construction_knot": float(m["construction_knot"]),
        "objective": m["objective"],
        "objective_qr_start": res["start"]["metrics"]["objective"],
    }
    keys = ["ortho_fro", "ortho_spectral", "ortho_cosine", "cond_M", "cond_I", "lambda_min", "lambda_max"]
    if "chair_z_coupling" in m:
        keys.append("chair_z_coupling")
    for key in keys:
        for stat in ("min", "mean", "max"):
            out[f"{key}_{stat}"] = m[key][stat]
    if "validation" in m:
        for key in ("ortho_fro", "cond_M", "lambda_min"):
            for stat in ("min", "mean", "max"):
                out[f"midpoints_{key}_{stat}"] = m["validation"][key][stat]
    return {k: float(v) for k, v in out.items()}


def remeasured(dyn, vc_msg: dict, q: np.ndarray, v: np.ndarray, duration: float, sitting: bool) -> dict:
    """The motion file's virtual_constraints message `vc_msg` (a design made on another
    motion) with its knot metrics evaluated along this motion's knots q, v (18 x N) and
    their Hermite midpoints; the design itself (H0, s_z, kappa) unchanged."""
    kind = "sitting" if sitting else "standing"
    vc = {"H0": np.asarray(vc_msg["h0"], dtype=float), "quadratic": [(r["row"], r["i"], r["j"], r["coef"]) for r in vc_msg["quadratic"]]}
    old = vc_msg["metrics"]
    q = np.atleast_2d(np.asarray(q, dtype=float))
    mid = hermite_midpoints(q, np.asarray(v, dtype=float), duration)
    metrics = evaluate_design(vc, knot_terms(dyn, q, kind), q, old["s_z"])
    metrics.update(ny=old["ny"], kappa=old["kappa"], s_z=old["s_z"], construction_knot=old["construction_knot"])
    metrics["validation"] = evaluate_design(vc, knot_terms(dyn, mid, kind), mid, old["s_z"])
    flat = flat_metrics({"metrics": metrics, "start": {"metrics": {"objective": old["objective_qr_start"]}}})
    return {**vc_msg, "metrics": flat}


MAX_CANDIDATES = 6
"""Construction knots make_shaping tries by default (each is a barrier solve over all the
domain's knots, so trying every knot costs O(N^2))."""


def candidate_knots(n: int, count: int = MAX_CANDIDATES) -> list[int]:
    """At most `count` knot indices spread evenly over 0..n-1, both ends included."""
    return sorted({int(round(k)) for k in np.linspace(0, n - 1, min(n, count))})


def make_shaping(dyn, quadratic: dict | str = "linear", **design_kwargs):
    """A `shaping(domain_name, sitting, knots) -> (virtual_constraints, bezier)` callable
    for pipeline.motion_dict: design() on the knots as a sitting or a standing domain (by
    default from the construction knots of candidate_knots, with the Hermite midpoints as
    held-out checks), then the least-squares Bezier fit of h0(q(t_k)) (degree 5 sitting, 6
    standing) over the domain's time span.

    quadratic: "linear" (h0 = H0 q in every domain, the default), "moving" (quadratic terms
    on the coordinates that move, standing domains), or {domain name: coordinates}. On the
    nominal chair-to-stand, "moving" makes the standing outputs more orthogonal to the
    contacts (||J_h D^-1 J^T||_F max 0.21 against 0.84) but worse conditioned (cond M max 3.8
    against 2.9, Section V's criterion) and its design takes about 15x longer."""
    from . import bezier as bz

    def shaping(domain: str, sitting: bool, knots: dict):
        kind = "sitting" if sitting else "standing"
        q, v, t = knots["q"], knots["qdot"], np.asarray(knots["t"], dtype=float)
        duration = float(t[-1] - t[0])
        if isinstance(quadratic, dict):
            coords = quadratic.get(domain, ())
        elif quadratic == "moving":
            coords = () if sitting else moving_coordinates(q)
        elif quadratic == "linear":
            coords = ()
        else:
            raise ValueError(f"quadratic must be 'linear', 'moving' or a dict, got {quadratic!r}")
        kwargs = dict(design_kwargs)
        kwargs.setdefault("construction_knots", candidate_knots(q.shape[1]))
        res = design(dyn, q, kind, quadratic_coords=coords, validation_q=hermite_midpoints(q, v, duration), **kwargs)
        outputs = [f"{domain}_h{r}" for r in range(res["H0"].shape[0])]
        vc_msg = {
            "outputs": outputs,
            "h0": res["H0"],
            "quadratic": [{"row": r, "i": i, "j": j, "coef": c} for r, i, j, c in res["quadratic"]],
            "metrics": flat_metrics(res),
        }
        degree = bz.DEGREE[kind]
        coeffs = bz.fit(t, h0(res, q), degree)
        bz_msg = {"degree": degree, "coefficients": coeffs, "fit_error": bz.fit_error(coeffs, t, h0(res, q))["max"]}
        return vc_msg, bz_msg

    return shaping
