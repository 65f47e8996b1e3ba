"""Cross-check of exo's dynamics against Pinocchio (`import pinocchio as pin`).

Models: every asset `assets/urdf/exo_*.urdf` with a floating base, and seeded random
trees written as URDF text (twelve with a fixed base, four with a floating base):
branching and deep chains, revolute joints about coordinate axes (either sign) and
arbitrary unit axes, continuous joints, prismatic joints, fixed joints with and without
mass, random joint origins with rpy, random SPD inertias satisfying the triangle
inequality, random inertial origins with rpy, links and joints in shuffled file order.
Each model is checked at NSTATES seeded random states (q, v, a, tau).

Floating base: the Pinocchio model is built with
`pin.buildModelFromUrdf(path, root)` where `root` is a `pin.JointModelComposite` of
PX, PY, PZ, RZ, RY, RX -- the same six virtual joints as exo's floating base, so the base
coordinates map one to one (q[0:6] in both). No free-flyer/quaternion mapping is involved.

Coordinates: Pinocchio orders joints its own way, so they are matched by name
(exo `joint_names` against Pinocchio `model.names`; the composite root is exo's first six
coordinates) and vectors/matrices are permuted accordingly. A continuous joint is one
angle in exo and (cos, sin) in Pinocchio's q (one coordinate in v in both). Frames are
matched by name: each exo frame (one per URDF link) against Pinocchio's BODY frame of that
link.

Agreement criterion, for every quantity (scalar, vector or matrix) at every state:

    max_ij |exo_ij - pin_ij| <= RTOL * max(1, max_ij |pin_ij|),   RTOL = 1e-9,

i.e. elementwise absolute error against the infinity norm of the whole Pinocchio result
(floored at 1, so quantities near zero are compared absolutely). Potential energy:
Pinocchio's `computePotentialEnergy` is `-sum m_i g . c_i` with zero at the world origin,
exo's convention too (checked below rather than assumed).

The largest relative error seen per quantity is printed at the end of the module
(`pytest -s` shows it).
"""

from __future__ import annotations

import math
import pathlib
import xml.etree.ElementTree as ET
from collections import defaultdict

import exo
import numpy as np
import pinocchio as pin
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
ASSETS = sorted((REPO / "assets" / "urdf").glob("exo_*.urdf"))
RTOL = 1e-9
NSTATES = 4
BASE = ["base_x", "base_y", "base_z", "base_yaw", "base_pitch", "base_roll"]
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

# Largest relative error per quantity over the module, printed at teardown.
MAX_ERR: dict[str, float] = defaultdict(float)


def check(what: str, got, ref) -> None:
    """Asserts the module's criterion (docstring) and records the relative error."""
    got = np.asarray(got, dtype=float)
    ref = np.asarray(ref, dtype=float)
    assert got.shape == ref.shape, f"{what}: shape {got.shape} vs Pinocchio {ref.shape}"
    assert np.all(np.isfinite(got)), f"{what}: exo returned non-finite values"
    scale = max(1.0, float(np.max(np.abs(ref)))) if ref.size else 1.0
    diff = np.abs(got - ref)
    err = float(np.max(diff)) / scale if ref.size else 0.0
    key = what.split("[")[0]
    MAX_ERR[key] = max(MAX_ERR[key], err)
    if err > RTOL:
        at = np.unravel_index(int(np.argmax(diff)), diff.shape)
        raise AssertionError(
            f"{what}: relative error {err:.3e} > {RTOL:g} at index {tuple(int(i) for i in at)}: "
            f"exo {got[at]!r} vs Pinocchio {ref[at]!r}\nexo:\n{got}\nPinocchio:\n{ref}"
        )


@pytest.fixture(scope="module", autouse=True)
def report_max_errors():
    yield
    if MAX_ERR:
        print("\nexo vs Pinocchio, largest relative error per quantity:")
        for k in sorted(MAX_ERR):
            print(f"  {k:26s} {MAX_ERR[k]:.2e}")


