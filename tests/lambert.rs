//! Izzo Lambert solver: published test vectors, randomized round trips through the Kepler
//! propagator, Battin's identity, degenerate geometry and input errors.

use j2lambert::Vector3;
use j2lambert::kepler::{
    Branch, Direction, Elements, LambertError, LambertSolution, Transfer, from_rp_ra, min_tof_s,
    propagate_kepler, solve_lambert, solve_lambert_branch, state_from_elements,
};
use j2lambert::rng::Rng;
use std::f64::consts::{PI, TAU};

const MU_EARTH: f64 = 398600.4418;
const MU_JUPITER: f64 = 1.26686534e8;
const R_JUPITER: f64 = 71492.0;

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

/// Asserts each component equals the published value to within `tol` (km/s).
fn assert_close(what: &str, got: &Vector3<f64>, published: [f64; 3], tol: f64) {
    for k in 0..3 {
        assert!(
            (got[k] - published[k]).abs() <= tol,
            "{what}[{k}]: got {:.10}, published {} (tol {tol:e}); full {got:?}",
            got[k],
            published[k]
        );
    }
}

fn single(
    mu: f64,
    r0: Vector3<f64>,
    rf: Vector3<f64>,
    tof: f64,
    dir: Direction,
) -> LambertSolution {
    let set = solve_lambert(mu, &r0, &rf, tof, 0, dir, None).unwrap();
    assert_eq!(set.solutions.len(), 1);
    assert!(set.infeasible.is_empty());
    set.solutions[0]
}

#[test]
fn vallado_5_7() {
    let s = single(
        MU_EARTH,
        v(15945.34, 0.0, 0.0),
        v(12214.83899, 10249.46731, 0.0),
        76.0 * 60.0,
        Direction::Prograde,
    );
    assert_close("v1", &s.v0, [2.058913, 2.915965, 0.0], 1e-6);
    assert_close("v2", &s.vf, [-3.451565, 0.910315, 0.0], 1e-6);
}

#[test]
fn curtis_5_2() {
    let s = single(
        MU_EARTH,
        v(5000.0, 10000.0, 2100.0),
        v(-14600.0, 2500.0, 7000.0),
        3600.0,
        Direction::Prograde,
    );
    assert_close("v1", &s.v0, [-5.9925, 1.9254, 3.2456], 1e-4);
    assert_close("v2", &s.vf, [-3.3125, -4.1966, -0.38529], 1e-4);
}

#[test]
fn gmat_hyperbolic_both_directions() {
    let r1 = v(7100.0, 200.0, 1300.0);
    let s = single(
        MU_EARTH,
        r1,
        v(-38113.5870, 67274.1946, 29309.5799),
        12000.0,
        Direction::Prograde,
    );
    assert!(s.x > 1.0, "hyperbolic: x = {}", s.x);
    // The published prograde r2 is not the Keplerian image of the published v1 (propagating
    // [0, 10.35, 5.5] for 12000 s misses it by ~60 km: GMAT's force model), so this case holds
    // only to lamberthub's loose level; the retrograde case is exact to the digits.
    let (rp, _) = propagate_kepler(MU_EARTH, &r1, &v(0.0, 10.35, 5.5), 12000.0).unwrap();
    assert!((rp - v(-38113.5870, 67274.1946, 29309.5799)).norm() > 10.0);
    assert_close("v1 pro", &s.v0, [0.0, 10.35, 5.5], 5e-3);
    assert_close("v2 pro", &s.vf, [-3.6379, 4.4932, 1.7735], 5e-4);
    let s = single(
        MU_EARTH,
        r1,
        v(-47332.7499, -54840.2027, -37100.17067),
        12000.0,
        Direction::Retrograde,
    );
    assert!(s.x > 1.0);
    assert_close("v1 retro", &s.v0, [0.0, -10.35, -5.5], 1e-6);
    assert_close("v2 retro", &s.vf, [-4.3016, -3.4314, -2.5467], 1e-4);
}

