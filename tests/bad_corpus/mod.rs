//! The bad-file corpus of `tests/data/bad/`: how each file is made, so that the committed
//! files can be checked and rebuilt (`EXO_WRITE_BAD_FILES=1 cargo test -p exo --test
//! bad_files`).
//!
//! The MCAP files start from the committed `trajectories/chair_to_stand.mcap`, cut down to
//! the first and last knots of each domain (the unsorted-times file keeps the middle standing
//! knot too; the meta's knot counts and the knots' `index` follow) so that each file is a few
//! kB; [`base_motion`] is that valid small motion, and each bad file is it with one defect. The URDF files start from
//! [`skeleton_urdf`], a small valid URDF with the 12 joints of the exo in the order of
//! `EXO_JOINT_ORDER`, with one defect each. Everything is deterministic: single-threaded zstd,
//! a fixed library name in the MCAP header, no time stamps.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use serde_json::Value;

/// The committed good motion the MCAP files are made from (repository-relative).
pub const GOOD_MOTION: &str = "trajectories/chair_to_stand.mcap";

/// The corpus directory (repository-relative).
pub const DIR: &str = "tests/data/bad";

/// Knot channels of the chair-to-stand motion.
pub const SITTING_KNOT: &str = "/motion/sitting/knot";
/// The standing domain's knots.
pub const STANDING_KNOT: &str = "/motion/standing/knot";

/// The repository root (the umbrella package's directory).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A corpus file by name.
pub fn path(name: &str) -> PathBuf {
    repo_root().join(DIR).join(name)
}

/// One message: log time, publish time, JSON text.
#[derive(Clone)]
pub struct Msg {
    log_time: u64,
    publish_time: u64,
    text: String,
}

/// One channel with its schema and its messages, in file order.
#[derive(Clone)]
pub struct Chan {
    topic: String,
    schema_name: String,
    schema_encoding: String,
    schema_data: Vec<u8>,
    message_encoding: String,
    metadata: BTreeMap<String, String>,
    messages: Vec<Msg>,
}

impl Chan {
    fn json(&self, i: usize) -> Value {
        serde_json::from_str(&self.messages[i].text).expect("JSON message")
    }

    fn set_json(&mut self, i: usize, v: &Value) {
        self.messages[i].text = serde_json::to_string(v).expect("JSON");
    }
}

fn chan<'a>(chans: &'a mut [Chan], topic: &str) -> &'a mut Chan {
    chans.iter_mut().find(|c| c.topic == topic).expect("topic in the motion")
}

/// The channels of an MCAP file, in the order their first message comes.
fn read_channels(bytes: &[u8]) -> Vec<Chan> {
    let mut out: Vec<Chan> = Vec::new();
    for m in mcap::MessageStream::new(bytes).expect("an MCAP file") {
        let m = m.expect("a message");
        let msg = Msg {
            log_time: m.log_time,
            publish_time: m.publish_time,
            text: String::from_utf8(m.data.to_vec()).expect("UTF-8 JSON"),
        };
        match out.iter_mut().find(|c| c.topic == m.channel.topic) {
            Some(c) => c.messages.push(msg),
            None => {
                let schema = m.channel.schema.as_ref().expect("every channel has a schema");
                out.push(Chan {
                    topic: m.channel.topic.clone(),
                    schema_name: schema.name.clone(),
                    schema_encoding: schema.encoding.clone(),
                    schema_data: schema.data.to_vec(),
                    message_encoding: m.channel.message_encoding.clone(),
                    metadata: m.channel.metadata.clone(),
                    messages: vec![msg],
                })
            }
        }
    }
    out
}

/// The bytes of an MCAP file of `chans` (zstd chunks, single-threaded, so deterministic).
fn write_channels(chans: &[Chan]) -> Vec<u8> {
    // The summary does not repeat the schemas and channels: the files stay small.
    let options = mcap::WriteOptions::new()
        .compression_threads(0)
        .compression_level(19)
        .library("exo tests/bad_corpus")
        .repeat_schemas(false)
        .repeat_channels(false);
    let mut w = options.create(Cursor::new(Vec::new())).expect("MCAP writer");
    for c in chans {
        let schema = w.add_schema(&c.schema_name, &c.schema_encoding, &c.schema_data).expect("schema");
        let id = w.add_channel(schema, &c.topic, &c.message_encoding, &c.metadata).expect("channel");
        for (seq, m) in c.messages.iter().enumerate() {
            let header = MessageHeader {
                channel_id: id,
                sequence: seq as u32,
                log_time: m.log_time,
                publish_time: m.publish_time,
            };
            w.write_to_known_channel(&header, m.text.as_bytes()).expect("message");
        }
    }
    w.finish().expect("finish the MCAP file");
    w.into_inner().into_inner()
}

