//! `AiboRobot`: a real ERS-7 running stock Tekkotsu (or the fake one) behind the [`Robot`]
//! interface, over the `hw-bridge` crate.
//!
//! ```text
//!   send_walk(WalkCommand)  ──▶ AiboLink::send_walk  ── 'f' 's' 'r' records ──▶ port 10050
//!   send_head(HeadCommand)  ──▶ AiboLink::send_head  ── 't' 'p' 'r' records ──▶ port 10052
//!   next_observation        ◀── newest complete camera frame + newest world state
//!                               (lockstep: the frame and record of one step)
//!                               Y channel → 8-bit grey; gamma-coded → linear (gamma.rs)
//!   ground_truth            ◀── the lockstep reply's pose and contacts; None on a real robot
//!   reset_episode(seed, e)  ──▶ lockstep RSET: the fake robot's body restarts the episode
//!                               (free running: RobotError::OperatorNeeded, put it at the start)
//!   zenith_frame            ◀── lockstep ZNTH: the fake robot's zenith view of its body now
//!   head_button_pressed /   ◀── the newest world-state record's head button (free running:
//!   wait_for_head_press         the operator's "the robot is at the start")
//! ```
//!
//! Observation fields come straight from the wire: the frame number from the camera header, the
//! timestamp from the world state, head angles from `outputs[12..15]`, IR from `sensors[0..3]`,
//! the accelerometer from `sensors[3..6]`. Against the fake robot in lockstep the frames are sent
//! linear and unconverted, so an observation is the simulator's own, bit for bit.

mod gamma;

pub use gamma::{apply as apply_luminance_table, coded_to_linear_table, linear_to_coded_table};
/// How the link runs ([`AiboConfig::mode`]).
pub use hw_bridge::client::LinkMode;

use std::sync::Arc;
use std::time::{Duration, Instant};

use hw_bridge::Ports;
use hw_bridge::client::{AiboLink, LinkConfig, LinkObservation, LinkTimeouts};
use hw_bridge::codec::{CameraImage, ChannelPayload, Truth, ZenithImage};

use crate::robot::{
    GrayFrame, GroundTruth, HeadAngles, HeadCommand, IrReadings, Observation, Robot, RobotError,
    WalkCommand,
};

/// How to reach a robot.
#[derive(Debug, Clone)]
pub struct AiboConfig {
    /// The robot's host name or address (no default: it is required).
    pub host: String,
    /// Added to every Tekkotsu port (several fake robots on one host).
    pub port_offset: u16,
    /// Lockstep with the fake robot (`fake-aibo --lockstep`), free running (a real Aibo), or
    /// `Auto`: lockstep if the robot offers it (only the fake robot does).
    pub mode: LinkMode,
    /// Timeouts and the reconnection deadline.
    pub timeouts: LinkTimeouts,
}

impl AiboConfig {
    /// Defaults for `host`: no offset, free running, the bridge's default timeouts.
    pub fn new(host: impl Into<String>) -> Self {
        Self {
            host: host.into(),
            port_offset: 0,
            mode: LinkMode::FreeRunning,
            timeouts: LinkTimeouts::default(),
        }
    }
}

/// A robot over the Tekkotsu link.
pub struct AiboRobot {
    link: Option<AiboLink>,
    truth: Option<GroundTruth>,
    to_linear: [u8; 256],
    /// An observation fetched ahead (by [`AiboRobot::first_frame_size`]), handed out next.
    pending: Option<(Observation, Option<GroundTruth>)>,
    /// The size every frame must have, once set ([`AiboRobot::expect_frame_size`]).
    frame_size: Option<(u32, u32)>,
}

fn link_lost(err: impl std::fmt::Display) -> RobotError {
    RobotError::LinkLost {
        reason: err.to_string(),
    }
}

impl AiboRobot {
    /// Connects and brings the robot up (camera settings, e-stop released, servers started).
    pub fn connect(config: &AiboConfig) -> Result<Self, RobotError> {
        let ports = Ports::default()
            .with_offset(config.port_offset)
            .map_err(|e| RobotError::Backend {
                component: "aibo",
                reason: e.to_string(),
            })?;
        let mut link_config = LinkConfig::new(config.host.clone(), config.mode);
        link_config.ports = ports;
        link_config.timeouts = config.timeouts;
        let link = AiboLink::connect(link_config).map_err(link_lost)?;
        Ok(Self {
            link: Some(link),
            truth: None,
            to_linear: coded_to_linear_table(),
            pending: None,
            frame_size: None,
        })
    }

