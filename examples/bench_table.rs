//! The "what users run" table of `docs/benchmarks.md` from a `j2lambert bench --json` file of a
//! both-branch run, as markdown: per N, fast's convergence and known-solution ratios on the
//! truth branch, its convergence, impact and wrong-family ratios on the other branch, the truth
//! branch's convergence ratio of dnn / sn / hl, fast's total time over sn's (both branches,
//! time = mean seconds x cases) and the share of fast's time spent on legs that ended in an
//! impact.
//!
//! `j2lambert bench --cases-per-rev 100 --revs 0..=20 --json both.json`, then
//! `cargo run --release --example bench_table -- both.json`.

use serde_json::Value;
use std::collections::BTreeMap;

fn f(row: &Value, key: &str) -> Option<f64> {
    row[key].as_f64()
}

fn ratio(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: bench_table BENCH.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let doc: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    let rows = doc["rows"]
        .as_array()
        .expect("a bench --json document has rows");
    // (N, method, branch kind) -> row
    let mut by: BTreeMap<(u64, String, String), &Value> = BTreeMap::new();
    for r in rows {
        let key = (
            r["revs"].as_u64().unwrap_or(0),
            r["method"].as_str().unwrap_or("").to_string(),
            r["branch_kind"].as_str().unwrap_or("").to_string(),
        );
        by.insert(key, r);
    }
    let revs: Vec<u64> = by
        .keys()
        .map(|k| k.0)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let get = |n: u64, m: &str, b: &str| by.get(&(n, m.to_string(), b.to_string())).copied();
    // Total time of a method over both branches at N, s.
    let total = |n: u64, m: &str| -> Option<f64> {
        let rows: Vec<&Value> = ["truth", "other"]
            .iter()
            .filter_map(|b| get(n, m, b))
            .collect();
        (!rows.is_empty()).then(|| {
            rows.iter()
                .map(|r| f(r, "mean_seconds").unwrap_or(0.0) * f(r, "cases").unwrap_or(0.0))
                .sum()
        })
    };
    println!(
        "| N | fast truth: conv / known | fast other: conv / impact / wrong family | truth conv \
         dnn / sn / hl | fast / sn total time, both branches | fast / sn on the solves both \
         converged, truth / other | share of fast's time on impacts |"
    );
    println!("|---|---|---|---|---|---|---|");
    for n in revs {
        let truth = get(n, "fast", "truth");
        let other = get(n, "fast", "other");
        let t = truth.map_or("-".into(), |r| {
            format!(
                "{} / {}",
                ratio(f(r, "convergence_ratio"), 3),
                ratio(f(r, "known_solution_ratio"), 3)
            )
        });
        let o = other.map_or("-".into(), |r| {
            format!(
                "{} / {} / {}",
                ratio(f(r, "convergence_ratio"), 2),
                ratio(f(r, "impact_ratio"), 2),
                ratio(f(r, "wrong_family_ratio"), 2)
            )
        });
        let others: Vec<String> = ["dnn", "sn", "hl"]
            .iter()
            .map(|m| {
                ratio(
                    get(n, m, "truth").and_then(|r| f(r, "convergence_ratio")),
                    2,
                )
            })
            .collect();
        let over_sn = match (total(n, "fast"), total(n, "sn")) {
            (Some(a), Some(b)) if b > 0.0 => format!("{:.2}", a / b),
            _ => "-".into(),
        };
        // Impact share of fast's time: each branch's share weighted by its time.
        let impact_share = {
            let (mut spent, mut on_impacts) = (0.0, 0.0);
            for r in [truth, other].into_iter().flatten() {
                let time = f(r, "mean_seconds").unwrap_or(0.0) * f(r, "cases").unwrap_or(0.0);
                spent += time;
                on_impacts += time * f(r, "impact_time_share").unwrap_or(0.0);
            }
            if spent > 0.0 {
                format!("{:.2}", on_impacts / spent)
            } else {
                "-".into()
            }
        };
        let paired: Vec<String> = [truth, other]
            .iter()
            .map(|r| ratio(r.and_then(|r| f(r, "time_over_sn_both_converged")), 2))
            .collect();
        println!(
            "| {n} | {t} | {o} | {} | {over_sn} | {} | {impact_share} |",
            others.join(" / "),
            paired.join(" / ")
        );
    }
}
