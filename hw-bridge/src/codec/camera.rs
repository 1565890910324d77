//! The raw camera stream, port 10011 (aibo-ers7.md §2.8; TK5 `Behaviors/Mon/RawCam.cc`, TK4
//! `tools/mon/org/tekkotsu/mon/TCPVisionListener.java`).
//!
//! Every message starts with a LoadSave string that says what follows:
//!
//! ```text
//!   "TekkotsuImage"   i32 encoding (0 colour, 1 single channel), i32 compression (0 none, 1 jpeg),
//!                     u32 width, u32 height (largest layer sent), u32 timestamp ms, u32 frame,
//!                     then one block per channel (3 for colour, 1 for single channel):
//!     "FbkImage"      u32 width, u32 height, i32 layer, i32 channel (0 Y, 1 U, 2 V),
//!                     LoadSave format, then its payload:
//!       "RawImage"       width·height bytes, row-major
//!       "JPEGColor"      u32 n + n bytes of JFIF; covers all channels, ends the block list
//!       "JPEGGrayscale"  u32 n + n bytes of JFIF
//!       "blank"          nothing (a channel left out)
//!   "CloseConnection" the server is shutting down
//!   "#POS\n…"         a posture dump (after `startSensors`), passed through as bytes
//! ```
//!
//! A stream has no framing, so a frame that the sender cut short is read on into the next one.
//! The decoder looks for the next frame's 18-byte header inside each payload; when it finds one
//! the frame is rejected ([`DecodeError::FrameCutShort`]) and the stream resumes at that header.

use super::cursor::{Cursor, Fail, finish, put_loadsave};
use super::loadsave::check_loadsave_len;
use super::{Decode, Decoded, Encode};
use crate::error::{DecodeError, EncodeError, excerpt};
use crate::limits::{
    MAX_CAMERA_MESSAGE_BYTES, MAX_CHANNEL_BLOCKS, MAX_FORMAT_NAME_BYTES, MAX_IMAGE_BYTES,
    MAX_JPEG_BYTES, MAX_LOADSAVE_STRING_BYTES,
};

/// The 18 bytes that start every image message: LoadSave `"TekkotsuImage"`.
pub const TEKKOTSU_IMAGE_MAGIC: &[u8; 18] = b"\x0D\x00\x00\x00TekkotsuImage\x00";

const CLOSE_CONNECTION: &str = "CloseConnection";
const SENSORS_PREFIX: &[u8] = b"#POS\n";

/// `vision.rawcam.encoding`: which channels are sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// 0: colour, three channel blocks (Y, U, V) or one `JPEGColor` block.
    Color,
    /// 1: one channel (`vision.rawcam.channel`, 0 = Y).
    SingleChannel,
}

/// `vision.rawcam.compression`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// 0: raw bytes.
    None,
    /// 1: JPEG.
    Jpeg,
}

impl Encoding {
    fn wire(self) -> i32 {
        match self {
            Encoding::Color => 0,
            Encoding::SingleChannel => 1,
        }
    }

    /// Channel blocks an image of this encoding carries at most.
    pub fn channels(self) -> usize {
        match self {
            Encoding::Color => 3,
            Encoding::SingleChannel => 1,
        }
    }
}

impl Compression {
    fn wire(self) -> i32 {
        match self {
            Compression::None => 0,
            Compression::Jpeg => 1,
        }
    }
}

/// What a channel block carries.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ChannelPayload {
    /// `RawImage`: `width × height` bytes, row-major.
    Raw(Vec<u8>),
    /// `JPEGColor`: one JFIF image of all three channels (a standard decoder gives RGB).
    JpegColor(Vec<u8>),
    /// `JPEGGrayscale`: one JFIF image of this block's channel.
    JpegGrayscale(Vec<u8>),
    /// `blank`: the channel was left out.
    Blank,
}

impl ChannelPayload {
    fn format_name(&self) -> &'static str {
        match self {
            ChannelPayload::Raw(_) => "RawImage",
            ChannelPayload::JpegColor(_) => "JPEGColor",
            ChannelPayload::JpegGrayscale(_) => "JPEGGrayscale",
            ChannelPayload::Blank => "blank",
        }
    }
}

