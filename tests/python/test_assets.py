"""Checks of the generated exo + user models (assets/urdf/).

Standard library + pytest only. The paper's numbers (Tables 1, 7, 8) are
written out here again on purpose, so a typo in the generator is caught
rather than copied.
"""

from __future__ import annotations

import importlib.util
import json
import math
import pathlib
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
ASSETS = REPO / "assets"
URDF_DIR = ASSETS / "urdf"

EXO_MASS = 74.4
# Table 1: stem -> (user mass kg, height m)
USERS = {
    "exo_user1": (54.0, 1.62),
    "exo_user2": (68.0, 1.80),
    "exo_nominal": (73.0, 1.73),
    "exo_user3": (90.0, 1.80),
}
GENERATED = sorted([f"{s}.urdf" for s in USERS] + ["limits.json"])

# Table 7 (deg) and Table 8 (N m: max, nominal), per joint type.
TABLE7 = {
    "ankle_henke": (-12.3, 12.3),
    "ankle_sagittal": (-10.3, 3.3),
    "knee": (5.9, 104.1),
    "hip_sagittal": (-109.1, 9.1),
    "hip_transverse": (-4.1, 14.1),
    "hip_frontal": (-4.1, 11.1),
}
TABLE8 = {
    "ankle_henke": (90.0, 82.0),
    "ankle_sagittal": (192.0, 184.0),
    "knee": (219.0, 124.0),
    "hip_sagittal": (219.0, 124.0),
    "hip_transverse": (180.0, 124.0),
    "hip_frontal": (350.0, 198.0),
}
LEG = ["hip_frontal", "hip_transverse", "hip_sagittal", "knee", "ankle_sagittal",
       "ankle_henke"]
ACTUATED = [f"{side}_{j}" for side in ("l", "r") for j in LEG]
LEG_LINKS = ["hip_frontal_link", "hip_transverse_link", "thigh", "shank", "ankle_link",
             "foot"]
FRAMES = (["sitting_point", "torso_top", "imu"]
          + [f"{s}_sole{c}" for s in ("l", "r") for c in ("", "_fl", "_fr", "_rl", "_rr")])

C38, S38 = math.cos(math.radians(38.0)), math.sin(math.radians(38.0))
AXES = {
    "l_hip_frontal": (1, 0, 0), "l_hip_transverse": (0, 0, 1), "l_hip_sagittal": (0, 1, 0),
    "l_knee": (0, 1, 0), "l_ankle_sagittal": (0, 1, 0), "l_ankle_henke": (C38, 0, S38),
    "r_hip_frontal": (-1, 0, 0), "r_hip_transverse": (0, 0, -1), "r_hip_sagittal": (0, 1, 0),
    "r_knee": (0, 1, 0), "r_ankle_sagittal": (0, 1, 0), "r_ankle_henke": (-C38, 0, -S38),
}


# --------------------------------------------------------------------------
# parsing helpers
# --------------------------------------------------------------------------
def floats(text):
    return tuple(float(t) for t in text.split())


