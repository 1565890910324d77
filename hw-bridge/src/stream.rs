//! Incremental decoding from a byte stream (a TCP socket) with a bounded buffer.
//!
//! The decoders in [`codec`](crate::codec) say how many bytes they need before the next attempt;
//! [`StreamDecoder`] reads until it has them and only then decodes again, so a large frame costs
//! a few header parses, not one per read. Partial records survive read timeouts (a timeout is not
//! a desynchronisation), and a record is handed out only when complete: when the stream ends, the
//! partial bytes are reported and dropped. The buffer never holds more than the decoder's
//! `MAX_RECORD_BYTES` plus one read chunk.

use std::io::{self, Read};
use std::marker::PhantomData;

use crate::codec::{Decode, Decoded};
use crate::error::DecodeError;

/// Smallest read asked of the socket.
const MIN_READ_BYTES: usize = 4 * 1024;
/// Largest read asked of the socket.
const MAX_READ_BYTES: usize = 64 * 1024;

/// Why [`StreamDecoder::read_record`] returned without a record.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The bytes are wrong (offsets are stream offsets). Unless
    /// [`DecodeError::resume_at`] says otherwise, the stream cannot be resynchronised: reconnect.
    #[error(transparent)]
    Decode(#[from] DecodeError),
    /// The peer closed the connection; `partial_bytes` of an unfinished record were dropped.
    #[error("connection closed at stream byte {offset}{}", partial_note(*partial_bytes))]
    Closed {
        /// Stream offset where it ended.
        offset: u64,
        /// Bytes of an unfinished record that were dropped (0: it ended between records).
        partial_bytes: usize,
    },
    /// Reading failed; `WouldBlock`/`TimedOut` mean the read timeout passed (partial bytes are
    /// kept; call again).
    #[error("read failed: {0}")]
    Io(io::Error),
}

// By hand, not `#[from]`: that would also make the I/O error the source, and a report of the
// chain would print it twice.
impl From<io::Error> for StreamError {
    fn from(e: io::Error) -> Self {
        StreamError::Io(e)
    }
}

fn partial_note(partial: usize) -> String {
    if partial == 0 {
        String::new()
    } else {
        format!(", inside a record ({partial} bytes of it dropped)")
    }
}

impl StreamError {
    /// Whether this is only a read timeout (nothing lost; read again).
    pub fn is_timeout(&self) -> bool {
        matches!(self, StreamError::Io(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut))
    }
}

/// Decodes records of type `D` from a stream of bytes.
#[derive(Debug)]
pub struct StreamDecoder<D> {
    buf: Vec<u8>,
    need: usize,
    offset: u64,
    _record: PhantomData<fn() -> D>,
}

impl<D: Decode> Default for StreamDecoder<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<D: Decode> StreamDecoder<D> {
    /// An empty decoder at stream offset 0.
    pub fn new() -> Self {
        Self {
            buf: Vec::new(),
            need: 1,
            offset: 0,
            _record: PhantomData,
        }
    }

    /// Bytes of an unfinished record held now.
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// Stream offset of the first buffered byte (bytes consumed so far).
    pub fn stream_offset(&self) -> u64 {
        self.offset
    }

    /// Drops buffered bytes and starts over at offset 0 (for a new connection).
    pub fn reset(&mut self) {
        self.buf.clear();
        self.buf.shrink_to(MAX_READ_BYTES);
        self.need = 1;
        self.offset = 0;
    }

