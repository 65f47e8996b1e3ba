//! `run.mcap`: the closed-loop run as a Foxglove log, so that a run can be replayed in
//! Foxglove Studio (the URDF posed by `/tf` in the 3D panel) and plotted channel by channel.
//!
//! JSON messages with `jsonschema` schemas, the Foxglove well-known ones where one fits. The
//! log time of a message is its sample's time. Channels, at the 1 ms tick of a [`Run`]:
//! - `/tf` (`foxglove.FrameTransform`, every [`TF_EVERY`] samples): `world` -> `base_link`
//!   (the floating base, from q), `base_link` -> the URDF's root link, and every other link
//!   from its URDF parent link (forward kinematics of the plant's model);
//! - `/joint_states` (every sample): the 12 joints' position, velocity and commanded torque;
//! - `/contact_wrenches` (every sample): the feet's and the chair's wrenches (world axes; the
//!   chair `null` when standing);
//! - `/zmp`, `/com` (`foxglove.Point3`), `/qp` (status, iterations, fallback; every sample);
//! - `/pitch_acceleration` (every sample): the torso pitch acceleration, deg/s^2;
//! - `/tracking_error` (every [`TRACKING_EVERY`] samples): the stage's outputs y;
//! - `/domain`: one message at each change of stage or motion domain;
//! - `/sensors/raw` (every sample): what the controller read that tick, the raw sensor frame
//!   ([`exo_control::sensing::RawFrame`]) and the `t` it was stepped at: the trace that
//!   replays the run's controller (the processor-in-the-loop run, `scripts/pil`). Numbers are
//!   printed to round-trip exactly; a force that was not a number (a dropped-out sensor) is
//!   `null`;
//! - `/robot_description` (`std_msgs/String`-like `{data}`, once, at the first sample): the
//!   plant's URDF text, for Foxglove's URDF layer (source: topic);
//! - `/scene` (`foxglove.SceneUpdate`, every [`TF_EVERY`] samples, [`scene`]): the chair, the
//!   stage's support polygon, the ZMP and the contact forces, in `world`.
//!
//! The metadata record [`METADATA_NAME`] names the motion, the user, the chair height and the
//! plant's URDF relative to the repository root (for Foxglove's URDF layer).
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::Path;

use exo_dynamics::urdf::Base;
use exo_dynamics::{frame_placement, Data, FrameId, Model, Se3, EXO_JOINT_ORDER};
use mcap::records::{MessageHeader, Metadata};
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use serde_json::{json, Map, Value};

use super::WriteError;
use crate::closed_loop::{Run, Sample};
use crate::plants::ContactSet;
use exo_control::controller::{support_polygon, Phase};
use exo_control::plan::ZmpPolygon;

pub mod scene;

/// The topic of the plant's URDF text.
pub const ROBOT_DESCRIPTION_TOPIC: &str = "/robot_description";
/// The topic of the raw sensor frames the controller read.
pub const RAW_SENSORS_TOPIC: &str = "/sensors/raw";
/// The topic of the `foxglove.SceneUpdate` messages.
pub const SCENE_TOPIC: &str = "/scene";

/// Samples between two `/tf` updates (100 Hz at 1 ms): enough for the 3D view, and the
/// transforms are most of the file.
pub const TF_EVERY: usize = 10;
/// Samples between two `/tracking_error` messages (200 Hz at 1 ms).
pub const TRACKING_EVERY: usize = 5;
/// The fixed frame of `/tf`.
pub const WORLD_FRAME: &str = "world";
/// The floating base's frame in `/tf` (pose `q[0..6]`, ZYX Euler).
pub const BASE_FRAME: &str = "base_link";
/// The name of the metadata record describing the run.
pub const METADATA_NAME: &str = "exo_run";

