//! Checkpoints of a training run: versioned, checksummed, written atomically, with a fallback
//! to the one before (STYLE.md, "Learning code"; the thesis: "recover data if errors occur, and
//! restart experiment from that point").
//!
//! ```text
//!   DIR/checkpoint.json        line 1: "aibo-nav-checkpoint v1 sha256=<hex of the rest>"
//!                              then the body (JSON)
//!   DIR/checkpoint.prev.json   the one before (used when the newest is corrupt or missing)
//!   write: body → DIR/.checkpoint.tmp, fsync; rename checkpoint.json → checkpoint.prev.json;
//!          rename .checkpoint.tmp → checkpoint.json; fsync DIR
//! ```

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;
use sha2::{Digest, Sha256};

/// The checkpoint's file name.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";
/// The previous checkpoint's file name.
pub const PREVIOUS_CHECKPOINT_FILE: &str = "checkpoint.prev.json";
const TEMP_FILE: &str = ".checkpoint.tmp";
const MAGIC: &str = "aibo-nav-checkpoint";
/// The format's version.
pub const CHECKPOINT_VERSION: u32 = 1;

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// A file operation failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The file is not a checkpoint of this version, or is damaged.
    #[error("{}: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `body` as the checkpoint of `dir`, keeping the previous one.
pub fn save<T: Serialize>(dir: &Path, body: &T) -> Result<(), CheckpointError> {
    let text = serde_json::to_string(body).map_err(|e| CheckpointError::Corrupt {
        path: dir.join(CHECKPOINT_FILE),
        reason: format!("cannot serialise: {e}"),
    })?;
    let digest = hex(&Sha256::digest(text.as_bytes()));
    let temp = dir.join(TEMP_FILE);
    {
        let mut file = File::create(&temp).map_err(io(&temp))?;
        writeln!(file, "{MAGIC} v{CHECKPOINT_VERSION} sha256={digest}").map_err(io(&temp))?;
        file.write_all(text.as_bytes()).map_err(io(&temp))?;
        file.sync_all().map_err(io(&temp))?;
    }
    let current = dir.join(CHECKPOINT_FILE);
    if current.exists() {
        let previous = dir.join(PREVIOUS_CHECKPOINT_FILE);
        fs::rename(&current, &previous).map_err(io(&previous))?;
    }
    fs::rename(&temp, &current).map_err(io(&current))?;
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Reads one checkpoint file, checking its header and checksum.
pub fn read_file<T: DeserializeOwned>(path: &Path) -> Result<T, CheckpointError> {
    let corrupt = |reason: String| CheckpointError::Corrupt {
        path: path.to_path_buf(),
        reason,
    };
    let bytes = fs::read(path).map_err(io(path))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| corrupt(format!("not UTF-8: {e}")))?;
    let (header, body) = text
        .split_once('\n')
        .ok_or_else(|| corrupt("truncated: no header line".into()))?;
    let expected_prefix = format!("{MAGIC} v{CHECKPOINT_VERSION} sha256=");
    let digest = header.strip_prefix(&expected_prefix).ok_or_else(|| {
        corrupt(format!(
            "not a version {CHECKPOINT_VERSION} checkpoint (header {:?})",
            header.chars().take(60).collect::<String>()
        ))
    })?;
    let actual = hex(&Sha256::digest(body.as_bytes()));
    if actual != digest {
        return Err(corrupt(format!(
            "checksum mismatch (the file is truncated or damaged: {} bytes of body)",
            body.len()
        )));
    }
    serde_json::from_str(body).map_err(|e| corrupt(format!("bad body: {e}")))
}

/// What [`load`] found.
#[derive(Debug)]
pub struct Loaded<T> {
    /// The checkpoint.
    pub body: T,
    /// The file it came from.
    pub path: PathBuf,
    /// The newer checkpoint's error, when it was refused and the previous one used.
    pub fell_back: Option<CheckpointError>,
}

/// The newest good checkpoint of `dir`: `checkpoint.json`, or `checkpoint.prev.json` when the
/// newest is corrupt or missing. `Ok(None)`: none at all.
pub fn load<T: DeserializeOwned>(dir: &Path) -> Result<Option<Loaded<T>>, CheckpointError> {
    let current = dir.join(CHECKPOINT_FILE);
    let previous = dir.join(PREVIOUS_CHECKPOINT_FILE);
    let first = if current.exists() {
        match read_file(&current) {
            Ok(body) => {
                return Ok(Some(Loaded {
                    body,
                    path: current,
                    fell_back: None,
                }));
            }
            Err(e) => Some(e),
        }
    } else {
        None
    };
    if previous.exists() {
        return match read_file(&previous) {
            Ok(body) => Ok(Some(Loaded {
                body,
                path: previous,
                fell_back: first,
            })),
            Err(e) => Err(first.unwrap_or(e)),
        };
    }
    match first {
        Some(e) => Err(e),
        None => Ok(None),
    }
}

/// Lower-case hex.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_damaged_newest_checkpoint_falls_back_to_the_previous() {
        let dir = tempfile::tempdir().unwrap();
        save(dir.path(), &vec![1.5f64, 2.0]).unwrap();
        save(dir.path(), &vec![3.25f64]).unwrap();
        let loaded: Loaded<Vec<f64>> = load(dir.path()).unwrap().unwrap();
        assert_eq!(loaded.body, vec![3.25]);
        let path = dir.path().join(CHECKPOINT_FILE);
        let text = fs::read_to_string(&path).unwrap();
        fs::write(&path, &text[..text.len() - 2]).unwrap();
        let loaded: Loaded<Vec<f64>> = load(dir.path()).unwrap().unwrap();
        assert_eq!(loaded.body, vec![1.5, 2.0]);
        assert!(loaded.fell_back.unwrap().to_string().contains("checksum"));
        fs::write(&path, b"garbage").unwrap();
        let err = read_file::<Vec<f64>>(&path).unwrap_err();
        assert!(err.to_string().contains("checkpoint.json"), "{err}");
        assert!(
            load::<Vec<f64>>(tempfile::tempdir().unwrap().path())
                .unwrap()
                .is_none()
        );
    }
}
