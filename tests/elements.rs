//! Orbital elements, anomalies, spherical coordinates and the universal-variable Kepler
//! propagator.

use j2lambert::Vector3;
use j2lambert::kepler::{
    CIRCULAR_E, Elements, KeplerError, eccentric_to_mean_anomaly, elements_from_state, from_rp_ra,
    from_spherical, mean_to_eccentric_anomaly, mean_to_true_anomaly, propagate_kepler,
    state_from_elements, to_spherical, true_to_eccentric_anomaly, true_to_mean_anomaly,
};
use j2lambert::rng::Rng;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

const MU: f64 = 1.26686534e8; // Jupiter
const RJ: f64 = 71492.0;

fn rel(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// A random ellipse (e < 0.95) or hyperbola (1.05 < e < 4), any inclination.
fn random_elements(rng: &mut Rng, hyperbolic: bool) -> Elements {
    let rp = rng.range(1.5, 30.0) * RJ;
    let (a, e) = if hyperbolic {
        let e = rng.range(1.05, 4.0);
        (rp / (1.0 - e), e)
    } else {
        let e = rng.range(0.0, 0.95);
        (rp / (1.0 - e), e)
    };
    let nu = if hyperbolic {
        let lim = (-1.0 / e).acos() * 0.95;
        rng.range(-lim, lim)
    } else {
        rng.range(0.0, TAU)
    };
    Elements {
        a_km: a,
        e,
        i_rad: rng.range(0.0, PI),
        raan_rad: rng.range(0.0, TAU),
        argp_rad: rng.range(0.0, TAU),
        nu_rad: nu,
    }
}

fn assert_state_round_trip(el: &Elements, tol: f64) -> Elements {
    let (r, v) = state_from_elements(MU, el).unwrap();
    let back = elements_from_state(MU, &r, &v).unwrap();
    for x in [
        back.a_km,
        back.e,
        back.i_rad,
        back.raan_rad,
        back.argp_rad,
        back.nu_rad,
    ] {
        assert!(x.is_finite(), "{back:?}");
    }
    assert!((0.0..=PI).contains(&back.i_rad));
    assert!((0.0..TAU).contains(&back.raan_rad) && (0.0..TAU).contains(&back.argp_rad));
    let (r2, v2) = state_from_elements(MU, &back).unwrap();
    assert!(
        rel(&r2, &r) <= tol && rel(&v2, &v) <= tol,
        "{el:?} -> {back:?}: {:e} {:e}",
        rel(&r2, &r),
        rel(&v2, &v)
    );
    back
}

#[test]
fn cartesian_elements_cartesian_on_random_orbits() {
    let mut rng = Rng::new(1);
    for k in 0..4000 {
        let el = random_elements(&mut rng, k % 4 == 3);
        let back = assert_state_round_trip(&el, 1e-12);
        // Away from the singular cases the elements themselves come back.
        if el.e > 1e-3 && el.i_rad.sin() > 1e-3 {
            assert!((back.a_km - el.a_km).abs() <= 1e-10 * el.a_km.abs());
            assert!((back.e - el.e).abs() <= 1e-10);
            assert!((back.i_rad - el.i_rad).abs() <= 1e-10);
            let d = |a: f64, b: f64| (a - b + PI).rem_euclid(TAU) - PI;
            assert!(d(back.raan_rad, el.raan_rad).abs() <= 1e-9);
            assert!(d(back.argp_rad, el.argp_rad).abs() <= 1e-8);
            assert!(d(back.nu_rad, el.nu_rad).abs() <= 1e-8);
        }
        if el.e > 1.0 {
            assert!(back.a_km < 0.0 && back.nu_rad.abs() < PI);
        }
    }
}

#[test]
fn near_circular_near_equatorial_and_retrograde_round_trip() {
    let mut rng = Rng::new(2);
    for _ in 0..2000 {
        let mut el = random_elements(&mut rng, false);
        el.e = [0.0, 1e-13, 1e-9, 1e-6][rng.below(4) as usize];
        el.i_rad = [0.0, 1e-13, 1e-9, PI - 1e-9, PI, el.i_rad][rng.below(6) as usize];
        let back = assert_state_round_trip(&el, 1e-12);
        let (r, _) = state_from_elements(MU, &el).unwrap();
        if back.e <= CIRCULAR_E {
            // Circular convention: argp = 0, nu = argument of latitude (or true longitude).
            assert_eq!(back.argp_rad, 0.0);
        }
        if el.i_rad == 0.0 || el.i_rad == PI {
            assert_eq!(back.raan_rad, 0.0, "equatorial: raan = 0");
            if back.e <= CIRCULAR_E && el.i_rad == 0.0 {
                // True longitude = azimuth of r.
                let lon = r.y.atan2(r.x).rem_euclid(TAU);
                let d = (back.nu_rad - lon + PI).rem_euclid(TAU) - PI;
                assert!(d.abs() < 1e-12, "{back:?} lon {lon}");
            }
        }
    }
    // Exactly circular and equatorial: the conventions give well-defined angles.
    let el = Elements {
        a_km: 10.0 * RJ,
        e: 0.0,
        i_rad: 0.0,
        raan_rad: 0.0,
        argp_rad: 0.0,
        nu_rad: 1.0,
    };
    let back = assert_state_round_trip(&el, 1e-14);
    assert!(back.e < 1e-14 && back.i_rad == 0.0 && back.raan_rad == 0.0);
    assert!((back.nu_rad - 1.0).abs() < 1e-14);
    // Retrograde equatorial circular: angles are measured in the sense of motion.
    let el = Elements { i_rad: PI, ..el };
    let (r, v) = state_from_elements(MU, &el).unwrap();
    assert!(r.cross(&v).z < 0.0);
    let back = elements_from_state(MU, &r, &v).unwrap();
    assert!((back.i_rad - PI).abs() < 1e-15 && (back.nu_rad - 1.0).abs() < 1e-13);
}

#[test]
fn singular_and_invalid_states_are_errors() {
    let r = Vector3::new(7.0e5, 0.0, 0.0);
    // Rectilinear (zero angular momentum).
    let e = elements_from_state(MU, &r, &Vector3::new(3.0, 0.0, 0.0)).unwrap_err();
    assert!(matches!(e, KeplerError::Unrepresentable(_)), "{e}");
    // Exactly parabolic: v^2 = 2 mu / r.
    let vp = (2.0 * MU / r.x).sqrt();
    let e = elements_from_state(MU, &r, &Vector3::new(0.0, vp, 0.0));
    assert!(e.is_err() || e.unwrap().a_km.abs() > 1e12 * r.x);
    let e = elements_from_state(-1.0, &r, &r).unwrap_err();
    assert!(e.to_string().contains("mu"));
    let mut el = Elements {
        a_km: 1e6,
        e: 0.5,
        i_rad: 0.1,
        raan_rad: 0.2,
        argp_rad: 0.3,
        nu_rad: 0.4,
    };
    el.e = 1.0;
    assert!(
        state_from_elements(MU, &el)
            .unwrap_err()
            .to_string()
            .contains("e must")
    );
    el.e = 2.0;
    assert!(
        state_from_elements(MU, &el)
            .unwrap_err()
            .to_string()
            .contains("a_km")
    );
    el.a_km = -1e6;
    el.nu_rad = 2.5; // beyond the asymptote acos(-1/2) = 2.09
    assert!(
        state_from_elements(MU, &el)
            .unwrap_err()
            .to_string()
            .contains("nu_rad")
    );
    el.nu_rad = f64::NAN;
    assert!(
        state_from_elements(MU, &el)
            .unwrap_err()
            .to_string()
            .contains("nu_rad")
    );
    assert!(mean_to_true_anomaly(1.0, -0.1).is_err());
    assert!(true_to_mean_anomaly(1.0, 1.0).is_err());
}

#[test]
fn from_rp_ra_gives_a_and_e() {
    let (a, e) = from_rp_ra(6.0 * RJ, 24.0 * RJ);
    assert_eq!(a, 15.0 * RJ);
    assert!((e - 0.6).abs() < 1e-15);
    assert!((a * (1.0 - e) - 6.0 * RJ).abs() < 1e-9 && (a * (1.0 + e) - 24.0 * RJ).abs() < 1e-9);
}

#[test]
fn mean_true_anomaly_round_trips() {
    let mut rng = Rng::new(3);
    for _ in 0..20000 {
        // Elliptic, including high eccentricity and several revolutions either way.
        let e = [
            rng.range(0.0, 0.3),
            rng.range(0.3, 0.9),
            rng.range(0.9, 0.999),
        ][rng.below(3) as usize];
        let m = rng.range(-20.0, 20.0);
        let nu = mean_to_true_anomaly(m, e).unwrap();
        let m2 = true_to_mean_anomaly(nu, e).unwrap();
        assert!(
            (m2 - m).abs() <= 1e-12 * m.abs().max(1.0),
            "e {e} M {m} -> {nu} -> {m2}"
        );
        // Same revolution: nu and M differ by less than pi.
        assert!((nu - m).abs() < PI);
        let ea = mean_to_eccentric_anomaly(m, e).unwrap();
        assert!((ea - e * ea.sin() - m).abs() <= 1e-13 * m.abs().max(1.0));
        assert_eq!(eccentric_to_mean_anomaly(ea, e).unwrap(), ea - e * ea.sin());
        assert!((true_to_eccentric_anomaly(nu, e).unwrap() - ea).abs() <= 1e-11);
        // Hyperbolic.
        let e = rng.range(1.01, 5.0);
        let m = rng.range(-50.0, 50.0);
        let nu = mean_to_true_anomaly(m, e).unwrap();
        assert!(nu.abs() < (-1.0 / e).acos());
        let m2 = true_to_mean_anomaly(nu, e).unwrap();
        assert!(
            (m2 - m).abs() <= 1e-10 * m.abs().max(1.0),
            "e {e} M {m} -> {m2}"
        );
    }
    // Fixed points: periapsis and apoapsis.
    assert_eq!(mean_to_true_anomaly(0.0, 0.7).unwrap(), 0.0);
    assert!((mean_to_true_anomaly(PI, 0.7).unwrap() - PI).abs() < 1e-15);
}

#[test]
fn spherical_round_trip_and_ranges() {
    let mut rng = Rng::new(4);
    for _ in 0..20000 {
        let v = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * rng.range(1e-3, 1e6);
        let s = to_spherical(&v);
        assert!((s[0] - v.norm()).abs() <= 1e-15 * s[0]);
        assert!((0.0..TAU).contains(&s[1]), "azimuth {}", s[1]);
        assert!((-FRAC_PI_2..=FRAC_PI_2).contains(&s[2]));
        assert!((s[2] - (v.z / v.norm()).asin()).abs() < 1e-12);
        assert!(rel(&from_spherical(&s), &v) < 1e-15 * 4.0);
    }
    assert_eq!(to_spherical(&Vector3::zeros()), [0.0, 0.0, 0.0]);
    let s = to_spherical(&Vector3::new(0.0, 0.0, -2.0));
    assert_eq!(s, [2.0, 0.0, -FRAC_PI_2]);
    let s = to_spherical(&Vector3::new(1.0, -0.0, 0.0));
    assert_eq!(s[1], 0.0);
    let s = to_spherical(&Vector3::new(1.0, -1e-300, 0.0));
    assert!(s[1] < TAU && s[1] >= 0.0);
    let s = to_spherical(&Vector3::new(0.0, -3.0, 0.0));
    assert!((s[1] - 1.5 * PI).abs() < 1e-15);
}

fn energy(r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    0.5 * v.norm_squared() - MU / r.norm()
}

#[test]
fn one_full_period_returns_to_the_start() {
    let mut rng = Rng::new(5);
    for _ in 0..2000 {
        let el = random_elements(&mut rng, false);
        let (r0, v0) = state_from_elements(MU, &el).unwrap();
        let period = el.period_s(MU);
        for k in [1.0, 10.0, 37.0] {
            let (r, v) = propagate_kepler(MU, &r0, &v0, k * period).unwrap();
            assert!(
                rel(&r, &r0) <= 1e-9 && rel(&v, &v0) <= 1e-9,
                "{k} periods: {el:?}"
            );
        }
    }
}

/// The propagator agrees with the elements' mean motion: M advances by n dt (ellipses, over
/// up to 12 revolutions either way, and hyperbolas), to 1e-9 relative.
#[test]
fn propagation_agrees_with_mean_motion() {
    let mut rng = Rng::new(6);
    let mut worst = 0.0_f64;
    for k in 0..4000 {
        let hyperbolic = k % 4 == 0;
        let el = random_elements(&mut rng, hyperbolic);
        let (r0, v0) = state_from_elements(MU, &el).unwrap();
        let n = el.mean_motion(MU);
        let dt = if hyperbolic {
            // Stay inside the asymptotes: a few periapsis-passage timescales.
            rng.range(-3.0, 3.0) / n
        } else {
            rng.range(-12.0, 12.0) * el.period_s(MU)
        };
        let m0 = true_to_mean_anomaly(el.nu_rad, el.e).unwrap();
        let nu1 = mean_to_true_anomaly(m0 + n * dt, el.e).unwrap();
        let (r_el, v_el) = state_from_elements(MU, &Elements { nu_rad: nu1, ..el }).unwrap();
        let (r, v) = propagate_kepler(MU, &r0, &v0, dt).unwrap();
        let (er, ev) = (rel(&r, &r_el), rel(&v, &v_el));
        assert!(er <= 1e-9 && ev <= 1e-9, "{el:?} dt {dt}: {er:e} {ev:e}");
        worst = worst.max(er);
        // Energy and angular momentum are conserved.
        let (e0, e1) = (energy(&r0, &v0), energy(&r, &v));
        assert!((e1 - e0).abs() <= 1e-11 * e0.abs());
        let (h0, h1) = (r0.cross(&v0), r.cross(&v));
        assert!(rel(&h1, &h0) <= 1e-11);
        // Forward then backward returns to the start.
        let (rb, vb) = propagate_kepler(MU, &r, &v, -dt).unwrap();
        assert!(rel(&rb, &r0) <= 1e-9 && rel(&vb, &v0) <= 1e-9);
    }
    eprintln!("worst mean-motion disagreement {worst:e}");
}

#[test]
fn propagation_of_special_orbits() {
    // Zero step, parabola, and a radial (rectilinear) fall that does not reach the centre.
    let r0 = Vector3::new(1.0e6, 2.0e5, 0.0);
    let v0 = Vector3::new(1.0, 5.0, 0.5);
    assert_eq!(propagate_kepler(MU, &r0, &v0, 0.0).unwrap(), (r0, v0));
    let vpar = (2.0 * MU / r0.norm()).sqrt();
    let vp = r0.cross(&Vector3::z()).normalize() * vpar;
    let (r, v) = propagate_kepler(MU, &r0, &vp, 5.0e5).unwrap();
    assert!(energy(&r, &v).abs() < 1e-6 * MU / r0.norm());
    let (rb, _) = propagate_kepler(MU, &r, &v, -5.0e5).unwrap();
    assert!(rel(&rb, &r0) < 1e-10);
    let (r, v) = propagate_kepler(MU, &r0, &Vector3::zeros(), 1.0e4).unwrap();
    assert!(r.cross(&r0).norm() < 1e-9 * r0.norm_squared() && r.norm() < r0.norm());
    assert!((energy(&r, &v) - energy(&r0, &Vector3::zeros())).abs() < 1e-10 * MU / r0.norm());
}
