//! Integration tests of the J2 propagation layer: two-body periodicity, conservation laws
//! with J2, the STM against finite differences, time reversal, impact detection, input
//! validation and trajectory sampling. Units km, km/s, s.

use j2lambert::dynamics::{
    IntegrationError, J2Gravity, PropagationError, PropagationOptions, State, propagate,
    propagate_with_stm, propagate_with_velocity_partials, sample_trajectory,
};
use j2lambert::rng::Rng;
use j2lambert::{Body, Matrix6, Vector3};
use nalgebra::Rotation3;
use std::f64::consts::TAU;

fn jupiter() -> Body {
    Body::builtin("jupiter").unwrap()
}

/// Cartesian state from periapsis/apoapsis radii (km), inclination, RAAN, argument of
/// periapsis and true anomaly (rad). Written here, not taken from the kepler module, so these
/// tests depend on the dynamics layer only.
fn state_from_elements(
    mu: f64,
    rp: f64,
    ra: f64,
    inc: f64,
    raan: f64,
    argp: f64,
    nu: f64,
) -> State {
    let a = 0.5 * (rp + ra);
    let e = (ra - rp) / (ra + rp);
    let p = a * (1.0 - e * e);
    let r = p / (1.0 + e * nu.cos());
    let r_pf = Vector3::new(r * nu.cos(), r * nu.sin(), 0.0);
    let v_pf = Vector3::new(-nu.sin(), e + nu.cos(), 0.0) * (mu / p).sqrt();
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), raan)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), inc)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), argp);
    State::new(rot * r_pf, rot * v_pf)
}

/// The benchmark orbit: rp = 5 R_J, ra = 30 R_J, i = 0.5 rad.
fn tour_orbit(body: &Body, raan: f64, argp: f64, nu: f64) -> State {
    let rj = body.radius_km;
    state_from_elements(body.mu_km3_s2, 5.0 * rj, 30.0 * rj, 0.5, raan, argp, nu)
}

fn tour_period(body: &Body) -> f64 {
    body.period_s(17.5 * body.radius_km)
}

fn tol(rel_tol: f64, abs_tol: f64) -> PropagationOptions {
    PropagationOptions {
        rel_tol,
        abs_tol,
        ..Default::default()
    }
}

/// Two-body orbit e = 0.5, rp = 5 R_J, in random orientations: after exactly 10 periods the
/// state returns to the start. Measured worst errors over these six orientations: 1.4e-3 km
/// and 3.7e-8 km/s at the default tolerance (rel 1e-12), 1.7e-6 km and 4.1e-11 km/s at
/// rel_tol = abs_tol = 1e-15 (some of the six are below 1e-6 km, not all). So a 1e-6 km return after
/// 10 revolutions is not reached robustly in double precision by any tolerance (1e-15 is a few
/// ulps; the error is still truncation-dominated there and compensated summation of the
/// update did not help); 3e-6 km at 1e-15 is what is asserted, with 5e-3 km at the default.
#[test]
fn two_body_orbit_is_periodic_after_ten_revolutions() {
    let body = jupiter().without_j2();
    let rp = 5.0 * body.radius_km;
    let e = 0.5;
    let a = rp / (1.0 - e);
    let ra = a * (1.0 + e);
    let tof = 10.0 * body.period_s(a);
    let mut rng = Rng::new(2024);
    for case in 0..6 {
        let s0 = state_from_elements(
            body.mu_km3_s2,
            rp,
            ra,
            rng.range(0.0, 3.0),
            rng.range(0.0, TAU),
            rng.range(0.0, TAU),
            rng.range(0.0, TAU),
        );
        let default = propagate(&body, &s0, tof, &PropagationOptions::default()).unwrap();
        let (dr, dv) = (
            (default.state.r - s0.r).norm(),
            (default.state.v - s0.v).norm(),
        );
        assert!(
            dr < 5e-3 && dv < 1e-7,
            "case {case}, default tol: dr {dr:e} km, dv {dv:e} km/s"
        );

        let tight = propagate(&body, &s0, tof, &tol(1e-15, 1e-15)).unwrap();
        let (dr15, dv15) = ((tight.state.r - s0.r).norm(), (tight.state.v - s0.v).norm());
        assert!(
            dr15 < 3e-6 && dv15 < 2e-10,
            "case {case}, 1e-15: dr {dr15:e} km, dv {dv15:e} km/s"
        );
        assert!(
            dr15 < 0.1 * dr,
            "case {case}: tighter tolerance must help ({dr15:e} vs {dr:e})"
        );
        assert!(tight.steps > default.steps);
    }
}

