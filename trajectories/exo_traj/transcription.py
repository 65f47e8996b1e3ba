"""Hybrid trapezoidal collocation of a sit-to-stand motion (Sections II-C and III).

A motion is a sequence of domains (`motions.py` defines chair-to-stand and
chair-to-crouch-to-stand). The knots carry q, v, a (18 each), u (12), the user force zeta in
world axes (Table 10 bounds it in the spatial frame) and the contact wrenches Gamma in
DESIGN.md's order [right foot (6), left foot (6), chair (3) while sitting]; each domain has a
free duration; the feet placement and the chair point are decision variables too.

- Symmetric by construction: the decision variables are the sagittal half (base x, z, pitch,
  the left leg, the left foot's wrench, the chair's x and z force), mirrored by the MIRROR_*
  maps (the mirrored joint axes make equal left and right angles mirror-symmetric); the
  dynamics rows of y, yaw, roll and the right leg hold by symmetry. Stating left = right as
  constraints instead made IPOPT's constraint Jacobian rank-deficient.
- Contacts (eq. 2) at acceleration level at every knot, J a + Jdot v = 0, and at position
  level at the first knot (velocities start at zero): the wrenches, the multipliers of eq. 1,
  are then tied to the contact directly (position-level constraints alone leave them to second
  differences of the positions, which stalls IPOPT). The price is the trapezoidal rule's
  O(h^2) drift of the contact points.
- Forces and torques are decision variables in units of their natural scale (total weight,
  user weight, Table 8 torque) and eq. 1 is stated divided by the total weight.
- Where an equality pins a quantity at the edge of an inequality (chair force at the guard,
  user force where it must vanish, the final knee of 15 deg), the inequality is left out at
  that knot: both together violate LICQ and stall IPOPT.
- The torso pitch acceleration stays in the comfort band of Section V-1 (-660 / 494 deg/s^2).
- Each foot's own centre of pressure stays inside its sole (`Settings.foot_cop_margin`) and its
  torsion in a share of its cone (`Settings.torsion_share`); neither is in the paper, whose ZMP
  of all the contacts lets a foot pull (trajectories/README.md).
- The dynamics, the contacts and the ZMP's wrench are SX functions of one knot's reduced values
  (`_knot_function`), called at every knot of the (MX) NLP: CasADi builds their derivatives
  once, not once a knot.
- The trapezoidal rule is second order and cheap, and its knots are exactly what the MCAP file
  stores (feedforward linear between knots).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import casadi as cs
import numpy as np

from .bezier import bernstein
from .bezier import fit as bezier_fit
from .coordinates import ACTUATED_JOINTS
from .dynamics import GRAVITY, Dynamics

ROOT = Path(__file__).resolve().parents[2]
KNEE = 9  # the left knee; the right one (15) mirrors it
PITCH = 4
KNEE_MIN = np.radians(15)  # Table 10
KNEE_RATE_MIN = np.radians(-240)  # Table 10
INITIAL_KNEE_DEG = (60.0, 110.0)
"""Table 12's initial knee range (a chair too high for it lowers the minimum: library.py)."""
PITCH_ACC_BAND = np.radians([-660.0, 494.0])
WARM_MU_INIT = 1e-6
"""IPOPT's first barrier parameter when warm-started with the duals of a neighbouring solve."""  # the nominal user's comfort band (Section V-1)
# The sagittal half of the symmetric motion: base x, z, pitch and the left leg.
REDUCED = [0, 2, 4, 6, 7, 8, 9, 10, 11]
# With both soles flat, the sagittal half has 9 - 6 = 3 free coordinates: torso pitch, hip
# sagittal and knee (indices into REDUCED).
FREE_AT_REST = [2, 5, 6]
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
KNOT_FUNCTIONS: dict[tuple[str, float, str], cs.Function] = {}
"""HybridProblem's knot functions by (URDF, user mass, name): both stages of a motion (and a
library's problems of one user) share them and the derivatives CasADi builds from them."""


@dataclass(frozen=True)
class DomainSpec:
    """One domain of the hybrid model (Section II-C) and its rows of Tables 9-12."""

    name: str
    sitting: bool
    knots: int
    duration: tuple[float, float]
    """Bounds on the free duration, s."""
    zmp_polygon: str
    """`sp_both_opt` or `sp_feet_opt` (Table 10)."""
    guard: str
    """`chair_fz_zero` (eq. 6), `zmp_in_feet_polygon` (Fig. 4b) or `end`."""
    user_force: bool = True
    """False: zeta = 0 throughout (Table 9, standing extend)."""
    user_force_zero_at_end: bool = False
    """Table 11: zeta = 0 at the domain's end (standing; standing shift)."""
    knee_rate_bounded: bool = True
    """Table 10: knee rate in [-240, 0] deg/s (the standing domains)."""
    knee_terminal_weight: float = 0.0
    """eq. 16: k5 ||q_knee(t0) - q_knee(tf)||^2 (the standing shift)."""


