//! Building a world's dictionary from rendered views, and the cache of the default one.
//!
//! ```text
//!   World ─▶ FreeSpace ─▶ `images` poses (the dictionary seed's `dictionary_poses` stream)
//!         ─▶ render (walking head pose) ─▶ SURF ─▶ descriptors ─▶ Dictionary::from_descriptors
//!
//!   resolve_dictionary(world, world_path, explicit):
//!     explicit FILE            ─▶ Dictionary::load(FILE)
//!     else the cache entry     $XDG_CACHE_HOME/aibo-nav/ (or ~/.cache/aibo-nav/)
//!          dictionary-NAME-50w-KEY.bovw, KEY = SHA-256 of the world file, the texture files
//!          it names, the build parameters and the graphics adapter's name
//!          ─▶ built on first use (default parameters, seed 0), saved atomically, read back
//! ```
//!
//! Whatever the path, the dictionary returned is the one read back from its file.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::bovw::{Dictionary, Provenance, stream_id};
use crate::vision::{Surf, SurfParams};
use crate::world::World;

use super::ExperimentError;
use super::views::{FreeSpace, PlanarPose, ViewRenderer};

/// The parameters of a dictionary build.
#[derive(Debug, Clone, PartialEq)]
pub struct DictionaryBuild {
    /// Words (default: 50, thesis §3.3).
    pub words: usize,
    /// Views rendered (default: 67, as the thesis's 67 images).
    pub images: usize,
    /// The dictionary's own seed: its poses and its k-means++ seeding (default: 0).
    pub seed: u64,
    /// SURF's setting (default: the thesis's, 128 values).
    pub surf: SurfParams,
}

impl Default for DictionaryBuild {
    fn default() -> Self {
        Self {
            words: 50,
            images: 67,
            seed: 0,
            surf: SurfParams::default(),
        }
    }
}

/// What a build measured.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BuildTiming {
    /// Rendering the views (seconds).
    pub render_s: f64,
    /// SURF on them (seconds).
    pub surf_s: f64,
    /// k-means (seconds).
    pub kmeans_s: f64,
}

/// The descriptors of a world's dictionary views, rendered once for any number of
/// dictionaries.
#[derive(Debug, Clone)]
pub struct DictionaryViews {
    /// All descriptors, one after the other.
    pub descriptors: Vec<f32>,
    /// Values per descriptor.
    pub descriptor_len: usize,
    /// Views rendered.
    pub images: usize,
    /// The adapter that rendered them.
    pub adapter: String,
    /// Rendering and SURF time.
    pub timing: BuildTiming,
}

/// The `images` dictionary poses of a world for a seed.
pub fn dictionary_poses(world: &World, images: usize, seed: u64) -> Vec<PlanarPose> {
    let free = FreeSpace::new(world);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream_id("dictionary_poses"));
    (0..images)
        .filter_map(|_| free.sample(world, &mut rng, |_| true))
        .collect()
}

/// Renders the dictionary views and extracts their descriptors; `progress(done, total)` after
/// each view.
pub fn render_dictionary_views(
    world: &World,
    world_dir: &crate::world::Assets,
    images: usize,
    seed: u64,
    surf: &SurfParams,
    mut progress: impl FnMut(usize, usize),
) -> Result<DictionaryViews, ExperimentError> {
    let poses = dictionary_poses(world, images, seed);
    let mut renderer = ViewRenderer::new(world, world_dir)?;
    let mut extractor = Surf::new(surf.clone())?;
    let mut timing = BuildTiming::default();
    let mut descriptors = Vec::new();
    for (k, pose) in poses.iter().enumerate() {
        let t = Instant::now();
        let frame = renderer.render(world, pose)?;
        timing.render_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        descriptors.extend_from_slice(&extractor.extract(&frame).descriptors);
        timing.surf_s += t.elapsed().as_secs_f64();
        progress(k + 1, poses.len());
    }
    Ok(DictionaryViews {
        descriptors,
        descriptor_len: surf.descriptor_len(),
        images: poses.len(),
        adapter: renderer.adapter().to_string(),
        timing,
    })
}

/// SHA-256 (hex) of a world file and the texture files it names (sorted by name).
pub fn world_content_hash(world: &World, world_path: &Path) -> Result<String, ExperimentError> {
    let mut h = Sha256::new();
    feed_world(&mut h, world, world_path)?;
    Ok(hex(&h.finalize()))
}