# ---------------------------------------------------------------------------------------
# Random URDF trees


def _f(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def _random_unit(rng: np.random.Generator) -> np.ndarray:
    while True:
        a = rng.normal(size=3)
        n = np.linalg.norm(a)
        if n > 1e-3:
            return a / n


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def _origin(rng: np.random.Generator, spread: float) -> str:
    xyz = rng.uniform(-spread, spread, size=3)
    rpy = rng.uniform(-math.pi, math.pi, size=3)
    return f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'


def _inertial(rng: np.random.Generator) -> str:
    """A random body: mass in [0.5, 5] kg, inertia of a random box (so the principal moments
    satisfy the triangle inequality) turned by a random rotation inside a random inertial
    frame with rpy."""
    m = rng.uniform(0.5, 5.0)
    a, b, c = rng.uniform(0.05, 0.5, size=3)
    principal = m / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    r = _random_rotation(rng)
    i = r @ np.diag(principal) @ r.T
    return (
        f"<inertial>{_origin(rng, 0.2)}<mass value=\"{_f(m)}\"/>"
        f'<inertia ixx="{_f(i[0, 0])}" ixy="{_f(i[0, 1])}" ixz="{_f(i[0, 2])}" '
        f'iyy="{_f(i[1, 1])}" iyz="{_f(i[1, 2])}" izz="{_f(i[2, 2])}"/></inertial>'
    )


def random_urdf(seed: int, floating: bool) -> str:
    """A random tree of 8-13 links. Every child of a moving joint has mass (so D is positive
    definite and ABA defined); fixed joints carry children with or without mass.

    Fixed base: the ROOT link gets no <inertial>, and neither does any link welded to it by
    fixed joints. A body fixed to the world has no dynamics, and the two libraries account
    its mass differently for the CoM and the total mass: Pinocchio keeps it on the universe
    joint and leaves it out of `computeTotalMass` and `centerOfMass` (and so of the
    potential energy), exo counts it. Either is a convention, so that case is left out
    rather than compared. With a floating base the root moves and gets a mass like any body.
    """
    rng = np.random.default_rng(seed)
    n = int(rng.integers(8, 14))
    on_world = [not floating]  # per link: welded to the world (fixed base)
    links = [f'<link name="link{0}">{_inertial(rng) if floating else ""}</link>']
    joints = []
    kinds = ["revolute_coord", "revolute_axis", "continuous", "prismatic", "fixed_mass", "fixed_empty"]
    for k in range(1, n):
        # Half the time continue the chain (deep trees), otherwise branch off any link.
        parent = k - 1 if rng.random() < 0.5 else int(rng.integers(0, k))
        kind = kinds[int(rng.integers(0, len(kinds)))]
        if kind == "fixed_mass" and on_world[parent]:
            kind = "fixed_empty"
        origin = _origin(rng, 0.4)
        if kind == "revolute_coord":
            axis = np.zeros(3)
            axis[int(rng.integers(0, 3))] = rng.choice([-1.0, 1.0])
        else:
            axis = _random_unit(rng)
        limit = '<limit lower="-3.0" upper="3.0" effort="100.0" velocity="10.0"/>'
        if kind.startswith("revolute"):
            jtype, extra = "revolute", f'<axis xyz="{_vec(axis)}"/>{limit}'
        elif kind == "continuous":
            jtype, extra = "continuous", f'<axis xyz="{_vec(axis)}"/>'
        elif kind == "prismatic":
            jtype, extra = "prismatic", f'<axis xyz="{_vec(axis)}"/>{limit}'
        else:
            jtype, extra = "fixed", ""
        joints.append(
            f'<joint name="joint{k}" type="{jtype}"><parent link="link{parent}"/>'
            f'<child link="link{k}"/>{origin}{extra}</joint>'
        )
        on_world.append(on_world[parent] and jtype == "fixed")
        body = "" if kind == "fixed_empty" else _inertial(rng)
        links.append(f'<link name="link{k}">{body}</link>')
    elements = links + joints
    rng.shuffle(elements)
    return '<?xml version="1.0"?>\n<robot name="random">\n' + "\n".join(elements) + "\n</robot>\n"


# ---------------------------------------------------------------------------------------
# The pair of models and the coordinate map


def euler_root() -> "pin.JointModelComposite":
    """exo's floating base: Px, Py, Pz, Rz, Ry, Rx, composed in that order."""
    root = pin.JointModelComposite()
    for j in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
              pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()):
        root.addJoint(j)
    return root


