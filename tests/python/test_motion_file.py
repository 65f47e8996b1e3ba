"""The MCAP motion files (trajectories/exo_traj/motion_file.py): round trip, and every defect
the reader must name (channel, message index, field)."""

import copy
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.writer import CompressionType, Writer

import exo

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from exo_traj import motion_file as mf  # noqa: E402
from motion_example import FIXTURE, MODEL, example_motion, fixture_differences  # noqa: E402

SIT, STAND = mf.knot_topic("sitting"), mf.knot_topic("standing")


def assert_same(a, b, path="motion"):
    """Equal, recursively; arrays exactly (JSON keeps every float)."""
    if isinstance(b, dict):
        assert isinstance(a, dict), path
        for k in b:
            assert k in a, f"{path}.{k} missing"
            assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(b, np.ndarray) or (isinstance(b, list) and b and isinstance(b[0], (list, float, int))):
        np.testing.assert_array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), err_msg=path)
    elif isinstance(b, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


@pytest.fixture
def motion():
    return example_motion()


@pytest.fixture
def good_file(tmp_path, motion):
    path = tmp_path / "good.mcap"
    mf.write_motion(path, motion)
    return path


# -- round trip ---------------------------------------------------------------------------
def test_round_trip(good_file, motion):
    back = mf.read_motion(good_file, urdf=MODEL)
    assert_same(back, motion)
    assert back["q_names"] == list(exo.JOINT_ORDER)
    assert back["feedforward_interpolation"] == "piecewise linear in t between knots"
    assert [d["index"] for d in back["domains"]] == [0, 1]
    assert [d["zmp_polygon"] for d in back["domains"]] == ["sp_both_opt", "sp_feet_opt"]
    assert back["chair_force_rate_n_s"] == 1156.6
    assert back["final_com_polygon"] == "sp_feet_ss"
    assert set(back["support_polygons"]) == set(mf.POLYGONS)
    np.testing.assert_array_equal(back["support_polygons"]["sp_feet_ss"][0], [-0.09, -0.185])


def test_writer_is_deterministic(tmp_path, motion):
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    mf.write_motion(a, motion)
    mf.write_motion(b, copy.deepcopy(motion))
    assert a.read_bytes() == b.read_bytes()


def test_channels_schemas_and_log_times(good_file):
    """Foxglove's view: JSON messages, a jsonschema per channel, knots at their time."""
    schemas, channels, messages = mf._read_records(good_file)
    topics = {c.topic: c for c in channels.values()}
    assert set(topics) == {
        "/motion/meta",
        *(f"/motion/{d}/{c}" for d in ("sitting", "standing") for c in ("knot", "virtual_constraints", "bezier")),
    }
    for c in topics.values():
        assert c.message_encoding == "json"
        s = schemas[c.schema_id]
        assert s.encoding == "jsonschema"
        assert json.loads(s.data)["type"] == "object"
    knots = [m for m in messages if channels[m.channel_id].topic == STAND]
    assert [m.log_time for m in knots] == [round((1.2 + 2.0 * k / 4) * 1e9) for k in range(5)]


def test_fixture_of_the_rust_test_is_current(tmp_path):
    """crates/exo-control/tests/data/example_motion.mcap is what the writer makes of the
    example motion, up to the last digits another CPU computes differently (motion_example.
    RTOL; if not: `.venv/bin/python tests/python/motion_example.py`)."""
    fresh = tmp_path / "fresh.mcap"
    mf.write_motion(fresh, example_motion())
    assert fixture_differences(FIXTURE, fresh) == [], "regenerate: .venv/bin/python tests/python/motion_example.py"
    assert FIXTURE.stat().st_size < 200_000


def test_fixture_comparison_sees_a_real_change_and_not_a_last_digit(tmp_path):
    motion = example_motion()
    base = tmp_path / "base.mcap"
    mf.write_motion(base, motion)
    knots = motion["domains"][0]["knots"]
    ulps = copy.deepcopy(motion)
    ulps["domains"][0]["knots"]["zeta_torso"] = knots["zeta_torso"] * (1 + 4e-16)
    changed = copy.deepcopy(motion)
    changed["domains"][0]["knots"]["u"] = knots["u"] + 1e-4 * (np.arange(knots["u"].shape[1]) == 1)
    for name, m in (("ulps", ulps), ("changed", changed)):
        mf.write_motion(tmp_path / f"{name}.mcap", m)
    assert fixture_differences(base, tmp_path / "ulps.mcap") == []
    found = fixture_differences(base, tmp_path / "changed.mcap")
    # The 12 torques of knot 1, all in that knot's message.
    assert len(found) == 12 and len({d.split(".")[0] for d in found}) == 1, found
    assert all(".u[" in d for d in found), found


def test_knot_fields_on_the_nominal_model():
    """zeta_torso is R^T zeta; the ZMP of vertical sole forces lies between the soles, in
    proportion; the CoM is exo's."""
    model = exo.Model.from_urdf(str(ROOT / "assets" / "urdf" / "exo_nominal.urdf"))
    q = np.zeros((18, 1))
    q[2, 0], q[4, 0] = 1.0, 0.2
    zeta = np.array([[0.0], [0.0], [0.0]])
    wrench = np.zeros((12, 1))
    wrench[2, 0], wrench[8, 0] = 300.0, 100.0  # right foot Fz, left foot Fz
    out = mf.knot_fields(model, q, zeta, wrench, ["right_foot", "left_foot"])
    r = model.frame_placement(q[:, 0], "r_sole")[:3, 3]
    l_ = model.frame_placement(q[:, 0], "l_sole")[:3, 3]
    np.testing.assert_allclose(out["zmp"][:, 0], (0.75 * r + 0.25 * l_)[:2], atol=1e-12)
    np.testing.assert_allclose(out["com"][:, 0], model.com(q[:, 0]), atol=0)
    z = np.array([[30.0], [0.0], [40.0]])
    t = mf.knot_fields(model, q, z, wrench, ["right_foot", "left_foot"])["zeta_torso"][:, 0]
    c, s = np.cos(0.2), np.sin(0.2)
    np.testing.assert_allclose(t, [c * 30 - s * 40, 0, s * 30 + c * 40], atol=1e-12)


# -- the writer refuses a bad motion -------------------------------------------------------
def test_writer_rejects_wrong_shape(tmp_path, motion):
    motion["domains"][0]["knots"]["q"] = motion["domains"][0]["knots"]["q"][:17]
    with pytest.raises(mf.MotionFileError) as e:
        mf.write_motion(tmp_path / "x.mcap", motion)
    assert (e.value.channel, e.value.index, e.value.field) == (SIT, 0, "q")
    assert "expected 18 values, found 17" in str(e.value)
    assert not (tmp_path / "x.mcap").exists()


def test_writer_rejects_nan(tmp_path, motion):
    motion["domains"][1]["knots"]["u"][3, 2] = np.nan
    with pytest.raises(mf.MotionFileError) as e:
        mf.write_motion(tmp_path / "x.mcap", motion)
    assert (e.value.channel, e.value.index, e.value.field) == (STAND, 2, "u[3]")


def test_writer_rejects_a_missing_key(tmp_path, motion):
    del motion["domains"][1]["bezier"]["fit_error"]
    with pytest.raises(mf.MotionFileError, match=r"domains\[1\]\.bezier\.fit_error: missing"):
        mf.write_motion(tmp_path / "x.mcap", motion)
    del motion["domains"][0]["zmp_polygon"]
    with pytest.raises(mf.MotionFileError, match=r"domains\[0\]\.zmp_polygon: missing"):
        mf.write_motion(tmp_path / "x.mcap", motion)


@pytest.mark.parametrize("value", ["sp_both", "sp_hands", 3])
def test_writer_rejects_an_unknown_zmp_polygon(tmp_path, motion, value):
    """Only the optimisation's shrunk polygons are ZMP constraints (sp_both_opt, sp_feet_opt)."""
    motion["domains"][1]["zmp_polygon"] = value
    with pytest.raises(mf.MotionFileError) as e:
        mf.write_motion(tmp_path / "x.mcap", motion)
    assert (e.value.channel, e.value.index, e.value.field) == ("/motion/meta", 0, "domains[1].zmp_polygon")
    assert not (tmp_path / "x.mcap").exists()


@pytest.mark.parametrize(
    "key, value, problem",
    [
        ("chair_force_rate_n_s", None, "missing"),
        ("chair_force_rate_n_s", "fast", "expected a number, found str"),
        ("chair_force_rate_n_s", True, "expected a number, found bool"),
        ("chair_force_rate_n_s", 0.0, "must be > 0, found 0.0"),
        ("chair_force_rate_n_s", -889.8, "must be > 0"),
        ("chair_force_rate_n_s", float("inf"), "not finite"),
        ("final_com_polygon", None, "missing"),
        ("final_com_polygon", 4, "expected a string, found int"),
        ("final_com_polygon", "sp_between_feet", "unknown support polygon 'sp_between_feet'"),
        ("final_com_polygon", "", "empty"),
    ],
)
def test_writer_rejects_bad_meta_fields(tmp_path, motion, key, value, problem):
    """The chair-force rate is a number > 0; final_com_polygon names a support polygon."""
    if value is None:
        del motion[key]
    else:
        motion[key] = value
    with pytest.raises(mf.MotionFileError) as e:
        mf.write_motion(tmp_path / "x.mcap", motion)
    assert e.value.field == key, str(e.value)
    assert problem in e.value.problem, str(e.value)
    assert not (tmp_path / "x.mcap").exists()


@pytest.mark.parametrize("polygon", mf.POLYGONS)
def test_final_com_polygon_may_be_any_support_polygon(tmp_path, motion, polygon):
    motion["final_com_polygon"] = polygon
    mf.write_motion(tmp_path / "x.mcap", motion)
    assert mf.read_motion(tmp_path / "x.mcap")["final_com_polygon"] == polygon


def test_writer_rejects_a_bad_sp_feet_ss(tmp_path, motion):
    """sp_feet_ss is checked like the other polygons: present, convex, counter-clockwise."""
    motion["support_polygons"]["sp_feet_ss"] = motion["support_polygons"]["sp_feet_ss"][::-1]
    with pytest.raises(mf.MotionFileError) as e:
        mf.write_motion(tmp_path / "x.mcap", motion)
    assert e.value.field.startswith("support_polygons.sp_feet_ss"), str(e.value)
    assert "counter-clockwise" in e.value.problem
    del motion["support_polygons"]["sp_feet_ss"]
    with pytest.raises(mf.MotionFileError, match=r"support_polygons\.sp_feet_ss: missing"):
        mf.write_motion(tmp_path / "x.mcap", motion)


# -- the reader names each defect ----------------------------------------------------------
def write_raw(path, messages, schema_names=None, message_encoding="json", extra_channels=()):
    """Write topic -> messages with the mcap library directly (no validation; NaN as
    Python's json writes it)."""
    with open(path, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        w.start()
        ids = {}
        for topic, msgs in list(messages.items()) + list(extra_channels):
            name = (schema_names or {}).get(topic, mf._schema_of(topic))
            if name not in ids:
                ids[name] = w.register_schema(name, "jsonschema", b"{}")
            cid = w.register_channel(topic, message_encoding, ids[name])
            for seq, m in enumerate(msgs):
                ns = mf._log_time(messages, topic, m) if topic in messages and "/motion/meta" in messages else 0
                w.add_message(cid, log_time=ns, data=json.dumps(m).encode(), publish_time=ns, sequence=seq)
        w.finish()


def good_messages(motion):
    return mf._messages("x", motion)


def read_error(path, **kw):
    with pytest.raises(mf.MotionFileError) as e:
        mf.read_motion(path, **kw)
    return e.value


def test_not_an_mcap_file(tmp_path):
    p = tmp_path / "x.mcap"
    p.write_text("this is not an MCAP file, it is a text file long enough\n")
    e = read_error(p)
    assert "not an MCAP file" in e.problem and e.channel is None
    p.write_bytes(b"")
    assert "not an MCAP file" in read_error(p).problem


@pytest.mark.parametrize("cut", [0.3, 0.6, 0.9, -20, -3])
def test_truncated_file(tmp_path, good_file, cut):
    data = good_file.read_bytes()
    n = int(len(data) * cut) if cut > 0 else len(data) + cut
    p = tmp_path / "cut.mcap"
    p.write_bytes(data[:n])
    assert read_error(p).problem.startswith("truncated MCAP file")


def test_corrupt_chunk(tmp_path, good_file):
    data = bytearray(good_file.read_bytes())
    i = data.index(b"\x28\xb5\x2f\xfd")  # the zstd frame of the first chunk
    data[i + 40] ^= 0xFF
    p = tmp_path / "bad.mcap"
    p.write_bytes(bytes(data))
    assert read_error(p).problem.startswith("corrupt MCAP file")


def set_in(obj, path, value):
    for k in path[:-1]:
        obj = obj[k]
    obj[path[-1]] = value


# (what, topic, message index, path in the message, new value; expected channel, index, field, text)
FIELD_CASES = [
    ("q length", SIT, 2, ["q"], [0.0] * 17, SIT, 2, "q", "expected 18 values, found 17"),
    ("u length", STAND, 0, ["u"], [0.0] * 13, STAND, 0, "u", "expected 12 values, found 13"),
    ("wrench length", SIT, 1, ["wrench"], [1.0] * 12, SIT, 1, "wrench", "expected 15 values, found 12"),
    ("nan", SIT, 1, ["qdot", 5], float("nan"), SIT, 1, "qdot[5]", "not finite"),
    ("inf", STAND, 3, ["com", 2], float("inf"), STAND, 3, "com[2]", "not finite"),
    ("meta inf", "/motion/meta", 0, ["user", "mass_kg"], float("inf"), "/motion/meta", 0, "user.mass_kg", "not finite"),
    ("joint names", "/motion/meta", 0, ["q_names", 7], "l_hip_pitch", "/motion/meta", 0, "q_names[7]", "exo.JOINT_ORDER"),
    ("format version", "/motion/meta", 0, ["format_version"], 2, "/motion/meta", 0, "format_version", "version 1"),
    ("guard", "/motion/meta", 0, ["domains", 0, "guard"], "sometime", "/motion/meta", 0, "domains[0].guard", "unknown guard"),
    ("last guard", "/motion/meta", 0, ["domains", 1, "guard"], "chair_fz_zero", "/motion/meta", 0, "domains[1].guard", "'end'"),
    ("contact", "/motion/meta", 0, ["domains", 1, "contacts", 1], "hand", "/motion/meta", 0, "domains[1].contacts[1]", "unknown contact"),
    ("zmp polygon", "/motion/meta", 0, ["domains", 1, "zmp_polygon"], "sp_feet", "/motion/meta", 0, "domains[1].zmp_polygon", "unknown ZMP polygon"),
    ("zmp polygon type", "/motion/meta", 0, ["domains", 0, "zmp_polygon"], 1, "/motion/meta", 0, "domains[0].zmp_polygon", "expected a string"),
    ("missing zmp polygon", "/motion/meta", 0, ["domains", 0, "zmp_polygon"], None, "/motion/meta", 0, "domains[0].zmp_polygon", "missing"),
    ("t_start", "/motion/meta", 0, ["domains", 1, "t_start"], 1.3, "/motion/meta", 0, "domains[1].t_start", "previous domain"),
    ("absolute urdf", "/motion/meta", 0, ["urdf", "file"], "/home/me/x.urdf", "/motion/meta", 0, "urdf.file", "relative"),
    ("polygon order", "/motion/meta", 0, ["support_polygons", "sp_feet"], [[0, 0], [0, 1], [1, 1], [1, 0]], "/motion/meta", 0, "support_polygons.sp_feet[1]", "counter-clockwise"),
    ("sp_feet_ss order", "/motion/meta", 0, ["support_polygons", "sp_feet_ss"], [[0, 0], [0, 1], [1, 1], [1, 0]], "/motion/meta", 0, "support_polygons.sp_feet_ss[1]", "counter-clockwise"),
    ("sp_feet_ss vertices", "/motion/meta", 0, ["support_polygons", "sp_feet_ss"], [[0, 0], [1, 0]], "/motion/meta", 0, "support_polygons.sp_feet_ss", "at least 3 vertices"),
    ("missing sp_feet_ss", "/motion/meta", 0, ["support_polygons", "sp_feet_ss"], None, "/motion/meta", 0, "support_polygons.sp_feet_ss", "missing"),
    ("missing chair rate", "/motion/meta", 0, ["chair_force_rate_n_s"], None, "/motion/meta", 0, "chair_force_rate_n_s", "missing"),
    ("chair rate type", "/motion/meta", 0, ["chair_force_rate_n_s"], "1156.6", "/motion/meta", 0, "chair_force_rate_n_s", "expected a number, found str"),
    ("chair rate zero", "/motion/meta", 0, ["chair_force_rate_n_s"], 0, "/motion/meta", 0, "chair_force_rate_n_s", "must be > 0"),
    ("chair rate negative", "/motion/meta", 0, ["chair_force_rate_n_s"], -1156.6, "/motion/meta", 0, "chair_force_rate_n_s", "must be > 0"),
    ("chair rate nan", "/motion/meta", 0, ["chair_force_rate_n_s"], float("nan"), "/motion/meta", 0, "chair_force_rate_n_s", "not finite"),
    ("missing final com polygon", "/motion/meta", 0, ["final_com_polygon"], None, "/motion/meta", 0, "final_com_polygon", "missing"),
    ("final com polygon type", "/motion/meta", 0, ["final_com_polygon"], ["sp_feet_ss"], "/motion/meta", 0, "final_com_polygon", "expected a string, found list"),
    ("final com polygon unknown", "/motion/meta", 0, ["final_com_polygon"], "sp_feet_SS", "/motion/meta", 0, "final_com_polygon", "unknown support polygon 'sp_feet_SS'"),
    ("missing field", STAND, 2, ["zmp"], None, STAND, 2, "zmp", "missing"),
    ("knot index", STAND, 2, ["index"], 7, STAND, 2, "index", "position"),
    ("last knot time", STAND, 4, ["t"], 3.1, STAND, 4, "t", "t_start + duration"),
    ("zeta frame", SIT, 2, ["zeta_torso"], [11.0, 0.0, 50.0], SIT, 2, "zeta_torso", "R(q)^T zeta_world"),
    ("h0 row", mf.vc_topic("sitting"), 0, ["h0", 2], [0.0] * 17, mf.vc_topic("sitting"), 0, "h0[2]", "expected 18 values"),
    ("quadratic index", mf.vc_topic("standing"), 0, ["quadratic", 0, "j"], 18, mf.vc_topic("standing"), 0, "quadratic[0].j", "coordinate index"),
    ("bezier degree", mf.bezier_topic("sitting"), 0, ["degree"], 4, mf.bezier_topic("sitting"), 0, "degree", "bezier_degree"),
    ("bezier row", mf.bezier_topic("standing"), 0, ["coefficients", 1], [0.0] * 6, mf.bezier_topic("standing"), 0, "coefficients[1]", "expected 7 values"),
    ("bezier outputs", mf.bezier_topic("standing"), 0, ["outputs", 0], "pitch", mf.bezier_topic("standing"), 0, "outputs", "virtual constraints' outputs"),
]


@pytest.mark.parametrize("case", FIELD_CASES, ids=[c[0] for c in FIELD_CASES])
def test_field_defects(tmp_path, motion, case):
    _, topic, index, path, value, channel, idx, field, text = case
    msgs = good_messages(motion)
    if value is None:
        obj = msgs[topic][index]
        for k in path[:-1]:
            obj = obj[k]
        del obj[path[-1]]
    else:
        set_in(msgs[topic][index], path, value)
    p = tmp_path / "bad.mcap"
    write_raw(p, msgs)
    e = read_error(p)
    assert (e.channel, e.index, e.field) == (channel, idx, field), str(e)
    assert text in e.problem, str(e)


def test_unsorted_knot_times(tmp_path, motion):
    msgs = good_messages(motion)
    k1, k2 = msgs[STAND][1], msgs[STAND][2]
    k1["t"], k2["t"] = k2["t"], k1["t"]
    p = tmp_path / "bad.mcap"
    write_raw(p, msgs)
    e = read_error(p)
    assert (e.channel, e.index, e.field) == (STAND, 2, "t")
    assert "not increasing" in e.problem


def test_missing_knot(tmp_path, motion):
    msgs = good_messages(motion)
    del msgs[SIT][3]
    p = tmp_path / "bad.mcap"
    write_raw(p, msgs)
    e = read_error(p)
    assert e.channel == SIT and "expected 4 knots (meta), found 3" in e.problem


@pytest.mark.parametrize("topic", ["/motion/meta", mf.knot_topic("standing"), mf.bezier_topic("standing"), mf.vc_topic("sitting")])
def test_missing_channel(tmp_path, motion, topic):
    msgs = good_messages(motion)
    del msgs[topic]
    p = tmp_path / "bad.mcap"
    write_raw(p, msgs)
    e = read_error(p)
    assert e.channel == topic and e.problem == "missing channel"


def test_wrong_schema_name(tmp_path, motion):
    p = tmp_path / "bad.mcap"
    write_raw(p, good_messages(motion), schema_names={SIT: "exo.motion.Knots"})
    e = read_error(p)
    assert e.channel == SIT and "expected schema 'exo.motion.Knot', found 'exo.motion.Knots'" in e.problem


def test_wrong_message_encoding(tmp_path, motion):
    p = tmp_path / "bad.mcap"
    write_raw(p, good_messages(motion), message_encoding="cbor")
    e = read_error(p)
    assert e.channel == "/motion/meta" and "message encoding" in e.problem


def test_two_meta_messages(tmp_path, motion):
    msgs = good_messages(motion)
    msgs["/motion/meta"].append(msgs["/motion/meta"][0])
    p = tmp_path / "bad.mcap"
    write_raw(p, msgs)
    assert "expected 1 message(s), found 2" in read_error(p).problem


def test_duplicate_topic(tmp_path, motion):
    msgs = good_messages(motion)
    p = tmp_path / "bad.mcap"
    write_raw(p, msgs, extra_channels=[(mf.bezier_topic("sitting"), [])])
    e = read_error(p)
    assert e.channel == mf.bezier_topic("sitting") and "more than one channel" in e.problem


def test_invalid_json(tmp_path, motion):
    msgs = good_messages(motion)
    p = tmp_path / "bad.mcap"
    with open(p, "wb") as f:
        w = Writer(f)
        w.start()
        sid = {n: w.register_schema(n, "jsonschema", b"{}") for n in mf.JSON_SCHEMAS}
        for topic, ms in msgs.items():
            cid = w.register_channel(topic, "json", sid[mf._schema_of(topic)])
            for i, m in enumerate(ms):
                data = json.dumps(m).encode()
                if topic == SIT and i == 1:
                    data = data[:-5]
                w.add_message(cid, mf._log_time(msgs, topic, m), data, mf._log_time(msgs, topic, m))
        w.finish()
    e = read_error(p)
    assert (e.channel, e.index) == (SIT, 1) and "invalid JSON" in e.problem


def test_urdf_hash_mismatch(tmp_path, good_file):
    other = tmp_path / "other.urdf"
    other.write_bytes(MODEL.read_bytes() + b"\n")
    e = read_error(good_file, urdf=other)
    assert (e.channel, e.field) == ("/motion/meta", "urdf.sha256")
    assert mf.urdf_sha256(MODEL) in e.problem and mf.urdf_sha256(other) in e.problem
    mf.read_motion(good_file, urdf=MODEL)  # the right model passes
