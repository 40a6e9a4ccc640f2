//! The code's structure: no two source files import each other (a cycle between files), and no
//! lint is silenced for passing too many arguments.
//!
//! A file's dependencies are the `crate::`, `super::` and `self::` paths in its code outside
//! comments and its `#[cfg(test)] mod tests`, resolved to the deepest module file that exists;
//! a module's references to its own children and ancestors do not count (a parent re-exports
//! its children).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Module = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The file's code without line comments and without its unit-test module.
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap();
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `crate::a::b`, `super::a` or `self::a` path in `code`, as its segments.
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let bytes = code.as_bytes();
    let mut out = Vec::new();
    for root in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(i) = code[from..].find(root).map(|i| i + from) {
            from = i + root.len();
            let starts_word =
                i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
            if !starts_word {
                continue;
            }
            let mut segs = vec![root.trim_end_matches("::").to_string()];
            let mut j = from;
            loop {
                let end = code[j..]
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .map_or(code.len(), |k| k + j);
                if end == j {
                    break;
                }
                segs.push(code[j..end].to_string());
                if code[end..].starts_with("::") {
                    j = end + 2;
                } else {
                    break;
                }
            }
            out.push(segs);
        }
    }
    out
}

fn dependencies(modules: &BTreeSet<Module>, me: &Module, code: &str) -> BTreeSet<Module> {
    let mut deps = BTreeSet::new();
    for segs in paths_in(code) {
        let mut path: Module = match segs[0].as_str() {
            "crate" => Vec::new(),
            "super" => me[..me.len().saturating_sub(1)].to_vec(),
            _ => me.clone(),
        };
        for s in &segs[1..] {
            if s == "super" {
                path.pop();
            } else {
                path.push(s.clone());
            }
        }
        let target = (1..=path.len())
            .rev()
            .map(|k| path[..k].to_vec())
            .find(|p| modules.contains(p));
        if let Some(t) = target {
            let related = t.starts_with(me) || me.starts_with(&t);
            if !related {
                deps.insert(t);
            }
        }
    }
    deps
}

#[test]
fn no_two_files_import_each_other() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeSet<Module> = files.iter().map(|f| module_of(&src, f)).collect();
    let graph: BTreeMap<Module, BTreeSet<Module>> = files
        .iter()
        .map(|f| {
            let me = module_of(&src, f);
            let code = code_of(&std::fs::read_to_string(f).unwrap());
            let deps = dependencies(&modules, &me, &code);
            (me, deps)
        })
        .collect();
    // A cycle of any length: a module reachable from one of its own dependencies.
    let mut cycles = Vec::new();
    for (me, deps) in &graph {
        for d in deps {
            let mut seen = BTreeSet::new();
            let mut stack = vec![d.clone()];
            while let Some(m) = stack.pop() {
                if &m == me {
                    cycles.push(format!(
                        "{} -> {} -> ... -> {}",
                        me.join("::"),
                        d.join("::"),
                        me.join("::")
                    ));
                    break;
                }
                if seen.insert(m.clone()) {
                    stack.extend(graph.get(&m).into_iter().flatten().cloned());
                }
            }
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
    // The check sees real imports: solve::fast uses solve::shooting.
    let fast = graph
        .get(&vec!["solve".to_string(), "fast".to_string()])
        .unwrap();
    assert!(fast.contains(&vec!["solve".to_string(), "shooting".to_string()]));
}

#[test]
fn the_detector_finds_a_cycle_and_ignores_comments() {
    let modules: BTreeSet<Module> = [vec!["a".to_string()], vec!["b".to_string()]].into();
    let a = vec!["a".to_string()];
    let deps = dependencies(&modules, &a, &code_of("use crate::b::Thing; // crate::c"));
    assert_eq!(deps, [vec!["b".to_string()]].into());
    let none = dependencies(&modules, &a, &code_of("// use crate::b::Thing;"));
    assert!(none.is_empty());
}

#[test]
fn no_lint_is_silenced_for_too_many_arguments() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "tests", "examples", "benches"] {
        rust_files(&root.join(dir), &mut files);
    }
    let needle = ["clippy::", "too_many_arguments"].concat();
    let found: Vec<String> = files
        .iter()
        .filter(|f| std::fs::read_to_string(f).unwrap().contains(&needle))
        .map(|f| f.display().to_string())
        .collect();
    assert!(found.is_empty(), "{found:?}");
}

/// `cargo tree`'s features of every crate, one line each, with or without the dev-dependencies.
fn resolved_features(with_dev: bool) -> BTreeSet<String> {
    let mut cmd = std::process::Command::new(env!("CARGO"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR")).args([
        "tree",
        "--offline",
        "--locked",
        "--prefix",
        "none",
        "--format",
        "{p} {f}",
    ]);
    if !with_dev {
        cmd.args(["--edges", "no-dev"]);
    }
    let out = cmd.output().expect("cargo runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.trim_end_matches(" (*)").to_string())
        .collect()
}

/// The run command (`cargo run --release`) and the test command (`cargo test --release`)
/// share one build of the dependencies only when the dev-dependencies turn on no feature of
/// a shared crate that the normal build lacks (Cargo.toml names those features).
#[test]
fn the_test_build_reuses_the_run_builds_dependencies() {
    let normal = resolved_features(false);
    let with_dev = resolved_features(true);
    let differ: Vec<&String> = normal.difference(&with_dev).collect();
    assert!(
        differ.is_empty(),
        "crates whose features the dev-dependencies change (add those features to \
         [dependencies]): {differ:?}"
    );
}
