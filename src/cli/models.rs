//! `j2lambert models`: the model library, each model's metadata and where it was loaded from;
//! the exit status is 1 when a model file could not be loaded (the others are listed).

use super::body_args::CUSTOM_NAME;
use super::output::{print_json, print_text};
use super::{CmdResult, Outcome};
use crate::body::Body;
use crate::learn::library::{ChoiceReason, ModelLibrary};
use std::path::PathBuf;

/// Where to look for models besides the built-in ones; shared by every command that uses them.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// A directory of <body>.safetensors + <body>.json models, searched first.
    #[arg(long, value_parser = model_dir)]
    pub models: Option<PathBuf>,
}

/// An existing directory: a mistyped `--models` is a usage error (exit status 2), not a
/// silent fall back to the other models. (The user model directory may be missing.)
fn model_dir(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    match std::fs::metadata(&p) {
        Ok(m) if m.is_dir() => Ok(p),
        Ok(_) => Err(format!("{s} is not a directory")),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Err(format!("directory {s} does not exist"))
        }
        Err(e) => Err(format!("cannot read directory {s}: {e}")),
    }
}

impl ModelArgs {
    /// The library: --models, then the user model directory, then the built-in models.
    /// A model file that failed to load, and what is used instead, is said on stderr (once
    /// per process, however many legs use the library).
    pub fn library(&self) -> ModelLibrary {
        let lib = self.load();
        static SAID: std::sync::Once = std::sync::Once::new();
        SAID.call_once(|| {
            for note in lib.fallbacks() {
                eprintln!("warning: {note}");
            }
        });
        lib
    }

    /// The library without the stderr notes (`j2lambert models` lists the problems itself).
    pub fn load(&self) -> ModelLibrary {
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

/// Which model serves each built-in body and a custom one, and why.
fn serving(lib: &ModelLibrary) -> Vec<(String, Option<(String, ChoiceReason)>)> {
    let custom = Body::custom(CUSTOM_NAME, 1.0, 1.0, 0.0).expect("valid constants");
    Body::all_builtin()
        .into_iter()
        .chain([custom])
        .map(|b| {
            let c = lib.choose(&b).map(|c| (c.entry.name.clone(), c.reason));
            let name = if b.name == CUSTOM_NAME {
                "a custom body".to_string()
            } else {
                b.name
            };
            (name, c)
        })
        .collect()
}

pub fn run(args: &Args) -> CmdResult {
    let lib = args.models.load();
    let serves = serving(&lib);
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
        let serves: Vec<_> = serves
            .iter()
            .map(|(body, c)| {
                serde_json::json!({
                    "body": body,
                    "model": c.as_ref().map(|c| &c.0),
                    "reason": c.as_ref().map(|c| c.1),
                    "why": c.as_ref().map_or(
                        "no model: its legs start from the Keplerian guess".to_string(),
                        |c| c.1.to_string(),
                    ),
                })
            })
            .collect();
        print_json(&serde_json::json!({
            "models": entries, "serving": serves, "problems": lib.problems,
        }))?;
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
    s += "\nwhich model serves which body:\n";
    for (body, c) in &serves {
        s += &match c {
            Some((m, why)) => format!("  {body:<14} {m:<9} {why}\n"),
            None => format!("  {body:<14} none      its legs start from the Keplerian guess\n"),
        };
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
