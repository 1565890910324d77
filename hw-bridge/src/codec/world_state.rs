//! The World State Serializer's record, port 10031: 374 bytes on the ERS-7 (aibo-ers7.md §2.7;
//! TK4/TK5 `Behaviors/Mon/WorldStateSerializerBehavior.cc`). Fields are not aligned; everything
//! is little-endian.
//!
//! ```text
//!   offset  type            field
//!   0       char[6]         "ERS-7\0" (NUL-terminated, not a LoadSave string)
//!   6       u32             timestamp, ms since boot
//!   10      u32             frame number (sensor frames)
//!   14      u32             NumOutputs = 47
//!   18      47 × f32        outputs: 0–11 legs, 12 neck tilt, 13 pan, 14 nod, 15–16 tail,
//!                           17 mouth (radians), 18–44 LEDs, 45–46 ears
//!   206     u32             NumSensors = 11
//!   210     11 × f32        NearIR, FarIR, ChestIR (mm), BAccel, LAccel, DAccel (m/s²),
//!                           PowerRemain, Thermo, Capacity, Voltage, Current
//!   254     u32             NumButtons = 10
//!   258     10 × f32        paws LFr, RFr, LBk, RBk, Chin, Head, FrontBack, MiddleBack,
//!                           RearBack, WirelessSw
//!   298     u32             NumPIDJoints = 18
//!   302     18 × f32        PID duties (−1 … 1)
//!   374                     end
//! ```

use super::cursor::{Cursor, Fail, finish};
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError, excerpt};
use crate::limits::MAX_MODEL_NAME_BYTES;

/// The model name the ERS-7 record starts with.
pub const ERS7_MODEL_NAME: &str = "ERS-7";
/// `NumOutputs` on the ERS-7 (18 PID joints + 2 ears + 27 LEDs).
pub const NUM_OUTPUTS: usize = 47;
/// `NumSensors` on the ERS-7.
pub const NUM_SENSORS: usize = 11;
/// `NumButtons` on the ERS-7.
pub const NUM_BUTTONS: usize = 10;
/// `NumPIDJoints` on the ERS-7.
pub const NUM_PID_JOINTS: usize = 18;
/// Bytes in one ERS-7 record: `(47 + 11 + 10 + 18) · 4 + 6 · 4 + 6` (the serializer's
/// `transmitJointsSize`).
pub const WORLD_STATE_BYTES: usize = 374;

/// Byte offsets of the record's fields and indices into its arrays.
pub mod offsets {
    /// Offset of the timestamp.
    pub const TIMESTAMP: usize = 6;
    /// Offset of the frame number.
    pub const FRAME: usize = 10;
    /// Offset of `NumOutputs`.
    pub const NUM_OUTPUTS: usize = 14;
    /// Offset of `outputs[0]`.
    pub const OUTPUTS: usize = 18;
    /// Offset of `NumSensors`.
    pub const NUM_SENSORS: usize = 206;
    /// Offset of `sensors[0]`.
    pub const SENSORS: usize = 210;
    /// Offset of `NumButtons`.
    pub const NUM_BUTTONS: usize = 254;
    /// Offset of `buttons[0]`.
    pub const BUTTONS: usize = 258;
    /// Offset of `NumPIDJoints`.
    pub const NUM_PID_JOINTS: usize = 298;
    /// Offset of `pidduties[0]`.
    pub const PID_DUTIES: usize = 302;

    /// `outputs[]` index of the neck tilt (tilt1).
    pub const OUTPUT_NECK_TILT: usize = 12;
    /// `outputs[]` index of the neck pan.
    pub const OUTPUT_NECK_PAN: usize = 13;
    /// `outputs[]` index of the head nod (tilt2).
    pub const OUTPUT_NECK_NOD: usize = 14;
    /// `sensors[]` index of the head near IR (mm).
    pub const SENSOR_NEAR_IR: usize = 0;
    /// `sensors[]` index of the head far IR (mm).
    pub const SENSOR_FAR_IR: usize = 1;
    /// `sensors[]` index of the chest IR (mm).
    pub const SENSOR_CHEST_IR: usize = 2;
    /// `sensors[]` index of `BAccel` (the first of three accelerometer axes).
    pub const SENSOR_B_ACCEL: usize = 3;
    /// `buttons[]` index of the chin button.
    pub const BUTTON_CHIN: usize = 4;
    /// `buttons[]` index of the head button (a pressure sensor, scaled by 1/120 so that a
    /// firm press reads about 1).
    pub const BUTTON_HEAD: usize = 5;
}