class Pair:
    """One URDF loaded by both libraries, with the map from exo to Pinocchio coordinates."""

    def __init__(self, path: pathlib.Path, floating: bool, seed: int):
        self.path = path
        self.floating = floating
        self.seed = seed
        self.exo = exo.Model.from_urdf(str(path), floating_base=floating)
        if floating:
            self.pin = pin.buildModelFromUrdf(str(path), euler_root())
        else:
            self.pin = pin.buildModelFromUrdf(str(path))
        self.data = self.pin.createData()
        names = list(self.exo.joint_names)
        assert self.pin.nv == self.exo.nv == len(names)
        # Per exo coordinate k: Pinocchio's q index, its q size (1, or 2 for continuous)
        # and v index.
        self.iq, self.nq_pin, self.iv = [], [], []
        for k, name in enumerate(names):
            if floating and k < 6:
                assert names[:6] == BASE
                jid = self.pin.getJointId("root_joint")
                j = self.pin.joints[jid]
                assert (j.nq, j.nv) == (6, 6)
                self.iq.append(j.idx_q + k)
                self.nq_pin.append(1)
                self.iv.append(j.idx_v + k)
            else:
                assert self.pin.existJointName(name), f"Pinocchio has no joint '{name}'"
                j = self.pin.joints[self.pin.getJointId(name)]
                assert j.nv == 1 and j.nq in (1, 2), (name, j.nq, j.nv)
                self.iq.append(j.idx_q)
                self.nq_pin.append(j.nq)
                self.iv.append(j.idx_v)
        self.iv = np.array(self.iv)
        assert sorted(self.iv) == list(range(self.pin.nv)), "joint map is not a permutation"
        self.frames = list(self.exo.frame_names)
        self.fid = {}
        for name in self.frames:
            assert self.pin.existFrame(name, pin.FrameType.BODY), f"Pinocchio has no BODY frame '{name}'"
            self.fid[name] = self.pin.getFrameId(name, pin.FrameType.BODY)

    # exo order -> Pinocchio order
    def q(self, q: np.ndarray) -> np.ndarray:
        out = np.zeros(self.pin.nq)
        for k, x in enumerate(q):
            if self.nq_pin[k] == 1:
                out[self.iq[k]] = x
            else:
                out[self.iq[k]] = math.cos(x)
                out[self.iq[k] + 1] = math.sin(x)
        return out

    def v(self, v: np.ndarray) -> np.ndarray:
        out = np.zeros(self.pin.nv)
        out[self.iv] = v
        return out

    # Pinocchio order -> exo order
    def vec(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x)[self.iv]

    def cols(self, m: np.ndarray) -> np.ndarray:
        return np.asarray(m)[:, self.iv]

    def mat(self, m: np.ndarray) -> np.ndarray:
        return np.asarray(m)[np.ix_(self.iv, self.iv)]

    def states(self):
        """NSTATES seeded random (q, v, a, tau) in exo's order."""
        rng = np.random.default_rng(1000 + self.seed)
        nv = self.exo.nv
        for _ in range(NSTATES):
            q = rng.uniform(-math.pi, math.pi, size=nv)
            if self.floating:
                q[0:3] = rng.uniform(-1.0, 1.0, size=3)
                q[4] = rng.uniform(-1.2, 1.2)  # pitch away from the ZYX singularity
            v = rng.normal(0.0, 1.5, size=nv)
            a = rng.normal(0.0, 3.0, size=nv)
            tau = rng.normal(0.0, 20.0, size=nv)
            yield q, v, a, tau