@dataclass(frozen=True)
class MotionSpec:
    name: str
    domains: tuple[DomainSpec, ...]
    chair_rate_kg_s: float
    """Table 10's bound on |dF_chair^z/dt|, in the paper's kg/s (times g: N/s)."""
    final_com_polygon: str
    """`sp_feet_opt` (chair-to-stand) or `sp_feet_ss` (chair-to-crouch-to-stand), Table 12."""


@dataclass
class Settings:
    """Problem data shared by both motions; defaults are the paper's nominal case."""

    urdf: Path = ROOT / "assets" / "urdf" / "exo_nominal.urdf"
    user_name: str = "nominal"
    user_mass: float = 73.0
    user_height: float = 1.73
    chair_height: float = 0.6
    mu_feet: float = 0.9
    mu_chair: float = 0.5
    gamma_feet: float = 0.03
    """Torsional friction |Mz| <= gamma Fz, m (DESIGN.md: a few centimetres for a foot)."""
    torsion_share: float = 0.8
    """The share of the torsion cone the motion may use (not in the paper): an optimum riding
    the cone left the closed loop 1-2 N m outside it at the first ticks on the rapier plant,
    whose contact forces ring while they build up."""
    feet_min_share: float = 0.2
    """Eq. 8 asks the feet to carry >= 0.3 m g while sitting, but Table 12 asks the chair to
    carry >= 0.8 m g at the start, at rest and without user force: 0.8 + 0.3 > 1 cannot hold.
    We keep Table 12 and use 0.2, the largest share consistent with it."""
    zmp_margin: float = 0.03
    """SP_*_opt: the support polygons shrunk by this margin, m."""
    foot_cop_margin: float = 0.02
    """Each foot's own centre of pressure stays this far inside its sole, m (not in the paper,
    which bounds only the ZMP of all contacts: without it the optimum let a foot's CoP leave
    its sole behind the heel by up to 13 cm, a pull no real foot can give)."""
    chair_gap: float = 0.10
    """Open space between the chair's front edge and the heels, m (Section II-D)."""
    joint_margin: float = float(np.radians(1.0))
    """The joints stay this far inside Table 7's bounds, rad (not in the paper): the closed
    loop's excursion past a bound falls one for one with it, a degree costs about 5.5 N a hand
    at lift-off, and 2 deg left chair-to-stand infeasible under the comfort cap at 0.60 m
    (trajectories/README.md, "Margins")."""
    torque_share: float = 0.9
    """The share of Table 8's torques the motion may use (not in the paper): the rest is the
    controller's authority to correct errors."""
    friction_share: float = 0.8
    """The share of the feet's and the chair's friction cones (eq. 9-11) the motion may use
    (not in the paper), as `torsion_share` for the torsion."""
    user_force_cap_n: float | None = 25.5
    """Each hand's force at most this, N (None: Table 10's bounds only). The paper's motions
    stay below 25.5 N a hand (Sec. V), a result there, a bound here."""
    weights: dict = field(
        default_factory=lambda: {"u": 1.0, "zeta": 200.0, "pitch_rate": 1.0, "pitch_acc": 0.1, "joint_acc": 0.01}
    )
    """Eq. 15 with normalised terms (u / Table 8 maximum, zeta / user weight, rad/s, rad/s^2)
    plus `joint_acc` on the leg joints' accelerations (rad/s^2): not in the paper; without it
    the optimum extends the knees in a third of the domain with accelerations ringing between
    knots (the trapezoidal rule leaves alternating accelerations unseen) and IPOPT stalls on
    fine grids."""


def load_limits() -> dict:
    return json.loads((ROOT / "assets" / "urdf" / "limits.json").read_text())


