//! A gravity-assist flyby of a moon between two legs: v-infinity matching, the turn the moon
//! can give, and the Δv of a powered flyby.
//!
//! Algorithm: the patched-conic powered flyby with one tangential impulse at a common
//! periapsis (e.g. Vallado, "Fundamentals of Astrodynamics and Applications", 4th ed.,
//! Sec. 12.3 (gravity assist); Prado, "Powered Swingby", JGCD 19(5), 1996). With
//! v∞ in = vf(leg k) - v_moon and v∞ out = v0(leg k+1) - v_moon at the flyby epoch (the leg
//! ends at the moon's centre: the moon's sphere of influence is a point on the leg's scale),
//! the incoming hyperbola of |v∞ in| and the outgoing one of |v∞ out| share a periapsis radius
//! r_p; each half turns the velocity by asin(1/e), e = 1 + r_p v∞² / μ, so the turn is
//!
//!   δ(r_p) = asin(1 / (1 + r_p |v∞ in|² / μ)) + asin(1 / (1 + r_p |v∞ out|² / μ)),
//!
//! which for |v∞ in| = |v∞ out| is the unpowered δmax = 2 asin(1 / (1 + r_p v∞² / μ)). δ falls
//! from π (r_p → 0) to 0 (r_p → ∞), so the required turn (the angle between v∞ in and
//! v∞ out) fixes one r_p, found by bisection on ln r_p. The burn at periapsis matches the two
//! hyperbolas' periapsis speeds: Δv = |sqrt(|v∞ out|² + 2μ/r_p) - sqrt(|v∞ in|² + 2μ/r_p)|.
//!
//! The flyby is feasible when that r_p is at least the moon's mean radius plus the minimum
//! altitude. When it is not, the model flies at the minimum altitude (the largest turn there,
//! δmax) with the same periapsis burn, and buys the rest of the turn, δ - δmax, with an
//! impulse that rotates v∞ out outside the moon's sphere of influence,
//! 2 |v∞ out| sin((δ - δmax)/2): a bound, not an optimum, and such a flyby is marked
//! infeasible. No turn needed (v∞ in and v∞ out parallel) is r_p = ∞: the burn is
//! ||v∞ out| - |v∞ in||, far from the moon.

use crate::Vector3;

/// The moon of a flyby, as the flyby needs it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FlybyMoon {
    pub name: String,
    pub gm_km3_s2: f64,
    pub mean_radius_km: f64,
    pub min_altitude_km: f64,
}

/// One flyby, worked out.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Flyby {
    pub moon: String,
    pub v_inf_in_km_s: f64,
    pub v_inf_out_km_s: f64,
    /// The angle between v∞ in and v∞ out.
    pub turn_required_deg: f64,
    /// The largest turn at the minimum altitude (with the two v∞ magnitudes).
    pub turn_max_deg: f64,
    /// Whether the required turn is reached at or above the minimum altitude.
    pub feasible: bool,
    /// The periapsis altitude that gives the required turn, km (below the minimum, or
    /// negative, inside the moon, when infeasible; None: no turn needed, r_p = ∞).
    pub periapsis_altitude_km: Option<f64>,
    /// The periapsis burn matching |v∞ in| to |v∞ out|, km/s.
    pub dv_periapsis_km_s: f64,
    /// The impulse for the turn beyond δmax, km/s (0 when feasible).
    pub dv_extra_turn_km_s: f64,
    /// Their sum, km/s.
    pub dv_km_s: f64,
}

/// The turn of a powered flyby at periapsis radius `rp_km`, rad.
pub fn turn_rad(gm: f64, rp_km: f64, v_in_km_s: f64, v_out_km_s: f64) -> f64 {
    let half = |v: f64| (1.0 / (1.0 + rp_km * v * v / gm)).asin();
    half(v_in_km_s) + half(v_out_km_s)
}

