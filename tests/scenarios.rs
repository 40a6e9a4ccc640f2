//! Scenario files: every shipped scenario loads, plans and solves, every converged solution is
//! re-propagated to its target; saving round-trips and is atomic; bad input gets errors that
//! name the file position, leg and field, and never stops the other legs.

use j2lambert::reference;

use j2lambert::learn::library::ModelLibrary;
use j2lambert::scenario::moons::{MoonOrbit, builtin_moons};
use j2lambert::scenario::plan::Plan;
use j2lambert::scenario::shipped::{SHIPPED, origin};
use j2lambert::scenario::tour::{solve_tour, tour_total};
use j2lambert::scenario::{Endpoint, Issue, LegSpec, Scenario};
use j2lambert::solve::Method;
use std::sync::atomic::AtomicBool;

fn parse(text: &str) -> j2lambert::scenario::Loaded {
    Scenario::parse(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn plan_of(text: &str) -> Plan {
    parse(text)
        .scenario
        .plan()
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Solves every planned leg with sn (no network needed).
fn solve_sn(plan: &Plan) -> Vec<j2lambert::scenario::LegResult> {
    solve_tour(
        plan,
        Some(&[Method::Sn]),
        &ModelLibrary::default(),
        &AtomicBool::new(false),
        &mut |_| {},
    )
}

fn leg_issue(plan: &Plan, k: usize) -> &Issue {
    plan.legs[k]
        .as_ref()
        .expect_err("leg should have a problem")
}

/// Re-propagates a solution and returns its miss, km.
/// The miss of v0 by the independent reference integrator (`src/reference.rs`).
fn repropagate_miss(leg: &j2lambert::solve::Leg, v0: &j2lambert::Vector3<f64>) -> f64 {
    let b = &leg.body;
    let arc = reference::propagate_reference(
        b.mu_km3_s2,
        b.radius_km,
        b.j2,
        leg.r0.into(),
        (*v0).into(),
        leg.tof_s,
    );
    (j2lambert::Vector3::from(arc.r) - leg.rf).norm()
}

#[test]
fn every_shipped_scenario_loads_plans_and_solves_with_verified_solutions() {
    let library = ModelLibrary::builtin();
    for (stem, text) in SHIPPED {
        let loaded = Scenario::parse(text, &origin(stem)).unwrap_or_else(|e| panic!("{e}"));
        assert!(loaded.issues.is_empty(), "{stem}: {:?}", loaded.issues);
        let plan = loaded.scenario.plan().unwrap();
        let problems: Vec<String> = plan.issues().map(|i| i.to_string()).collect();
        assert!(problems.is_empty(), "{stem}: {problems:?}");
        let results = solve_tour(&plan, None, &library, &AtomicBool::new(false), &mut |_| {});
        assert_eq!(results.len(), plan.legs.len(), "{stem}");
        let mut verified = 0;
        for r in &results {
            for v in &r.variants {
                let Ok(sol) = &v.solution else { continue };
                if sol.converged {
                    let miss = repropagate_miss(&v.leg, &sol.v0);
                    assert!(miss < plan.options.tol_km, "{stem} {}: {miss} km", r.name);
                    verified += 1;
                }
            }
        }
        assert!(verified > 0, "{stem}: nothing converged");
        for r in &results {
            assert!(
                r.best().is_some(),
                "{stem} {}: no variant converged",
                r.name
            );
        }
    }
}

/// Issue 15's bars on the shipped tour: a resonant return (k Ganymede periods back to
/// Ganymede), a leg of 10+ revolutions, every leg converged above the surface, every flyby
/// feasible, the flybys' dv below 0.5 km/s, the whole tour solved in under 1 s (fast).
#[test]
fn the_jovian_tour_is_a_feasible_gravity_assist_tour_with_a_resonant_and_a_long_leg() {
    let plan = plan_of(SHIPPED[0].1);
    let legs: Vec<_> = plan.legs.iter().map(|l| l.as_ref().unwrap()).collect();
    let moons = builtin_moons("jupiter");
    let ganymede = moons.iter().find(|m| m.name == "Ganymede").unwrap();
    let first = &legs[0];
    assert_eq!(first.arrival_moon.as_deref(), Some("Ganymede"));
    let periods = first.tof_s / ganymede.period_s();
    assert!(
        (periods - periods.round()).abs() < 1e-6 && periods.round() >= 1.0,
        "{periods}"
    );
    assert!(legs.iter().any(|l| l.variants.iter().all(|v| v.revs >= 10)));
    let sc = parse(SHIPPED[0].1).scenario;
    let moons: Vec<String> = sc
        .legs
        .iter()
        .filter_map(|l| match &l.arrival {
            Endpoint::Moon(m) | Endpoint::Flyby { moon: m, .. } => Some(m.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(moons, ["Ganymede", "Callisto", "Ganymede", "Europa"]);
    let results = solve_tour(
        &plan,
        None,
        &ModelLibrary::builtin(),
        &AtomicBool::new(false),
        &mut |_| {},
    );
    let t = tour_total(Method::Fast, &results);
    assert_eq!(t.converged_legs, 4);
    assert_eq!(t.flybys.len(), 3);
    assert_eq!((t.infeasible_flybys, t.incomplete_flybys), (0, 0));
    assert!(t.dv_flybys_km_s < 0.5, "{}", t.dv_flybys_km_s);
    for r in &results {
        let s = r.best().unwrap().solution.as_ref().unwrap();
        assert!(
            s.converged && s.min_radius_km > plan.body.radius_km,
            "{}",
            r.name
        );
    }
    assert!(t.seconds < 1.0, "{} s", t.seconds);
}

#[test]
fn moon_endpoints_give_the_moon_state_and_the_delta_v_is_measured_against_it() {
    let text = r#"
name = "t"
body = "jupiter"
[[legs]]
name = "Ganymede to Europa"
departure = { moon = "Ganymede" }
arrival = { moon = "Europa" }
depart_epoch = "1 d"
tof = "2.8 d"
"#;
    let plan = plan_of(text);
    let p = plan.legs[0].as_ref().unwrap();
    let moons = builtin_moons("jupiter");
    let g = moons.iter().find(|m| m.name == "Ganymede").unwrap();
    let e = moons.iter().find(|m| m.name == "Europa").unwrap();
    let (rg, vg) = g.state_at(86400.0);
    let (re, ve) = e.state_at(86400.0 + 2.8 * 86400.0);
    assert!((p.r0 - rg).norm() < 1e-6 && (p.rf - re).norm() < 1e-6);
    let results = solve_sn(&plan);
    let v = &results[0].variants[0];
    let sol = v.solution.as_ref().unwrap();
    assert!(sol.converged);
    let dep = (sol.v0 - vg).norm();
    let arr = (ve - sol.vf).norm();
    assert!((v.dv_departure_km_s.unwrap() - dep).abs() < 1e-12);
    assert!((v.dv_arrival_km_s.unwrap() - arr).abs() < 1e-12);
    assert!((v.dv_total_km_s.unwrap() - dep - arr).abs() < 1e-12);
    let total = tour_total(Method::Sn, &results);
    assert_eq!(total.converged_legs, 1);
    assert!((total.dv_total_km_s - dep - arr).abs() < 1e-12);
}

#[test]
fn previous_chains_position_epoch_and_the_burn_at_a_cartesian_point() {
    let text = r#"
name = "t"
body = "jupiter"
[[legs]]
name = "a"
departure = { position = [1.0e6, 0.0, 0.0], velocity = [0.0, 11.0, 0.5] }
arrival = { position = [0.0, 1.2e6, 1.0e4] }
tof = "2 d"
[[legs]]
name = "b"
departure = "previous"
arrival = { moon = "Callisto" }
tof = "6 d"
"#;
    let plan = plan_of(text);
    let (a, b) = (
        plan.legs[0].as_ref().unwrap(),
        plan.legs[1].as_ref().unwrap(),
    );
    assert_eq!(b.r0, a.rf);
    assert_eq!(b.depart_epoch_s, 2.0 * 86400.0);
    assert!(b.departs_from_previous && b.departure_velocity.is_none());
    let results = solve_sn(&plan);
    let vf_a = results[0].best().unwrap().solution.as_ref().unwrap().vf;
    let vb = &results[1].variants[0];
    let v0_b = vb.solution.as_ref().unwrap().v0;
    // The first leg has no arrival orbit: its Δv is the departure burn only.
    assert_eq!(results[0].variants[0].dv_arrival_km_s, None);
    assert!((vb.dv_departure_km_s.unwrap() - (v0_b - vf_a).norm()).abs() < 1e-12);
}

#[test]
fn elements_given_as_a_e_or_rp_ra_and_true_or_mean_anomaly_agree() {
    let text = r#"
name = "t"
body = "earth"
[[legs]]
name = "a-e, nu"
departure = { a = 8000.0, e = 0.1, i = 30.0, raan = 40.0, argp = 50.0, nu = 0.0 }
arrival = { position = [0.0, 9000.0, 0.0] }
tof = "1 h"
[[legs]]
name = "rp-ra, m"
departure = { rp = 7200.0, ra = 8800.0, i = 30.0, raan = 40.0, argp = 50.0, m = 0.0 }
arrival = { position = [0.0, 9000.0, 0.0] }
tof = "1 h"
depart_epoch = 0
"#;
    let plan = plan_of(text);
    let (a, b) = (
        plan.legs[0].as_ref().unwrap(),
        plan.legs[1].as_ref().unwrap(),
    );
    assert!((a.r0 - b.r0).norm() < 1e-6, "{} {}", a.r0, b.r0);
    assert!((a.departure_velocity.unwrap() - b.departure_velocity.unwrap()).norm() < 1e-9);
    // At periapsis, r = a (1 - e).
    assert!((a.r0.norm() - 7200.0).abs() < 1e-6);
    // The normal defaults to the departure orbit's r x v.
    let n = a.variants[0].normal.unwrap().normalize();
    let h = a.r0.cross(&a.departure_velocity.unwrap()).normalize();
    assert!((n - h).norm() < 1e-12);
}

#[test]
fn load_save_load_gives_the_same_scenario() {
    for (stem, text) in SHIPPED {
        let a = parse(text).scenario;
        let saved = a.to_toml().unwrap();
        let b = Scenario::parse(&saved, "saved.toml")
            .unwrap_or_else(|e| panic!("{stem}: {e}\n{saved}"))
            .scenario;
        assert_eq!(a, b, "{stem}:\n{saved}");
    }
}

#[test]
fn rejected_legs_are_kept_verbatim_in_place_when_saving() {
    let text = r#"
name = "t"
body = "jupiter"
[[legs]]
name = "good"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
tof = "1.5 d"
[[legs]]
name = "bad"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
tfo = "1.5 d"
[[legs]]
name = "also good"
departure = { moon = "Europa" }
arrival = { moon = "Io" }
depart_epoch = "3 d"
tof = "1.5 d"
"#;
    let a = parse(text);
    assert_eq!(a.scenario.legs.len(), 2);
    assert_eq!(a.scenario.rejected.len(), 1);
    assert_eq!(a.scenario.rejected[0].index, 1);
    let saved = a.scenario.to_toml().unwrap();
    let b = parse(&saved);
    assert_eq!(a.scenario.legs, b.scenario.legs);
    assert_eq!(b.scenario.rejected.len(), 1);
    assert_eq!(a.scenario.rejected[0].raw, b.scenario.rejected[0].raw);
    assert_eq!(b.scenario.rejected[0].index, 1);
    let names: Vec<usize> = ["\"good\"", "\"bad\"", "\"also good\""]
        .iter()
        .map(|n| saved.find(&format!("name = {n}")).unwrap())
        .collect();
    assert!(names[0] < names[1] && names[1] < names[2], "{saved}");
}

#[test]
fn save_is_atomic_and_replaces_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tour.toml");
    std::fs::write(&path, "old content").unwrap();
    let sc = parse(SHIPPED[1].1).scenario;
    sc.save(&path).unwrap();
    let back = Scenario::load(&path).unwrap().scenario;
    assert_eq!(back, sc);
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
    // A save that cannot complete leaves the old file as it was.
    let missing = dir.path().join("no-such-dir").join("x.toml");
    assert!(sc.save(&missing).is_err());
    assert_eq!(Scenario::load(&path).unwrap().scenario, sc);
}

#[test]
fn parse_errors_name_the_line_column_leg_and_field_and_the_other_legs_load() {
    let text = r#"name = "t"
body = "jupiter"

[[legs]]
name = "typo"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
tfo = "1.5 d"

[[legs]]
name = "syntax"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
tof = 3.5 d

[[legs]]
name = "bad key in endpoint"
departure = { moon = "Io", colour = "red" }
arrival = { moon = "Europa" }
tof = "1 d"

[[legs]]
name = "fine"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
depart_epoch = 0
tof = "1.5 d"
"#;
    let loaded = parse(text);
    assert_eq!(loaded.scenario.legs.len(), 1);
    assert_eq!(loaded.scenario.legs[0].name, "fine");
    let msgs: Vec<String> = loaded.issues.iter().map(|i| i.to_string()).collect();
    assert_eq!(msgs.len(), 3, "{msgs:?}");
    assert!(
        msgs[0].starts_with("test.toml:8:1: leg 1 'typo': field tfo: unknown field `tfo`"),
        "{}",
        msgs[0]
    );
    assert!(
        msgs[1]
            .starts_with("test.toml:14:7: leg 2 'syntax': field tof: string values must be quoted"),
        "{}",
        msgs[1]
    );
    assert!(
        msgs[2].contains("leg 3 'bad key in endpoint': field departure.colour"),
        "{}",
        msgs[2]
    );
    assert!(msgs[2].starts_with("test.toml:18:"), "{}", msgs[2]);
    let plan = loaded.scenario.plan().unwrap();
    assert!(plan.legs[0].is_ok());
}

#[test]
fn top_level_errors_stop_the_load_with_their_position() {
    for (text, want) in [
        (
            "name = \"t\"\nbody = \"jupiter\"\ncolour = 1\n",
            "test.toml:3:1: field colour: unknown field",
        ),
        ("body = \"jupiter\"\n", "field name: missing field `name`"),
        ("name = \"t\"\nbody = \"jupiter\n", "test.toml:2:"),
        ("name = \"t\"\nbody = 3\n", "test.toml:2:8: field body:"),
    ] {
        let err = Scenario::parse(text, "test.toml").unwrap_err().to_string();
        assert!(err.contains(want), "{text:?}: {err}");
    }
    // Found when planning, placed in the file by the loaded scenario's spans.
    let loaded = parse("name = \"t\"\nbody = \"pluto\"\n");
    let err = loaded.plan().unwrap_err().to_string();
    assert!(
        err.starts_with("test.toml:2:8: field body: unknown body 'pluto'; known bodies: jupiter"),
        "{err}"
    );
    // The scenario alone (as edited) has no file to point into.
    let err = loaded.scenario.plan().unwrap_err().to_string();
    assert!(err.starts_with("field body: unknown body 'pluto'"), "{err}");
    let loaded =
        parse("name = \"t\"\nbody = { name = \"x\", mu = -1.0, radius = 10.0, j2 = 0.0 }\n");
    let err = loaded.plan().unwrap_err().to_string();
    assert!(
        err.starts_with("test.toml:2:27: field body.mu: body 'x': mu must be finite and positive"),
        "{err}"
    );
}

#[test]
fn physical_errors_name_the_leg_and_field_and_spare_the_other_legs() {
    let text = r#"
name = "t"
body = "jupiter"
[[legs]]
name = "no such moon"
departure = { moon = "Titan" }
arrival = { moon = "Europa" }
tof = "1 d"
[[legs]]
name = "inside"
departure = { position = [1000.0, 0.0, 0.0] }
arrival = { moon = "Europa" }
tof = "1 d"
[[legs]]
name = "negative tof"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
depart_epoch = 0
tof = -5
[[legs]]
name = "too many revs"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
depart_epoch = 0
tof = "1 d"
revs = 3
[[legs]]
name = "previous of a bad leg"
departure = "previous"
arrival = { moon = "Io" }
tof = "1 d"
[[legs]]
name = "ok"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
depart_epoch = 0
tof = "1.5 d"
[[legs]]
name = "previous arrival"
departure = { moon = "Io" }
arrival = "previous"
tof = "1.5 d"
"#;
    let plan = plan_of(text);
    let i = leg_issue(&plan, 0);
    assert_eq!(i.field, "departure.moon");
    assert!(
        i.message
            .contains("no moon 'Titan'; its moons: Io, Europa, Ganymede, Callisto")
    );
    let i = leg_issue(&plan, 1);
    assert_eq!(i.field, "departure.position");
    assert!(i.message.contains("inside jupiter"), "{}", i.message);
    let i = leg_issue(&plan, 2);
    assert_eq!(i.field, "tof");
    assert!(i.message.contains("-5"));
    let i = leg_issue(&plan, 3);
    assert_eq!(i.field, "revs");
    assert!(
        i.message.contains("no 3-revolution transfer fits"),
        "{}",
        i.message
    );
    assert!(
        i.message
            .contains("minimum time of flight for 3 revolutions")
    );
    let i = leg_issue(&plan, 4);
    assert_eq!(i.field, "departure");
    assert!(
        i.message.contains("previous leg (leg 4) has a problem"),
        "{}",
        i.message
    );
    assert!(plan.legs[5].is_ok());
    assert_eq!(leg_issue(&plan, 6).field, "arrival");
    assert!(
        leg_issue(&plan, 0)
            .to_string()
            .starts_with("leg 1 'no such moon': field departure.moon")
    );
    // The good leg still solves.
    let results = solve_sn(&plan);
    assert_eq!(results.len(), 1);
    assert!(results[0].best().is_some());
}

#[test]
fn revs_all_lists_the_feasible_counts_and_the_infeasible_ones_with_their_minimum_tof() {
    let plan = plan_of(
        r#"
name = "t"
body = "jupiter"
[[legs]]
name = "Io to Callisto, every revolution count"
departure = { moon = "Io" }
arrival = { moon = "Callisto" }
tof = "40 d"
revs = "all"
max_revs = 10
"#,
    );
    let leg = plan.legs[0].as_ref().unwrap();
    let ns: Vec<u32> = leg.variants.iter().map(|v| v.revs).collect();
    assert_eq!(ns[0], 0);
    assert!(ns.windows(2).all(|w| w[0] <= w[1]));
    let last = *ns.last().unwrap();
    for (n, min_tof) in &leg.infeasible {
        assert!(*n > last && *min_tof > leg.tof_s);
    }
    assert_eq!(last as usize + 1 + leg.infeasible.len(), 11);
}

#[test]
fn moon_overrides_and_additions_apply() {
    let text = r#"
name = "t"
body = "saturn"
[[moons]]
name = "Rhea"
phase_deg = 150.0
[[moons]]
name = "Dione"
radius_km = 377396.0
period = "2.736915 d"
[[legs]]
name = "Rhea to Dione"
departure = { moon = "Rhea" }
arrival = { moon = "Dione" }
tof = "2 d"
"#;
    let sc = parse(text).scenario;
    let body = sc.resolve_body().unwrap();
    let moons = sc.resolve_moons(&body).unwrap();
    let rhea = moons.iter().find(|m| m.name == "Rhea").unwrap();
    let MoonOrbit::Circular(c) = &rhea.orbit else {
        panic!("Rhea is on the circular model")
    };
    assert!((c.phase_rad - 150f64.to_radians()).abs() < 1e-15);
    assert!(moons.iter().any(|m| m.name == "Dione"));
    assert!(sc.plan().unwrap().legs[0].is_ok());
    let bad = text.replace("radius_km = 377396.0\n", "");
    let err = parse(&bad).scenario.plan().unwrap_err();
    assert!(err.message.contains("needs radius_km and period"), "{err}");
}

#[test]
fn edited_legs_are_planned_like_loaded_ones() {
    let mut sc = parse(SHIPPED[0].1).scenario;
    let body = sc.resolve_body().unwrap();
    let mut leg = LegSpec::example("new", &body);
    leg.set_field("depart_epoch", "0").unwrap();
    sc.legs.push(leg);
    let plan = sc.plan().unwrap();
    assert!(plan.legs.last().unwrap().is_ok(), "{:?}", plan.legs.last());
    sc.legs
        .last_mut()
        .unwrap()
        .set_field("tof", "-3 h")
        .unwrap();
    let plan = sc.plan().unwrap();
    assert_eq!(plan.legs.last().unwrap().as_ref().unwrap_err().field, "tof");
}

#[test]
fn saved_text_keeps_endpoints_inline_and_units_as_written() {
    let saved = parse(SHIPPED[0].1).scenario.to_toml().unwrap();
    assert!(
        saved.contains("departure = { moon = \"Ganymede\" }"),
        "{saved}"
    );
    assert!(saved.contains("departure = \"previous\""), "{saved}");
    assert!(saved.contains("tof = \"29.5 d\""), "{saved}");
    assert!(
        saved.contains("arrival = { flyby = \"Callisto\" }"),
        "{saved}"
    );
    assert!(saved.contains("branch = \"right\""), "{saved}");
    assert!(saved.contains("[solver]\nmethod = \"fast\""), "{saved}");
}

#[test]
fn the_readme_example_scenario_is_valid() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let section = readme
        .split("## Scenario files")
        .nth(1)
        .expect("README section");
    let block = section
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a toml block");
    let loaded = parse(block);
    assert!(loaded.issues.is_empty(), "{:?}", loaded.issues);
    assert_eq!(loaded.scenario.legs.len(), 4);
    let plan = loaded.scenario.plan().unwrap();
    let problems: Vec<String> = plan.issues().map(|i| i.to_string()).collect();
    assert!(problems.is_empty(), "{problems:?}");
}

/// A Jovian scenario with a date epoch and two flybys; `extra` replaces nothing when empty.
const FLYBY_TOUR: &str = include_str!("data/flyby-tour.toml");

#[test]
fn a_flyby_tour_adds_first_departure_flybys_and_final_arrival() {
    use j2lambert::scenario::flyby::flyby;
    let plan = plan_of(FLYBY_TOUR);
    let legs: Vec<_> = plan.legs.iter().map(|l| l.as_ref().unwrap()).collect();
    // Dates: the epoch, 6 d and 13 d later, and the last leg's arrival date.
    assert_eq!(legs[1].depart_epoch_s, 6.0 * 86_400.0);
    // 15.5 d of UTC, plus what TDB - TT's periodic term moves in that time (~1e-4 s).
    assert!((legs[2].arrive_epoch_s - 15.5 * 86_400.0).abs() < 1e-3);
    assert!(legs[1].departs_by_flyby && legs[2].departs_by_flyby && !legs[0].departs_by_flyby);
    let site = legs[1].arrival_flyby.as_ref().unwrap();
    assert_eq!(site.moon.min_altitude_km, 200.0);
    assert_eq!(site.moon.gm_km3_s2, 9_887.820);
    let results = solve_sn(&plan);
    let total = tour_total(Method::Sn, &results);
    assert_eq!(total.converged_legs, 3);
    assert_eq!(total.flybys.len(), 2);
    // Each term recomputed from the chosen variants.
    let pick = |k: usize| {
        let v = &results[k].variants[total.chosen[k].unwrap()];
        v.solution.as_ref().unwrap()
    };
    let (_, vg) = plan
        .moons
        .iter()
        .find(|m| m.name == "Ganymede")
        .unwrap()
        .state_at(0.0);
    assert!((total.dv_first_departure_km_s.unwrap() - (pick(0).v0 - vg).norm()).abs() < 1e-12);
    let f = flyby(
        &site.moon,
        &(pick(1).vf - site.moon_velocity),
        &(pick(2).v0 - site.moon_velocity),
    );
    assert_eq!(total.flybys[1].flyby, f);
    let sum: f64 = total.flybys.iter().map(|f| f.flyby.dv_km_s).sum();
    assert!((total.dv_flybys_km_s - sum).abs() < 1e-12);
    assert_eq!(total.dv_stops_km_s, 0.0);
    let expected =
        total.dv_first_departure_km_s.unwrap() + sum + total.dv_final_arrival_km_s.unwrap();
    assert!((total.dv_total_km_s - expected).abs() < 1e-12);
    // No burn of their own at the flyby ends.
    assert!(
        results[1]
            .variants
            .iter()
            .all(|v| v.dv_total_km_s.is_none())
    );
    assert_eq!(
        results[1].best().map(|b| b as *const _),
        Some(&results[1].variants[total.chosen[1].unwrap()] as *const _)
    );
}

#[test]
fn bad_flybys_and_dates_are_named_errors_and_the_other_legs_plan() {
    // A moon Jupiter does not have.
    let plan = plan_of(&FLYBY_TOUR.replace("{ flyby = \"Callisto\" }", "{ flyby = \"Titan\" }"));
    let i = leg_issue(&plan, 0);
    assert_eq!(i.field, "arrival.flyby");
    assert!(i.message.contains("has no moon 'Titan'"), "{i}");
    // A negative minimum altitude.
    let plan = plan_of(&FLYBY_TOUR.replace("min_altitude_km = 200", "min_altitude_km = -5"));
    let i = leg_issue(&plan, 1);
    assert_eq!(i.field, "arrival.min_altitude_km");
    assert!(i.message.contains(">= 0 km"), "{i}");
    assert!(plan.legs[0].is_ok());
    // Epochs that do not meet at a flyby, located in the file.
    let text = FLYBY_TOUR.replace(
        "departure = { flyby = \"Ganymede\" }",
        "departure = { flyby = \"Ganymede\" }\ndepart_epoch = \"13.5 d\"",
    );
    let loaded = parse(&text);
    let plan = loaded.plan().unwrap();
    let i = leg_issue(&plan, 2);
    assert_eq!(i.field, "depart_epoch");
    assert!(i.message.contains("joins two legs at one epoch"), "{i}");
    assert!(i.to_string().starts_with("test.toml:"), "{i}");
    assert!(plan.legs[0].is_ok() && plan.legs[1].is_ok());
    // A flyby departure after a leg that does not end with that flyby.
    let plan = plan_of(&FLYBY_TOUR.replace(
        "{ flyby = \"Ganymede\", min_altitude_km = 200 }",
        "{ moon = \"Ganymede\" }",
    ));
    assert_eq!(leg_issue(&plan, 2).field, "departure.flyby");
    // A date that does not parse: the leg is rejected with its line, the others load.
    let loaded = parse(&FLYBY_TOUR.replace("2031-07-20T00:00:00Z", "2031-07-32T00:00:00Z"));
    assert_eq!(loaded.issues.len(), 1);
    let i = &loaded.issues[0];
    assert!(i.message.contains("not a calendar date"), "{i}");
    assert!(i.to_string().contains("leg 3"), "{i}");
    assert_eq!(loaded.scenario.legs.len(), 2);
    // A bad scenario epoch stops the load with its position.
    let e = Scenario::parse(
        &FLYBY_TOUR.replace("2031-07-04T12:00:00Z", "July 4th"),
        "t.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("t.toml:3:") && e.contains("not an ISO 8601 UTC date"),
        "{e}"
    );
}

#[test]
fn an_epoch_far_from_the_mean_elements_epoch_is_a_warning() {
    let text = FLYBY_TOUR
        .replace("2031-07-04T12:00:00Z", "2150-01-01T00:00:00Z")
        .replace("arrive_epoch = \"2031-07-20T00:00:00Z\"", "tof = \"2.5 d\"");
    let plan = plan_of(&text);
    assert_eq!(plan.issues().count(), 0);
    let w: Vec<String> = plan.warnings().map(|w| w.to_string()).collect();
    assert!(!w.is_empty());
    assert!(
        w[0].contains("years from its mean elements' epoch"),
        "{w:?}"
    );
}

#[test]
fn dates_and_flybys_survive_save_and_load() {
    let loaded = parse(FLYBY_TOUR);
    let text = loaded.scenario.to_toml().unwrap();
    assert!(text.contains("epoch = \"2031-07-04T12:00:00Z\""), "{text}");
    assert!(text.contains("flyby = \"Ganymede\""), "{text}");
    let again = parse(&text);
    assert_eq!(again.scenario, loaded.scenario);
    assert_eq!(
        again.scenario.plan().unwrap(),
        loaded.scenario.plan().unwrap()
    );
}