#[test]
fn der_i_both_directions() {
    let r1 = v(2249.171260, 1898.007100, 5639.599193);
    let r2 = v(1744.495443, -4601.556054, 4043.864391);
    let s = single(MU_EARTH, r1, r2, 1618.50, Direction::Prograde);
    assert_close(
        "v1 pro",
        &s.v0,
        [-2.09572809, 3.92602196, -4.94516810],
        1e-8,
    );
    assert_close("v2 pro", &s.vf, [2.46309613, 0.84490197, 6.10890863], 1e-8);
    let s = single(MU_EARTH, r1, r2, 1618.50, Direction::Retrograde);
    assert_close(
        "v1 retro",
        &s.v0,
        [1.94312182, -4.35300015, 4.54630439],
        1e-8,
    );
    assert_close(
        "v2 retro",
        &s.vf,
        [-2.38885563, -1.42519647, -5.95772225],
        1e-8,
    );
}

const DER2_R1: [f64; 3] = [22592.145603, -1599.915239, -19783.950506];
const DER2_R2: [f64; 3] = [1922.067697, 4054.157051, -8925.727465];

#[test]
fn der_ii_multi_revolution_both_directions() {
    let r1 = Vector3::from(DER2_R1);
    let r2 = Vector3::from(DER2_R2);
    type Case = (u32, Branch, [f64; 3], [f64; 3]);
    let pro: [Case; 3] = [
        (
            0,
            Branch::Single,
            [2.000652697, 0.387688615, -2.666947760],
            [-3.79246619, -1.77707641, 6.856814395],
        ),
        (
            1,
            Branch::Left,
            [0.50335770, 0.61869408, -1.57176904],
            [-4.18334626, -1.13262727, 6.13307091],
        ),
        (
            1,
            Branch::Right,
            [-2.45759553, 1.16945801, 0.43161258],
            [-5.53841370, 0.01822220, 5.49641054],
        ),
    ];
    let retro: [Case; 3] = [
        (
            0,
            Branch::Single,
            [2.96616042, -1.27577231, -0.75545632],
            [5.8437455, -0.20047673, -5.48615883],
        ),
        (
            1,
            Branch::Left,
            [1.33645655, -0.94654565, 0.30211211],
            [4.93628678, 0.39863416, -5.61593092],
        ),
        (
            1,
            Branch::Right,
            [-1.38861608, -0.47836611, 2.21280154],
            [3.92901545, 1.50871943, -6.52926969],
        ),
    ];
    for (dir, cases) in [(Direction::Prograde, pro), (Direction::Retrograde, retro)] {
        let set = solve_lambert(MU_EARTH, &r1, &r2, 36000.0, 1, dir, None).unwrap();
        assert_eq!(set.solutions.len(), 3, "{dir}");
        assert!(set.infeasible.is_empty());
        for (k, (revs, branch, v1, v2)) in cases.iter().enumerate() {
            let s = &set.solutions[k];
            assert_eq!((s.revs, s.branch), (*revs, *branch), "ordering");
            let what = format!("{dir} {revs} {branch}");
            assert_close(&format!("{what} v1"), &s.v0, *v1, 1e-8);
            // Two published v2 are off: the 1-rev prograde right one by 6.5e-7 from the Keplerian
            // image of Der's own v1 (checked below), and the 0-rev retrograde x-component
            // 5.8437455 has lost a digit (ours 5.84375455, whose rounding it resembles). Every
            // other published component holds to 1e-8.
            let tol2 = match (dir, *revs, *branch) {
                (Direction::Prograde, 1, Branch::Right) => 1e-6,
                (Direction::Retrograde, 0, _) => 1e-5,
                _ => 1e-8,
            };
            assert_close(&format!("{what} v2"), &s.vf, *v2, tol2);
            if *revs == 0 && dir == Direction::Retrograde {
                assert!((s.vf.x - 5.84375455).abs() < 5e-9);
                assert_close(&what, &s.vf, [s.vf.x, -0.20047673, -5.48615883], 1e-8);
            }
            let (_, vp) = propagate_kepler(MU_EARTH, &r1, &Vector3::from(*v1), 36000.0).unwrap();
            // Our vf is the Keplerian image of the published v1 (to its 1e-8 rounding, amplified
            // by one revolution).
            assert!(
                (vp - s.vf).norm() < 4e-7,
                "{what}: published v1 arrives with {vp:?}"
            );
            // The single-branch entry point gives the same answer.
            let b = solve_lambert_branch(
                MU_EARTH,
                &Transfer::new(r1, r2, 36000.0, *revs, *branch, dir),
            )
            .unwrap();
            assert!((b.v0 - s.v0).norm() <= 1e-12 * s.v0.norm());
        }
        // Left is the smaller semi-major axis (vis-viva at r1).
        let a = |s: &LambertSolution| 1.0 / (2.0 / r1.norm() - s.v0.norm_squared() / MU_EARTH);
        assert!(a(&set.solutions[1]) < a(&set.solutions[2]));
    }
}

