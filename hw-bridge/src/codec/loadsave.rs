//! LoadSave strings: `u32 len` (without the NUL), `len` bytes, `0x00` (TK4 `Shared/LoadSave.h`,
//! `stringpad = sizeof(unsigned)+1`). Example: `"TekkotsuImage"` is `0D 00 00 00 54 65 6B …` + `00`,
//! 18 bytes in all.

use super::cursor::{Cursor, finish, put_loadsave};
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError};
use crate::limits::MAX_LOADSAVE_STRING_BYTES;

/// A LoadSave string's content (bytes, not necessarily UTF-8), at most
/// [`MAX_LOADSAVE_STRING_BYTES`] long.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadSaveString(pub Vec<u8>);

impl Decode for LoadSaveString {
    const RECORD: &'static str = "LoadSave string";
    const MAX_RECORD_BYTES: usize = 4 + MAX_LOADSAVE_STRING_BYTES + 1;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish(
            cur.loadsave(
                "length",
                MAX_LOADSAVE_STRING_BYTES,
                "MAX_LOADSAVE_STRING_BYTES",
            )
            .map(|content| (LoadSaveString(content.to_vec()), cur.pos())),
        )
    }
}

impl Encode for LoadSaveString {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        check_loadsave_len("LoadSave string", self.0.len())?;
        put_loadsave(out, &self.0);
        Ok(())
    }
}

pub(crate) fn check_loadsave_len(what: &'static str, len: usize) -> Result<(), EncodeError> {
    if len > MAX_LOADSAVE_STRING_BYTES {
        return Err(EncodeError::TooLarge {
            what,
            size: len,
            limit_name: "MAX_LOADSAVE_STRING_BYTES",
            limit: MAX_LOADSAVE_STRING_BYTES,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tekkotsu_image_is_eighteen_bytes() {
        let bytes = LoadSaveString(b"TekkotsuImage".to_vec())
            .to_bytes()
            .unwrap();
        assert_eq!(bytes.len(), 18);
        assert_eq!(&bytes[..5], &[0x0D, 0, 0, 0, b'T']);
        assert_eq!(bytes[17], 0);
    }

    #[test]
    fn a_huge_length_is_refused_before_reading_on() {
        let err = LoadSaveString::decode(&[0xFF, 0xFF, 0xFF, 0xFF]).unwrap_err();
        assert!(matches!(
            err,
            DecodeError::TooLarge {
                value: 0xFFFF_FFFF,
                ..
            }
        ));
    }

    #[test]
    fn a_missing_nul_is_an_error_at_its_offset() {
        let err = LoadSaveString::decode(&[2, 0, 0, 0, b'h', b'i', b'!']).unwrap_err();
        assert!(err.to_string().contains("byte 6"), "{err}");
    }
}