    /// The size of the robot's camera frames (`None` for a lockstep fake robot that renders
    /// nothing): the first observation is fetched for it and handed out by the next
    /// [`Robot::next_observation`], so nothing is skipped (in lockstep, no extra step).
    pub fn first_frame_size(&mut self) -> Result<Option<(u32, u32)>, RobotError> {
        if self.pending.is_none() {
            let obs = self.fetch()?;
            self.pending = Some(obs);
        }
        Ok(self
            .pending
            .as_ref()
            .and_then(|(obs, _)| obs.image.as_ref())
            .map(|image| (image.width(), image.height())))
    }

    /// From now on, a frame of another size than `width × height` is an error naming both
    /// (the vision's intrinsics were fitted to this size).
    pub fn expect_frame_size(&mut self, width: u32, height: u32) {
        self.frame_size = Some((width, height));
    }

    /// The next usable observation from the link, with its ground truth.
    fn fetch(&mut self) -> Result<(Observation, Option<GroundTruth>), RobotError> {
        // A frame that cannot be used (a JPEG that does not decode) is reported and skipped.
        for _ in 0..30 {
            let obs = self.link()?.next_observation().map_err(link_lost)?;
            self.report_faults();
            match self.observation(&obs) {
                Ok(observation) => return Ok((observation, obs.truth.map(GroundTruth::from))),
                Err(why) => eprintln!("warning: aibo link: frame skipped: {why}"),
            }
        }
        Err(RobotError::Backend {
            component: "camera",
            reason: "30 frames in a row could not be used".into(),
        })
    }

    fn link(&mut self) -> Result<&mut AiboLink, RobotError> {
        self.link.as_mut().ok_or_else(|| RobotError::LinkLost {
            reason: "the link is closed".into(),
        })
    }

    /// Prints the faults the link recovered from since the last call (stderr, one line each).
    fn report_faults(&self) {
        if let Some(link) = &self.link {
            let (faults, dropped) = link.take_faults();
            for fault in faults {
                eprintln!("warning: aibo link: {fault}");
            }
            if dropped > 0 {
                eprintln!("warning: aibo link: {dropped} more faults not shown");
            }
        }
    }

    /// Whether the robot runs in lockstep (the fake robot): [`reset_episode`](Self::reset_episode)
    /// and [`zenith_frame`](Self::zenith_frame) work only then.
    pub fn is_lockstep(&self) -> bool {
        self.link.as_ref().is_some_and(AiboLink::is_lockstep)
    }

    /// Starts the episode of experiment `experiment` of the run of `seed`. In lockstep the fake
    /// robot's body restarts exactly as the simulated backend's reset does
    /// (`Simulator::new(world, sim::experiment_seed(seed, experiment))`, time from 0, the
    /// renderer reused), and the next observation is that episode's frame 0. A free-running
    /// robot cannot be put back by the link: [`RobotError::OperatorNeeded`] (the caller asks the
    /// operator, who answers with Enter or the head button, [`wait_for_head_press`]).
    ///
    /// [`wait_for_head_press`]: Self::wait_for_head_press
    pub fn reset_episode(&mut self, seed: u64, experiment: u32) -> Result<(), RobotError> {
        if !self.is_lockstep() {
            self.link()?;
            return Err(RobotError::OperatorNeeded {
                what: format!(
                    "put the robot at the start for experiment {experiment} (a free-running robot cannot be reset over the link), then press Enter or the robot's head button"
                ),
            });
        }
        self.pending = None;
        self.truth = None;
        let result = self.link()?.reset_episode(seed, experiment);
        self.report_faults();
        result.map_err(link_lost)
    }

    /// The fake robot's zenith camera frame of its body now (after the last observation):
    /// 8-bit sRGB, the world's zenith camera size (480×360 by default), rendered as
    /// `SimRobot::render_zenith` renders it. Lockstep only (a real Aibo has no overhead view:
    /// the lab's camera is a `ZenithSource`).
    pub fn zenith_frame(&mut self) -> Result<image::RgbImage, RobotError> {
        let result = self.link()?.zenith_frame();
        self.report_faults();
        let ZenithImage {
            width, height, rgb, ..
        } = result.map_err(link_lost)?;
        image::RgbImage::from_raw(width, height, rgb).ok_or_else(|| RobotError::Backend {
            component: "zenith",
            reason: format!("a {width}×{height} zenith frame of the wrong size"),
        })
    }

