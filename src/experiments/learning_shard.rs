//! The learning experiment in slices, for sweeps spread over processes or machines (a Ray
//! cluster: `tools/sweep_ray.py`), and the merge of the slices into the experiment's report.
//!
//! ```text
//!   grid (learner × world × run, the order of learning.json's "runs"), jobs 0..J
//!   --shard K/N --out DIR   the jobs j with j mod N = K − 1 (round robin: every slice gets
//!                           presets and baselines alike) ─▶ DIR/shard-K-of-N/
//!                              shard.json      the grid, the slice's job indices and results
//!                              learning-runs/  the runs' folders (resumable, as unsliced)
//!   --merge DIR             every DIR/shard-K-of-N/shard.json, K = 1..N ─▶ DIR/learning.json,
//!                           DIR/learning.png: the report of the whole grid, equal to the
//!                           unsliced run's (timing aside); a slice missing or unfinished is
//!                           named, and nothing is written
//! ```
//!
//! A slice never writes `learning.json`, so a folder of slices is never mistaken for a
//! finished experiment. Each run is a function of its (learner, world, seed) only, so where a
//! run is computed does not change its result; the merge refuses slices of different grids,
//! worlds or dictionaries (a machine with another graphics adapter builds another default
//! dictionary: pass the same `--dictionary FILE` to every slice).

use std::fs;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::learning::{GridSpec, RunResult, file_hash, plan, report, run_jobs, write_atomic};
use super::{ExperimentError, ExperimentOptions, ExperimentReport};

/// The file a finished slice writes in its folder.
pub const SHARD_FILE: &str = "shard.json";
/// `format` of [`SHARD_FILE`].
pub const SHARD_FORMAT: &str = "aibo-nav-learning-shard";
/// `version` of [`SHARD_FILE`].
pub const SHARD_VERSION: u32 = 1;

/// Slice K of N (`--shard K/N`, K in 1..=N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The slice's folder name, `shard-K-of-N`.
    pub fn dir_name(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }

    /// Whether job `j` of the grid (0-based, in the grid's order) is this slice's.
    pub fn holds(&self, j: usize) -> bool {
        j % self.count == self.index - 1
    }

    /// The slice a folder name `shard-K-of-N` names, if it does.
    pub fn from_dir_name(name: &str) -> Option<Shard> {
        let (k, n) = name.strip_prefix("shard-")?.split_once("-of-")?;
        Shard::new(k.parse().ok()?, n.parse().ok()?).ok()
    }

    /// Slice `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardError> {
        if count == 0 || index == 0 || index > count {
            return Err(ShardError::BadSlice {
                text: format!("{index}/{count}"),
                why: "K must be in 1..=N and N at least 1",
            });
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    /// `K/N`, e.g. `2/8`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |why| ShardError::BadSlice {
            text: s.to_string(),
            why,
        };
        let (k, n) = s.split_once('/').ok_or(bad("expected K/N, e.g. 2/8"))?;
        let k: usize = k.trim().parse().map_err(|_| bad("K is not a number"))?;
        let n: usize = n.trim().parse().map_err(|_| bad("N is not a number"))?;
        Shard::new(k, n).map_err(|_| bad("K must be in 1..=N and N at least 1"))
    }
}

/// Why a slice could not run or the slices could not be merged.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// `--shard` was not K/N with 1 ≤ K ≤ N.
    #[error("--shard {text}: {why}")]
    BadSlice {
        /// As given.
        text: String,
        /// What was wrong.
        why: &'static str,
    },
    /// The folder to merge does not exist.
    #[error("{}: no such folder (the sweep's --out)", dir.display())]
    NoFolder {
        /// The folder.
        dir: PathBuf,
    },
    /// The folder holds no `shard-K-of-N` folder.
    #[error(
        "{}: no slices (shard-K-of-N folders) to merge: run `aibo-nav experiment learning --shard K/N --out {}` first",
        dir.display(),
        dir.display()
    )]
    NoSlices {
        /// The folder.
        dir: PathBuf,
    },
    /// The folder holds slices of sweeps cut into different numbers of slices.
    #[error("{}: slices of different sweeps (N = {counts:?}): keep one sweep per folder", dir.display())]
    MixedSweeps {
        /// The folder.
        dir: PathBuf,
        /// The N values found.
        counts: Vec<usize>,
    },
    /// Some slices have not finished (or never ran).
    #[error(
        "{}: {} of {count} slices missing: {} (run each with `aibo-nav experiment learning --shard K/N` and the sweep's other flags, then merge again)",
        dir.display(),
        missing.len(),
        missing.join(", ")
    )]
    Missing {
        /// The folder.
        dir: PathBuf,
        /// N.
        count: usize,
        /// Each missing slice, `K/N (why)`.
        missing: Vec<String>,
    },
    /// A slice's file is not what a slice writes, or does not fit the others.
    #[error("{}: {why}", path.display())]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// Running the slice failed.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
}

