//! `j2lambert models`: the model library, each model's metadata and where it was loaded from;
//! the exit status is 1 when a model file could not be loaded (the others are listed).

use super::output::{print_json, print_text};
use super::{CmdResult, Outcome};
use crate::learn::library::ModelLibrary;
use std::path::PathBuf;

/// Where to look for models besides the built-in ones; shared by every command that uses them.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// A directory of <body>.safetensors + <body>.json models, searched first.
    #[arg(long)]
    pub models: Option<PathBuf>,
}

impl ModelArgs {
    /// The library: --models, then the user model directory, then the built-in models.
    pub fn library(&self) -> ModelLibrary {
        let mut dirs: Vec<PathBuf> = self.models.iter().cloned().collect();
        if let Some(user) = crate::paths::user_model_dir() {
            dirs.push(user);
        }
        ModelLibrary::load(&dirs)
    }
}

/// Arguments of `j2lambert models`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub models: ModelArgs,
}

pub fn run(args: &Args) -> CmdResult {
    let lib = args.models.library();
    if args.json {
        let entries: Vec<_> = lib
            .entries
            .iter()
            .map(|e| {
                serde_json::json!({
                    "name": e.name,
                    "source": e.source.to_string(),
                    "body": e.guess.body,
                    "form": e.guess.form,
                    "ranges": e.guess.ranges,
                    "architecture": e.guess.model.meta.architecture,
                    "training": e.guess.model.meta.training,
                    "extra": e.guess.model.meta.extra,
                })
            })
            .collect();
        print_json(&serde_json::json!({"models": entries, "problems": lib.problems}))?;
        return Ok(outcome(&lib));
    }
    let mut s = format!(
        "{:<9} {:<8} {:<24} {:>8} {:>7} {:>12}  {}\n",
        "model", "form", "network", "samples", "epochs", "val MSE", "source"
    );
    for e in &lib.entries {
        let m = &e.guess.model.meta;
        s += &format!(
            "{:<9} {:<8} {:<24} {:>8} {:>7} {:>12.4e}  {}\n",
            e.name,
            e.guess.form.name(),
            m.architecture.to_string(),
            m.training.train_count + m.training.validation_count,
            m.training.epochs_run,
            m.training.best_validation_mse,
            e.source
        );
    }
    if lib.entries.is_empty() {
        s += "(no models found)\n";
    }
    for p in &lib.problems {
        s += &format!("problem: {p}\n");
    }
    print_text(&s)?;
    Ok(outcome(&lib))
}

/// A model file that failed to load is a part that failed (the others are listed).
fn outcome(lib: &ModelLibrary) -> Outcome {
    match lib.problems.len() {
        0 => Outcome::Success,
        n => Outcome::PartlyFailed(format!("{n} model file(s) could not be loaded")),
    }
}
