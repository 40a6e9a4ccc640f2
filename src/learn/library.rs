//! The model library: one guess model per body, searched in order
//! `--models DIR`, then the user model directory, then the models built into the binary.
//!
//! A directory holds `<body>.safetensors` beside `<body>.json`. A file that fails to load is
//! reported in [`ModelLibrary::problems`] and skipped, so one bad file never hides the others;
//! [`ModelLibrary::fallbacks`] says what is used instead (a built-in model, say).

use super::LearnError;
use super::igg::GuessModel;
use super::model_file::Model;
use super::ranges::UNIVERSAL;
use crate::body::Body;
use std::path::{Path, PathBuf};

include!(concat!(env!("OUT_DIR"), "/builtin_models.rs"));

/// Where a model was loaded from.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelSource {
    /// Compiled into the binary from the repository's models/.
    Builtin,
    /// A file in a directory (`--models` or the user model directory).
    File(PathBuf),
}

impl std::fmt::Display for ModelSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelSource::Builtin => f.write_str("built-in"),
            ModelSource::File(p) => write!(f, "{}", p.display()),
        }
    }
}

/// One loaded model and its origin.
#[derive(Clone, Debug)]
pub struct LibraryEntry {
    pub name: String,
    pub source: ModelSource,
    pub guess: GuessModel,
}

/// Every usable model, first match per body name winning, and what failed to load.
#[derive(Clone, Debug, Default)]
pub struct ModelLibrary {
    pub entries: Vec<LibraryEntry>,
    pub problems: Vec<String>,
    /// The model name (None for a whole directory) and problem of each file that failed to
    /// load, for [`Self::fallbacks`].
    failed: Vec<(Option<String>, String)>,
}

impl ModelLibrary {
    /// Loads `dirs` in priority order (missing directories are skipped), then the built-ins.
    pub fn load(dirs: &[PathBuf]) -> ModelLibrary {
        let mut lib = ModelLibrary::default();
        for dir in dirs {
            lib.add_dir(dir);
        }
        for (stem, st, js) in BUILTIN_MODELS {
            let name = format!("built-in model {stem}");
            match Model::load_from_bytes(st, js, &name)
                .and_then(|m| GuessModel::from_model(m, &name))
            {
                Ok(g) => lib.push(stem, ModelSource::Builtin, g),
                Err(e) => lib.problems.push(e.to_string()),
            }
        }
        lib
    }

    /// Only the models compiled into the binary.
    pub fn builtin() -> ModelLibrary {
        Self::load(&[])
    }

    fn push(&mut self, name: &str, source: ModelSource, guess: GuessModel) {
        if !self.entries.iter().any(|e| e.name == name) {
            self.entries.push(LibraryEntry {
                name: name.to_string(),
                source,
                guess,
            });
        }
    }