/// What a finished slice writes (`DIR/shard-K-of-N/shard.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ShardFile {
    format: String,
    version: u32,
    shard: usize,
    shards: usize,
    grid: GridSpec,
    /// The first world's keys of the experiment JSON (`world`, `world_file`, `world_sha256`).
    world_fields: serde_json::Map<String, Value>,
    /// SHA-256 of each world's file, in the grid's order.
    world_sha256: Vec<String>,
    /// SHA-256 of each world's dictionary file.
    dictionary_sha256: Vec<String>,
    /// The grid's job count.
    jobs_total: usize,
    /// The slice's jobs (indices into the grid, ascending) and their results, in that order.
    jobs: Vec<usize>,
    results: Vec<RunResult>,
    /// Not results: the adapter the slice rendered on and its wall-clock time.
    timing: ShardTiming,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ShardTiming {
    wall_s: f64,
    adapter: String,
}

/// What a slice did.
#[derive(Debug, Clone)]
pub struct ShardReport {
    /// Its file.
    pub file: PathBuf,
    /// Its runs.
    pub runs: usize,
    /// The grid's runs.
    pub jobs_total: usize,
    /// The file's text.
    pub json_text: String,
}

/// Runs slice `shard` of the grid of `options` into `out/shard-K-of-N/` (see the module docs).
pub fn run_shard(
    options: &ExperimentOptions,
    shard: Shard,
    out: &Path,
) -> Result<ShardReport, ShardError> {
    let started = Instant::now();
    let grid = plan(options)?;
    let all = grid.spec.jobs();
    let indices: Vec<usize> = (0..all.len()).filter(|&j| shard.holds(j)).collect();
    let jobs: Vec<_> = indices.iter().map(|&j| all[j].clone()).collect();
    let dir = out.join(shard.dir_name());
    fs::create_dir_all(&dir).map_err(|source| ExperimentError::File {
        path: dir.clone(),
        source,
    })?;
    let gpu = crate::render::request_device().map_err(ExperimentError::from)?;
    let results = run_jobs(&grid, &jobs, &dir.join("learning-runs"), &gpu)?;
    let first = &grid.loaded[0].0;
    let file = ShardFile {
        format: SHARD_FORMAT.into(),
        version: SHARD_VERSION,
        shard: shard.index,
        shards: shard.count,
        world_fields: first.world_ref.json_fields(),
        world_sha256: grid
            .loaded
            .iter()
            .map(|l| l.0.world_ref.sha256.clone())
            .collect(),
        dictionary_sha256: grid.loaded.iter().map(|l| file_hash(&l.3)).collect(),
        grid: grid.spec,
        jobs_total: all.len(),
        jobs: indices,
        results,
        timing: ShardTiming {
            wall_s: started.elapsed().as_secs_f64(),
            adapter: gpu.info.name.clone(),
        },
    };
    let json_text = format!(
        "{}\n",
        serde_json::to_string_pretty(&file).map_err(ExperimentError::from)?
    );
    let path = dir.join(SHARD_FILE);
    write_atomic(&path, json_text.as_bytes())?;
    Ok(ShardReport {
        file: path,
        runs: file.jobs.len(),
        jobs_total: file.jobs_total,
        json_text,
    })
}

/// The merged slices of `dir`: the experiment's report and what `learning.json` records
/// beside it.
#[derive(Debug)]
pub struct Merged {
    /// The report of the whole grid.
    pub report: ExperimentReport,
    /// The first world's keys of the JSON.
    pub world_fields: serde_json::Map<String, Value>,
    /// The first run's seed.
    pub seed: u64,
    /// N.
    pub slices: usize,
}