/// Writes the Foxglove log of `run` to `path`. `root` is the repository root: the URDF is
/// named relative to it (only by its file name when it lies outside).
pub fn write(run: &Run, path: &Path, root: &Path) -> Result<(), WriteError> {
    let mut links = Links::load(&run.plant_urdf)?;
    let file = File::create(path).map_err(|source| WriteError::Io { path: path.to_path_buf(), source })?;
    let writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .library("exo-sim")
        .create(BufWriter::new(file))
        .map_err(mcap_err)?;
    let mut log = Log { writer, seq: 0 };

    let (int, string, number) = (json!({"type": "integer"}), json!({"type": "string"}), json!({"type": "number"}));
    let xyz = object(&[("x", number.clone()), ("y", number.clone()), ("z", number.clone())]);
    let numbers = json!({"type": "array", "items": number});
    let wrench = object(&[("force", xyz.clone()), ("moment", xyz.clone())]);
    let tf = log.channel(
        "/tf",
        "foxglove.FrameTransform",
        object(&[
            ("timestamp", object(&[("sec", int.clone()), ("nsec", int.clone())])),
            ("parent_frame_id", string.clone()),
            ("child_frame_id", string.clone()),
            ("translation", xyz.clone()),
            (
                "rotation",
                object(&[("x", number.clone()), ("y", number.clone()), ("z", number.clone()), ("w", number.clone())]),
            ),
        ]),
    )?;
    let joints = log.channel(
        "/joint_states",
        "exo.run.JointState",
        object(&[
            ("name", json!({"type": "array", "items": string})),
            ("position", numbers.clone()),
            ("velocity", numbers.clone()),
            ("effort", numbers.clone()),
        ]),
    )?;
    let wrenches = log.channel(
        "/contact_wrenches",
        "exo.run.ContactWrenches",
        object(&[
            ("contacts", string.clone()),
            ("right_foot", wrench.clone()),
            ("left_foot", wrench),
            ("chair", json!({"type": ["object", "null"], "properties": {"force": xyz}})),
        ]),
    )?;
    let zmp = log.channel("/zmp", "foxglove.Point3", xyz.clone())?;
    let com = log.channel("/com", "foxglove.Point3", xyz)?;
    let domain = log.channel(
        "/domain",
        "exo.run.Domain",
        object(&[
            ("t", json!({"type": "number"})),
            ("phase", string.clone()),
            ("domain", int.clone()),
            ("abort", json!({"type": ["string", "null"]})),
        ]),
    )?;
    let qp = log.channel(
        "/qp",
        "exo.run.Qp",
        object(&[
            ("status", string.clone()),
            ("iterations", int.clone()),
            ("fallback", string),
            ("fault", json!({"type": "boolean"})),
        ]),
    )?;
    let tracking =
        log.channel("/tracking_error", "exo.run.TrackingError", object(&[("ny", int), ("y", numbers.clone())]))?;
    let pitch = log.channel(
        "/pitch_acceleration",
        "exo.run.PitchAcceleration",
        object(&[("deg_s2", json!({"type": "number"}))]),
    )?;
    let raw = log.channel(
        RAW_SENSORS_TOPIC,
        "exo.run.RawSensorFrame",
        object(&[
            ("t", number.clone()),
            ("stamp", number.clone()),
            ("joints", numbers.clone()),
            ("joint_rates", numbers.clone()),
            ("imu_angles", numbers.clone()),
            ("imu_rates", numbers.clone()),
            (
                "foot_forces",
                json!({"type": "array", "items": {"type": "array", "items": {"type": ["number", "null"]}}}),
            ),
            ("seat_force", json!({"type": ["number", "null"]})),
        ]),
    )?;
    let description =
        log.channel(ROBOT_DESCRIPTION_TOPIC, "std_msgs/String", object(&[("data", json!({"type": "string"}))]))?;
    let scene_id = log
        .writer
        .add_schema("foxglove.SceneUpdate", "jsonschema", scene::SCENE_UPDATE_SCHEMA.as_bytes())
        .map_err(mcap_err)?;
    let scene_channel = log.writer.add_channel(scene_id, SCENE_TOPIC, "json", &BTreeMap::new()).map_err(mcap_err)?;
    let meta = &run.motion.meta;
    let polygons = [ZmpPolygon::SpBothOpt, ZmpPolygon::SpFeetOpt].map(|p| support_polygon(&meta.support_polygons, p));
    let mut seat = None;

    let mut stage = None;
    for (k, s) in run.samples.iter().enumerate() {
        if k == 0 {
            log.put(description, s.t, &json!({"data": links.urdf}))?;
        }
        if k % TF_EVERY == 0 {
            for (parent, child, x) in links.transforms(s)? {
                log.put(tf, s.t, &transform(s.t, parent, child, &x))?;
            }
            let [right, left, sitting] = links.contact_points(s)?;
            let seat = *seat.get_or_insert([sitting[0], sitting[1], run.chair_height]);
            let g = &s.gamma;
            let chair = if s.contacts == ContactSet::Sitting { [g[12], g[13], g[14]] } else { [0.0; 3] };
            let state = scene::SceneState {
                t: s.t,
                seat,
                polygon: polygons[usize::from(!matches!(s.phase, Phase::Sitting | Phase::Stand1))],
                zmp: s.zmp,
                forces: [([g[0], g[1], g[2]], right), ([g[6], g[7], g[8]], left), (chair, sitting)],
            };
            log.put(scene_channel, s.t, &scene::scene_update(&state))?;
        }
        let msg = json!({"name": EXO_JOINT_ORDER[6..], "position": s.q[6..], "velocity": s.qdot[6..], "effort": s.u});
        log.put(joints, s.t, &msg)?;
        let g = &s.gamma;
        let chair = if s.contacts == ContactSet::Sitting { json!({"force": point(&g[12..15])}) } else { Value::Null };
        let msg = json!({
            "contacts": format!("{:?}", s.contacts).to_lowercase(),
            "right_foot": {"force": point(&g[0..3]), "moment": point(&g[3..6])},
            "left_foot": {"force": point(&g[6..9]), "moment": point(&g[9..12])},
            "chair": chair,
        });
        log.put(wrenches, s.t, &msg)?;
        log.put(zmp, s.t, &point(&[s.zmp[0], s.zmp[1], 0.0]))?;
        log.put(com, s.t, &point(&s.com))?;
        let msg = json!({
            "status": s.status.to_string(), "iterations": s.iterations, "fallback": s.fallback.name(), "fault": s.fault,
        });
        log.put(qp, s.t, &msg)?;
        log.put(pitch, s.t, &json!({"deg_s2": s.qddot[4].to_degrees()}))?;
        log.put(raw, s.t, &raw_frame(s))?;
        if k % TRACKING_EVERY == 0 {
            log.put(tracking, s.t, &json!({"ny": s.ny, "y": s.y[..s.ny.min(s.y.len())]}))?;
        }
        let aborted = s.abort.map(|a| (a.reason, a.mode));
        if stage != Some((s.phase, s.domain, aborted)) {
            stage = Some((s.phase, s.domain, aborted));
            let abort = s.abort.map(|a| format!("{}:{}", a.reason.name(), a.mode.name()));
            log.put(domain, s.t, &json!({"t": s.t, "phase": s.phase.name(), "domain": s.domain, "abort": abort}))?;
        }
    }

    let urdf = relative_to(&run.plant_urdf, root);
    let user = match &run.scenario.user {
        crate::scenario::UserChoice::Named(n) => n.clone(),
        crate::scenario::UserChoice::Path(_) => urdf.clone(),
    };
    // The motion tracked: the pinned file, or the library cells and their weights.
    let motion_file = match (&run.scenario.motion_file, &run.plan) {
        (Some(f), _) => relative_to(f, root),
        (None, Some(p)) => {
            p.cells.iter().map(|c| format!("{} x {:.3}", c.file, c.weight)).collect::<Vec<_>>().join(" + ")
        }
        (None, None) => run.scenario.motion.file().to_string(),
    };
    let fields = [
        ("motion", run.scenario.motion.name().to_string()),
        ("motion_file", motion_file),
        ("user", user),
        ("chair_height_m", format!("{}", run.chair_height)),
        ("urdf", urdf),
        ("samples", run.samples.len().to_string()),
    ];
    let metadata = fields.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    log.writer.write_metadata(&Metadata { name: METADATA_NAME.into(), metadata }).map_err(mcap_err)?;
    log.writer.finish().map_err(mcap_err)?;
    log.writer.into_inner().flush().map_err(|source| WriteError::Io { path: path.to_path_buf(), source })
}

