"""Chair-to-stand (Section II-C): hybrid trapezoidal collocation over sitting and standing.

The knots carry q, v, a (18 each), u (12), the user force zeta in world axes (Table 10 bounds
it in the spatial frame) and the contact wrenches Gamma in DESIGN.md's order [right foot (6),
left foot (6), chair (3)]; each domain has a free duration; the feet placement and the chair
point are decision variables too. The motion is symmetric by construction: the decision
variables are its sagittal half, mirrored by the MIRROR_* maps (the mirrored joint axes make
equal left and right angles mirror-symmetric). Contacts (eq. 2) hold at acceleration level at
every knot and at position level at the first; the wrenches are the multipliers of eq. 1.
Sitting ends when the chair's force reaches 0 (eq. 6). Constraints: eq. 7-11, the ZMP in
SP_both_opt, Tables 7-12 (see `_build` and `_path_constraints`). The trapezoidal rule is
second order and cheap, and its knots are exactly what the MCAP file stores.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import casadi as cs
import numpy as np

from .coordinates import ACTUATED_JOINTS, torso_rotation
from .dynamics import GRAVITY, Dynamics

ROOT = Path(__file__).resolve().parents[2]
KNEES = (9, 15)
PITCH = 4
# The sagittal half of the symmetric motion: base x, z, pitch and the left leg.
REDUCED = [0, 2, 4, 6, 7, 8, 9, 10, 11]
MIRROR_Q = np.zeros((18, 9))
for _col, _row in enumerate(REDUCED):
    MIRROR_Q[_row, _col] = 1.0
for _j in range(6):  # the mirrored axes make equal angles mirror-symmetric
    MIRROR_Q[12 + _j, 3 + _j] = 1.0
MIRROR_U = np.vstack([np.eye(6), np.eye(6)])
MIRROR_ZETA = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
# Gamma = [right foot, left foot, chair]; the right foot's wrench mirrors the left's
# (y force, x and z moments change sign); the chair force has no y.
_FOOT_MIRROR = np.diag([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
MIRROR_GAMMA_STAND = np.vstack([_FOOT_MIRROR, np.eye(6)])
MIRROR_GAMMA_SIT = np.zeros((15, 8))
MIRROR_GAMMA_SIT[:12, :6] = MIRROR_GAMMA_STAND
MIRROR_GAMMA_SIT[12, 6] = 1.0
MIRROR_GAMMA_SIT[14, 7] = 1.0


@dataclass
class Settings:
    """Problem data of the chair-to-stand motion; defaults are the paper's nominal case."""

    urdf: Path = ROOT / "assets" / "urdf" / "exo_nominal.urdf"
    user_mass: float = 73.0
    chair_height: float = 0.6
    mu_feet: float = 0.9
    mu_chair: float = 0.5
    gamma_feet: float = 0.03
    """Torsional friction |Mz| <= gamma Fz, m (DESIGN.md: a few centimetres for a foot)."""
    knots_sit: int = 11
    knots_stand: int = 26
    t_sit: tuple[float, float] = (1.0, 1.5)
    t_stand: tuple[float, float] = (2.0, 3.5)
    feet_min_share: float = 0.2
    """Eq. 8 asks the feet to carry >= 0.3 m g while sitting, but Table 12 asks the chair to
    carry >= 0.8 m g at the start, at rest and without user force: 0.8 + 0.3 > 1 cannot hold.
    We keep Table 12 and use 0.2, the largest share consistent with it."""
    zmp_margin: float = 0.03
    """SP_*_opt: the support polygons shrunk by this margin, m."""
    chair_gap: float = 0.10
    """Open space between the chair's front edge and the heels, m (Section II-D)."""
    weights: dict = field(default_factory=lambda: {"u": 1.0, "zeta": 20.0, "pitch_rate": 1.0, "pitch_acc": 0.1})


def load_limits() -> dict:
    return json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())


