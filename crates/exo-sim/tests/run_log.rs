//! `run.mcap` (outputs::run_log): a short real run written and read back.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use exo_control::controller::Controller;
use exo_control::sensing::{BaseEstimator, RawFrame};
use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_placement, Data, FrameId, Model};
use exo_sim::closed_loop::{simulate, Run, RunSettings};
use exo_sim::outputs::run_log::{
    self, BASE_FRAME, METADATA_NAME, RAW_SENSORS_TOPIC, TF_EVERY, TRACKING_EVERY, WORLD_FRAME,
};
use exo_sim::scenario::faults::{Encoders, Faults, ImuFault};
use exo_sim::scenario::Scenario;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh directory under the system's temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("exo-run-log-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The 0.3 s nominal run and its log, made once for every test.
fn fixture() -> &'static (Run, Vec<u8>) {
    static FIXTURE: OnceLock<(Run, Vec<u8>)> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let scenario = Scenario { duration: Some(0.3), ..Default::default() };
        let run = simulate(&root(), &scenario, &RunSettings::default(), &mut |_| {}).expect("simulate");
        let path = temp_dir("fixture").join("run.mcap");
        run_log::write(&run, &path, &root()).expect("write");
        let bytes = std::fs::read(&path).expect("read back");
        println!("run.mcap: {} samples, {} bytes", run.samples.len(), bytes.len());
        (run, bytes)
    })
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// Every message as (topic, schema name, log time, JSON).
fn messages(bytes: &[u8]) -> Vec<(String, String, u64, Value)> {
    mcap::MessageStream::new(bytes)
        .expect("mcap")
        .map(|m| {
            let m = m.expect("message");
            let schema = m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
            assert_eq!(m.channel.message_encoding, "json");
            let json: Value = serde_json::from_slice(&m.data).expect("json message");
            (m.channel.topic.clone(), schema, m.log_time, json)
        })
        .collect()
}

#[test]
fn channels_schemas_and_rates() {
    let (run, bytes) = fixture();
    let n = run.samples.len();
    assert_eq!(n, 300);
    let frames = Model::from_urdf_file(&run.plant_urdf, Base::Floating).expect("urdf").frames().len();
    let stages = run.samples.windows(2).filter(|w| (w[0].phase, w[0].domain) != (w[1].phase, w[1].domain)).count() + 1;
    let expected: BTreeMap<&str, (&str, usize)> = [
        ("/tf", ("foxglove.FrameTransform", n.div_ceil(TF_EVERY) * (frames + 1))),
        ("/joint_states", ("exo.run.JointState", n)),
        ("/contact_wrenches", ("exo.run.ContactWrenches", n)),
        ("/zmp", ("foxglove.Point3", n)),
        ("/com", ("foxglove.Point3", n)),
        ("/domain", ("exo.run.Domain", stages)),
        ("/qp", ("exo.run.Qp", n)),
        ("/tracking_error", ("exo.run.TrackingError", n.div_ceil(TRACKING_EVERY))),
        ("/robot_description", ("std_msgs/String", 1)),
        ("/pitch_acceleration", ("exo.run.PitchAcceleration", n)),
        ("/scene", ("foxglove.SceneUpdate", n.div_ceil(TF_EVERY))),
        (RAW_SENSORS_TOPIC, ("exo.run.RawSensorFrame", n)),
    ]
    .into_iter()
    .collect();

    let msgs = messages(bytes);
    let mut counts: BTreeMap<&str, (&str, usize)> = BTreeMap::new();
    for (topic, schema, _, _) in &msgs {
        let e = counts.entry(topic.as_str()).or_insert((schema.as_str(), 0));
        assert_eq!(e.0, schema, "{topic}: one schema");
        e.1 += 1;
    }
    assert_eq!(counts, expected);
    assert!(msgs.windows(2).all(|w| w[0].2 <= w[1].2), "log times must not decrease");
    assert_eq!(msgs.first().map(|m| m.2), Some(ns(run.samples[0].t)));
    assert_eq!(msgs.last().map(|m| m.2), Some(ns(run.samples[n - 1].t)));

    // Spot checks of the message layouts.
    let first = |topic: &str| msgs.iter().find(|m| m.0 == topic).map(|m| &m.3).expect(topic);
    let js = first("/joint_states");
    assert_eq!(js["name"].as_array().map(Vec::len), Some(12));
    assert_eq!(js["name"][0], exo_dynamics::EXO_JOINT_ORDER[6]);
    assert_eq!(js["position"][3].as_f64(), Some(run.samples[0].q[9]));
    assert_eq!(js["effort"][0].as_f64(), Some(run.samples[0].u[0]));
    let w = first("/contact_wrenches");
    assert_eq!(w["right_foot"]["force"]["z"].as_f64(), Some(run.samples[0].gamma[2]));
    assert_eq!(w["chair"]["force"]["z"].as_f64(), Some(run.samples[0].gamma[14]), "seated at t = 0");
    assert_eq!(first("/zmp")["z"].as_f64(), Some(0.0));
    assert_eq!(first("/domain")["phase"], "sitting");
    assert_eq!(first("/pitch_acceleration")["deg_s2"].as_f64(), Some(run.samples[0].qddot[4].to_degrees()));
}

