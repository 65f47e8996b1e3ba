"""Static poses used as the optimiser's starting point: seated on a chair of a given height
and standing, both symmetric with the soles flat on the ground, the sole centres at x = 0
(small IPOPT problems)."""

import casadi as cs
import numpy as np

from .dynamics import Dynamics

LEFT = list(range(6, 12))
RIGHT = list(range(12, 18))


def _pose(dyn: Dynamics, constraints, objective, guess, bounds):
    opti = cs.Opti()
    q = opti.variable(18)
    for k, (lo, hi) in enumerate(bounds):
        opti.subject_to(opti.bounded(lo, q[6 + k], hi))
    opti.subject_to(cs.vertcat(q[1], q[3], q[5]) == 0)
    opti.subject_to(q[LEFT] == q[RIGHT])
    # The left sole flat on the ground; the right one follows by symmetry.
    h = dyn.frame("l_sole")[0](q)
    opti.subject_to(cs.vertcat(h[0, 3], h[2, 3]) == 0)
    opti.subject_to(cs.vertcat(h[2, 0], h[2, 1], h[1, 0]) == 0)
    opti.subject_to(h[1, 3] >= 0.16)
    constraints(opti, q)
    opti.minimize(objective(q))
    opti.set_initial(q, guess)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "tol": 1e-10})
    return np.asarray(opti.solve().value(q)).ravel()


def seated(dyn: Dynamics, chair_height: float, bounds, knee: float = np.radians(90)) -> np.ndarray:
    """Torso upright, the sitting point at the chair height, knees as close to `knee` as the
    joint bounds allow (Table 12: 60-110 deg), shanks as upright as they can be."""

    def cons(opti, q):
        opti.subject_to(dyn.frame("sitting_point")[0](q)[2, 3] == chair_height)
        opti.subject_to(q[4] == 0)
        opti.subject_to(opti.bounded(np.radians(60), q[9], np.radians(110)))

    guess = np.zeros(18)
    guess[2], guess[8], guess[9], guess[14], guess[15] = 0.75, -1.1, 1.1, -1.1, 1.1
    objective = lambda q: (q[9] - knee) ** 2 + cs.sumsqr(q[[6, 7, 10, 11]])  # noqa: E731
    return _pose(dyn, cons, objective, guess, bounds)


def standing(dyn: Dynamics, bounds, knee: float = np.radians(15)) -> np.ndarray:
    """Knees at `knee`, torso upright, CoM above the soles (at least 3 cm inside their
    length); as close to their centre as the bounds allow."""

    def cons(opti, q):
        opti.subject_to(q[9] == knee)
        opti.subject_to(q[4] == 0)
        opti.subject_to(opti.bounded(-0.10, dyn.com(q)[0], 0.10))

    guess = np.zeros(18)
    guess[2], guess[9], guess[15] = 0.9, knee, knee
    return _pose(dyn, cons, lambda q: cs.sumsqr(q[6:]) + 10 * dyn.com(q)[0] ** 2, guess, bounds)