/// Merges the finished slices in `dir` (see the module docs); names the missing ones.
pub fn merge(dir: &Path) -> Result<Merged, ShardError> {
    let started = Instant::now();
    if !dir.is_dir() {
        return Err(ShardError::NoFolder {
            dir: dir.to_path_buf(),
        });
    }
    let entries = fs::read_dir(dir).map_err(|source| ExperimentError::File {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut counts: Vec<usize> = Vec::new();
    for entry in entries.flatten() {
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if let (true, Some(s)) = (
            is_dir,
            entry.file_name().to_str().and_then(Shard::from_dir_name),
        ) && !counts.contains(&s.count)
        {
            counts.push(s.count);
        }
    }
    counts.sort_unstable();
    let count = match counts.as_slice() {
        [] => {
            return Err(ShardError::NoSlices {
                dir: dir.to_path_buf(),
            });
        }
        [n] => *n,
        _ => {
            return Err(ShardError::MixedSweeps {
                dir: dir.to_path_buf(),
                counts,
            });
        }
    };
    let mut files: Vec<(PathBuf, ShardFile)> = Vec::new();
    let mut missing = Vec::new();
    for k in 1..=count {
        let shard = Shard { index: k, count };
        let folder = dir.join(shard.dir_name());
        let path = folder.join(SHARD_FILE);
        if !folder.is_dir() {
            missing.push(format!("{shard} (no folder)"));
            continue;
        }
        let text = match fs::read_to_string(&path) {
            Ok(t) => t,
            Err(_) => {
                missing.push(format!("{shard} (unfinished: no {SHARD_FILE})"));
                continue;
            }
        };
        let file: ShardFile = serde_json::from_str(&text).map_err(|e| ShardError::BadFile {
            path: path.clone(),
            why: format!("not a slice's file: {e}"),
        })?;
        if file.format != SHARD_FORMAT || file.version != SHARD_VERSION {
            return Err(ShardError::BadFile {
                path,
                why: format!(
                    "format {:?} version {}, expected {SHARD_FORMAT:?} version {SHARD_VERSION}",
                    file.format, file.version
                ),
            });
        }
        if (file.shard, file.shards) != (k, count) {
            return Err(ShardError::BadFile {
                path,
                why: format!(
                    "holds slice {}/{}, not {shard} (a folder renamed?)",
                    file.shard, file.shards
                ),
            });
        }
        files.push((path, file));
    }
    if !missing.is_empty() {
        return Err(ShardError::Missing {
            dir: dir.to_path_buf(),
            count,
            missing,
        });
    }
    let (first_path, first) = &files[0];
    let mut results: Vec<Option<RunResult>> = vec![None; first.jobs_total];
    for (path, file) in &files {
        let differs = |what: &str| ShardError::BadFile {
            path: path.clone(),
            why: format!(
                "another sweep than {}: its {what} differs",
                first_path.display()
            ),
        };
        if file.grid != first.grid || file.jobs_total != first.jobs_total {
            return Err(differs(
                "grid (learners, worlds, runs, seeds, sizes or actions)",
            ));
        }
        if file.world_sha256 != first.world_sha256 || file.world_fields != first.world_fields {
            return Err(differs("world files"));
        }
        if file.dictionary_sha256 != first.dictionary_sha256 {
            return Err(differs(
                "dictionaries (another adapter builds another default: pass the same --dictionary to every slice)",
            ));
        }
        let shard = Shard {
            index: file.shard,
            count,
        };
        let expected: Vec<usize> = (0..file.jobs_total).filter(|&j| shard.holds(j)).collect();
        if file.jobs != expected || file.results.len() != expected.len() {
            return Err(ShardError::BadFile {
                path: path.clone(),
                why: format!(
                    "its jobs {:?} with {} results are not slice {shard}'s {:?}",
                    file.jobs,
                    file.results.len(),
                    expected
                ),
            });
        }
        for (&j, r) in file.jobs.iter().zip(&file.results) {
            results[j] = Some(r.clone());
        }
    }
    let results: Vec<RunResult> = results.into_iter().flatten().collect();
    debug_assert_eq!(results.len(), first.jobs_total, "every job checked above");
    let mut report = report(&first.grid, &results, started.elapsed().as_secs_f64())?;
    let shards_timing: Vec<Value> = files
        .iter()
        .map(|(_, f)| {
            serde_json::json!({"shard": f.shard, "wall_s": f.timing.wall_s, "adapter": f.timing.adapter})
        })
        .collect();
    report.json["timing"]["shards"] = Value::Array(shards_timing);
    Ok(Merged {
        report,
        world_fields: first.world_fields.clone(),
        seed: first.grid.first_seed,
        slices: count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_parse_as_k_of_n_and_refuse_the_rest() {
        assert_eq!(
            "2/8".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 8 }
        );
        for bad in ["0/3", "4/3", "1/0", "3", "a/3", "1/b", ""] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.starts_with(&format!("--shard {bad}:")), "{bad}: {e}");
        }
    }

    #[test]
    fn the_slices_of_a_grid_cover_every_job_once() {
        for count in 1..6 {
            for j in 0..17 {
                let holders = (1..=count)
                    .filter(|&k| Shard { index: k, count }.holds(j))
                    .count();
                assert_eq!(holders, 1, "job {j} of {count} slices");
            }
        }
    }

    #[test]
    fn folder_names_round_trip() {
        let s = Shard { index: 3, count: 4 };
        assert_eq!(s.dir_name(), "shard-3-of-4");
        assert_eq!(Shard::from_dir_name("shard-3-of-4"), Some(s));
        assert_eq!(Shard::from_dir_name("shard-5-of-4"), None);
        assert_eq!(Shard::from_dir_name("learning-runs"), None);
    }
}