CASES = (
    [("asset", p.stem) for p in ASSETS]
    + [("fixed", f"random_fixed_{s}") for s in range(12)]
    + [("floating", f"random_floating_{s}") for s in range(4)]
)
_PAIRS: dict[str, Pair] = {}


@pytest.fixture(scope="module", params=CASES, ids=[c[1] for c in CASES])
def pair(request, tmp_path_factory) -> Pair:
    kind, name = request.param
    if name not in _PAIRS:
        if kind == "asset":
            path = REPO / "assets" / "urdf" / f"{name}.urdf"
            _PAIRS[name] = Pair(path, floating=True, seed=ASSETS.index(path))
        else:
            seed = int(name.rsplit("_", 1)[1]) + (100 if kind == "floating" else 0)
            path = tmp_path_factory.mktemp("urdf") / f"{name}.urdf"
            path.write_text(random_urdf(seed, floating=kind == "floating"))
            _PAIRS[name] = Pair(path, floating=kind == "floating", seed=seed)
    return _PAIRS[name]


def test_assets_found():
    assert len(ASSETS) >= 4, ASSETS


def test_random_trees_cover_every_joint_kind():
    """The generator really produces what the module docstring says it does."""
    seen = defaultdict(int)
    deepest = 0
    for seed in list(range(12)) + [100, 101, 102, 103]:
        root = ET.fromstring(random_urdf(seed, floating=seed >= 100))
        for j in root.iter("joint"):
            t = j.get("type")
            child = root.find(f"link[@name='{j.find('child').get('link')}']")
            if t == "fixed":
                t += "_mass" if child.find("inertial") is not None else "_empty"
            elif t == "revolute":
                axis = [float(x) for x in j.find("axis").get("xyz").split()]
                t += "_coord" if sorted(abs(x) for x in axis) == [0.0, 0.0, 1.0] else "_axis"
            seen[t] += 1
        parents = [j.find("parent").get("link") for j in root.iter("joint")]
        assert max(parents.count(p) for p in set(parents)) >= 2, f"seed {seed}: no branching"
        up = {j.find("child").get("link"): j for j in root.iter("joint")}
        for link in up:
            depth = 0  # moving joints between this link and the root
            while link in up:
                depth += up[link].get("type") != "fixed"
                link = up[link].find("parent").get("link")
            deepest = max(deepest, depth)
    assert deepest >= 5, f"longest chain of moving joints: {deepest}"
    for t in ["revolute_coord", "revolute_axis", "continuous", "prismatic", "fixed_mass", "fixed_empty"]:
        assert seen[t] >= 2, dict(seen)


# ---------------------------------------------------------------------------------------
# Structure


def test_names_and_frames(pair: Pair):
    links = [l.get("name") for l in ET.parse(pair.path).getroot().iter("link")]
    assert sorted(pair.frames) == sorted(links), "exo frames must be exactly the URDF links"
    exo_joints = set(pair.exo.joint_names)
    pin_joints = set(pair.pin.names[1:])
    if pair.floating:
        assert pin_joints - {"root_joint"} == exo_joints - set(BASE)
    else:
        assert pin_joints == exo_joints


def test_mass(pair: Pair):
    check("mass", pair.exo.mass, pin.computeTotalMass(pair.pin))


# ---------------------------------------------------------------------------------------
# Dynamics