/// The head button's value at and above which it counts as pressed. Tekkotsu scales the
/// ERS-7's head pressure sensor by 1/120 (TK5 `Shared/WorldState.cc`); the value a person's
/// press gives on a real robot is [U], half of full scale is assumed.
pub const HEAD_BUTTON_PRESSED: f32 = 0.5;

/// One ERS-7 world-state record.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldState {
    /// Milliseconds since boot (`lastSensorUpdateTime`).
    pub timestamp_ms: u32,
    /// Sensor frame number.
    pub frame: u32,
    /// `outputs[47]`: joint angles (radians), LED and ear values.
    pub outputs: [f32; NUM_OUTPUTS],
    /// `sensors[11]`: IR (mm), accelerometer (m/s²), power.
    pub sensors: [f32; NUM_SENSORS],
    /// `buttons[10]`: paws, chin, head and back touch, wireless switch.
    pub buttons: [f32; NUM_BUTTONS],
    /// `pidduties[18]`.
    pub pid_duties: [f32; NUM_PID_JOINTS],
}

impl Default for WorldState {
    fn default() -> Self {
        Self {
            timestamp_ms: 0,
            frame: 0,
            outputs: [0.0; NUM_OUTPUTS],
            sensors: [0.0; NUM_SENSORS],
            buttons: [0.0; NUM_BUTTONS],
            pid_duties: [0.0; NUM_PID_JOINTS],
        }
    }
}

impl WorldState {
    /// Head joint angles (tilt, pan, nod) in radians.
    pub fn head_angles_rad(&self) -> (f32, f32, f32) {
        (
            self.outputs[offsets::OUTPUT_NECK_TILT],
            self.outputs[offsets::OUTPUT_NECK_PAN],
            self.outputs[offsets::OUTPUT_NECK_NOD],
        )
    }

    /// IR distances (near, far, chest) in millimetres.
    pub fn ir_mm(&self) -> (f32, f32, f32) {
        (
            self.sensors[offsets::SENSOR_NEAR_IR],
            self.sensors[offsets::SENSOR_FAR_IR],
            self.sensors[offsets::SENSOR_CHEST_IR],
        )
    }

    /// The head button's value (scaled pressure, about 0 released and 1 pressed firmly).
    pub fn head_button(&self) -> f32 {
        self.buttons[offsets::BUTTON_HEAD]
    }

    /// Whether the head button is pressed ([`HEAD_BUTTON_PRESSED`] or more).
    pub fn head_button_pressed(&self) -> bool {
        self.head_button() >= HEAD_BUTTON_PRESSED
    }

    /// The accelerometer as carried: `BAccel`, `LAccel`, `DAccel` (m/s²).
    pub fn accel_m_per_s2(&self) -> [f32; 3] {
        let i = offsets::SENSOR_B_ACCEL;
        [self.sensors[i], self.sensors[i + 1], self.sensors[i + 2]]
    }
}

fn floats<const N: usize>(cur: &mut Cursor<'_>) -> Result<[f32; N], Fail> {
    let mut out = [0.0f32; N];
    for v in &mut out {
        *v = cur.f32()?;
    }
    Ok(out)
}

fn count(cur: &mut Cursor<'_>, field: &'static str, expected: usize) -> Result<(), Fail> {
    let at = cur.pos();
    let n = cur.u32()?;
    if n as usize != expected {
        return Err(cur.invalid(
            at,
            field,
            format!("the ERS-7 record has {expected}, this one says {n}"),
        ));
    }
    Ok(())
}

