//! The committed bad files of `tests/data/bad/` (listed in its README): each malformed URDF
//! and MCAP motion file gives its own typed error, and the message names what is wrong and
//! where (the file, the channel, the message index, the field, the element). The corpus is
//! checked against its generator (`bad_corpus`), and the unbroken base of each kind loads, so
//! that every file has exactly one defect.
//!
//! Rebuild the corpus: `EXO_WRITE_BAD_FILES=1 cargo test -p exo --test bad_files`.

mod bad_corpus;

use bad_corpus::{bad_mcaps, bad_urdfs, base_motion, path, repo_root, skeleton_urdf, SITTING_KNOT, STANDING_KNOT};
use exo_control::motion::{Motion, MotionError};
use exo_dynamics::urdf::{Base, UrdfError};
use exo_dynamics::{DynError, Model, EXO_JOINT_ORDER};

/// Asserts that `msg` contains each of `parts`.
#[track_caller]
fn assert_names(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} does not name {p:?}");
    }
}

/// Loads a corpus MCAP file, which must fail; returns the error and its message.
fn motion_error(name: &str) -> (MotionError, String) {
    let e = Motion::load(path(name)).expect_err("a bad motion file must be rejected");
    let msg = e.to_string();
    // Every motion error names the file first.
    assert!(msg.starts_with(&path(name).display().to_string()), "{msg}");
    (e, msg)
}

/// Loads a corpus URDF file (floating base), which must fail.
fn urdf_error(name: &str) -> (UrdfError, String) {
    let e = Model::from_urdf_file(path(name), Base::Floating).expect_err("a bad URDF must be rejected");
    let msg = e.to_string();
    (e, msg)
}

// -- the corpus ---------------------------------------------------------------------------

#[test]
fn the_committed_corpus_is_what_the_generator_makes() {
    let root = repo_root();
    let write = std::env::var_os("EXO_WRITE_BAD_FILES").is_some();
    let mut files: Vec<(&str, Vec<u8>)> = bad_mcaps(&root);
    files.extend(bad_urdfs().into_iter().map(|(n, t)| (n, t.into_bytes())));
    let mut stale = Vec::new();
    for (name, bytes) in &files {
        assert!(bytes.len() <= 9 * 1024, "{name}: {} bytes; the corpus keeps its files small", bytes.len());
        let p = path(name);
        if write {
            std::fs::write(&p, bytes).expect("write the corpus file");
        } else if std::fs::read(&p).ok().as_ref() != Some(bytes) {
            stale.push(*name);
        }
    }
    assert!(
        stale.is_empty(),
        "tests/data/bad: {stale:?} are not what tests/bad_corpus makes of the committed files; \
         rebuild with `EXO_WRITE_BAD_FILES=1 cargo test -p exo --test bad_files`"
    );
    let readme = std::fs::read_to_string(path("README.md")).expect("tests/data/bad/README.md");
    for (name, _) in &files {
        assert!(readme.contains(&format!("`{name}`")), "README.md does not list {name}");
    }
}

#[test]
fn without_its_defect_each_file_loads() {
    let root = repo_root();
    for middle in [false, true] {
        let m = Motion::from_bytes(&base_motion(&root, middle), "base.mcap").expect("the cut-down good motion loads");
        let knots: Vec<usize> = m.domains.iter().map(|d| d.knots.len()).collect();
        assert_eq!(knots, if middle { [2, 3] } else { [2, 2] });
        m.check_urdf(root.join(&m.meta.urdf.file)).expect("it records the nominal model");
    }
    let model = Model::from_urdf_str(&skeleton_urdf(|_, xml| xml), Base::Floating).expect("the skeleton loads");
    model.check_joint_order(&EXO_JOINT_ORDER).expect("the skeleton has the exo's joints in order");
}

// -- MCAP motion files --------------------------------------------------------------------

#[test]
fn not_an_mcap_file() {
    let (e, msg) = motion_error("not_mcap.mcap");
    assert!(matches!(&e, MotionError::NotMcap { file } if file == &path("not_mcap.mcap")), "{e:?}");
    assert_names(&msg, &["not an MCAP file"]);
}

#[test]
fn truncated_mcap() {
    let (e, msg) = motion_error("truncated.mcap");
    assert!(matches!(e, MotionError::Truncated { .. }), "{e:?}");
    assert_names(&msg, &["truncated MCAP file"]);
}

#[test]
fn wrong_schema_on_a_channel() {
    let (e, msg) = motion_error("wrong_schema.mcap");
    match &e {
        MotionError::SchemaName { channel, expected, found, .. } => {
            assert_eq!(
                (channel.as_str(), *expected, found.as_str()),
                (SITTING_KNOT, "exo.motion.Knot", "exo.motion.Meta")
            );
        }
        e => panic!("expected SchemaName, got {e:?}"),
    }
    assert_names(&msg, &[SITTING_KNOT, "schema", "exo.motion.Knot", "exo.motion.Meta"]);
}

#[test]
fn wrong_schema_encoding_on_a_channel() {
    let (e, msg) = motion_error("wrong_encoding.mcap");
    let topic = "/motion/standing/bezier";
    assert!(
        matches!(&e, MotionError::Encoding { channel, what: "schema encoding", expected: "jsonschema", found, .. }
            if channel == topic && found == "protobuf"),
        "{e:?}"
    );
    assert_names(&msg, &[topic, "schema encoding", "jsonschema", "protobuf"]);
}