/// One `FbkImage` block.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelBlock {
    /// Width in pixels of this channel's layer.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Filter-bank layer (5 − skip on the ERS-7; −1 for a `blank` block).
    pub layer: i32,
    /// Channel: 0 Y, 1 U (Cb), 2 V (Cr), more for Y derivatives.
    pub channel: i32,
    /// The data.
    pub payload: ChannelPayload,
}

/// One camera image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CameraImage {
    /// Colour or single channel.
    pub encoding: Encoding,
    /// None or JPEG.
    pub compression: Compression,
    /// Width of the largest layer sent (pixels).
    pub width: u32,
    /// Height of the largest layer sent.
    pub height: u32,
    /// Robot clock, milliseconds since boot.
    pub timestamp_ms: u32,
    /// Camera frame number.
    pub frame: u32,
    /// The channel blocks, in the order sent.
    pub blocks: Vec<ChannelBlock>,
}

/// One message on the camera stream.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CameraMessage {
    /// An image.
    Image(CameraImage),
    /// `CloseConnection`: the server is stopping; the connection ends.
    CloseConnection,
    /// A `#POS` posture dump, as sent (bytes, starting with `#POS\n`).
    Sensors(Vec<u8>),
}

impl CameraImage {
    /// A raw single-channel image of the Y channel (what the bridge asks the robot for: TCP,
    /// single channel, uncompressed, the 208×160 layer = layer 4 on the ERS-7).
    pub fn raw_luminance(
        width: u32,
        height: u32,
        layer: i32,
        timestamp_ms: u32,
        frame: u32,
        pixels: Vec<u8>,
    ) -> Self {
        CameraImage {
            encoding: Encoding::SingleChannel,
            compression: Compression::None,
            width,
            height,
            timestamp_ms,
            frame,
            blocks: vec![ChannelBlock {
                width,
                height,
                layer,
                channel: 0,
                payload: ChannelPayload::Raw(pixels),
            }],
        }
    }

    /// The block carrying the Y (luminance) channel, if any.
    pub fn luminance_block(&self) -> Option<&ChannelBlock> {
        self.blocks
            .iter()
            .find(|b| b.channel == 0 && !matches!(b.payload, ChannelPayload::Blank))
    }

    fn validate(&self) -> Result<(), EncodeError> {
        let bad = |reason: String| EncodeError::Inconsistent {
            what: "camera image",
            reason,
        };
        if self.width == 0 || self.height == 0 {
            return Err(bad(format!("size {}×{} is empty", self.width, self.height)));
        }
        let announced = self.width as u64 * self.height as u64 * self.encoding.channels() as u64;
        if announced > MAX_IMAGE_BYTES as u64 {
            return Err(EncodeError::TooLarge {
                what: "camera image",
                size: announced as usize,
                limit_name: "MAX_IMAGE_BYTES",
                limit: MAX_IMAGE_BYTES,
            });
        }
        let n = self.encoding.channels();
        if self.blocks.is_empty() || self.blocks.len() > n {
            return Err(bad(format!(
                "{} blocks for an encoding of {n} channels",
                self.blocks.len()
            )));
        }
        let (mut raw_total, mut jpeg_total) = (0usize, 0usize);
        for (i, block) in self.blocks.iter().enumerate() {
            let is_last = i + 1 == self.blocks.len();
            let jpeg_color = matches!(block.payload, ChannelPayload::JpegColor(_));
            if jpeg_color && !is_last {
                return Err(bad("a JPEGColor block must be the last".into()));
            }
            if is_last && self.blocks.len() < n && !jpeg_color {
                return Err(bad(format!(
                    "{} blocks for {n} channels, and the last is not JPEGColor",
                    self.blocks.len()
                )));
            }
            if block.width > self.width || block.height > self.height {
                return Err(bad(format!(
                    "block {i} of {}×{} is larger than the image",
                    block.width, block.height
                )));
            }
            match &block.payload {
                ChannelPayload::Raw(px) => {
                    if px.len() != block.width as usize * block.height as usize {
                        return Err(bad(format!(
                            "block {i}: {} bytes for {}×{}",
                            px.len(),
                            block.width,
                            block.height
                        )));
                    }
                    raw_total += px.len();
                }
                ChannelPayload::JpegColor(j) | ChannelPayload::JpegGrayscale(j) => {
                    jpeg_total += j.len();
                }
                ChannelPayload::Blank => {}
            }
        }
        if raw_total > MAX_IMAGE_BYTES {
            return Err(EncodeError::TooLarge {
                what: "raw payload",
                size: raw_total,
                limit_name: "MAX_IMAGE_BYTES",
                limit: MAX_IMAGE_BYTES,
            });
        }
        if jpeg_total > MAX_JPEG_BYTES {
            return Err(EncodeError::TooLarge {
                what: "JPEG payload",
                size: jpeg_total,
                limit_name: "MAX_JPEG_BYTES",
                limit: MAX_JPEG_BYTES,
            });
        }
        Ok(())
    }
}