/// A `/sensors/raw` message as (the `t` the controller was stepped at, the frame).
fn raw_of(m: &Value) -> (f64, RawFrame) {
    let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let arr = |key: &str| m[key].as_array().expect(key).iter().map(num).collect::<Vec<f64>>();
    let mut f = RawFrame {
        joints: arr("joints").try_into().expect("12 joints"),
        joint_rates: arr("joint_rates").try_into().expect("12 rates"),
        imu_angles: arr("imu_angles").try_into().expect("3 angles"),
        imu_rates: arr("imu_rates").try_into().expect("3 rates"),
        foot_forces: [[0.0; 4]; 2],
        seat_force: m["seat_force"].as_f64(),
        stamp: num(&m["stamp"]),
    };
    for (foot, read) in f.foot_forces.iter_mut().zip(m["foot_forces"].as_array().expect("feet")) {
        let read: Vec<f64> = read.as_array().expect("corners").iter().map(num).collect();
        *foot = read.try_into().expect("4 corners");
    }
    (num(&m["t"]), f)
}

/// `/sensors/raw` is what the controller read: with encoder and IMU faults (the base estimate
/// runs on the raw frame), the trace read back, through a fresh estimator anchored where the
/// plan puts the feet and a fresh controller, repeats the run's torques bit for bit. The motion
/// is pinned, so the plant's feet are put down where the plan's first knot has them (the
/// loop's estimator anchors them where the plant put them).
#[test]
fn the_raw_trace_replays_the_runs_controller() {
    let faults = Faults {
        encoders: Some(Encoders { counts: 1 << 17, filter_hz: Some(200.0) }),
        imu: ImuFault { noise_deg: 0.05, gyro_noise_deg_s: 0.1, bias_deg: 0.2 },
        ..Faults::default()
    };
    let motion_file = Some(root().join("trajectories/chair_to_stand.mcap"));
    let scenario = Scenario { faults, duration: Some(0.3), motion_file, ..Default::default() };
    let settings = RunSettings::default();
    let run = simulate(&root(), &scenario, &settings, &mut |_| {}).expect("simulate");
    let path = temp_dir("raw").join("run.mcap");
    run_log::write(&run, &path, &root()).expect("write");
    let trace: Vec<(f64, RawFrame)> = messages(&std::fs::read(&path).expect("read back"))
        .iter()
        .filter(|m| m.0 == RAW_SENSORS_TOPIC)
        .map(|m| raw_of(&m.3))
        .collect();
    assert_eq!(trace.len(), run.samples.len());
    let model = Model::from_urdf_file(root().join(&run.motion.meta.urdf.file), Base::Floating).expect("urdf");
    let plan = run.motion.plan().expect("plan");
    let mut est = BaseEstimator::from_plan(&model, &plan).expect("estimator");
    let mut ctrl = Controller::new(&model, &plan, &settings.controller).expect("controller");
    for (k, ((t, raw), s)) in trace.iter().zip(&run.samples).enumerate() {
        assert_eq!((*t, raw), (s.input.t, &s.input.raw), "tick {k}: the trace is the frame read");
        assert_ne!(raw.joints[..], s.q[6..], "tick {k}: the encoders are quantised");
        let sensors = est.sensors(&model, raw);
        assert_eq!(sensors, s.input.sensors, "tick {k}: the estimate is the loop's");
        let u = match ctrl.step(&sensors, *t) {
            Ok(c) => c.u,
            Err(_) => ctrl.command().u,
        };
        assert_eq!(u, s.u, "tick {k}");
    }
}