def test_crba(pair: Pair):
    for s, (q, _, _, _) in enumerate(pair.states()):
        m = pin.crba(pair.pin, pair.data, pair.q(q)).copy()
        m = np.triu(m) + np.triu(m, 1).T  # Pinocchio fills the upper triangle only
        d = pair.exo.crba(q)
        check(f"crba[{s}]", d, pair.mat(m))
        check(f"crba_symmetry[{s}]", d, d.T)


def test_rnea(pair: Pair):
    for s, (q, v, a, _) in enumerate(pair.states()):
        ref = pin.rnea(pair.pin, pair.data, pair.q(q), pair.v(v), pair.v(a))
        check(f"rnea[{s}]", pair.exo.rnea(q, v, a), pair.vec(ref))


def test_nonlinear_effects(pair: Pair):
    for s, (q, v, _, _) in enumerate(pair.states()):
        ref = pin.nonLinearEffects(pair.pin, pair.data, pair.q(q), pair.v(v))
        check(f"nonlinear_effects[{s}]", pair.exo.nonlinear_effects(q, v), pair.vec(ref))


def test_gravity(pair: Pair):
    for s, (q, _, _, _) in enumerate(pair.states()):
        ref = pin.computeGeneralizedGravity(pair.pin, pair.data, pair.q(q))
        check(f"gravity[{s}]", pair.exo.gravity(q), pair.vec(ref))


def test_aba(pair: Pair):
    for s, (q, v, _, tau) in enumerate(pair.states()):
        ref = pin.aba(pair.pin, pair.data, pair.q(q), pair.v(v), pair.v(tau))
        check(f"aba[{s}]", pair.exo.aba(q, v, tau), pair.vec(ref))


# ---------------------------------------------------------------------------------------
# Kinematics of frames


def test_frame_placements(pair: Pair):
    for s, (q, _, _, _) in enumerate(pair.states()):
        pin.forwardKinematics(pair.pin, pair.data, pair.q(q))
        pin.updateFramePlacements(pair.pin, pair.data)
        for name in pair.frames:
            ref = pair.data.oMf[pair.fid[name]].homogeneous
            check(f"frame_placement[{s}, {name}]", pair.exo.frame_placement(q, name), ref)


def test_frame_jacobians(pair: Pair):
    for s, (q, _, _, _) in enumerate(pair.states()):
        pin.computeJointJacobians(pair.pin, pair.data, pair.q(q))
        pin.updateFramePlacements(pair.pin, pair.data)
        for name in pair.frames:
            ref = pin.getFrameJacobian(pair.pin, pair.data, pair.fid[name], LWA)
            check(f"frame_jacobian[{s}, {name}]", pair.exo.frame_jacobian(q, name), pair.cols(ref))


def test_frame_velocities(pair: Pair):
    for s, (q, v, _, _) in enumerate(pair.states()):
        pin.forwardKinematics(pair.pin, pair.data, pair.q(q), pair.v(v))
        pin.updateFramePlacements(pair.pin, pair.data)
        for name in pair.frames:
            ref = pin.getFrameVelocity(pair.pin, pair.data, pair.fid[name], LWA).vector
            check(f"frame_velocity[{s}, {name}]", pair.exo.frame_velocity(q, v, name), ref)


def test_frame_jdot_qdot(pair: Pair):
    for s, (q, v, _, _) in enumerate(pair.states()):
        pin.forwardKinematics(pair.pin, pair.data, pair.q(q), pair.v(v), np.zeros(pair.pin.nv))
        pin.updateFramePlacements(pair.pin, pair.data)
        for name in pair.frames:
            ref = pin.getFrameClassicalAcceleration(pair.pin, pair.data, pair.fid[name], LWA).vector
            check(f"frame_jdot_qdot[{s}, {name}]", pair.exo.frame_jdot_qdot(q, v, name), ref)


# ---------------------------------------------------------------------------------------
# Centre of mass and energy


def test_com(pair: Pair):
    for s, (q, _, _, _) in enumerate(pair.states()):
        ref = pin.centerOfMass(pair.pin, pair.data, pair.q(q))
        check(f"com[{s}]", pair.exo.com(q), ref)


