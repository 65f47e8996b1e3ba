//! The motion-file loader: the fixture the Python writer made (`tests/data/example_motion.mcap`,
//! from `tests/python/motion_example.py`) loads with the values the example's formulas give,
//! and bad files written here with the mcap crate give their typed errors.

use std::collections::BTreeMap;
use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use exo_control::contact::Contact;
use exo_control::motion::{Motion, MotionError};
use exo_control::plan::{Guard, SupportPolygon, ZmpPolygon};
use mcap::records::MessageHeader;
use serde_json::Value;

const SIT: &str = "/motion/sitting/knot";
const STAND: &str = "/motion/standing/knot";

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join(name)
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("motion_file");
    fs::create_dir_all(&dir).expect("temporary directory");
    dir.join(name)
}

/// One channel of a file to write: topic, schema name, message encoding, messages
/// (log time, JSON text).
#[derive(Clone)]
struct Chan {
    topic: String,
    schema: String,
    encoding: String,
    messages: Vec<(u64, String)>,
}

impl Chan {
    fn json(&self, i: usize) -> Value {
        serde_json::from_str(&self.messages[i].1).expect("fixture JSON")
    }
    fn set_json(&mut self, i: usize, v: &Value) {
        self.messages[i].1 = serde_json::to_string(v).expect("JSON");
    }
}

/// The fixture's channels, read with the mcap crate.
fn fixture_channels() -> Vec<Chan> {
    let bytes = fs::read(data("example_motion.mcap")).expect("fixture");
    let mut out: Vec<Chan> = Vec::new();
    for m in mcap::MessageStream::new(&bytes).expect("mcap") {
        let m = m.expect("message");
        let text = String::from_utf8(m.data.to_vec()).expect("utf-8");
        let topic = m.channel.topic.clone();
        match out.iter_mut().find(|c| c.topic == topic) {
            Some(c) => c.messages.push((m.log_time, text)),
            None => out.push(Chan {
                topic,
                schema: m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default(),
                encoding: m.channel.message_encoding.clone(),
                messages: vec![(m.log_time, text)],
            }),
        }
    }
    out
}

fn chan<'a>(chans: &'a mut [Chan], topic: &str) -> &'a mut Chan {
    chans.iter_mut().find(|c| c.topic == topic).expect("topic in the fixture")
}

fn write(path: &Path, chans: &[Chan]) {
    let file = BufWriter::new(fs::File::create(path).expect("create"));
    let mut w = mcap::Writer::new(file).expect("writer");
    for (n, c) in chans.iter().enumerate() {
        let schema = w.add_schema(&c.schema, "jsonschema", b"{}").expect("schema");
        // Distinct metadata keeps two channels of one topic apart (the writer merges equal ones).
        let meta = BTreeMap::from([("n".to_string(), n.to_string())]);
        let id = w.add_channel(schema, &c.topic, &c.encoding, &meta).expect("channel");
        for (seq, (t, text)) in c.messages.iter().enumerate() {
            let header = MessageHeader { channel_id: id, sequence: seq as u32, log_time: *t, publish_time: *t };
            w.write_to_known_channel(&header, text.as_bytes()).expect("message");
        }
    }
    w.finish().expect("finish");
}

/// Load a variant of the fixture changed by `edit`.
fn load_edited(name: &str, edit: impl FnOnce(&mut Vec<Chan>)) -> Result<Motion, MotionError> {
    let mut chans = fixture_channels();
    edit(&mut chans);
    let path = tmp(name);
    write(&path, &chans);
    Motion::load(&path)
}

/// Set `pointer` (JSON pointer) of message `i` of `topic` to `value`.
fn set(chans: &mut [Chan], topic: &str, i: usize, pointer: &str, value: Value) {
    let c = chan(chans, topic);
    let mut v = c.json(i);
    *v.pointer_mut(pointer).expect("pointer in the message") = value;
    c.set_json(i, &v);
}

// -- the Python writer's file -------------------------------------------------------------

