//! Reading an image file of any format the `image` crate decodes as an 8-bit greyscale frame
//! (colour becomes luminance, Rec. 709 weights), for the `vision` and `features` commands.

use std::path::Path;

use anyhow::{Context, bail};

use crate::robot::GrayFrame;

/// Loads `path` as a greyscale frame; an unreadable, undecodable or empty image is an error that
/// names the file.
pub fn load_gray(path: &Path) -> anyhow::Result<GrayFrame> {
    let decoded = crate::image_file::open(path).with_context(|| path.display().to_string())?;
    let (width, height) = (decoded.width(), decoded.height());
    if width == 0 || height == 0 {
        bail!(
            "{}: the image is empty ({width}×{height} pixels)",
            path.display()
        );
    }
    let luma = decoded.into_luma8();
    GrayFrame::new(width, height, luma.into_raw())
        .with_context(|| format!("{}: pixel buffer does not match its size", path.display()))
}
