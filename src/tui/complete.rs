//! Tab completion of the open and save-as prompts (run by the run loop, which does the I/O):
//! what the text can complete to among the scenario files and directories of the directory it
//! names, and, for a bare name, the shipped scenarios and the user scenario directory's files
//! (what `j2lambert run NAME` also accepts).

use crate::scenario::shipped;
use std::path::{Path, PathBuf};

/// At most this many candidates are listed.
pub const MAX: usize = 200;

/// The texts `text` can complete to, sorted: `dir/` for a directory, `dir/file.toml` for a
/// scenario file, and for text without a `/`, shipped names and the stems of the user
/// directory's files. Unreadable directories give nothing.
pub fn candidates(text: &str, user_dir: Option<PathBuf>) -> Vec<String> {
    let (dir_part, prefix) = match text.rfind('/') {
        Some(i) => (&text[..=i], &text[i + 1..]),
        None => ("", text),
    };
    let dir = if dir_part.is_empty() {
        Path::new(".")
    } else {
        Path::new(dir_part)
    };
    let mut out = entries(dir, prefix, dir_part);
    if dir_part.is_empty() {
        out.extend(
            shipped::SHIPPED
                .iter()
                .map(|s| s.0.to_string())
                .filter(|s| s.starts_with(prefix)),
        );
        if let Some(d) = user_dir {
            out.extend(
                entries(&d, prefix, "")
                    .into_iter()
                    .filter_map(|n| n.strip_suffix(".toml").map(str::to_string)),
            );
        }
    }
    out.sort();
    out.dedup();
    out.truncate(MAX);
    out
}

/// The directories (with a trailing `/`) and `.toml` files of `dir` whose names start with
/// `prefix`, each after `shown_dir`; hidden ones only when `prefix` starts with a dot.
fn entries(dir: &Path, prefix: &str, shown_dir: &str) -> Vec<String> {
    let Ok(read) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    read.filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            if !name.starts_with(prefix) || (name.starts_with('.') && !prefix.starts_with('.')) {
                return None;
            }
            let is_dir = e.path().is_dir();
            if is_dir {
                Some(format!("{shown_dir}{name}/"))
            } else if name.ends_with(".toml") {
                Some(format!("{shown_dir}{name}"))
            } else {
                None
            }
        })
        .take(MAX * 4)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directories_scenario_files_and_shipped_names() {
        let d = tempfile::tempdir().unwrap();
        let base = d.path().display().to_string();
        std::fs::create_dir(d.path().join("tours")).unwrap();
        std::fs::write(d.path().join("tour-a.toml"), "").unwrap();
        std::fs::write(d.path().join("tour-b.toml"), "").unwrap();
        std::fs::write(d.path().join("tour.txt"), "").unwrap();
        std::fs::write(d.path().join(".tour.toml"), "").unwrap();
        let got = candidates(&format!("{base}/tour"), None);
        assert_eq!(
            got,
            [
                format!("{base}/tour-a.toml"),
                format!("{base}/tour-b.toml"),
                format!("{base}/tours/")
            ]
        );
        assert!(candidates(&format!("{base}/nothing"), None).is_empty());
        assert!(candidates("/no/such/dir/x", None).is_empty());
        // A bare name: shipped scenarios and the user directory's stems.
        let user = tempfile::tempdir().unwrap();
        std::fs::write(user.path().join("saturn-mine.toml"), "").unwrap();
        let got = candidates("saturn", Some(user.path().to_path_buf()));
        assert!(got.contains(&"saturn-titan".to_string()), "{got:?}");
        assert!(got.contains(&"saturn-mine".to_string()), "{got:?}");
    }
}