/// J2 = 0 against the analytic (universal-variable) Kepler propagation, at times that are not
/// whole periods, for the orbit (Jupiter, e = 0.5, rp = 5 R_J) over 10 revolutions.
/// Measured (4 anomalies): 0.5–1.3e-3 km at the default rel_tol 1e-12, 0.4–2.2e-6 km at 1e-15
/// (about 3e-12 of the semi-major axis: the error falls ~10x per decade of tolerance until f64
/// rounding of the along-track phase takes over near 1e-6 km).
#[test]
fn two_body_agrees_with_analytic_kepler_over_ten_revolutions() {
    use j2lambert::kepler::{Elements, propagate_kepler, state_from_elements as kepler_state};
    let body = jupiter().without_j2();
    let a = 5.0 * body.radius_km / 0.5;
    let mut rng = Rng::new(77);
    for nu in [0.0, 1.0, 2.0, std::f64::consts::PI] {
        let el = Elements {
            a_km: a,
            e: 0.5,
            i_rad: rng.range(0.0, 3.0),
            raan_rad: rng.range(0.0, TAU),
            argp_rad: rng.range(0.0, TAU),
            nu_rad: nu,
        };
        let (r, v) = kepler_state(body.mu_km3_s2, &el).unwrap();
        let tof = 10.0 * body.period_s(a) + rng.range(0.0, 0.9) * body.period_s(a);
        let (rk, vk) = propagate_kepler(body.mu_km3_s2, &r, &v, tof).unwrap();
        for (opts, bound) in [
            (PropagationOptions::default(), 3e-3),
            (tol(1e-15, 1e-15), 3e-6),
        ] {
            let p = propagate(&body, &State::new(r, v), tof, &opts).unwrap();
            let dr = (p.state.r - rk).norm();
            let dv = (p.state.v - vk).norm();
            assert!(
                dr < bound && dv < bound * 1e-4,
                "nu {nu}, rel_tol {:e}: dr {dr:e} km, dv {dv:e} km/s",
                opts.rel_tol
            );
        }
    }
}

/// With J2 the specific energy v^2/2 + U(r) (U including the J2 term) and the polar angular
/// momentum h_z are integrals of motion. Over 10 revolutions of the tour orbit, measured
/// worst relative drifts over these six angle sets: energy 4.7e-11 and h_z 4.5e-12 at the
/// default rel_tol 1e-12; energy 6.6e-12 and h_z 1.3e-12 at rel_tol 1e-13, where the 1e-11
/// bound on both holds. The default is asserted to 1e-10 (energy) and 1e-11 (h_z).
#[test]
fn j2_energy_and_polar_angular_momentum_are_conserved() {
    let body = jupiter();
    let g = J2Gravity::new(&body);
    let tof = 10.0 * tour_period(&body);
    let mut rng = Rng::new(9);
    for case in 0..6 {
        let s0 = tour_orbit(
            &body,
            rng.range(0.0, TAU),
            rng.range(0.0, TAU),
            rng.range(0.0, TAU),
        );
        let e0 = g.energy(&s0.r, &s0.v);
        let h0 = s0.r.cross(&s0.v)[2];
        for (opts, e_bound, h_bound) in [
            (tol(1e-13, 1e-12), 1e-11, 1e-11),
            (PropagationOptions::default(), 1e-10, 1e-11),
        ] {
            let p = propagate(&body, &s0, tof, &opts).unwrap();
            let de = ((g.energy(&p.state.r, &p.state.v) - e0) / e0).abs();
            let dh = ((p.state.r.cross(&p.state.v)[2] - h0) / h0).abs();
            assert!(
                de < e_bound,
                "case {case}, rel_tol {}: energy drift {de:e}",
                opts.rel_tol
            );
            assert!(
                dh < h_bound,
                "case {case}, rel_tol {}: h_z drift {dh:e}",
                opts.rel_tol
            );
        }
        // J2 really acts: without it the final state is far away.
        let kep = propagate(&body.without_j2(), &s0, tof, &PropagationOptions::default()).unwrap();
        let p = propagate(&body, &s0, tof, &PropagationOptions::default()).unwrap();
        assert!((kep.state.r - p.state.r).norm() > 1e3);
    }
}

