//! The search behind scenarios/jovian-tour.toml: a Ganymede 3:2-style resonant return, then
//! Ganymede -> Callisto -> Ganymede -> Europa, with flybys at Ganymede, Callisto and Ganymede
//! and a last leg of 10+ revolutions. A grid over the epoch (days after 2031-01-01) and each
//! leg's time of flight, revolutions and branch, screened on Keplerian Lambert arcs with the
//! tool's flyby model (src/scenario/flyby.rs), keeping the `BEAM` cheapest chains after each
//! leg; the best chains are then solved with the tool itself (J2, `fast`, verified) and the
//! one with the smallest flyby dv among those with every leg converged and every flyby
//! feasible is printed as a scenario.
//!
//! `cargo run --release --example tour_search`

use j2lambert::Body;
use j2lambert::Vector3;
use j2lambert::kepler::{Branch, Direction, Transfer, solve_lambert_branch};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::scenario::flyby::{FlybyMoon, flyby};
use j2lambert::scenario::moons::{Moon, builtin_moons_at};
use j2lambert::scenario::time::Date;
use j2lambert::scenario::tour::{solve_tour, tour_total};
use j2lambert::scenario::{Loaded, Scenario};
use j2lambert::solve::{MAX_REVS, Method};
use std::sync::atomic::AtomicBool;

const DAY: f64 = 86_400.0;
const BASE: &str = "2031-01-01T00:00:00Z";
/// Chains kept after each leg.
const BEAM: usize = 40;

#[derive(Clone, Debug)]
struct Arc {
    tof_d: f64,
    revs: u32,
    branch: Branch,
    v0: Vector3<f64>,
    vf: Vector3<f64>,
}

#[derive(Clone, Debug)]
struct Chain {
    epoch_d: f64,
    /// (k, M) of the resonant first leg.
    res: (u32, u32),
    arcs: Vec<Arc>,
    /// Arrival epoch of the last arc, days after the epoch.
    t_d: f64,
    cost: f64,
}

fn fm(m: &Moon) -> FlybyMoon {
    FlybyMoon {
        name: m.name.clone(),
        gm_km3_s2: m.gm_km3_s2.unwrap(),
        mean_radius_km: m.mean_radius_km.unwrap(),
        min_altitude_km: m.min_flyby_altitude_km,
    }
}

/// Keplerian arcs from moon `a` at t0 to moon `b` over the tof grid (days) and revolutions.
fn arcs(
    mu: f64,
    a: &Moon,
    b: &Moon,
    t0: f64,
    tofs: &[f64],
    revs: std::ops::RangeInclusive<u32>,
) -> Vec<Arc> {
    let (r0, _) = a.state_at(t0 * DAY);
    let mut out = Vec::new();
    for &tof in tofs {
        let (rf, _) = b.state_at((t0 + tof) * DAY);
        for n in revs.clone() {
            for &br in j2lambert::solve::branches_for(n) {
                let t = Transfer::new(r0, rf, tof * DAY, n, br, Direction::Prograde);
                if let Ok(s) = solve_lambert_branch(mu, &t) {
                    // Arcs that dive below 1.5 Jupiter radii are no tour legs.
                    let h = r0.cross(&s.v0);
                    let e = (s.v0.cross(&h) / mu - r0 / r0.norm()).norm();
                    let p = h.norm_squared() / mu;
                    if p / (1.0 + e) < 1.5 * 71_492.0 {
                        continue;
                    }
                    out.push(Arc {
                        tof_d: tof,
                        revs: n,
                        branch: br,
                        v0: s.v0,
                        vf: s.vf,
                    });
                }
            }
        }
    }
    out
}

/// The flyby dv at moon `m` at epoch t (days) between arriving `vf` and departing `v0`, with
/// a penalty for an infeasible turn (its extra-turn impulse already counts).
fn fly(m: &Moon, t: f64, vf: &Vector3<f64>, v0: &Vector3<f64>) -> f64 {
    let (_, vm) = m.state_at(t * DAY);
    flyby(&fm(m), &(vf - vm), &(v0 - vm)).dv_km_s
}

fn grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|k| lo + k as f64 * step).collect()
}

fn keep(mut v: Vec<Chain>) -> Vec<Chain> {
    v.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    v.truncate(BEAM);
    v
}

fn scenario_text(c: &Chain) -> String {
    let epoch = Date::parse(BASE).unwrap().tdb_s + c.epoch_d * DAY;
    let date = j2lambert::scenario::time::utc_text(epoch);
    let names = [
        ("Ganymede", "Ganymede", "resonant return"),
        ("Ganymede", "Callisto", "out to Callisto"),
        ("Callisto", "Ganymede", "back to Ganymede"),
        ("Ganymede", "Europa", "down to Europa"),
    ];
    let mut s = format!(
        "name = \"Jovian tour: Ganymede {}:{} resonance, Callisto, Ganymede, Europa\"\nbody = \"jupiter\"\nepoch = \"{date}\"\n\n[solver]\nmethod = \"fast\"\ntolerance_km = 0.001\n",
        c.res.0, c.res.1
    );
    for (k, a) in c.arcs.iter().enumerate() {
        let (from, to, what) = names[k];
        let departure = if k == 0 {
            format!("{{ moon = \"{from}\" }}")
        } else {
            "\"previous\"".into()
        };
        let arrival = if k == 3 {
            format!("{{ moon = \"{to}\" }}")
        } else {
            format!("{{ flyby = \"{to}\" }}")
        };
        let title = if k == 0 {
            format!(
                "{from} {what}, {} Ganymede periods, {} revolutions",
                c.res.0, c.res.1
            )
        } else {
            format!("{from} to {to} ({what}), {} revolutions", a.revs)
        };
        s += &format!(
            "\n[[legs]]\nname = \"{title}\"\ndeparture = {departure}\narrival = {arrival}\ntof = \"{:.6} d\"\nrevs = {}\n",
            a.tof_d, a.revs
        );
        if a.revs > 0 {
            s += &format!("branch = \"{}\"\n", a.branch);
        }
    }
    s
}

