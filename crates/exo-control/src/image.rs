//! The firmware image's container: a versioned, checksummed table of sections (the model, the
//! motion) that the core reads in place from a byte slice, e.g. a `&'static [u8]` in flash,
//! without allocating or copying.
//!
//! Layout, little-endian:
//! - bytes 0..8: [`MAGIC`]; 8..12: `u32` format version ([`VERSION`]); 12..16: `u32` total length
//!   in bytes (the header included); 16..20: `u32` CRC-32 (IEEE) of bytes 20..length;
//!   20..24: `u32` section count (at most [`MAX_SECTIONS`]);
//! - the section table: per section `u32` tag ([`Tag`]), `u32` offset, `u32` length;
//! - the sections' bytes, each starting at an offset that is a multiple of 8, in table order,
//!   without overlap, inside the length.
//!
//! [`ImageWriter`] (with `alloc`) makes one; [`Image::parse`] checks everything above before
//! any section is read, so a truncated, flipped or foreign image is a typed [`ImageError`].

use core::fmt;

/// The first eight bytes of every image.
pub const MAGIC: [u8; 8] = *b"EXOIMAGE";
/// The format version this build reads and writes. 2: the motion section's knots 8-byte aligned
/// (read in place, [`crate::plan::image`]); 1 had them packed.
pub const VERSION: u32 = 2;
/// The most sections an image may have.
pub const MAX_SECTIONS: usize = 8;
/// Bytes before the section table.
const HEADER: usize = 24;
/// Bytes of one section-table entry.
const ENTRY: usize = 12;

/// What a section holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tag {
    /// The dynamics model ([`exo_dynamics::model_image`]).
    Model,
    /// The motion the controller tracks.
    Motion,
}

impl Tag {
    fn code(self) -> u32 {
        match self {
            Tag::Model => 1,
            Tag::Motion => 2,
        }
    }

    fn from_code(code: u32) -> Option<Tag> {
        match code {
            1 => Some(Tag::Model),
            2 => Some(Tag::Motion),
            _ => None,
        }
    }
}

/// Why bytes are not an image this build can read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageError {
    /// Fewer bytes than the header, the table or the declared length need.
    Truncated {
        /// Bytes needed.
        need: usize,
        /// Bytes given.
        got: usize,
    },
    /// Not an exo image (the first eight bytes).
    Magic,
    /// An image of another format version.
    Version {
        /// The image's.
        found: u32,
    },
    /// The bytes after the checksum field are not the ones it was computed over.
    Checksum {
        /// The checksum recorded.
        recorded: u32,
        /// The checksum of the bytes.
        computed: u32,
    },
    /// The section table is out of its rules (a count, an unknown tag, a section misaligned,
    /// overlapping another or past the end, a tag twice).
    Table {
        /// The entry (its index in the table; the count: 0).
        entry: usize,
        /// Which rule.
        what: &'static str,
    },
    /// The image has no section of this tag.
    Missing(Tag),
}

impl fmt::Display for ImageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImageError::Truncated { need, got } => write!(f, "image truncated: {got} bytes, {need} needed"),
            ImageError::Magic => write!(f, "not an exo image (bad magic)"),
            ImageError::Version { found } => write!(f, "image format version {found}, this build reads {VERSION}"),
            ImageError::Checksum { recorded, computed } => {
                write!(f, "image checksum {computed:#010x} does not match the recorded {recorded:#010x}")
            }
            ImageError::Table { entry, what } => write!(f, "image section table, entry {entry}: {what}"),
            ImageError::Missing(tag) => write!(f, "image has no {tag:?} section"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ImageError {}

/// A checked image over its bytes.
#[derive(Debug, Clone, Copy)]
pub struct Image<'a> {
    bytes: &'a [u8],
    count: usize,
}

/// A little-endian `u32` at `at` (the caller checked the bounds; 0 past them).
fn u32_at(bytes: &[u8], at: usize) -> u32 {
    let mut b = [0u8; 4];
    if let Some(s) = bytes.get(at..at + 4) {
        b.copy_from_slice(s);
    }
    u32::from_le_bytes(b)
}