/// Central differences of `propagate`, column by column, with perturbations `dr` (km) and
/// `dv` (km/s).
fn finite_difference_stm(body: &Body, s0: &State, tof: f64, dr: f64, dv: f64) -> Matrix6<f64> {
    let opts = PropagationOptions::default();
    let mut m = Matrix6::zeros();
    for j in 0..6 {
        let d = if j < 3 { dr } else { dv };
        let (mut xp, mut xm) = (s0.to_array(), s0.to_array());
        xp[j] += d;
        xm[j] -= d;
        let fp = propagate(body, &State::from_array(&xp), tof, &opts)
            .unwrap()
            .state
            .to_array();
        let fm = propagate(body, &State::from_array(&xm), tof, &opts)
            .unwrap()
            .state
            .to_array();
        for i in 0..6 {
            m[(i, j)] = (fp[i] - fm[i]) / (2.0 * d);
        }
    }
    m
}

/// The STM against central finite differences, relative column norms below 1e-6.
///
/// Perturbations: 1e-2 km and 3e-6 km/s, the bottom of the finite differences' own error
/// curve (measured at 10 revolutions: truncation dominates above, integration noise below;
/// 1e-3 km / 1e-6 km/s gives 6e-7, 1e-2 km / 3e-6 km/s at most 7e-8, 2e-8 at 1 revolution).
/// Against an STM integrated with all 42 components in the error control at rel_tol 1e-15,
/// the default STM agrees to 1.5e-8 (10 revolutions), 6e-11 (1 revolution).
#[test]
fn stm_matches_central_finite_differences() {
    let body = jupiter();
    let s0 = tour_orbit(&body, 0.3, 0.7, 0.0);
    for nrev in [1.0, 10.0] {
        let tof = nrev * tour_period(&body);
        let p = propagate_with_stm(&body, &s0, tof, &PropagationOptions::default()).unwrap();
        let stm = p.stm.expect("STM requested");
        let fd = finite_difference_stm(&body, &s0, tof, 1e-2, 3e-6);
        for j in 0..6 {
            let rel = (stm.column(j) - fd.column(j)).norm() / fd.column(j).norm();
            assert!(
                rel < 1e-6,
                "{nrev} rev, column {j}: relative difference {rel:e}"
            );
        }
        // d(final state)/d(v0) grows secularly: over 10 revolutions it is large.
        if nrev == 10.0 {
            assert!(stm.fixed_view::<3, 3>(0, 3).norm() > 1e6);
        }

        let (pv, block) =
            propagate_with_velocity_partials(&body, &s0, tof, &PropagationOptions::default())
                .unwrap();
        let cols = stm.fixed_view::<6, 3>(0, 3);
        assert!(
            (block - cols).norm() <= 1e-14 * cols.norm(),
            "velocity block differs"
        );
        assert!(pv.stm.is_none());

        // State-only error control: the same steps and the same final state as `propagate`.
        let plain = propagate(&body, &s0, tof, &PropagationOptions::default()).unwrap();
        assert_eq!(plain.state, p.state);
        assert_eq!(plain.state, pv.state);
        assert_eq!(
            (plain.steps, plain.rejected_steps),
            (p.steps, p.rejected_steps)
        );
    }
}

/// The STM of a Hamiltonian flow is symplectic: Phi^T J Phi = J.
#[test]
fn stm_is_symplectic() {
    let body = jupiter();
    let s0 = tour_orbit(&body, 1.0, 2.0, 0.5);
    let p = propagate_with_stm(
        &body,
        &s0,
        3.0 * tour_period(&body),
        &PropagationOptions::default(),
    )
    .unwrap();
    let phi = p.stm.unwrap();
    let mut j = Matrix6::zeros();
    for i in 0..3 {
        j[(i, i + 3)] = 1.0;
        j[(i + 3, i)] = -1.0;
    }
    let defect = (phi.transpose() * j * phi - j).norm();
    // Entries of Phi reach ~1e6 s: compare with the size of the products.
    let scale = phi.norm() * phi.norm();
    assert!(
        defect < 1e-9 * scale,
        "symplecticity defect {defect:e} (scale {scale:e})"
    );
    assert!(
        (phi.determinant() - 1.0).abs() < 1e-6,
        "det {}",
        phi.determinant()
    );
}

