//! A V4L2 webcam as the zenith source (cargo feature `v4l2`; the `v4l` crate's bindings are
//! generated with bindgen, which needs libclang at build time).
//!
//! The device is asked for 640×480 YUYV; whatever format it settles on is used if it is YUYV,
//! MJPG or RGB3, at the size it gives (the simulated zenith camera is 480×360; a real one is
//! calibrated separately). Frames are converted to 8-bit sRGB: YUYV with the BT.601
//! limited-range matrix, MJPG through the JPEG decoder. Capture uses four mmap buffers.

use v4l::FourCC;
use v4l::buffer::Type;
use v4l::io::mmap::Stream as MmapStream;
use v4l::io::traits::CaptureStream;
use v4l::prelude::Device;
use v4l::video::Capture;

use super::{ZenithError, ZenithFrame, ZenithSource};

/// A V4L2 capture device.
pub struct V4l2Source {
    device: String,
    // The stream keeps its own handle to the device; the device is kept for its lifetime.
    stream: MmapStream<'static>,
    _dev: Device,
    width: u32,
    height: u32,
    fourcc: [u8; 4],
}

impl std::fmt::Debug for V4l2Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "V4l2Source({}, {}×{} {})",
            self.device,
            self.width,
            self.height,
            String::from_utf8_lossy(&self.fourcc)
        )
    }
}

impl V4l2Source {
    /// Opens `device` (e.g. `/dev/video0`) and starts streaming.
    pub fn open(device: &str) -> Result<Self, ZenithError> {
        let err = |what: &str, e: std::io::Error| ZenithError::Device {
            device: device.to_owned(),
            reason: format!("{what}: {e}"),
        };
        let dev = Device::with_path(device).map_err(|e| err("opening", e))?;
        let mut wanted = dev.format().map_err(|e| err("reading the format", e))?;
        wanted.width = 640;
        wanted.height = 480;
        wanted.fourcc = FourCC::new(b"YUYV");
        let format = match dev.set_format(&wanted) {
            Ok(f) => f,
            Err(_) => dev.format().map_err(|e| err("reading the format", e))?,
        };
        let fourcc = format.fourcc.repr;
        if !matches!(&fourcc, b"YUYV" | b"MJPG" | b"RGB3") {
            return Err(ZenithError::Device {
                device: device.to_owned(),
                reason: format!(
                    "pixel format {} is not one of YUYV, MJPG, RGB3",
                    String::from_utf8_lossy(&fourcc)
                ),
            });
        }
        let stream = MmapStream::with_buffers(&dev, Type::VideoCapture, 4)
            .map_err(|e| err("starting the stream", e))?;
        Ok(Self {
            device: device.to_owned(),
            stream,
            _dev: dev,
            width: format.width,
            height: format.height,
            fourcc,
        })
    }
}

/// One captured buffer as an sRGB image.
fn convert(fourcc: &[u8; 4], w: u32, h: u32, data: &[u8]) -> Result<image::RgbImage, String> {
    match fourcc {
        b"YUYV" => {
            let need = w as usize * h as usize * 2;
            if data.len() < need {
                return Err(format!("YUYV frame of {} bytes, {need} needed", data.len()));
            }
            let mut rgb = Vec::with_capacity(w as usize * h as usize * 3);
            for quad in data[..need].chunks_exact(4) {
                let (y0, u, y1, v) = (quad[0], quad[1], quad[2], quad[3]);
                for y in [y0, y1] {
                    rgb.extend_from_slice(&yuv_to_rgb(y, u, v));
                }
            }
            image::RgbImage::from_raw(w, h, rgb).ok_or_else(|| "bad frame size".into())
        }
        b"RGB3" => {
            let need = w as usize * h as usize * 3;
            if data.len() < need {
                return Err(format!("RGB3 frame of {} bytes, {need} needed", data.len()));
            }
            image::RgbImage::from_raw(w, h, data[..need].to_vec())
                .ok_or_else(|| "bad frame size".into())
        }
        _ => image::load_from_memory_with_format(data, image::ImageFormat::Jpeg)
            .map(|i| i.to_rgb8())
            .map_err(|e| format!("MJPG frame: {e}")),
    }
}

/// BT.601 limited-range YCbCr → sRGB bytes.
fn yuv_to_rgb(y: u8, u: u8, v: u8) -> [u8; 3] {
    let c = 1.164 * (y as f64 - 16.0);
    let d = u as f64 - 128.0;
    let e = v as f64 - 128.0;
    let byte = |x: f64| libm::round(x).clamp(0.0, 255.0) as u8;
    [
        byte(c + 1.596 * e),
        byte(c - 0.392 * d - 0.813 * e),
        byte(c + 2.017 * d),
    ]
}

impl ZenithSource for V4l2Source {
    fn next_frame(&mut self) -> Result<ZenithFrame, ZenithError> {
        let (data, _meta) = self.stream.next().map_err(|e| ZenithError::Device {
            device: self.device.clone(),
            reason: format!("capturing: {e}"),
        })?;
        let image = convert(&self.fourcc, self.width, self.height, data).map_err(|reason| {
            ZenithError::Device {
                device: self.device.clone(),
                reason,
            }
        })?;
        Ok(ZenithFrame { image })
    }

    fn describe(&self) -> String {
        format!("v4l2:{}", self.device)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yuyv_grey_and_colour_convert_with_the_bt601_matrix() {
        // Black, white and mid grey (limited range: 16, 235, 126), neutral chroma.
        assert_eq!(yuv_to_rgb(16, 128, 128), [0, 0, 0]);
        assert_eq!(yuv_to_rgb(235, 128, 128), [255, 255, 255]);
        let img = convert(b"YUYV", 2, 1, &[16, 128, 235, 128]).unwrap();
        assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(1, 0).0, [255, 255, 255]);
        // Strong red: Cr high.
        let [r, g, b] = yuv_to_rgb(81, 90, 240);
        assert!(r > 240 && g < 10 && b < 10, "{r} {g} {b}");
        assert!(convert(b"YUYV", 4, 4, &[0; 10]).is_err());
    }
}
