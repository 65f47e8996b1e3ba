//! The MCAP records of a motion file: schemas, channels and messages, read hardened against
//! malformed lengths.

use std::collections::HashMap;
use std::path::Path;

use mcap::records::{op, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::McapError;

use super::error::MotionError;
use super::format::MAX_RECORD_BYTES;

// -- MCAP records -----------------------------------------------------------------------

pub(super) struct RawChannel {
    pub(super) topic: String,
    pub(super) schema_id: u16,
    pub(super) message_encoding: String,
}

pub(super) struct RawMessage {
    pub(super) log_time: u64,
    pub(super) data: Vec<u8>,
}

pub(super) struct RawFile {
    /// id -> (name, encoding)
    pub(super) schemas: HashMap<u16, (String, String)>,
    pub(super) channels: HashMap<u16, RawChannel>,
    /// channel id -> messages in file order
    pub(super) messages: HashMap<u16, Vec<RawMessage>>,
}

pub(super) fn read_records(bytes: &[u8], file: &Path) -> Result<RawFile, MotionError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(MotionError::NotMcap { file: file.to_path_buf() });
    }
    let mcap_err = |source: McapError| match source {
        McapError::UnexpectedEof | McapError::BadMagic | McapError::BadFooter => {
            MotionError::Truncated { file: file.to_path_buf(), source }
        }
        source => MotionError::Corrupt { file: file.to_path_buf(), source },
    };
    let conflict = |what: &str, id: u16| MotionError::Corrupt {
        file: file.to_path_buf(),
        source: McapError::ConflictingChannels(format!("{what} id {id} is defined twice, differently")),
    };
    check_uncompressed_chunks(bytes).map_err(mcap_err)?;
    let mut raw = RawFile { schemas: HashMap::new(), channels: HashMap::new(), messages: HashMap::new() };
    for record in Records::new(bytes) {
        let record = record.map_err(|e| match e {
            RecordError::Mcap(source) => mcap_err(source),
            RecordError::Field(f) => MotionError::FieldPastRecordEnd {
                file: file.to_path_buf(),
                record: f.record,
                field: f.field,
                declared: f.declared,
                available: f.available,
            },
        })?;
        match record {
            Record::Schema { header, .. } => {
                let entry = (header.name, header.encoding);
                if let Some(old) = raw.schemas.get(&header.id) {
                    if *old != entry {
                        return Err(conflict("schema", header.id));
                    }
                }
                raw.schemas.insert(header.id, entry);
            }
            Record::Channel(c) => {
                if let Some(old) = raw.channels.get(&c.id) {
                    if old.topic != c.topic
                        || old.schema_id != c.schema_id
                        || old.message_encoding != c.message_encoding
                    {
                        return Err(conflict("channel", c.id));
                    }
                }
                let channel =
                    RawChannel { topic: c.topic, schema_id: c.schema_id, message_encoding: c.message_encoding };
                raw.channels.insert(c.id, channel);
            }
            Record::Message { header, data } => {
                if !raw.channels.contains_key(&header.channel_id) {
                    return Err(MotionError::Corrupt {
                        file: file.to_path_buf(),
                        source: McapError::UnknownChannel(header.sequence, header.channel_id),
                    });
                }
                let message = RawMessage { log_time: header.log_time, data: data.into_owned() };
                raw.messages.entry(header.channel_id).or_default().push(message);
            }
            _ => {}
        }
    }
    Ok(raw)
}

/// The header, schema, channel and message records of an MCAP file, chunks decompressed and flattened,
/// as `mcap::read::ChunkFlattener` gives them (chunk CRCs checked), but hardened against three
/// defects of mcap 0.26 that `fuzz/` (target `motion`) found, each from a declared length:
/// - a record length near `u64::MAX` is added to the record header's size (an overflow panic
///   with overflow checks on), and a chunk record's declared length is reserved before it is
///   decompressed (an allocation of up to 2^64 bytes, which aborts): every record's length is
///   bounded by [`MAX_RECORD_BYTES`];
/// - a string's or a map's u32 length prefix is allocated before the bytes are read (up to
///   4 GiB for a 7-byte record): the length-prefixed fields of header, schema and channel
///   records are checked against the record's size first ([`check_fields`]), and the other
///   records (indexes, statistics, attachments, metadata: nothing the loader reads) are skipped
///   unparsed;
/// - a record of an uncompressed chunk that runs past the chunk's end underflows the reader's
///   count of the chunk's bytes left (an overflow panic with overflow checks on; without them the
///   reader reads on past the chunk): [`check_uncompressed_chunks`] runs first.
struct Records<'a> {
    bytes: &'a [u8],
    reader: LinearReader,
}

/// Why [`Records`] stopped.
enum RecordError {
    Mcap(McapError),
    Field(FieldPastEnd),
}

impl<'a> Records<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        let options =
            LinearReaderOptions::default().with_validate_chunk_crcs(true).with_record_length_limit(MAX_RECORD_BYTES);
        Records { bytes, reader: LinearReader::new_with_options(options) }
    }
}

impl Iterator for Records<'_> {
    type Item = Result<Record<'static>, RecordError>;

    fn next(&mut self) -> Option<Self::Item> {
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let (head, rest) = self.bytes.split_at(need.min(self.bytes.len()));
                    self.reader.insert(head.len()).copy_from_slice(head);
                    self.reader.notify_read(head.len());
                    self.bytes = rest;
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    if !matches!(opcode, op::HEADER | op::SCHEMA | op::CHANNEL | op::MESSAGE) {
                        continue;
                    }
                    if let Err(e) = check_fields(opcode, data) {
                        return Some(Err(RecordError::Field(e)));
                    }
                    return Some(mcap::parse_record(opcode, data).map(Record::into_owned).map_err(RecordError::Mcap));
                }
                Err(e) => return Some(Err(RecordError::Mcap(e))),
            }
        }
        None
    }
}