impl Encode for CameraImage {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        self.validate()?;
        out.extend_from_slice(TEKKOTSU_IMAGE_MAGIC);
        for v in [self.encoding.wire(), self.compression.wire()] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for v in [self.width, self.height, self.timestamp_ms, self.frame] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for block in &self.blocks {
            put_loadsave(out, b"FbkImage");
            out.extend_from_slice(&block.width.to_le_bytes());
            out.extend_from_slice(&block.height.to_le_bytes());
            out.extend_from_slice(&block.layer.to_le_bytes());
            out.extend_from_slice(&block.channel.to_le_bytes());
            put_loadsave(out, block.payload.format_name().as_bytes());
            match &block.payload {
                ChannelPayload::Raw(px) => out.extend_from_slice(px),
                ChannelPayload::JpegColor(j) | ChannelPayload::JpegGrayscale(j) => {
                    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
                    out.extend_from_slice(j);
                }
                ChannelPayload::Blank => {}
            }
        }
        Ok(())
    }
}

impl Encode for CameraMessage {
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        match self {
            CameraMessage::Image(image) => image.encode(out),
            CameraMessage::CloseConnection => {
                put_loadsave(out, CLOSE_CONNECTION.as_bytes());
                Ok(())
            }
            CameraMessage::Sensors(text) => {
                if !text.starts_with(SENSORS_PREFIX) {
                    return Err(EncodeError::BadText {
                        what: "sensor dump",
                        text: excerpt(text),
                        reason: "a sensor dump starts with \"#POS\\n\"",
                    });
                }
                check_loadsave_len("sensor dump", text.len())?;
                put_loadsave(out, text);
                Ok(())
            }
        }
    }
}

/// Where a parsed block's payload lies in the input, before anything is copied.
#[derive(Clone, Copy)]
struct BlockSpan {
    width: u32,
    height: u32,
    layer: i32,
    channel: i32,
    kind: u8, // 0 raw, 1 jpeg colour, 2 jpeg grey, 3 blank
    start: usize,
    len: usize,
}

