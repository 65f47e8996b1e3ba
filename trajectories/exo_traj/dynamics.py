"""The exo-system's dynamics (eq. 1-2) as CasADi functions of our coordinates.

adam-robotics (casadi backend) builds the floating-base terms from the same URDF; they are
mapped from its base pose and mixed base velocity to our ZYX-Euler coordinates with
nu = T(q) q_dot (see coordinates.py):

    D = T^T M T,  h = T^T (h_adam(q, T v) + M Tdot v),  J = J_adam T,
    Jdot v = Jdot_adam (T v) + J_adam Tdot v,

so that D qddot + h = B u + J^T Gamma + J_ext^T zeta holds in our coordinates. Tdot v is the
directional derivative of T(q) v along q_dot = v. Every function is a casadi.Function of
SX expressions, evaluated numerically or embedded in the optimisation.
"""

from pathlib import Path

import casadi as cs
import numpy as np
from adam.casadi import KinDynComputations
from adam.core.constants import Representations

from .coordinates import ACTUATED_JOINTS, NQ, base_transform, velocity_map

GRAVITY = 9.81


class Dynamics:
    """D, h, frame kinematics and the CoM of one URDF, as CasADi functions of (q, v)."""

    def __init__(self, urdf: Path, gravity: float = GRAVITY):
        self.urdf = Path(urdf)
        self.kd = KinDynComputations(
            str(self.urdf), ACTUATED_JOINTS, gravity=np.array([0.0, 0.0, -gravity, 0.0, 0.0, 0.0])
        )
        self.kd.set_frame_velocity_representation(Representations.MIXED_REPRESENTATION)
        self.mass = float(self.kd.get_total_mass())
        self.q = cs.SX.sym("q", NQ)
        self.v = cs.SX.sym("v", NQ)
        q, v = self.q, self.v
        self._h_b = base_transform(q)
        self._s = q[6:]
        self._t = velocity_map(q)
        self._nu = self._t @ v
        # Tdot v: derivative of T(q) v along q_dot = v (v held fixed).
        self._tdot_v = cs.jacobian(self._t @ v, q) @ v
        m = self.kd.mass_matrix(self._h_b, self._s)
        self._m = m
        h_adam = self.kd.bias_force(self._h_b, self._s, self._nu[:6], self._nu[6:])
        self.mass_matrix = cs.Function("D", [q], [self._t.T @ m @ self._t], ["q"], ["D"])
        self.bias = cs.Function(
            "h", [q, v], [self._t.T @ (h_adam + m @ self._tdot_v)], ["q", "v"], ["h"]
        )
        self.gravity_torques = cs.Function(
            "G", [q], [self._t.T @ self.kd.gravity_term(self._h_b, self._s)], ["q"], ["G"]
        )
        com = self.kd.CoM_position(self._h_b, self._s)
        j_com = self.kd.CoM_jacobian(self._h_b, self._s) @ self._t
        self.com = cs.Function("com", [q], [com], ["q"], ["com"])
        self.com_jacobian = cs.Function("J_com", [q], [j_com], ["q"], ["J"])
        self.com_jdot_v = cs.Function("Jdot_v_com", [q, v], [cs.jacobian(j_com @ v, q) @ v], ["q", "v"], ["a"])
        self._frames: dict[str, tuple[cs.Function, cs.Function, cs.Function]] = {}

    def frame(self, name: str):
        """(placement 4x4, Jacobian 6 x 18 [linear; angular], Jdot v (6)) functions of frame `name`."""
        if name not in self._frames:
            q, v = self.q, self.v
            h = self.kd.forward_kinematics(name, self._h_b, self._s)
            j_adam = self.kd.jacobian(name, self._h_b, self._s)
            jdot_adam = self.kd.jacobian_dot(name, self._h_b, self._s, self._nu[:6], self._nu[6:])
            j = j_adam @ self._t
            jdot_v = jdot_adam @ self._nu + j_adam @ self._tdot_v
            self._frames[name] = (
                cs.Function(f"H_{name}", [q], [h], ["q"], ["H"]),
                cs.Function(f"J_{name}", [q], [j], ["q"], ["J"]),
                cs.Function(f"Jdot_v_{name}", [q, v], [jdot_v], ["q", "v"], ["a"]),
            )
        return self._frames[name]
