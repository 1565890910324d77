//! Decoding image files (texture images, the `vision` and `features` commands' frames, zenith
//! recordings) under the `image` crate's default memory limit, with errors that say what is
//! wrong once: an image refused by the limit names the size its header claims and the limit.

use std::io::Cursor;
use std::path::Path;

use image::{DynamicImage, ImageDecoder, ImageError, ImageReader};

/// Why an image could not be decoded. The caller names the file.
#[derive(Debug, thiserror::Error)]
pub enum ImageFileError {
    /// The file could not be read.
    #[error("cannot read the image: {0}")]
    Read(std::io::Error),
    /// The bytes are no format this build decodes.
    #[error("not an image this build decodes (PNG, JPEG, GIF, BMP, PNM or TIFF)")]
    UnknownFormat,
    /// Decoding it would take more memory than the decoder allows.
    #[error(
        "the image claims {width}×{height} pixels ({} decoded), over the decoder's memory limit \
         of {}",
        bytes_text(*decoded_bytes),
        bytes_text(*limit_bytes)
    )]
    TooLarge {
        /// Width its header claims (pixels).
        width: u32,
        /// Height its header claims (pixels).
        height: u32,
        /// Bytes the decoded image would take.
        decoded_bytes: u64,
        /// The decoder's limit (bytes).
        limit_bytes: u64,
    },
    /// The decoder refused the data.
    #[error("cannot decode the image: {0}")]
    Decode(String),
}

/// The decoder's memory limit (the `image` crate's default, 512 MiB).
pub fn memory_limit_bytes() -> u64 {
    image::Limits::default().max_alloc.unwrap_or(u64::MAX)
}

/// Reads and decodes an image file (format from its contents).
pub fn open(path: &Path) -> Result<DynamicImage, ImageFileError> {
    let bytes = std::fs::read(path).map_err(ImageFileError::Read)?;
    decode(&bytes)
}

/// Decodes an image in memory (format from its contents).
pub fn decode(bytes: &[u8]) -> Result<DynamicImage, ImageFileError> {
    let reader = || {
        ImageReader::new(Cursor::new(bytes))
            .with_guessed_format()
            .map_err(ImageFileError::Read)
    };
    let first = reader()?;
    if first.format().is_none() {
        return Err(ImageFileError::UnknownFormat);
    }
    match first.decode() {
        Ok(image) => Ok(image),
        Err(ImageError::Limits(limit)) => {
            // Read the header again, without limits, to say what it claims.
            let mut header = reader()?;
            header.no_limits();
            match header.into_decoder() {
                Ok(decoder) => {
                    let (width, height) = decoder.dimensions();
                    Err(ImageFileError::TooLarge {
                        width,
                        height,
                        decoded_bytes: decoder.total_bytes(),
                        limit_bytes: memory_limit_bytes(),
                    })
                }
                Err(_) => Err(ImageFileError::Decode(limit.to_string())),
            }
        }
        Err(e) => Err(ImageFileError::Decode(e.to_string())),
    }
}

/// `1.1 GiB`, `512 MiB`, `300 KiB`, `12 bytes`.
fn bytes_text(bytes: u64) -> String {
    const KIB: u64 = 1 << 10;
    const MIB: u64 = 1 << 20;
    const GIB: u64 = 1 << 30;
    match bytes {
        b if b >= GIB => format!("{:.1} GiB", b as f64 / GIB as f64),
        b if b >= MIB => format!("{:.0} MiB", b as f64 / MIB as f64),
        b if b >= KIB => format!("{:.0} KiB", b as f64 / KIB as f64),
        b => format!("{b} bytes"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_image_over_the_memory_limit_names_its_size_and_the_limit() {
        // A PNM header that claims 20000 × 20000 RGB pixels (1.1 GiB) and holds none of them.
        let err = decode(b"P6\n20000 20000\n255\n").unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, ImageFileError::TooLarge { .. }), "{text}");
        assert!(text.contains("20000×20000"), "{text}");
        assert!(
            text.contains("1.1 GiB") && text.contains("512 MiB"),
            "{text}"
        );
    }

    #[test]
    fn a_small_image_decodes_and_garbage_is_no_format() {
        let image = decode(b"P5\n2 1\n255\n\x00\xff").unwrap();
        assert_eq!((image.width(), image.height()), (2, 1));
        assert!(matches!(
            decode(b"hello"),
            Err(ImageFileError::UnknownFormat)
        ));
    }
}
