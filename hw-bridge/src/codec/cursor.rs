//! A field-by-field reader over a byte slice that knows its offset and what it is reading.

use crate::error::{DecodeError, excerpt};

use super::Decoded;

/// Why a field could not be read: the slice ends first, or the bytes are wrong.
#[derive(Debug)]
pub(crate) enum Fail {
    /// The slice must hold at least this many bytes (from its start) before trying again.
    NeedMore(usize),
    /// The bytes are wrong.
    Bad(DecodeError),
}

impl From<DecodeError> for Fail {
    fn from(err: DecodeError) -> Self {
        Fail::Bad(err)
    }
}

/// Turns a field-level result into the decoder's outcome.
pub(crate) fn finish<T>(result: Result<(T, usize), Fail>) -> Result<Decoded<T>, DecodeError> {
    match result {
        Ok((value, consumed)) => Ok(Decoded::Complete { value, consumed }),
        Err(Fail::NeedMore(at_least)) => Ok(Decoded::NeedMore { at_least }),
        Err(Fail::Bad(err)) => Err(err),
    }
}

/// Reads little-endian fields from a slice, tracking the offset for errors.
pub(crate) struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    record: &'static str,
}

impl<'a> Cursor<'a> {
    pub(crate) fn new(bytes: &'a [u8], record: &'static str) -> Self {
        Self {
            bytes,
            pos: 0,
            record,
        }
    }

    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    pub(crate) fn record(&self) -> &'static str {
        self.record
    }

    pub(crate) fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// Fails with `NeedMore` unless `n` more bytes are available (consumes nothing).
    pub(crate) fn require(&self, n: usize) -> Result<(), Fail> {
        let end = self.pos.saturating_add(n);
        if end > self.bytes.len() {
            Err(Fail::NeedMore(end))
        } else {
            Ok(())
        }
    }

    pub(crate) fn take(&mut self, n: usize) -> Result<&'a [u8], Fail> {
        self.require(n)?;
        let field = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(field)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], Fail> {
        let field = self.take(N)?;
        let mut out = [0u8; N];
        out.copy_from_slice(field);
        Ok(out)
    }

    pub(crate) fn u8(&mut self) -> Result<u8, Fail> {
        Ok(self.array::<1>()?[0])
    }

    pub(crate) fn u32(&mut self) -> Result<u32, Fail> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    pub(crate) fn i32(&mut self) -> Result<i32, Fail> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    pub(crate) fn u64(&mut self) -> Result<u64, Fail> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    pub(crate) fn f32(&mut self) -> Result<f32, Fail> {
        Ok(f32::from_le_bytes(self.array()?))
    }

    pub(crate) fn f64(&mut self) -> Result<f64, Fail> {
        Ok(f64::from_le_bytes(self.array()?))
    }

    /// A LoadSave string (`u32 len`, `len` bytes, NUL). The length is checked against `limit`
    /// before the content is asked for.
    pub(crate) fn loadsave(
        &mut self,
        field: &'static str,
        limit: usize,
        limit_name: &'static str,
    ) -> Result<&'a [u8], Fail> {
        let at = self.pos;
        let len = self.u32()? as usize;
        if len > limit {
            return Err(self.too_large(at, field, len as u64, limit_name, limit as u64));
        }
        let content = self.take(len)?;
        let nul_at = self.pos;
        let nul = self.u8()?;
        if nul != 0 {
            return Err(Fail::Bad(DecodeError::Invalid {
                record: self.record,
                field,
                offset: nul_at as u64,
                reason: format!(
                    "LoadSave string of {len} bytes must end with a NUL, found 0x{nul:02X}"
                ),
            }));
        }
        Ok(content)
    }

    /// A LoadSave string that must equal `expected`; the length is compared first, so a wrong
    /// string costs no more than its length field.
    pub(crate) fn expect_loadsave(
        &mut self,
        field: &'static str,
        expected: &'static str,
    ) -> Result<(), Fail> {
        let at = self.pos;
        let len = self.u32()? as usize;
        if len != expected.len() {
            return Err(Fail::Bad(DecodeError::BadMagic {
                record: self.record,
                offset: at as u64,
                expected,
                found: format!("a LoadSave string of {len} bytes ({field})"),
            }));
        }
        self.pos = at;
        let content = self.loadsave(field, expected.len(), "the expected string's length")?;
        if content != expected.as_bytes() {
            return Err(Fail::Bad(DecodeError::BadMagic {
                record: self.record,
                offset: at as u64,
                expected,
                found: excerpt(content),
            }));
        }
        Ok(())
    }

    pub(crate) fn too_large(
        &self,
        at: usize,
        field: &'static str,
        value: u64,
        limit_name: &'static str,
        limit: u64,
    ) -> Fail {
        Fail::Bad(DecodeError::TooLarge {
            record: self.record,
            field,
            offset: at as u64,
            value,
            limit_name,
            limit,
        })
    }

    pub(crate) fn invalid(&self, at: usize, field: &'static str, reason: String) -> Fail {
        Fail::Bad(DecodeError::Invalid {
            record: self.record,
            field,
            offset: at as u64,
            reason,
        })
    }

    pub(crate) fn unknown(&self, at: usize, field: &'static str, value: String) -> Fail {
        Fail::Bad(DecodeError::Unknown {
            record: self.record,
            field,
            offset: at as u64,
            value,
        })
    }
}

/// Appends a LoadSave string (`u32 len`, bytes, NUL).
pub(crate) fn put_loadsave(out: &mut Vec<u8>, content: &[u8]) {
    out.extend_from_slice(&(content.len() as u32).to_le_bytes());
    out.extend_from_slice(content);
    out.push(0);
}