impl Decode for WorldState {
    const RECORD: &'static str = "world state";
    const MAX_RECORD_BYTES: usize = WORLD_STATE_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            // The model name: an ASCII letter first (the older, pre-model-name format starts
            // with a binary timestamp), then up to MAX_MODEL_NAME_BYTES before its NUL.
            let window = &bytes[..bytes.len().min(MAX_MODEL_NAME_BYTES)];
            if let Some(&first) = window.first()
                && !first.is_ascii_alphabetic()
            {
                return Err(Fail::Bad(DecodeError::BadMagic {
                    record: Self::RECORD,
                    offset: 0,
                    expected: "a model name (\"ERS-7\"); older Tekkotsu's world-state format without one is not supported",
                    found: excerpt(window),
                }));
            }
            let Some(nul) = window.iter().position(|&b| b == 0) else {
                if bytes.len() >= MAX_MODEL_NAME_BYTES {
                    return Err(cur.too_large(
                        0,
                        "model name",
                        bytes.len() as u64,
                        "MAX_MODEL_NAME_BYTES",
                        MAX_MODEL_NAME_BYTES as u64,
                    ));
                }
                return Err(Fail::NeedMore(bytes.len() + 1));
            };
            let name = cur.take(nul + 1)?;
            if &name[..nul] != ERS7_MODEL_NAME.as_bytes() {
                return Err(cur.unknown(0, "model", excerpt(&name[..nul])));
            }
            // The whole record is fixed-size from here: wait for all of it at once.
            cur.require(WORLD_STATE_BYTES - cur.pos())?;
            let timestamp_ms = cur.u32()?;
            let frame = cur.u32()?;
            count(&mut cur, "NumOutputs", NUM_OUTPUTS)?;
            let outputs = floats::<NUM_OUTPUTS>(&mut cur)?;
            count(&mut cur, "NumSensors", NUM_SENSORS)?;
            let sensors = floats::<NUM_SENSORS>(&mut cur)?;
            count(&mut cur, "NumButtons", NUM_BUTTONS)?;
            let buttons = floats::<NUM_BUTTONS>(&mut cur)?;
            count(&mut cur, "NumPIDJoints", NUM_PID_JOINTS)?;
            let pid_duties = floats::<NUM_PID_JOINTS>(&mut cur)?;
            Ok((
                WorldState {
                    timestamp_ms,
                    frame,
                    outputs,
                    sensors,
                    buttons,
                    pid_duties,
                },
                cur.pos(),
            ))
        })())
    }
}

impl Encode for WorldState {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.reserve(WORLD_STATE_BYTES);
        out.extend_from_slice(ERS7_MODEL_NAME.as_bytes());
        out.push(0);
        out.extend_from_slice(&self.timestamp_ms.to_le_bytes());
        out.extend_from_slice(&self.frame.to_le_bytes());
        let mut put = |values: &[f32]| {
            out.extend_from_slice(&(values.len() as u32).to_le_bytes());
            for v in values {
                out.extend_from_slice(&v.to_le_bytes());
            }
        };
        put(&self.outputs);
        put(&self.sensors);
        put(&self.buttons);
        put(&self.pid_duties);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_is_374_bytes_and_round_trips() {
        let mut ws = WorldState {
            timestamp_ms: 1234,
            frame: 56,
            ..WorldState::default()
        };
        ws.outputs[offsets::OUTPUT_NECK_PAN] = 0.5;
        ws.sensors[offsets::SENSOR_CHEST_IR] = 300.0;
        let bytes = ws.to_bytes().unwrap();
        assert_eq!(bytes.len(), WORLD_STATE_BYTES);
        assert_eq!(
            WorldState::decode_complete(&bytes).unwrap(),
            (ws, WORLD_STATE_BYTES)
        );
    }

    #[test]
    fn the_old_format_is_refused_by_its_first_byte() {
        let err = WorldState::decode(&[0x10, 0x27, 0, 0]).unwrap_err();
        assert!(matches!(err, DecodeError::BadMagic { offset: 0, .. }));
    }

    #[test]
    fn a_partial_record_waits_for_the_whole_record() {
        let bytes = WorldState::default().to_bytes().unwrap();
        assert_eq!(
            WorldState::decode(&bytes[..20]).unwrap(),
            Decoded::NeedMore {
                at_least: WORLD_STATE_BYTES
            }
        );
    }
}
