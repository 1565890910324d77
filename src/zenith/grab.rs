//! Recording frames from a zenith source into a folder (`aibo-nav zenith-grab`).

use std::path::{Path, PathBuf};

use super::{ZenithError, ZenithSource};

/// What a grab wrote.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct GrabReport {
    /// The source, in the `--zenith` syntax.
    pub source: String,
    /// Frames written.
    pub frames: u32,
    /// Frame width (pixels).
    pub width: u32,
    /// Frame height (pixels).
    pub height: u32,
    /// The folder.
    pub out_dir: String,
    /// The files, in order (`zenith_000000.png`, …).
    pub files: Vec<String>,
}

/// The file name of frame `index`.
pub fn frame_file_name(index: u32) -> String {
    format!("zenith_{index:06}.png")
}

/// Takes `frames` frames from `source` and writes them as PNGs into `out_dir` (created).
pub fn grab_frames(
    source: &mut dyn ZenithSource,
    frames: u32,
    out_dir: &Path,
) -> Result<GrabReport, ZenithError> {
    std::fs::create_dir_all(out_dir).map_err(|e| ZenithError::File {
        path: out_dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let mut report = GrabReport {
        source: source.describe(),
        frames: 0,
        width: 0,
        height: 0,
        out_dir: out_dir.display().to_string(),
        files: Vec::new(),
    };
    for i in 0..frames {
        let frame = source.next_frame()?;
        let path: PathBuf = out_dir.join(frame_file_name(i));
        frame.image.save(&path).map_err(|e| ZenithError::File {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        (report.width, report.height) = frame.image.dimensions();
        report.frames += 1;
        report.files.push(frame_file_name(i));
    }
    Ok(report)
}