fn feed_world(h: &mut Sha256, world: &World, world_path: &Path) -> Result<(), ExperimentError> {
    let resolved = crate::world::resolve(world_path)?;
    let bytes = resolved.text.as_bytes();
    h.update((bytes.len() as u64).to_le_bytes());
    h.update(bytes);
    for name in texture_files(world) {
        let bytes =
            resolved
                .assets
                .read(Path::new(&name))
                .map_err(|source| ExperimentError::File {
                    path: resolved.assets.locate(Path::new(&name)),
                    source,
                })?;
        h.update((name.len() as u64).to_le_bytes());
        h.update(name.as_bytes());
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(())
}

/// The texture files a world names (`Texture::File`), sorted, each once.
pub fn texture_files(world: &World) -> Vec<String> {
    fn walk(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                if let (1, Some(Value::String(s))) = (m.len(), m.get("File")) {
                    out.push(s.clone());
                }
                m.values().for_each(|v| walk(v, out));
            }
            Value::Array(a) => a.iter().for_each(|v| walk(v, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Ok(v) = serde_json::to_value(world) {
        walk(&v, &mut out);
    }
    out.sort();
    out.dedup();
    out
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Builds a dictionary from descriptors already rendered.
pub fn dictionary_from_views(
    world: &World,
    world_path: &Path,
    views: &DictionaryViews,
    build: &DictionaryBuild,
) -> Result<(Dictionary, f64), ExperimentError> {
    let provenance = Provenance {
        world: world.name.clone(),
        world_hash: world_content_hash(world, world_path)?,
        seed: build.seed,
        images: views.images,
        features: 0,
        adapter: views.adapter.clone(),
        iterations: 0,
    };
    let t = Instant::now();
    let d = Dictionary::from_descriptors(
        &views.descriptors,
        views.descriptor_len,
        build.words,
        build.seed,
        provenance,
    )?;
    Ok((d, t.elapsed().as_secs_f64()))
}

/// Builds a dictionary (renders its views, runs SURF and k-means).
pub fn build_dictionary(
    world: &World,
    world_path: &Path,
    build: &DictionaryBuild,
    progress: impl FnMut(usize, usize),
) -> Result<(Dictionary, BuildTiming), ExperimentError> {
    let views = render_dictionary_views(
        world,
        &crate::world::resolve(world_path)?.assets,
        build.images,
        build.seed,
        &build.surf,
        progress,
    )?;
    let (d, kmeans_s) = dictionary_from_views(world, world_path, &views, build)?;
    Ok((
        d,
        BuildTiming {
            kmeans_s,
            ..views.timing
        },
    ))
}

/// The cache folder: `$XDG_CACHE_HOME/aibo-nav`, else `$HOME/.cache/aibo-nav`.
pub fn cache_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .filter(|p| p.is_absolute())
        .or_else(|| {
            std::env::var_os("HOME")
                .filter(|v| !v.is_empty())
                .map(|h| PathBuf::from(h).join(".cache"))
        })?;
    Some(base.join("aibo-nav"))
}

/// The cache file of a build on an adapter (see the module docs for the key).
pub fn cache_path(
    world: &World,
    world_path: &Path,
    build: &DictionaryBuild,
    adapter: &str,
) -> Result<PathBuf, ExperimentError> {
    let dir = cache_dir().ok_or(ExperimentError::NoCacheDir)?;
    let mut h = Sha256::new();
    h.update(b"aibo-nav dictionary cache\0");
    h.update(crate::bovw::FORMAT_VERSION.to_le_bytes());
    feed_world(&mut h, world, world_path)?;
    let params = serde_json::json!({
        "words": build.words,
        "images": build.images,
        "seed": build.seed,
        "surf": build.surf,
    });
    h.update(params.to_string().as_bytes());
    h.update(b"\0");
    h.update(adapter.as_bytes());
    let key = hex(&h.finalize());
    let name: String = world
        .name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    Ok(dir.join(format!(
        "dictionary-{name}-{}w-{}.bovw",
        build.words,
        &key[..16]
    )))
}

/// The adapter the renderer would use (opens a device).
pub fn adapter_name() -> Result<String, ExperimentError> {
    Ok(crate::render::request_device()?.info.name)
}

/// The dictionaries of several builds of one world, from the cache where present; the missing
/// ones are built (their views rendered once per images and seed), saved to the cache and read
/// back. Returns each with its file and, where it was built now, its timing.
pub fn cached_dictionaries(
    world: &World,
    world_path: &Path,
    builds: &[DictionaryBuild],
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<(Dictionary, PathBuf, Option<BuildTiming>)>, ExperimentError> {
    let adapter = adapter_name()?;
    let mut views: Vec<((usize, u64, SurfParams), DictionaryViews)> = Vec::new();
    let mut out = Vec::with_capacity(builds.len());
    for build in builds {
        let path = cache_path(world, world_path, build, &adapter)?;
        if path.is_file() {
            // A bad cache entry is rebuilt, not an error: the cache is ours.
            if let Ok(d) = Dictionary::load(&path) {
                out.push((d, path, None));
                continue;
            }
        }
        let key = (build.images, build.seed, build.surf.clone());
        let i = match views.iter().position(|(k, _)| *k == key) {
            Some(i) => i,
            None => {
                let v = render_dictionary_views(
                    world,
                    &crate::world::resolve(world_path)?.assets,
                    build.images,
                    build.seed,
                    &build.surf,
                    &mut progress,
                )?;
                views.push((key, v));
                views.len() - 1
            }
        };
        let (d, kmeans_s) = dictionary_from_views(world, world_path, &views[i].1, build)?;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|source| ExperimentError::File {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        d.save(&path)?;
        let back = Dictionary::load(&path)?;
        out.push((
            back,
            path,
            Some(BuildTiming {
                kmeans_s,
                ..views[i].1.timing
            }),
        ));
    }
    Ok(out)
}

/// The dictionary a command uses: `explicit` if given, else the world's default from the
/// cache (built on first use with [`DictionaryBuild::default`]). Always as read back from its
/// file, with the file's path.
pub fn resolve_dictionary(
    world: &World,
    world_path: &Path,
    explicit: Option<&Path>,
) -> Result<(Dictionary, PathBuf), ExperimentError> {
    if let Some(path) = explicit {
        return Ok((Dictionary::load(path)?, path.to_path_buf()));
    }
    let progress = super::progress_bar_with_unit("dictionary", "views");
    let mut found =
        cached_dictionaries(world, world_path, &[DictionaryBuild::default()], progress)?;
    let (d, path, _) = found.remove(0);
    Ok((d, path))
}