class Urdf:
    def __init__(self, path):
        self.root = ET.parse(path).getroot()
        self.links = {}
        for link in self.root.findall("link"):
            self.links[link.get("name")] = link
        self.joints = self.root.findall("joint")
        self.parent_joint = {j.find("child").get("link"): j for j in self.joints}

    def inertial(self, name):
        el = self.links[name].find("inertial")
        if el is None:
            return None
        mass = float(el.find("mass").get("value"))
        origin = el.find("origin")
        com = floats(origin.get("xyz")) if origin is not None else (0.0, 0.0, 0.0)
        if origin is not None and origin.get("rpy") is not None:
            assert floats(origin.get("rpy")) == (0.0, 0.0, 0.0)
        i = el.find("inertia")
        g = {k: float(i.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        inertia = ((g["ixx"], g["ixy"], g["ixz"]),
                   (g["ixy"], g["iyy"], g["iyz"]),
                   (g["ixz"], g["iyz"], g["izz"]))
        return mass, com, inertia

    def origin_at_zero(self, link):
        """Position of a link frame in the torso frame at q = 0 (no rpy anywhere)."""
        pos = (0.0, 0.0, 0.0)
        while link in self.parent_joint:
            j = self.parent_joint[link]
            o = j.find("origin")
            assert floats(o.get("rpy")) == (0.0, 0.0, 0.0)
            xyz = floats(o.get("xyz"))
            pos = tuple(a + b for a, b in zip(pos, xyz))
            link = j.find("parent").get("link")
        assert link == "torso"
        return pos

    def com_at_zero(self):
        total, first = 0.0, [0.0, 0.0, 0.0]
        for name in self.links:
            ine = self.inertial(name)
            if ine is None:
                continue
            mass, com, _ = ine
            o = self.origin_at_zero(name)
            total += mass
            for k in range(3):
                first[k] += mass * (o[k] + com[k])
        return total, tuple(f / total for f in first)


def sym_eigenvalues(a):
    """Eigenvalues of a symmetric 3x3 matrix (trigonometric closed form)."""
    p1 = a[0][1] ** 2 + a[0][2] ** 2 + a[1][2] ** 2
    tr = a[0][0] + a[1][1] + a[2][2]
    if p1 == 0.0:
        return sorted([a[0][0], a[1][1], a[2][2]])
    q = tr / 3.0
    p2 = sum((a[i][i] - q) ** 2 for i in range(3)) + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    b = [[(a[i][j] - (q if i == j else 0.0)) / p for j in range(3)] for i in range(3)]
    det_b = (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
             - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
             + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]))
    r = max(-1.0, min(1.0, det_b / 2.0))
    phi = math.acos(r) / 3.0
    e1 = q + 2.0 * p * math.cos(phi)
    e3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return sorted([e1, 3.0 * q - e1 - e3, e3])


@pytest.fixture(scope="module", params=sorted(USERS))
def model(request):
    return request.param, Urdf(URDF_DIR / f"{request.param}.urdf")