def test_com_jacobian(pair: Pair):
    for s, (q, _, _, _) in enumerate(pair.states()):
        ref = pin.jacobianCenterOfMass(pair.pin, pair.data, pair.q(q))
        check(f"com_jacobian[{s}]", pair.exo.com_jacobian(q), pair.cols(ref))


def test_com_jdot_qdot(pair: Pair):
    for s, (q, v, _, _) in enumerate(pair.states()):
        pin.centerOfMass(pair.pin, pair.data, pair.q(q), pair.v(v), np.zeros(pair.pin.nv))
        check(f"com_jdot_qdot[{s}]", pair.exo.com_jdot_qdot(q, v), pair.data.acom[0])


def test_kinetic_energy(pair: Pair):
    for s, (q, v, _, _) in enumerate(pair.states()):
        ref = pin.computeKineticEnergy(pair.pin, pair.data, pair.q(q), pair.v(v))
        check(f"kinetic_energy[{s}]", pair.exo.kinetic_energy(q, v), ref)


def test_potential_energy(pair: Pair):
    g = pair.pin.gravity.linear
    np.testing.assert_array_equal(g, [0.0, 0.0, -9.81])
    for s, (q, _, _, _) in enumerate(pair.states()):
        ref = pin.computePotentialEnergy(pair.pin, pair.data, pair.q(q))
        # The reference's convention, so that a match below means the same definition:
        # -m g . c, zero at the world origin.
        com = pin.centerOfMass(pair.pin, pair.data, pair.q(q))
        check(f"pin_potential_convention[{s}]", ref, -pin.computeTotalMass(pair.pin) * g.dot(com))
        check(f"potential_energy[{s}]", pair.exo.potential_energy(q), ref)


# ---------------------------------------------------------------------------------------
# History independence: exo caches forward kinematics by q; results must not depend on
# which calls came before.


def test_results_do_not_depend_on_call_order(pair: Pair):
    """Interleaves calls at two states in a seeded random order, each call twice."""
    name = pair.frames[-1]
    fid = pair.fid[name]
    nv = pair.pin.nv
    calls = []  # (label, exo call, Pinocchio reference)
    for s, (q, v, a, tau) in enumerate(list(pair.states())[:2]):
        qp, vp = pair.q(q), pair.v(v)
        d = pair.pin.createData()
        m = pin.crba(pair.pin, d, qp)
        pin.forwardKinematics(pair.pin, d, qp, vp, np.zeros(nv))
        pin.computeJointJacobians(pair.pin, d, qp)
        pin.updateFramePlacements(pair.pin, d)
        e = pair.exo
        calls += [
            (f"crba[{s}]", lambda q=q: e.crba(q), pair.mat(np.triu(m) + np.triu(m, 1).T)),
            (f"rnea[{s}]", lambda q=q, v=v, a=a: e.rnea(q, v, a),
             pair.vec(pin.rnea(pair.pin, pair.pin.createData(), qp, vp, pair.v(a)))),
            (f"aba[{s}]", lambda q=q, v=v, t=tau: e.aba(q, v, t),
             pair.vec(pin.aba(pair.pin, pair.pin.createData(), qp, vp, pair.v(tau)))),
            (f"gravity[{s}]", lambda q=q: e.gravity(q),
             pair.vec(pin.computeGeneralizedGravity(pair.pin, pair.pin.createData(), qp))),
            (f"frame_placement[{s}]", lambda q=q: e.frame_placement(q, name), d.oMf[fid].homogeneous),
            (f"frame_velocity[{s}]", lambda q=q, v=v: e.frame_velocity(q, v, name),
             pin.getFrameVelocity(pair.pin, d, fid, LWA).vector),
            (f"frame_jacobian[{s}]", lambda q=q: e.frame_jacobian(q, name),
             pair.cols(pin.getFrameJacobian(pair.pin, d, fid, LWA))),
            (f"frame_jdot_qdot[{s}]", lambda q=q, v=v: e.frame_jdot_qdot(q, v, name),
             pin.getFrameClassicalAcceleration(pair.pin, d, fid, LWA).vector),
            (f"com[{s}]", lambda q=q: e.com(q), pin.centerOfMass(pair.pin, pair.pin.createData(), qp)),
            (f"com_jacobian[{s}]", lambda q=q: e.com_jacobian(q),
             pair.cols(pin.jacobianCenterOfMass(pair.pin, pair.pin.createData(), qp))),
            (f"kinetic_energy[{s}]", lambda q=q, v=v: e.kinetic_energy(q, v),
             pin.computeKineticEnergy(pair.pin, pair.pin.createData(), qp, vp)),
        ]
    calls = [(label, f, np.array(ref, dtype=float)) for label, f, ref in calls] * 2
    rng = np.random.default_rng(7 + pair.seed)
    for i in rng.permutation(len(calls)):
        label, f, ref = calls[i]
        check(f"call_order_{label}", f(), ref)


