//! The 5-byte command records of the walk (port 10050) and head (port 10052) servers.
//!
//! A record is `u8 command letter` + `f32 value`, little-endian (aibo-ers7.md §2.4, §2.5; TK4
//! `Behaviors/Mon/WalkControllerBehavior.cc`, `HeadPointControllerBehavior.cc`). Each record sets
//! one axis; the servers keep the last value of each. Walk values are normalised to [−1, 1] and
//! scaled by the walk's maximum speeds; head values are mapped with the asymmetric ranges of §2.5.
//!
//! ```text
//!   byte 0      1..5
//!   'f'|'s'|'r' f32 LE      walk: forward, strafe (left > 0), rotate (CCW > 0); '0'..'9' options
//!   't'|'p'|'r' f32 LE      head: tilt1, pan (left > 0), nod (tilt2, up > 0) on the ERS-7
//! ```

use super::cursor::{Cursor, Fail, finish};
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError};

/// Bytes in one walk or head record.
pub const MECHA_RECORD_BYTES: usize = 5;

/// One record for the walk server.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WalkRecord {
    /// `'f'`: forward velocity, normalised (> 0 forward).
    Forward(f32),
    /// `'s'`: strafe velocity, normalised (> 0 to the left).
    Strafe(f32),
    /// `'r'`: rotation velocity, normalised (> 0 counter-clockwise).
    Rotate(f32),
    /// `'0'`–`'9'`: an option button (`'5'`…`'9'` play sounds on the robot; the value is unused).
    OptionButton {
        /// The digit, `0`–`9`.
        digit: u8,
        /// The value sent with it.
        value: f32,
    },
}

impl WalkRecord {
    /// The three records that set all axes: forward, strafe, rotate (what a client re-sends).
    pub fn all_axes(forward: f32, strafe: f32, turn: f32) -> [WalkRecord; 3] {
        [
            WalkRecord::Forward(forward),
            WalkRecord::Strafe(strafe),
            WalkRecord::Rotate(turn),
        ]
    }

    fn letter_and_value(self) -> (u8, f32) {
        match self {
            WalkRecord::Forward(v) => (b'f', v),
            WalkRecord::Strafe(v) => (b's', v),
            WalkRecord::Rotate(v) => (b'r', v),
            WalkRecord::OptionButton { digit, value } => (b'0' + digit, value),
        }
    }
}

/// One record for the head server.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeadRecord {
    /// `'t'`: neck tilt1, wire value ([−1, 0] → 0 … −75°).
    Tilt(f32),
    /// `'p'`: neck pan, wire value ([−1, 1] → −88° … +88°).
    Pan(f32),
    /// `'r'`: head nod (tilt2) on the ERS-7, wire value ([−1, 0] → 0 … −15°, [0, 1] → 0 … 45°).
    Nod(f32),
}

impl HeadRecord {
    /// The three records that set all joints: tilt, pan, nod.
    pub fn all_joints(tilt: f32, pan: f32, nod: f32) -> [HeadRecord; 3] {
        [
            HeadRecord::Tilt(tilt),
            HeadRecord::Pan(pan),
            HeadRecord::Nod(nod),
        ]
    }

    fn letter_and_value(self) -> (u8, f32) {
        match self {
            HeadRecord::Tilt(v) => (b't', v),
            HeadRecord::Pan(v) => (b'p', v),
            HeadRecord::Nod(v) => (b'r', v),
        }
    }
}

fn put_record(out: &mut Vec<u8>, letter: u8, value: f32) {
    out.push(letter);
    out.extend_from_slice(&value.to_le_bytes());
}

fn letter_name(letter: u8) -> String {
    format!("{:?} (0x{letter:02X})", char::from(letter))
}

impl Encode for WalkRecord {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        if let WalkRecord::OptionButton { digit, .. } = self
            && *digit > 9
        {
            return Err(EncodeError::Inconsistent {
                what: "walk option button",
                reason: format!("digit {digit} is not 0-9"),
            });
        }
        let (letter, value) = self.letter_and_value();
        put_record(out, letter, value);
        Ok(())
    }
}

impl Encode for HeadRecord {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let (letter, value) = self.letter_and_value();
        put_record(out, letter, value);
        Ok(())
    }
}

impl Decode for WalkRecord {
    const RECORD: &'static str = "walk record";
    const MAX_RECORD_BYTES: usize = MECHA_RECORD_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            let letter = cur.u8()?;
            let value = cur.f32()?;
            let record = match letter {
                b'f' => WalkRecord::Forward(value),
                b's' => WalkRecord::Strafe(value),
                b'r' => WalkRecord::Rotate(value),
                b'0'..=b'9' => WalkRecord::OptionButton {
                    digit: letter - b'0',
                    value,
                },
                other => return Err(cur.unknown(0, "command letter", letter_name(other))),
            };
            Ok::<_, Fail>((record, cur.pos()))
        })())
    }
}

impl Decode for HeadRecord {
    const RECORD: &'static str = "head record";
    const MAX_RECORD_BYTES: usize = MECHA_RECORD_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            let letter = cur.u8()?;
            let value = cur.f32()?;
            let record = match letter {
                b't' => HeadRecord::Tilt(value),
                b'p' => HeadRecord::Pan(value),
                b'r' => HeadRecord::Nod(value),
                other => return Err(cur.unknown(0, "command letter", letter_name(other))),
            };
            Ok::<_, Fail>((record, cur.pos()))
        })())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walk_forward_at_half_speed_is_the_reference_bytes() {
        assert_eq!(
            WalkRecord::Forward(0.5).to_bytes().unwrap(),
            [0x66, 0x00, 0x00, 0x00, 0x3F]
        );
        assert_eq!(
            WalkRecord::decode_complete(&[0x72, 0x00, 0x00, 0x80, 0xBE]).unwrap(),
            (WalkRecord::Rotate(-0.25), 5)
        );
    }

    #[test]
    fn a_short_record_asks_for_five_bytes() {
        assert_eq!(
            WalkRecord::decode(&[0x66, 0x00]).unwrap(),
            Decoded::NeedMore { at_least: 5 }
        );
    }

    #[test]
    fn an_unknown_letter_is_named_with_its_offset() {
        let err = HeadRecord::decode(&[b'x', 0, 0, 0, 0]).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("head record"), "{text}");
        assert!(text.contains("'x'"), "{text}");
        assert!(text.contains("byte 0"), "{text}");
    }

    #[test]
    fn head_nod_travels_as_the_roll_letter() {
        assert_eq!(HeadRecord::Nod(1.0).to_bytes().unwrap()[0], b'r');
    }
}
