#!/usr/bin/env python3
"""Generate the Atalante-class exoskeleton + user models of exo.

Writes one URDF per user of Table 1 (Mungai & Grizzle 2021) and a sidecar
``limits.json`` with the optimisation joint bounds (Table 7), the motor torque
limits (Table 8) and the sole geometry.

    python3 assets/generate.py [--out DIR] [--summary]
    python3 assets/generate.py --user MASS HEIGHT   # one sampled user's URDF on stdout

DIR defaults to ``urdf/`` next to this script. The output is byte-identical
on every run of one machine (no timestamps, no absolute paths, fixed float
formatting). Another CPU may differ in a last printed digit (libm's cos, sin
and pow are chosen per processor): a file that differs from the one already in
DIR only within NUMBER_RTOL is kept as it is, and the script says so, so that a
regeneration never forces a commit (nor a new URDF hash in the motion files).
Python standard library only.

Every number of the models is in ``model_parameters.json`` next to this script,
the one source of truth that ``crates/exo-model`` (the Rust generator) reads too:
from the paper (Table 1, 7, 8, Section II-A), from de Leva (1996) "Adjustments
to Zatsiorsky-Seluyanov's segment inertia parameters" (male column), from the
Drillis & Contini (1966) segment-length ratios, or an assumption;
``assets/README.md`` lists each one with its source and, for assumptions, the
reason.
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
PARAMETERS_FILE = pathlib.Path(__file__).resolve().parent / "model_parameters.json"
PARAMETERS_FORMAT_VERSION = 1


def load_parameters(path=PARAMETERS_FILE):
    """The model parameters, every JSON integer read as a float (a mass of 20 is 20.0)."""
    params = json.loads(pathlib.Path(path).read_text(encoding="utf-8"), parse_int=float)
    if params.get("format_version") != PARAMETERS_FORMAT_VERSION:
        raise ValueError(f"{path}: format_version {params.get('format_version')!r}, "
                         f"expected {PARAMETERS_FORMAT_VERSION}")
    return params


P = load_parameters()

# Users of Table 1: (file stem, table name, mass kg, height m)
USERS = tuple((u["stem"], u["title"], u["mass_kg"], u["height_m"]) for u in P["users"]["table"])
SAMPLED_USER = (P["users"]["sampled"]["stem"], P["users"]["sampled"]["title"])

# Joints of one leg, in chain order from the pelvis down.
# (suffix, Table 7 lower deg, Table 7 upper deg, Table 8 max N m, Table 8 nominal N m)
LEG_JOINTS = tuple((j["name"], j["opt_lower_deg"], j["opt_upper_deg"], j["torque_max_nm"],
                    j["torque_nominal_nm"]) for j in P["joints"]["leg"])
# Child link of each joint, same order.
LEG_LINKS = tuple(j["child_link"] for j in P["joints"]["leg"])
HARDWARE_MARGIN_DEG = P["joints"]["hardware_margin_deg"]
VELOCITY_LIMIT = P["joints"]["velocity_limit_rad_s"]

_G = P["geometry"]
HIP_HALF_WIDTH = _G["hip_half_width_m"]
THIGH_RATIO = _G["thigh_ratio"]              # hip -> knee
SHANK_RATIO = _G["shank_ratio"]              # knee -> ankle
ANKLE_RATIO = _G["ankle_ratio"]              # ankle joint above the user's sole
SOLE_THICKNESS = _G["sole_thickness_m"]      # exo sole under the user's shoe
SHOULDER_HEIGHT_RATIO = _G["shoulder_height_ratio"]  # shoulder (acromion) height above the floor
SHOULDER_WIDTH_RATIO = _G["shoulder_width_ratio"]    # bi-acromial breadth
USER_HEEL_BEHIND_ANKLE = _G["user_heel_behind_ankle"]  # foot lengths
USER_FOOT_COM_DROP = _G["user_foot_com_drop"]          # of the ankle height
SOLE_LENGTH = P["sole"]["length_m"]
SOLE_WIDTH = P["sole"]["width_m"]
# The sole centre's place ahead of the ankle is derived, not chosen: under the nominal user's
# standing CoM (centred_sole_ahead; assets/README.md, "The feet").
SITTING_POINT = tuple(P["frames"]["sitting_point_m"])  # torso frame
IMU_POINT = tuple(P["frames"]["imu_m"])                # torso frame (back-frame centre)

# de Leva (1996), Table 4, male:
# (mass fraction, length m, CoM fraction from the origin endpoint,
#  r_sagittal, r_transverse, r_longitudinal as fractions of the length)
DELEVA_STATURE = P["de_leva"]["stature_m"]
DELEVA = {name: (s["mass_fraction"], s["length_m"], s["com_fraction"], s["r_sagittal"],
                 s["r_transverse"], s["r_longitudinal"])
          for name, s in P["de_leva"]["segments"].items()}

# Exoskeleton masses (kg), the same for every user.
EXO = P["exo"]
EXO_MASS = EXO["mass_kg"]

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


def _box(spec, centre):
    return solid_box(spec["mass_kg"], tuple(spec["box_m"]), centre, spec["material"])


def _cylinder(spec, centre):
    return solid_cyl(spec["mass_kg"], spec["radius_m"], spec["length_m"], spec["axis"], centre,
                     spec["material"])


def _mirrored(centre, side):
    """A centre given for the left leg, on the leg `side` (+1 left, -1 right)."""
    return (centre[0], side * centre[1], centre[2])


def exo_links(height, side, sole):
    """Solids of the exo links of one leg (side = +1 left, -1 right)."""
    g = geometry(height)
    lt, ls, ha = g["thigh"], g["shank"], g["ankle"]

    def beam(spec, length):
        """A box along the link's axis, from its joint down to the next joint."""
        dx, dy = spec["section_m"]
        return solid_box(spec["mass_kg"], (dx, dy, length), (0.0, 0.0, -0.5 * length),
                         spec["material"])

    def motor(spec, length):
        """A cylinder on the link's axis, `down_fraction` of the link's length below its joint."""
        return _cylinder(spec, (0.0, 0.0, -spec["down_fraction"] * length))

    bracket, hip_motor = EXO["hip_frontal_link"]["bracket"], EXO["hip_transverse_link"]["motor"]
    cross = EXO["ankle_link"]["cross"]
    plate, upright = EXO["foot"]["sole_plate"], EXO["foot"]["upright"]
    ux, uy = upright["section_m"]
    return {
        # bracket + transverse-hip motor, above the hip on the transverse axis
        "hip_frontal_link": [_box(bracket, _mirrored(bracket["centre_m"], side))],
        # bracket + sagittal-hip motor, outboard of the hip on the sagittal axis
        "hip_transverse_link": [_cylinder(hip_motor, _mirrored(hip_motor["centre_m"], side))],
        # adjustable thigh beam + knee actuator in the lower thigh
        "thigh": [beam(EXO["thigh"]["beam"], lt), motor(EXO["thigh"]["motor"], lt)],
        # adjustable shank beam + both ankle actuators high on the shank
        "shank": [beam(EXO["shank"]["beam"], ls), motor(EXO["shank"]["motor"], ls)],
        # small cross between the sagittal and Henke axes
        "ankle_link": [_box(cross, _mirrored(cross["centre_m"], side))],
        # sole plate with the force sensors + ankle upright
        "foot": [solid_box(plate["mass_kg"], (sole[0], sole[1], SOLE_THICKNESS),
                           (sole[2], 0.0, -ha + 0.5 * SOLE_THICKNESS), plate["material"]),
                 solid_box(upright["mass_kg"], (ux, uy, ha - SOLE_THICKNESS),
                           (0.0, 0.0, -0.5 * (ha - SOLE_THICKNESS)), upright["material"])],
    }


