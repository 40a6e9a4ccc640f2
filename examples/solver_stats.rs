//! Convergence and cost of the J2-perturbed Lambert solvers on random Jupiter legs with known
//! solutions (drawn as in Yang et al. 2022; see `tests/support/cases.rs`).
//!
//! ```sh
//! cargo run --release --example solver_stats -- [--per-n 20] [--revs 0,2,5,10] \
//!     [--methods sn,hl] [--seed 2022] [--hl-initial 0.25] [--hl-grow 1.5]
//! ```
//!
//! For each N and method: convergence ratio, cases that converged to a solution other than
//! the generating one (|v0 - v0_true| > 1e-6 km/s), mean iterations (all cases and converged
//! ones), mean propagations (plain + with partials), mean and median wall time, and the mean
//! time of one plain propagation of the same legs, so that solve time / propagation time is
//! the cost in propagation-equivalents. Cases run one after another on one thread.

#[path = "../tests/support/cases.rs"]
mod cases;

use j2lambert::Body;
use j2lambert::bench::{mean, median};
use j2lambert::dynamics::{State, propagate};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::solve::{Method, Solution, SolveOptions, UnknownMethod, hl, solve_with_model};
use std::time::Instant;

struct Args {
    per_n: usize,
    revs: Vec<u32>,
    methods: Vec<Method>,
    seed: u64,
    schedule: hl::Schedule,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        per_n: 20,
        revs: vec![0, 2, 5, 10],
        methods: Method::ALL.to_vec(),
        seed: 2022,
        schedule: hl::Schedule::default(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or(format!("{flag} needs a value"))?;
        let num = |v: &str| v.parse::<f64>().map_err(|e| format!("{flag} {v}: {e}"));
        match flag.as_str() {
            "--per-n" => a.per_n = num(&value)? as usize,
            "--seed" => a.seed = num(&value)? as u64,
            "--revs" => {
                a.revs = value
                    .split(',')
                    .map(|s| s.trim().parse().map_err(|e| format!("--revs {s}: {e}")))
                    .collect::<Result<_, _>>()?
            }
            "--methods" => {
                a.methods = value
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|e: UnknownMethod| e.to_string())?
            }
            "--hl-initial" => a.schedule.initial = num(&value)?,
            "--hl-grow" => a.schedule.grow = num(&value)?,
            "--hl-first-shift" => a.schedule.first_shift = num(&value)?,
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    Ok(a)
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("solver_stats: {e}");
            std::process::exit(2);
        }
    };
    let body = Body::builtin("jupiter").expect("built-in body");
    let opts = SolveOptions::default();
    println!(
        "Jupiter, {} cases per N, seed {}, tol {} km; hl schedule {:?}",
        args.per_n, args.seed, opts.tol_km, args.schedule
    );
    println!(
        "{:>3} {:<6} {:>7} {:>5} {:>9} {:>9} {:>9} {:>10} {:>10} {:>10} {:>9} {:>10}",
        "N",
        "method",
        "conv",
        "other",
        "it(all)",
        "it(conv)",
        "props",
        "mean s",
        "median s",
        "prop s",
        "prop-eq",
        "max|dv0|"
    );
    let lib = ModelLibrary::builtin();
    let model = lib.get(&body.name).map(|e| &e.guess);
    for &n in &args.revs {
        let cases = cases::draw_many(args.seed, &body, n, args.per_n);
        let prop_s: Vec<f64> = cases
            .iter()
            .map(|c| {
                let s0 = State::new(c.leg.r0, c.v0_true);
                let reps = 5;
                let t = Instant::now();
                for _ in 0..reps {
                    std::hint::black_box(
                        propagate(&c.leg.body, &s0, c.leg.tof_s, &opts.propagation).unwrap(),
                    );
                }
                t.elapsed().as_secs_f64() / reps as f64
            })
            .collect();
        for &m in &args.methods {
            let sols: Vec<Solution> = cases
                .iter()
                .map(|c| match m {
                    Method::Hl => hl::solve_with(&c.leg, &opts, &args.schedule).unwrap(),
                    _ => solve_with_model(&c.leg, m, &opts, model).unwrap(),
                })
                .collect();
            let conv: Vec<(&Solution, f64)> = sols
                .iter()
                .zip(&cases)
                .filter(|(s, _)| s.converged)
                .map(|(s, c)| (s, (s.v0 - c.v0_true).norm()))
                .collect();
            let other = conv.iter().filter(|(_, d)| *d > 1e-6).count();
            let max_dv = conv
                .iter()
                .filter(|(_, d)| *d <= 1e-6)
                .map(|(_, d)| *d)
                .fold(0.0, f64::max);
            let f = |g: &dyn Fn(&Solution) -> f64| sols.iter().map(g).collect::<Vec<f64>>();
            let secs = f(&|s| s.seconds);
            let it_conv: Vec<f64> = conv.iter().map(|(s, _)| s.iterations as f64).collect();
            println!(
                "{:>3} {:<6} {:>3}/{:<3} {:>5} {:>9.1} {:>9.1} {:>9.1} {:>10.3e} {:>10.3e} {:>10.3e} {:>9.1} {:>10.2e}",
                n,
                m.to_string(),
                conv.len(),
                sols.len(),
                other,
                mean(&f(&|s| s.iterations as f64)),
                mean(&it_conv),
                mean(&f(&|s| (s.propagations + s.stm_propagations) as f64)),
                mean(&secs),
                median(&secs),
                mean(&prop_s),
                mean(&secs) / mean(&prop_s),
                max_dv
            );
            for (s, c) in sols.iter().zip(&cases) {
                if !s.converged || (s.v0 - c.v0_true).norm() > 1e-6 {
                    println!(
                        "      {} N={} {}: converged {} miss {:.3e} km, |v0 - true| {:.3e}, \
                         kepler miss {:.3e} km |vk-vt| {:.3e} cos_i {:.3e} tof/T {:.4}: {}",
                        m,
                        n,
                        s.branch,
                        s.converged,
                        s.miss_km,
                        (s.v0 - c.v0_true).norm(),
                        s.residual_history[0],
                        (c.v0_kepler - c.v0_true).norm(),
                        c.leg.r0.cross(&c.v0_true).normalize().z,
                        c.leg.tof_s / c.period_s,
                        s.message.as_deref().unwrap_or("-")
                    );
                }
            }
        }
    }
}
