//! `j2lambert paths`: the user directories and the model search order.

use super::output::{print_json, print_text};
use super::{CmdResult, Outcome};

/// Arguments of `j2lambert paths`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> CmdResult {
    let show = |p: Option<std::path::PathBuf>| {
        p.map_or_else(
            || "(no home directory)".to_string(),
            |p| p.display().to_string(),
        )
    };
    let scenarios = show(crate::paths::user_scenario_dir());
    let models = show(crate::paths::user_model_dir());
    let shipped: Vec<&str> = crate::scenario::shipped::SHIPPED
        .iter()
        .map(|s| s.0)
        .collect();
    if args.json {
        print_json(&serde_json::json!({
            "user_scenarios": scenarios,
            "user_models": models,
            "model_search_order": ["--models DIR", models, "built-in"],
            "shipped_scenarios": shipped,
        }))?;
        return Ok(Outcome::Success);
    }
    print_text(&format!(
        "user scenarios: {scenarios}\nuser models:    {models}\n\
         model search:   --models DIR, then {models}, then the built-in models\n\
         shipped scenarios (by name): {}\n\
         (J2LAMBERT_HOME replaces the user data directory)\n",
        shipped.join(", ")
    ))?;
    Ok(Outcome::Success)
}