    /// Appends bytes received by other means.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// Decodes the next record from the buffered bytes, if they hold a complete one.
    ///
    /// On a [`DecodeError::FrameCutShort`] the cut frame's bytes are dropped before the error is
    /// returned, so the next call continues with the following frame.
    pub fn next_record(&mut self) -> Result<Option<D>, DecodeError> {
        if self.buf.len() < self.need {
            return Ok(None);
        }
        match D::decode(&self.buf) {
            Ok(Decoded::Complete { value, consumed }) => {
                self.consume(consumed);
                Ok(Some(value))
            }
            Ok(Decoded::NeedMore { at_least }) => {
                // A decoder asks for more than it has; guard against a hint that would stall.
                self.need = at_least.max(self.buf.len() + 1);
                Ok(None)
            }
            Err(err) => {
                let err = err.shifted(self.offset);
                if let Some(skip) = err.resume_at() {
                    self.consume(skip.min(self.buf.len()));
                }
                Err(err)
            }
        }
    }

    fn consume(&mut self, n: usize) {
        self.buf.drain(..n);
        self.offset += n as u64;
        self.need = 1;
    }

    /// Reads from `reader` until one record is complete, the stream ends, decoding fails, or a
    /// read fails (a read timeout included: call again, the partial record is kept).
    pub fn read_record<R: Read>(&mut self, reader: &mut R) -> Result<D, StreamError> {
        loop {
            if let Some(record) = self.next_record()? {
                return Ok(record);
            }
            let want = self
                .need
                .saturating_sub(self.buf.len())
                .clamp(MIN_READ_BYTES, MAX_READ_BYTES);
            let len = self.buf.len();
            self.buf.resize(len + want, 0);
            let got = match reader.read(&mut self.buf[len..]) {
                Ok(n) => n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {
                    self.buf.truncate(len);
                    continue;
                }
                Err(e) => {
                    self.buf.truncate(len);
                    return Err(StreamError::Io(e));
                }
            };
            self.buf.truncate(len + got);
            if got == 0 {
                let partial = self.buf.len();
                let offset = self.offset + partial as u64;
                self.buf.clear();
                self.need = 1;
                return Err(StreamError::Closed {
                    offset,
                    partial_bytes: partial,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::{Encode, WalkRecord, WorldState};

    /// A reader that hands out its bytes a few at a time.
    struct Dribble<'a> {
        bytes: &'a [u8],
        step: usize,
    }

    impl Read for Dribble<'_> {
        fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
            let n = self.step.min(out.len()).min(self.bytes.len());
            out[..n].copy_from_slice(&self.bytes[..n]);
            self.bytes = &self.bytes[n..];
            Ok(n)
        }
    }

    #[test]
    fn records_split_across_reads_come_out_whole_and_in_order() {
        let mut bytes = Vec::new();
        for i in 0..5 {
            WorldState {
                frame: i,
                ..WorldState::default()
            }
            .encode(&mut bytes)
            .unwrap();
        }
        let mut reader = Dribble {
            bytes: &bytes,
            step: 7,
        };
        let mut dec = StreamDecoder::<WorldState>::new();
        for i in 0..5 {
            assert_eq!(dec.read_record(&mut reader).unwrap().frame, i);
        }
        assert!(matches!(
            dec.read_record(&mut reader),
            Err(StreamError::Closed {
                partial_bytes: 0,
                ..
            })
        ));
    }

    #[test]
    fn a_stream_ending_inside_a_record_reports_the_dropped_bytes() {
        let bytes = WalkRecord::Forward(0.5).to_bytes().unwrap();
        let mut reader = &bytes[..3];
        let mut dec = StreamDecoder::<WalkRecord>::new();
        match dec.read_record(&mut reader) {
            Err(StreamError::Closed {
                partial_bytes: 3,
                offset: 3,
            }) => {}
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn error_offsets_count_from_the_start_of_the_stream() {
        let mut bytes = WalkRecord::Forward(0.5).to_bytes().unwrap();
        bytes.extend_from_slice(&[b'x', 0, 0, 0, 0]);
        let mut reader = &bytes[..];
        let mut dec = StreamDecoder::<WalkRecord>::new();
        dec.read_record(&mut reader).unwrap();
        let err = dec.read_record(&mut reader).unwrap_err();
        assert!(err.to_string().contains("byte 5"), "{err}");
    }
}