fn decode_image(cur: &mut Cursor<'_>) -> Result<(CameraImage, usize), Fail> {
    let at = cur.pos();
    let encoding = match cur.i32()? {
        0 => Encoding::Color,
        1 => Encoding::SingleChannel,
        other => return Err(cur.unknown(at, "encoding", other.to_string())),
    };
    let at = cur.pos();
    let compression = match cur.i32()? {
        0 => Compression::None,
        1 => Compression::Jpeg,
        other => return Err(cur.unknown(at, "compression", other.to_string())),
    };
    let size_at = cur.pos();
    let width = cur.u32()?;
    let height = cur.u32()?;
    if width == 0 || height == 0 {
        return Err(cur.invalid(size_at, "size", format!("{width}×{height} is empty")));
    }
    let announced = width as u64 * height as u64 * encoding.channels() as u64;
    if announced > MAX_IMAGE_BYTES as u64 {
        return Err(cur.too_large(
            size_at,
            "width × height × channels",
            announced,
            "MAX_IMAGE_BYTES",
            MAX_IMAGE_BYTES as u64,
        ));
    }
    let timestamp_ms = cur.u32()?;
    let frame = cur.u32()?;

    let mut spans = [None::<BlockSpan>; MAX_CHANNEL_BLOCKS];
    let (mut raw_total, mut jpeg_total) = (0u64, 0u64);
    for slot in spans.iter_mut().take(encoding.channels()) {
        cur.expect_loadsave("block creator", "FbkImage")?;
        let dims_at = cur.pos();
        let bw = cur.u32()?;
        let bh = cur.u32()?;
        if bw > width || bh > height {
            return Err(cur.invalid(
                dims_at,
                "channel size",
                format!("{bw}×{bh} exceeds the image's {width}×{height}"),
            ));
        }
        let layer = cur.i32()?;
        let channel = cur.i32()?;
        let fmt_at = cur.pos();
        let format = cur.loadsave(
            "image format",
            MAX_FORMAT_NAME_BYTES,
            "MAX_FORMAT_NAME_BYTES",
        )?;
        let (kind, len) = match format {
            b"RawImage" => {
                let n = bw as u64 * bh as u64;
                raw_total += n;
                if raw_total > MAX_IMAGE_BYTES as u64 {
                    return Err(cur.too_large(
                        dims_at,
                        "raw payload",
                        raw_total,
                        "MAX_IMAGE_BYTES",
                        MAX_IMAGE_BYTES as u64,
                    ));
                }
                (0u8, n as usize)
            }
            b"JPEGColor" | b"JPEGGrayscale" => {
                let len_at = cur.pos();
                let n = cur.u32()? as u64;
                jpeg_total += n;
                if jpeg_total > MAX_JPEG_BYTES as u64 {
                    return Err(cur.too_large(
                        len_at,
                        "JPEG length",
                        jpeg_total,
                        "MAX_JPEG_BYTES",
                        MAX_JPEG_BYTES as u64,
                    ));
                }
                (if format == b"JPEGColor" { 1 } else { 2 }, n as usize)
            }
            b"blank" => (3, 0),
            other => return Err(cur.unknown(fmt_at, "image format", excerpt(other))),
        };
        let start = cur.pos();
        cur.take(len)?;
        *slot = Some(BlockSpan {
            width: bw,
            height: bh,
            layer,
            channel,
            kind,
            start,
            len,
        });
        if kind == 1 {
            break; // JPEGColor covers all channels (TCPVisionListener: i = channels)
        }
    }

    // A payload holding the next frame's header means this frame was cut short.
    let bytes = cur.bytes();
    for span in spans.iter().flatten() {
        if let Some(found) = find_magic(bytes, span.start, span.start + span.len) {
            return Err(Fail::Bad(DecodeError::FrameCutShort {
                frame,
                offset: found as u64,
                resume_at: found,
            }));
        }
    }
    let blocks = spans
        .iter()
        .flatten()
        .map(|s| {
            let data = &bytes[s.start..s.start + s.len];
            ChannelBlock {
                width: s.width,
                height: s.height,
                layer: s.layer,
                channel: s.channel,
                payload: match s.kind {
                    0 => ChannelPayload::Raw(data.to_vec()),
                    1 => ChannelPayload::JpegColor(data.to_vec()),
                    2 => ChannelPayload::JpegGrayscale(data.to_vec()),
                    _ => ChannelPayload::Blank,
                },
            }
        })
        .collect();
    Ok((
        CameraImage {
            encoding,
            compression,
            width,
            height,
            timestamp_ms,
            frame,
            blocks,
        },
        cur.pos(),
    ))
}

/// The first position in `start..end` where [`TEKKOTSU_IMAGE_MAGIC`] begins, compared against
/// the bytes available (which may run past `end` into the next message).
///
/// A frame cut by 18 bytes or more always holds the whole next header and is always caught. A
/// frame cut by fewer holds only the start of it; that is caught when the rest has already
/// arrived, and otherwise the next message fails to decode right after (the connection is then
/// reset). The decoder never waits for bytes beyond a frame to decide, so a complete frame is
/// handed out as soon as its last byte arrives.
fn find_magic(bytes: &[u8], start: usize, end: usize) -> Option<usize> {
    let magic = TEKKOTSU_IMAGE_MAGIC;
    let mut p = start;
    while p < end {
        let rel = bytes[p..end].iter().position(|&b| b == magic[0])?;
        p += rel;
        if bytes.len() >= p + magic.len() && &bytes[p..p + magic.len()] == magic {
            return Some(p);
        }
        p += 1;
    }
    None
}

impl Decode for CameraMessage {
    const RECORD: &'static str = "camera message";
    const MAX_RECORD_BYTES: usize = MAX_CAMERA_MESSAGE_BYTES;

