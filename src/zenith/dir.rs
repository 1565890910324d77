//! A folder of recorded zenith frames, replayed in file-name order (byte order of the names, so
//! `zenith_000000.png`, `zenith_000001.png`, … as `zenith-grab` writes them).

use std::path::{Path, PathBuf};

use super::{ZenithError, ZenithFrame, ZenithSource};

/// Extensions read as frames (lower case).
const EXTENSIONS: [&str; 3] = ["png", "jpg", "jpeg"];

/// Replays a folder of PNG/JPEG frames. All frames must have the size of the first.
#[derive(Debug)]
pub struct DirSource {
    dir: PathBuf,
    files: Vec<PathBuf>,
    next: usize,
    size: Option<(u32, u32)>,
}

impl DirSource {
    /// Lists the folder's frames; fails if it cannot be read or holds none.
    pub fn open(dir: &Path) -> Result<Self, ZenithError> {
        let err = |reason: String| ZenithError::File {
            path: dir.to_path_buf(),
            reason,
        };
        let entries = std::fs::read_dir(dir).map_err(|e| err(e.to_string()))?;
        let mut files = Vec::new();
        for entry in entries {
            let path = entry.map_err(|e| err(e.to_string()))?.path();
            let is_frame = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()));
            if is_frame && path.is_file() {
                files.push(path);
            }
        }
        files.sort();
        if files.is_empty() {
            return Err(err("no .png or .jpg frames in this folder".into()));
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            files,
            next: 0,
            size: None,
        })
    }
}

impl ZenithSource for DirSource {
    fn next_frame(&mut self) -> Result<ZenithFrame, ZenithError> {
        let Some(path) = self.files.get(self.next) else {
            return Err(ZenithError::Exhausted {
                path: self.dir.clone(),
                frames: self.files.len() as u32,
            });
        };
        let image = crate::image_file::open(path)
            .map_err(|e| ZenithError::File {
                path: path.clone(),
                reason: e.to_string(),
            })?
            .to_rgb8();
        let size = image.dimensions();
        match self.size {
            None => self.size = Some(size),
            Some(first) if first != size => {
                return Err(ZenithError::File {
                    path: path.clone(),
                    reason: format!(
                        "{}×{} differs from the recording's {}×{}",
                        size.0, size.1, first.0, first.1
                    ),
                });
            }
            Some(_) => {}
        }
        self.next += 1;
        Ok(ZenithFrame { image })
    }

    fn describe(&self) -> String {
        format!("dir:{}", self.dir.display())
    }
}
