//! `aibo-nav worlds [--json] [--export NAME]`: the built-in worlds, one line each, or one of
//! them written out as the starting point of a world of one's own
//! (`aibo-nav worlds --export tmaze > my-maze.ron`, then `--world my-maze.ron`).

use std::process::ExitCode;

use clap::builder::PossibleValuesParser;

use crate::world::{BUILT_IN_WORLDS, DEFAULT_WORLD, built_in, resolve_built_in};

fn names() -> PossibleValuesParser {
    PossibleValuesParser::new(BUILT_IN_WORLDS.iter().map(|w| w.name))
}

/// Arguments of `worlds`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Write this built-in world's file (RON) to stdout instead of the list.
    #[arg(long, value_name = "NAME", value_parser = names(), conflicts_with = "json")]
    pub export: Option<String>,
    /// Print the list as JSON: name, summary, whether it is the default, the SHA-256 that
    /// `summary.json` records for it.
    #[arg(long)]
    pub json: bool,
}

/// Runs `worlds`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(name) = &args.export {
        let world = built_in(name).expect("clap accepts built-in names only");
        super::print_stdout(world.ron)?;
        return Ok(ExitCode::SUCCESS);
    }
    if args.json {
        let list = BUILT_IN_WORLDS
            .iter()
            .map(|b| {
                Ok(serde_json::json!({
                    "name": b.name,
                    "summary": b.summary(),
                    "default": b.name == DEFAULT_WORLD,
                    "world_sha256": resolve_built_in(b)?.world_ref.sha256,
                }))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        super::print_stdout(&format!("{}\n", serde_json::to_string_pretty(&list)?))?;
        return Ok(ExitCode::SUCCESS);
    }
    let width = BUILT_IN_WORLDS
        .iter()
        .map(|b| b.name.len())
        .max()
        .unwrap_or(0);
    let text: String = BUILT_IN_WORLDS
        .iter()
        .map(|b| {
            let default = if b.name == DEFAULT_WORLD {
                " (the default)"
            } else {
                ""
            };
            format!("{:width$}  {}{default}\n", b.name, b.summary())
        })
        .collect();
    super::print_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}