    fn decode(bytes: &[u8]) -> Result<Decoded<Self>, DecodeError> {
        let mut cur = Cursor::new(bytes, Self::RECORD);
        finish((|| {
            let tag = cur.loadsave(
                "message type",
                MAX_LOADSAVE_STRING_BYTES,
                "MAX_LOADSAVE_STRING_BYTES",
            )?;
            if tag == b"TekkotsuImage" {
                let (image, used) = decode_image(&mut cur)?;
                Ok((CameraMessage::Image(image), used))
            } else if tag == CLOSE_CONNECTION.as_bytes() {
                Ok((CameraMessage::CloseConnection, cur.pos()))
            } else if tag.starts_with(SENSORS_PREFIX) {
                Ok((CameraMessage::Sensors(tag.to_vec()), cur.pos()))
            } else {
                Err(Fail::Bad(DecodeError::BadMagic {
                    record: cur.record(),
                    offset: 0,
                    expected: "\"TekkotsuImage\", \"CloseConnection\" or \"#POS\\n…\"",
                    found: excerpt(tag),
                }))
            }
        })())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: u32, h: u32) -> Vec<u8> {
        (0..w * h).map(|i| (i % 251) as u8).collect()
    }

    #[test]
    fn a_raw_grey_frame_round_trips() {
        let image = CameraImage::raw_luminance(208, 160, 4, 1000, 30, gradient(208, 160));
        let msg = CameraMessage::Image(image);
        let bytes = msg.to_bytes().unwrap();
        assert_eq!(bytes.len(), 18 + 24 + 13 + 16 + 13 + 208 * 160);
        assert_eq!(
            CameraMessage::decode_complete(&bytes).unwrap(),
            (msg, bytes.len())
        );
    }

    #[test]
    fn a_jpeg_color_block_ends_the_block_list() {
        let image = CameraImage {
            encoding: Encoding::Color,
            compression: Compression::Jpeg,
            width: 104,
            height: 80,
            timestamp_ms: 5,
            frame: 6,
            blocks: vec![ChannelBlock {
                width: 104,
                height: 80,
                layer: 3,
                channel: 0,
                payload: ChannelPayload::JpegColor(vec![0xFF, 0xD8, 0xFF, 0xD9]),
            }],
        };
        let bytes = image.to_bytes().unwrap();
        // The default packet: 89 bytes of header, then the JPEG (aibo-ers7.md §2.8).
        assert_eq!(bytes.len(), 89 + 4);
        assert_eq!(
            CameraMessage::decode_complete(&bytes).unwrap().0,
            CameraMessage::Image(image)
        );
    }

    #[test]
    fn an_oversized_image_is_refused_at_its_size_field() {
        let mut bytes = TEKKOTSU_IMAGE_MAGIC.to_vec();
        bytes.extend_from_slice(&1i32.to_le_bytes());
        bytes.extend_from_slice(&0i32.to_le_bytes());
        bytes.extend_from_slice(&10_000u32.to_le_bytes());
        bytes.extend_from_slice(&10_000u32.to_le_bytes());
        let err = CameraMessage::decode(&bytes).unwrap_err();
        assert!(
            matches!(err, DecodeError::TooLarge { offset: 26, .. }),
            "{err}"
        );
    }

    #[test]
    fn a_frame_cut_short_is_detected_and_points_at_the_next_header() {
        let a = CameraMessage::Image(CameraImage::raw_luminance(20, 10, 4, 0, 1, vec![7; 200]))
            .to_bytes()
            .unwrap();
        let b = CameraMessage::Image(CameraImage::raw_luminance(20, 10, 4, 33, 2, vec![9; 200]))
            .to_bytes()
            .unwrap();
        let cut = a.len() - 150; // 150 payload bytes of frame 1 lost
        let mut stream = a[..cut].to_vec();
        stream.extend_from_slice(&b);
        stream.extend_from_slice(&b);
        let err = CameraMessage::decode(&stream).unwrap_err();
        assert_eq!(err.resume_at(), Some(cut));
        let (next, _) = CameraMessage::decode_complete(&stream[cut..]).unwrap();
        assert!(matches!(
            next,
            CameraMessage::Image(CameraImage { frame: 2, .. })
        ));
    }

    #[test]
    fn close_connection_is_a_bare_loadsave_string() {
        let bytes = CameraMessage::CloseConnection.to_bytes().unwrap();
        assert_eq!(&bytes[..4], &[15, 0, 0, 0]);
        assert_eq!(
            CameraMessage::decode_complete(&bytes).unwrap(),
            (CameraMessage::CloseConnection, 20)
        );
    }
}
