//! The e-stop server's text protocol, port 10053 (aibo-ers7.md §2.6, §7).
//!
//! PC → robot: `start\n` releases the e-stop (the robot may move), `stop\n` engages it,
//! `refresh\n` asks for the state. Robot → PC: `on\n` (engaged) or `off\n`, pushed on every change
//! and in answer to `refresh`. The ERS-7 boots with the e-stop engaged.

use super::text::{TextLine, with_record};
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError, excerpt};
use crate::limits::MAX_TEXT_LINE_BYTES;

/// A command to the e-stop server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EStopCommand {
    /// `start`: release the e-stop.
    Start,
    /// `stop`: engage the e-stop.
    Stop,
    /// `refresh`: ask for the state.
    Refresh,
}

/// The e-stop's state as the robot reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EStopState {
    /// `on`: engaged, the robot holds still.
    On,
    /// `off`: released, the robot may move.
    Off,
}

impl EStopCommand {
    /// The command's word on the wire.
    pub fn word(self) -> &'static str {
        match self {
            EStopCommand::Start => "start",
            EStopCommand::Stop => "stop",
            EStopCommand::Refresh => "refresh",
        }
    }
}

impl EStopState {
    /// The state's word on the wire.
    pub fn word(self) -> &'static str {
        match self {
            EStopState::On => "on",
            EStopState::Off => "off",
        }
    }
}

fn decode_word<T>(
    bytes: &[u8],
    record: &'static str,
    parse: impl Fn(&str) -> Option<T>,
) -> Result<Decoded<T>, DecodeError> {
    match TextLine::decode(bytes).map_err(|e| with_record(e, record))? {
        Decoded::NeedMore { at_least } => Ok(Decoded::NeedMore { at_least }),
        Decoded::Complete { value, consumed } => match parse(value.0.trim()) {
            Some(word) => Ok(Decoded::Complete {
                value: word,
                consumed,
            }),
            None => Err(DecodeError::Unknown {
                record,
                field: "word",
                offset: 0,
                value: excerpt(value.0.as_bytes()),
            }),
        },
    }
}

impl Decode for EStopCommand {
    const RECORD: &'static str = "e-stop command";
    const MAX_RECORD_BYTES: usize = MAX_TEXT_LINE_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        decode_word(bytes, Self::RECORD, |w| match w {
            "start" => Some(EStopCommand::Start),
            "stop" => Some(EStopCommand::Stop),
            "refresh" => Some(EStopCommand::Refresh),
            _ => None,
        })
    }
}

impl Decode for EStopState {
    const RECORD: &'static str = "e-stop state";
    const MAX_RECORD_BYTES: usize = MAX_TEXT_LINE_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        decode_word(bytes, Self::RECORD, |w| match w {
            "on" => Some(EStopState::On),
            "off" => Some(EStopState::Off),
            _ => None,
        })
    }
}

impl Encode for EStopCommand {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.extend_from_slice(self.word().as_bytes());
        out.push(b'\n');
        Ok(())
    }
}

impl Encode for EStopState {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.extend_from_slice(self.word().as_bytes());
        out.push(b'\n');
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_and_states_are_the_documented_words() {
        assert_eq!(EStopCommand::Start.to_bytes().unwrap(), b"start\n");
        assert_eq!(EStopCommand::Refresh.to_bytes().unwrap(), b"refresh\n");
        assert_eq!(
            EStopState::decode_complete(b"off\n").unwrap(),
            (EStopState::Off, 4)
        );
        assert!(EStopState::decode(b"maybe\n").is_err());
    }
}