#[test]
fn der_ii_five_hours_has_no_one_rev_solution() {
    let r1 = Vector3::from(DER2_R1);
    let r2 = Vector3::from(DER2_R2);
    let tof = 5.0 * 3600.0;
    for dir in [Direction::Prograde, Direction::Retrograde] {
        let set = solve_lambert(MU_EARTH, &r1, &r2, tof, 3, dir, None).unwrap();
        assert_eq!(set.solutions.len(), 1, "only the 0-rev solution");
        let revs: Vec<u32> = set.infeasible.iter().map(|i| i.revs).collect();
        assert_eq!(revs, [1, 2, 3]);
        let m1 = set.infeasible[0].min_tof_s;
        assert!(m1 > tof && m1 < 36000.0, "min tof {m1}");
        assert!(set.infeasible[1].min_tof_s > m1 && set.infeasible[2].min_tof_s > 0.0);
        let direct = min_tof_s(MU_EARTH, &r1, &r2, 1, dir, None).unwrap();
        assert_eq!(direct, m1);
        let e = solve_lambert_branch(MU_EARTH, &Transfer::new(r1, r2, tof, 1, Branch::Left, dir))
            .unwrap_err();
        assert_eq!(
            e,
            LambertError::Infeasible {
                revs: 1,
                min_tof_s: m1
            }
        );
        assert!(e.to_string().contains("1-revolution"), "{e}");
        // Just above the minimum both branches exist and meet near the minimum-time x.
        let above = m1 * (1.0 + 1e-9);
        let l = solve_lambert_branch(
            MU_EARTH,
            &Transfer::new(r1, r2, above, 1, Branch::Left, dir),
        )
        .unwrap();
        let r = solve_lambert_branch(
            MU_EARTH,
            &Transfer::new(r1, r2, above, 1, Branch::Right, dir),
        )
        .unwrap();
        assert!(l.x <= r.x && (r.x - l.x) < 1e-3, "{} {}", l.x, r.x);
        for s in [l, r] {
            let (rp, _) = propagate_kepler(MU_EARTH, &r1, &s.v0, above).unwrap();
            assert!((rp - r2).norm() <= 1e-9 * r2.norm());
        }
        let below = m1 * (1.0 - 1e-9);
        assert!(matches!(
            solve_lambert_branch(
                MU_EARTH,
                &Transfer::new(r1, r2, below, 1, Branch::Right, dir)
            ),
            Err(LambertError::Infeasible { revs: 1, .. })
        ));
    }
}

#[test]
fn kep3_unit_mu_clockwise() {
    let s = single(
        1.0,
        v(1.0, 0.0, 0.0),
        v(0.0, 1.0, 0.0),
        1.5 * PI,
        Direction::Retrograde,
    );
    assert!((s.v0 - v(0.0, -1.0, 0.0)).norm() < 1e-13, "{:?}", s.v0);
    assert!((s.vf - v(1.0, 0.0, 0.0)).norm() < 1e-13, "{:?}", s.vf);
}

