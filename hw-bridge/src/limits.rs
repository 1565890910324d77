//! Named limits on what a peer may announce, checked before any allocation.
//!
//! The TekkotsuMon streams carry lengths and image sizes chosen by the robot. A decoder compares
//! each announced size with these limits *before* it asks for more bytes or allocates a buffer,
//! so a corrupt or hostile stream costs an error, never a large allocation (`STYLE.md`,
//! "allocating a buffer of whatever size a peer announces").

/// Largest raw image a camera message may carry: the ERS-7's biggest layer (416×320, rebuilt from
/// the four Y sub-bands) with three channels, 399 360 bytes. Checked against the header's
/// `width × height × channels` and the sum of the raw channel blocks.
pub const MAX_IMAGE_BYTES: usize = 416 * 320 * 3;

/// Largest JPEG payload a channel block may announce: 1 MiB. A stock 104×80 colour frame at
/// quality 85 is about 2.5 KB (aibo-ers7.md §2.8), a 416×320 one well under 100 KB.
pub const MAX_JPEG_BYTES: usize = 1 << 20;

/// Largest LoadSave string (content bytes, without the length and the NUL): 64 KiB. Covers the
/// `#POS` sensor dumps the camera stream can interleave, which are a few KB.
pub const MAX_LOADSAVE_STRING_BYTES: usize = 64 * 1024;

/// Longest text line (e-stop, Controller) accepted, including its `\n`: 1 KiB. The e-stop
/// server's own buffer is 300 bytes, the Controller's menu lines are far shorter.
pub const MAX_TEXT_LINE_BYTES: usize = 1024;

/// Longest model name at the start of a world-state record, including its NUL: 32 bytes
/// (`"ERS-7\0"` is 6).
pub const MAX_MODEL_NAME_BYTES: usize = 32;

/// Most channel blocks one camera message may carry (Y, U, V).
pub const MAX_CHANNEL_BLOCKS: usize = 3;

/// Longest format name a channel block may carry, in bytes (`"JPEGGrayscale"` is 13; the
/// decoder rejects any other name, this only bounds the header before it is compared).
pub const MAX_FORMAT_NAME_BYTES: usize = 32;

/// Upper bound of one camera message on the wire: the larger of a LoadSave string message and an
/// image (TekkotsuImage header, three block headers, the raw and the JPEG payload limits). A
/// stream decoder's buffer never grows beyond this plus one read chunk.
pub const MAX_CAMERA_MESSAGE_BYTES: usize = {
    let string_message = 4 + MAX_LOADSAVE_STRING_BYTES + 1;
    let block_header = 13 + 16 + 4 + MAX_FORMAT_NAME_BYTES + 1 + 4;
    let image_message =
        18 + 24 + MAX_CHANNEL_BLOCKS * block_header + MAX_IMAGE_BYTES + MAX_JPEG_BYTES;
    if string_message > image_message {
        string_message
    } else {
        image_message
    }
};

/// Widest zenith frame the lockstep extension's `ZNTH` reply may announce: 1920 pixels (the
/// worlds' zenith camera is 480 wide; a 1080p webcam's frame is the largest we expect).
pub const MAX_ZENITH_WIDTH: u32 = 1920;

/// Tallest zenith frame a `ZNTH` reply may announce: 1440 pixels.
pub const MAX_ZENITH_HEIGHT: u32 = 1440;

/// Largest zenith frame a `ZNTH` reply may carry: `MAX_ZENITH_WIDTH × MAX_ZENITH_HEIGHT` sRGB
/// pixels of 3 bytes, 8 294 400 bytes (the default 480×360 frame is 518 400).
pub const MAX_ZENITH_IMAGE_BYTES: usize =
    MAX_ZENITH_WIDTH as usize * MAX_ZENITH_HEIGHT as usize * 3;
