//! Errors of the codecs: what was wrong, in which record, at which byte.
//!
//! Offsets count from the start of the byte string given to a decoder; a
//! [`StreamDecoder`](crate::StreamDecoder) shifts them to offsets in the whole TCP stream, so an
//! error from a long-running connection still says where the bad byte was.

/// Why bytes could not be decoded as the expected record.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// A fixed marker (a LoadSave magic string, a record tag, a model name) did not match.
    #[error("{record}: bad magic at byte {offset}: expected {expected}, found {found}")]
    BadMagic {
        /// The record being decoded (`"camera message"`, `"world state"`, …).
        record: &'static str,
        /// Byte offset of the marker.
        offset: u64,
        /// What was expected, in words.
        expected: &'static str,
        /// What came (a short, escaped excerpt).
        found: String,
    },
    /// A size announced by the peer is above a named limit (`limits.rs`); nothing was allocated.
    #[error(
        "{record}: {field} at byte {offset} announces {value}, above the limit {limit_name} = {limit}"
    )]
    TooLarge {
        /// The record being decoded.
        record: &'static str,
        /// The field announcing the size.
        field: &'static str,
        /// Byte offset of the field.
        offset: u64,
        /// The announced size.
        value: u64,
        /// The limit's name (`"MAX_IMAGE_BYTES"`, …).
        limit_name: &'static str,
        /// The limit's value.
        limit: u64,
    },
    /// An enumerated field (encoding, compression, image format, command letter) holds a value
    /// this crate does not speak.
    #[error("{record}: unknown {field} {value} at byte {offset}")]
    Unknown {
        /// The record being decoded.
        record: &'static str,
        /// The field.
        field: &'static str,
        /// Byte offset of the field.
        offset: u64,
        /// The value found, in words.
        value: String,
    },
    /// A field is well formed but inconsistent (a count that is not the ERS-7's, a channel larger
    /// than its image, a LoadSave string without its NUL).
    #[error("{record}: {field} at byte {offset}: {reason}")]
    Invalid {
        /// The record being decoded.
        record: &'static str,
        /// The field.
        field: &'static str,
        /// Byte offset of the field.
        offset: u64,
        /// What is wrong with it.
        reason: String,
    },
    /// The bytes ended inside a record (the stream closed, or a byte string was cut).
    #[error(
        "{record}: truncated at byte {offset}: {needed} bytes needed to finish the record, {available} available"
    )]
    Truncated {
        /// The record being decoded.
        record: &'static str,
        /// Byte offset where the available bytes end.
        offset: u64,
        /// Bytes the record needs from its start (at least).
        needed: u64,
        /// Bytes there were from its start.
        available: u64,
    },
    /// A camera image whose payload contains the start of the next image: the sender cut this
    /// frame short (the thesis's "lost image parts"). The frame is dropped, and decoding can
    /// resume at `resume_at`, where the next `TekkotsuImage` header begins.
    #[error(
        "camera message: frame {frame} is truncated: a new TekkotsuImage header starts inside its payload at byte {offset}"
    )]
    FrameCutShort {
        /// The frame number of the cut frame (from its header).
        frame: u32,
        /// Byte offset of the embedded header.
        offset: u64,
        /// Bytes to skip (from the start of the decoded bytes) to reach the embedded header.
        resume_at: usize,
    },
}

impl DecodeError {
    /// The same error with every byte offset moved by `base` (the stream offset of the record).
    pub fn shifted(mut self, base: u64) -> Self {
        match &mut self {
            DecodeError::BadMagic { offset, .. }
            | DecodeError::TooLarge { offset, .. }
            | DecodeError::Unknown { offset, .. }
            | DecodeError::Invalid { offset, .. }
            | DecodeError::Truncated { offset, .. }
            | DecodeError::FrameCutShort { offset, .. } => *offset += base,
        }
        self
    }

    /// Where a stream can pick up again without reconnecting, in bytes from the start of the
    /// decoded bytes; `None` when the stream cannot be resynchronised.
    pub fn resume_at(&self) -> Option<usize> {
        match self {
            DecodeError::FrameCutShort { resume_at, .. } => Some(*resume_at),
            _ => None,
        }
    }
}

/// A short, printable excerpt of raw bytes for error messages (at most 24 bytes, escaped).
pub(crate) fn excerpt(bytes: &[u8]) -> String {
    let shown = &bytes[..bytes.len().min(24)];
    let mut text = String::with_capacity(shown.len() * 2 + 8);
    text.push('"');
    for &b in shown {
        for c in std::ascii::escape_default(b) {
            text.push(char::from(c));
        }
    }
    text.push('"');
    if bytes.len() > shown.len() {
        text.push('…');
    }
    text
}

/// Why a value could not be encoded (a text field that would break its line).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    /// The text contains a character that the line protocol cannot carry.
    #[error("{what} {text:?} cannot be sent: {reason}")]
    BadText {
        /// What the text is (`"menu item"`, `"config key"`, …).
        what: &'static str,
        /// The text.
        text: String,
        /// Why not.
        reason: &'static str,
    },
    /// A value is larger than the protocol's limit.
    #[error("{what} of {size} bytes is above the limit {limit_name} = {limit}")]
    TooLarge {
        /// What is too large.
        what: &'static str,
        /// Its size.
        size: usize,
        /// The limit's name.
        limit_name: &'static str,
        /// The limit.
        limit: usize,
    },
    /// Fields of an image disagree (a payload that is not `width × height` bytes, …).
    #[error("{what}: {reason}")]
    Inconsistent {
        /// What is inconsistent.
        what: &'static str,
        /// How.
        reason: String,
    },
}