    /// The head button's value in the newest world-state record (scaled pressure: about 0
    /// released, 1 pressed firmly), or `None` before the first record.
    pub fn head_button(&self) -> Option<f32> {
        let link = self.link.as_ref()?;
        link.world_states().newest().map(|(_, ws)| ws.head_button())
    }

    /// Whether the newest world-state record shows the head button pressed
    /// (`hw_bridge::codec::HEAD_BUTTON_PRESSED` or more).
    pub fn head_button_pressed(&self) -> bool {
        self.head_button()
            .is_some_and(|v| v >= hw_bridge::codec::HEAD_BUTTON_PRESSED)
    }

    /// Waits up to `timeout` for a press of the head button: a world-state record that arrives
    /// after this call with the button pressed (a button already held down counts once a new
    /// record shows it). `Ok(false)` when the time runs out; polling it with a short timeout
    /// lets a caller watch a terminal too. Free running: records come every 32 ms whether or not
    /// observations are asked for; in lockstep they come only with steps.
    pub fn wait_for_head_press(&mut self, timeout: Duration) -> Result<bool, RobotError> {
        let link = self.link()?;
        let slot = link.world_states();
        let after = slot.newest().map_or(0, |(seq, _)| seq);
        let deadline = Instant::now() + timeout;
        let got = slot
            .wait_for(
                after,
                deadline.saturating_duration_since(Instant::now()),
                |ws| ws.head_button_pressed(),
            )
            .map_err(link_lost)?;
        Ok(got.is_some())
    }

    /// Stops the walk, engages the e-stop and closes the link.
    pub fn shutdown(mut self) {
        self.report_faults();
        if let Some(link) = self.link.take() {
            link.shutdown();
        }
    }

    fn observation(&self, obs: &LinkObservation) -> Result<Observation, String> {
        let ws = &obs.world_state;
        let (tilt_rad, pan_rad, nod_rad) = ws.head_angles_rad();
        let (near_mm, far_mm, chest_mm) = ws.ir_mm();
        let image = match &obs.image {
            Some(image) => Some(self.gray_frame(image, obs.linear_luminance)?),
            None => None,
        };
        Ok(Observation {
            frame: obs.camera_frame,
            timestamp_ms: ws.timestamp_ms,
            head: HeadAngles {
                tilt_rad,
                pan_rad,
                nod_rad,
            },
            ir: IrReadings {
                near_mm,
                far_mm,
                chest_mm,
            },
            accel_m_per_s2: ws.accel_m_per_s2(),
            image,
        })
    }

    /// The Y channel as an 8-bit grey frame, converted to linear luminance unless it is already.
    fn gray_frame(&self, image: &Arc<CameraImage>, linear: bool) -> Result<GrayFrame, String> {
        let raw_coded = image
            .luminance_block()
            .filter(|_| !linear)
            .and_then(|block| match &block.payload {
                ChannelPayload::Raw(coded) => Some((block.width, block.height, coded)),
                _ => None,
            });
        let (w, h, pixels) = match raw_coded {
            // A raw gamma-coded block: linearised in the one pass that copies it.
            Some((w, h, coded)) => (
                w,
                h,
                coded.iter().map(|&p| self.to_linear[p as usize]).collect(),
            ),
            None => {
                let (w, h, mut pixels) = luminance(image)?;
                if !linear {
                    apply_luminance_table(&self.to_linear, &mut pixels);
                }
                (w, h, pixels)
            }
        };
        GrayFrame::new(w, h, pixels).map_err(|e| e.to_string())
    }
}

/// The image's gamma-coded (or, in lockstep, linear) luminance: the raw Y block, or a decoded
/// JPEG (a colour JPEG decodes to RGB; its luma is Y' = 0.299 R + 0.587 G + 0.114 B, the
/// BT.601 weights of the JFIF YCbCr the robot compressed).
fn luminance(image: &CameraImage) -> Result<(u32, u32, Vec<u8>), String> {
    if let Some(block) = image.luminance_block() {
        match &block.payload {
            ChannelPayload::Raw(pixels) => {
                return Ok((block.width, block.height, pixels.clone()));
            }
            ChannelPayload::JpegGrayscale(bytes) | ChannelPayload::JpegColor(bytes) => {
                return decode_jpeg(bytes, block.width, block.height);
            }
            ChannelPayload::Blank => {}
        }
    }
    // A colour JPEG can also come as the only block whatever its channel field says.
    for block in &image.blocks {
        if let ChannelPayload::JpegColor(bytes) = &block.payload {
            return decode_jpeg(bytes, block.width, block.height);
        }
    }
    Err(format!(
        "camera frame {} carries no luminance channel",
        image.frame
    ))
}

