//! `aibo-nav retrieve --db DIR --query IMG [--dictionary FILE] [--world W] [--top 4] [--json]`:
//! the images of a folder most similar to a query by the cosine similarity of their
//! Bag-of-Visual-Words histograms (the thesis's Table 4.7 layout). Any image the `image` crate
//! reads, of any size (colour becomes luminance). Without `--dictionary`, the world's default
//! dictionary (built on first use and cached).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};

use crate::bovw::{Dictionary, StateEncoder, most_similar};
use crate::experiments::resolve_dictionary;
use crate::vision::SurfParams;
use crate::world::{DEFAULT_WORLD, World};

use super::gray_image::load_gray;

/// Arguments of `retrieve`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The folder of database images (its image files, by name; other files are skipped).
    #[arg(long, value_name = "DIR")]
    pub db: PathBuf,
    /// The query image.
    #[arg(long, value_name = "IMG")]
    pub query: PathBuf,
    /// The dictionary file; default: the world's, from the cache.
    #[arg(long, value_name = "FILE")]
    pub dictionary: Option<PathBuf>,
    /// The world whose default dictionary is used without `--dictionary`.
    #[arg(long, default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// How many images to return.
    #[arg(long, default_value_t = 4, value_name = "N")]
    pub top: usize,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Extensions of the image files read from the database folder.
const IMAGE_EXTENSIONS: &[&str] = &[
    "png", "jpg", "jpeg", "gif", "bmp", "pgm", "ppm", "pbm", "pnm", "pam", "tif", "tiff",
];

/// The image files of a folder, sorted by name.
pub fn image_files(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read the database folder", dir.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry
            .with_context(|| format!("{}: cannot read the database folder", dir.display()))?
            .path();
        let is_image = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()));
        if is_image && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// Runs `retrieve`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let files = image_files(&args.db)?;
    if files.is_empty() {
        bail!(
            "{}: no image files in the database folder (looked for {})",
            args.db.display(),
            IMAGE_EXTENSIONS.join(", ")
        );
    }
    let query = load_gray(&args.query)?;
    let (dictionary, dictionary_path) = match &args.dictionary {
        Some(path) => (Dictionary::load(path)?, path.clone()),
        None => {
            let world = World::load(&args.world)?;
            resolve_dictionary(&world, &args.world, None)?
        }
    };
    let mut encoder = StateEncoder::new(dictionary, SurfParams::default())
        .with_context(|| format!("{}", dictionary_path.display()))?;
    let mut progress = crate::experiments::progress_bar_with_unit("retrieve", "images");
    let mut histograms = Vec::with_capacity(files.len());
    for (k, f) in files.iter().enumerate() {
        let frame = load_gray(f)?;
        let features = encoder.features_of(&frame);
        histograms.push(encoder.histogram(&features));
        progress(k + 1, files.len());
    }
    let query_features = encoder.features_of(&query);
    let query_histogram = encoder.histogram(&query_features);
    let top = most_similar(&query_histogram, &histograms, args.top);
    if args.json {
        let json = serde_json::json!({
            "query": args.query,
            "db": args.db,
            "dictionary": dictionary_path,
            "words": encoder.dictionary().words(),
            "images": files.len(),
            "query_features": query_features.len(),
            "results": top.iter().enumerate().map(|(rank, &(i, s))| serde_json::json!({
                "rank": rank + 1,
                "file": files[i],
                "similarity": s,
            })).collect::<Vec<_>>(),
        });
        super::print_stdout(&format!("{}\n", serde_json::to_string_pretty(&json)?))?;
    } else {
        let mut text = format!(
            "query {} ({} features), {} images in {}, dictionary {} ({} words)\n",
            args.query.display(),
            query_features.len(),
            files.len(),
            args.db.display(),
            dictionary_path.display(),
            encoder.dictionary().words()
        );
        for (rank, &(i, s)) in top.iter().enumerate() {
            text += &format!("output {}: {:.3}  {}\n", rank + 1, s, files[i].display());
        }
        super::print_stdout(&text)?;
    }
    Ok(ExitCode::SUCCESS)
}
