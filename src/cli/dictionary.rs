//! `aibo-nav dictionary [--world W] [--seed S] [--images 67] [--words 50] --out FILE [--json]`:
//! renders robot-camera views at poses spread over the maze's free space, clusters their SURF
//! descriptors with k-means (k-means++ seeding from the seed) and writes the dictionary file
//! (thesis §3.3). The summary is of the file as read back.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};

use crate::bovw::Dictionary;
use crate::experiments::dictionary::{DictionaryBuild, build_dictionary};
use crate::experiments::progress_bar_with_unit;
use crate::world::{DEFAULT_WORLD, World};

/// Arguments of `dictionary`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The world file (RON) whose views are clustered.
    #[arg(long, default_value = DEFAULT_WORLD)]
    pub world: PathBuf,
    /// The dictionary's own seed: its poses and its k-means++ seeding (not a run's seed).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Views to render (the thesis used 67 images, 21,235 features).
    #[arg(long, default_value_t = 67, value_name = "N")]
    pub images: usize,
    /// Words of the dictionary (thesis §3.3: 50).
    #[arg(long, default_value_t = 50, value_name = "K")]
    pub words: usize,
    /// The dictionary file to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `dictionary`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.words == 0 {
        bail!("--words must be at least 1");
    }
    if args.images == 0 {
        bail!("--images must be at least 1");
    }
    let started = Instant::now();
    let world = World::load(&args.world)?;
    let build = DictionaryBuild {
        words: args.words,
        images: args.images,
        seed: args.seed,
        ..DictionaryBuild::default()
    };
    let (dictionary, timing) = build_dictionary(
        &world,
        &args.world,
        &build,
        progress_bar_with_unit("dictionary", "views"),
    )
    .context("building the dictionary")?;
    dictionary.save(&args.out)?;
    // Report the file as read back.
    let d = Dictionary::load(&args.out)?;
    let p = d.provenance();
    let total_s = started.elapsed().as_secs_f64();
    if args.json {
        let json = serde_json::json!({
            "out": args.out,
            "words": d.words(),
            "descriptor_len": d.descriptor_len(),
            "version": d.version(),
            "world": p.world,
            "world_hash": p.world_hash,
            "seed": p.seed,
            "images": p.images,
            "features": p.features,
            "iterations": p.iterations,
            "adapter": p.adapter,
            "bytes": std::fs::metadata(&args.out).map(|m| m.len()).unwrap_or(0),
            "timing": {
                "render_s": timing.render_s,
                "surf_s": timing.surf_s,
                "kmeans_s": timing.kmeans_s,
                "total_s": total_s,
            },
        });
        super::print_stdout(&format!("{}\n", serde_json::to_string_pretty(&json)?))?;
    } else {
        super::print_stdout(&format!(
            "wrote {}: {} words of {} values from {} SURF features of {} views of {} (seed {}, \
             {} k-means iterations; adapter {}); render {:.1} s, SURF {:.1} s, k-means {:.1} s\n",
            args.out.display(),
            d.words(),
            d.descriptor_len(),
            p.features,
            p.images,
            p.world,
            p.seed,
            p.iterations,
            p.adapter,
            timing.render_s,
            timing.surf_s,
            timing.kmeans_s,
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}