/// The ERS-7's largest camera layer; no JPEG from it can be bigger.
const MAX_JPEG_WIDTH: u32 = 416;
const MAX_JPEG_HEIGHT: u32 = 320;

/// Decodes one JPEG block of `width × height` pixels. The JFIF header's own size is checked
/// against the block's before anything is allocated (a 1 MiB JPEG may announce 65535×65535), and
/// a JPEG of any other size than its block says is an error.
fn decode_jpeg(bytes: &[u8], width: u32, height: u32) -> Result<(u32, u32, Vec<u8>), String> {
    let mut reader =
        image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Jpeg);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(width.min(MAX_JPEG_WIDTH));
    limits.max_image_height = Some(height.min(MAX_JPEG_HEIGHT));
    limits.max_alloc = Some(u64::from(width) * u64::from(height) * 3);
    reader.limits(limits);
    let decoded = reader.decode().map_err(|e| {
        format!("JPEG frame (block of {width}×{height}, at most {MAX_JPEG_WIDTH}×{MAX_JPEG_HEIGHT}): {e}")
    })?;
    let (w, h) = (decoded.width(), decoded.height());
    if (w, h) != (width, height) {
        return Err(format!(
            "JPEG frame is {w}×{h} but its block says {width}×{height}"
        ));
    }
    let pixels = match decoded {
        image::DynamicImage::ImageLuma8(grey) => grey.into_raw(),
        other => other
            .to_rgb8()
            .pixels()
            .map(|p| {
                let [r, g, b] = p.0;
                let y = 0.299 * r as f64 + 0.587 * g as f64 + 0.114 * b as f64;
                libm::round(y).clamp(0.0, 255.0) as u8
            })
            .collect(),
    };
    Ok((w, h, pixels))
}

/// The lockstep reply's ground truth is the simulator's, field for field.
impl From<Truth> for GroundTruth {
    fn from(t: Truth) -> Self {
        GroundTruth {
            x_m: t.x_m,
            y_m: t.y_m,
            yaw_rad: t.yaw_rad,
            in_contact: t.in_contact,
            contact_onsets: t.contact_onsets,
        }
    }
}

impl From<GroundTruth> for Truth {
    fn from(t: GroundTruth) -> Self {
        Truth {
            x_m: t.x_m,
            y_m: t.y_m,
            yaw_rad: t.yaw_rad,
            in_contact: t.in_contact,
            contact_onsets: t.contact_onsets,
        }
    }
}

impl Robot for AiboRobot {
    fn send_walk(&mut self, command: WalkCommand) -> Result<(), RobotError> {
        let values = [command.forward, command.strafe, command.turn];
        self.link()?.send_walk(values).map_err(link_lost)
    }

    fn send_head(&mut self, command: HeadCommand) -> Result<(), RobotError> {
        let values = [command.tilt, command.pan, command.nod];
        self.link()?.send_head(values).map_err(link_lost)
    }

    fn next_observation(&mut self) -> Result<Observation, RobotError> {
        let (observation, truth) = match self.pending.take() {
            Some(fetched) => fetched,
            None => self.fetch()?,
        };
        if let (Some((w, h)), Some(image)) = (self.frame_size, &observation.image)
            && (image.width(), image.height()) != (w, h)
        {
            return Err(RobotError::Backend {
                component: "camera",
                reason: format!(
                    "frame {} is {}×{}, but the run's camera model is {w}×{h}",
                    observation.frame,
                    image.width(),
                    image.height()
                ),
            });
        }
        self.truth = truth;
        Ok(observation)
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        self.truth
    }
}

impl Drop for AiboRobot {
    fn drop(&mut self) {
        if let Some(link) = self.link.take() {
            link.shutdown();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hw_bridge::codec::{ChannelBlock, Compression, Encoding};

    fn jpeg_image(payload: ChannelPayload, w: u32, h: u32) -> CameraImage {
        CameraImage {
            encoding: Encoding::Color,
            compression: Compression::Jpeg,
            width: w,
            height: h,
            timestamp_ms: 0,
            frame: 7,
            blocks: vec![ChannelBlock {
                width: w,
                height: h,
                layer: 4,
                channel: 0,
                payload,
            }],
        }
    }

    fn encode_jpeg(img: image::DynamicImage) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Jpeg).unwrap();
        out.into_inner()
    }