/// Backward propagation undoes forward propagation. One revolution at rel_tol = abs_tol =
/// 1e-15 returns within 1e-6 km (measured 7e-8 km), three revolutions backward first
/// within 3e-6 km (measured 6e-7 km); ten revolutions at the default tolerance within
/// 2e-2 km (measured 7.3e-3 km: each direction contributes its own truncation error, which
/// grows along-track with the arc).
#[test]
fn forward_then_backward_returns_to_start() {
    let body = jupiter();
    let s0 = tour_orbit(&body, 0.3, 0.7, 1.0);
    let t1 = tour_period(&body);
    for (tof, opts, bound_km) in [
        (t1, tol(1e-15, 1e-15), 1e-6),
        (10.0 * t1, PropagationOptions::default(), 2e-2),
        (-3.0 * t1, tol(1e-15, 1e-15), 3e-6),
    ] {
        let f = propagate(&body, &s0, tof, &opts).unwrap();
        let b = propagate(&body, &f.state, -tof, &opts).unwrap();
        let dr = (b.state.r - s0.r).norm();
        assert!(dr < bound_km, "tof {tof}: back at {dr:e} km from the start");
        assert!(
            (f.state.r - s0.r).norm() > 1e3,
            "the arc must actually go somewhere"
        );
    }
}

#[test]
fn zero_time_of_flight_returns_the_start() {
    let body = jupiter();
    let s0 = tour_orbit(&body, 0.3, 0.7, 1.0);
    let p = propagate_with_stm(&body, &s0, 0.0, &PropagationOptions::default()).unwrap();
    assert_eq!(p.state, s0);
    assert_eq!(p.stm, Some(Matrix6::identity()));
    assert_eq!(p.steps, 0);
    assert_eq!(p.min_radius_km, s0.r.norm());
}

/// The minimum radius is refined inside the periapsis step: with J2 = 0 it must equal the
/// analytic periapsis radius (measured within 1.7e-7 km; step end points alone miss it by
/// kilometres).
#[test]
fn impact_detection_and_minimum_radius() {
    let jup = jupiter();
    let rj = jup.radius_km;
    let kep = jup.without_j2();
    for (rp, ra, impact) in [
        (0.5 * rj, 10.0 * rj, true),
        (0.95 * rj, 3.0 * rj, true),
        (5.0 * rj, 30.0 * rj, false),
    ] {
        // Start near apoapsis so the periapsis passage is inside the arc.
        let s0 = state_from_elements(kep.mu_km3_s2, rp, ra, 0.5, 0.3, 0.7, 3.0);
        let tof = 1.5 * kep.period_s(0.5 * (rp + ra));
        for t in [tof, -tof] {
            let p = propagate(&kep, &s0, t, &PropagationOptions::default()).unwrap();
            assert_eq!(p.impact, impact, "rp = {} R_J, tof {t}", rp / rj);
            assert!(
                (p.min_radius_km - rp).abs() < 1e-5,
                "rp = {} R_J: min radius {} km vs {rp} km",
                rp / rj,
                p.min_radius_km
            );
            if impact {
                assert!(p.min_radius_km < rj);
            }
            let s = propagate_with_stm(&kep, &s0, t, &PropagationOptions::default()).unwrap();
            assert_eq!(s.min_radius_km, p.min_radius_km);
        }
        // With J2 the minimum moves a little but the verdict stays.
        let pj = propagate(&jup, &s0, tof, &PropagationOptions::default()).unwrap();
        assert_eq!(pj.impact, impact);
        assert!((pj.min_radius_km - rp).abs() < 0.05 * rp);
    }
}

fn field_of(e: PropagationError) -> String {
    match e {
        PropagationError::InvalidInput { field, .. } => field,
        other => panic!("expected InvalidInput, got {other}"),
    }
}

