//! Where a world comes from: `--world` names a file or a built-in world, and [`resolve`] turns it
//! into the parsed [`World`], the [`Assets`] its file references are read from, and the
//! [`WorldRef`] that outputs record.
//!
//! ```text
//!   --world ARG ─▶ resolve(ARG) ─┬─ ARG names an existing path ─▶ that file; assets beside it
//!                                ├─ ARG is a built-in name     ─▶ the compiled-in text and files
//!                                └─ neither ─▶ WorldError::NotFound (path, folder, built-in names)
//! ```
//!
//! A file on disk always wins, so a world of one's own may be called `tmaze` too.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::builtin::{BuiltInWorld, built_in};
use super::{World, WorldError};

/// Where a world's file references (`Texture::File` images, …) are read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Assets {
    /// A folder on disk: a world file's own folder (`.` for a bare file name).
    Dir(PathBuf),
    /// The files compiled in with a built-in world.
    BuiltIn(&'static BuiltInWorld),
}

impl Assets {
    /// Where `reference` is, for messages (and as a key: one name per file): the file in the
    /// folder, or `built-in:WORLD/REFERENCE`.
    pub fn locate(&self, reference: &Path) -> PathBuf {
        match self {
            Assets::Dir(dir) => dir.join(reference),
            Assets::BuiltIn(b) => format!("built-in:{}/{}", b.name, reference.display()).into(),
        }
    }

    /// The bytes of `reference`.
    pub fn read(&self, reference: &Path) -> std::io::Result<Cow<'static, [u8]>> {
        match self {
            Assets::Dir(dir) => std::fs::read(dir.join(reference)).map(Cow::Owned),
            Assets::BuiltIn(b) => reference
                .to_str()
                .and_then(|r| b.file(r))
                .map(Cow::Borrowed)
                .ok_or_else(|| {
                    std::io::Error::new(
                        std::io::ErrorKind::NotFound,
                        format!("not a file built in with the world \"{}\"", b.name),
                    )
                }),
        }
    }
}

// Borrowed forms only (no `From<PathBuf>`), so that `&dir` works wherever a `&Path` did before
// and clippy sees no needless borrow in it.
impl From<&Path> for Assets {
    fn from(dir: &Path) -> Self {
        Assets::Dir(dir.to_path_buf())
    }
}

impl From<&PathBuf> for Assets {
    fn from(dir: &PathBuf) -> Self {
        Assets::Dir(dir.clone())
    }
}

impl From<&Assets> for Assets {
    fn from(assets: &Assets) -> Self {
        assets.clone()
    }
}

/// Which world a run used, as `summary.json` and every experiment JSON record it (keys `world`,
/// `world_file`, `world_sha256`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorldRef {
    /// The built-in name, or the `name` inside the world file.
    #[serde(rename = "world")]
    pub name: String,
    /// The world file as given (`None`, JSON `null`: a built-in world).
    #[serde(rename = "world_file", serialize_with = "lossy_path")]
    pub path: Option<PathBuf>,
    /// SHA-256 of the world file's bytes (for a built-in world, of its compiled-in text), hex.
    #[serde(rename = "world_sha256")]
    pub sha256: String,
}

impl WorldRef {
    /// The keys this reference adds to a JSON object (`world`, `world_file`, `world_sha256`).
    pub fn json_fields(&self) -> serde_json::Map<String, serde_json::Value> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(map)) => map,
            _ => unreachable!("a WorldRef serialises to an object"),
        }
    }
}

impl std::fmt::Display for WorldRef {
    /// `built-in world "tmaze"`, or `world "my-maze" from my-maze.ron`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.path {
            None => write!(f, "built-in world \"{}\"", self.name),
            Some(p) => write!(f, "world \"{}\" from {}", self.name, p.display()),
        }
    }
}

fn lossy_path<S: serde::Serializer>(path: &Option<PathBuf>, s: S) -> Result<S::Ok, S::Error> {
    match path {
        Some(p) => s.serialize_some(&p.to_string_lossy()),
        None => s.serialize_none(),
    }
}

/// A world ready to use: what [`resolve`] gives.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedWorld {
    /// The parsed, validated world.
    pub world: World,
    /// Where its file references are read from (pass to `Renderer::new`, `SimRobot::rendering`).
    pub assets: Assets,
    /// What outputs record about it.
    pub world_ref: WorldRef,
    /// The world file's text (a built-in world's compiled-in text).
    pub text: Cow<'static, str>,
}

