//! Where `fast`'s and `sn`'s time goes when both branches of each leg are solved (what users
//! run): per N, each method's total time split by the solution's status, and fast's time on
//! the other branch by its stage chain (from `Solution::stages`); and the two methods' time on
//! the solves both converged, and per converged solve.
//!
//! `cargo run --release --example both_branches_cost -- [per-N] [N,N,..]` (default 50 legs per
//! N = 1, 5, 10, 15, 20, Jupiter).

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{Leg, Method, Outcome, SolveOptions, Stage, branches_for, solve_with_model};
use std::collections::BTreeMap;

fn chain(s: &j2lambert::solve::Solution) -> String {
    let parts: Vec<String> = s
        .stages
        .iter()
        .map(|r| {
            let name = match r.stage {
                Stage::VirtualTarget { .. } => "vt",
                Stage::PlaneSearch { .. } => "plane",
                Stage::Broyden { .. } => "broyden",
                Stage::Newton { .. } => "newton",
                Stage::Homotopy => "hl",
                Stage::Continuation => "cont",
            };
            let mark = if matches!(r.outcome, Outcome::Converged) {
                "+"
            } else {
                "-"
            };
            format!("{name}{mark}")
        })
        .collect();
    if parts.is_empty() {
        "(kepler impact)".into()
    } else {
        parts.join(" ")
    }
}

fn main() {
    let per: usize = std::env::args().nth(1).map_or(50, |s| s.parse().unwrap());
    let revs: Vec<u32> = std::env::args().nth(2).map_or(vec![1, 5, 10, 15, 20], |s| {
        s.split(',').map(|x| x.parse().unwrap()).collect()
    });
    let body = Body::builtin("jupiter").unwrap();
    let lib = ModelLibrary::builtin();
    let model = lib.get("jupiter").map(|e| &e.guess);
    let ranges = SampleRanges::default_for("jupiter");
    let opts = SolveOptions::default();
    for &n in &revs {
        // (method, status) -> (solves, seconds)
        let mut by_status: BTreeMap<(String, String), (usize, f64)> = BTreeMap::new();
        // fast on the other branch: chain -> (solves, seconds, plain, stm, verifications)
        let mut chains: BTreeMap<String, (usize, f64, usize, usize, usize)> = BTreeMap::new();
        let mut totals: BTreeMap<String, f64> = BTreeMap::new();
        // Legs both methods converged on: (fast s, sn s, count); and converged counts.
        let mut both = (0.0, 0.0, 0usize);
        let mut converged: BTreeMap<String, usize> = BTreeMap::new();
        for k in 0..per {
            let c = case_at(&body, &ranges, n, DEFAULT_SEED, k);
            for &b in branches_for(n) {
                let leg = Leg {
                    branch: b,
                    ..c.leg.clone()
                };
                let other = b != c.leg.branch;
                let mut seconds = [None, None];
                for (i, m) in [Method::Fast, Method::Sn].into_iter().enumerate() {
                    let Ok(s) = solve_with_model(&leg, m, &opts, model) else {
                        continue;
                    };
                    if s.converged {
                        seconds[i] = Some(s.seconds);
                        *converged.entry(m.to_string()).or_default() += 1;
                    }
                    let e = by_status
                        .entry((m.to_string(), format!("{}", s.status)))
                        .or_default();
                    e.0 += 1;
                    e.1 += s.seconds;
                    *totals.entry(m.to_string()).or_default() += s.seconds;
                    if m == Method::Fast && other {
                        let e = chains.entry(chain(&s)).or_default();
                        e.0 += 1;
                        e.1 += s.seconds;
                        e.2 += s.propagations;
                        e.3 += s.stm_propagations;
                        e.4 += s.verifications;
                    }
                }
                if let [Some(f), Some(n)] = seconds {
                    both = (both.0 + f, both.1 + n, both.2 + 1);
                }
            }
        }
        println!(
            "N = {n}: fast {:.3} s, sn {:.3} s, fast/sn {:.2}",
            totals["fast"],
            totals["sn"],
            totals["fast"] / totals["sn"]
        );
        println!(
            "  on the {} solves both converged: fast {:.3} s, sn {:.3} s, fast/sn {:.2}; time \
             per converged solve: fast {:.2} ms ({} converged), sn {:.2} ms ({}), fast/sn {:.2}",
            both.2,
            both.0,
            both.1,
            both.0 / both.1,
            1e3 * totals["fast"] / converged["fast"] as f64,
            converged["fast"],
            1e3 * totals["sn"] / converged["sn"] as f64,
            converged["sn"],
            (totals["fast"] / converged["fast"] as f64) / (totals["sn"] / converged["sn"] as f64)
        );
        for ((m, st), (count, secs)) in &by_status {
            println!(
                "  {m:<4} {st:<14} {count:>4} solves {:>8.1} ms  ({:.0} % of {m})",
                secs * 1e3,
                100.0 * secs / totals[m]
            );
        }
        let mut rows: Vec<_> = chains.into_iter().collect();
        rows.sort_by(|a, b| b.1.1.total_cmp(&a.1.1));
        println!("  fast, other branch, by stages:");
        for (c, (count, secs, plain, stm, ver)) in rows.iter().take(8) {
            let per = |x: usize| x as f64 / *count as f64;
            println!(
                "    {c:<40} {count:>4} solves {:>8.1} ms  per solve: {:.1} plain ({:.1} \
                 verifications), {:.1} with partials",
                secs * 1e3,
                per(*plain),
                per(*ver),
                per(*stm)
            );
        }
    }
}
