//! Resonant returns to a moon (issue 15, item 4): k moon periods with M spacecraft turns, at
//! Ganymede and at Europa, solved by `fast`, converged above the surface on the requested
//! revolution count.

use j2lambert::Body;
use j2lambert::Vector3;
use j2lambert::kepler::{Branch, Direction};
use j2lambert::scenario::moons::{CircularOrbit, builtin_moons_at};
use j2lambert::solve::{Leg, Method, SolveOptions, Status, solve};

/// The ratios, moon periods : spacecraft turns.
const RATIOS: [(u32, u32); 6] = [(1, 1), (2, 1), (3, 2), (3, 1), (4, 3), (7, 6)];

fn leg(
    body: &Body,
    r0: Vector3<f64>,
    rf: Vector3<f64>,
    v_moon: Vector3<f64>,
    tof_s: f64,
    revs: u32,
    branch: Branch,
) -> Leg {
    Leg {
        normal: Some(r0.cross(&v_moon)),
        direction: Direction::Prograde,
        ..Leg::new(body.clone(), r0, rf, tof_s, revs, branch)
    }
}

/// Why `leg` is not converged above the surface on its own turns and direction, if it is not.
fn failure(leg: &Leg, what: &str) -> Option<String> {
    let s = match solve(leg, Method::Fast, &SolveOptions::default()) {
        Ok(s) => s,
        Err(e) => return Some(format!("{what}: {e}")),
    };
    let ok = s.status == Status::Converged
        && s.min_radius_km > leg.body.radius_km
        && s.reached
            .is_some_and(|f| f.revs == leg.revs && f.direction == Direction::Prograde);
    (!ok).then(|| {
        format!(
            "{what}: {} {:?}",
            s.status,
            s.reached.map(|f| f.to_string())
        )
    })
}

/// A moon on its circle comes back exactly: rf = r0 (zero chord), the full-turn family of
/// period tof / M; revs = M - 1 (the 360-degree convention: one whole turn plus revs).
#[test]
fn exact_returns_to_ganymede_and_europa_converge_on_the_requested_turns() {
    let body = Body::builtin("jupiter").unwrap();
    let moons = builtin_moons_at("jupiter", 0.0);
    let mut failed = Vec::new();
    for name in ["Ganymede", "Europa"] {
        let m = moons.iter().find(|m| m.name == name).unwrap();
        let (r, v) = m.state_at(0.0);
        let circle = CircularOrbit::through(&r, &v, m.orbit_radius_km(), m.period_s());
        let (r0, vm) = circle.state_at(0.0);
        for (k, turns) in RATIOS {
            let tof = k as f64 * circle.period_s;
            let (rf, _) = circle.state_at(tof);
            let revs = turns - 1;
            for &b in j2lambert::solve::branches_for(revs) {
                let l = leg(&body, r0, rf, vm, tof, revs, b);
                failed.extend(failure(&l, &format!("{name} {k}:{turns} {b}")));
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// On the mean elements the moon is ahead of r0 after k periods (apsidal and nodal drift):
/// an ordinary small-angle leg of M revolutions whose right branch is the resonant orbit.
#[test]
fn returns_to_moons_on_mean_elements_converge_on_the_right_branch() {
    let body = Body::builtin("jupiter").unwrap();
    let moons = builtin_moons_at("jupiter", 0.0);
    let mut failed = Vec::new();
    for name in ["Ganymede", "Europa"] {
        let m = moons.iter().find(|m| m.name == name).unwrap();
        let (r0, vm) = m.state_at(0.0);
        for (k, turns) in RATIOS {
            let tof = k as f64 * m.period_s();
            let (rf, _) = m.state_at(tof);
            let l = leg(&body, r0, rf, vm, tof, turns, Branch::Right);
            failed.extend(failure(&l, &format!("{name} {k}:{turns} on mean elements")));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}
