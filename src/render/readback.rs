//! Reading rendered textures back: a staging buffer per target, rows padded to wgpu's
//! `COPY_BYTES_PER_ROW_ALIGNMENT` (256 bytes) on the device and stripped in
//! [`strip_row_padding`], the one place that knows about the padding.
//!
//! ```text
//!   texture (RENDER_ATTACHMENT | COPY_SRC) ──copy──▶ staging buffer (COPY_DST | MAP_READ)
//!   row 0: [ width × bpp bytes | padding to a multiple of 256 ]
//!   row 1: [ …                 | …                            ]   ──strip──▶ tight rows
//! ```

use std::sync::mpsc;

use super::error::RenderError;

/// Bytes per row on the device: `row_bytes` rounded up to `COPY_BYTES_PER_ROW_ALIGNMENT`.
pub fn padded_bytes_per_row(row_bytes: u32) -> u32 {
    row_bytes.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// Tight rows from padded ones: keeps the first `row_bytes` of each `padded_row_bytes` row.
pub fn strip_row_padding(
    padded: &[u8],
    row_bytes: usize,
    padded_row_bytes: usize,
    rows: usize,
) -> Vec<u8> {
    let mut tight = Vec::with_capacity(row_bytes * rows);
    for row in padded.chunks(padded_row_bytes).take(rows) {
        tight.extend_from_slice(&row[..row_bytes]);
    }
    tight
}

/// A staging buffer for one texture (one aspect of it) of a fixed size.
#[derive(Debug)]
pub(crate) struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    bytes_per_pixel: u32,
}

impl Readback {
    pub(crate) fn new(
        device: &wgpu::Device,
        label: &str,
        width: u32,
        height: u32,
        bytes_per_pixel: u32,
    ) -> Self {
        let size = padded_bytes_per_row(width * bytes_per_pixel) as u64 * height as u64;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            width,
            height,
            bytes_per_pixel,
        }
    }

    /// Records the copy of `texture` (mip 0, the given aspect) into the staging buffer.
    pub(crate) fn encode_copy(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        aspect: wgpu::TextureAspect,
    ) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_bytes_per_row(self.width * self.bytes_per_pixel)),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }
}

/// Maps every staging buffer after the submitted copies, waits once, and returns each one's
/// tight rows (in the order given).
pub(crate) fn read_back(
    device: &wgpu::Device,
    readbacks: &[&Readback],
) -> Result<Vec<Vec<u8>>, RenderError> {
    let (sender, receiver) = mpsc::channel();
    for (i, r) in readbacks.iter().enumerate() {
        let sender = sender.clone();
        r.buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                // The receiver outlives the poll below; a failed send cannot happen.
                let _ = sender.send((i, result));
            });
    }
    drop(sender);
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback {
            message: e.to_string(),
        })?;
    let results: Vec<_> = receiver.try_iter().collect();
    if results.len() != readbacks.len() {
        return Err(RenderError::Readback {
            message: format!(
                "{} of {} staging buffers mapped after the wait",
                results.len(),
                readbacks.len()
            ),
        });
    }
    for (i, result) in results {
        result.map_err(|e| RenderError::Readback {
            message: format!("staging buffer {i}: {e}"),
        })?;
    }
    let mut out = Vec::with_capacity(readbacks.len());
    for r in readbacks {
        let row_bytes = (r.width * r.bytes_per_pixel) as usize;
        let tight = {
            let view =
                r.buffer
                    .slice(..)
                    .get_mapped_range()
                    .map_err(|e| RenderError::Readback {
                        message: e.to_string(),
                    })?;
            strip_row_padding(
                &view,
                row_bytes,
                padded_bytes_per_row(row_bytes as u32) as usize,
                r.height as usize,
            )
        };
        r.buffer.unmap();
        out.push(tight);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_256_bytes() {
        assert_eq!(padded_bytes_per_row(208), 256);
        assert_eq!(padded_bytes_per_row(256), 256);
        assert_eq!(padded_bytes_per_row(480 * 4), 2048);
        assert_eq!(padded_bytes_per_row(1), 256);
    }

    #[test]
    fn padding_is_stripped_from_every_row() {
        // Three rows of 3 bytes padded to 5: the padding bytes (9) must vanish.
        let padded = [1, 2, 3, 9, 9, 4, 5, 6, 9, 9, 7, 8, 9, 9, 9];
        assert_eq!(
            strip_row_padding(&padded, 3, 5, 3),
            vec![1, 2, 3, 4, 5, 6, 7, 8, 9]
        );
    }
}