#[test]
fn fixture_from_the_python_writer_loads_with_its_values() {
    let m = Motion::load(data("example_motion.mcap")).expect("fixture loads");
    assert_eq!(m.meta.name, "example_motion");
    assert_eq!(m.meta.q_names, exo_dynamics::EXO_JOINT_ORDER.to_vec());
    assert_eq!(m.meta.urdf.file, "crates/exo-control/tests/data/example_model.urdf");
    assert_eq!(m.meta.user.mass_kg, 73.0);
    assert_eq!(m.meta.friction.gamma_feet_m, 0.03);
    assert_eq!(m.meta.support_polygons.sp_feet_opt, vec![[-0.09, -0.30], [0.10, -0.30], [0.10, 0.30], [-0.09, 0.30]]);
    assert_eq!(
        m.meta.support_polygons.sp_feet_ss,
        vec![[-0.09, -0.185], [0.10, -0.185], [0.10, 0.185], [-0.09, 0.185]]
    );
    assert_eq!(m.meta.chair_force_rate_n_s, 1156.6);
    assert_eq!(m.meta.final_com_polygon, SupportPolygon::SpFeetSs);
    assert_eq!(m.meta.support_polygons.get(m.meta.final_com_polygon), &m.meta.support_polygons.sp_feet_ss[..]);
    assert_eq!(m.meta.feet.l_sole_m, [0.0, 0.25, 0.0]);
    assert_eq!(m.meta.chair_point_m, [-0.47, 0.0, 0.6]);
    assert_eq!((m.meta.solver.name.as_str(), m.meta.solver.iterations), ("ipopt", 130));
    assert_eq!(m.meta.feedforward_interpolation, "piecewise linear in t between knots");
    assert_eq!(m.duration(), 3.2);

    let names: Vec<&str> = m.domains.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["sitting", "standing"]);
    let sit = m.domain("sitting").expect("sitting");
    assert_eq!(sit.contacts, [Contact::RightFoot, Contact::LeftFoot, Contact::Chair]);
    assert_eq!((sit.guard, sit.bezier_degree, sit.wrench_len()), (Guard::ChairFzZero, 5, 15));
    let stand = m.domain("standing").expect("standing");
    assert_eq!((stand.guard, stand.bezier_degree, stand.wrench_len()), (Guard::End, 6, 12));
    assert_eq!((sit.zmp_polygon, stand.zmp_polygon), (ZmpPolygon::SpBothOpt, ZmpPolygon::SpFeetOpt));
    assert_eq!(m.meta.support_polygons.zmp(stand.zmp_polygon), &m.meta.support_polygons.sp_feet_opt[..]);
    assert_eq!(m.meta.support_polygons.zmp(sit.zmp_polygon), &m.meta.support_polygons.sp_both_opt[..]);
    assert_eq!((stand.t_start, stand.duration), (1.2, 2.0));

    // The example's formulas (tests/python/motion_example.py), same operations in the same
    // order, so the floats must agree to the bit.
    for (di, d) in m.domains.iter().enumerate() {
        let n = d.knots.len();
        assert_eq!(n, [4, 5][di]);
        for (k, knot) in d.knots.iter().enumerate() {
            let (kf, dif) = (k as f64, di as f64);
            assert_eq!(knot.index, k);
            assert_eq!(knot.t, d.t_start + d.duration * kf / (n - 1) as f64);
            for j in 0..18 {
                let jf = (j + 1) as f64;
                assert_eq!(knot.q[j], 0.01 * jf + 0.001 * kf + 0.1 * dif);
                assert_eq!(knot.qdot[j], 0.02 * jf - 0.001 * kf);
                assert_eq!(knot.qddot[j], -0.03 * jf + 0.002 * kf);
            }
            for j in 0..12 {
                assert_eq!(knot.u[j], 1.5 * (j + 1) as f64 - 0.5 * kf);
            }
            assert_eq!(knot.zeta_world, [10.0 + kf, 0.0, 50.0 - 2.0 * kf]);
            assert_eq!(knot.wrench.len(), d.wrench_len());
            for (j, w) in knot.wrench.iter().enumerate() {
                assert_eq!(*w, 100.0 - j as f64 + 0.25 * kf);
            }
            assert_eq!(knot.zmp, [0.05 - 0.01 * kf, 0.0]);
            assert_eq!(knot.com, [0.01 * kf, 0.0, 0.7 + 0.05 * kf]);
        }
        let vc = &d.virtual_constraints;
        assert_eq!(vc.outputs, ["torso_pitch", "knee", "hip_sagittal", "ankle_sagittal"]);
        for (row, col) in vc.h0.iter().zip([4, 9, 8, 10]) {
            assert!(row.iter().enumerate().all(|(c, &x)| x == if c == col { 1.0 } else { 0.0 }));
        }
        assert_eq!((vc.quadratic[0].row, vc.quadratic[0].i, vc.quadratic[0].j, vc.quadratic[0].coef), (0, 4, 4, 0.5));
        assert_eq!(vc.metrics["condition_number"], 3.5 + di as f64);
        let b = &d.bezier;
        assert_eq!((b.degree, b.t_start, b.duration), (d.bezier_degree, d.t_start, d.duration));
        for (r, row) in b.coefficients.iter().enumerate() {
            assert_eq!(row.len(), b.degree + 1);
            for (k, c) in row.iter().enumerate() {
                assert_eq!(*c, 0.1 * r as f64 + 0.01 * k as f64 + di as f64);
            }
        }
        assert_eq!(b.fit_error, (0..4).map(|r| 1e-4 * (r + 1) as f64).collect::<Vec<_>>());
    }
}

