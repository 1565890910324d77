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
use std::time::{Duration, Instant};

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

/// How long [`submit_and_read_back`] waits for its submission and its map callbacks before it
/// gives up with [`RenderError::Readback`]. A frame takes milliseconds even on lavapipe; the
/// margin is for a machine loaded by other work (and a submission that carries another
/// renderer's texture uploads, which `Queue::write_texture` queues until the next submit by
/// anyone).
pub(crate) const READBACK_TIMEOUT: Duration = Duration::from_secs(60);

/// How often the wait for map callbacks polls the device again while it waits.
const REPOLL_INTERVAL: Duration = Duration::from_millis(5);

/// Submits `commands` (which end with the copies into the staging buffers), maps every
/// staging buffer, and returns each one's tight rows (in the order given).
///
/// Safe with several renderers on one device, each reading back from its own thread: it waits
/// for *its* submission (`PollType::Wait` with the submission index, not whatever another
/// thread submitted last), and then for the map callbacks themselves, which arrive on a channel
/// of this readback's own. A device poll runs every callback it finds ready, whoever asked for
/// it, and runs them after it returns: another thread's poll can collect this frame's
/// mappings, so they may be signalled a moment after this thread's own wait has returned.
/// Checking right after the wait (as this function once did) then found "0 of 1 staging
/// buffers mapped after the wait". Gives up after [`READBACK_TIMEOUT`] with an error that says
/// what was still missing, and leaves the staging buffers unmapped so that the renderer can go
/// on.
pub(crate) fn submit_and_read_back(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    commands: wgpu::CommandBuffer,
    readbacks: &[&Readback],
) -> Result<Vec<Vec<u8>>, RenderError> {
    // Mapping must follow the submission that uses the buffers (a buffer with a pending map
    // cannot be submitted).
    let submission = queue.submit(Some(commands));
    let (sender, receiver) = mpsc::channel();
    for (i, r) in readbacks.iter().enumerate() {
        let sender = sender.clone();
        r.buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                // The receiver may be gone if this readback gave up; nothing to tell then.
                let _ = sender.send((i, result));
            });
    }
    // Only the callbacks hold senders now: if wgpu dropped one uncalled, the channel says so.
    drop(sender);
    let mut mapped: Vec<Option<Result<(), wgpu::BufferAsyncError>>> =
        readbacks.iter().map(|_| None).collect();
    let outcome = wait_for_mappings(device, submission, &receiver, &mut mapped);
    if let Err(e) = outcome {
        // Abort the maps still pending (and undo those made) so that the next frame's submit
        // does not meet a mapped buffer. A buffer whose mapping failed is not mapped.
        for (r, m) in readbacks.iter().zip(&mapped) {
            if !matches!(m, Some(Err(_))) {
                r.buffer.unmap();
            }
        }
        return Err(e);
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

/// Waits for `submission` and then until every staging buffer's map callback has reported
/// (into `mapped`, by index), or [`READBACK_TIMEOUT`] has passed.
fn wait_for_mappings(
    device: &wgpu::Device,
    submission: wgpu::SubmissionIndex,
    receiver: &mpsc::Receiver<(usize, Result<(), wgpu::BufferAsyncError>)>,
    mapped: &mut [Option<Result<(), wgpu::BufferAsyncError>>],
) -> Result<(), RenderError> {
    let deadline = Instant::now() + READBACK_TIMEOUT;
    let poll_error = |what: &str, e: wgpu::PollError| RenderError::Readback {
        message: format!("{what} (at most {} s): {e}", READBACK_TIMEOUT.as_secs()),
    };
    device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: Some(READBACK_TIMEOUT),
        })
        .map_err(|e| poll_error("waiting for the frame's submission", e))?;
    let count = |mapped: &[Option<_>]| mapped.iter().filter(|m| m.is_some()).count();
    while count(mapped) < mapped.len() {
        let now = Instant::now();
        if now >= deadline {
            return Err(RenderError::Readback {
                message: format!(
                    "{} of {} staging buffers mapped within {} s of the submission (the other \
                     map callbacks never came)",
                    count(mapped),
                    mapped.len(),
                    READBACK_TIMEOUT.as_secs()
                ),
            });
        }
        match receiver.recv_timeout(REPOLL_INTERVAL.min(deadline - now)) {
            Ok((i, result)) => mapped[i] = Some(result),
            // The submission is done, so the mappings have been made and their callbacks are
            // with some thread's poll (perhaps this one's); poll again in case none runs them.
            Err(mpsc::RecvTimeoutError::Timeout) => {
                device
                    .poll(wgpu::PollType::Poll)
                    .map_err(|e| poll_error("polling the device", e))?;
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(RenderError::Readback {
                    message: format!(
                        "{} of {} staging buffers mapped: wgpu dropped the other map callbacks \
                         without calling them",
                        count(mapped),
                        mapped.len()
                    ),
                });
            }
        }
    }
    for (i, m) in mapped.iter().enumerate() {
        if let Some(Err(e)) = m {
            return Err(RenderError::Readback {
                message: format!("staging buffer {i} of {}: {e}", mapped.len()),
            });
        }
    }
    Ok(())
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
