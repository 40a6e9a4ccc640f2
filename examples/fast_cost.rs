//! Where `fast`'s time goes on the default bench: per N, the legs grouped by how the solve
//! ended (its stages, each with its outcome), with each group's share of the legs
//! and of fast's total time, and the mean iterations and propagations of the group. With
//! `DETAIL=1`, every leg that `fast` fails or takes more than 2 ms on is listed with its
//! geometry, what `hl` and `sn` do on it, its residual history and fast's message.
//!
//! `cargo run --release --example fast_cost -- [per-N] [N,N,..] [body]` (default: jupiter).

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{
    Handover, Method, Outcome, Solution, SolveOptions, Stage, StartPoint, solve_with_model,
};
use std::collections::BTreeMap;

/// The group of a solve: its stages, each with how it ended (e.g. "vt:handed-over
/// broyden:handed-over newton(best):converged").
fn category(s: &Solution) -> String {
    if s.stages.is_empty() {
        return "no stage (Keplerian impact)".into();
    }
    let parts: Vec<String> = s
        .stages
        .iter()
        .map(|run| {
            let stage = match run.stage {
                Stage::VirtualTarget { .. } => "vt".to_string(),
                Stage::PlaneSearch { .. } => "plane search".into(),
                Stage::Broyden { .. } => "broyden".into(),
                Stage::Newton {
                    from: StartPoint::Plane { .. },
                    ..
                } => "newton(plane)".into(),
                Stage::Newton { from, .. } => format!("newton({})", short(from)),
                Stage::Homotopy => "hl".into(),
                Stage::Continuation => "continuation".into(),
            };
            let how = match &run.outcome {
                Outcome::Converged => "converged".to_string(),
                Outcome::Done => "done".into(),
                Outcome::Stopped(_) => "stopped".into(),
                Outcome::HandedOver(h) => match h {
                    Handover::Contracted { .. } => "stalled".into(),
                    Handover::AimInfeasible { .. } => "infeasible".into(),
                    Handover::PlaneSwings => "plane swings".into(),
                    Handover::FullTurn => "full turn".into(),
                    _ => "handed over".into(),
                },
            };
            format!("{stage}:{how}")
        })
        .collect();
    parts.join(" ")
}

fn short(p: StartPoint) -> &'static str {
    match p {
        StartPoint::Keplerian => "kepler",
        StartPoint::Network => "net",
        StartPoint::Best => "best",
        StartPoint::Latest => "latest",
        StartPoint::FullTurn => "full turn",
        StartPoint::Plane { .. } => "plane",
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
            let cat = category(&s);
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
