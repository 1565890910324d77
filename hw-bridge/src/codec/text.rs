//! Text lines ending in `\n`, as the e-stop (10053) and Controller (10020) ports exchange them.

use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError, excerpt};
use crate::limits::MAX_TEXT_LINE_BYTES;

/// One line of text, without its `\n` (a trailing `\r` is dropped too).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TextLine(pub String);

impl Decode for TextLine {
    const RECORD: &'static str = "text line";
    const MAX_RECORD_BYTES: usize = MAX_TEXT_LINE_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let window = &bytes[..bytes.len().min(MAX_TEXT_LINE_BYTES)];
        let Some(end) = window.iter().position(|&b| b == b'\n') else {
            if bytes.len() >= MAX_TEXT_LINE_BYTES {
                return Err(DecodeError::TooLarge {
                    record: Self::RECORD,
                    field: "line length",
                    offset: 0,
                    value: bytes.len() as u64,
                    limit_name: "MAX_TEXT_LINE_BYTES",
                    limit: MAX_TEXT_LINE_BYTES as u64,
                });
            }
            return Ok(Decoded::NeedMore {
                at_least: bytes.len() + 1,
            });
        };
        let mut content = &bytes[..end];
        if let Some(stripped) = content.strip_suffix(b"\r") {
            content = stripped;
        }
        let text = std::str::from_utf8(content).map_err(|e| DecodeError::Invalid {
            record: Self::RECORD,
            field: "text",
            offset: e.valid_up_to() as u64,
            reason: format!("not UTF-8: {}", excerpt(content)),
        })?;
        Ok(Decoded::Complete {
            value: TextLine(text.to_owned()),
            consumed: end + 1,
        })
    }
}

impl Encode for TextLine {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        check_line_text("text line", &self.0)?;
        out.extend_from_slice(self.0.as_bytes());
        out.push(b'\n');
        Ok(())
    }
}

/// Rejects text that would not survive as one line: a line break inside, or too long.
pub(crate) fn check_line_text(what: &'static str, text: &str) -> Result<(), EncodeError> {
    if text.contains(['\n', '\r']) {
        return Err(EncodeError::BadText {
            what,
            text: text.to_owned(),
            reason: "it contains a line break",
        });
    }
    if text.len() + 1 > MAX_TEXT_LINE_BYTES {
        return Err(EncodeError::TooLarge {
            what,
            size: text.len() + 1,
            limit_name: "MAX_TEXT_LINE_BYTES",
            limit: MAX_TEXT_LINE_BYTES,
        });
    }
    Ok(())
}

/// The same error, attributed to `record` (a line decoded on behalf of a richer record).
pub(crate) fn with_record(err: DecodeError, record: &'static str) -> DecodeError {
    match err {
        DecodeError::TooLarge {
            field,
            offset,
            value,
            limit_name,
            limit,
            ..
        } => DecodeError::TooLarge {
            record,
            field,
            offset,
            value,
            limit_name,
            limit,
        },
        DecodeError::Invalid {
            field,
            offset,
            reason,
            ..
        } => DecodeError::Invalid {
            record,
            field,
            offset,
            reason,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_complete_only_with_its_newline() {
        assert_eq!(
            TextLine::decode(b"sta").unwrap(),
            Decoded::NeedMore { at_least: 4 }
        );
        assert_eq!(
            TextLine::decode(b"start\r\nstop\n").unwrap(),
            Decoded::Complete {
                value: TextLine("start".into()),
                consumed: 7
            }
        );
    }

    #[test]
    fn an_endless_line_is_an_error_not_a_growing_buffer() {
        let bytes = vec![b'a'; MAX_TEXT_LINE_BYTES];
        assert!(matches!(
            TextLine::decode(&bytes),
            Err(DecodeError::TooLarge { .. })
        ));
    }
}