#[test]
fn bad_input_is_an_error_naming_the_field() {
    let body = jupiter();
    let s0 = tour_orbit(&body, 0.3, 0.7, 1.0);
    let o = PropagationOptions::default();
    let with = |i: usize, x: f64| {
        let mut a = s0.to_array();
        a[i] = x;
        State::from_array(&a)
    };
    let cases = [
        (with(0, f64::NAN), 1e4, "r0.x"),
        (with(2, f64::INFINITY), 1e4, "r0.z"),
        (with(4, f64::NEG_INFINITY), 1e4, "v0.y"),
        (with(5, f64::NAN), 1e4, "v0.z"),
        (State::new(Vector3::zeros(), s0.v), 1e4, "r0"),
        (s0, f64::NAN, "tof_s"),
        (s0, f64::INFINITY, "tof_s"),
    ];
    for (s, tof, field) in cases {
        let e = propagate(&body, &s, tof, &o).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(field), "message '{msg}' should name {field}");
        assert_eq!(field_of(e), field);
        assert_eq!(
            field_of(propagate_with_stm(&body, &s, tof, &o).unwrap_err()),
            field
        );
        assert_eq!(
            field_of(propagate_with_velocity_partials(&body, &s, tof, &o).unwrap_err()),
            field
        );
        assert_eq!(
            field_of(sample_trajectory(&body, &s, tof, 10, &o).unwrap_err()),
            field
        );
    }

    let mut bad_body = body.clone();
    bad_body.mu_km3_s2 = -1.0;
    let msg = propagate(&bad_body, &s0, 1e4, &o).unwrap_err().to_string();
    assert!(
        msg.contains("mu_km3_s2") && msg.contains("jupiter"),
        "{msg}"
    );

    let msg = propagate(&body, &s0, 1e4, &tol(f64::NAN, 1e-12))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("rel_tol"), "{msg}");
    let none = PropagationOptions { max_steps: 0, ..o };
    assert!(
        propagate(&body, &s0, 1e4, &none)
            .unwrap_err()
            .to_string()
            .contains("max_steps")
    );

    let few = PropagationOptions { max_steps: 10, ..o };
    let e = propagate(&body, &s0, 10.0 * tour_period(&body), &few).unwrap_err();
    assert!(
        matches!(
            e,
            PropagationError::Integration(IntegrationError::MaxStepsExceeded { max_steps: 10, .. })
        ),
        "{e}"
    );
}

/// A head-on fall through the centre hits the singularity: an error, not a NaN or a panic.
#[test]
fn radial_fall_through_the_centre_is_an_error() {
    let body = jupiter().without_j2();
    let s0 = State::new(
        Vector3::new(2.0 * body.radius_km, 0.0, 0.0),
        Vector3::new(-30.0, 0.0, 0.0),
    );
    let e = propagate(&body, &s0, 1e5, &PropagationOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            PropagationError::Integration(
                IntegrationError::StepSizeTooSmall { .. }
                    | IntegrationError::NonFiniteDerivative { .. }
            )
        ),
        "{e}"
    );
}

#[test]
fn trajectory_sampler_ends_match_and_counts_hold() {
    let body = jupiter();
    let s0 = tour_orbit(&body, 0.3, 0.7, 1.0);
    let o = PropagationOptions::default();
    for (tof, n) in [
        (tour_period(&body), 2usize),
        (1.3 * tour_period(&body), 7),
        (-0.7 * tour_period(&body), 301),
    ] {
        let samples = sample_trajectory(&body, &s0, tof, n, &o).unwrap();
        assert_eq!(samples.len(), n);
        assert_eq!(samples[0], (0.0, s0));
        let end = propagate(&body, &s0, tof, &o).unwrap();
        assert_eq!(samples[n - 1], (tof, end.state));
        for (k, (t, s)) in samples.iter().enumerate() {
            let want = tof * k as f64 / (n - 1) as f64;
            assert!(
                (t - want).abs() <= 1e-12 * tof.abs(),
                "sample {k}: t {t} vs {want}"
            );
            assert!(s.r.norm() > body.radius_km);
        }
        // Interior samples (dense output) agree with separate propagations to each time.
        for k in [n / 3, n / 2] {
            if k == 0 || k == n - 1 {
                continue;
            }
            let (t, s) = samples[k];
            let direct = propagate(&body, &s0, t, &o).unwrap().state;
            let dr = (direct.r - s.r).norm();
            assert!(
                dr < 1e-3,
                "sample {k}: dense output {dr:e} km from direct propagation"
            );
        }
    }
    let still = sample_trajectory(&body, &s0, 0.0, 4, &o).unwrap();
    assert!(still.iter().all(|&(t, s)| t == 0.0 && s == s0));
    let e = sample_trajectory(&body, &s0, 1e4, 1, &o).unwrap_err();
    assert_eq!(field_of(e), "n_points");
}