#[test]
fn rewritten_by_the_rust_writer_it_loads_the_same() {
    let original = Motion::load(data("example_motion.mcap")).expect("fixture");
    let again = load_edited("rewritten.mcap", |_| {}).expect("rewritten");
    assert_eq!(again.meta, original.meta);
    assert_eq!(again.domains, original.domains);
}

#[test]
fn urdf_hash_is_checked() {
    let m = Motion::load(data("example_motion.mcap")).expect("fixture");
    m.check_urdf(data("example_model.urdf")).expect("the model the motion records");
    let other = tmp("other.urdf");
    let mut bytes = fs::read(data("example_model.urdf")).expect("model");
    bytes.push(b'\n');
    fs::write(&other, &bytes).expect("write");
    match m.check_urdf(&other) {
        Err(MotionError::UrdfMismatch { urdf, expected, found, .. }) => {
            assert_eq!(urdf, other);
            assert_eq!(expected, m.meta.urdf.sha256);
            assert_eq!(found, exo_control::motion::sha256_hex(&bytes));
        }
        r => panic!("expected UrdfMismatch, got {r:?}"),
    }
    assert!(matches!(m.check_urdf(tmp("no_such.urdf")), Err(MotionError::UrdfIo { .. })));
}

// -- broken files -------------------------------------------------------------------------

#[test]
fn missing_file() {
    assert!(matches!(Motion::load(tmp("no_such.mcap")), Err(MotionError::Io { .. })));
}

#[test]
fn not_an_mcap_file() {
    let p = tmp("text.mcap");
    fs::write(&p, "this is not an MCAP file, it is a text file long enough\n").expect("write");
    assert!(matches!(Motion::load(&p), Err(MotionError::NotMcap { file }) if file == p));
    fs::write(&p, b"").expect("write");
    assert!(matches!(Motion::load(&p), Err(MotionError::NotMcap { .. })));
}

#[test]
fn truncated_files() {
    let bytes = fs::read(data("example_motion.mcap")).expect("fixture");
    let n = bytes.len();
    for cut in [12, n * 3 / 10, n * 6 / 10, n * 9 / 10, n - 20, n - 3] {
        let e = Motion::from_bytes(&bytes[..cut], "cut.mcap").expect_err("truncated");
        assert!(matches!(e, MotionError::Truncated { .. }), "cut at {cut}: {e}");
    }
}

#[test]
fn corrupt_chunk() {
    let mut bytes = fs::read(data("example_motion.mcap")).expect("fixture");
    let zstd_magic = [0x28, 0xb5, 0x2f, 0xfd];
    let i = bytes.windows(4).position(|w| w == zstd_magic).expect("a zstd chunk");
    bytes[i + 40] ^= 0xff;
    let e = Motion::from_bytes(&bytes, "bad.mcap").expect_err("corrupt");
    assert!(matches!(e, MotionError::Corrupt { .. }), "{e}");
}

#[test]
fn missing_channels() {
    for topic in ["/motion/meta", STAND, "/motion/standing/bezier", "/motion/sitting/virtual_constraints"] {
        let e = load_edited("missing.mcap", |c| c.retain(|c| c.topic != topic)).expect_err("missing");
        assert!(matches!(&e, MotionError::MissingChannel { channel, .. } if channel == topic), "{e}");
    }
}

