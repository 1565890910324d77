//! Codecs for every record the TekkotsuMon servers exchange, both directions.
//!
//! The streams have no framing (aibo-ers7.md §2.3): a record is parsed field by field. Every
//! decoder here is a pure function of a byte slice that either returns a complete record and the
//! number of bytes it used, or says how many bytes it needs at least before it is worth trying
//! again ([`Decoded::NeedMore`]). Announced sizes are checked against the named limits
//! (`limits.rs`) before that hint is given, so a stream buffer that follows the hints never grows
//! beyond a limit. [`StreamDecoder`](crate::StreamDecoder) drives them from a socket.
//!
//! ```text
//!   bytes ──▶ decode(&buf) ──▶ Complete { value, consumed }   use value, drop `consumed` bytes
//!                          ├─▶ NeedMore { at_least }          read until buf.len() ≥ at_least
//!                          └─▶ Err(DecodeError)               bad magic / unknown / too large
//! ```
//!
//! All multi-byte values are little-endian (Tekkotsu `Shared/LoadSave.h`).

mod camera;
mod controller;
mod cursor;
mod estop;
mod loadsave;
mod lockstep;
mod mecha;
mod text;
mod world_state;

pub use camera::{
    CameraImage, CameraMessage, ChannelBlock, ChannelPayload, Compression, Encoding,
    TEKKOTSU_IMAGE_MAGIC,
};
pub use controller::{ControllerCommand, MenuFlavour, ServerKind};
pub use estop::{EStopCommand, EStopState};
pub use loadsave::LoadSaveString;
pub use lockstep::{
    LOCKSTEP_PROTOCOL_VERSION, LockstepReply, LockstepRequest, StepReport, StepStatus, Truth,
    ZenithImage,
};
pub use mecha::{HeadRecord, MECHA_RECORD_BYTES, WalkRecord};
pub use text::TextLine;
pub use world_state::{
    ERS7_MODEL_NAME, HEAD_BUTTON_PRESSED, NUM_BUTTONS, NUM_OUTPUTS, NUM_PID_JOINTS, NUM_SENSORS,
    WORLD_STATE_BYTES, WorldState, offsets as world_state_offsets,
};

use crate::error::{DecodeError, EncodeError};

/// The outcome of decoding from the start of a byte slice.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded<T> {
    /// A complete record, and how many bytes of the slice it took.
    Complete {
        /// The record.
        value: T,
        /// Bytes used from the start of the slice.
        consumed: usize,
    },
    /// The slice ends inside a record: try again once it holds at least `at_least` bytes.
    NeedMore {
        /// Total bytes (from the start of the slice) needed before the next attempt.
        at_least: usize,
    },
}

/// A record that can be decoded from the start of a byte slice.
pub trait Decode: Sized {
    /// The record's name in error messages.
    const RECORD: &'static str;
    /// The most bytes one record can take on the wire; stream buffers are bounded by it.
    const MAX_RECORD_BYTES: usize;

    /// Decodes one record from the start of `bytes` (see [`Decoded`]).
    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError>;

    /// Decodes one record that must be complete in `bytes`: a slice that ends inside it is a
    /// [`DecodeError::Truncated`]. Returns the record and the bytes used.
    fn decode_complete(bytes: &[u8]) -> Result<(Self, usize), DecodeError> {
        match Self::decode(bytes)? {
            Decoded::Complete { value, consumed } => Ok((value, consumed)),
            Decoded::NeedMore { at_least } => Err(DecodeError::Truncated {
                record: Self::RECORD,
                offset: bytes.len() as u64,
                needed: at_least as u64,
                available: bytes.len() as u64,
            }),
        }
    }
}

/// A record that can be written to the wire.
pub trait Encode {
    /// Appends the record's bytes to `out`.
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError>;

    /// The record's bytes in a new vector.
    fn to_bytes(&self) -> Result<Vec<u8>, EncodeError> {
        let mut out = Vec::new();
        self.encode(&mut out)?;
        Ok(out)
    }
}
