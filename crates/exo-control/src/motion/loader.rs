//! [`Motion`]: a nominal motion read from its MCAP file, checked.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::at::{to_usize, At};
use super::checks::{check_bezier, check_knot, check_meta, check_vc, DomainInfo, MetaParts};
use super::domain::{Domain, Knot};
use super::error::MotionError;
use super::format::{
    bezier_topic, knot_topic, vc_topic, MESSAGE_ENCODING, META_TOPIC, SCHEMA_BEZIER, SCHEMA_ENCODING, SCHEMA_KNOT,
    SCHEMA_META, SCHEMA_VC,
};
use super::meta::Meta;
use super::records::{read_records, RawFile, RawMessage};
use super::wire::{WireBezier, WireKnot, WireMeta, WireVc};

/// A nominal motion loaded from its MCAP file.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// The file it was loaded from (as given).
    pub file: PathBuf,
    /// The meta message.
    pub meta: Meta,
    /// The domains, in order.
    pub domains: Vec<Domain>,
}

impl Motion {
    /// Load and check a motion file.
    pub fn load(path: impl AsRef<Path>) -> Result<Motion, MotionError> {
        let file = path.as_ref();
        let bytes = std::fs::read(file).map_err(|source| MotionError::Io { file: file.to_path_buf(), source })?;
        Motion::from_bytes(&bytes, file)
    }

    /// Check a motion file already in memory; `file` names it in errors.
    pub fn from_bytes(bytes: &[u8], file: impl AsRef<Path>) -> Result<Motion, MotionError> {
        let file = file.as_ref();
        let raw = read_records(bytes, file)?;
        parse(&raw, file)
    }

    /// Check that `urdf` is the model file the motion was made from (SHA-256 of its bytes).
    pub fn check_urdf(&self, urdf: impl AsRef<Path>) -> Result<(), MotionError> {
        let urdf = urdf.as_ref();
        let bytes = std::fs::read(urdf).map_err(|source| MotionError::UrdfIo { urdf: urdf.to_path_buf(), source })?;
        let found = sha256_hex(&bytes);
        if found != self.meta.urdf.sha256 {
            return Err(MotionError::UrdfMismatch {
                file: self.file.clone(),
                urdf: urdf.to_path_buf(),
                expected: self.meta.urdf.sha256.clone(),
                found,
            });
        }
        Ok(())
    }

    /// The domain of a name.
    pub fn domain(&self, name: &str) -> Option<&Domain> {
        self.domains.iter().find(|d| d.name == name)
    }

    /// Total duration, s.
    pub fn duration(&self) -> f64 {
        self.domains.last().map_or(0.0, |d| d.t_start + d.duration)
    }
}

/// SHA-256 of bytes, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in digest.iter() {
        use std::fmt::Write;
        // Writing to a String cannot fail.
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// The messages of a channel, after checking it exists with the right schema and encodings
/// (and, with `count`, the number of messages).
fn channel_messages<'r>(
    raw: &'r RawFile,
    file: &Path,
    topic: &str,
    schema: &'static str,
    count: Option<usize>,
) -> Result<&'r [RawMessage], MotionError> {
    let mut ids = raw.channels.iter().filter(|(_, c)| c.topic == topic).map(|(&id, _)| id);
    let id = ids
        .next()
        .ok_or_else(|| MotionError::MissingChannel { file: file.to_path_buf(), channel: topic.to_string() })?;
    if ids.next().is_some() {
        return Err(MotionError::DuplicateChannel { file: file.to_path_buf(), channel: topic.to_string() });
    }
    let ch = raw
        .channels
        .get(&id)
        .ok_or_else(|| MotionError::MissingChannel { file: file.to_path_buf(), channel: topic.to_string() })?;
    let (name, encoding) = match raw.schemas.get(&ch.schema_id) {
        Some((n, e)) => (n.as_str(), e.as_str()),
        None => ("(none)", ""),
    };
    if name != schema {
        return Err(MotionError::SchemaName {
            file: file.to_path_buf(),
            channel: topic.to_string(),
            expected: schema,
            found: name.to_string(),
        });
    }
    let encoding_err = |what, expected, found: &str| MotionError::Encoding {
        file: file.to_path_buf(),
        channel: topic.to_string(),
        what,
        expected,
        found: found.to_string(),
    };
    if encoding != SCHEMA_ENCODING {
        return Err(encoding_err("schema encoding", SCHEMA_ENCODING, encoding));
    }
    if ch.message_encoding != MESSAGE_ENCODING {
        return Err(encoding_err("message encoding", MESSAGE_ENCODING, &ch.message_encoding));
    }
    let messages = raw.messages.get(&id).map_or(&[][..], |m| m.as_slice());
    if let Some(expected) = count {
        if messages.len() != expected {
            return Err(MotionError::MessageCount {
                file: file.to_path_buf(),
                channel: topic.to_string(),
                expected,
                found: messages.len(),
            });
        }
    }
    Ok(messages)
}

