//! Which start is better: the network's guess, one virtual-target step from the Keplerian
//! miss (the Keplerian solution to rf + drf, drf = rf - r_J2(v_d)), or the two-body linear
//! correction (d r_f / d v0)^-1 drf? All three need the same one propagation of v_d.
//! Prints, per N, the median J2 miss (km) of the Keplerian solution and of each start, how
//! often the network beats the virtual-target step, and the mean times of one propagation and
//! one Lambert solve (µs). Cases: the bench's (seed 77), `per-N` of them (default 200).
//!
//! `cargo run --release --example start_quality -- [per-N]`

use j2lambert::Body;
use j2lambert::bench::{case_at, median};
use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::guess::corrected_start;
use std::time::Instant;

fn main() {
    let per: usize = std::env::args().nth(1).map_or(200, |s| s.parse().unwrap());
    let body = Body::builtin("jupiter").unwrap();
    let lib = ModelLibrary::builtin();
    let model = &lib.get("jupiter").unwrap().guess;
    let ranges = SampleRanges::default_for(&body.name);
    let popts = PropagationOptions::default();
    let miss = |leg: &j2lambert::solve::Leg, v: &j2lambert::Vector3<f64>| {
        propagate(&body, &State::new(leg.r0, *v), leg.tof_s, &popts)
            .map(|p| (p.state.r - leg.rf).norm())
            .unwrap_or(f64::INFINITY)
    };
    println!("  N  kepler_med   net_med   vt1_med     lin_med  net<vt1  t_prop_us t_kep_us");
    for revs in 0..=10u32 {
        let (mut mk, mut mn, mut mv, mut ml) = (vec![], vec![], vec![], vec![]);
        let mut net_better = 0;
        let (mut tp, mut tk) = (0.0, 0.0);
        for k in 0..per {
            let c = case_at(&body, &ranges, revs, 77, k);
            let leg = &c.leg;
            let t = Instant::now();
            let p = propagate(&body, &State::new(leg.r0, c.v0_kepler), leg.tof_s, &popts).unwrap();
            tp += t.elapsed().as_secs_f64();
            let dev = p.state.r - leg.rf;
            mk.push(dev.norm());
            let net = corrected_start(leg, model, c.v0_kepler, -dev).v0;
            let t = Instant::now();
            let vt1 = leg.lambert_to(&(leg.rf - dev)).map(|s| s.v0);
            tk += t.elapsed().as_secs_f64();
            let n = miss(leg, &net);
            let v = vt1.as_ref().map_or(f64::INFINITY, |v| miss(leg, v));
            // The two-body linear correction (d r_f / d v0)^-1 drf, the network's own input.
            let ctx = j2lambert::learn::features::GuessContext {
                r0: leg.r0,
                rf: leg.rf,
                v_d: c.v0_kepler,
                drf: -dev,
                tof_s: leg.tof_s,
            };
            let lin = c.v0_kepler + j2lambert::learn::features::linear_correction(&body, &ctx);
            let l = miss(leg, &lin);
            mn.push(n);
            mv.push(v);
            ml.push(l);
            if n < v {
                net_better += 1;
            }
        }
        println!(
            "{revs:>3} {:>11.3e} {:>9.3e} {:>9.3e} {:>11.3e} {:>8} {:>10.1} {:>8.2}",
            median(&mk),
            median(&mn),
            median(&mv),
            median(&ml),
            net_better,
            tp / per as f64 * 1e6,
            tk / per as f64 * 1e6
        );
    }
}