impl<'a> Image<'a> {
    /// Checks `bytes` (header, checksum, section table) and returns the image over them; the
    /// bytes after the declared length are not read.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, ImageError> {
        let got = bytes.len();
        if got < HEADER {
            return Err(ImageError::Truncated { need: HEADER, got });
        }
        if bytes.get(..8) != Some(&MAGIC[..]) {
            return Err(ImageError::Magic);
        }
        let version = u32_at(bytes, 8);
        if version != VERSION {
            return Err(ImageError::Version { found: version });
        }
        let length = u32_at(bytes, 12) as usize;
        if length > got {
            return Err(ImageError::Truncated { need: length, got });
        }
        let count = u32_at(bytes, 20) as usize;
        if count > MAX_SECTIONS {
            return Err(ImageError::Table { entry: 0, what: "more sections than MAX_SECTIONS" });
        }
        let table_end = HEADER + count * ENTRY;
        if length < table_end {
            return Err(ImageError::Truncated { need: table_end, got: length });
        }
        let bytes = bytes.get(..length).ok_or(ImageError::Truncated { need: length, got })?;
        let recorded = u32_at(bytes, 16);
        let computed = crc32fast::hash(bytes.get(20..).unwrap_or(&[]));
        if recorded != computed {
            return Err(ImageError::Checksum { recorded, computed });
        }
        let image = Image { bytes, count };
        let mut end = table_end;
        let mut seen = [false; 3];
        for k in 0..count {
            let (code, offset, len) = image.entry(k);
            let bad = |what| Err(ImageError::Table { entry: k, what });
            let Some(tag) = Tag::from_code(code) else { return bad("unknown tag") };
            let slot = seen.get_mut(tag.code() as usize).ok_or(ImageError::Table { entry: k, what: "unknown tag" })?;
            if core::mem::replace(slot, true) {
                return bad("a tag twice");
            }
            if offset % 8 != 0 {
                return bad("section not 8-byte aligned");
            }
            if offset < end {
                return bad("section overlaps the table or the one before");
            }
            end = match offset.checked_add(len) {
                Some(e) if e <= length => e,
                _ => return bad("section past the image's end"),
            };
        }
        Ok(image)
    }

    /// Entry `k` of the table: tag code, offset, length.
    fn entry(&self, k: usize) -> (u32, usize, usize) {
        let at = HEADER + k * ENTRY;
        (u32_at(self.bytes, at), u32_at(self.bytes, at + 4) as usize, u32_at(self.bytes, at + 8) as usize)
    }

    /// The bytes of the section `tag`.
    pub fn section(&self, tag: Tag) -> Result<&'a [u8], ImageError> {
        (0..self.count)
            .map(|k| self.entry(k))
            .find(|(code, _, _)| *code == tag.code())
            .and_then(|(_, offset, len)| self.bytes.get(offset..offset + len))
            .ok_or(ImageError::Missing(tag))
    }

    /// The image's bytes (its declared length).
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }
}

/// Builds an image from sections, in the order added (host side).
#[cfg(feature = "std")]
#[derive(Debug, Default)]
pub struct ImageWriter {
    sections: Vec<(Tag, Vec<u8>)>,
}

#[cfg(feature = "std")]
impl ImageWriter {
    /// An image without sections.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the section `tag` with `bytes`; a second section of a tag replaces the first.
    pub fn section(&mut self, tag: Tag, bytes: Vec<u8>) -> &mut Self {
        self.sections.retain(|(t, _)| *t != tag);
        self.sections.push((tag, bytes));
        self
    }

    /// The image's bytes. `None` if it would have more than [`MAX_SECTIONS`] sections or be
    /// 4 GiB or more.
    pub fn finish(&self) -> Option<Vec<u8>> {
        if self.sections.len() > MAX_SECTIONS {
            return None;
        }
        let align = |x: usize| x.div_ceil(8) * 8;
        let mut offset = align(HEADER + self.sections.len() * ENTRY);
        let mut table = Vec::new();
        for (tag, bytes) in &self.sections {
            table.push((tag.code(), offset, bytes.len()));
            offset = align(offset + bytes.len());
        }
        let length = table.last().map_or(HEADER, |(_, o, l)| o + l);
        let u32_of = |x: usize| u32::try_from(x).ok();
        let mut out = Vec::with_capacity(length);
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&u32_of(length)?.to_le_bytes());
        out.extend_from_slice(&[0; 4]);
        out.extend_from_slice(&u32_of(self.sections.len())?.to_le_bytes());
        for (code, offset, len) in &table {
            out.extend_from_slice(&code.to_le_bytes());
            out.extend_from_slice(&u32_of(*offset)?.to_le_bytes());
            out.extend_from_slice(&u32_of(*len)?.to_le_bytes());
        }
        for ((_, bytes), (_, offset, _)) in self.sections.iter().zip(&table) {
            out.resize(*offset, 0);
            out.extend_from_slice(bytes);
        }
        let crc = crc32fast::hash(out.get(20..).unwrap_or(&[]));
        out.get_mut(16..20)?.copy_from_slice(&crc.to_le_bytes());
        Some(out)
    }
}
