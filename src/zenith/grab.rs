//! Recording frames from a zenith source into a folder (`aibo-nav zenith-grab`).

use std::path::{Path, PathBuf};

use super::{ZenithError, ZenithSource};

/// What a grab wrote. Its JSON (`zenith-grab --json`) also has `frames`, the number of files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GrabReport {
    /// The source, in the `--zenith` syntax.
    pub source: String,
    /// Frame width (pixels).
    pub width: u32,
    /// Frame height (pixels).
    pub height: u32,
    /// The folder.
    pub out_dir: String,
    /// The files, in order (`zenith_000000.png`, …).
    pub files: Vec<String>,
}

impl GrabReport {
    /// Frames written.
    pub fn frames(&self) -> usize {
        self.files.len()
    }
}

impl serde::Serialize for GrabReport {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("GrabReport", 6)?;
        s.serialize_field("source", &self.source)?;
        s.serialize_field("frames", &self.frames())?;
        s.serialize_field("width", &self.width)?;
        s.serialize_field("height", &self.height)?;
        s.serialize_field("out_dir", &self.out_dir)?;
        s.serialize_field("files", &self.files)?;
        s.end()
    }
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
        report.files.push(frame_file_name(i));
    }
    Ok(report)
}