#[test]
fn wrong_schema_name() {
    let e = load_edited("schema.mcap", |c| chan(c, SIT).schema = "exo.motion.Knots".into()).expect_err("schema");
    match e {
        MotionError::SchemaName { channel, expected, found, .. } => {
            assert_eq!((channel.as_str(), expected, found.as_str()), (SIT, "exo.motion.Knot", "exo.motion.Knots"));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn wrong_message_encoding() {
    let e = load_edited("encoding.mcap", |c| chan(c, STAND).encoding = "cbor".into()).expect_err("encoding");
    assert!(matches!(&e, MotionError::Encoding { channel, what: "message encoding", .. } if channel == STAND), "{e}");
}

#[test]
fn duplicate_topic() {
    let e = load_edited("duplicate.mcap", |c| {
        let copy = chan(c, "/motion/sitting/bezier").clone();
        c.push(copy);
    })
    .expect_err("duplicate");
    assert!(matches!(&e, MotionError::DuplicateChannel { channel, .. } if channel == "/motion/sitting/bezier"), "{e}");
}

#[test]
fn message_counts() {
    let e = load_edited("two_meta.mcap", |c| {
        let m = chan(c, "/motion/meta");
        m.messages.push(m.messages[0].clone());
    })
    .expect_err("two metas");
    assert!(matches!(e, MotionError::MessageCount { expected: 1, found: 2, .. }), "{e}");
    let e = load_edited("knot_missing.mcap", |c| {
        chan(c, SIT).messages.pop();
    })
    .expect_err("a knot short");
    assert!(matches!(&e, MotionError::MessageCount { channel, expected: 4, found: 3, .. } if channel == SIT), "{e}");
}

#[test]
fn wrong_lengths() {
    let e = load_edited("q17.mcap", |c| set(c, SIT, 2, "/q", Value::from(vec![0.0; 17]))).expect_err("q");
    match e {
        MotionError::Length { channel, index, field, expected, found, .. } => {
            assert_eq!((channel.as_str(), index, field.as_str(), expected, found), (SIT, 2, "q", 18, 17));
        }
        e => panic!("{e}"),
    }
    let e = load_edited("wrench.mcap", |c| set(c, SIT, 1, "/wrench", Value::from(vec![1.0; 12]))).expect_err("wrench");
    assert!(
        matches!(&e, MotionError::Length { field, expected: 15, found: 12, index: 1, .. } if field == "wrench"),
        "{e}"
    );
    let e = load_edited("names.mcap", |c| {
        let mut v = chan(c, "/motion/meta").json(0);
        v["q_names"].as_array_mut().expect("names").pop();
        chan(c, "/motion/meta").set_json(0, &v);
    })
    .expect_err("17 names");
    assert!(matches!(&e, MotionError::Length { field, expected: 18, found: 17, .. } if field == "q_names"), "{e}");
    let e = load_edited("h0.mcap", |c| {
        set(c, "/motion/sitting/virtual_constraints", 0, "/h0/2", Value::from(vec![0.0; 17]))
    })
    .expect_err("h0");
    assert!(matches!(&e, MotionError::Length { field, expected: 18, found: 17, .. } if field == "h0[2]"), "{e}");
    let e =
        load_edited("bez.mcap", |c| set(c, "/motion/standing/bezier", 0, "/coefficients/1", Value::from(vec![0.0; 6])))
            .expect_err("bezier row");
    assert!(
        matches!(&e, MotionError::Length { field, expected: 7, found: 6, .. } if field == "coefficients[1]"),
        "{e}"
    );
}

/// Replace the number at `pointer` with a bare non-standard token (as Python's json writes
/// NaN and infinities).
fn set_token(chans: &mut [Chan], topic: &str, i: usize, pointer: &str, token: &str) {
    set(chans, topic, i, pointer, Value::from("@TOKEN@"));
    let c = chan(chans, topic);
    c.messages[i].1 = c.messages[i].1.replace("\"@TOKEN@\"", token);
}

#[test]
fn non_finite_values() {
    let e = load_edited("nan.mcap", |c| set_token(c, SIT, 1, "/qdot/5", "NaN")).expect_err("nan");
    match e {
        MotionError::NonFinite { channel, index, field, value, .. } => {
            assert_eq!((channel.as_str(), index, field.as_str()), (SIT, 1, "qdot[5]"));
            assert!(value.is_nan());
        }
        e => panic!("{e}"),
    }
    let e = load_edited("inf.mcap", |c| set_token(c, STAND, 3, "/com/2", "Infinity")).expect_err("inf");
    assert!(
        matches!(&e, MotionError::NonFinite { field, value, index: 3, .. } if field == "com[2]" && *value == f64::INFINITY),
        "{e}"
    );
    let e =
        load_edited("minf.mcap", |c| set_token(c, "/motion/meta", 0, "/user/mass_kg", "-Infinity")).expect_err("-inf");
    assert!(
        matches!(&e, MotionError::NonFinite { field, channel, .. } if field == "user.mass_kg" && channel == "/motion/meta"),
        "{e}"
    );
}

#[test]
fn joint_names() {
    let e = load_edited("joints.mcap", |c| set(c, "/motion/meta", 0, "/q_names/7", Value::from("l_hip_pitch")))
        .expect_err("names");
    match e {
        MotionError::JointNames { index, expected, found, .. } => {
            assert_eq!((index, expected, found.as_str()), (7, exo_dynamics::EXO_JOINT_ORDER[7], "l_hip_pitch"));
        }
        e => panic!("{e}"),
    }
}

#[test]
fn unsorted_knot_times() {
    let e = load_edited("unsorted.mcap", |c| {
        let k = chan(c, STAND);
        let (mut a, mut b) = (k.json(1), k.json(2));
        let (ta, tb) = (a["t"].clone(), b["t"].clone());
        a["t"] = tb;
        b["t"] = ta;
        k.set_json(1, &a);
        k.set_json(2, &b);
        // The log times follow the knot times; the file order stays.
        let (l1, l2) = (k.messages[1].0, k.messages[2].0);
        k.messages[1].0 = l2;
        k.messages[2].0 = l1;
    })
    .expect_err("unsorted");
    assert!(
        matches!(&e, MotionError::UnsortedKnots { channel, index: 2, t, previous, .. } if channel == STAND && t < previous),
        "{e}"
    );
}

#[test]
fn json_defects_name_the_field() {
    let e = load_edited("missing_field.mcap", |c| {
        let mut v = chan(c, STAND).json(2);
        v.as_object_mut().expect("object").remove("zmp");
        chan(c, STAND).set_json(2, &v);
    })
    .expect_err("missing zmp");
    assert!(
        matches!(&e, MotionError::Json { index: 2, field, reason, .. } if field == "zmp" && reason.contains("missing field `zmp`")),
        "{e}"
    );
    let e = load_edited("missing_zmp_polygon.mcap", |c| {
        let mut v = chan(c, "/motion/meta").json(0);
        v["domains"][0].as_object_mut().expect("object").remove("zmp_polygon");
        chan(c, "/motion/meta").set_json(0, &v);
    })
    .expect_err("missing zmp_polygon");
    assert!(
        matches!(&e, MotionError::Json { index: 0, field, channel, .. } if field == "domains[0].zmp_polygon" && channel == "/motion/meta"),
        "{e}"
    );
    let e =
        load_edited("type.mcap", |c| set(c, SIT, 0, "/q/4", Value::from("pitch"))).expect_err("string for a number");
    assert!(matches!(&e, MotionError::Json { index: 0, field, .. } if field == "q[4]"), "{e}");
    let e = load_edited("syntax.mcap", |c| {
        let m = &mut chan(c, SIT).messages[1].1;
        m.truncate(m.len() - 5);
    })
    .expect_err("bad JSON");
    assert!(matches!(&e, MotionError::Json { index: 1, channel, .. } if channel == SIT), "{e}");
}

#[test]
fn inconsistencies() {
    let cases: Vec<(&str, &str, usize, &str, Value, &str, &str)> = vec![
        ("guard", "/motion/meta", 0, "/domains/0/guard", Value::from("sometime"), "domains[0].guard", "unknown guard"),
        (
            "last_guard",
            "/motion/meta",
            0,
            "/domains/1/guard",
            Value::from("chair_fz_zero"),
            "domains[1].guard",
            "'end'",
        ),
        (
            "contact",
            "/motion/meta",
            0,
            "/domains/1/contacts/1",
            Value::from("hand"),
            "domains[1].contacts[1]",
            "unknown",
        ),
        (
            "zmp_polygon",
            "/motion/meta",
            0,
            "/domains/1/zmp_polygon",
            Value::from("sp_feet"),
            "domains[1].zmp_polygon",
            "unknown ZMP polygon",
        ),
        ("t_start", "/motion/meta", 0, "/domains/1/t_start", Value::from(1.3), "domains[1].t_start", "previous domain"),
        ("version", "/motion/meta", 0, "/format_version", Value::from(2), "format_version", "version 1"),
        ("abs_urdf", "/motion/meta", 0, "/urdf/file", Value::from("/home/me/x.urdf"), "urdf.file", "relative"),
        ("knot_index", STAND, 2, "/index", Value::from(7), "index", "position"),
        ("last_t", STAND, 4, "/t", Value::from(3.1), "t", "t_start + duration"),
        ("zeta", SIT, 2, "/zeta_torso", Value::from(vec![11.0, 0.0, 50.0]), "zeta_torso", "R(q)^T"),
        (
            "quad",
            "/motion/standing/virtual_constraints",
            0,
            "/quadratic/0/j",
            Value::from(18),
            "quadratic[0].j",
            "coordinate",
        ),
        ("degree", "/motion/sitting/bezier", 0, "/degree", Value::from(4), "degree", "bezier_degree"),
        ("outputs", "/motion/standing/bezier", 0, "/outputs/0", Value::from("pitch"), "outputs", "outputs"),
    ];
    for (name, topic, i, pointer, value, want_field, want_text) in cases {
        let e = load_edited(&format!("{name}.mcap"), |c| set(c, topic, i, pointer, value)).expect_err(name);
        match &e {
            MotionError::Invalid { channel, index, field, reason, .. } => {
                assert_eq!((channel.as_str(), *index, field.as_str()), (topic, i, want_field), "{name}: {e}");
                assert!(reason.contains(want_text), "{name}: {e}");
            }
            e => panic!("{name}: {e}"),
        }
    }
}

/// The meta edited by `edit` (its JSON value).
fn load_meta_edited(name: &str, edit: impl FnOnce(&mut Value)) -> Result<Motion, MotionError> {
    load_edited(name, |c| {
        let mut v = chan(c, "/motion/meta").json(0);
        edit(&mut v);
        chan(c, "/motion/meta").set_json(0, &v);
    })
}

#[test]
fn support_polygon_names() {
    for p in SupportPolygon::ALL {
        assert_eq!(SupportPolygon::from_name(p.name()), Some(p));
    }
    assert_eq!(SupportPolygon::from_name("sp_feet_SS"), None);
    assert_eq!(SupportPolygon::from(ZmpPolygon::SpFeetOpt), SupportPolygon::SpFeetOpt);
    assert_eq!(SupportPolygon::from(ZmpPolygon::SpBothOpt).name(), ZmpPolygon::SpBothOpt.name());
}

#[test]
fn final_com_polygon_may_name_any_support_polygon() {
    for p in SupportPolygon::ALL {
        let m = load_meta_edited(&format!("final_{}.mcap", p.name()), |v| v["final_com_polygon"] = p.name().into())
            .expect("loads");
        assert_eq!(m.meta.final_com_polygon, p);
    }
}

#[test]
fn the_new_meta_fields_are_required() {
    for key in ["chair_force_rate_n_s", "final_com_polygon"] {
        let e = load_meta_edited(&format!("no_{key}.mcap"), |v| {
            v.as_object_mut().expect("object").remove(key);
        })
        .expect_err(key);
        assert!(
            matches!(&e, MotionError::Json { channel, index: 0, field, reason, .. }
                if channel == "/motion/meta" && field == key && reason.contains(&format!("missing field `{key}`"))),
            "{key}: {e}"
        );
    }
    let e = load_meta_edited("no_sp_feet_ss.mcap", |v| {
        v["support_polygons"].as_object_mut().expect("object").remove("sp_feet_ss");
    })
    .expect_err("sp_feet_ss");
    assert!(matches!(&e, MotionError::Json { field, .. } if field == "support_polygons.sp_feet_ss"), "{e}");
}

#[test]
fn the_new_meta_fields_of_the_wrong_type() {
    let cases: [(&str, Value, &str); 4] = [
        ("chair_force_rate_n_s", Value::from("1156.6"), "chair_force_rate_n_s"),
        ("chair_force_rate_n_s", Value::from(true), "chair_force_rate_n_s"),
        ("final_com_polygon", Value::from(3), "final_com_polygon"),
        ("final_com_polygon", Value::from(vec!["sp_feet_ss"]), "final_com_polygon"),
    ];
    for (i, (key, value, want)) in cases.into_iter().enumerate() {
        let e = load_meta_edited(&format!("type_{i}.mcap"), |v| v[key] = value).expect_err(key);
        assert!(
            matches!(&e, MotionError::Json { channel, index: 0, field, .. } if channel == "/motion/meta" && field == want),
            "{key}: {e}"
        );
    }
    let e = load_meta_edited("sp_feet_ss_type.mcap", |v| v["support_polygons"]["sp_feet_ss"][1] = "corner".into())
        .expect_err("vertex");
    assert!(matches!(&e, MotionError::Json { field, .. } if field == "support_polygons.sp_feet_ss[1]"), "{e}");
}

#[test]
fn the_new_meta_fields_with_bad_values() {
    let invalid = |name: &str, edit: &dyn Fn(&mut Value), want_field: &str, want_text: &str| {
        let e = load_meta_edited(name, edit).expect_err(name);
        match &e {
            MotionError::Invalid { channel, index: 0, field, reason, .. } => {
                assert_eq!((channel.as_str(), field.as_str()), ("/motion/meta", want_field), "{name}: {e}");
                assert!(reason.contains(want_text), "{name}: {e}");
            }
            e => panic!("{name}: {e}"),
        }
    };
    invalid("rate_zero.mcap", &|v| v["chair_force_rate_n_s"] = 0.0.into(), "chair_force_rate_n_s", "must be > 0");
    invalid("rate_neg.mcap", &|v| v["chair_force_rate_n_s"] = (-889.8).into(), "chair_force_rate_n_s", "must be > 0");
    invalid(
        "final_unknown.mcap",
        &|v| v["final_com_polygon"] = "sp_between_feet".into(),
        "final_com_polygon",
        "unknown support polygon `sp_between_feet` (known: sp_both, sp_both_opt, sp_feet, sp_feet_opt, sp_feet_ss)",
    );
    invalid(
        "final_empty.mcap",
        &|v| v["final_com_polygon"] = "".into(),
        "final_com_polygon",
        "unknown support polygon",
    );
    invalid(
        "sp_feet_ss_cw.mcap",
        &|v| v["support_polygons"]["sp_feet_ss"] = serde_json::json!([[0, 0], [0, 1], [1, 1], [1, 0]]),
        "support_polygons.sp_feet_ss[1]",
        "counter-clockwise",
    );
    invalid(
        "sp_feet_ss_two.mcap",
        &|v| v["support_polygons"]["sp_feet_ss"] = serde_json::json!([[0, 0], [1, 0]]),
        "support_polygons.sp_feet_ss",
        "at least 3 vertices",
    );
    let e = load_edited("rate_nan.mcap", |c| set_token(c, "/motion/meta", 0, "/chair_force_rate_n_s", "NaN"))
        .expect_err("nan");
    assert!(matches!(&e, MotionError::NonFinite { field, .. } if field == "chair_force_rate_n_s"), "{e}");
}

#[test]
fn errors_name_file_channel_index_and_field() {
    let e = load_edited("message.mcap", |c| set(c, SIT, 2, "/q", Value::from(vec![0.0; 17]))).expect_err("q");
    let text = e.to_string();
    assert!(text.contains("message.mcap"), "{text}");
    assert!(text.contains("channel /motion/sitting/knot, message 2, field q: expected 18 values, found 17"), "{text}");
}

#[test]
fn loads_from_memory_too() {
    let bytes = fs::read(data("example_motion.mcap")).expect("fixture");
    let m = Motion::from_bytes(&bytes, "in-memory").expect("loads");
    assert_eq!(m.file, PathBuf::from("in-memory"));
}

// -- inputs found by fuzzing (`fuzz/`, target `motion`) ------------------------------------

/// The MCAP magic and one record: opcode, declared length (u64, little-endian), body.
fn one_record(opcode: u8, len: u64, body: &[u8]) -> Vec<u8> {
    let mut bytes = mcap::MAGIC.to_vec();
    bytes.push(opcode);
    bytes.extend(len.to_le_bytes());
    bytes.extend(body);
    bytes
}

/// A zstd frame holding `data` in one stored (raw) block: a valid zstd chunk without a compressor.
fn zstd_stored(data: &[u8]) -> Vec<u8> {
    // Magic, frame header descriptor 0 (no content size, no checksum), window descriptor 0
    // (1 KiB), then the block header: last block, raw, its size.
    assert!(data.len() <= 1024);
    let mut frame = vec![0x28, 0xb5, 0x2f, 0xfd, 0x00, 0x00];
    frame.extend(&(1 | (data.len() as u32) << 3).to_le_bytes()[..3]);
    frame.extend(data);
    frame
}

#[test]
fn a_record_length_near_u64_max_is_an_error() {
    // The 17-byte input the fuzzer minimised to: a header record declaring 2^64 - 1 bytes. The
    // reader added it to the record header's 9 bytes: an overflow panic with overflow checks on.
    let bytes = one_record(0x01, u64::MAX, &[]);
    assert_eq!(bytes.len(), 17);
    let e = Motion::from_bytes(&bytes, "huge_record.mcap").expect_err("a record longer than the file");
    assert!(
        matches!(
            &e,
            MotionError::Corrupt { source: mcap::McapError::RecordTooLarge { opcode: 0x01, len: u64::MAX }, .. }
        ),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("huge_record.mcap: corrupt MCAP file"), "{e}");
}

#[test]
fn a_chunk_record_of_absurd_length_is_an_error_not_an_allocation() {
    // A zstd chunk whose first record (a schema) declares 2^60 bytes: the reader reserved that
    // much before decompressing it, and the allocation aborted the process.
    let inner = one_record(0x03, 1 << 60, &[]).split_off(mcap::MAGIC.len());
    let compressed = zstd_stored(&inner);
    let mut chunk = Vec::new();
    for x in [0u64, 0, inner.len() as u64] {
        chunk.extend(x.to_le_bytes()); // message start and end times, uncompressed size
    }
    chunk.extend(0u32.to_le_bytes()); // uncompressed CRC: none
    chunk.extend(4u32.to_le_bytes());
    chunk.extend(b"zstd");
    chunk.extend((compressed.len() as u64).to_le_bytes());
    chunk.extend(&compressed);
    let bytes = one_record(0x06, chunk.len() as u64, &chunk);
    assert!(bytes.len() < 100);
    let e = Motion::from_bytes(&bytes, "huge_chunk_record.mcap").expect_err("an absurd record in a chunk");
    assert!(
        matches!(&e, MotionError::Corrupt { source: mcap::McapError::RecordTooLarge { opcode: 0x03, len }, .. } if *len == 1 << 60),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("huge_chunk_record.mcap: corrupt MCAP file"), "{e}");
}

#[test]
fn records_up_to_the_limit_still_load() {
    // The committed motions, whose records are far below MAX_RECORD_BYTES, load as before.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for f in ["trajectories/chair_to_stand.mcap", "trajectories/chair_to_crouch_to_stand.mcap"] {
        Motion::load(root.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    assert_eq!(exo_control::motion::MAX_RECORD_BYTES, 16 << 20);
}

#[test]
fn a_string_longer_than_its_record_is_an_error_not_an_allocation() {
    // The 28-byte input the fuzzer minimised to: a 7-byte header record whose profile string
    // declares 2^32 - 1 bytes; the record parser allocated them (4 GiB) before reading.
    let mut bytes = one_record(0x01, 7, &[0xff, 0xff, 0xff, 0xff, 0x30, 0x0d, 0x0a]);
    bytes.extend([0x00, 0x65, 0x3e, 0x0a]);
    assert_eq!(bytes.len(), 28);
    let e = Motion::from_bytes(&bytes, "huge_string.mcap").expect_err("a string longer than its record");
    assert!(
        matches!(
            &e,
            MotionError::FieldPastRecordEnd {
                record: "header",
                field: "profile",
                declared: 0xffff_ffff,
                available: 3,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "huge_string.mcap: corrupt MCAP file: header record, field profile: 4294967295 bytes declared, 3 left in the record"
    );
    // The same in a channel record (id, schema id, then the topic), and in a schema record's name.
    let channel = [&[1, 0, 1, 0][..], &u32::MAX.to_le_bytes(), b"/motion"].concat();
    let e = Motion::from_bytes(&one_record(0x04, channel.len() as u64, &channel), "c.mcap").expect_err("channel");
    assert!(matches!(&e, MotionError::FieldPastRecordEnd { record: "channel", field: "topic", .. }), "{e:?}");
    let metadata = [&[1, 0, 1, 0][..], &[1, 0, 0, 0], b"t", &[0; 4], &[9, 0, 0, 0], &[1, 0, 0, 0], b"k"].concat();
    let e = Motion::from_bytes(&one_record(0x04, metadata.len() as u64, &metadata), "m.mcap").expect_err("metadata");
    assert!(matches!(&e, MotionError::FieldPastRecordEnd { record: "channel", field: "metadata", .. }), "{e:?}");
    let schema = [&[1, 0][..], &[0, 0, 0, 0x80], b"exo"].concat();
    let e = Motion::from_bytes(&one_record(0x03, schema.len() as u64, &schema), "s.mcap").expect_err("schema");
    assert!(
        matches!(&e, MotionError::FieldPastRecordEnd { record: "schema", field: "name", declared: 0x8000_0000, .. }),
        "{e:?}"
    );
}

#[test]
fn a_record_running_past_its_uncompressed_chunk_is_an_error() {
    // An uncompressed chunk of 9 bytes holding the start of a record that declares 20 more, and
    // 20 bytes after the chunk: the reader took them and its count of the chunk's bytes left
    // went below zero (an overflow panic with overflow checks on).
    let inner = one_record(0x80, 20, &[]).split_off(mcap::MAGIC.len());
    let mut chunk = Vec::new();
    for x in [0u64, 0, inner.len() as u64] {
        chunk.extend(x.to_le_bytes()); // message start and end times, uncompressed size
    }
    chunk.extend(0u32.to_le_bytes()); // uncompressed CRC: none
    chunk.extend(0u32.to_le_bytes()); // compression: none
    chunk.extend((inner.len() as u64).to_le_bytes());
    chunk.extend(&inner);
    let mut bytes = one_record(0x06, chunk.len() as u64, &chunk);
    bytes.extend([0; 20]);
    assert_eq!(bytes.len(), 86);
    let e = Motion::from_bytes(&bytes, "overrun.mcap").expect_err("a record past its chunk");
    assert!(matches!(&e, MotionError::Corrupt { source: mcap::McapError::UnexpectedEoc, .. }), "{e:?}");
    assert!(e.to_string().starts_with("overrun.mcap: corrupt MCAP file: Chunk ended in the middle of a record"), "{e}");
    // The same in a chunk record the file cuts short (it declares 7650 bytes, as the fuzzer's
    // input did): the reader streams the chunk's records all the same.
    let mut cut = one_record(0x06, 7650, &chunk);
    cut.extend([0; 20]);
    let e = Motion::from_bytes(&cut, "overrun_cut.mcap").expect_err("a record past its chunk");
    assert!(matches!(&e, MotionError::Corrupt { source: mcap::McapError::UnexpectedEoc, .. }), "{e:?}");
}