#[test]
fn tf_follows_the_state() {
    let (run, bytes) = fixture();
    let at: HashMap<u64, usize> = run.samples.iter().enumerate().map(|(k, s)| (ns(s.t), k)).collect();
    let tf: Vec<(u64, Value)> = messages(bytes).into_iter().filter(|m| m.0 == "/tf").map(|m| (m.2, m.3)).collect();
    let v3 =
        |v: &Value| Vector3::new(v["x"].as_f64().expect("x"), v["y"].as_f64().expect("y"), v["z"].as_f64().expect("z"));
    let mut bases = 0;
    for (t, m) in &tf {
        let stamp = m["timestamp"]["sec"].as_u64().expect("sec") * 1_000_000_000
            + m["timestamp"]["nsec"].as_u64().expect("nsec");
        assert_eq!(stamp, *t);
        assert!(m["parent_frame_id"].is_string() && m["rotation"]["w"].is_number());
        if m["child_frame_id"] == BASE_FRAME {
            assert_eq!(m["parent_frame_id"], WORLD_FRAME);
            let q = &run.samples[at[t]].q;
            assert_eq!(v3(&m["translation"]), Vector3::new(q[0], q[1], q[2]));
            bases += 1;
        }
    }
    assert_eq!(bases, run.samples.len().div_ceil(TF_EVERY));

    // At the last update, chaining each link's transforms up to the world gives its pose.
    let last = tf.last().map(|m| m.0).expect("tf");
    let mut tree: HashMap<String, (String, Vector3<f64>, UnitQuaternion<f64>)> = HashMap::new();
    for (_, m) in tf.iter().filter(|m| m.0 == last) {
        let r = &m["rotation"];
        let q = Quaternion::new(
            r["w"].as_f64().expect("w"),
            r["x"].as_f64().expect("x"),
            r["y"].as_f64().expect("y"),
            r["z"].as_f64().expect("z"),
        );
        let child = m["child_frame_id"].as_str().expect("child").to_string();
        let parent = m["parent_frame_id"].as_str().expect("parent").to_string();
        assert!(tree.insert(child, (parent, v3(&m["translation"]), UnitQuaternion::from_quaternion(q))).is_none());
    }
    let model = Model::from_urdf_file(&run.plant_urdf, Base::Floating).expect("urdf");
    let mut data = Data::new(&model);
    let q = run.samples[at[&last]].q;
    assert_eq!(tree["torso"].0, BASE_FRAME, "the URDF root hangs from the base");
    assert_eq!(tree["l_shank"].0, "l_thigh", "links hang from their URDF parent");
    for (k, frame) in model.frames().iter().enumerate() {
        let (mut p, mut r) = (Vector3::zeros(), UnitQuaternion::identity());
        let mut name = frame.name.as_str();
        while name != WORLD_FRAME {
            let (parent, tp, tr) = &tree[name];
            p = tr * p + tp;
            r = tr * r;
            name = parent;
        }
        let x = frame_placement(&model, &mut data, &q, FrameId(k)).expect("fk");
        assert!((p - x.translation).norm() < 1e-9, "{}: position", frame.name);
        assert!((r.to_rotation_matrix().into_inner() - x.rotation).norm() < 1e-9, "{}: rotation", frame.name);
    }
}

#[test]
fn metadata_names_the_urdf_relative_to_the_root() {
    let (run, bytes) = fixture();
    let metadata = |bytes: &[u8]| {
        let summary = mcap::Summary::read(bytes).expect("summary").expect("has a summary");
        assert_eq!(summary.metadata_indexes.len(), 1);
        let m = mcap::read::metadata(bytes, &summary.metadata_indexes[0]).expect("metadata");
        assert_eq!(m.name, METADATA_NAME);
        m.metadata
    };
    let m = metadata(bytes);
    assert_eq!(m["urdf"], "assets/urdf/exo_nominal.urdf");
    assert_eq!(m["motion"], "chair-to-stand");
    assert_eq!(m["user"], "nominal");
    assert_eq!(m["chair_height_m"].parse::<f64>().ok(), Some(run.chair_height));
    assert!(m.values().all(|v| !v.starts_with('/')), "no absolute path: {m:?}");

    // A URDF outside the root is named by its file name only.
    let path = temp_dir("outside").join("run.mcap");
    run_log::write(run, &path, &temp_dir("other-root")).expect("write");
    assert_eq!(metadata(&std::fs::read(&path).expect("read"))["urdf"], "exo_nominal.urdf");
}