/// The good motion cut down to its first and last knots in each domain, and with
/// `standing_middle` its middle standing knot too (valid: `Motion::load` accepts it).
pub fn base_channels(root: &Path, standing_middle: bool) -> Vec<Chan> {
    let bytes = std::fs::read(root.join(GOOD_MOTION)).expect("the committed good motion");
    let mut chans = read_channels(&bytes);
    let meta = chan(&mut chans, "/motion/meta");
    let mut m = meta.json(0);
    let domains = m["domains"].as_array_mut().expect("meta domains");
    let names: Vec<String> = domains.iter().map(|d| d["name"].as_str().expect("domain name").to_string()).collect();
    let middle = |name: &str| standing_middle && name == "standing";
    for d in domains.iter_mut() {
        let n = if middle(d["name"].as_str().expect("domain name")) { 3 } else { 2 };
        d["knots"] = Value::from(n);
    }
    meta.set_json(0, &m);
    for name in names {
        let knots = chan(&mut chans, &format!("/motion/{name}/knot"));
        let n = knots.messages.len();
        let kept: &[usize] = if middle(&name) { &[0, n / 2, n - 1] } else { &[0, n - 1] };
        knots.messages = kept.iter().map(|&k| knots.messages[k].clone()).collect();
        for k in 0..kept.len() {
            let mut v = knots.json(k);
            v["index"] = Value::from(k);
            knots.set_json(k, &v);
        }
    }
    chans
}

/// [`base_channels`] as an MCAP file.
pub fn base_motion(root: &Path, standing_middle: bool) -> Vec<u8> {
    write_channels(&base_channels(root, standing_middle))
}

/// Set `pointer` (a JSON pointer) of message `i` of `topic` to `value`.
fn set(chans: &mut [Chan], topic: &str, i: usize, pointer: &str, value: Value) {
    let c = chan(chans, topic);
    let mut v = c.json(i);
    *v.pointer_mut(pointer).expect("pointer in the message") = value;
    c.set_json(i, &v);
}

/// The two-knot base with `edit` applied, as an MCAP file.
fn edited(root: &Path, edit: impl FnOnce(&mut Vec<Chan>)) -> Vec<u8> {
    edited_from(base_channels(root, false), edit)
}

fn edited_from(mut chans: Vec<Chan>, edit: impl FnOnce(&mut Vec<Chan>)) -> Vec<u8> {
    edit(&mut chans);
    write_channels(&chans)
}

/// The SHA-256 the hash-mismatch file records: that of a model that is not the nominal one.
pub fn stale_urdf_sha256() -> String {
    exo_control::motion::sha256_hex(b"assets/urdf/exo_nominal.urdf, an older version")
}