fn main() {
    let body = Body::builtin("jupiter").unwrap();
    let mu = body.mu_km3_s2;
    let base = Date::parse(BASE).unwrap().tdb_s;
    let mut all: Vec<Chain> = Vec::new();
    for epoch_d in grid(0.0, 30.0, 1.0) {
        let moons = builtin_moons_at("jupiter", base + epoch_d * DAY);
        let m = |n: &str| moons.iter().find(|m| m.name == n).unwrap().clone();
        let (g, c, e) = (m("Ganymede"), m("Callisto"), m("Europa"));
        let pg = g.period_s() / DAY;
        for res in [(2u32, 1u32), (3, 2), (4, 3), (5, 4), (5, 3)] {
            // Leg 1: k Ganymede periods, M revolutions, the resonant (right) branch.
            let tof = res.0 as f64 * pg;
            let Some(a1) = arcs(mu, &g, &g, 0.0, &[tof], res.1..=res.1)
                .into_iter()
                .find(|a| a.branch == Branch::Right)
            else {
                continue;
            };
            let start = Chain {
                epoch_d,
                res,
                arcs: vec![a1],
                t_d: tof,
                cost: 0.0,
            };
            // Leg 2: Ganymede -> Callisto.
            let mut next = Vec::new();
            for a in arcs(mu, &g, &c, start.t_d, &grid(4.0, 30.0, 0.1), 0..=2) {
                let cost = fly(&g, start.t_d, &start.arcs[0].vf, &a.v0);
                let mut ch = start.clone();
                ch.t_d += a.tof_d;
                ch.cost += cost;
                ch.arcs.push(a);
                next.push(ch);
            }
            let beam2 = keep(next);
            // Leg 3: Callisto -> Ganymede.
            let mut next = Vec::new();
            for ch in &beam2 {
                for a in arcs(mu, &c, &g, ch.t_d, &grid(4.0, 30.0, 0.1), 0..=2) {
                    let cost = fly(&c, ch.t_d, &ch.arcs[1].vf, &a.v0);
                    let mut n = ch.clone();
                    n.t_d += a.tof_d;
                    n.cost += cost;
                    n.arcs.push(a);
                    next.push(n);
                }
            }
            let beam3 = keep(next);
            // Leg 4: Ganymede -> Europa, 10 revolutions or more.
            let mut next = Vec::new();
            for ch in &beam3 {
                for a in arcs(
                    mu,
                    &g,
                    &e,
                    ch.t_d,
                    &grid(30.0, 80.0, 0.1),
                    10..=MAX_REVS.min(14),
                ) {
                    let cost = fly(&g, ch.t_d, &ch.arcs[2].vf, &a.v0);
                    let mut n = ch.clone();
                    n.t_d += a.tof_d;
                    n.cost += cost;
                    n.arcs.push(a);
                    next.push(n);
                }
            }
            all.extend(keep(next).into_iter().take(3));
        }
    }
    all.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    println!(
        "{} chains screened; best Keplerian flyby dv: {:?}",
        all.len(),
        all.iter().take(5).map(|c| c.cost).collect::<Vec<_>>()
    );
    // J2: the best Keplerian chains, solved by the tool.
    let lib = ModelLibrary::builtin();
    let mut best: Option<(f64, String)> = None;
    for c in all.iter().take(30) {
        let text = scenario_text(c);
        let loaded: Loaded = Scenario::parse(&text, "search").unwrap();
        let Ok(plan) = loaded.plan() else { continue };
        if plan.issues().next().is_some() {
            continue;
        }
        let results = solve_tour(&plan, None, &lib, &AtomicBool::new(false), &mut |_| {});
        let t = tour_total(Method::Fast, &results);
        let ok = t.converged_legs == t.legs && t.infeasible_flybys == 0 && t.incomplete_flybys == 0;
        println!(
            "epoch +{:.0} d {}:{}: Kepler {:.3} km/s, J2 flybys {:.3} km/s, legs {}/{}, infeasible {}, {:.2} s",
            c.epoch_d,
            c.res.0,
            c.res.1,
            c.cost,
            t.dv_flybys_km_s,
            t.converged_legs,
            t.legs,
            t.infeasible_flybys,
            t.seconds
        );
        if ok && best.as_ref().is_none_or(|b| t.dv_flybys_km_s < b.0) {
            best = Some((t.dv_flybys_km_s, text));
        }
    }
    match best {
        Some((dv, text)) => println!("\n# best: flyby dv {dv:.4} km/s\n{text}"),
        None => println!("no chain with every leg converged and every flyby feasible"),
    }
}