/// Each `/scene` entity is in a frame that `/tf` has; the chair sits at the run's height;
/// `/robot_description` carries the plant's URDF. (That every `/scene` message is a
/// `foxglove.SceneUpdate` by Foxglove's published schema, vendored in tests/data/foxglove/, is
/// checked by tests/python/test_run_log.py, with Python's jsonschema.)
#[test]
fn the_scene_uses_tf_frames() {
    let (run, bytes) = fixture();
    let msgs = messages(bytes);
    let mut frames: std::collections::BTreeSet<String> = Default::default();
    for m in msgs.iter().filter(|m| m.0 == "/tf") {
        for key in ["parent_frame_id", "child_frame_id"] {
            frames.insert(m.3[key].as_str().expect(key).to_string());
        }
    }
    assert!(frames.contains(WORLD_FRAME));
    let scenes: Vec<&Value> = msgs.iter().filter(|m| m.0 == "/scene").map(|m| &m.3).collect();
    assert!(!scenes.is_empty());
    for (k, scene) in scenes.iter().enumerate() {
        for e in scene["entities"].as_array().expect("entities") {
            let frame = e["frame_id"].as_str().expect("frame_id");
            assert!(frames.contains(frame), "scene {k}, entity {}: frame {frame} not in /tf", e["id"]);
        }
    }
    // Seated at t = 0: a chair whose top is the run's chair, three force arrows (feet, seat).
    let first = scenes[0]["entities"].as_array().expect("entities");
    let entity = |id: &str| first.iter().find(|e| e["id"] == id).expect(id);
    let cube = &entity("chair")["cubes"][0];
    let top = cube["pose"]["position"]["z"].as_f64().unwrap() + cube["size"]["z"].as_f64().unwrap() / 2.0;
    assert!((top - run.chair_height).abs() < 1e-12, "seat top {top}");
    assert_eq!(entity("contact_forces")["arrows"].as_array().map(Vec::len), Some(3));
    assert!(entity("support_polygon")["lines"][0]["points"].as_array().is_some_and(|p| p.len() >= 3));
    let urdf = msgs.iter().find(|m| m.0 == "/robot_description").expect("the URDF");
    assert_eq!(urdf.3["data"].as_str(), Some(std::fs::read_to_string(&run.plant_urdf).expect("urdf").as_str()));
}

/// The whole nominal run (4.5 s simulated, ~2 s to run) stays a reasonable file.
#[test]
fn nominal_run_log_size() {
    let run = simulate(&root(), &Scenario::default(), &RunSettings::default(), &mut |_| {}).expect("simulate");
    let path = temp_dir("nominal").join("run.mcap");
    run_log::write(&run, &path, &root()).expect("write");
    let size = std::fs::metadata(&path).expect("size").len();
    println!("run.mcap: {} samples, {size} bytes", run.samples.len());
    assert!(size < 20_000_000);
}

/// `docs/foxglove-layout.json` plots and shows only topics the log has.
#[test]
fn the_foxglove_layout_names_the_logs_topics() {
    let (_, bytes) = fixture();
    let topics: std::collections::BTreeSet<String> = messages(bytes).into_iter().map(|m| m.0).collect();
    let path = root().join("docs/foxglove-layout.json");
    let layout: Value = serde_json::from_str(&std::fs::read_to_string(&path).expect("layout")).expect("layout json");
    let mut named = Vec::new();
    for (id, panel) in layout["configById"].as_object().expect("configById") {
        if let Some(paths) = panel["paths"].as_array() {
            for p in paths {
                let value = p["value"].as_str().expect("a plot path");
                named.push((id.clone(), value.split('.').next().unwrap_or_default().to_string()));
            }
        }
        for topic in panel["topics"].as_object().into_iter().flat_map(|t| t.keys()) {
            named.push((id.clone(), topic.clone()));
        }
        for layer in panel["layers"].as_object().into_iter().flat_map(|l| l.values()) {
            if let Some(topic) = layer["topic"].as_str() {
                named.push((id.clone(), topic.to_string()));
            }
        }
    }
    assert!(named.len() >= 10, "{named:?}");
    for (panel, topic) in named {
        assert!(topics.contains(&topic), "{panel}: {topic} is not in run.mcap");
    }
}
