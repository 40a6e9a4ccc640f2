//! What decides the mean velocity error of the network guess: on `j2lambert validate`'s draw
//! (Jupiter, 1000 samples, seed 20221 unless given), the samples whose Keplerian guess is off by
//! more than `DEFAULT_MAX_DV_KM_S` carry most of both means. For each of them this prints
//! whether v_d is of the drawn orbit's own Keplerian family ([`drawn_family`]), the geometry,
//! both guesses' errors, and the other J2 solutions of the same leg (r0 -> rf in tof) that the
//! plane search ([`plane_starts`]) plus Newton (exact Jacobian) finds in every Keplerian family
//! (N, branch, sense), with their distance from v0 and from the network's guess.
//!
//! An other solution is a *twin* when the generator, fed [r0, v_alt], would have drawn a sample
//! with the same network inputs (the same v_d, hence the same drf) inside the model's sampling
//! box: then two samples with identical inputs carry targets |v_alt - v0| apart.
//!
//! `cargo run --release --example guess_ambiguity -- [count] [seed]`

use j2lambert::Body;
use j2lambert::Vector3;
use j2lambert::dynamics::{PropagationOptions, State};
use j2lambert::kepler::{Branch, Direction, elements_from_state};
use j2lambert::learn::dataset::DEFAULT_MAX_DV_KM_S;
use j2lambert::learn::igg::GuessModel;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::samples::{Sample, drawn_family, generate_range, sample_from_state};
use j2lambert::learn::validate::network_guess;
use j2lambert::solve::plane_search::plane_starts;
use j2lambert::solve::shooting::{Jacobian, Shooter, Stop};
use j2lambert::solve::{Leg, SolveOptions, branches_for};

/// Distinct J2 solutions of the sample's leg other than v0, with their family.
fn other_solutions(
    body: &Body,
    s: &Sample,
    opts: &SolveOptions,
) -> Vec<(Vector3<f64>, u32, Branch)> {
    let mut found: Vec<(Vector3<f64>, u32, Branch)> = Vec::new();
    let max_revs = (s.tof_s / s.period_s).floor() as u32 + 2;
    for direction in [Direction::Prograde, Direction::Retrograde] {
        for revs in 0..=max_revs {
            for &branch in branches_for(revs) {
                let mut leg = Leg::new(body.clone(), s.r0, s.rf, s.tof_s, revs, branch);
                leg.direction = direction;
                if leg.validate().is_err() {
                    continue;
                }
                for p in plane_starts(&mut Shooter::new(&leg, opts)) {
                    let mut sh = Shooter::new(&leg, opts);
                    if sh.newton(p.v0, Jacobian::VelocityPartials, 30) != Stop::Converged {
                        continue;
                    }
                    let v = sh.best().expect("a converged iterate").v0;
                    let new = |w: &Vector3<f64>| (w - v).norm() > 1e-5;
                    if new(&s.v0) && found.iter().all(|(w, _, _)| new(w)) {
                        found.push((v, revs, branch));
                    }
                }
            }
        }
    }
    found
}

/// Whether the generator, fed [r0, v], gives the same inputs as `s`, inside the model's box.
fn twin(body: &Body, model: &GuessModel, s: &Sample, v: &Vector3<f64>) -> bool {
    let Ok(el) = elements_from_state(body.mu_km3_s2, &s.r0, v) else {
        return false;
    };
    if el.e >= 1.0 || !model.in_training_range(&s.r0, v, s.tof_s) {
        return false;
    }
    let period = body.period_s(el.a_km);
    let prop = PropagationOptions::default();
    sample_from_state(body, &State::new(s.r0, *v), s.tof_s, period, &prop)
        .is_ok_and(|t| (t.v_d - s.v_d).norm() < 1e-9)
}

#[derive(Default)]
struct Class {
    count: usize,
    kepler_sum: f64,
    net_sum: f64,
    /// Guesses within 0.2 km/s of another J2 solution than v0.
    on_other: usize,
}

fn main() {
    let mut args = std::env::args().skip(1);
    let count: usize = args.next().map_or(1000, |s| s.parse().unwrap());
    let seed: u64 = args.next().map_or(20221, |s| s.parse().unwrap());
    let body = Body::builtin("jupiter").unwrap();
    let lib = ModelLibrary::builtin();
    let model = &lib.get("jupiter").unwrap().guess;
    let prop = PropagationOptions::default();
    let opts = SolveOptions::default();
    let samples = generate_range(&body, &model.ranges, seed, 0, count, &prop).unwrap();
    let (mut kepler_all, mut net_all) = (0.0, 0.0);
    let (mut mismatched, mut matched) = (Class::default(), Class::default());
    for (k, s) in samples.iter().enumerate() {
        let guess = network_guess(model, &model.body, s, &prop);
        let e = (s.v0 - guess).norm();
        kepler_all += s.dv0().norm();
        net_all += e;
        if s.dv0().norm() <= DEFAULT_MAX_DV_KM_S {
            continue;
        }
        let family = drawn_family(&body, s);
        let class = if family == Some((s.revs, s.branch)) {
            &mut matched
        } else {
            &mut mismatched
        };
        let others = other_solutions(&body, s, &opts);
        let nearest = others
            .iter()
            .map(|(v, revs, branch)| ((v - guess).norm(), v, revs, branch))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        class.count += 1;
        class.kepler_sum += s.dv0().norm();
        class.net_sum += e;
        if nearest.is_some_and(|n| n.0 < 0.2) {
            class.on_other += 1;
        }
        println!(
            "sample {k}: v_d N={} {:?}, drawn orbit {}; sin(transfer angle) {:.1e}, tof/T {:.2}; \
             kepler dv {:.3} km/s, network dv {:.3} km/s",
            s.revs,
            s.branch,
            family.map_or("unidentified".into(), |(n, b)| format!("N={n} {b:?}")),
            s.r0.normalize().cross(&s.rf.normalize()).norm(),
            s.tof_s / s.period_s,
            s.dv0().norm(),
            e
        );
        if let Some((d, v, revs, branch)) = nearest {
            println!(
                "    {} other J2 solutions; the nearest to the guess ({d:.3} km/s): N={revs} \
                 {branch:?}, {:.3} km/s from v0{}",
                others.len(),
                (v - s.v0).norm(),
                if twin(&body, model, s, v) {
                    ", a twin"
                } else {
                    ""
                }
            );
        }
    }
    let n = count as f64;
    println!(
        "means over {count}: kepler {:.2} m/s, network {:.2} m/s",
        1e3 * kepler_all / n,
        1e3 * net_all / n
    );
    for (name, c) in [
        ("v_d of another family", &mismatched),
        ("v_d of the drawn family", &matched),
    ] {
        println!(
            "  above the cut, {name}: {} samples carry {:.2} m/s of the kepler mean and {:.2} m/s \
             of the network's; {} guesses lie within 0.2 km/s of another J2 solution",
            c.count,
            1e3 * c.kepler_sum / n,
            1e3 * c.net_sum / n,
            c.on_other
        );
    }
}