/// A random elliptic orbit with periapsis and apoapsis between 5 and 30 Jupiter radii.
fn random_orbit(rng: &mut Rng) -> (Vector3<f64>, Vector3<f64>, f64) {
    let rp = rng.range(5.0, 30.0) * R_JUPITER;
    let ra = rng.range(rp, 30.0 * R_JUPITER);
    let (a, e) = from_rp_ra(rp, ra);
    let el = Elements {
        a_km: a,
        e,
        i_rad: rng.range(0.0, PI),
        raan_rad: rng.range(0.0, TAU),
        argp_rad: rng.range(0.0, TAU),
        nu_rad: rng.range(0.0, TAU),
    };
    let (r, v) = state_from_elements(MU_JUPITER, &el).unwrap();
    (r, v, TAU * (a.powi(3) / MU_JUPITER).sqrt())
}

fn rel(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// 1000 random problems per N = 0..=10 around Jupiter: the drawn orbit flies N complete
/// revolutions plus a fraction, so N is feasible. Every returned solution (all branches of all
/// revolution counts up to N) must reach rf when propagated with the Kepler propagator, within
/// 1e-9 relative to |rf| (|rf| <= 2.1e6 km, so about 2 m), and arrive with the returned vf
/// (1e-8 relative); one of the N-revolution solutions must be the drawn orbit.
#[test]
fn random_round_trips_up_to_ten_revolutions() {
    let mut rng = Rng::new(20150101);
    let mut worst_pos = 0.0_f64;
    let mut worst_vel = 0.0_f64;
    let mut worst_match = 0.0_f64;
    for n in 0..=10u32 {
        for _ in 0..1000 {
            let (r0, v0, period) = random_orbit(&mut rng);
            let tof = (n as f64 + rng.range(0.002, 0.998)) * period;
            let (rf, _) = propagate_kepler(MU_JUPITER, &r0, &v0, tof).unwrap();
            let dir = if r0.cross(&v0).z >= 0.0 {
                Direction::Prograde
            } else {
                Direction::Retrograde
            };
            let set = solve_lambert(MU_JUPITER, &r0, &rf, tof, n, dir, None).unwrap();
            assert!(set.infeasible.is_empty(), "N {n} must be feasible");
            assert_eq!(set.solutions.len() as u32, 2 * n + 1);
            let mut best = f64::INFINITY;
            for s in &set.solutions {
                let (rp, vp) = propagate_kepler(MU_JUPITER, &r0, &s.v0, tof).unwrap();
                let (ep, ev) = (rel(&rp, &rf), rel(&vp, &s.vf));
                assert!(
                    ep <= 1e-9 && ev <= 1e-8,
                    "N {n} {} {}: position miss {ep:e}, velocity miss {ev:e}",
                    s.revs,
                    s.branch
                );
                worst_pos = worst_pos.max(ep);
                worst_vel = worst_vel.max(ev);
                let h = r0.cross(&s.v0).z;
                assert!(if dir == Direction::Prograde {
                    h > 0.0
                } else {
                    h < 0.0
                });
                if s.revs == n {
                    best = best.min(rel(&s.v0, &v0));
                }
            }
            assert!(
                best <= 1e-7,
                "N {n}: drawn orbit not found (closest {best:e})"
            );
            worst_match = worst_match.max(best);
        }
    }
    eprintln!(
        "worst position miss {worst_pos:e}, velocity miss {worst_vel:e}, orbit match {worst_match:e}"
    );
}

/// kep3's property test: Battin's identity
/// (v1 x r1) . (v1 x (r2 - r1)) + mu r2 . (r2/|r2| - r1/|r1|) = 0 on random problems with
/// mu = 1, random times of flight (hyperbolic to many revolutions) and up to 20 revolutions.
#[test]
fn battin_identity_on_random_problems() {
    let mut rng = Rng::new(7);
    let mut count = 0;
    let mut worst = 0.0_f64;
    for _ in 0..2000 {
        let r1 = v(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let r2 = v(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let tof = 10f64.powf(rng.range(-1.0, 2.0));
        let dir = if rng.uniform() < 0.5 {
            Direction::Prograde
        } else {
            Direction::Retrograde
        };
        let set = solve_lambert(1.0, &r1, &r2, tof, 20, dir, None).unwrap();
        for s in &set.solutions {
            let f = s.v0.cross(&r1).dot(&s.v0.cross(&(r2 - r1)))
                + r2.dot(&(r2 / r2.norm() - r1 / r1.norm()));
            assert!(f.abs() < 1e-11, "Battin's identity: F = {f:e}");
            worst = worst.max(f.abs());
            count += 1;
        }
        assert_eq!(set.solutions.len() + 2 * set.infeasible.len(), 41);
    }
    assert!(
        count > 5000,
        "too few multi-revolution solutions exercised: {count}"
    );
    eprintln!("{count} solutions, worst |F| {worst:e}");
}

#[test]
fn transfer_angles_of_180_and_360_degrees_need_and_use_a_hint() {
    let mut rng = Rng::new(360);
    let mut cases = 0;
    for _ in 0..200 {
        let (r0, v0, period) = random_orbit(&mut rng);
        let hint = r0.cross(&v0);
        let rf_len = rng.range(5.0, 30.0) * R_JUPITER;
        for sign in [1.0, -1.0] {
            let rf = r0 * (sign * rf_len / r0.norm());
            if sign > 0.0 && (rf.norm() - r0.norm()).abs() < 1e-3 * r0.norm() {
                continue;
            }
            let n = rng.below(3) as u32;
            let tof = (n as f64 + rng.range(0.2, 0.9)) * period;
            for dir in [Direction::Prograde, Direction::Retrograde] {
                let e = solve_lambert(MU_JUPITER, &r0, &rf, tof, n, dir, None).unwrap_err();
                assert!(matches!(e, LambertError::DegeneratePlane { .. }), "{e}");
                assert!(e.to_string().contains("normal hint"), "{e}");
                let set = solve_lambert(MU_JUPITER, &r0, &rf, tof, n, dir, Some(&hint)).unwrap();
                for s in &set.solutions {
                    let (rp, vp) = propagate_kepler(MU_JUPITER, &r0, &s.v0, tof).unwrap();
                    assert!(
                        rel(&rp, &rf) <= 1e-9,
                        "sign {sign} N {} {}: miss {:e}",
                        s.revs,
                        s.branch,
                        rel(&rp, &rf)
                    );
                    assert!(rel(&vp, &s.vf) <= 1e-8);
                    let h = r0.cross(&s.v0);
                    if sign < 0.0 {
                        // 180 deg: a proper conic in the hint's plane, sense from Direction.
                        assert!(h.normalize().cross(&hint.normalize()).norm() < 1e-9);
                        assert!(if dir == Direction::Prograde {
                            h.z > 0.0
                        } else {
                            h.z < 0.0
                        });
                    } else {
                        // 360 deg: the only joining conics are rectilinear (radial velocity).
                        assert!(h.norm() <= 1e-9 * r0.norm() * s.v0.norm());
                    }
                    cases += 1;
                }
            }
        }
    }
    assert!(cases > 500);
}

#[test]
fn transfers_of_360_degrees_between_almost_equal_radii_converge() {
    // lambda -> -1: acos in Lancaster's time of flight lost half the digits there, and the
    // 0-revolution solve ended in NoConvergence with residuals of 1e-11 to 1e-10 (seen on
    // `bench --stress` legs whose radii differ by 0.4-4 km).
    let r0 = v(-244843.01497374475, -1770179.8383982861, 968382.8022865165);
    let rf = v(-244843.06915342162, -1770180.2301095696, 968383.0165734845);
    let hint = v(
        -0.06531284058441429,
        -0.471939969565024,
        -0.8792081084599704,
    );
    let s = solve_lambert_branch(
        MU_JUPITER,
        &Transfer::new(
            r0,
            rf,
            1617472.617321807,
            0,
            Branch::Single,
            Direction::Retrograde,
        )
        .with_normal(Some(hint)),
    )
    .unwrap();
    assert!(r0.cross(&s.v0).norm() <= 1e-9 * r0.norm() * s.v0.norm());
    let mut rng = Rng::new(361);
    for _ in 0..100 {
        let (r0, v0, period) = random_orbit(&mut rng);
        let hint = r0.cross(&v0);
        let dr = rng.range(1e-7, 1e-5) * r0.norm() * if rng.below(2) == 0 { 1.0 } else { -1.0 };
        let rf = r0 * ((r0.norm() + dr) / r0.norm());
        let n = rng.below(3) as u32;
        let tof = (n as f64 + 1.0 + rng.range(-0.01, 0.01)) * period;
        for dir in [Direction::Prograde, Direction::Retrograde] {
            let set = solve_lambert(MU_JUPITER, &r0, &rf, tof, n, dir, Some(&hint)).unwrap();
            for s in &set.solutions {
                assert!(r0.cross(&s.v0).norm() <= 1e-9 * r0.norm() * s.v0.norm());
                let (rp, _) = propagate_kepler(MU_JUPITER, &r0, &s.v0, tof).unwrap();
                // A loose check: these arcs fall through the centre, where the universal-
                // variable propagation itself keeps only ~1e-7 (the time-of-flight function
                // now agrees with Lagrange's form to 2e-16 here, against 4e-11 before).
                assert!(rel(&rp, &rf) <= 1e-6, "miss {:e}", rel(&rp, &rf));
            }
        }
    }
}

#[test]
fn degenerate_geometry_errors() {
    let r0 = v(1.0e6, 2.0e5, -3.0e5);
    let hint = v(0.0, 0.0, 1.0);
    // 360 deg between equal radii: zero chord, an error rather than NaN.
    let e = solve_lambert(
        MU_JUPITER,
        &r0,
        &r0,
        1e5,
        2,
        Direction::Prograde,
        Some(&hint),
    )
    .unwrap_err();
    assert!(matches!(e, LambertError::ZeroChord { .. }), "{e}");
    // A hint parallel to r0 cannot fix the plane.
    let e = solve_lambert(
        MU_JUPITER,
        &r0,
        &(-r0),
        1e5,
        0,
        Direction::Prograde,
        Some(&r0),
    )
    .unwrap_err();
    assert!(e.to_string().contains("normal_hint"), "{e}");
    // Outside the degenerate band the hint is ignored.
    let rf = v(-2.0e5, 1.1e6, 4.0e5);
    let a = solve_lambert(MU_JUPITER, &r0, &rf, 2e5, 1, Direction::Retrograde, None).unwrap();
    let b = solve_lambert(
        MU_JUPITER,
        &r0,
        &rf,
        2e5,
        1,
        Direction::Retrograde,
        Some(&hint),
    )
    .unwrap();
    assert_eq!(a, b);
}

#[test]
fn polar_plane_prograde_is_along_r0_cross_rf() {
    // r0 x rf along -y: z-component exactly zero.
    let r0 = v(1.0, 0.0, 0.0);
    let rf = v(0.0, 0.0, 1.0);
    let n = r0.cross(&rf);
    assert_eq!(n.z, 0.0);
    let p = solve_lambert(1.0, &r0, &rf, 1.0, 0, Direction::Prograde, None).unwrap();
    let r = solve_lambert(1.0, &r0, &rf, 1.0, 0, Direction::Retrograde, None).unwrap();
    assert!(r0.cross(&p.solutions[0].v0).dot(&n) > 0.0);
    assert!(r0.cross(&r.solutions[0].v0).dot(&n) < 0.0);
}

#[test]
fn solve_lambert_branch_matches_the_set_and_checks_its_branch() {
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let (r0, v0, period) = random_orbit(&mut rng);
        let n = 1 + rng.below(6) as u32;
        let tof = (n as f64 + rng.range(0.1, 0.9)) * period;
        let (rf, _) = propagate_kepler(MU_JUPITER, &r0, &v0, tof).unwrap();
        let dir = Direction::Prograde;
        let set = solve_lambert(MU_JUPITER, &r0, &rf, tof, n, dir, None).unwrap();
        for s in &set.solutions {
            let b = solve_lambert_branch(
                MU_JUPITER,
                &Transfer::new(r0, rf, tof, s.revs, s.branch, dir),
            )
            .unwrap();
            assert_eq!(b.v0, s.v0);
            assert_eq!(set.get(s.revs, s.branch), Some(s));
        }
        // Solutions of different branches and revolution counts are distinct.
        for w in set.solutions.windows(2) {
            assert!(rel(&w[0].v0, &w[1].v0) > 1e-6);
        }
    }
    let (r0, rf) = (v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0));
    let d = Direction::Prograde;
    for (revs, branch) in [(0, Branch::Left), (1, Branch::Single)] {
        let e =
            solve_lambert_branch(1.0, &Transfer::new(r0, rf, 50.0, revs, branch, d)).unwrap_err();
        assert!(e.to_string().contains("branch"), "{e}");
    }
}

#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let r0 = v(7000.0, 0.0, 0.0);
    let rf = v(0.0, 8000.0, 100.0);
    let d = Direction::Prograde;
    let nan = v(f64::NAN, 0.0, 0.0);
    let cases: Vec<(Result<_, LambertError>, &str)> = vec![
        (solve_lambert(-1.0, &r0, &rf, 1e3, 0, d, None), "mu"),
        (solve_lambert(f64::NAN, &r0, &rf, 1e3, 0, d, None), "mu"),
        (solve_lambert(MU_EARTH, &nan, &rf, 1e3, 0, d, None), "r0"),
        (
            solve_lambert(MU_EARTH, &Vector3::zeros(), &rf, 1e3, 0, d, None),
            "r0",
        ),
        (
            solve_lambert(MU_EARTH, &r0, &v(0.0, f64::INFINITY, 0.0), 1e3, 0, d, None),
            "rf",
        ),
        (solve_lambert(MU_EARTH, &r0, &rf, 0.0, 0, d, None), "tof_s"),
        (solve_lambert(MU_EARTH, &r0, &rf, -5.0, 0, d, None), "tof_s"),
        (
            solve_lambert(MU_EARTH, &r0, &rf, f64::NAN, 0, d, None),
            "tof_s",
        ),
        (
            solve_lambert(MU_EARTH, &r0, &rf, 1e3, 0, d, Some(&nan)),
            "normal_hint",
        ),
        (
            solve_lambert(MU_EARTH, &r0, &rf, 1e3, 0, d, Some(&Vector3::zeros())),
            "normal_hint",
        ),
        (
            solve_lambert(MU_EARTH, &r0, &rf, 1e3, 100_000, d, None),
            "max_revs",
        ),
    ];
    for (res, field) in cases {
        let e = res.unwrap_err();
        assert!(matches!(e, LambertError::Invalid { .. }), "{e}");
        assert!(e.to_string().contains(field), "{e} should name {field}");
    }
    let e = solve_lambert_branch(MU_EARTH, &Transfer::new(r0, rf, -1.0, 0, Branch::Single, d));
    assert!(e.unwrap_err().to_string().contains("-1"));
    let e = min_tof_s(0.0, &r0, &rf, 1, d, None).unwrap_err();
    assert!(e.to_string().contains("mu"));
    assert_eq!(min_tof_s(MU_EARTH, &r0, &rf, 0, d, None), Ok(0.0));
}