/// The one message of a channel that must hold exactly one.
fn single_message<'r>(
    raw: &'r RawFile,
    file: &Path,
    topic: &str,
    schema: &'static str,
) -> Result<&'r RawMessage, MotionError> {
    channel_messages(raw, file, topic, schema, Some(1))?.first().ok_or_else(|| MotionError::MessageCount {
        file: file.to_path_buf(),
        channel: topic.to_string(),
        expected: 1,
        found: 0,
    })
}

fn parse(raw: &RawFile, file: &Path) -> Result<Motion, MotionError> {
    let meta_msg = single_message(raw, file, META_TOPIC, SCHEMA_META)?;
    let at = At { file, channel: META_TOPIC, index: 0 };
    let MetaParts { meta, domains: wire_domains } = check_meta(&at, at.parse::<WireMeta>(&meta_msg.data)?)?;

    let mut domains = Vec::with_capacity(wire_domains.len());
    for (i, (d, contacts, guard, zmp_polygon)) in wire_domains.into_iter().enumerate() {
        let info = DomainInfo {
            t_start: d.t_start.0,
            duration: d.duration.0,
            n_knots: to_usize(d.knots),
            wrench_len: contacts.iter().map(|c| c.dim()).sum(),
            bezier_degree: to_usize(d.bezier_degree),
            _name: &d.name,
        };
        let topic = knot_topic(&d.name);
        let msgs = channel_messages(raw, file, &topic, SCHEMA_KNOT, None)?;
        let vc_t = vc_topic(&d.name);
        let vc_msg = single_message(raw, file, &vc_t, SCHEMA_VC)?;
        let bz_t = bezier_topic(&d.name);
        let bz_msg = single_message(raw, file, &bz_t, SCHEMA_BEZIER)?;
        if msgs.len() != info.n_knots {
            return Err(MotionError::MessageCount {
                file: file.to_path_buf(),
                channel: topic,
                expected: info.n_knots,
                found: msgs.len(),
            });
        }
        let mut knots: Vec<Knot> = Vec::with_capacity(msgs.len());
        for (k, m) in msgs.iter().enumerate() {
            let at = At { file, channel: &topic, index: k };
            let previous = knots.last().map(|p| p.t);
            knots.push(check_knot(&at, at.parse::<WireKnot>(&m.data)?, &info, m.log_time, previous)?);
        }
        let at = At { file, channel: &vc_t, index: 0 };
        let virtual_constraints = check_vc(&at, at.parse::<WireVc>(&vc_msg.data)?)?;
        let at = At { file, channel: &bz_t, index: 0 };
        let bezier = check_bezier(&at, at.parse::<WireBezier>(&bz_msg.data)?, &info, &virtual_constraints.outputs)?;
        domains.push(Domain {
            index: i,
            t_start: info.t_start,
            duration: info.duration,
            contacts,
            guard,
            zmp_polygon,
            bezier_degree: info.bezier_degree,
            knots,
            virtual_constraints,
            bezier,
            name: d.name,
        });
    }
    Ok(Motion { file: file.to_path_buf(), meta, domains })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_abc() {
        assert_eq!(sha256_hex(b"abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    }
}