/// Every bad MCAP file: name and bytes.
pub fn bad_mcaps(root: &Path) -> Vec<(&'static str, Vec<u8>)> {
    let base = base_motion(root, false);
    vec![
        ("not_mcap.mcap", b"t,x,y,z,yaw,pitch,roll\n0.0,0.0,0.0,0.55,0.0,0.1,0.0\n".to_vec()),
        ("truncated.mcap", base[..base.len() / 2].to_vec()),
        ("wrong_schema.mcap", edited(root, |c| chan(c, SITTING_KNOT).schema_name = "exo.motion.Meta".into())),
        (
            "wrong_encoding.mcap",
            edited(root, |c| chan(c, "/motion/standing/bezier").schema_encoding = "protobuf".into()),
        ),
        ("missing_channel.mcap", edited(root, |c| c.retain(|c| c.topic != "/motion/standing/virtual_constraints"))),
        (
            "knot_q17.mcap",
            edited(root, |c| {
                let k = chan(c, SITTING_KNOT);
                let mut v = k.json(1);
                v["q"].as_array_mut().expect("q").pop();
                k.set_json(1, &v);
            }),
        ),
        (
            "knot_nan.mcap",
            // A bare `NaN` token, as Python's json module writes a NaN.
            edited(root, |c| {
                set(c, STANDING_KNOT, 1, "/u/3", Value::from("@NAN@"));
                let k = chan(c, STANDING_KNOT);
                k.messages[1].text = k.messages[1].text.replace("\"@NAN@\"", "NaN");
            }),
        ),
        (
            "unsorted_times.mcap",
            // Three standing knots; knots 1 and 2 swap their times (log times too); the file
            // order stays, so knot 2 comes before knot 1 in time.
            edited_from(base_channels(root, true), |c| {
                let k = chan(c, STANDING_KNOT);
                let (mut a, mut b) = (k.json(1), k.json(2));
                let (ta, tb) = (a["t"].clone(), b["t"].clone());
                a["t"] = tb;
                b["t"] = ta;
                k.set_json(1, &a);
                k.set_json(2, &b);
                let (m1, m2) = (
                    (k.messages[1].log_time, k.messages[1].publish_time),
                    (k.messages[2].log_time, k.messages[2].publish_time),
                );
                (k.messages[1].log_time, k.messages[1].publish_time) = m2;
                (k.messages[2].log_time, k.messages[2].publish_time) = m1;
            }),
        ),
        (
            "urdf_hash_mismatch.mcap",
            edited(root, |c| set(c, "/motion/meta", 0, "/urdf/sha256", Value::from(stale_urdf_sha256()))),
        ),
    ]
}

/// A small valid URDF: a torso and two legs with the 12 joints of the exo in the order of
/// `EXO_JOINT_ORDER` (names only; the geometry and masses are not the exo's). `edit` changes
/// the text of one joint or link: it gets the element's name and its XML, and returns the XML
/// to write (empty to drop it).
pub fn skeleton_urdf(edit: impl Fn(&str, String) -> String) -> String {
    let link = |name: &str| {
        format!(
            "  <link name=\"{name}\"><inertial><mass value=\"2\"/>\
             <inertia ixx=\"0.02\" iyy=\"0.02\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"
        )
    };
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"exo_skeleton\">\n");
    s += &edit("torso", link("torso"));
    for side in ["l", "r"] {
        let y = if side == "l" { 0.1 } else { -0.1 };
        let joints = [
            ("hip_frontal", "1 0 0", format!("0 {y} 0")),
            ("hip_transverse", "0 0 1", "0 0 0".to_string()),
            ("hip_sagittal", "0 1 0", "0 0 0".to_string()),
            ("knee", "0 1 0", "0 0 -0.45".to_string()),
            ("ankle_sagittal", "0 1 0", "0 0 -0.45".to_string()),
            ("ankle_henke", "0.788 0 0.616", "0 0 0".to_string()),
        ];
        let mut parent = "torso".to_string();
        for (j, axis, xyz) in joints {
            let name = format!("{side}_{j}");
            let child = format!("{side}_{j}_link");
            let joint = format!(
                "  <joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
                 <origin xyz=\"{xyz}\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/>\
                 <limit lower=\"-1.5\" upper=\"1.5\" effort=\"200\" velocity=\"5\"/></joint>\n"
            );
            let joint = edit(&name, joint);
            if joint.is_empty() {
                // The joint is gone: its link too, the next joint hangs from the parent.
                continue;
            }
            s += &joint;
            s += &edit(&child, link(&child));
            parent = child;
        }
    }
    s + "</robot>\n"
}

/// Every bad URDF file: name and text.
pub fn bad_urdfs() -> Vec<(&'static str, String)> {
    let good = skeleton_urdf(|_, xml| xml);
    // Cut inside the element of the left knee.
    let cut = good.find("<joint name=\"l_knee\"").expect("the knee joint") + 40;
    vec![
        ("not_xml.urdf", "{\"robot\": {\"name\": \"exo\", \"joints\": 12}}\n".to_string()),
        ("truncated.urdf", good[..cut].to_string()),
        (
            "nan_inertia.urdf",
            skeleton_urdf(
                |name, xml| if name == "r_knee_link" { xml.replace("iyy=\"0.02\"", "iyy=\"NaN\"") } else { xml },
            ),
        ),
        (
            "nan_origin.urdf",
            skeleton_urdf(|name, xml| if name == "l_knee" { xml.replace("0 0 -0.45", "0 NaN -0.45") } else { xml }),
        ),
        ("missing_joint.urdf", skeleton_urdf(|name, xml| if name == "l_knee" { String::new() } else { xml })),
    ]
}
