"""The floating-base coordinates of DESIGN.md as CasADi expressions.

q = [x, y, z, yaw, pitch, roll, 12 joints]; the torso pose is R = Rz(yaw) Ry(pitch) Rx(roll).
adam-robotics works with the base pose H and the "mixed" base velocity nu_b = [p_dot; omega]
(world axes). The map nu = T(q) q_dot is block diagonal: identity on the position and joint
rates, E(yaw, pitch) on the Euler rates, omega = E [yaw_dot, pitch_dot, roll_dot].
"""

import casadi as cs
import exo

# The coordinate order is exo-dynamics' one table (exo.JOINT_ORDER); the first six are the
# floating base.
ACTUATED_JOINTS = list(exo.JOINT_ORDER[6:])
NQ = len(exo.JOINT_ORDER)


def rot_x(a):
    c, s = cs.cos(a), cs.sin(a)
    return cs.vertcat(cs.horzcat(1, 0, 0), cs.horzcat(0, c, -s), cs.horzcat(0, s, c))


def rot_y(a):
    c, s = cs.cos(a), cs.sin(a)
    return cs.vertcat(cs.horzcat(c, 0, s), cs.horzcat(0, 1, 0), cs.horzcat(-s, 0, c))


def rot_z(a):
    c, s = cs.cos(a), cs.sin(a)
    return cs.vertcat(cs.horzcat(c, -s, 0), cs.horzcat(s, c, 0), cs.horzcat(0, 0, 1))


def torso_rotation(q):
    """R = Rz(yaw) Ry(pitch) Rx(roll) of the torso."""
    return rot_z(q[3]) @ rot_y(q[4]) @ rot_x(q[5])


def base_transform(q):
    """The 4x4 pose of the torso (the URDF root link) in the world."""
    h = cs.SX.eye(4) if isinstance(q, cs.SX) else cs.DM.eye(4)
    h[:3, :3] = torso_rotation(q)
    h[:3, 3] = q[0:3]
    return h


def euler_rate_map(q):
    """E(q) with omega_world = E [yaw_dot, pitch_dot, roll_dot] for ZYX Euler angles."""
    rz = rot_z(q[3])
    ez = cs.vertcat(0, 0, 1)
    ey = rz @ cs.vertcat(0, 1, 0)
    ex = rz @ rot_y(q[4]) @ cs.vertcat(1, 0, 0)
    return cs.horzcat(ez, ey, ex)


def velocity_map(q):
    """T(q) (18 x 18) with nu = T q_dot, nu = [p_dot; omega_world; joint rates]."""
    t = cs.SX.eye(NQ) if isinstance(q, cs.SX) else cs.DM.eye(NQ)
    t[3:6, 3:6] = euler_rate_map(q)
    return t
