//! Where `fast`'s time goes on the default bench: per N, the legs grouped by how the solve
//! ended (the virtual target alone, or which hand-over), with each group's share of the legs
//! and of fast's total time, and the mean iterations and propagations of the group. With
//! `DETAIL=1`, every leg that `fast` fails or takes more than 2 ms on is listed with its
//! geometry, what `hl` and `sn` do on it, its residual history and fast's message.
//!
//! `cargo run --release --example fast_cost -- [per-N] [N,N,..] [body]` (default: jupiter).

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{Method, SolveOptions, solve_with_model};
use std::collections::BTreeMap;

fn category(msg: &Option<String>) -> String {
    let Some(m) = msg else {
        return "virtual target".into();
    };
    let mut parts = Vec::new();
    for (key, name) in [
        ("contracted only", "vt stalled"),
        ("no Keplerian solution", "vt infeasible"),
        ("nearly (anti-)parallel", "plane swings"),
        ("radial", "full turn"),
        ("searched the transfer plane", "plane search"),
        ("fell back to Newton", "newton"),
        ("restarted it from the network", "+net"),
        ("restarted it from the Keplerian", "+kepler"),
        ("fell back to hl", "hl"),
        ("continuation", "continuation"),
    ] {
        if m.contains(key) {
            parts.push(name);
        }
    }
    if parts.is_empty() {
        format!("other: {}", &m[..m.len().min(60)])
    } else {
        parts.join(" ")
    }
}

fn main() {
    let per: usize = std::env::args().nth(1).map_or(1000, |s| s.parse().unwrap());
    let revs: Vec<u32> = std::env::args().nth(2).map_or((0..=10).collect(), |s| {
        s.split(',').map(|x| x.parse().unwrap()).collect()
    });
    let name = std::env::args().nth(3).unwrap_or_else(|| "jupiter".into());
    let body = Body::builtin(&name).unwrap();
    let lib = ModelLibrary::builtin();
    let model = &lib.get(&name).unwrap().guess;
    let ranges = SampleRanges::default_for(&body.name);
    let opts = SolveOptions::default();
    for &n in &revs {
        let mut groups: BTreeMap<String, (usize, f64, usize, usize)> = BTreeMap::new();
        let mut total = 0.0;
        for k in 0..per {
            let c = case_at(&body, &ranges, n, DEFAULT_SEED, k);
            let s = solve_with_model(&c.leg, Method::Fast, &opts, Some(model)).unwrap();
            let cat = category(&s.message);
            if std::env::var("DETAIL").is_ok() && (!s.converged || s.seconds > 2e-3) {
                let hl = solve_with_model(&c.leg, Method::Hl, &opts, None).unwrap();
                let sn = solve_with_model(&c.leg, Method::Sn, &opts, None).unwrap();
                let first = s.residual_history.first().copied().unwrap_or(f64::NAN);
                let sin = c.leg.r0.normalize().cross(&c.leg.rf.normalize()).norm();
                println!(
                    "  k={k} {cat}: conv={} {:.1} ms it={} first miss {:.3e} km |rf| {:.3e} sin {:.2e} | hl conv={} it={} {:.1} ms | sn conv={} it={} {:.1} ms\n    hist {:?}",
                    s.converged,
                    s.seconds * 1e3,
                    s.iterations,
                    first,
                    c.leg.rf.norm(),
                    sin,
                    hl.converged,
                    hl.iterations,
                    hl.seconds * 1e3,
                    sn.converged,
                    sn.iterations,
                    sn.seconds * 1e3,
                    s.residual_history
                        .iter()
                        .take(40)
                        .map(|x| format!("{x:.1e}"))
                        .collect::<Vec<_>>()
                );
                println!("    msg {:?}", s.message);
            }
            let g = groups.entry(cat).or_default();
            g.0 += 1;
            g.1 += s.seconds;
            g.2 += s.iterations;
            g.3 += s.propagations + s.stm_propagations;
            total += s.seconds;
        }
        println!("N={n}: {per} legs, fast total {:.1} ms", total * 1e3);
        for (name, (count, secs, its, props)) in &groups {
            println!(
                "  {name:40} {count:5} legs  {:5.1} % of time  mean {:.2} ms  iters {:.1}  props {:.1}",
                100.0 * secs / total,
                secs / *count as f64 * 1e3,
                *its as f64 / *count as f64,
                *props as f64 / *count as f64,
            );
        }
    }
}