class HybridProblem:
    """Builds the NLP of `spec`; `solve()` returns a dict of numpy arrays per domain."""

    def __init__(self, spec: MotionSpec, s: Settings | None = None, bezier: dict | None = None):
        """`bezier`: domain name -> {"P": (r, 9) output rows on the reduced coordinates,
        "degree": M}: those domains are transcribed on Bezier outputs (module docs, "Bezier
        stage") instead of the trapezoidal rule."""
        self.spec = spec
        self.bezier = bezier or {}
        self.s = s = s or Settings()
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

    def _jac(self, name, q):
        return self._frames[name][1](q)

    def _acc(self, name, q, v, a):
        return self._frames[name][1](q) @ a + self._frames[name][2](q, v)

    def _contact_jacobian(self, q, sitting):
        """J of eq. 1 in Gamma order (both soles: the right foot's wrench, the mirror of the
        left's, enters the left-half rows of eq. 1 too)."""
        rows = [self._jac("r_sole", q), self._jac("l_sole", q)]
        if sitting:
            rows.append(self._jac("sitting_point", q)[:3, :])
        return cs.vertcat(*rows)

    # -- functions of one knot's reduced values ------------------------------------------
    def _knot_function(self, name, body, *sizes):
        """`body` (column symbols of `sizes` rows -> a list of expressions) as one SX function,
        called at every knot. CasADi derives the NLP's Jacobian and exact Hessian from this
        small function's own (its reverse mode's Jacobian is the knot's Hessian block:
        jac_penalty 0 asks for it) instead of from one expanded graph holding the dynamics once
        a knot, whose derivatives took most of a solve to build (benches/README.md). Built once
        a model and user (KNOT_FUNCTIONS)."""
        key = (str(self.s.urdf), self.s.user_mass, name)
        if key not in KNOT_FUNCTIONS:
            args = [cs.SX.sym(f"r{i}", n) for i, n in enumerate(sizes)]
            KNOT_FUNCTIONS[key] = cs.Function(name, args, body(*args), {"reverse_options": {"jac_penalty": 0}})
        return KNOT_FUNCTIONS[key]

    def _eom(self, sitting, user_force):
        """eq. 1 at a knot of (q_r, v_r, a_r, u_l, Gamma_r[, zeta_r]): D a + h - B u - J^T Gamma
        - J_ext^T zeta (zeta in world axes) on the sagittal rows, divided by the total weight;
        the other rows (y, yaw, roll, right leg) hold by mirror symmetry."""

        def body(qr, vr, ar, ul, gr, zr=None):
            q, v, a = MIRROR_Q @ qr, MIRROR_Q @ vr, MIRROR_Q @ ar
            bu = cs.vertcat(cs.DM.zeros(6), MIRROR_U @ (cs.DM(self._u_scale) * ul))
            g = (MIRROR_GAMMA_SIT if sitting else MIRROR_GAMMA_STAND) @ (self.weight * gr)
            residual = self.dyn.mass_matrix(q) @ a + self.dyn.bias(q, v) - bu - self._contact_jacobian(q, sitting).T @ g
            if zr is not None:
                residual -= self._jac("torso_top", q)[:3, :].T @ (MIRROR_ZETA @ (self.user_weight * zr))
            return [residual[REDUCED] / self.weight]

        name = f"eom_{'sitting' if sitting else 'standing'}{'' if user_force else '_without_zeta'}"
        return self._knot_function(name, body, 9, 9, 9, 6, 8 if sitting else 6, *((2,) if user_force else ()))

    def _contact(self, level, sitting):
        """eq. 2 at a knot at `level` 0, 1 or 2 (position, velocity, acceleration) of (q_r[, v_r[,
        a_r]]): the left sole's rows (at position level its centre and the rotation entries
        that tilt or turn it) and, sitting, the chair point's x and z rows; the right sole and y
        follow by symmetry."""

        def body(qr, vr=None, ar=None):
            q = MIRROR_Q @ qr
            if level == 0:
                r = self._frames["l_sole"][0](q)[:3, :3]
                rows, chair = [self._pos("l_sole", q), cs.vertcat(r[2, 0], r[2, 1], r[1, 0])], self._pos("sitting_point", q)
            elif level == 1:
                v = MIRROR_Q @ vr
                rows, chair = [self._jac("l_sole", q) @ v], self._jac("sitting_point", q)[:3, :] @ v
            else:
                v, a = MIRROR_Q @ vr, MIRROR_Q @ ar
                rows, chair = [self._acc("l_sole", q, v, a)], self._acc("sitting_point", q, v, a)
            return rows + ([cs.vertcat(chair[0], chair[2])] if sitting else [])

        return self._knot_function(f"contact_{level}_{'sitting' if sitting else 'standing'}", body, *(9,) * (level + 1))

    def _ground_wrench_function(self, sitting, user_force):
        """`_ground_wrench`'s moment about y and vertical force of (q_r, Gamma_r[, zeta_r])."""

        def body(qr, gr, zr=None):
            g = (MIRROR_GAMMA_SIT if sitting else MIRROR_GAMMA_STAND) @ (self.weight * gr)
            z = cs.DM.zeros(3) if zr is None else MIRROR_ZETA @ (self.user_weight * zr)
            f_tot, n_tot = self._ground_wrench(MIRROR_Q @ qr, g, z, sitting)
            return [n_tot[1], f_tot[2]]

        name = f"ground_wrench_{'sitting' if sitting else 'standing'}{'' if user_force else '_without_zeta'}"
        return self._knot_function(name, body, 9, 8 if sitting else 6, *((2,) if user_force else ()))

    # -- support polygons (symbolic boxes: x0, x1, y0, y1) -----------------------------
    def _polygons(self, foot_x, foot_width, chair_x):
        half_len, half_w = self.sole["length_m"] / 2, self.sole["width_m"] / 2
        heel, toe = foot_x - half_len, foot_x + half_len
        outer, inner = foot_width / 2 + half_w, foot_width / 2 - half_w
        m = self.s.zmp_margin
        return {
            "sp_both": (chair_x, toe, -outer, outer),
            "sp_both_opt": (chair_x + m, toe - m, -outer + m, outer - m),
            "sp_feet": (heel, toe, -outer, outer),
            "sp_feet_opt": (heel + m, toe - m, -outer + m, outer - m),
            # Table 12's SP_feet_SS: between the soles' inner edges (Section III: "a smaller
            # polygon between the feet").
            "sp_feet_ss": (heel + m, toe - m, -inner, inner),
        }

    # -- problem ----------------------------------------------------------------------
    def _build(self):
        o, s, spec = self.opti, self.s, self.spec
        # The problem is invariant under a shift along x: the sole centres are put at x = 0
        # (a free foot_x is a null direction of the KKT matrix and IPOPT wanders along it).
        self.foot_x = 0.0
        self.foot_width = o.variable()  # distance between the sole centres
        self.chair_x = o.variable()
        o.subject_to(o.bounded(0.32, self.foot_width, 0.5))  # Table 10
        # The chair's front edge stands chair_gap behind the heels; the seat point is on it or
        # behind (Section II-D).
        o.subject_to(self.chair_x <= self.foot_x - self.sole["length_m"] / 2 - s.chair_gap)
        polys = self._polygons(self.foot_x, self.foot_width, self.chair_x)
        feet_l = cs.vertcat(self.foot_x, self.foot_width / 2, 0)
        # The chair height and the hands' force cap are parameters, so a motion library can
        # solve the same NLP again at a neighbouring cell (set_cell) without rebuilding it.
        self._chair_height = o.parameter()
        o.set_value(self._chair_height, s.chair_height)
        self._user_force_cap = o.parameter()
        self._user_force_max = o.parameter()  # each component's bound, user weights: 1, or 0 under a zero cap
        self._set_cap(s.user_force_cap_n)
        self._knee0_min = o.parameter()
        o.set_value(self._knee0_min, np.radians(INITIAL_KNEE_DEG[0]))
        chair = cs.vertcat(self.chair_x, 0, self._chair_height)
        self._u_scale = np.array([self.limits["joints"][jn]["torque_max_nm"] for jn in ACTUATED_JOINTS[:6]])

        cost = 0
        previous = None
        for di, ds in enumerate(spec.domains):
            first, last_domain = di == 0, di == len(spec.domains) - 1
            n = ds.knots
            qr, vr, ar = o.variable(9, n), o.variable(9, n), o.variable(9, n)
            ul, gr = o.variable(6, n), o.variable(8 if ds.sitting else 6, n)
            zr = o.variable(2, n) if ds.user_force else cs.DM.zeros(2, n)
            d = {
                "q": MIRROR_Q @ qr,
                "v": MIRROR_Q @ vr,
                "a": MIRROR_Q @ ar,
                "u": MIRROR_U @ (self._u_scale[:, None] * ul),
                "zeta": MIRROR_ZETA @ (self.user_weight * zr),
                "gamma": (MIRROR_GAMMA_SIT if ds.sitting else MIRROR_GAMMA_STAND) @ (self.weight * gr),
                "T": o.variable(),
                "_reduced": (qr, vr, ar, ul, zr, gr),
            }
            bz = self.bezier.get(ds.name)
            if bz is not None:
                d["bezier_reduced"] = o.variable(bz["P"].shape[0], bz["degree"] + 1)
            self.domains[ds.name] = d
            o.subject_to(o.bounded(ds.duration[0], d["T"], ds.duration[1]))
            h = d["T"] / (n - 1)
            q, v, a, u, z, g = d["q"], d["v"], d["a"], d["u"], d["zeta"], d["gamma"]
            if previous is not None:  # identity reset maps (Section II-C)
                o.subject_to(qr[:, 0] == previous["_reduced"][0][:, -1])
                o.subject_to(vr[:, 0] == previous["_reduced"][1][:, -1])
                # The torques and the user force carry over too: at the switch the chair's
                # force is 0 (or, after the shift, nothing changes but the ZMP polygon), so
                # the accelerations and the feet's wrenches carry over with them instead of
                # jumping (a jump the controller would have to follow in one tick).
                o.subject_to(ul[:, 0] == previous["_reduced"][3][:, -1])
                if ds.user_force:
                    o.subject_to(zr[:, 0] == previous["_reduced"][4][:, -1])
            eom = self._eom(ds.sitting, ds.user_force)
            for k in range(n):
                qk, vk, ak = q[:, k], v[:, k], a[:, k]
                zeta_k = [zr[:, k]] if ds.user_force else []
                o.subject_to(eom(qr[:, k], vr[:, k], ar[:, k], ul[:, k], gr[:, k], *zeta_k) == 0)
                # eq. 2 at acceleration level; the left sole and the chair's x and z stand for
                # all contacts by symmetry. Not at the first knot, where v = a = 0 implies it
                # (stating it again would violate LICQ); the last knot is at rest in the free
                # coordinates only (_domain_constraints) and these rows give the rest.
                at_rest_end = last_domain and k == n - 1
                if not (first and k == 0) or bz is not None:
                    for rows in self._contact(2, ds.sitting).call([qr[:, k], vr[:, k], ar[:, k]]):
                        o.subject_to(rows == 0)
                if bz is not None:
                    self._bezier_knot(bz, d, k, n, junction=k == 0 and not first, feet_l=feet_l, chair=chair, sitting=ds.sitting)
                elif first and k == 0:
                    self._contact_position(qr[:, k], feet_l, chair, sitting=True)
                zeta_zero = (first and k == 0) or (ds.user_force_zero_at_end and k == n - 1) or at_rest_end
                self._path_constraints(ds, qk, vk, u[:, k], zr[:, k], g[:, k], k, zeta_zero, at_rest_end)
                self._zmp_in(polys[ds.zmp_polygon], ds, qr[:, k], gr[:, k], *zeta_k)
                if not (first and k == 0):  # a = 0 there
                    o.subject_to(o.bounded(PITCH_ACC_BAND[0], ak[PITCH], PITCH_ACC_BAND[1]))
                if k < n - 1 and bz is None:
                    o.subject_to(qr[:, k + 1] == qr[:, k] + h / 2 * (vr[:, k] + vr[:, k + 1]))
                    o.subject_to(vr[:, k + 1] == vr[:, k] + h / 2 * (ar[:, k] + ar[:, k + 1]))
                cost += h * (0.5 if k in (0, n - 1) else 1.0) * self._running_cost(u[:, k], z[:, k], g[:, k], vk, ak, ar[3:, k])
            if ds.knee_terminal_weight:  # eq. 16
                cost += ds.knee_terminal_weight * (qr[6, -1] - qr[6, 0]) ** 2
            self._domain_constraints(ds, d, first, last_domain, polys)
            previous = d
        o.minimize(cost)

    def set_cell(self, chair_height: float, user_force_cap_n: float | None = None, initial_knee_min: float | None = None) -> None:
        """Poses the same NLP at another chair height (m), if the problem was built with a cap
        (Settings.user_force_cap_n) under another cap on each hand's force (N), and with
        another lower bound on the initial knee (rad; None: Table 12's 60 deg)."""
        if (user_force_cap_n is None) != (self.s.user_force_cap_n is None):
            raise ValueError("the user force cap can be changed, not added or removed: build the problem with one")
        self.opti.set_value(self._chair_height, chair_height)
        self.opti.set_value(self._knee0_min, np.radians(INITIAL_KNEE_DEG[0]) if initial_knee_min is None else initial_knee_min)
        self._set_cap(user_force_cap_n)
        self.s = replace(self.s, chair_height=chair_height, user_force_cap_n=user_force_cap_n)

    def _set_cap(self, cap: float | None) -> None:
        """The cap parameters for `cap` N a hand. A zero cap bounds each component of the
        force to zero (the cap's own quadratic row would have no interior at zero, which
        IPOPT's barrier cannot hold) and leaves the quadratic row slack."""
        zero = cap is not None and cap <= 0.0
        self.opti.set_value(self._user_force_max, 0.0 if zero else 1.0)
        self.opti.set_value(self._user_force_cap, self.user_weight / 2 if zero else (cap or 0.0))

    def _contact_position(self, qr, feet_l, chair, sitting):
        """eq. 2 at position level at a knot of reduced coordinates `qr`: the left sole flat at
        `feet_l` (and the chair point at `chair`'s x, z); the right sole and y follow by
        symmetry."""
        o = self.opti
        rows = self._contact(0, sitting).call([qr])
        o.subject_to(rows[0] == feet_l)
        o.subject_to(rows[1] == 0)
        if sitting:
            o.subject_to(rows[2] == cs.vertcat(chair[0], chair[2]))

    def _bezier_knot(self, bz, d, k, n, junction, feet_l, chair, sitting):
        """The Bezier stage at knot k: the outputs P q_r, their rate and acceleration equal the
        Bezier's (eq. 45, in t: d/dt = (1 / T) d/ds, stated times T and T^2), and the contacts
        at position and velocity level (at a domain's first knot the previous domain's last,
        whose state it takes over, states them)."""
        o = self.opti
        qr, vr, ar = d["_reduced"][:3]
        c, T, p, m = d["bezier_reduced"], d["T"], bz["P"], bz["degree"]
        s = k / (n - 1)
        o.subject_to(p @ qr[:, k] == c @ bernstein(m, s)[:, 0])
        o.subject_to(T * (p @ vr[:, k]) == m * (c[:, 1:] - c[:, :-1]) @ bernstein(m - 1, s)[:, 0])
        second = c[:, 2:] - 2 * c[:, 1:-1] + c[:, :-2]
        o.subject_to(T**2 * (p @ ar[:, k]) == m * (m - 1) * second @ bernstein(m - 2, s)[:, 0])
        if not junction:
            self._contact_position(qr[:, k], feet_l, chair, sitting)
            for rows in self._contact(1, sitting).call([qr[:, k], vr[:, k]]):
                o.subject_to(rows == 0)

    def _running_cost(self, u, z, g, v, a, leg_acc):
        """eq. 15, normalised (see Settings.weights)."""
        w = self.s.weights
        umax = np.concatenate([self._u_scale, self._u_scale])
        return (
            w["u"] * cs.sumsqr(u / umax)
            + w["zeta"] * cs.sumsqr(z / self.user_weight)
            + w["pitch_rate"] * v[PITCH] ** 2
            + w["pitch_acc"] * a[PITCH] ** 2
            + w["joint_acc"] * cs.sumsqr(leg_acc)
            # The two feet close a loop: their wrenches have an internal-force null space. A
            # tiny penalty picks the smallest internal force.
            + 1e-6 * cs.sumsqr(g / self.weight)
        )

    def _domain_constraints(self, ds, d, first, last_domain, polys):
        o = self.opti
        qr, vr, ar, _, zr, gr = d["_reduced"]
        q, n = d["q"], ds.knots
        h = d["T"] / (n - 1)
        if ds.sitting:
            fz = self.weight * gr[7, :]
            rate = self.spec.chair_rate_kg_s * GRAVITY  # Table 10, in N/s (see README)
            o.subject_to(o.bounded(-rate * h, fz[1:] - fz[:-1], rate * h))
        if ds.guard == "chair_fz_zero":
            # eq. 6: sitting ends when the chair's vertical force reaches 0 (and so, by the
            # friction cone, its whole force).
            o.subject_to(gr[6:8, n - 1] == 0)
        elif ds.guard == "zmp_in_feet_polygon":
            # Fig. 4b: the shift ends with the ZMP in the feet polygon; here in SP_feet_opt.
            zeta_end = [zr[:, n - 1]] if ds.user_force else []
            self._zmp_in(polys["sp_feet_opt"], ds, qr[:, n - 1], gr[:, n - 1], *zeta_end)
        c = d.get("bezier_reduced")
        if first:  # Tables 11 and 12, initial
            if c is None:
                o.subject_to(vr[:, 0] == 0)
                o.subject_to(ar[:, 0] == 0)
            else:  # dh_d/ds = d2h_d/ds2 = 0 at s = 0: with the contacts, v = a = 0
                o.subject_to(c[:, 1] == c[:, 0])
                o.subject_to(c[:, 2] == c[:, 1])
            o.subject_to(q[PITCH, 0] == 0)
            o.subject_to(q[KNEE, 0] >= self._knee0_min)
            o.subject_to(q[KNEE, 0] <= np.radians(INITIAL_KNEE_DEG[1]))
            # Table 12: chair support in [0.8, 2] m g. At rest without user force the feet
            # carry the rest, so eq. 8 caps it at 1 - feet_min_share; with the default 0.2
            # that leaves exactly 0.8 m g, stated as one equality (two active inequalities
            # and the force balance would violate LICQ).
            lo, hi = 0.8, min(2.0, 1.0 - self.s.feet_min_share)
            if hi - lo < 1e-12:
                o.subject_to(gr[7, 0] == lo)
            else:
                o.subject_to(o.bounded(lo, gr[7, 0], hi))
        if last_domain:  # Tables 11 and 12, final
            # At rest: v = a = 0 in the coordinates the feet leave free; in the others the
            # contact constraints give it. The trapezoidal rule holds the contacts only to
            # O(h^2), so rest on every coordinate would be nearly implied by the contacts, a
            # near-LICQ failure that grows as h shrinks (IPOPT stalled on fine grids).
            if c is None:
                o.subject_to(vr[FREE_AT_REST, n - 1] == 0)
                o.subject_to(ar[FREE_AT_REST, n - 1] == 0)
            else:  # the same at s = 1 (the three outputs are the three free coordinates)
                o.subject_to(c[:, -1] == c[:, -2])
                o.subject_to(c[:, -2] == c[:, -3])
            # Table 12's final knee 0-15 deg meets Table 10's minimum of 15 deg: it is 15.
            o.subject_to(q[KNEE, n - 1] == KNEE_MIN)
            o.subject_to(o.bounded(0, q[PITCH, n - 1], np.radians(15)))
            x0, x1, y0, y1 = polys[self.spec.final_com_polygon]
            com = self.dyn.com(q[:, n - 1])
            o.subject_to(o.bounded(x0, com[0], x1))  # CoM y is 0 by symmetry

    def _path_constraints(self, ds, q, v, u, zr, g, k, zeta_zero, at_rest_end):
        o, s, lim = self.opti, self.s, self.limits["joints"]
        bezier_knots = ds.name in self.bezier
        sitting = ds.sitting
        # Tables 7, 8 and 10 (torque difference: 0 <= 1 N m by symmetry).
        # A domain's first knot is the previous domain's last, with the same torques and user
        # force: their bounds are stated there already (twice, they would violate LICQ where
        # active).
        repeated = k == 0 and ds is not self.spec.domains[0]
        for j, jn in enumerate(ACTUATED_JOINTS[:6] if not repeated else ()):  # right = left
            lo, hi = lim[jn]["opt_lower_rad"] + s.joint_margin, lim[jn]["opt_upper_rad"] - s.joint_margin
            if "knee" in jn and ds.knee_rate_bounded and not (bezier_knots and not at_rest_end):
                # A non-increasing knee ending at 15 deg stays >= 15 deg: stating the minimum
                # too would make it and the rate bound both active wherever the knee rests.
                # (On Bezier knots no trapezoidal rule ties the knots, so a rate <= 0 at each
                # knot does not keep the knee monotone between them: there the minimum is
                # stated but at the last knot, where the knee equals it.)
                o.subject_to(q[6 + j] <= hi)
            else:
                o.subject_to(o.bounded(max(lo, KNEE_MIN) if "knee" in jn else lo, q[6 + j], hi))
            t = s.torque_share * (lim[jn]["torque_nominal_nm"] if "ankle" in jn else lim[jn]["torque_max_nm"])  # Table 8
            o.subject_to(o.bounded(-t, u[j], t))
        if ds.knee_rate_bounded and not at_rest_end:  # at the end v = 0 already
            o.subject_to(o.bounded(KNEE_RATE_MIN, v[KNEE], 0))
        # User force in the spatial frame (Tables 9-11): y zero, x and z in [0, TW_user].
        if ds.user_force and not repeated:
            if zeta_zero:
                o.subject_to(zr == 0)
            else:
                o.subject_to(o.bounded(0, zr, self._user_force_max))
                if s.user_force_cap_n is not None:  # both hands: twice the cap, in user weights
                    o.subject_to(cs.sumsqr(zr) <= (2 * self._user_force_cap / self.user_weight) ** 2)
        # Friction (eq. 9-11) and unilaterality (eq. 7-8); the left foot stands for both.
        fx, fy, fz, mz = g[6], g[7], g[8], g[11]
        lim_f = s.friction_share * s.mu_feet * fz / np.sqrt(2)
        o.subject_to(o.bounded(-lim_f, fx, lim_f))
        o.subject_to(o.bounded(-lim_f, fy, lim_f))
        torsion = s.torsion_share * s.gamma_feet
        o.subject_to(o.bounded(-torsion * fz, mz, torsion * fz))
        o.subject_to(fz >= 0)
        # The foot's own CoP (wrench at the sole centre): (-My, Mx) / Fz inside the sole less
        # the margin.
        mx, my = g[9], g[10]
        half_len = self.sole["length_m"] / 2 - s.foot_cop_margin
        half_w = self.sole["width_m"] / 2 - s.foot_cop_margin
        o.subject_to(o.bounded(-half_len * fz, my, half_len * fz))
        o.subject_to(o.bounded(-half_w * fz, mx, half_w * fz))
        released = ds.guard == "chair_fz_zero" and k == ds.knots - 1
        if sitting and not released:
            fx, fz_c = g[12], g[14]  # fy = 0 by symmetry
            lim_c = s.friction_share * s.mu_chair * fz_c / np.sqrt(2)
            o.subject_to(o.bounded(-lim_c, fx, lim_c))
            o.subject_to(fz_c >= 0)
        if sitting and not (k == 0 and ds is self.spec.domains[0]):
            # eq. 8 (see Settings); at the first knot, at rest without user force, it and
            # Table 12's initial chair support fix the chair force (see _domain_constraints).
            o.subject_to(2 * fz >= s.feet_min_share * self.weight)

    def _zmp_in(self, box, ds, qr, gr, *zr):
        """ZMP (eq. 12-14) at a knot of domain `ds` (reduced values; zeta_r if it has a user
        force) inside a box, as half-planes multiplied by the total Fz (its y is 0 by symmetry,
        so only the x half-planes are stated)."""
        n_y, f_z = self._ground_wrench_function(ds.sitting, ds.user_force).call([qr, gr, *zr])
        self.opti.subject_to(-n_y >= box[0] * f_z)
        self.opti.subject_to(-n_y <= box[1] * f_z)

    def _ground_wrench(self, q, g, z, sitting):
        """Total wrench reaching the ground (feet, chair, and the user's force passed to the
        chair through the arms) about the world origin: force, moment. Only x, z of the force
        and y of the moment are used (symmetry), so the right sole's position is taken as the
        left's mirror."""
        pl = self._pos("l_sole", q)
        pr = cs.vertcat(pl[0], -pl[1], pl[2])
        f_tot, n_tot = 0, 0
        for base, p in ((0, pr), (6, pl)):
            f, mo = g[base : base + 3], g[base + 3 : base + 6]
            f_tot += f
            n_tot += cs.cross(p, f) + mo
        if sitting:
            f = g[12:15]
            f_tot += f
            n_tot += cs.cross(self._pos("sitting_point", q), f)
        # The user pushes on the torso with zeta and on the chair with its reaction, so the
        # ground carries +zeta at the hands; taken at the torso top.
        f_tot += z
        n_tot += cs.cross(self._pos("torso_top", q), z)
        return f_tot, n_tot

    # -- initial guess and solve ---------------------------------------------------------
    def _guess(self, seated, standing):
        """Linear interpolation from `seated` to `standing`, with the chair-to-stand's timing
        (a third of the way while sitting); weight on the chair and the feet while sitting."""
        names = [ds.name for ds in self.spec.domains]
        total = sum(np.mean(ds.duration) for ds in self.spec.domains)
        t = 0.0
        for ds in self.spec.domains:
            d = self.domains[ds.name]
            qr, _, _, _, _, gr = d["_reduced"]
            n = ds.knots
            span = np.mean(ds.duration)
            for k in range(n):
                frac = (t + span * k / (n - 1)) / total
                self.opti.set_initial(qr[:, k], ((1 - frac) * seated + frac * standing)[REDUCED])
            t += span
            self.opti.set_initial(d["T"], span)
            share = np.zeros(gr.shape[0])
            share[2] = 1 / 3 if ds.sitting else 1 / 2
            if ds.sitting:
                share[7] = 1 / 3
            self.opti.set_initial(gr, np.tile(share[:, None], (1, n)))
        assert names  # a motion has at least one domain
        self.opti.set_initial(self.foot_width, 0.34)
        self.opti.set_initial(self.chair_x, -0.3)

    def warm_start(self, out: dict) -> None:
        """Initial values from a solution `out` of the same motion (its `reduced` values), and
        for the Bezier domains its Bezier coefficients or, from a first-stage solution, a
        least-squares fit of their outputs and rates."""
        o = self.opti
        for ds in self.spec.domains:
            d, prev = self.domains[ds.name], out[ds.name]
            for var, value in zip(d["_reduced"], prev["reduced"]):
                if isinstance(var, cs.MX):
                    o.set_initial(var, value)
            o.set_initial(d["T"], prev["T"])
            bz = self.bezier.get(ds.name)
            if bz is not None and "bezier_reduced" in prev:  # a Bezier-stage solution
                o.set_initial(d["bezier_reduced"], prev["bezier_reduced"])
            elif bz is not None:
                qr, vr = prev["reduced"][:2]
                n = qr.shape[1]
                t = prev["T"] * np.arange(n) / (n - 1)
                p = bz["P"]
                o.set_initial(d["bezier_reduced"], bezier_fit(t, p @ qr, bz["degree"], rates=p @ vr))
        o.set_initial(self.foot_width, out["feet"]["width"])
        o.set_initial(self.chair_x, out["chair_x"])

    def solve(self, seated=None, standing=None, max_iter=3000, print_level=0, warm=None):
        """Solves from the interpolation `seated` -> `standing` (`_guess`), or from the
        solution `warm` (`warm_start`)."""
        duals = None
        if warm is not None:
            self.warm_start(warm)
            duals = warm.get("lam_g")
            if duals is not None and np.size(duals) != self.opti.ng:
                duals = None
        else:
            self._guess(seated, standing)
        extra = {}
        if duals is not None:  # a solution of this very NLP: start IPOPT near its central path
            self.opti.set_initial(self.opti.lam_g, duals)
            extra = {"warm_start_init_point": "yes", "mu_init": WARM_MU_INIT, "warm_start_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9}
        self.opti.solver(
            "ipopt",
            {"print_time": False},  # not expanded: that would inline the knot functions at every knot
            {
                **extra,
                "max_iter": max_iter,
                "print_level": print_level,
                "tol": 1e-6,
                # The optimum is degenerate enough that IPOPT's dual infeasibility can stall
                # near 1e-4 while the constraints are met to 1e-9: accept that, but only with
                # the constraints met tightly.
                "acceptable_tol": 1e-3,
                "acceptable_constr_viol_tol": 1e-8,
                "acceptable_iter": 10,
                "mu_strategy": "adaptive",
            },
        )
        t0 = time.perf_counter()
        sol = self.opti.solve()
        elapsed = time.perf_counter() - t0
        stats = sol.stats()
        out = {
            "solve_time_s": elapsed,
            "iterations": int(stats["iter_count"]),
            "objective": float(sol.value(self.opti.f)),
            "status": str(stats["return_status"]),
            "domains": [ds.name for ds in self.spec.domains],
            "lam_g": np.asarray(sol.value(self.opti.lam_g)).ravel(),
        }
        for name, d in self.domains.items():
            out[name] = {key: np.asarray(sol.value(var)) for key, var in d.items() if not key.startswith("_")}
            out[name]["T"] = float(out[name]["T"])
            out[name]["reduced"] = [np.atleast_2d(np.asarray(sol.value(v))) if isinstance(v, cs.MX) else np.asarray(v) for v in d["_reduced"]]
            if "bezier_reduced" in out[name]:
                out[name]["bezier_reduced"] = np.atleast_2d(out[name]["bezier_reduced"])
        out["feet"] = {"x": self.foot_x, "width": float(sol.value(self.foot_width))}
        out["chair_x"] = float(sol.value(self.chair_x))
        return out

    def polygons(self, out) -> dict:
        """The support polygons of the solution as counter-clockwise vertex lists (world x,
        y): SP_both (the soles and the chair up to the sitting point), SP_feet, their shrunk
        SP_*_opt versions and SP_feet_SS."""
        boxes = self._polygons(out["feet"]["x"], out["feet"]["width"], out["chair_x"])
        return {name: [[x0, y0], [x1, y0], [x1, y1], [x0, y1]] for name, (x0, x1, y0, y1) in boxes.items()}