# ---------------------------------------------------------------------------------------
# Bad input


@pytest.fixture(scope="module")
def nominal():
    return exo.Model.from_urdf(str(REPO / "assets" / "urdf" / "exo_nominal.urdf"))


def test_wrong_q_length_raises(nominal):
    n = nominal.nq
    with pytest.raises(ValueError, match=rf"q must have shape \({n},\)"):
        nominal.crba(np.zeros(n - 1))
    with pytest.raises(ValueError, match="q"):
        nominal.com(np.zeros(n + 1))
    with pytest.raises(ValueError, match="v"):
        nominal.rnea(np.zeros(n), np.zeros(n + 2), np.zeros(n))
    with pytest.raises(ValueError, match="tau"):
        nominal.aba(np.zeros(n), np.zeros(n), np.zeros(3))


def test_2d_q_raises(nominal):
    n = nominal.nq
    with pytest.raises(ValueError, match=r"q must have shape"):
        nominal.gravity(np.zeros((1, n)))
    with pytest.raises(ValueError, match=r"q must have shape"):
        nominal.frame_placement(np.zeros((n, 1)), "torso")


def test_unknown_frame_raises(nominal):
    q = np.zeros(nominal.nq)
    for call in (
        lambda: nominal.frame_placement(q, "no_such_link"),
        lambda: nominal.frame_jacobian(q, "no_such_link"),
        lambda: nominal.frame_velocity(q, q, "no_such_link"),
        lambda: nominal.frame_jdot_qdot(q, q, "no_such_link"),
    ):
        with pytest.raises(ValueError, match="unknown frame 'no_such_link'"):
            call()


def test_missing_urdf_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="does_not_exist.urdf"):
        exo.Model.from_urdf(str(tmp_path / "does_not_exist.urdf"))


@pytest.mark.parametrize(
    "text, message",
    [
        ("<robot name='r'><link name='a'>", "well-formed"),
        ("<model name='r'/>", "<model>"),
        ("<robot name='r'><link name='a'/><link name='b'/>"
         "<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
         "<axis xyz='0 0 1'/></joint></robot>", "<limit>"),
        ("<robot name='r'><link name='a'/><link name='b'/>"
         "<joint name='j' type='floating'><parent link='a'/><child link='b'/></joint></robot>",
         "floating"),
        ("<robot name='r'><link name='a'/><link name='b'/>"
         "<joint name='j' type='fixed'><parent link='a'/><child link='c'/></joint></robot>",
         "'c'"),
    ],
    ids=["not_xml", "not_robot", "no_limit", "bad_type", "dangling_link"],
)
def test_malformed_urdf_raises_value_error(tmp_path, text, message):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        exo.Model.from_urdf(str(path))
