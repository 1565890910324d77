//! What the robot's link carries for one camera frame.

/// Head joint angles as the encoders report them (radians; CONVENTIONS.md signs: pan > 0 left,
/// nod > 0 up, tilt ≤ 0 down).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeadAngles {
    /// Neck tilt (tilt1), −75° … 0°.
    pub tilt_rad: f32,
    /// Neck pan, −88° … +88°.
    pub pan_rad: f32,
    /// Head nod (tilt2), −15° … +45°.
    pub nod_rad: f32,
}

/// The three IR distance sensors (millimetres), as Tekkotsu's `sensors[0..3]` carry them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IrReadings {
    /// Head near IR, 50–500 mm.
    pub near_mm: f32,
    /// Head far IR, 200–1500 mm.
    pub far_mm: f32,
    /// Chest IR, 100–900 mm, 30° below the body axis (the thesis's edge detector).
    pub chest_mm: f32,
}

/// An 8-bit greyscale camera frame, row-major, `width × height` bytes, linear luminance.
#[derive(Clone, PartialEq, Eq)]
pub struct GrayFrame {
    width: u32,
    height: u32,
    pixels: Vec<u8>,
}

/// A frame whose pixel buffer does not match its size.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("grey frame of {width}×{height} needs {expected} bytes, got {actual}")]
pub struct GrayFrameError {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height`.
    pub expected: usize,
    /// Bytes given.
    pub actual: usize,
}

impl GrayFrame {
    /// A frame from its pixels (row-major, one byte each).
    pub fn new(width: u32, height: u32, pixels: Vec<u8>) -> Result<Self, GrayFrameError> {
        let expected = width as usize * height as usize;
        if pixels.len() != expected {
            return Err(GrayFrameError {
                width,
                height,
                expected,
                actual: pixels.len(),
            });
        }
        Ok(Self {
            width,
            height,
            pixels,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, row-major.
    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    /// The pixel at column `u`, row `v` (panics when outside, which is a bug in the caller).
    pub fn get(&self, u: u32, v: u32) -> u8 {
        self.pixels[v as usize * self.width as usize + u as usize]
    }

    /// Consumes the frame and returns its pixels.
    pub fn into_pixels(self) -> Vec<u8> {
        self.pixels
    }
}

impl std::fmt::Debug for GrayFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "GrayFrame({}×{})", self.width, self.height)
    }
}

/// One observation: exactly what the real robot's link carries for one camera frame
/// (CONVENTIONS.md, "Observations and the wire").
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Camera frame number.
    pub frame: u32,
    /// Timestamp in whole milliseconds (the world state's clock).
    pub timestamp_ms: u32,
    /// Head joint angles from the encoders.
    pub head: HeadAngles,
    /// IR distances.
    pub ir: IrReadings,
    /// The accelerometer as the world-state record carries it (Tekkotsu `BAccel`, `LAccel`,
    /// `DAccel`, m/s²): backward, left, downward. Standing still, `DAccel ≈ −9.81`; nose down
    /// ("faceplant") makes `BAccel` positive.
    pub accel_m_per_s2: [f32; 3],
    /// The camera frame (208×160 on the ERS-7), `None` where no renderer or camera is attached.
    pub image: Option<GrayFrame>,
}

impl Observation {
    /// Roll and pitch of the body (radians) from the gravity direction the accelerometer
    /// measures at rest: roll > 0 is the left side up, pitch > 0 nose down (body frame x forward,
    /// y left, z up). Valid when the robot is not accelerating much.
    pub fn gravity_roll_pitch_rad(&self) -> (f32, f32) {
        roll_pitch_from_specific_force(self.accel_m_per_s2)
    }
}

/// Roll and pitch (radians; roll > 0 left side up, pitch > 0 nose down) from a specific-force
/// reading in Tekkotsu's axes (backward, left, downward; m/s²): gravity's direction, valid when
/// the robot is not accelerating much (or for readings averaged over a gait cycle). The one
/// definition of the accelerometer's attitude, for [`Observation::gravity_roll_pitch_rad`] and
/// the vision's derotation.
pub fn roll_pitch_from_specific_force(accel_m_per_s2: [f32; 3]) -> (f32, f32) {
    // Specific force in the body frame (x forward, y left, z up) from Tekkotsu's axes.
    let [b, l, d] = accel_m_per_s2;
    let (fx, fy, fz) = (-b, l, -d);
    let roll = libm::atan2f(fy, fz);
    // Nose down tips the body's +x towards the ground: gravity's reaction then has a
    // backward component (fx < 0), so the nose-down pitch is atan2(−fx, …).
    let pitch = libm::atan2f(-fx, libm::sqrtf(fy * fy + fz * fz));
    (roll, pitch)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_size_is_checked() {
        assert!(GrayFrame::new(4, 2, vec![0; 8]).is_ok());
        let err = GrayFrame::new(4, 2, vec![0; 7]).unwrap_err();
        assert_eq!(err.expected, 8);
    }
}