#[test]
fn missing_channel() {
    let (e, msg) = motion_error("missing_channel.mcap");
    let topic = "/motion/standing/virtual_constraints";
    assert!(matches!(&e, MotionError::MissingChannel { channel, .. } if channel == topic), "{e:?}");
    assert_names(&msg, &[topic, "missing"]);
}

#[test]
fn knot_with_17_coordinates() {
    let (e, msg) = motion_error("knot_q17.mcap");
    match &e {
        MotionError::Length { channel, index, field, expected, found, .. } => {
            assert_eq!((channel.as_str(), *index, field.as_str(), *expected, *found), (SITTING_KNOT, 1, "q", 18, 17));
        }
        e => panic!("expected Length, got {e:?}"),
    }
    assert_names(&msg, &[SITTING_KNOT, "message 1", "field q:", "expected 18", "found 17"]);
}

#[test]
fn knot_with_a_nan() {
    let (e, msg) = motion_error("knot_nan.mcap");
    match &e {
        MotionError::NonFinite { channel, index, field, value, .. } => {
            assert_eq!((channel.as_str(), *index, field.as_str()), (STANDING_KNOT, 1, "u[3]"));
            assert!(value.is_nan());
        }
        e => panic!("expected NonFinite, got {e:?}"),
    }
    assert_names(&msg, &[STANDING_KNOT, "message 1", "field u[3]", "not finite (NaN)"]);
}

#[test]
fn unsorted_knot_times() {
    let (e, msg) = motion_error("unsorted_times.mcap");
    match &e {
        MotionError::UnsortedKnots { channel, index, t, previous, .. } => {
            assert_eq!((channel.as_str(), *index), (STANDING_KNOT, 2));
            assert!(t < previous, "{t} after {previous}");
        }
        e => panic!("expected UnsortedKnots, got {e:?}"),
    }
    assert_names(&msg, &[STANDING_KNOT, "message 2", "field t", "not increasing"]);
}

#[test]
fn urdf_hash_mismatch() {
    // The file loads: the hash is checked against the model file on request.
    let m = Motion::load(path("urdf_hash_mismatch.mcap")).expect("the file itself is well-formed");
    let urdf = repo_root().join(&m.meta.urdf.file);
    let e = m.check_urdf(&urdf).expect_err("the nominal model is not the one recorded");
    let nominal = exo_control::motion::sha256_hex(&std::fs::read(&urdf).expect("the nominal URDF"));
    match &e {
        MotionError::UrdfMismatch { file, urdf: u, expected, found } => {
            assert_eq!(file, &path("urdf_hash_mismatch.mcap"));
            assert_eq!(u, &urdf);
            assert_eq!(expected, &bad_corpus::stale_urdf_sha256());
            assert_eq!(found, &nominal);
        }
        e => panic!("expected UrdfMismatch, got {e:?}"),
    }
    let msg = e.to_string();
    assert_names(&msg, &["urdf_hash_mismatch.mcap", "field urdf.sha256", "exo_nominal.urdf", &nominal]);
}

// -- URDF files ---------------------------------------------------------------------------

#[test]
fn urdf_not_xml() {
    let (e, msg) = urdf_error("not_xml.urdf");
    assert!(matches!(e, UrdfError::NotXml(_)), "{e:?}");
    assert_names(&msg, &["not well-formed XML", "1:1"]);
}

#[test]
fn urdf_truncated() {
    let (e, msg) = urdf_error("truncated.urdf");
    assert!(matches!(e, UrdfError::NotXml(_)), "{e:?}");
    assert_names(&msg, &["not well-formed XML"]);
}

#[test]
fn urdf_nan_inertia() {
    let (e, msg) = urdf_error("nan_inertia.urdf");
    assert!(
        matches!(&e, UrdfError::BadNumber { element, attribute, value, .. }
            if element == "link 'r_knee_link' <inertia>" && attribute == "iyy" && value == "NaN"),
        "{e:?}"
    );
    assert_names(&msg, &["r_knee_link", "<inertia>", "iyy=\"NaN\"", "finite"]);
}

#[test]
fn urdf_nan_origin() {
    let (e, msg) = urdf_error("nan_origin.urdf");
    assert!(
        matches!(&e, UrdfError::BadNumber { element, attribute, .. }
            if element == "joint 'l_knee' <origin>" && attribute == "xyz"),
        "{e:?}"
    );
    assert_names(&msg, &["joint 'l_knee'", "<origin>", "xyz=\"0 NaN -0.45\""]);
}

#[test]
fn urdf_missing_a_joint_of_the_exo() {
    // The file is a valid URDF; it is not the exo's: 17 coordinates, no left knee.
    let model = Model::from_urdf_file(path("missing_joint.urdf"), Base::Floating).expect("a valid URDF");
    assert_eq!(model.nq(), 17);
    let e = model.check_joint_order(&EXO_JOINT_ORDER).expect_err("the left knee is missing");
    assert!(matches!(e, DynError::JointOrder { index: 9, .. }), "{e:?}");
    assert_names(&e.to_string(), &["q index 9", "l_knee"]);
}