/// Resolves a `--world` argument: an existing path is read as a world file (its references
/// beside it); otherwise a built-in name ([`super::BUILT_IN_WORLDS`]) gives that world.
/// Neither: [`WorldError::NotFound`], naming the path, the folder it was looked for in and the
/// built-in names.
pub fn resolve(arg: impl AsRef<Path>) -> Result<ResolvedWorld, WorldError> {
    let path = arg.as_ref();
    match std::fs::read(path) {
        Ok(bytes) => {
            let sha256 = sha256_hex(&bytes);
            let text = String::from_utf8(bytes).map_err(|e| WorldError::Io {
                path: path.to_path_buf(),
                error: std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
            })?;
            let world = World::from_ron_str(&text, path)?;
            Ok(ResolvedWorld {
                world_ref: WorldRef {
                    name: world.name.clone(),
                    path: Some(path.to_path_buf()),
                    sha256,
                },
                world,
                assets: Assets::Dir(super::asset_dir(path).to_path_buf()),
                text: Cow::Owned(text),
            })
        }
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {
            match path.to_str().and_then(built_in) {
                Some(b) => resolve_built_in(b),
                None => Err(WorldError::NotFound {
                    path: path.to_path_buf(),
                    folder: looked_in(path),
                }),
            }
        }
        Err(error) => Err(WorldError::Io {
            path: path.to_path_buf(),
            error,
        }),
    }
}

/// A built-in world, resolved.
pub fn resolve_built_in(b: &'static BuiltInWorld) -> Result<ResolvedWorld, WorldError> {
    let world = World::from_ron_str(b.ron, Path::new(b.name))?;
    Ok(ResolvedWorld {
        world,
        assets: Assets::BuiltIn(b),
        world_ref: WorldRef {
            name: b.name.to_string(),
            path: None,
            sha256: sha256_hex(b.ron.as_bytes()),
        },
        text: Cow::Borrowed(b.ron),
    })
}

/// The folder a path that does not exist was looked for in: the current folder for a relative
/// path (where it was resolved against), the parent of an absolute one.
fn looked_in(path: &Path) -> PathBuf {
    if path.is_absolute() {
        return super::asset_dir(path).to_path_buf();
    }
    std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."))
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_built_in_name_resolves_without_a_file() {
        let r = resolve("tmaze-mirrored").unwrap();
        assert_eq!(r.world.name, "tmaze-mirrored");
        assert_eq!(r.world_ref.path, None);
        assert_eq!(r.world_ref.sha256.len(), 64);
        assert!(matches!(r.assets, Assets::BuiltIn(b) if b.name == "tmaze-mirrored"));
    }

    #[test]
    fn a_file_on_disk_wins_over_the_built_in_name() {
        let dir = tempfile::tempdir().unwrap();
        let text = super::super::BUILT_IN_WORLDS[2]
            .ron
            .replace("name: \"empty\"", "name: \"mine\"");
        let path = dir.path().join("tmaze");
        std::fs::write(&path, &text).unwrap();
        let r = resolve(&path).unwrap();
        assert_eq!(r.world.name, "mine");
        assert_eq!(r.world_ref.path.as_deref(), Some(path.as_path()));
        assert_eq!(r.world_ref.sha256, sha256_hex(text.as_bytes()));
        assert_eq!(r.assets, Assets::Dir(dir.path().to_path_buf()));
    }

    #[test]
    fn the_same_text_has_the_same_hash_from_a_file_and_built_in() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("copy.ron");
        std::fs::write(&path, super::super::BUILT_IN_WORLDS[0].ron).unwrap();
        assert_eq!(
            resolve(&path).unwrap().world_ref.sha256,
            resolve("tmaze").unwrap().world_ref.sha256
        );
    }

    #[test]
    fn a_missing_world_names_path_folder_and_built_ins_once() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nothing.ron");
        let err = resolve(&path).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, WorldError::NotFound { .. }), "{text}");
        assert!(text.contains(&path.display().to_string()), "{text}");
        assert!(text.contains("tmaze, tmaze-mirrored, empty"), "{text}");
        assert_eq!(text.matches(&dir.path().display().to_string()).count(), 2);
        assert!(std::error::Error::source(&err).is_none());
    }

    #[test]
    fn built_in_assets_are_named_after_their_world_and_refuse_unknown_files() {
        let assets = Assets::BuiltIn(&super::super::BUILT_IN_WORLDS[0]);
        let poster = Path::new("poster.png");
        assert_eq!(
            assets.locate(poster),
            Path::new("built-in:tmaze/poster.png")
        );
        let err = assets.read(poster).unwrap_err();
        assert_eq!(err.kind(), std::io::ErrorKind::NotFound);
        assert!(err.to_string().contains("\"tmaze\""), "{err}");
    }

    #[test]
    fn world_refs_serialise_as_the_summary_keys() {
        let r = resolve("tmaze").unwrap().world_ref;
        let json = serde_json::to_value(&r).unwrap();
        assert_eq!(json["world"], "tmaze");
        assert!(json["world_file"].is_null());
        assert_eq!(json["world_sha256"], r.sha256.as_str());
        assert_eq!(r.json_fields().len(), 3);
    }
}
