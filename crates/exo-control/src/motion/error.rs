//! [`MotionError`]: what is wrong with a motion file, and where.

use std::path::PathBuf;

use mcap::McapError;

/// What is wrong with a motion file, and where.
///
/// `channel` is the MCAP topic, `index` the message's position in its channel (0 for the
/// single-message channels), `field` a path such as `q[3]` or `domains[1].guard`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    /// The file cannot be read.
    #[error("{}: cannot read the motion file: {source}", .file.display())]
    Io {
        /// The motion file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file does not start with the MCAP magic.
    #[error("{}: not an MCAP file (no MCAP magic at its start)", .file.display())]
    NotMcap {
        /// The motion file.
        file: PathBuf,
    },
    /// The file ends inside a record or before its footer and end magic.
    #[error("{}: truncated MCAP file ({source})", .file.display())]
    Truncated {
        /// The motion file.
        file: PathBuf,
        /// What the MCAP reader found.
        source: McapError,
    },
    /// The MCAP records are malformed (bad CRC, bad record, unsupported compression, ...).
    #[error("{}: corrupt MCAP file: {source}", .file.display())]
    Corrupt {
        /// The motion file.
        file: PathBuf,
        /// What the MCAP reader found.
        source: McapError,
    },
    /// A length-prefixed field of a header, schema or channel record declares more bytes than
    /// the record has left.
    #[error("{}: corrupt MCAP file: {record} record, field {field}: {declared} bytes declared, {available} left in the record", .file.display())]
    FieldPastRecordEnd {
        /// The motion file.
        file: PathBuf,
        /// `header`, `schema` or `channel`.
        record: &'static str,
        /// The field (`name`, `topic`, `metadata`...; `... length` for its length prefix).
        field: &'static str,
        /// The bytes the field declares.
        declared: u64,
        /// The bytes left in the record.
        available: u64,
    },
    /// A channel the format requires is not in the file.
    #[error("{}: channel {channel}: missing", .file.display())]
    MissingChannel {
        /// The motion file.
        file: PathBuf,
        /// The missing topic.
        channel: String,
    },
    /// Two channels have the same topic.
    #[error("{}: channel {channel}: more than one channel has this topic", .file.display())]
    DuplicateChannel {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
    },
    /// A channel's schema is not the one the format gives it.
    #[error("{}: channel {channel}, field schema: expected schema `{expected}`, found `{found}`", .file.display())]
    SchemaName {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
        /// The schema name the format requires.
        expected: &'static str,
        /// The schema name in the file (`(none)` for a channel without schema).
        found: String,
    },
    /// A channel's schema or message encoding is not JSON Schema / JSON.
    #[error("{}: channel {channel}, field {what}: expected `{expected}`, found `{found}`", .file.display())]
    Encoding {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
        /// `schema encoding` or `message encoding`.
        what: &'static str,
        /// The required encoding.
        expected: &'static str,
        /// The encoding in the file.
        found: String,
    },
    /// A channel has the wrong number of messages.
    #[error("{}: channel {channel}: expected {expected} message(s), found {found}", .file.display())]
    MessageCount {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
        /// Messages required.
        expected: usize,
        /// Messages found.
        found: usize,
    },
    /// A message is not valid JSON, lacks a field or has a field of the wrong type.
    #[error("{}: channel {channel}, message {index}{}: {reason}", .file.display(), field_part(.field))]
    Json {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
        /// The message's position in its channel.
        index: usize,
        /// Where in the message (empty: the message as a whole).
        field: String,
        /// What the JSON parser said.
        reason: String,
    },
    /// An array has the wrong number of elements.
    #[error("{}: channel {channel}, message {index}, field {field}: expected {expected} values, found {found}", .file.display())]
    Length {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
        /// The message's position in its channel.
        index: usize,
        /// The array.
        field: String,
        /// Elements required.
        expected: usize,
        /// Elements found.
        found: usize,
    },
    /// A number is NaN or infinite.
    #[error("{}: channel {channel}, message {index}, field {field}: not finite ({value})", .file.display())]
    NonFinite {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
        /// The message's position in its channel.
        index: usize,
        /// The element, e.g. `q[3]`.
        field: String,
        /// The value.
        value: f64,
    },
    /// A knot's time is not after the previous knot's.
    #[error("{}: channel {channel}, message {index}, field t: knot times are not increasing: {t} after {previous}", .file.display())]
    UnsortedKnots {
        /// The motion file.
        file: PathBuf,
        /// The knot topic.
        channel: String,
        /// The knot.
        index: usize,
        /// Its time, s.
        t: f64,
        /// The previous knot's time, s.
        previous: f64,
    },
    /// The meta's joint names are not exo-dynamics' [`EXO_JOINT_ORDER`](exo_dynamics::EXO_JOINT_ORDER).
    #[error("{}: channel /motion/meta, message 0, field q_names[{index}]: expected `{expected}` (EXO_JOINT_ORDER), found `{found}`", .file.display())]
    JointNames {
        /// The motion file.
        file: PathBuf,
        /// The first coordinate that differs.
        index: usize,
        /// Its name in EXO_JOINT_ORDER.
        expected: &'static str,
        /// Its name in the file.
        found: String,
    },
    /// Any other inconsistency (a value out of range, times that do not agree, ...).
    #[error("{}: channel {channel}, message {index}, field {field}: {reason}", .file.display())]
    Invalid {
        /// The motion file.
        file: PathBuf,
        /// The topic.
        channel: String,
        /// The message's position in its channel.
        index: usize,
        /// The field.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The model file is not the one the motion was made from.
    #[error("{}: channel /motion/meta, message 0, field urdf.sha256: the motion was made from a model with SHA-256 {expected}, {} has {found}", .file.display(), .urdf.display())]
    UrdfMismatch {
        /// The motion file.
        file: PathBuf,
        /// The model file checked.
        urdf: PathBuf,
        /// The hash the motion records.
        expected: String,
        /// The model file's hash.
        found: String,
    },
    /// The model file to check against cannot be read.
    #[error("{}: cannot read the model file: {source}", .urdf.display())]
    UrdfIo {
        /// The model file.
        urdf: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// `, field F` for a non-empty field path.
fn field_part(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!(", field {field}")
    }
}