class ChairToStand:
    """Builds and solves the NLP; `solve()` returns a dict of numpy arrays per domain."""

    def __init__(self, s: Settings = Settings()):
        self.s = s
        self.dyn = Dynamics(s.urdf)
        self.limits = load_limits()
        self.opti = cs.Opti()
        self.mass = self.dyn.mass
        self.weight = self.mass * GRAVITY
        self.user_weight = s.user_mass * GRAVITY
        self.sole = self.limits["sole"]
        self._frames = {n: self.dyn.frame(n) for n in ("l_sole", "r_sole", "sitting_point", "torso_top")}
        self.domains = {}
        self._build()

    # -- kinematic helpers (symbolic) ---------------------------------------------------
    def _pos(self, name, q):
        return self._frames[name][0](q)[:3, 3]

    def _rot(self, name, q):
        return self._frames[name][0](q)[:3, :3]

    def _jac(self, name, q):
        return self._frames[name][1](q)

    def _contact_jacobian(self, q, sitting):
        rows = [self._jac("r_sole", q), self._jac("l_sole", q)]
        if sitting:
            rows.append(self._jac("sitting_point", q)[:3, :])
        return cs.vertcat(*rows)

    # -- problem ----------------------------------------------------------------------
    def _build(self):
        o, s = self.opti, self.s
        self.foot_x = o.variable()
        self.foot_width = o.variable()  # distance between the sole centres
        self.chair_x = o.variable()
        o.subject_to(o.bounded(0.32, self.foot_width, 0.5))  # Table 10
        feet = {
            "l_sole": cs.vertcat(self.foot_x, self.foot_width / 2, 0),
            "r_sole": cs.vertcat(self.foot_x, -self.foot_width / 2, 0),
        }
        chair = cs.vertcat(self.chair_x, 0, s.chair_height)
        half_len, half_w = self.sole["length_m"] / 2, self.sole["width_m"] / 2
        heel = self.foot_x - half_len
        toe = self.foot_x + half_len
        # The chair's front edge stands chair_gap behind the heels; the seat point is on it or
        # behind (Section II-D).
        o.subject_to(self.chair_x <= heel - s.chair_gap)
        outer = self.foot_width / 2 + half_w
        m = s.zmp_margin
        sp_both = (self.chair_x + m, toe - m, -outer + m, outer - m)
        sp_feet = (heel + m, toe - m, -outer + m, outer - m)

        cost = 0
        previous = None
        for name, sitting, n, (t_lo, t_hi) in (
            ("sitting", True, s.knots_sit, s.t_sit),
            ("standing", False, s.knots_stand, s.t_stand),
        ):
            nc = 15 if sitting else 12
            # Symmetric motion by construction: the decision variables are the sagittal-plane
            # half (REDUCED coordinates, the left foot's wrench, the chair's x and z force) and
            # the full quantities are their mirror images (MIRROR_* maps). Constraining
            # left = right instead would make IPOPT's Jacobian rank-deficient.
            qr, vr, ar = o.variable(9, n), o.variable(9, n), o.variable(9, n)
            # Forces and torques are decision variables in units of their natural scale (total
            # weight, user weight, Table 8 torque), so that IPOPT sees numbers of order one.
            ul, zr, gr = o.variable(6, n), o.variable(2, n), o.variable(8 if sitting else 6, n)
            u_scale = np.array([self.limits["joints"][jn]["torque_max_nm"] for jn in ACTUATED_JOINTS[:6]])
            d = {
                "q": MIRROR_Q @ qr,
                "v": MIRROR_Q @ vr,
                "a": MIRROR_Q @ ar,
                "u": MIRROR_U @ (u_scale[:, None] * ul),
                "zeta": MIRROR_ZETA @ (self.user_weight * zr),
                "gamma": (MIRROR_GAMMA_SIT if sitting else MIRROR_GAMMA_STAND) @ (self.weight * gr),
                "T": o.variable(),
                "_reduced": (qr, vr, ar, ul, zr, gr),
            }
            self.domains[name] = d
            o.subject_to(o.bounded(t_lo, d["T"], t_hi))
            h = d["T"] / (n - 1)
            q, v, a, u, z, g = d["q"], d["v"], d["a"], d["u"], d["zeta"], d["gamma"]
            if previous is not None:
                o.subject_to(d["_reduced"][0][:, 0] == previous["_reduced"][0][:, -1])
                o.subject_to(d["_reduced"][1][:, 0] == previous["_reduced"][1][:, -1])
            for k in range(n):
                qk, vk, ak = q[:, k], v[:, k], a[:, k]
                # eq. 1: D a + h = B u + J^T Gamma + J_ext^T zeta (zeta in world axes)
                j = self._contact_jacobian(qk, sitting)
                j_ext = self._jac("torso_top", qk)[:3, :]
                bu = cs.vertcat(cs.DM.zeros(6), u[:, k])
                residual = self.dyn.mass_matrix(qk) @ ak + self.dyn.bias(qk, vk) - bu - j.T @ g[:, k] - j_ext.T @ z[:, k]
                # The other rows (y, yaw, roll, right leg) hold by mirror symmetry.
                o.subject_to(residual[REDUCED] / self.weight == 0)
                # Contacts (eq. 2) at acceleration level at every knot, J a + Jdot v = 0, and at
                # position level at the first knot (velocities start at zero): the wrenches are
                # then tied to the contact directly (position-level constraints alone leave them
                # to second differences of the positions, which stalls IPOPT). The left sole and
                # the chair's x and z stand for all contacts by symmetry.
                acc = self._frames["l_sole"][1](qk) @ ak + self._frames["l_sole"][2](qk, vk)
                o.subject_to(acc == 0)
                if sitting:
                    acc_c = self._frames["sitting_point"][1](qk) @ ak + self._frames["sitting_point"][2](qk, vk)
                    o.subject_to(cs.vertcat(acc_c[0], acc_c[2]) == 0)
                if sitting and k == 0:
                    o.subject_to(self._pos("l_sole", qk) == feet["l_sole"])
                    r = self._rot("l_sole", qk)
                    o.subject_to(cs.vertcat(r[2, 0], r[2, 1], r[1, 0]) == 0)
                    p = self._pos("sitting_point", qk)
                    o.subject_to(cs.vertcat(p[0], p[2]) == cs.vertcat(chair[0], chair[2]))
                # Where an equality fixes a quantity at the edge of its inequality (the chair's
                # force at the guard, the user force at the ends), the inequality is left out:
                # both together would violate LICQ and stall IPOPT.
                released = sitting and k == n - 1
                no_user_force = (sitting and k == 0) or (not sitting and k == n - 1)
                final = not sitting and k == n - 1
                self._path_constraints(qk, vk, u[:, k], z[:, k], g[:, k], sitting, sp_both, released, no_user_force, final)
                if k < n - 1:
                    qr, vr, ar = d["_reduced"][:3]
                    o.subject_to(qr[:, k + 1] == qr[:, k] + h / 2 * (vr[:, k] + vr[:, k + 1]))
                    o.subject_to(vr[:, k + 1] == vr[:, k] + h / 2 * (ar[:, k] + ar[:, k + 1]))
                # eq. 15 with normalised terms, trapezoidal weights
                wk = h * (0.5 if k in (0, n - 1) else 1.0)
                umax = np.array([self.limits["joints"][jn]["torque_max_nm"] for jn in ACTUATED_JOINTS])
                w = s.weights
                cost += wk * (
                    w["u"] * cs.sumsqr(u[:, k] / umax)
                    + w["zeta"] * cs.sumsqr(z[:, k] / self.user_weight)
                    + w["pitch_rate"] * vk[PITCH] ** 2
                    + w["pitch_acc"] * ak[PITCH] ** 2
                    # The two feet close a loop: their wrenches have an internal-force null
                    # space. A tiny penalty picks the smallest internal force.
                    + 1e-6 * cs.sumsqr(g[:, k] / self.weight)
                )
            if sitting:
                fz = self.weight * d["_reduced"][5][7, :]
                # Chair force rate (Table 10; F_chair0 / t_min_sit, in N/s, see README).
                rate = self._chair_rate_limit()
                o.subject_to(o.bounded(-rate * h, fz[1:] - fz[:-1], rate * h))
                # eq. 6 guard: sitting ends when the chair's vertical force reaches 0 (and so,
                # by the friction cone, its whole force).
                o.subject_to(d["_reduced"][5][6:8, n - 1] == 0)
                # Table 11 / 12 initial conditions.
                o.subject_to(d["_reduced"][1][:, 0] == 0)
                o.subject_to(d["_reduced"][2][:, 0] == 0)
                o.subject_to(q[PITCH, 0] == 0)
                o.subject_to(o.bounded(np.radians(60), q[KNEES[0], 0], np.radians(110)))
                o.subject_to(o.bounded(0.8 * self.weight, fz[0], 2 * self.weight))
            else:
                n_last = n - 1
                o.subject_to(d["_reduced"][1][:, n_last] == 0)
                o.subject_to(d["_reduced"][2][:, n_last] == 0)
                # Table 12's final knee 0-15 deg meets Table 10's minimum of 15 deg: it is 15.
                o.subject_to(q[KNEES[0], n_last] == np.radians(15))
                o.subject_to(o.bounded(0, q[PITCH, n_last], np.radians(15)))
                com = self.dyn.com(q[:, n_last])
                o.subject_to(o.bounded(sp_feet[0], com[0], sp_feet[1]))  # CoM y is 0 by symmetry
            previous = d
        o.minimize(cost)

    def _chair_rate_limit(self) -> float:
        """Table 10: |dF_chair^z/dt| <= F_chair0 / t_min_sit, N/s (F_chair0 = 0.8 m g)."""
        return 0.8 * self.weight / self.s.t_sit[0]

    def _path_constraints(self, q, v, u, z, g, sitting, sp_both, released, no_user_force, final):
        o, s, lim = self.opti, self.s, self.limits["joints"]
        # Symmetry holds by construction (torque difference of Table 10: 0 <= 1 N m).
        for k, jn in enumerate(ACTUATED_JOINTS[:6]):  # the right leg equals the left
            j = lim[jn]
            lo = max(j["opt_lower_rad"], np.radians(15)) if "knee" in jn else j["opt_lower_rad"]
            if final and "knee" in jn:
                o.subject_to(q[6 + k] <= j["opt_upper_rad"])  # the final knee is fixed at 15 deg
            else:
                o.subject_to(o.bounded(lo, q[6 + k], j["opt_upper_rad"]))  # Tables 7, 10
            t = j["torque_nominal_nm"] if "ankle" in jn else j["torque_max_nm"]  # Table 8
            o.subject_to(o.bounded(-t, u[k], t))
        if not sitting and not final:  # at the final knot v = 0 already
            o.subject_to(o.bounded(-np.radians(240), v[KNEES[0]], 0))  # Table 10
        # User force in the spatial frame (Table 10): y zero, x and z in [0, TW_user];
        # zero at the start and the end (Table 11).
        if no_user_force:
            o.subject_to(cs.vertcat(z[0], z[2]) == 0)
        else:
            o.subject_to(o.bounded(0, z[0], self.user_weight))
            o.subject_to(o.bounded(0, z[2], self.user_weight))
        # Friction (eq. 9-11) and unilaterality (eq. 7-8) of each contact.
        feet_fz = 0
        for base in (6,):  # the left foot; the right one is its mirror
            fx, fy, fz, mz = g[base], g[base + 1], g[base + 2], g[base + 5]
            lim_f = s.mu_feet * fz / np.sqrt(2)
            o.subject_to(o.bounded(-lim_f, fx, lim_f))
            o.subject_to(o.bounded(-lim_f, fy, lim_f))
            o.subject_to(o.bounded(-s.gamma_feet * fz, mz, s.gamma_feet * fz))
            o.subject_to(fz >= 0)
            feet_fz += 2 * fz
        if sitting and not released:
            fx, fz = g[12], g[14]  # fy = 0 by symmetry
            lim_c = s.mu_chair * fz / np.sqrt(2)
            o.subject_to(o.bounded(-lim_c, fx, lim_c))
            o.subject_to(fz >= 0)
        if sitting:
            o.subject_to(feet_fz >= s.feet_min_share * self.weight)  # eq. 8 (see Settings)
        # ZMP (eq. 12-14) in SP_both_opt, as half-planes multiplied by the total Fz (its y is
        # 0 by symmetry, so only the x half-planes are stated).
        f_tot, n_tot = self._ground_wrench(q, g, z, sitting)
        o.subject_to(-n_tot[1] >= sp_both[0] * f_tot[2])
        o.subject_to(-n_tot[1] <= sp_both[1] * f_tot[2])

    def _ground_wrench(self, q, g, z, sitting):
        """Total wrench reaching the ground (feet, chair, and the user's force passed to the
        chair through the arms) about the world origin: force, moment."""
        f_tot = 0
        n_tot = 0
        for base, frame in ((0, "r_sole"), (6, "l_sole")):
            f, mo = g[base : base + 3], g[base + 3 : base + 6]
            f_tot += f
            n_tot += cs.cross(self._pos(frame, q), f) + mo
        if sitting:
            f = g[12:15]
            f_tot += f
            n_tot += cs.cross(self._pos("sitting_point", q), f)
        # The user's reaction: the user pushes on the torso with zeta, on the chair with -zeta's
        # reaction, so the chair (ground) carries +zeta at the hands; taken at the torso top.
        f_tot += z
        n_tot += cs.cross(self._pos("torso_top", q), z)
        return f_tot, n_tot

    # -- initial guess and solve ---------------------------------------------------------
    def _guess(self, seated, standing):
        for name, d in self.domains.items():
            qr, _, _, _, _, gr = d["_reduced"]
            n = qr.shape[1]
            lo, hi = (0.0, 0.35) if name == "sitting" else (0.35, 1.0)
            for k in range(n):
                t = lo + (hi - lo) * k / (n - 1)
                self.opti.set_initial(qr[:, k], ((1 - t) * seated + t * standing)[REDUCED])
            self.opti.set_initial(d["T"], 1.0 if name == "sitting" else 3.0)
            share = np.zeros(gr.shape[0])
            share[2] = self.weight / (3 if name == "sitting" else 2)
            if name == "sitting":
                share[7] = self.weight / 3
            self.opti.set_initial(gr, np.tile(share[:, None] / self.weight, (1, n)))

    def solve(self, seated, standing, max_iter=3000, print_level=0):
        self._guess(seated, standing)
        self.opti.set_initial(self.foot_x, 0.0)
        self.opti.set_initial(self.foot_width, 0.34)
        self.opti.set_initial(self.chair_x, -0.3)
        self.opti.solver(
            "ipopt",
            {"print_time": False, "expand": True},
            {
                "max_iter": max_iter,
                "print_level": print_level,
                "tol": 1e-6,
                # The optimum is degenerate enough that IPOPT's dual infeasibility stalls near
                # 1e-4 while the constraints are met to 1e-9: accept that, but only with the
                # constraints met tightly.
                "acceptable_tol": 1e-3,
                "acceptable_constr_viol_tol": 1e-8,
                "acceptable_iter": 10,
                "mu_strategy": "adaptive",
            },
        )
        t0 = time.perf_counter()
        sol = self.opti.solve()
        elapsed = time.perf_counter() - t0
        out = {"solve_time_s": elapsed, "iterations": int(sol.stats()["iter_count"]), "objective": float(sol.value(self.opti.f))}
        for name, d in self.domains.items():
            out[name] = {key: np.asarray(sol.value(var)) for key, var in d.items() if not key.startswith("_")}
        out["feet"] = {"x": float(sol.value(self.foot_x)), "width": float(sol.value(self.foot_width))}
        out["chair_x"] = float(sol.value(self.chair_x))
        out["status"] = str(sol.stats()["return_status"])
        return out

    def polygons(self, out) -> dict:
        """The support polygons of the solution as counter-clockwise boxes (world x, y):
        SP_both (the soles and the chair up to the sitting point), SP_feet, and their
        SP_*_opt versions shrunk by the margin."""
        half_len, half_w = self.sole["length_m"] / 2, self.sole["width_m"] / 2
        heel, toe = out["feet"]["x"] - half_len, out["feet"]["x"] + half_len
        outer = out["feet"]["width"] / 2 + half_w
        m = self.s.zmp_margin

        def box(x0, x1, y0, y1):
            return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]

        return {
            "sp_both": box(out["chair_x"], toe, -outer, outer),
            "sp_both_opt": box(out["chair_x"] + m, toe - m, -outer + m, outer - m),
            "sp_feet": box(heel, toe, -outer, outer),
            "sp_feet_opt": box(heel + m, toe - m, -outer + m, outer - m),
        }
