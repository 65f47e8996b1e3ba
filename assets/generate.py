#!/usr/bin/env python3
"""Generate the Atalante-class exoskeleton + user models of exo.

Writes one URDF per user of Table 1 (Mungai & Grizzle 2021) and a sidecar
``limits.json`` with the optimisation joint bounds (Table 7), the motor torque
limits (Table 8) and the sole geometry.

    python3 assets/generate.py [--out DIR] [--summary]

DIR defaults to ``urdf/`` next to this script. The output is byte-identical
on every run of one machine (no timestamps, no absolute paths, fixed float
formatting). Another CPU may differ in a last printed digit (libm's cos, sin
and pow are chosen per processor): a file that differs from the one already in
DIR only within NUMBER_RTOL is kept as it is, and the script says so, so that a
regeneration never forces a commit (nor a new URDF hash in the motion files).
Python standard library only.

Every number below is either from the paper (Table 1, 7, 8, Section II-A),
from de Leva (1996) "Adjustments to Zatsiorsky-Seluyanov's segment inertia
parameters" (male column), from the Drillis & Contini (1966) segment-length
ratios, or an assumption; ``assets/README.md`` lists each one with its source
and, for assumptions, the reason.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import re
import sys

GENERATOR = "assets/generate.py"
FORMAT_VERSION = 1

# --------------------------------------------------------------------------
# Users of Table 1: (file stem, table name, mass kg, height m)
# --------------------------------------------------------------------------
USERS = (
    ("exo_user1", "User 1", 54.0, 1.62),
    ("exo_user2", "User 2", 68.0, 1.80),
    ("exo_nominal", "Nominal", 73.0, 1.73),
    ("exo_user3", "User 3", 90.0, 1.80),
)

# --------------------------------------------------------------------------
# Joints of one leg, in chain order from the pelvis down.
# (suffix, Table 7 lower deg, Table 7 upper deg, Table 8 max N m, Table 8 nominal N m)
# Table 8 prints "N"; read N m (DESIGN.md).
# --------------------------------------------------------------------------
LEG_JOINTS = (
    ("hip_frontal", -4.1, 11.1, 350.0, 198.0),
    ("hip_transverse", -4.1, 14.1, 180.0, 124.0),
    ("hip_sagittal", -109.1, 9.1, 219.0, 124.0),
    ("knee", 5.9, 104.1, 219.0, 124.0),
    ("ankle_sagittal", -10.3, 3.3, 192.0, 184.0),
    ("ankle_henke", -12.3, 12.3, 90.0, 82.0),
)
# Child link of each joint, same order.
LEG_LINKS = ("hip_frontal_link", "hip_transverse_link", "thigh", "shank",
             "ankle_link", "foot")

# Assumption: hardware bounds are not public; take Table 7 widened by this
# margin on each side, and wide enough that the reference stance q = 0 is
# inside with the same margin (only the knee, Table 7 lower 5.9 deg, is
# affected: its hardware lower bound becomes -5 deg).
HARDWARE_MARGIN_DEG = 5.0
# Assumption: joint velocity limit (Table 10 knee rate bound is 240 deg/s = 4.2 rad/s).
VELOCITY_LIMIT = 6.0

HENKE_DEG = 38.0  # Section II-A

# --------------------------------------------------------------------------
# Geometry (metres). Ratios of stature H: Drillis & Contini (1966).
# --------------------------------------------------------------------------
HIP_HALF_WIDTH = 0.17        # assumption (Table 10 feet distance 0.32-0.5 m)
THIGH_RATIO = 0.245          # hip -> knee
SHANK_RATIO = 0.246          # knee -> ankle
ANKLE_RATIO = 0.039          # ankle joint above the user's sole
SOLE_THICKNESS = 0.03        # assumption: exo sole under the user's shoe
SHOULDER_HEIGHT_RATIO = 0.818  # shoulder (acromion) height above the floor
SHOULDER_WIDTH_RATIO = 0.259   # bi-acromial breadth
SOLE_LENGTH = 0.26           # assumption
SOLE_WIDTH = 0.13            # assumption
# The sole centre's place ahead of the ankle is derived, not chosen: under the nominal user's
# standing CoM (centred_sole_ahead; assets/README.md, "The feet").
SITTING_POINT = (-0.05, 0.0, -0.12)  # assumption, torso frame
IMU_POINT = (-0.18, 0.0, 0.20)       # assumption, torso frame (back-frame centre)
USER_HEEL_BEHIND_ANKLE = 0.20  # assumption: heel 0.2 foot lengths behind the ankle
USER_FOOT_COM_DROP = 0.60      # assumption: foot CoM 0.6 of ankle height below the ankle

# --------------------------------------------------------------------------
# de Leva (1996), Table 4, male. Reference subject 1.741 m, 73.0 kg.
# (mass fraction, length m, CoM fraction from the origin endpoint,
#  r_sagittal, r_transverse, r_longitudinal as fractions of the length)
# --------------------------------------------------------------------------
DELEVA_STATURE = 1.741
DELEVA = {
    "head": (0.0694, 0.2033, 0.5976, 0.362, 0.376, 0.312),     # VERT - MIDG
    "trunk": (0.4346, 0.5319, 0.4486, 0.372, 0.347, 0.191),    # SUPR - MIDH
    "upper_arm": (0.0271, 0.2817, 0.5772, 0.285, 0.269, 0.158),  # SJC - EJC
    "forearm": (0.0162, 0.2689, 0.4574, 0.276, 0.265, 0.121),  # EJC - WJC
    "hand": (0.0061, 0.0862, 0.7900, 0.628, 0.513, 0.401),     # WJC - MET3
    "thigh": (0.1416, 0.4222, 0.4095, 0.329, 0.329, 0.149),    # HJC - KJC
    "shank": (0.0433, 0.4403, 0.4395, 0.251, 0.246, 0.102),    # KJC - AJC
    "foot": (0.0137, 0.2581, 0.4415, 0.257, 0.245, 0.124),     # HEEL - TTIP
}

# --------------------------------------------------------------------------
# Exoskeleton masses (kg), the same for every user; 30 + 2 * 22.2 = 74.4.
# --------------------------------------------------------------------------
EXO_MASS = 74.4

HALF_PI = math.pi / 2.0
CYL_Y = (HALF_PI, 0.0, 0.0)   # rpy turning a URDF cylinder (local z) onto y
NO_RPY = (0.0, 0.0, 0.0)


# ==========================================================================
# small vector / inertia helpers
# ==========================================================================
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(k, a):
    return (k * a[0], k * a[1], k * a[2])


def box_inertia(m, dx, dy, dz):
    """Solid box about its centre, edges along the link axes."""
    k = m / 12.0
    return diag(k * (dy * dy + dz * dz), k * (dx * dx + dz * dz), k * (dx * dx + dy * dy))


def cylinder_inertia(m, r, length, axis):
    """Solid cylinder about its centre, symmetry axis along 'x', 'y' or 'z'."""
    ia = 0.5 * m * r * r
    it = m * (3.0 * r * r + length * length) / 12.0
    return diag(*(ia if a == axis else it for a in "xyz"))


def diag(a, b, c):
    return ((a, 0.0, 0.0), (0.0, b, 0.0), (0.0, 0.0, c))


def combine(parts):
    """Combine (mass, com, inertia-about-own-com) solids into one rigid body.

    Returns (mass, com, inertia about the combined com), all in link axes.
    """
    m = sum(p[0] for p in parts)
    com = scale(1.0 / m, (sum(p[0] * p[1][0] for p in parts),
                          sum(p[0] * p[1][1] for p in parts),
                          sum(p[0] * p[1][2] for p in parts)))
    inertia = [[0.0] * 3 for _ in range(3)]
    for pm, pc, pi in parts:
        d = (pc[0] - com[0], pc[1] - com[1], pc[2] - com[2])
        dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        for i in range(3):
            for j in range(3):
                shift = pm * ((dd if i == j else 0.0) - d[i] * d[j])
                inertia[i][j] += pi[i][j] + shift
    return m, com, tuple(tuple(row) for row in inertia)


# ==========================================================================
# number formatting (deterministic)
# ==========================================================================
def num(x):
    """12 significant digits, shortest repr, no negative zero."""
    v = float(f"{x:.12g}")
    if v == 0.0:
        v = 0.0
    return repr(v)


def axis_num(x):
    """Full precision (shortest round-trip repr) for axes, angles and limits;
    no negative zero."""
    v = float(x)
    if v == 0.0:
        v = 0.0
    return repr(v)


def vec(v, fmt=num):
    return " ".join(fmt(c) for c in v)


# ==========================================================================
# comparing a regenerated file with the committed one
# ==========================================================================
# A number of the output passes through a few libm calls (cos, sin, radians, pow), each
# within an ulp, and then `num`'s rounding to 12 significant digits, which can move the
# 12th digit by one where the exact value sits on a rounding boundary: at most 1e-11 of the
# value. Anything larger is a real change. NUMBER_ATOL covers values that should be 0.
NUMBER_RTOL = 1e-11
NUMBER_ATOL = 1e-15
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def text_differences(old, new, rtol=NUMBER_RTOL, atol=NUMBER_ATOL):
    """Where `new` differs from `old` beyond the tolerance: a list of (line number, old line,
    new line). The text between numbers must match exactly; numbers within
    |a - b| <= rtol max(|a|, |b|) + atol."""
    old_lines, new_lines = old.splitlines(), new.splitlines()
    out = []
    for i in range(max(len(old_lines), len(new_lines))):
        a = old_lines[i] if i < len(old_lines) else ""
        b = new_lines[i] if i < len(new_lines) else ""
        if a != b and not _same_line(a, b, rtol, atol):
            out.append((i + 1, a, b))
    return out


def _same_line(a, b, rtol, atol):
    words_a, words_b = _NUMBER.split(a), _NUMBER.split(b)
    nums_a, nums_b = _NUMBER.findall(a), _NUMBER.findall(b)
    if words_a != words_b or len(nums_a) != len(nums_b):
        return False
    for x, y in zip(nums_a, nums_b):
        x, y = float(x), float(y)
        if abs(x - y) > rtol * max(abs(x), abs(y)) + atol:
            return False
    return True


# ==========================================================================
# the model
# ==========================================================================
class Model:
    def __init__(self, name):
        self.name = name
        self.links = []     # (name, inertial or None, visuals, comment)
        self.joints = []    # dicts
        self.order = []     # ('link', i) / ('joint', i) in file order

    def link(self, name, inertial=None, visuals=(), comment=None):
        self.links.append((name, inertial, tuple(visuals), comment))
        self.order.append(("link", len(self.links) - 1))

    def joint(self, name, jtype, parent, child, xyz, axis=None, limit=None, comment=None):
        self.joints.append(dict(name=name, type=jtype, parent=parent, child=child,
                                xyz=xyz, axis=axis, limit=limit, comment=comment))
        self.order.append(("joint", len(self.joints) - 1))

    def fixed(self, name, parent, xyz, inertial=None, comment=None):
        """A fixed child link `name` (user segment or massless frame)."""
        self.joint(name + "_joint", "fixed", parent, name, xyz)
        self.link(name, inertial, (), comment)


def solid_box(m, size, centre, material="exo_frame"):
    return dict(m=m, c=centre, I=box_inertia(m, *size), shape=("box", size), rpy=NO_RPY,
                material=material)


def solid_cyl(m, r, length, axis, centre, material="exo_motor"):
    rpy = {"x": (0.0, HALF_PI, 0.0), "y": CYL_Y, "z": NO_RPY}[axis]
    return dict(m=m, c=centre, I=cylinder_inertia(m, r, length, axis),
                shape=("cylinder", (r, length)), rpy=rpy, material=material)


def exo_body(solids):
    inertial = combine([(s["m"], s["c"], s["I"]) for s in solids])
    visuals = [(s["shape"], s["c"], s["rpy"], s["material"]) for s in solids]
    return inertial, visuals


def segment(name, mass, length, com, axes_long="z"):
    """de Leva segment: inertia m (r L)^2 about its CoM.

    Upright segments: sagittal column -> x (antero-posterior), transverse
    column -> y (medio-lateral), longitudinal -> z. Foot (long axis x):
    longitudinal -> x, transverse -> y, sagittal -> z.
    """
    frac, _, _, r_sag, r_tr, r_long = DELEVA[name]
    i_sag = mass * (r_sag * length) ** 2
    i_tr = mass * (r_tr * length) ** 2
    i_long = mass * (r_long * length) ** 2
    if axes_long == "z":
        inertia = diag(i_sag, i_tr, i_long)
    else:
        inertia = diag(i_long, i_tr, i_sag)
    return (mass, com, inertia)


def geometry(height):
    """User-dependent lengths of the exo (Atalante's thigh/shank are adjustable)."""
    return dict(
        thigh=THIGH_RATIO * height,
        shank=SHANK_RATIO * height,
        ankle=ANKLE_RATIO * height + SOLE_THICKNESS,
    )


def exo_links(height, side, sole):
    """Solids of the exo links of one leg (side = +1 left, -1 right)."""
    g = geometry(height)
    lt, ls, ha = g["thigh"], g["shank"], g["ankle"]
    return {
        # bracket + transverse-hip motor, above the hip on the transverse axis
        "hip_frontal_link": [solid_box(2.5, (0.10, 0.08, 0.14), (-0.03, 0.0, 0.07))],
        # bracket + sagittal-hip motor, outboard of the hip on the sagittal axis
        "hip_transverse_link": [solid_cyl(3.5, 0.06, 0.10, "y", (0.0, side * 0.05, 0.0))],
        # adjustable thigh beam + knee actuator in the lower thigh
        "thigh": [solid_box(3.0, (0.06, 0.06, lt), (0.0, 0.0, -0.5 * lt)),
                  solid_cyl(3.5, 0.06, 0.10, "y", (0.0, 0.0, -0.6 * lt))],
        # adjustable shank beam + both ankle actuators high on the shank
        "shank": [solid_box(2.5, (0.06, 0.06, ls), (0.0, 0.0, -0.5 * ls)),
                  solid_cyl(3.5, 0.05, 0.18, "z", (0.0, 0.0, -0.35 * ls))],
        # small cross between the sagittal and Henke axes
        "ankle_link": [solid_box(1.2, (0.08, 0.10, 0.06), (0.0, 0.0, 0.0))],
        # sole plate with the force sensors + ankle upright
        "foot": [solid_box(2.0, (sole[0], sole[1], SOLE_THICKNESS),
                           (sole[2], 0.0, -ha + 0.5 * SOLE_THICKNESS), "exo_sole"),
                 solid_box(0.5, (0.05, 0.10, ha - SOLE_THICKNESS),
                           (0.0, 0.0, -0.5 * (ha - SOLE_THICKNESS)))],
    }


def torso_solids():
    return [
        # back frame, battery, electronics (behind the user's back)
        solid_box(20.0, (0.12, 0.36, 0.50), (-0.18, 0.0, 0.20)),
        # pelvis frame + both frontal-hip motors
        solid_box(10.0, (0.16, 0.46, 0.12), (-0.04, 0.0, 0.0)),
    ]


def leg_axes(side):
    """Joint axes of one leg; the right leg is the left mirrored through y = 0
    (a mirror turns an axis a into -M a: x and z flip, y stays)."""
    c = math.cos(math.radians(HENKE_DEG))
    s = math.sin(math.radians(HENKE_DEG))
    n = math.hypot(c, s)
    henke = (c / n, 0.0, s / n)
    if side > 0:
        return [(1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0),
                (0.0, 1.0, 0.0), henke]
    return [(-1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0),
            (0.0, 1.0, 0.0), (-henke[0], 0.0, -henke[2])]


def hardware_bounds(lo_deg, hi_deg):
    lo = min(lo_deg, 0.0) - HARDWARE_MARGIN_DEG
    hi = max(hi_deg, 0.0) + HARDWARE_MARGIN_DEG
    return round(lo, 9), round(hi, 9)


def build(stem, mass, height, sole):
    g = geometry(height)
    s = height / DELEVA_STATURE
    m = Model(stem)

    # ---------------- torso + everything rigid on it ----------------
    inertial, visuals = exo_body(torso_solids())
    m.link("torso", inertial, visuals,
           "exo torso + pelvis; origin at the pelvis centre between the hip joints")

    def dl(name):
        return DELEVA[name]

    frac, length, com, *_ = dl("head")
    length *= s
    vertex = 1.0 - THIGH_RATIO - SHANK_RATIO - ANKLE_RATIO  # vertex above pelvis / H
    m.fixed("user_head", "torso", (0.0, 0.0, vertex * height),
            segment("head", frac * mass, length, (0.0, 0.0, -com * length)),
            "user head + neck (de Leva VERT-MIDG); origin at the vertex")
    frac, length, com, *_ = dl("trunk")
    length *= s
    m.fixed("user_trunk", "torso", (0.0, 0.0, 0.0),
            segment("trunk", frac * mass, length, (0.0, 0.0, (1.0 - com) * length)),
            "user trunk (de Leva SUPR-MIDH); origin at mid-hip")
    shoulder_z = (SHOULDER_HEIGHT_RATIO - (1.0 - vertex)) * height
    for side, tag in ((1.0, "l"), (-1.0, "r")):
        joint_pos = (0.0, side * 0.5 * SHOULDER_WIDTH_RATIO * height, shoulder_z)
        for seg, origin in (("upper_arm", "shoulder"), ("forearm", "elbow"),
                            ("hand", "wrist")):
            frac, length, com, *_ = dl(seg)
            length *= s
            m.fixed(f"user_{tag}_{seg}", "torso", joint_pos,
                    segment(seg, frac * mass, length, (0.0, 0.0, -com * length)),
                    f"user {seg.replace('_', ' ')}, hanging alongside the trunk; "
                    f"origin at the {origin} joint centre")
            joint_pos = add(joint_pos, (0.0, 0.0, -length))
    m.fixed("torso_top", "torso", (0.0, 0.0, DELEVA["trunk"][1] * s),
            comment="frame: top of the user's trunk (suprasternale level), user force")
    m.fixed("sitting_point", "torso", SITTING_POINT,
            comment="frame: seat contact point under the hips")
    m.fixed("imu", "torso", IMU_POINT, comment="frame: torso IMU on the back frame")

    # ---------------- legs: left, then right ----------------
    for side, tag in ((1.0, "l"), (-1.0, "r")):
        solids = exo_links(height, side, sole)
        axes = leg_axes(side)
        origins = [(0.0, side * HIP_HALF_WIDTH, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                   (0.0, 0.0, -g["thigh"]), (0.0, 0.0, -g["shank"]), (0.0, 0.0, 0.0)]
        parent = "torso"
        for k, (suffix, lo, hi, tmax, _tnom) in enumerate(LEG_JOINTS):
            child = f"{tag}_{LEG_LINKS[k]}"
            hlo, hhi = hardware_bounds(lo, hi)
            m.joint(f"{tag}_{suffix}", "revolute", parent, child, origins[k], axes[k],
                    (math.radians(hlo), math.radians(hhi), tmax, VELOCITY_LIMIT))
            inertial, visuals = exo_body(solids[LEG_LINKS[k]])
            m.link(child, inertial, visuals)
            parent = child
            if suffix == "hip_sagittal":
                frac, _, com, *_ = dl("thigh")
                m.fixed(f"user_{tag}_thigh", child, (0.0, 0.0, 0.0),
                        segment("thigh", frac * mass, g["thigh"],
                                (0.0, 0.0, -com * g["thigh"])),
                        "user thigh on the exo thigh; origin at the hip joint")
            elif suffix == "knee":
                frac, _, com, *_ = dl("shank")
                m.fixed(f"user_{tag}_shank", child, (0.0, 0.0, 0.0),
                        segment("shank", frac * mass, g["shank"],
                                (0.0, 0.0, -com * g["shank"])),
                        "user shank on the exo shank; origin at the knee joint")
            elif suffix == "ankle_henke":
                frac, flen, com, *_ = dl("foot")
                flen *= s
                foot_com = ((com - USER_HEEL_BEHIND_ANKLE) * flen, 0.0,
                            -USER_FOOT_COM_DROP * ANKLE_RATIO * height)
                m.fixed(f"user_{tag}_foot", child, (0.0, 0.0, 0.0),
                        segment("foot", frac * mass, flen, foot_com, axes_long="x"),
                        "user foot on the exo foot; origin at the ankle joint")
                centre = (sole[2], 0.0, -g["ankle"])
                m.fixed(f"{tag}_sole", child, centre,
                        comment="frame: sole centre on the ground, axes of the foot")
                hl, hw = 0.5 * sole[0], 0.5 * sole[1]
                for corner, dx, dy in (("fl", hl, hw), ("fr", hl, -hw),
                                       ("rl", -hl, hw), ("rr", -hl, -hw)):
                    m.fixed(f"{tag}_sole_{corner}", child, add(centre, (dx, dy, 0.0)),
                            comment="frame: force sensor at the sole corner")
    exo = sum(ine[0] for name, ine, _, _ in m.links
              if ine is not None and not name.startswith("user_"))
    if abs(exo - EXO_MASS) > 1e-9:
        raise AssertionError(f"exo mass split sums to {exo} kg, not {EXO_MASS} kg")
    return m


# ==========================================================================
# output
# ==========================================================================
MATERIALS = (("exo_frame", "0.35 0.37 0.40 1"), ("exo_motor", "0.85 0.45 0.10 1"),
             ("exo_sole", "0.15 0.15 0.15 1"))


def write_urdf(model, title):
    out = ['<?xml version="1.0"?>',
           f"<!-- {title}. Generated by {GENERATOR}; do not edit by hand. -->",
           "<!-- Units SI. Frames: x forward, y left, z up; q = 0 is the upright "
           "stance with the soles on z = 0 below the pelvis. -->",
           f'<robot name="{model.name}">']
    for name, rgba in MATERIALS:
        out.append(f'  <material name="{name}"><color rgba="{rgba}"/></material>')
    for kind, idx in model.order:
        if kind == "link":
            name, inertial, visuals, comment = model.links[idx]
            if comment:
                out.append(f"  <!-- {comment} -->")
            if inertial is None and not visuals:
                out.append(f'  <link name="{name}"/>')
                continue
            out.append(f'  <link name="{name}">')
            if inertial is not None:
                mass, com, inertia = inertial
                out.append("    <inertial>")
                out.append(f'      <origin xyz="{vec(com)}" rpy="0 0 0"/>')
                out.append(f'      <mass value="{num(mass)}"/>')
                out.append(
                    f'      <inertia ixx="{num(inertia[0][0])}" ixy="{num(inertia[0][1])}" '
                    f'ixz="{num(inertia[0][2])}" iyy="{num(inertia[1][1])}" '
                    f'iyz="{num(inertia[1][2])}" izz="{num(inertia[2][2])}"/>')
                out.append("    </inertial>")
            for shape, centre, rpy, material in visuals:
                out.append("    <visual>")
                out.append(f'      <origin xyz="{vec(centre)}" rpy="{vec(rpy, axis_num)}"/>')
                if shape[0] == "box":
                    out.append(f'      <geometry><box size="{vec(shape[1])}"/></geometry>')
                else:
                    r, length = shape[1]
                    out.append(f'      <geometry><cylinder radius="{num(r)}" '
                               f'length="{num(length)}"/></geometry>')
                out.append(f'      <material name="{material}"/>')
                out.append("    </visual>")
            out.append("  </link>")
        else:
            j = model.joints[idx]
            out.append(f'  <joint name="{j["name"]}" type="{j["type"]}">')
            out.append(f'    <parent link="{j["parent"]}"/>')
            out.append(f'    <child link="{j["child"]}"/>')
            out.append(f'    <origin xyz="{vec(j["xyz"])}" rpy="0 0 0"/>')
            if j["axis"] is not None:
                out.append(f'    <axis xyz="{vec(j["axis"], axis_num)}"/>')
            if j["limit"] is not None:
                lo, hi, effort, vel = j["limit"]
                out.append(f'    <limit lower="{axis_num(lo)}" upper="{axis_num(hi)}" '
                           f'effort="{num(effort)}" velocity="{num(vel)}"/>')
            out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def limits_document(sole):
    joints = {}
    for tag in ("l", "r"):
        for suffix, lo, hi, tmax, tnom in LEG_JOINTS:
            hlo, hhi = hardware_bounds(lo, hi)
            joints[f"{tag}_{suffix}"] = {
                "opt_lower_deg": lo,
                "opt_upper_deg": hi,
                "opt_lower_rad": math.radians(lo),
                "opt_upper_rad": math.radians(hi),
                "hw_lower_deg": hlo,
                "hw_upper_deg": hhi,
                "hw_lower_rad": math.radians(hlo),
                "hw_upper_rad": math.radians(hhi),
                "torque_max_nm": tmax,
                "torque_nominal_nm": tnom,
                "velocity_rad_s": VELOCITY_LIMIT,
                "source": "opt: Table 7; torques: Table 8 (N read as N m); "
                          "hw, velocity: assumption (see assets/README.md)",
            }
    return {
        "format_version": FORMAT_VERSION,
        "generator": GENERATOR,
        "joint_order": list(joints),
        "joints": joints,
        "sole": {
            "length_m": sole[0],
            "width_m": sole[1],
            "centre_ahead_of_ankle_m": sole[2],
            "source": "length, width: assumption (Atalante sole size not public); centre: under the "
                      "nominal user's standing CoM (assets/README.md)",
        },
        "units": "angles deg/rad as named, torques N m, velocity rad/s, lengths m",
    }


def dump_json(doc):
    return json.dumps(doc, sort_keys=True, indent=2, ensure_ascii=True) + "\n"


# ==========================================================================
# summary (q = 0 kinematics: every joint rotation is the identity)
# ==========================================================================
def standing_summary(model):
    parents = {j["child"]: j for j in model.joints}
    pos = {}

    def origin(link):
        if link not in pos:
            j = parents.get(link)
            pos[link] = (0.0, 0.0, 0.0) if j is None else add(origin(j["parent"]), j["xyz"])
        return pos[link]

    ground = origin("l_sole")[2]
    total = 0.0
    first = (0.0, 0.0, 0.0)
    for name, inertial, _, _ in model.links:
        if inertial is None:
            continue
        mass, com, _ = inertial
        total += mass
        first = add(first, scale(mass, add(origin(name), com)))
    com = scale(1.0 / total, first)
    return total, (com[0], com[1], com[2] - ground), -ground


def centred_sole_ahead(length, width):
    """The sole centre's offset ahead of the ankle that puts it under the nominal user's
    standing CoM (q = 0: legs vertical, the ankles below the hips), to the millimetre. The
    sole plate's own mass moves with it, so the offset is iterated to its fixed point (each
    step shrinks the change by the plate's share of the mass, 4 kg / 147.4 kg)."""
    stem, _, mass, height = next(u for u in USERS if u[0] == "exo_nominal")
    ahead = 0.0
    for _ in range(6):
        _, com, _ = standing_summary(build(stem, mass, height, (length, width, ahead)))
        ahead = com[0]
    return round(ahead, 3)


SOLE = (SOLE_LENGTH, SOLE_WIDTH, centred_sole_ahead(SOLE_LENGTH, SOLE_WIDTH))


def generate(out_dir, sole=None):
    """Writes the models and limits.json into `out_dir` (with `sole` = (length, width, centre
    ahead of the ankle), default SOLE); returns [(path, what)], what is "wrote", "unchanged"
    (byte-identical) or "kept" (differs only within NUMBER_RTOL: the file in `out_dir` stays),
    and the summary rows."""
    sole = sole or SOLE
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    summary = []
    for stem, title, mass, height in USERS:
        model = build(stem, mass, height, sole)
        text = write_urdf(model, f"Atalante-class exo + {title} ({mass:g} kg, {height:g} m)")
        files.append((out_dir / f"{stem}.urdf", text))
        summary.append((stem, mass, height) + standing_summary(model))
    files.append((out_dir / "limits.json", dump_json(limits_document(sole))))
    return [(path, _write(path, text)) for path, text in files], summary


def _write(path, text):
    if path.exists():
        old = path.read_text(encoding="ascii")
        if old == text:
            return "unchanged"
        if not text_differences(old, text):
            return "kept"
    path.write_bytes(text.encode("ascii"))
    return "wrote"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parent / "urdf"),
                        help="output directory (default: urdf/ next to this script)")
    parser.add_argument("--summary", action="store_true",
                        help="print total mass and standing CoM per user")
    parser.add_argument("--sole-length", type=float, default=SOLE_LENGTH, help="m (a variant model)")
    parser.add_argument("--sole-width", type=float, default=SOLE_WIDTH, help="m (a variant model)")
    parser.add_argument("--sole-ahead", type=float, default=SOLE[2],
                        help="the sole centre ahead of the ankle, m (a variant model)")
    args = parser.parse_args(argv)
    sole = (args.sole_length, args.sole_width, args.sole_ahead)
    if sole != SOLE and pathlib.Path(args.out).resolve() == (pathlib.Path(__file__).resolve().parent / "urdf"):
        parser.error("a variant sole (--sole-*) needs --out: assets/urdf/ holds the models of assets/README.md")
    if not (0.1 <= sole[0] <= 0.5 and 0.05 <= sole[1] <= 0.3 and abs(sole[2]) < 0.5 * sole[0]):
        parser.error(f"--sole-length {sole[0]}, --sole-width {sole[1]}, --sole-ahead {sole[2]}: "
                     "outside 0.1-0.5 m, 0.05-0.3 m, or the ankle not above the sole")
    written, summary = generate(args.out, sole)
    if args.summary:
        print("| model | user kg | user m | total kg | pelvis z (m) | CoM x | CoM y | CoM z (m) |")
        print("|---|---|---|---|---|---|---|---|")
        for stem, mass, height, total, com, pelvis in summary:
            print(f"| {stem} | {mass:g} | {height:g} | {total:.4f} | {pelvis:.4f} | "
                  f"{com[0]:.4f} | {com[1]:.4f} | {com[2]:.4f} |")
    else:
        for path, what in written:
            note = (f" (differs from a fresh build only within {NUMBER_RTOL:g} relative: "
                    "another CPU's last digits; no commit needed)") if what == "kept" else ""
            print(f"{what} {path.name}{note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