    #[test]
    fn a_raw_luminance_frame_is_taken_as_is() {
        let image = CameraImage::raw_luminance(2, 1, 4, 0, 3, vec![128, 255]);
        assert_eq!(luminance(&image).unwrap(), (2, 1, vec![128, 255]));
    }

    #[test]
    fn gamma_coded_frames_become_linear_and_lockstep_frames_stay() {
        let robot = AiboRobot {
            link: None,
            truth: None,
            to_linear: coded_to_linear_table(),
            pending: None,
            frame_size: None,
        };
        let image = Arc::new(CameraImage::raw_luminance(2, 1, 4, 0, 3, vec![128, 255]));
        let coded = robot.gray_frame(&image, false).unwrap();
        assert_eq!(coded.pixels(), [55, 255]);
        let linear = robot.gray_frame(&image, true).unwrap();
        assert_eq!(linear.pixels(), [128, 255]);
    }

    #[test]
    fn jpeg_frames_decode_to_their_luma() {
        let grey = image::GrayImage::from_pixel(16, 8, image::Luma([200]));
        let bytes = encode_jpeg(image::DynamicImage::ImageLuma8(grey));
        let (w, h, px) =
            luminance(&jpeg_image(ChannelPayload::JpegGrayscale(bytes), 16, 8)).unwrap();
        assert_eq!((w, h), (16, 8));
        assert!(px.iter().all(|&p| p.abs_diff(200) <= 2), "{px:?}");

        // Pure green: Y' = 0.587 · 255 ≈ 150.
        let green = image::RgbImage::from_pixel(16, 8, image::Rgb([0, 255, 0]));
        let bytes = encode_jpeg(image::DynamicImage::ImageRgb8(green));
        let (_, _, px) = luminance(&jpeg_image(ChannelPayload::JpegColor(bytes), 16, 8)).unwrap();
        assert!(px.iter().all(|&p| p.abs_diff(150) <= 4), "{px:?}");
    }

    #[test]
    fn a_corrupt_jpeg_is_an_error_not_a_panic() {
        let image = jpeg_image(ChannelPayload::JpegColor(vec![0xFF, 0xD8, 1, 2, 3]), 4, 4);
        assert!(luminance(&image).unwrap_err().contains("JPEG"));
    }

    /// A JFIF header that announces `width × height` (SOF0 patched), with the tiny image's scan.
    fn jpeg_announcing(width: u16, height: u16) -> Vec<u8> {
        let grey = image::GrayImage::from_pixel(16, 8, image::Luma([90]));
        let mut bytes = encode_jpeg(image::DynamicImage::ImageLuma8(grey));
        let sof = bytes
            .windows(2)
            .position(|w| w == [0xFF, 0xC0])
            .expect("a baseline JPEG has an SOF0 marker");
        // FF C0, length (2), precision (1), height (2), width (2).
        bytes[sof + 5..sof + 7].copy_from_slice(&height.to_be_bytes());
        bytes[sof + 7..sof + 9].copy_from_slice(&width.to_be_bytes());
        bytes
    }

    #[test]
    fn a_jpeg_announcing_more_pixels_than_its_block_is_refused_before_decoding() {
        let bytes = jpeg_announcing(16000, 10000);
        assert!(bytes.len() < 1 << 20);
        let image = jpeg_image(ChannelPayload::JpegGrayscale(bytes), 16, 8);
        let err = luminance(&image).unwrap_err();
        // Refused by the dimension limit on the header, not after a 160 MB decode.
        assert!(err.contains("16×8") && err.contains("limit"), "{err}");
    }

    #[test]
    fn a_jpeg_smaller_than_its_block_is_an_error() {
        let grey = image::GrayImage::from_pixel(16, 8, image::Luma([90]));
        let bytes = encode_jpeg(image::DynamicImage::ImageLuma8(grey));
        let image = jpeg_image(ChannelPayload::JpegGrayscale(bytes), 32, 16);
        let err = luminance(&image).unwrap_err();
        assert!(err.contains("16×8") && err.contains("32×16"), "{err}");
    }

    #[test]
    fn a_block_larger_than_the_largest_camera_layer_is_refused() {
        let bytes = jpeg_announcing(1000, 8);
        let image = jpeg_image(ChannelPayload::JpegGrayscale(bytes), 1000, 8);
        let err = luminance(&image).unwrap_err();
        assert!(
            err.contains("416×320") && err.contains("exceeds limit"),
            "{err}"
        );
    }
}
