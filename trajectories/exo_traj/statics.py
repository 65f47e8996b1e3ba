"""The physical floor of the user's force at lift-off: the least force the user's arms must
give over every seated posture the contacts and the bounds allow, at rest.

At the instant the chair lets go (eq. 6, its force 0) the exo-system at rest is held by its
feet and the user's force alone. Statics over the posture, the feet's wrenches, the torques
and the user force:

    G(q) = B u + J_feet^T Gamma_feet + J_ext^T zeta          (eq. 1 with q_dot = q_ddot = 0)

with the soles flat on the ground, the sitting point on the chair (its height, at least
`Settings.chair_gap` behind the heels), the joints in Table 7's bounds, the torques in
Table 8's maxima, the feet's friction and torsion cones (eq. 9-11, the whole cone), each
foot's own centre of pressure inside its sole less `cop_margin`, and zeta in Table 10's
box (world x and z in [0, the user's weight], y zero). The floor is the smallest |zeta| over
all of that; a hand gives half of it. A motion can pass lift-off with less only by carrying
momentum through it (the CoM moving forward, or decelerating upwards).

The posture is the symmetric sagittal half of transcription.py (its MIRROR maps): both legs
equal, the feet side by side. The NLP is small (23 variables) but not convex; it is solved
from several seated starts and the best local optimum is kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np

from .coordinates import ACTUATED_JOINTS
from .dynamics import GRAVITY, Dynamics
from .transcription import MIRROR_GAMMA_STAND, MIRROR_Q, MIRROR_U, MIRROR_ZETA, REDUCED, Settings, load_limits

# Seated starts: (knee, hip sagittal, torso pitch) in degrees, over the range a person sits.
STARTS = [(90.0, -90.0, 0.0), (110.0, -100.0, 20.0), (75.0, -80.0, 10.0), (100.0, -110.0, 35.0)]


@dataclass(frozen=True)
class Floor:
    """The least user force at lift-off and the posture that attains it."""

    chair_height_m: float
    user_force_n: float
    """|zeta|, both hands, N."""
    zeta_world_n: np.ndarray
    """zeta in world axes (x, y, z), N."""
    q: np.ndarray
    """The posture (18, DESIGN.md's order)."""
    torques_nm: np.ndarray
    """The joint torques (12) that hold it."""
    feet_wrench: np.ndarray
    """The feet's wrenches (12: right foot, left foot; force and moment at the sole centre,
    world axes)."""
    com_behind_heel_m: float
    """How far the whole-body CoM is behind the heels' edge (negative: ahead of it), m."""
    active_bounds: list[str]
    """The Table 7 / Table 8 bounds within 1e-4 of the optimum (rad, or of the torque)."""
    status: str

    @property
    def per_hand_n(self) -> float:
        return self.user_force_n / 2.0

    def joint_deg(self, name: str) -> float:
        """The left joint `name` (e.g. "hip_sagittal") at the optimum, deg."""
        return float(np.degrees(self.q[6 + ACTUATED_JOINTS.index(f"l_{name}")]))


def sole_size(dyn: Dynamics) -> dict:
    """The sole's length and width from the model's corner frames (`l_sole_fl`, `l_sole_rr`)
    in the sole's axes: the URDF, not limits.json, so that a variant model (assets/generate.py
    --sole-*) is measured as it is."""
    q0 = np.zeros(18)
    centre = np.asarray(dyn.frame("l_sole")[0](q0))
    front_left, rear_right = (np.asarray(dyn.frame(f"l_sole_{c}")[0](q0))[:3, 3] for c in ("fl", "rr"))
    diagonal = centre[:3, :3].T @ (front_left - rear_right)
    return {"length_m": float(diagonal[0]), "width_m": float(diagonal[1])}


class Statics:
    """The floor's NLP for one model (Settings.urdf), built once; the chair height is its
    parameter."""

    def __init__(self, settings: Settings | None = None, cop_margin: float = 0.0, joint_margin: float = 0.0):
        """`cop_margin` (m) keeps each foot's CoP inside its sole, `joint_margin` (rad) the
        joints inside Table 7's bounds: the floor with the margins a motion keeps (0: the
        physical floor)."""
        self.s = s = settings or Settings()
        self.joint_margin = joint_margin
        self.dyn = dyn = Dynamics(s.urdf)
        self.limits = limits = load_limits()
        self.sole = sole_size(dyn)
        self.weight = dyn.mass * GRAVITY
        self.user_weight = s.user_mass * GRAVITY
        joints = limits["joints"]
        self.u_scale = np.array([joints[j]["torque_max_nm"] for j in ACTUATED_JOINTS[:6]])
        o = self.opti = cs.Opti()
        self.qr, self.ul, self.gr, self.zr = o.variable(9), o.variable(6), o.variable(6), o.variable(2)
        self.chair_height = o.parameter()
        q = self.q = MIRROR_Q @ self.qr
        u = self.u = MIRROR_U @ (self.u_scale * self.ul)
        gamma = self.gamma = MIRROR_GAMMA_STAND @ (self.weight * self.gr)
        zeta = self.zeta = MIRROR_ZETA @ (self.user_weight * self.zr)
        sole_l, sole_j = dyn.frame("l_sole")[0](q), dyn.frame("l_sole")[1](q)
        j_feet = cs.vertcat(dyn.frame("r_sole")[1](q), sole_j)
        j_ext = dyn.frame("torso_top")[1](q)[:3, :]
        residual = dyn.gravity_torques(q) - cs.vertcat(cs.DM.zeros(6), u) - j_feet.T @ gamma - j_ext.T @ zeta
        o.subject_to(residual[REDUCED] / self.weight == 0)
        # The left sole flat on the ground with its centre at x = 0 (the problem is invariant
        # along x), the feet 0.32-0.5 m apart (Table 10); the right sole mirrors it.
        o.subject_to(cs.vertcat(sole_l[0, 3], sole_l[2, 3]) == 0)
        o.subject_to(cs.vertcat(sole_l[2, 0], sole_l[2, 1], sole_l[1, 0]) == 0)
        o.subject_to(o.bounded(0.16, sole_l[1, 3], 0.25))
        seat = dyn.frame("sitting_point")[0](q)[:3, 3]
        self.heel_x = -self.sole["length_m"] / 2
        o.subject_to(seat[2] == self.chair_height)
        o.subject_to(seat[0] <= self.heel_x - s.chair_gap)
        for k, jn in enumerate(ACTUATED_JOINTS[:6]):  # Tables 7 and 8
            lo, hi = joints[jn]["opt_lower_rad"] + joint_margin, joints[jn]["opt_upper_rad"] - joint_margin
            o.subject_to(o.bounded(lo, q[6 + k], hi))
            o.subject_to(o.bounded(-1, self.ul[k], 1))
        fx, fy, fz, mx, my, mz = (self.gr[k] for k in range(6))  # the left foot (units of weight)
        cone = s.mu_feet / np.sqrt(2)
        o.subject_to(o.bounded(-cone * fz, fx, cone * fz))
        o.subject_to(o.bounded(-cone * fz, fy, cone * fz))
        o.subject_to(o.bounded(-s.gamma_feet * fz, mz, s.gamma_feet * fz))
        o.subject_to(fz >= 0)
        half_len = self.sole["length_m"] / 2 - cop_margin
        half_w = self.sole["width_m"] / 2 - cop_margin
        o.subject_to(o.bounded(-half_len * fz, my, half_len * fz))
        o.subject_to(o.bounded(-half_w * fz, mx, half_w * fz))
        o.subject_to(o.bounded(0, self.zr, 1))
        o.minimize(cs.sumsqr(self.zr))
        o.solver("ipopt", {"print_time": False, "expand": True}, {"print_level": 0, "sb": "yes", "tol": 1e-10, "bound_relax_factor": 0.0, "max_iter": 500})

    def _start(self, knee_deg, hip_deg, pitch_deg, chair_height):
        """A seated guess: the knee, hip and torso as given, the shank vertical, the pelvis at
        the chair height."""
        qr = np.zeros(9)
        qr[1] = chair_height + 0.12
        qr[2], qr[5], qr[6] = np.radians([pitch_deg, hip_deg, knee_deg])
        qr[7] = -np.radians(pitch_deg + hip_deg + knee_deg)
        return qr

    def solve_from(self, start, chair_height: float):
        """The local optimum from the seated start (knee, hip, pitch deg), or None if IPOPT
        fails from there."""
        o = self.opti
        o.set_value(self.chair_height, chair_height)
        o.set_initial(self.qr, self._start(*start, chair_height))
        o.set_initial(self.gr, [0, 0, 0.5, 0, 0, 0])
        o.set_initial(self.zr, [0.1, 0.1])
        o.set_initial(self.ul, np.zeros(6))
        try:
            return self._floor(chair_height, o.solve())
        except RuntimeError:
            return None

    def solve(self, chair_height: float) -> Floor:
        """The floor at `chair_height` (m): the best of the seated starts."""
        found = [f for f in (self.solve_from(s, chair_height) for s in STARTS) if f is not None]
        if not found:
            raise RuntimeError(f"statics: no seated posture at a {chair_height} m chair satisfies the contacts and bounds")
        return min(found, key=lambda f: f.user_force_n)

    def _floor(self, chair_height, sol) -> Floor:
        q = np.asarray(sol.value(self.q)).ravel()
        zeta = np.asarray(sol.value(self.zeta)).ravel()
        ul = np.asarray(sol.value(self.ul)).ravel()
        com = np.asarray(self.dyn.com(q)).ravel()
        joints = self.limits["joints"]
        active = []
        for k, jn in enumerate(ACTUATED_JOINTS[:6]):
            name = jn.removeprefix("l_")
            m = self.joint_margin
            if abs(q[6 + k] - joints[jn]["opt_lower_rad"] - m) < 1e-4:
                active.append(f"{name} >= {joints[jn]['opt_lower_deg'] + np.degrees(m):g} deg")
            if abs(q[6 + k] - joints[jn]["opt_upper_rad"] + m) < 1e-4:
                active.append(f"{name} <= {joints[jn]['opt_upper_deg'] - np.degrees(m):g} deg")
            if abs(abs(ul[k]) - 1) < 1e-4:
                active.append(f"{name} torque {self.u_scale[k]:g} N m")
        return Floor(
            chair_height_m=chair_height,
            user_force_n=float(np.linalg.norm(zeta)),
            zeta_world_n=zeta,
            q=q,
            torques_nm=np.asarray(sol.value(self.u)).ravel(),
            feet_wrench=np.asarray(sol.value(self.gamma)).ravel(),
            com_behind_heel_m=float(self.heel_x - com[0]),
            active_bounds=active,
            status=str(sol.stats()["return_status"]),
        )


def table(settings: Settings, heights, cop_margin: float = 0.0, joint_margin: float = 0.0) -> list[Floor]:
    """The floor at each chair height, one NLP built once."""
    statics = Statics(settings, cop_margin, joint_margin)
    return [statics.solve(h) for h in heights]


def markdown(floors: list[Floor]) -> str:
    """The floors as a Markdown table."""
    rows = [
        "| chair (m) | floor a hand (N) | zeta x, z (N) | CoM behind heels (cm) | torso pitch (deg) | hip (deg) | knee (deg) | ankle (deg) | active bounds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for f in floors:
        rows.append(
            f"| {f.chair_height_m:.2f} | {f.per_hand_n:.1f} | {f.zeta_world_n[0]:.1f}, {f.zeta_world_n[2]:.1f} | "
            f"{100 * f.com_behind_heel_m:.1f} | {np.degrees(f.q[4]):.1f} | {f.joint_deg('hip_sagittal'):.1f} | "
            f"{f.joint_deg('knee'):.1f} | {f.joint_deg('ankle_sagittal'):.1f} | {', '.join(f.active_bounds) or '-'} |"
        )
    return "\n".join(rows)