/// The periapsis radius whose turn is `turn` (0 < turn < π), km.
fn radius_for_turn(gm: f64, turn: f64, v_in: f64, v_out: f64) -> f64 {
    // ln r_p from far inside any moon to far outside any sphere of influence.
    let (mut lo, mut hi) = ((1e-9_f64).ln(), (1e15_f64).ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        // The turn falls as r_p grows.
        if turn_rad(gm, mid.exp(), v_in, v_out) > turn {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// The periapsis burn between hyperbolas of `v_in` and `v_out` at `rp_km`, km/s.
fn periapsis_dv(gm: f64, rp_km: f64, v_in: f64, v_out: f64) -> f64 {
    let esc = 2.0 * gm / rp_km;
    ((v_out * v_out + esc).sqrt() - (v_in * v_in + esc).sqrt()).abs()
}

/// The flyby of `moon` with the given v∞ vectors (km/s, relative to the moon).
pub fn flyby(moon: &FlybyMoon, v_inf_in: &Vector3<f64>, v_inf_out: &Vector3<f64>) -> Flyby {
    let gm = moon.gm_km3_s2;
    let (a, b) = (v_inf_in.norm(), v_inf_out.norm());
    let rp_min = moon.mean_radius_km + moon.min_altitude_km;
    let turn = if a > 0.0 && b > 0.0 {
        (v_inf_in.dot(v_inf_out) / (a * b)).clamp(-1.0, 1.0).acos()
    } else {
        0.0
    };
    let turn_max = turn_rad(gm, rp_min, a, b);
    // Below 1e-12 rad the hyperbola's periapsis is beyond any sphere of influence.
    let rp = (turn > 1e-12).then(|| radius_for_turn(gm, turn, a, b));
    let feasible = rp.is_none_or(|r| r >= rp_min);
    let (dv_periapsis, dv_extra) = match rp {
        None => ((b - a).abs(), 0.0),
        Some(r) if feasible => (periapsis_dv(gm, r, a, b), 0.0),
        Some(_) => (
            periapsis_dv(gm, rp_min, a, b),
            2.0 * b * (0.5 * (turn - turn_max)).sin(),
        ),
    };
    Flyby {
        moon: moon.name.clone(),
        v_inf_in_km_s: a,
        v_inf_out_km_s: b,
        turn_required_deg: turn.to_degrees(),
        turn_max_deg: turn_max.to_degrees(),
        feasible,
        periapsis_altitude_km: rp.map(|r| r - moon.mean_radius_km),
        dv_periapsis_km_s: dv_periapsis,
        dv_extra_turn_km_s: dv_extra,
        dv_km_s: dv_periapsis + dv_extra,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn europa() -> FlybyMoon {
        FlybyMoon {
            name: "Europa".into(),
            gm_km3_s2: 3202.74,
            mean_radius_km: 1560.8,
            min_altitude_km: 100.0,
        }
    }

    /// v∞ of `v` km/s turned by `deg` degrees in the xy plane.
    fn turned(v: f64, deg: f64) -> Vector3<f64> {
        let d = deg.to_radians();
        Vector3::new(v * d.cos(), v * d.sin(), 0.0)
    }

    /// Worked by hand: Europa, μ = 3202.74 km³/s², r_p = 1560.8 + 100 = 1660.8 km, v∞ = 4 km/s.
    /// r_p v∞²/μ = 1660.8 * 16 / 3202.74 = 8.296896, so e = 9.296896 and
    /// δmax = 2 asin(1/9.296896) = 2 * 6.174840 deg = 12.34968 deg.
    #[test]
    fn the_largest_unpowered_turn_matches_the_hand_worked_value() {
        let f = flyby(&europa(), &turned(4.0, 0.0), &turned(4.0, 10.0));
        assert!(
            (f.turn_max_deg - 12.34968).abs() < 1e-4,
            "{}",
            f.turn_max_deg
        );
        assert!((f.turn_required_deg - 10.0).abs() < 1e-9);
        assert!(f.feasible);
        // Equal magnitudes: no burn; the altitude of a 10-degree turn is r_p - R with
        // r_p = μ/v∞² (1/sin(5 deg) - 1) = 200.17125 * 10.473713 = 2096.5354 km.
        assert!(f.dv_km_s.abs() < 1e-12);
        let alt = 3202.74 / 16.0 * (1.0 / 5.0_f64.to_radians().sin() - 1.0) - 1560.8;
        assert!(
            (f.periapsis_altitude_km.unwrap() - alt).abs() < 1e-6,
            "{alt}"
        );
        assert!((alt - 535.735).abs() < 1e-2, "{alt}");
    }

    /// Worked by hand: v∞ in 4.0, v∞ out 4.3 km/s, 30 degrees required, at Europa.
    /// At r_p = 1660.8 km: e_in = 9.296896, e_out = 1 + 1660.8 * 18.49 / 3202.74 = 10.588100,
    /// δmax = asin(1/9.296896) + asin(1/10.588100) = 6.174840 + 5.419414 = 11.594254 deg: too
    /// small, so the flyby is infeasible. Periapsis burn there: 2μ/r_p = 3.856864,
    /// sqrt(18.49 + 3.856864) - sqrt(16 + 3.856864) = 4.727247 - 4.456104 = 0.271143 km/s;
    /// the turn left, 30 - 11.594254 = 18.405746 deg, costs 2 * 4.3 * sin(9.202873 deg)
    /// = 1.375404 km/s: 1.646547 km/s in all.
    #[test]
    fn a_powered_flyby_beyond_the_largest_turn_costs_the_hand_worked_dv() {
        let f = flyby(&europa(), &turned(4.0, 0.0), &turned(4.3, 30.0));
        assert!(!f.feasible);
        assert!(
            (f.turn_max_deg - 11.594254).abs() < 1e-5,
            "{}",
            f.turn_max_deg
        );
        assert!((f.dv_periapsis_km_s - 0.271143).abs() < 1e-6, "{f:?}");
        assert!((f.dv_extra_turn_km_s - 1.375404).abs() < 1e-6, "{f:?}");
        assert!((f.dv_km_s - 1.646547).abs() < 1e-6, "{f:?}");
        // The altitude that would give 30 degrees is below the minimum (inside Europa).
        assert!(f.periapsis_altitude_km.unwrap() < 100.0);
    }

    #[test]
    fn a_feasible_powered_flyby_burns_at_the_radius_of_its_turn() {
        let m = europa();
        let f = flyby(&m, &turned(4.0, 0.0), &turned(4.3, 8.0));
        assert!(f.feasible && f.dv_extra_turn_km_s == 0.0);
        let rp = f.periapsis_altitude_km.unwrap() + m.mean_radius_km;
        assert!((turn_rad(m.gm_km3_s2, rp, 4.0, 4.3).to_degrees() - 8.0).abs() < 1e-9);
        assert!((f.dv_km_s - periapsis_dv(m.gm_km3_s2, rp, 4.0, 4.3)).abs() < 1e-15);
        // Less than the 0.3 km/s a burn far from the moon would take: the Oberth effect.
        assert!(f.dv_km_s < 0.3 && f.dv_km_s > 0.0);
    }

    #[test]
    fn no_turn_means_a_burn_far_away() {
        let f = flyby(&europa(), &turned(4.0, 20.0), &turned(4.5, 20.0));
        assert!(f.feasible);
        assert_eq!(f.periapsis_altitude_km, None);
        assert!((f.dv_km_s - 0.5).abs() < 1e-12);
        let z = flyby(&europa(), &Vector3::zeros(), &turned(1.0, 0.0));
        assert!((z.dv_km_s - 1.0).abs() < 1e-12 && z.turn_required_deg == 0.0);
    }
}