# --------------------------------------------------------------------------
# (a) the committed files are what the generator writes
# --------------------------------------------------------------------------
def _generator():
    spec = importlib.util.spec_from_file_location("generate", ASSETS / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_regeneration_matches_the_committed_files(tmp_path):
    """Text identical, numbers within the generator's NUMBER_RTOL: libm's cos, sin and pow
    and the 12-digit rounding may move a last digit on another CPU, nothing more."""
    gen = _generator()
    subprocess.run([sys.executable, str(ASSETS / "generate.py"), "--out", str(tmp_path)],
                   check=True, capture_output=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == GENERATED
    for name in GENERATED:
        fresh, committed = (tmp_path / name).read_text(), (URDF_DIR / name).read_text()
        assert gen.text_differences(committed, fresh) == [], name


def test_regeneration_in_place_keeps_files_within_tolerance(tmp_path):
    """A file that differs from a fresh build only in a last digit stays as it is (no commit
    forced, the motion files' URDF hash stays valid) and the generator says so; a real
    change is rewritten."""
    gen = _generator()
    gen.generate(tmp_path)
    nominal = tmp_path / "exo_nominal.urdf"
    text = nominal.read_text()
    mass = re.search(r'<mass value="([0-9.]+)"/>', text).group(1)
    last_digit = repr(float(mass) * (1 + 5e-12))
    assert last_digit != mass
    nudged = text.replace(f'"{mass}"', f'"{last_digit}"', 1)
    nominal.write_text(nudged)
    limits = tmp_path / "limits.json"
    limits.write_text(limits.read_text().replace('"format_version": 1', '"format_version": 2'))
    what = {path.name: w for path, w in gen.generate(tmp_path)[0]}
    assert what == {"exo_user1.urdf": "unchanged", "exo_user2.urdf": "unchanged",
                    "exo_nominal.urdf": "kept", "exo_user3.urdf": "unchanged", "limits.json": "wrote"}
    assert nominal.read_text() == nudged
    assert '"format_version": 1' in limits.read_text()
    out = subprocess.run([sys.executable, str(ASSETS / "generate.py"), "--out", str(tmp_path)],
                         check=True, capture_output=True, text=True).stdout
    assert "kept exo_nominal.urdf (differs from a fresh build only within 1e-11" in out


def test_a_variant_sole_moves_the_sole_frames_and_never_overwrites_the_models(tmp_path):
    """`--sole-length/-width/-ahead` (the feet's sensitivity study, assets/README.md) write a
    variant model elsewhere; into assets/urdf/ they are refused."""
    out = tmp_path / "variant"
    subprocess.run([sys.executable, str(ASSETS / "generate.py"), "--sole-length", "0.3", "--sole-ahead", "-0.02",
                    "--out", str(out)], check=True, capture_output=True)
    base, variant = Urdf(URDF_DIR / "exo_nominal.urdf"), Urdf(out / "exo_nominal.urdf")
    sole, front_left = variant.origin_at_zero("l_sole"), variant.origin_at_zero("l_sole_fl")
    base_ahead = json.loads((URDF_DIR / "limits.json").read_text())["sole"]["centre_ahead_of_ankle_m"]
    assert sole[0] - base.origin_at_zero("l_sole")[0] == pytest.approx(-0.02 - base_ahead)
    assert front_left[0] - sole[0] == pytest.approx(0.15) and front_left[1] - sole[1] == pytest.approx(0.065)
    assert variant.origin_at_zero("l_foot") == base.origin_at_zero("l_foot")  # the ankle stays
    limits = json.loads((out / "limits.json").read_text())["sole"]
    assert (limits["length_m"], limits["centre_ahead_of_ankle_m"]) == (0.3, -0.02)
    refused = subprocess.run([sys.executable, str(ASSETS / "generate.py"), "--sole-ahead", "0.0"],
                             capture_output=True, text=True)
    assert refused.returncode == 2 and "needs --out" in refused.stderr
    bad = subprocess.run([sys.executable, str(ASSETS / "generate.py"), "--sole-ahead", "0.2", "--out", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "the ankle not above the sole" in bad.stderr


def test_text_differences_are_numeric_within_tolerance_only():
    gen = _generator()
    assert gen.text_differences('<a x="1.5 -2"/>', '<a x="1.50000000000001 -2.0"/>') == []
    assert gen.text_differences('<a x="0"/>', '<a x="1e-17"/>') == []
    assert gen.text_differences('<a x="1.5"/>', '<a x="1.5000001"/>') == [(1, '<a x="1.5"/>', '<a x="1.5000001"/>')]
    assert gen.text_differences('<a x="1.5"/>', '<b x="1.5"/>') != []
    assert gen.text_differences("a\nb", "a") == [(2, "b", "")]


def test_files_have_no_machine_paths():
    absolute = re.compile(r'(^|["\s=(])/[A-Za-z]')
    for name in GENERATED:
        text = (URDF_DIR / name).read_text(encoding="ascii")
        assert not absolute.search(text), name
        assert "file:" not in text and "package:" not in text, name


# --------------------------------------------------------------------------
# (b) model content
# --------------------------------------------------------------------------
def test_total_mass(model):
    stem, urdf = model
    total = sum(urdf.inertial(n)[0] for n in urdf.links if urdf.inertial(n) is not None)
    assert abs(total - (EXO_MASS + USERS[stem][0])) < 1e-9
    if stem == "exo_nominal":
        assert abs(total - 147.4) < 1e-9


def test_exo_mass_is_user_independent(model):
    _, urdf = model
    exo = sum(urdf.inertial(n)[0] for n in urdf.links
              if urdf.inertial(n) is not None and not n.startswith("user_"))
    assert abs(exo - EXO_MASS) < 1e-9


def test_inertias_physical(model):
    _, urdf = model
    for name in urdf.links:
        ine = urdf.inertial(name)
        if ine is None:
            continue
        mass, _, inertia = ine
        assert mass > 0.0, name
        for i in range(3):
            for j in range(3):
                assert inertia[i][j] == inertia[j][i]
        e = sym_eigenvalues(inertia)
        assert e[0] > 0.0, (name, e)
        scale = max(e)
        assert e[0] + e[1] >= e[2] - 1e-12 * scale, (name, e)
        # same condition in the file's own axes (necessary, any frame)
        d = (inertia[0][0], inertia[1][1], inertia[2][2])
        for k in range(3):
            assert d[k] <= d[(k + 1) % 3] + d[(k + 2) % 3] + 1e-12 * scale, name


def test_joint_names_order_and_tree(model):
    _, urdf = model
    assert urdf.root.find("link").get("name") == "torso"
    revolute = [j.get("name") for j in urdf.joints if j.get("type") == "revolute"]
    assert revolute == ACTUATED
    assert all(j.get("type") in ("revolute", "fixed") for j in urdf.joints)
    # a tree rooted at torso: every other link has exactly one parent joint
    children = [j.find("child").get("link") for j in urdf.joints]
    assert sorted(children) == sorted(n for n in urdf.links if n != "torso")
    assert len(set(j.get("name") for j in urdf.joints)) == len(urdf.joints)
    # each leg is the chain torso -> ... -> foot, in the stated order
    for side in ("l", "r"):
        parent = "torso"
        for joint, link in zip(LEG, LEG_LINKS):
            j = next(x for x in urdf.joints if x.get("name") == f"{side}_{joint}")
            assert j.find("parent").get("link") == parent
            assert j.find("child").get("link") == f"{side}_{link}"
            parent = f"{side}_{link}"


def test_axes(model):
    _, urdf = model
    for j in urdf.joints:
        if j.get("type") != "revolute":
            assert j.find("axis") is None
            continue
        axis = floats(j.find("axis").get("xyz"))
        assert abs(math.sqrt(sum(a * a for a in axis)) - 1.0) < 1e-15
        expect = AXES[j.get("name")]
        assert all(abs(a - b) < 1e-15 for a, b in zip(axis, expect)), j.get("name")


def test_limits_contain_table7_and_effort_is_table8_max(model):
    _, urdf = model
    for j in urdf.joints:
        if j.get("type") != "revolute":
            assert j.find("limit") is None
            continue
        kind = j.get("name")[2:]
        lim = j.find("limit")
        lo, hi = float(lim.get("lower")), float(lim.get("upper"))
        t_lo, t_hi = (math.radians(v) for v in TABLE7[kind])
        assert lo < t_lo and hi > t_hi, j.get("name")
        assert lo <= 0.0 <= hi  # the q = 0 stance is reachable
        assert float(lim.get("effort")) == TABLE8[kind][0]
        assert float(lim.get("velocity")) > 0.0


def test_user_segments_and_frames(model):
    _, urdf = model
    users = [n for n in urdf.links if n.startswith("user_")]
    assert len(users) == 14
    for n in users:
        assert urdf.inertial(n) is not None
        assert urdf.parent_joint[n].get("type") == "fixed"
    for f in FRAMES:
        assert f in urdf.links, f
        assert urdf.links[f].find("inertial") is None
        assert urdf.parent_joint[f].get("type") == "fixed"
    for n in ("torso",) + tuple(f"{s}_{k}" for s in "lr" for k in LEG_LINKS):
        assert urdf.inertial(n) is not None and urdf.links[n].find("visual") is not None


def test_standing_geometry(model):
    stem, urdf = model
    mass, height = USERS[stem]
    ground = urdf.origin_at_zero("l_sole")[2]
    # soles level with each other and with their corners, legs vertical at q = 0
    for s in "lr":
        sole = urdf.origin_at_zero(f"{s}_sole")
        hip = urdf.origin_at_zero(f"{s}_hip_frontal_link")
        ankle = urdf.origin_at_zero(f"{s}_ankle_link")
        assert abs(sole[2] - ground) < 1e-12
        assert abs(hip[0] - ankle[0]) < 1e-12 and abs(hip[1] - ankle[1]) < 1e-12
        corners = [urdf.origin_at_zero(f"{s}_sole_{c}") for c in ("fl", "fr", "rl", "rr")]
        assert all(abs(c[2] - ground) < 1e-12 for c in corners)
        fl, fr, rl, rr = corners
        assert fl[0] > rl[0] and fl[1] > fr[1] and rl[1] > rr[1]
        assert abs((fl[0] - rl[0]) - 0.26) < 1e-12 and abs((fl[1] - fr[1]) - 0.13) < 1e-12
    # pelvis height: ankle (0.039 H + 0.03) + shank 0.246 H + thigh 0.245 H
    assert abs(-ground - (0.53 * height + 0.03)) < 1e-9
    # feet distance inside Table 10's 0.32-0.5 m
    width = urdf.origin_at_zero("l_sole")[1] - urdf.origin_at_zero("r_sole")[1]
    assert 0.32 <= width <= 0.5
    # the standing CoM is above the support polygon of the two soles, mid-body
    total, com = urdf.com_at_zero()
    rl = urdf.origin_at_zero("l_sole_rl")
    fr = urdf.origin_at_zero("r_sole_fr")
    assert rl[0] < com[0] < fr[0]
    assert abs(com[1]) < 1e-12
    assert 0.45 * height < com[2] - ground < 0.6 * height
    # the sitting point is below and behind the hips, the torso top above them
    sp = urdf.origin_at_zero("sitting_point")
    assert sp[0] < 0.0 and sp[2] < 0.0
    assert urdf.origin_at_zero("torso_top")[2] > 0.4


def test_left_right_mirror(model):
    _, urdf = model
    flip = (1.0, -1.0, 1.0)
    for name in urdf.links:
        if not (name.startswith("l_") or name.startswith("user_l_")):
            continue
        other = name.replace("l_", "r_", 1) if name.startswith("l_") else \
            name.replace("user_l_", "user_r_", 1)
        # a mirrored front-left corner is the other sole's front-right one
        corner = {"_fl": "_fr", "_fr": "_fl", "_rl": "_rr", "_rr": "_rl"}
        if other[-3:] in corner and "_sole_" in other:
            other = other[:-3] + corner[other[-3:]]
        pa = urdf.origin_at_zero(name)
        pb = urdf.origin_at_zero(other)
        assert all(abs(a * f - b) < 1e-12 for a, b, f in zip(pa, pb, flip)), name
        ia, ib = urdf.inertial(name), urdf.inertial(other)
        assert (ia is None) == (ib is None)
        if ia is None:
            continue
        assert ia[0] == ib[0]
        assert all(abs(a * f - b) < 1e-12 for a, b, f in zip(ia[1], ib[1], flip))
        for i in range(3):
            for j in range(3):
                assert abs(ia[2][i][j] * flip[i] * flip[j] - ib[2][i][j]) < 1e-12


def test_limits_json():
    text = (URDF_DIR / "limits.json").read_text(encoding="ascii")
    doc = json.loads(text)
    assert json.dumps(doc, sort_keys=True, indent=2) + "\n" == text
    assert doc["joint_order"] == ACTUATED
    assert sorted(doc["joints"]) == sorted(ACTUATED)
    nominal = Urdf(URDF_DIR / "exo_nominal.urdf")
    for name, entry in doc["joints"].items():
        kind = name[2:]
        assert (entry["opt_lower_deg"], entry["opt_upper_deg"]) == TABLE7[kind]
        assert entry["opt_lower_rad"] == math.radians(TABLE7[kind][0])
        assert entry["opt_upper_rad"] == math.radians(TABLE7[kind][1])
        assert (entry["torque_max_nm"], entry["torque_nominal_nm"]) == TABLE8[kind]
        assert entry["source"]
        lim = next(j for j in nominal.joints if j.get("name") == name).find("limit")
        assert float(lim.get("lower")) == entry["hw_lower_rad"]
        assert float(lim.get("upper")) == entry["hw_upper_rad"]
        assert entry["hw_lower_rad"] == math.radians(entry["hw_lower_deg"])
        assert float(lim.get("velocity")) == entry["velocity_rad_s"]
    sole = doc["sole"]
    assert (sole["length_m"], sole["width_m"]) == (0.26, 0.13)
    assert sole["source"]