def torso_solids():
    """Back frame, battery, electronics (behind the user's back); pelvis frame + both
    frontal-hip motors."""
    return [_box(EXO["torso"][s], tuple(EXO["torso"][s]["centre_m"]))
            for s in ("back_unit", "pelvis_frame")]


def leg_axes(side):
    """Joint axes of one leg; the right leg is the left mirrored through y = 0
    (a mirror turns an axis a into -M a: x and z flip, y stays)."""
    axes = []
    for joint in P["joints"]["leg"]:
        spec = joint["axis_left"]
        if "xyz" in spec:
            axis = tuple(spec["xyz"])
        else:
            # in the foot's sagittal plane, the angle above its x axis, rising forward
            c = math.cos(math.radians(spec["sagittal_plane_deg"]))
            s = math.sin(math.radians(spec["sagittal_plane_deg"]))
            n = math.hypot(c, s)
            axis = (c / n, 0.0, s / n)
        axes.append(axis if side > 0 else (-axis[0], axis[1], -axis[2]))
    return axes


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
MATERIALS = tuple((m["name"], m["rgba"]) for m in P["materials"])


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
    rule = P["sole"]
    stem, _, mass, height = next(u for u in USERS if u[0] == rule["centre_under_user"])
    ahead = 0.0
    for _ in range(int(rule["centre_iterations"])):
        _, com, _ = standing_summary(build(stem, mass, height, (length, width, ahead)))
        ahead = com[0]
    return round(ahead, int(rule["centre_decimals"]))


SOLE = (SOLE_LENGTH, SOLE_WIDTH, centred_sole_ahead(SOLE_LENGTH, SOLE_WIDTH))


def urdf_text(stem, title, mass, height, sole=None):
    """The URDF of one user (its model named `stem`, its header naming `title`)."""
    model = build(stem, mass, height, sole or SOLE)
    return write_urdf(model, f"Atalante-class exo + {title} ({mass:g} kg, {height:g} m)")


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
        files.append((out_dir / f"{stem}.urdf", urdf_text(stem, title, mass, height, sole)))
        summary.append((stem, mass, height) + standing_summary(build(stem, mass, height, sole)))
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
    parser.add_argument("--user", nargs=2, type=float, metavar=("MASS", "HEIGHT"),
                        help="print the URDF of one sampled user (kg, m) instead of writing files")
    args = parser.parse_args(argv)
    sole = (args.sole_length, args.sole_width, args.sole_ahead)
    if args.user is not None:
        mass, height = args.user
        users = P["users"]
        for what, value, (lo, hi) in (("MASS", mass, users["plausible_mass_kg"]),
                                      ("HEIGHT", height, users["plausible_height_m"])):
            if not lo <= value <= hi:
                parser.error(f"--user {what} {value:g}: outside the plausible {lo:g}-{hi:g} "
                             "(model_parameters.json, users)")
        sys.stdout.write(urdf_text(*SAMPLED_USER, mass, height, sole))
        return 0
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