/// Checks that the records of every uncompressed chunk end within the chunk (see [`Records`]);
/// a record that does not is [`McapError::UnexpectedEoc`], "chunk ended in the middle of a
/// record". The reader streams a chunk's records from the file whether or not the file holds
/// the whole chunk, so a chunk cut short by the file's end is checked as far as it goes.
/// Anything else malformed ends the check quietly: the reader reports it.
fn check_uncompressed_chunks(bytes: &[u8]) -> Result<(), McapError> {
    /// The first `n` bytes of `x` (a u64 length from the file) and the rest, or all of `x`.
    fn split(x: &[u8], n: u64) -> (&[u8], &[u8]) {
        usize::try_from(n).ok().and_then(|n| x.split_at_checked(n)).unwrap_or((x, &[]))
    }
    /// A record's opcode and declared length, and the bytes after them.
    fn header(x: &[u8]) -> Option<(u8, u64, &[u8])> {
        let (&opcode, x) = x.split_first()?;
        let (len, x) = x.split_first_chunk::<8>()?;
        Some((opcode, u64::from_le_bytes(*len), x))
    }
    let mut rest = bytes.get(mcap::MAGIC.len()..).unwrap_or_default();
    while let Some((opcode, len, x)) = header(rest) {
        let (body, next) = split(x, len);
        match opcode {
            op::FOOTER => break,
            op::CHUNK => check_chunk_records(body)?,
            _ => {}
        }
        rest = next;
    }
    Ok(())
}

/// [`check_uncompressed_chunks`] for one chunk record's body (as much of it as the file has):
/// after the message start and end times, the uncompressed size and CRC (28 bytes), the
/// compression string and the records' size, the records.
fn check_chunk_records(chunk: &[u8]) -> Result<(), McapError> {
    let fields = || -> Option<(&[u8], u64, &[u8])> {
        let (_, x) = chunk.split_at_checked(28)?;
        let (compression_len, x) = x.split_first_chunk::<4>()?;
        let (compression, x) = x.split_at_checked(usize::try_from(u32::from_le_bytes(*compression_len)).ok()?)?;
        let (size, x) = x.split_first_chunk::<8>()?;
        Some((compression, u64::from_le_bytes(*size), x))
    };
    let Some((compression, mut left, mut x)) = fields() else { return Ok(()) };
    if !compression.is_empty() {
        return Ok(());
    }
    // Each record's opcode (1 byte), length (8) and body must fit in what is left of the chunk.
    while left > 0 {
        let Some((_, y)) = x.split_first() else { return Ok(()) };
        let Some((len, y)) = y.split_first_chunk::<8>() else { return Ok(()) };
        let len = u64::from_le_bytes(*len);
        match len.checked_add(9) {
            Some(n) if n <= left => left -= n,
            _ => return Err(McapError::UnexpectedEoc),
        }
        match usize::try_from(len).ok().and_then(|n| y.get(n..)) {
            Some(y) => x = y,
            None => return Ok(()),
        }
    }
    Ok(())
}

/// A length-prefixed field that declares more bytes than its record has left.
struct FieldPastEnd {
    record: &'static str,
    field: &'static str,
    declared: u64,
    available: u64,
}

/// The fields of a record body, read front to back, each checked against what is left.
struct Fields<'a> {
    record: &'static str,
    rest: &'a [u8],
}

impl<'a> Fields<'a> {
    /// The next `n` bytes.
    fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], FieldPastEnd> {
        let (head, rest) = self.rest.split_at_checked(n).ok_or(FieldPastEnd {
            record: self.record,
            field,
            declared: n as u64,
            available: self.rest.len() as u64,
        })?;
        self.rest = rest;
        Ok(head)
    }

    /// A field of a u32 length and that many bytes (an MCAP string, byte array or map).
    fn prefixed(&mut self, field: &'static str, prefix: &'static str) -> Result<&'a [u8], FieldPastEnd> {
        let (len, rest) = self.rest.split_first_chunk::<4>().ok_or(FieldPastEnd {
            record: self.record,
            field: prefix,
            declared: 4,
            available: self.rest.len() as u64,
        })?;
        self.rest = rest;
        self.take(u32::from_le_bytes(*len) as usize, field)
    }
}

/// Checks that every length-prefixed field of a header, schema or channel record fits in the
/// record (the MCAP specification's layouts); a message record has none.
fn check_fields(opcode: u8, body: &[u8]) -> Result<(), FieldPastEnd> {
    match opcode {
        op::HEADER => {
            let mut f = Fields { record: "header", rest: body };
            f.prefixed("profile", "profile length")?;
            f.prefixed("library", "library length")?;
        }
        op::SCHEMA => {
            let mut f = Fields { record: "schema", rest: body };
            f.take(2, "id")?;
            f.prefixed("name", "name length")?;
            f.prefixed("encoding", "encoding length")?;
            f.prefixed("data", "data length")?;
        }
        op::CHANNEL => {
            let mut f = Fields { record: "channel", rest: body };
            f.take(4, "id, schema_id")?;
            f.prefixed("topic", "topic length")?;
            f.prefixed("message_encoding", "message_encoding length")?;
            let mut map = Fields { record: "channel", rest: f.prefixed("metadata", "metadata length")? };
            while !map.rest.is_empty() {
                map.prefixed("metadata key", "metadata key length")?;
                map.prefixed("metadata value", "metadata value length")?;
            }
        }
        _ => {}
    }
    Ok(())
}