/// The `/sensors/raw` message of a sample.
fn raw_frame(s: &Sample) -> Value {
    let (t, r) = (s.input.t, &s.input.raw);
    json!({
        "t": t,
        "stamp": r.stamp,
        "joints": r.joints,
        "joint_rates": r.joint_rates,
        "imu_angles": r.imu_angles,
        "imu_rates": r.imu_rates,
        "foot_forces": r.foot_forces,
        "seat_force": r.seat_force,
    })
}

fn mcap_err(e: mcap::McapError) -> WriteError {
    WriteError::Mcap(e.to_string())
}

/// A JSON-schema object with the given properties.
fn object(fields: &[(&str, Value)]) -> Value {
    let properties: Map<String, Value> = fields.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
    json!({"type": "object", "properties": properties})
}

/// `{x, y, z}` of the first three entries of `v` (a `foxglove.Point3` / `Vector3`).
fn point(v: &[f64]) -> Value {
    json!({"x": v[0], "y": v[1], "z": v[2]})
}

/// A log time in ns (negative or NaN times clamp to 0).
fn time_ns(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// A `foxglove.FrameTransform`: the pose `x` of `child` in `parent` at time `t`.
fn transform(t: f64, parent: &str, child: &str, x: &Se3) -> Value {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(x.rotation));
    let ns = time_ns(t);
    json!({
        "timestamp": {"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000},
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": point(x.translation.as_slice()),
        "rotation": {"x": q.i, "y": q.j, "z": q.k, "w": q.w},
    })
}

/// The MCAP writer and the running message counter.
struct Log {
    writer: mcap::Writer<BufWriter<File>>,
    seq: u32,
}

impl Log {
    /// Adds topic `topic` with the JSON schema `def` named `schema`; returns its channel id.
    fn channel(&mut self, topic: &str, schema: &str, mut def: Value) -> Result<u16, WriteError> {
        if let Value::Object(m) = &mut def {
            m.insert("title".into(), schema.into());
        }
        let id = self.writer.add_schema(schema, "jsonschema", def.to_string().as_bytes()).map_err(mcap_err)?;
        self.writer.add_channel(id, topic, "json", &BTreeMap::new()).map_err(mcap_err)
    }

    /// Writes `msg` on `channel` at time `t`.
    fn put(&mut self, channel: u16, t: f64, msg: &Value) -> Result<(), WriteError> {
        self.seq = self.seq.wrapping_add(1);
        let ns = time_ns(t);
        let header = MessageHeader { channel_id: channel, sequence: self.seq, log_time: ns, publish_time: ns };
        self.writer.write_to_known_channel(&header, msg.to_string().as_bytes()).map_err(mcap_err)
    }
}

/// The plant's links as `/tf` frames: each is published in its URDF parent link, because
/// Foxglove's URDF layer adds every joint's parent -> child transform itself and a second
/// parent (say `world`) would re-parent the link.
struct Links {
    model: Model,
    data: Data,
    /// The URDF's text.
    urdf: String,
    /// The right sole, the left sole and the sitting point: where the contact forces act.
    contacts: [FrameId; 3],
    /// The frame's URDF parent (a frame index), `None` for the root link (in `base_link`).
    parents: Vec<Option<usize>>,
}

impl Links {
    fn load(urdf: &Path) -> Result<Links, WriteError> {
        let text =
            std::fs::read_to_string(urdf).map_err(|source| WriteError::Io { path: urdf.to_path_buf(), source })?;
        let model = Model::from_urdf_str(&text, Base::Floating)
            .map_err(|e| WriteError::Mcap(format!("{}: {e}", urdf.display())))?;
        let by_name = urdf_parents(&text);
        let index: HashMap<&str, usize> =
            model.frames().iter().enumerate().map(|(k, f)| (f.name.as_str(), k)).collect();
        let parents = model
            .frames()
            .iter()
            .map(|f| by_name.get(f.name.as_str()).and_then(|p| index.get(p.as_str())).copied())
            .collect();
        let data = Data::new(&model);
        let mut contacts = [FrameId(0); 3];
        for (c, name) in contacts.iter_mut().zip(["r_sole", "l_sole", "sitting_point"]) {
            *c = model
                .frame_id(name)
                .ok_or_else(|| WriteError::Mcap(format!("{}: no frame `{name}`", urdf.display())))?;
        }
        Ok(Links { model, data, urdf: text, contacts, parents })
    }

    /// The world positions of the right sole, the left sole and the sitting point at sample `s`.
    fn contact_points(&mut self, s: &Sample) -> Result<[[f64; 3]; 3], WriteError> {
        let mut out = [[0.0; 3]; 3];
        for (o, id) in out.iter_mut().zip(self.contacts) {
            let p = frame_placement(&self.model, &mut self.data, &s.q, id)
                .map_err(|e| WriteError::Mcap(format!("kinematics at t = {}: {e}", s.t)))?
                .translation;
            *o = [p.x, p.y, p.z];
        }
        Ok(out)
    }

    /// The `(parent, child, pose of child in parent)` transforms of sample `s`.
    fn transforms(&mut self, s: &Sample) -> Result<Vec<(&str, &str, Se3)>, WriteError> {
        let q = &s.q;
        let rotation = UnitQuaternion::from_euler_angles(q[5], q[4], q[3]).to_rotation_matrix().into_inner();
        let base = Se3::new(rotation, Vector3::new(q[0], q[1], q[2]));
        let poses = (0..self.model.frames().len())
            .map(|k| frame_placement(&self.model, &mut self.data, q, FrameId(k)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| WriteError::Mcap(format!("kinematics at t = {}: {e}", s.t)))?;
        let frames = self.model.frames();
        let mut out = Vec::with_capacity(frames.len() + 1);
        out.push((WORLD_FRAME, BASE_FRAME, base));
        for (k, frame) in frames.iter().enumerate() {
            let (name, parent) = match self.parents[k] {
                Some(p) => (frames[p].name.as_str(), poses[p]),
                None => (BASE_FRAME, base),
            };
            out.push((name, frame.name.as_str(), parent.inverse().compose(&poses[k])));
        }
        Ok(out)
    }
}

/// The URDF parent link of every child link, from the `<joint>` elements of `text` (comments
/// skipped). A link it misses is published in `base_link` instead (still the right pose).
fn urdf_parents(text: &str) -> HashMap<String, String> {
    let mut clean = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("<!--") {
        clean.push_str(&rest[..start]);
        rest = rest[start..].find("-->").map_or("", |end| &rest[start + end + 3..]);
    }
    clean.push_str(rest);
    let mut out = HashMap::new();
    for joint in clean.split("<joint").skip(1) {
        let joint = joint.split("</joint>").next().unwrap_or_default();
        if let (Some(parent), Some(child)) = (link_attribute(joint, "<parent"), link_attribute(joint, "<child")) {
            out.insert(child.to_string(), parent.to_string());
        }
    }
    out
}

/// The `link="..."` attribute of the first `tag` element in `text`.
fn link_attribute<'a>(text: &'a str, tag: &str) -> Option<&'a str> {
    let rest = &text[text.find(tag)? + tag.len()..];
    let element = &rest[..rest.find('>')?];
    let value = element[element.find("link")? + "link".len()..].trim_start().strip_prefix('=')?.trim_start();
    let quote = value.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = &value[1..];
    Some(&value[..value.find(quote)?])
}

/// `path` relative to `root`, `/`-separated; only its file name when it is not under `root`
/// (the log must not carry this machine's absolute paths).
fn relative_to(path: &Path, root: &Path) -> String {
    let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    match canonical(path).strip_prefix(canonical(root)) {
        Ok(rel) => rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/"),
        Err(_) => path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
    }
}