    fn add_dir(&mut self, dir: &Path) {
        // A missing directory is normal (the user model directory before any training);
        // one that cannot be read is said, like a file that cannot.
        let rd = match std::fs::read_dir(dir) {
            Ok(rd) => rd,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return,
            Err(e) => {
                let problem = format!("model directory {}: {e}", dir.display());
                self.problems.push(problem.clone());
                self.failed.push((None, problem));
                return;
            }
        };
        let mut files: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "safetensors"))
            .collect();
        files.sort();
        for st in files {
            let js = st.with_extension("json");
            let stem = st
                .file_stem()
                .map(|s| s.to_string_lossy().to_lowercase())
                .unwrap_or_default();
            match load_pair(&st, &js) {
                Ok(g) => self.push(&stem, ModelSource::File(st.clone()), g),
                Err(e) => {
                    self.problems.push(e.to_string());
                    self.failed.push((Some(stem), e.to_string()));
                }
            }
        }
    }

    /// For each model file (or directory) that failed to load, the problem and what is used
    /// instead: the next model of that name in the search order (often the built-in one), or
    /// none.
    pub fn fallbacks(&self) -> Vec<String> {
        self.failed
            .iter()
            .map(|(name, problem)| match name {
                None => format!("{problem}; the other model directories are used"),
                Some(name) => match self.get(name) {
                    Some(e) => format!("{problem}; using the {} model for {name}", e.source),
                    None => format!(
                        "{problem}; there is no other model for {name}, so its legs start from \
                         the Keplerian guess"
                    ),
                },
            })
            .collect()
    }

    /// The model for a body name (case-insensitive).
    pub fn get(&self, body_name: &str) -> Option<&LibraryEntry> {
        let key = body_name.to_ascii_lowercase();
        self.entries.iter().find(|e| e.name == key)
    }

    /// The universal model (`any`), when the library has one that is universal.
    pub fn universal(&self) -> Option<&LibraryEntry> {
        self.get(UNIVERSAL).filter(|e| e.guess.is_universal())
    }

    /// The model that serves `body`, and why: its own model (same name and constants) unless
    /// that is the built-in one and the universal model's metadata lists the body in
    /// `preferred_for` (set from `validate` measurements); otherwise the universal model;
    /// `None` when neither exists.
    pub fn choose(&self, body: &Body) -> Option<ModelChoice<'_>> {
        let own = self.get(&body.name).filter(|e| !e.guess.is_universal());
        let own_fits = own.filter(|e| e.guess.matches_body(body));
        let universal = self.universal();
        // The measurement behind `preferred_for` was against the built-in model: a model of
        // the body's own from a file (trained by the user) is used as given.
        let preferred = universal.is_some_and(|u| preferred_for(u).contains(&body.name))
            && own_fits.is_some_and(|e| e.source == ModelSource::Builtin);
        let (entry, reason) = match (own_fits, universal) {
            (Some(_), Some(u)) if preferred => (u, ChoiceReason::MeasuredBetter),
            (Some(e), _) => (e, ChoiceReason::OwnModel),
            (None, Some(u)) => (
                u,
                match own {
                    Some(_) => ChoiceReason::OwnModelOtherConstants,
                    None => ChoiceReason::NoOwnModel,
                },
            ),
            (None, None) => return None,
        };
        Some(ModelChoice { entry, reason })
    }

    /// The guess model for `body` ([`Self::choose`]), for the solvers.
    pub fn guess_for(&self, body: &Body) -> Option<&GuessModel> {
        self.choose(body).map(|c| &c.entry.guess)
    }
}

/// The bodies a universal model's metadata says it is measured better for than their own.
fn preferred_for(e: &LibraryEntry) -> Vec<String> {
    e.guess
        .model
        .meta
        .extra
        .get("preferred_for")
        .and_then(|v| serde_json::from_value(v.clone()).ok())
        .unwrap_or_default()
}

/// Which model serves a body.
#[derive(Clone, Debug)]
pub struct ModelChoice<'a> {
    pub entry: &'a LibraryEntry,
    pub reason: ChoiceReason,
}

/// Why a model serves a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChoiceReason {
    /// The body's own model, trained for its constants.
    OwnModel,
    /// The universal model, measured better for this body than its own (`preferred_for`).
    MeasuredBetter,
    /// The universal model: the body's own model has other constants.
    OwnModelOtherConstants,
    /// The universal model: the body has no model of its own (a custom body).
    NoOwnModel,
}

impl std::fmt::Display for ChoiceReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ChoiceReason::OwnModel => "its own model",
            ChoiceReason::MeasuredBetter => {
                "the universal model, measured better for it than its own"
            }
            ChoiceReason::OwnModelOtherConstants => {
                "the universal model: its own model was trained for other constants"
            }
            ChoiceReason::NoOwnModel => "the universal model: it has no model of its own",
        })
    }
}

/// Loads one `<stem>.safetensors` + `<stem>.json` pair as a guess model.
pub fn load_pair(st: &Path, js: &Path) -> Result<GuessModel, LearnError> {
    let m = Model::load(st, js)?;
    GuessModel::from_model(m, &js.display().to_string())
}
