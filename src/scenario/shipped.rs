//! The scenarios shipped in `scenarios/`, built into the binary so that `j2lambert` opens the
//! Jovian tour from any directory and `check`/`run` accept their names.

/// (file stem, text) of every shipped scenario; the first is the default.
pub const SHIPPED: [(&str, &str); 4] = [
    (
        "jovian-tour",
        include_str!("../../scenarios/jovian-tour.toml"),
    ),
    (
        "earth-rendezvous",
        include_str!("../../scenarios/earth-rendezvous.toml"),
    ),
    (
        "saturn-titan",
        include_str!("../../scenarios/saturn-titan.toml"),
    ),
    (
        "stress-180-360",
        include_str!("../../scenarios/stress-180-360.toml"),
    ),
];

/// The default scenario (the TUI opens it): the Jovian tour.
pub const DEFAULT: &str = SHIPPED[0].1;

/// The text of a shipped scenario by stem ("jovian-tour") or file name ("jovian-tour.toml").
pub fn find(name: &str) -> Option<&'static str> {
    let stem = name.strip_suffix(".toml").unwrap_or(name);
    SHIPPED.iter().find(|s| s.0 == stem).map(|s| s.1)
}

/// How a shipped scenario is named in error locations.
pub fn origin(stem: &str) -> String {
    format!("<built-in scenarios/{stem}.toml>")
}
