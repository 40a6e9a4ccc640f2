//! The catalogue of moons: bodies with mass and size, usable as tour endpoints and flyby
//! targets, on orbits from published mean elements where they were found.
//!
//! Sources (numbers only):
//! - Orbits: JPL Solar System Dynamics, "Planetary Satellite Mean Orbital Parameters"
//!   (ssd.jpl.nasa.gov/?sat_elem, now ssd.jpl.nasa.gov/sats/elem/): a, e, ω, M, i, node, the
//!   mean motion n and the apsidal and nodal precession periods Pw, Pnode, with the reference
//!   plane of each table. Galilean moons: "mean orbital elements referred to the local Laplace
//!   planes", epoch 1997 Jan 16.00 TT, with each Laplace plane's pole (R.A., Dec., ICRF).
//!   Phobos and Deimos: the same kind of table, epoch 1950 Jan 1.00 TT (solution MAR080). The
//!   Moon: "mean ecliptic orbital elements", epoch 2000 Jan 1.50 TT (DE405/LE405).
//! - GM and mean radius: JPL Solar System Dynamics planetary satellite physical parameters
//!   (ssd.jpl.nasa.gov/sats/phys_par); the Galilean GMs to the digits of the JUP309 satellite
//!   ephemeris header (R. A. Jacobson, 2013), the Saturnian ones of Jacobson et al. (2006).
//! - Planet poles (for the body's equatorial frame): IAU WGCCRE (Archinal et al. 2011, 2018),
//!   at J2000, their slow drift (Jupiter 0.0065 deg per century) left out.
//!
//! Saturn's moons (Enceladus, Rhea, Titan) and Triton: their mean-element tables were not
//! found in the sources searched, so they keep the circular model (radius, sidereal period,
//! inclination to the equator, and an arbitrary phase at the scenario epoch, spread so that
//! the shipped tours have sensible geometry). Their GM and radius are catalogued.
//!
//! The model of a moon with mean elements: a precessing ellipse. At TDB time t, with
//! dt = t - epoch, M = M0 + n dt, ω = ω0 + 2π dt / Pw, node = node0 - 2π dt / Pnode (the
//! apsides advance and the nodes regress, as J2 and the Sun make them for these prograde
//! moons; the Moon's periods, 5.997 and 18.600 years, are exactly that pair), a and e and i
//! fixed. Kepler's equation gives the position in the reference plane, whose x axis is the
//! plane's ascending node on the ICRF equator (the tables' convention); the position is then
//! rotated into the body's equatorial frame, whose z axis is the planet's pole and x axis the
//! equator's ascending node on the ICRF equator (IAU convention). For Earth that frame is the
//! ICRF itself (mean equator and equinox of J2000, pole precession left out). The velocity is
//! the exact time derivative of that position (Kepler motion at rate n plus the rotations of
//! ω and node). The tables warn that mean elements are no ephemeris: they drop the short
//! periodic terms and the resonances' librations, so a position is good to a few hundred km
//! near the tables' epoch and drifts away from it. They give no validity span: the tool
//! warns beyond [`VALIDITY_YEARS`] of the elements' epoch.

use super::time::tt_date_tdb_s;
use crate::Vector3;
use crate::kepler::elements::mean_to_true_anomaly;
use nalgebra::Matrix3;
use std::f64::consts::TAU;

/// How far from the elements' epoch their positions are trusted, Julian years. The tables
/// state no span; a century keeps the precession-only drift a small part of an orbit for the
/// Galilean moons (the tool's choice, named in the warning).
pub const VALIDITY_YEARS: f64 = 100.0;
/// Default smallest flyby altitude, km: the common planning value of Jovian tour studies.
pub const DEFAULT_MIN_FLYBY_ALTITUDE_KM: f64 = 100.0;

const DAY_S: f64 = 86_400.0;
const JULIAN_YEAR_S: f64 = 365.25 * DAY_S;

/// A moon: a body with mass and size on its orbit about its planet.
#[derive(Clone, Debug, PartialEq)]
pub struct Moon {
    /// Name, capitalised as usual ("Europa").
    pub name: String,
    /// The lower-case name of the body it orbits.
    pub body: String,
    /// Gravitational parameter, km^3/s^2 (None: unknown, a scenario's added moon; no flyby).
    pub gm_km3_s2: Option<f64>,
    /// Mean radius, km (None: unknown; no flyby).
    pub mean_radius_km: Option<f64>,
    /// Lowest flyby periapsis altitude above the mean radius, km.
    pub min_flyby_altitude_km: f64,
    pub orbit: MoonOrbit,
    /// The scenario epoch, TDB s past J2000: what [`Moon::state_at`]'s offsets count from
    /// (a circular orbit's phase is at this epoch).
    pub epoch_tdb_s: f64,
}

/// How a moon moves.
#[derive(Clone, Debug, PartialEq)]
pub enum MoonOrbit {
    /// A precessing ellipse from published mean elements.
    MeanElements(MeanElements),
    /// Uniform motion on a circle (no elements found, or a scenario's circular keys).
    Circular(CircularOrbit),
}

/// A circle of radius `radius_km` in a plane inclined by `inclination_rad` to the body's
/// equator with its ascending node at `raan_rad`; `phase_rad` is the argument of latitude at
/// the scenario epoch. An inclination above 90 degrees is a retrograde orbit (Triton).
#[derive(Clone, Debug, PartialEq)]
pub struct CircularOrbit {
    pub radius_km: f64,
    /// Sidereal period, s (the speed is 2 pi radius / period).
    pub period_s: f64,
    pub inclination_rad: f64,
    pub raan_rad: f64,
    pub phase_rad: f64,
}

/// Mean elements of one table row, in radians, seconds and km.
#[derive(Clone, Debug, PartialEq)]
pub struct MeanElements {
    /// The table, as cited in the module header.
    pub source: &'static str,
    /// The elements' epoch, TDB s past J2000.
    pub epoch_tdb_s: f64,
    pub a_km: f64,
    pub e: f64,
    pub argp_rad: f64,
    pub mean_anomaly_rad: f64,
    /// Inclination to the reference plane.
    pub i_rad: f64,
    /// Ascending node on the reference plane, from the plane's node on the ICRF equator.
    pub node_rad: f64,
    pub mean_motion_rad_s: f64,
    /// dω/dt (> 0: the apsides advance).
    pub argp_rate_rad_s: f64,
    /// d node/dt (< 0: the nodes regress).
    pub node_rate_rad_s: f64,
    /// Rotation from the reference plane's frame to the body's equatorial frame.
    pub to_body: Matrix3<f64>,
}

/// Rows of unit vectors (x, y, z) of the frame whose z axis is the pole (RA, Dec) and whose
/// x axis is the pole's equator's ascending node on the ICRF equator: ICRF to that frame.
pub fn frame_from_pole(ra_deg: f64, dec_deg: f64) -> Matrix3<f64> {
    let (sa, ca) = ra_deg.to_radians().sin_cos();
    let (sd, cd) = dec_deg.to_radians().sin_cos();
    let z = Vector3::new(cd * ca, cd * sa, sd);
    // The node is 90 degrees east of the pole's right ascension on the ICRF equator.
    let x = Vector3::new(-sa, ca, 0.0);
    let y = z.cross(&x);
    Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()])
}

/// The pole (RA, Dec, degrees, ICRF) of a body's equator, for the bodies with element moons.
/// Earth's is the ICRF pole, with RA -90 so that the frame's x axis is the ICRF's.
fn planet_pole_deg(body: &str) -> Option<(f64, f64)> {
    match body {
        "jupiter" => Some((268.056_595, 64.495_303)),
        "mars" => Some((317.681_43, 52.886_50)),
        "earth" => Some((-90.0, 90.0)),
        _ => None,
    }
}

/// The rotation from a body's equatorial frame (the frame of every state of the tool) to the
/// ICRF, for the bodies whose frame is tied to the ICRF by their IAU pole (Jupiter, Mars,
/// Earth, where it is the identity); `None` for the others, whose frame has no defined
/// orientation in the ICRF (their moons' phases are arbitrary).
pub fn body_to_icrf(body: &str) -> Option<Matrix3<f64>> {
    planet_pole_deg(&body.to_ascii_lowercase())
        .map(|(ra, dec)| frame_from_pole(ra, dec).transpose())
}

/// Obliquity of the ecliptic at J2000, degrees (IAU 2006): the Moon's table is ecliptic.
const OBLIQUITY_J2000_DEG: f64 = 23.439_279;

/// One table row: body, name, a km, e, ω, M, i, node (deg), n (deg/day), Pw, Pnode (years),
/// reference-plane pole RA, Dec (deg), epoch (TT year, month, day, hour), table.
type ElementRow = (
    &'static str,
    &'static str,
    [f64; 9],
    (f64, f64),
    (i32, u8, u8, u8),
    &'static str,
);

const LAPLACE_1997: &str = "JPL SSD mean elements, local Laplace planes, epoch 1997 Jan 16.00 TT";
const LAPLACE_1950: &str =
    "JPL SSD mean elements, local Laplace planes, epoch 1950 Jan 1.00 TT (MAR080)";
const ECLIPTIC_2000: &str = "JPL SSD mean ecliptic elements, epoch 2000 Jan 1.50 TT (DE405/LE405)";

const ELEMENTS: [ElementRow; 7] = [
    (
        "jupiter",
        "Io",
        [
            421_800.0,
            0.0041,
            84.129,
            342.021,
            0.036,
            43.977,
            203.488_958_3,
            1.625,
            7.420,
        ],
        (268.057, 64.495),
        (1997, 1, 16, 0),
        LAPLACE_1997,
    ),
    (
        "jupiter",
        "Europa",
        [
            671_100.0,
            0.0094,
            88.970,
            171.016,
            0.466,
            219.106,
            101.374_724_2,
            1.394,
            30.184,
        ],
        (268.084, 64.506),
        (1997, 1, 16, 0),
        LAPLACE_1997,
    ),
    (
        "jupiter",
        "Ganymede",
        [
            1_070_400.0,
            0.0013,
            192.417,
            317.540,
            0.177,
            63.552,
            50.317_607_2,
            63.549,
            132.654,
        ],
        (268.168, 64.543),
        (1997, 1, 16, 0),
        LAPLACE_1997,
    ),
    (
        "jupiter",
        "Callisto",
        [
            1_882_700.0,
            0.0074,
            52.643,
            181.408,
            0.192,
            298.848,
            21.571_072_8,
            205.75,
            338.82,
        ],
        (268.639, 64.749),
        (1997, 1, 16, 0),
        LAPLACE_1997,
    ),
    (
        "earth",
        "Moon",
        [
            384_400.0, 0.0554, 318.15, 135.27, 5.16, 125.08, 13.176_358, 5.997, 18.600,
        ],
        // The ecliptic's pole: its node on the ICRF equator is the equinox (RA 0).
        (270.0, 90.0 - OBLIQUITY_J2000_DEG),
        (2000, 1, 1, 12),
        ECLIPTIC_2000,
    ),
    (
        "mars",
        "Phobos",
        [
            9_376.0,
            0.0151,
            150.057,
            91.059,
            1.075,
            207.784,
            1_128.844_756_9,
            1.1316,
            2.2617,
        ],
        (317.671, 52.893),
        (1950, 1, 1, 0),
        LAPLACE_1950,
    ),
    (
        "mars",
        "Deimos",
        [
            23_458.0,
            0.0002,
            260.729,
            325.329,
            1.788,
            24.525,
            285.161_879_0,
            27.3703,
            54.5367,
        ],
        (316.657, 53.529),
        (1950, 1, 1, 0),
        LAPLACE_1950,
    ),
];

/// (body, name, GM km^3/s^2, mean radius km, lowest flyby altitude km), in catalogue order.
const PHYSICAL: [(&str, &str, f64, f64, f64); 11] = [
    ("jupiter", "Io", 5_959.924, 1_821.6, 100.0),
    ("jupiter", "Europa", 3_202.740, 1_560.8, 100.0),
    ("jupiter", "Ganymede", 9_887.820, 2_631.2, 100.0),
    ("jupiter", "Callisto", 7_179.305, 2_410.3, 100.0),
    ("saturn", "Enceladus", 7.209_6, 252.1, 100.0),
    ("saturn", "Rhea", 153.941_6, 763.8, 100.0),
    // Titan's atmosphere: Cassini's lowest Titan passes were about 880 km up.
    ("saturn", "Titan", 8_978.135_6, 2_574.7, 880.0),
    ("earth", "Moon", 4_902.800, 1_737.4, 100.0),
    ("mars", "Phobos", 7.087e-4, 11.1, 100.0),
    ("mars", "Deimos", 9.62e-5, 6.2, 100.0),
    ("neptune", "Triton", 1_427.6, 1_352.6, 100.0),
];

/// The circular model of the moons without elements: (body, name, radius km, period d,
/// inclination to the equator deg, phase deg at the scenario epoch).
const CIRCULAR: [(&str, &str, f64, f64, f64, f64); 4] = [
    ("saturn", "Enceladus", 237_948.0, 1.370_218, 0.02, 0.0),
    ("saturn", "Rhea", 527_108.0, 4.518_212, 0.35, 120.0),
    ("saturn", "Titan", 1_221_870.0, 15.945_421, 0.35, 240.0),
    ("neptune", "Triton", 354_759.0, 5.876_854, 156.885, 0.0),
];

fn mean_elements(row: &ElementRow) -> Option<MeanElements> {
    let (body, _, x, (pra, pdec), (y, mo, d, h), source) = *row;
    let (bra, bdec) = planet_pole_deg(body)?;
    // Reference plane frame -> ICRF -> body equator.
    let to_body = frame_from_pole(bra, bdec) * frame_from_pole(pra, pdec).transpose();
    Some(MeanElements {
        source,
        epoch_tdb_s: tt_date_tdb_s(y, mo, d, h),
        a_km: x[0],
        e: x[1],
        argp_rad: x[2].to_radians(),
        mean_anomaly_rad: x[3].to_radians(),
        i_rad: x[4].to_radians(),
        node_rad: x[5].to_radians(),
        mean_motion_rad_s: x[6].to_radians() / DAY_S,
        argp_rate_rad_s: TAU / (x[7] * JULIAN_YEAR_S),
        node_rate_rad_s: -TAU / (x[8] * JULIAN_YEAR_S),
        to_body,
    })
}

/// The built-in moons of `body` (lower-case name), in catalogue order, for a scenario epoch of
/// J2000 TDB (a scenario without `epoch`).
pub fn builtin_moons(body: &str) -> Vec<Moon> {
    builtin_moons_at(body, 0.0)
}

/// The built-in moons of `body` (lower-case name), in catalogue order, with the scenario
/// epoch `epoch_tdb_s` (TDB s past J2000).
pub fn builtin_moons_at(body: &str, epoch_tdb_s: f64) -> Vec<Moon> {
    PHYSICAL
        .iter()
        .filter(|p| p.0 == body)
        .filter_map(|&(b, name, gm, radius, alt)| {
            let elements = ELEMENTS
                .iter()
                .find(|r| r.0 == b && r.1 == name)
                .and_then(mean_elements);
            let orbit = match elements {
                Some(el) => MoonOrbit::MeanElements(el),
                None => {
                    let &(_, _, r, p, i, ph) = CIRCULAR.iter().find(|c| c.0 == b && c.1 == name)?;
                    MoonOrbit::Circular(CircularOrbit {
                        radius_km: r,
                        period_s: p * DAY_S,
                        inclination_rad: i.to_radians(),
                        raan_rad: 0.0,
                        phase_rad: ph.to_radians(),
                    })
                }
            };
            Some(Moon {
                name: name.to_string(),
                body: b.to_string(),
                gm_km3_s2: Some(gm),
                mean_radius_km: Some(radius),
                min_flyby_altitude_km: alt,
                orbit,
                epoch_tdb_s,
            })
        })
        .collect()
}

/// Wraps an angle into [0, 2 pi).
fn wrap(x: f64) -> f64 {
    x.rem_euclid(TAU)
}

impl MeanElements {
    /// Position (km) and velocity (km/s) at `tdb_s` (TDB s past J2000), body frame.
    pub fn state_at_tdb(&self, tdb_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let dt = tdb_s - self.epoch_tdb_s;
        let m = wrap(self.mean_anomaly_rad + self.mean_motion_rad_s * dt);
        let w = wrap(self.argp_rad + self.argp_rate_rad_s * dt);
        let node = wrap(self.node_rad + self.node_rate_rad_s * dt);
        let e = self.e;
        // e < 0.06 for every catalogue row: the anomaly always converts.
        let nu = mean_to_true_anomaly(m, e).unwrap_or(m);
        let p = self.a_km * (1.0 - e * e);
        let r = p / (1.0 + e * nu.cos());
        // Perifocal position and Kepler velocity, with n as the rate of M.
        let (sn, cn) = nu.sin_cos();
        let h = self.mean_motion_rad_s * self.a_km * self.a_km * (1.0 - e * e).sqrt();
        let pos_pf = Vector3::new(r * cn, r * sn, 0.0);
        let vel_pf = Vector3::new(-h / p * sn, h / p * (e + cn), 0.0);
        let rot = rz(node) * rx(self.i_rad) * rz(w);
        let r_ref = rot * pos_pf;
        // d/dt of Rz(node) Rx(i) Rz(w) p(t): the Kepler velocity, plus w's turn about the
        // orbit normal and the node's about the plane's pole.
        let normal = rz(node) * rx(self.i_rad) * Vector3::z();
        let v_ref = rot * vel_pf
            + self.argp_rate_rad_s * normal.cross(&r_ref)
            + self.node_rate_rad_s * Vector3::z().cross(&r_ref);
        (self.to_body * r_ref, self.to_body * v_ref)
    }

    /// Years between `tdb_s` and the elements' epoch.
    pub fn years_from_epoch(&self, tdb_s: f64) -> f64 {
        (tdb_s - self.epoch_tdb_s) / JULIAN_YEAR_S
    }
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

impl CircularOrbit {
    /// Position and velocity `t_s` after the scenario epoch, body frame.
    pub fn state_at(&self, t_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let n = TAU / self.period_s;
        let u = self.phase_rad + n * t_s;
        let (su, cu) = u.sin_cos();
        let (so, co) = self.raan_rad.sin_cos();
        let (si, ci) = self.inclination_rad.sin_cos();
        // In-plane unit vectors: node direction p and its 90-degree advance q.
        let p = Vector3::new(co, so, 0.0);
        let q = Vector3::new(-so * ci, co * ci, si);
        let r = self.radius_km * (cu * p + su * q);
        let v = self.radius_km * n * (-su * p + cu * q);
        (r, v)
    }

    /// The circle through the state (r, v) at the scenario epoch: its plane, and r's argument
    /// of latitude, with the given radius and period (a moon whose circular keys a scenario
    /// overrides starts from where its elements put it).
    pub fn through(r: &Vector3<f64>, v: &Vector3<f64>, radius_km: f64, period_s: f64) -> Self {
        let h = r.cross(v);
        let inclination_rad = (h.z / h.norm()).clamp(-1.0, 1.0).acos();
        let node = Vector3::z().cross(&h);
        let raan_rad = if node.norm() > 1e-12 * h.norm() {
            wrap(node.y.atan2(node.x))
        } else {
            0.0
        };
        let (so, co) = raan_rad.sin_cos();
        let p = Vector3::new(co, so, 0.0);
        let q = h.normalize().cross(&p);
        CircularOrbit {
            radius_km,
            period_s,
            inclination_rad,
            raan_rad,
            phase_rad: wrap(r.dot(&q).atan2(r.dot(&p))),
        }
    }
}

impl Moon {
    /// Position (km) and velocity (km/s) at `epoch_s` seconds past the scenario epoch, in the
    /// body's equatorial inertial frame.
    pub fn state_at(&self, epoch_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        match &self.orbit {
            MoonOrbit::MeanElements(el) => el.state_at_tdb(self.epoch_tdb_s + epoch_s),
            MoonOrbit::Circular(c) => c.state_at(epoch_s),
        }
    }

    /// The orbit's size, km: the semi-major axis or the circle's radius.
    pub fn orbit_radius_km(&self) -> f64 {
        match &self.orbit {
            MoonOrbit::MeanElements(el) => el.a_km,
            MoonOrbit::Circular(c) => c.radius_km,
        }
    }

    /// The orbit's period, s (2 pi / n for elements).
    pub fn period_s(&self) -> f64 {
        match &self.orbit {
            MoonOrbit::MeanElements(el) => TAU / el.mean_motion_rad_s,
            MoonOrbit::Circular(c) => c.period_s,
        }
    }

    /// How the orbit is modelled, in words (for `check`).
    pub fn model(&self) -> String {
        match &self.orbit {
            MoonOrbit::MeanElements(el) => el.source.to_string(),
            MoonOrbit::Circular(_) => "circular orbit".to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::time::Date;

    fn moon(body: &str, name: &str, epoch: f64) -> Moon {
        builtin_moons_at(body, epoch)
            .into_iter()
            .find(|m| m.name == name)
            .unwrap()
    }

    /// The JPL mean-element formula, written out from the table's numbers: Europa at
    /// 2031-07-04T12:00:00Z, computed without the module's matrices or its Kepler solver.
    #[test]
    fn europa_at_a_date_follows_the_mean_element_formula() {
        let date = Date::parse("2031-07-04T12:00:00Z").unwrap();
        let europa = moon("jupiter", "Europa", date.tdb_s);
        let (r, _) = europa.state_at(0.0);

        // Table row: a 671100 km, e 0.0094, w 88.970, M 171.016, i 0.466, node 219.106 deg,
        // n 101.3747242 deg/day, Pw 1.394 yr, Pnode 30.184 yr; Laplace pole RA 268.084,
        // Dec 64.506; epoch 1997 Jan 16.00 TT (JD 2450464.5). Jupiter's pole: RA 268.056595,
        // Dec 64.495303.
        let epoch = tt_date_tdb_s(1997, 1, 16, 0);
        let dt_d = (date.tdb_s - epoch) / 86_400.0;
        let yr = 365.25;
        let m = (171.016 + 101.374_724_2 * dt_d).to_radians();
        let w = (88.970 + 360.0 * dt_d / (1.394 * yr)).to_radians();
        let node = (219.106 - 360.0 * dt_d / (30.184 * yr)).to_radians();
        let (a, e, i) = (671_100.0_f64, 0.0094_f64, 0.466_f64.to_radians());
        // Kepler's equation E - e sin E = M by fixed-point iteration.
        let mut ecc = m;
        for _ in 0..100 {
            ecc = m + e * ecc.sin();
        }
        let nu = 2.0 * ((1.0 + e).sqrt() * (ecc / 2.0).tan()).atan2((1.0 - e).sqrt());
        let rr = a * (1.0 - e * ecc.cos());
        let u = w + nu;
        // Position in the Laplace frame (x: the plane's node on the ICRF equator).
        let xl = rr * (node.cos() * u.cos() - node.sin() * u.sin() * i.cos());
        let yl = rr * (node.sin() * u.cos() + node.cos() * u.sin() * i.cos());
        let zl = rr * (u.sin() * i.sin());
        // Laplace frame axes in ICRF: x = node at RA + 90, z = the pole, y = z cross x.
        let axes = |ra: f64, dec: f64| {
            let (ra, dec) = (ra.to_radians(), dec.to_radians());
            let z = [dec.cos() * ra.cos(), dec.cos() * ra.sin(), dec.sin()];
            let x = [-ra.sin(), ra.cos(), 0.0];
            let y = [
                z[1] * x[2] - z[2] * x[1],
                z[2] * x[0] - z[0] * x[2],
                z[0] * x[1] - z[1] * x[0],
            ];
            [x, y, z]
        };
        let l = axes(268.084, 64.506);
        let icrf: Vec<f64> = (0..3)
            .map(|k| xl * l[0][k] + yl * l[1][k] + zl * l[2][k])
            .collect();
        let j = axes(268.056_595, 64.495_303);
        let body: Vec<f64> = (0..3)
            .map(|k| (0..3).map(|c| j[k][c] * icrf[c]).sum())
            .collect();
        for k in 0..3 {
            assert!(
                (r[k] - body[k]).abs() < 1e-6,
                "{k}: {} vs {}",
                r[k],
                body[k]
            );
        }
        // Europa is 0.47 deg from the Laplace plane, which is 0.016 deg from the equator.
        assert!((r.z / r.norm()).abs() < 0.5_f64.to_radians().sin());
    }

    #[test]
    fn the_velocity_is_the_derivative_of_the_position() {
        for (body, name) in [
            ("jupiter", "Io"),
            ("jupiter", "Callisto"),
            ("earth", "Moon"),
            ("mars", "Phobos"),
            ("saturn", "Titan"),
        ] {
            // A scenario epoch near J2000, so that 1 s steps are not lost to the rounding of
            // the TDB count (its ulp is 1e-7 s at 1e9 s).
            let m = moon(body, name, 1e6);
            let (_, v) = m.state_at(1000.0);
            let h = 1.0;
            let (rp, _) = m.state_at(1000.0 + h);
            let (rm, _) = m.state_at(1000.0 - h);
            let fd = (rp - rm) / (2.0 * h);
            assert!((fd - v).norm() < 1e-7 * v.norm(), "{name}: {fd} vs {v}");
        }
    }

    #[test]
    fn every_catalogue_moon_has_mass_size_and_a_sensible_orbit() {
        for body in ["jupiter", "saturn", "earth", "mars", "neptune"] {
            let mu = crate::Body::builtin(body).unwrap().mu_km3_s2;
            let moons = builtin_moons(body);
            assert!(!moons.is_empty());
            for m in moons {
                assert!(m.gm_km3_s2.unwrap() > 0.0 && m.mean_radius_km.unwrap() > 0.0);
                let (r, v) = m.state_at(0.0);
                // Near the two-body circular speed at the orbit's size (e < 0.06).
                let circular = (mu / m.orbit_radius_km()).sqrt();
                assert!((v.norm() / circular - 1.0).abs() < 0.07, "{}", m.name);
                assert!(
                    (r.norm() / m.orbit_radius_km() - 1.0).abs() < 0.06,
                    "{}",
                    m.name
                );
            }
        }
    }

    #[test]
    fn the_moon_is_inclined_to_earths_equator_by_the_obliquity_plus_or_minus_5_deg() {
        // Over a nodal period the Moon's inclination to the equator runs from 23.44 - 5.16
        // to 23.44 + 5.16 degrees.
        let m = moon("earth", "Moon", 0.0);
        let (mut lo, mut hi) = (90.0_f64, 0.0_f64);
        for k in 0..200 {
            let (r, v) = m.state_at(k as f64 * 18.6 * JULIAN_YEAR_S / 200.0);
            let h = r.cross(&v);
            let i = (h.z / h.norm()).acos().to_degrees();
            lo = lo.min(i);
            hi = hi.max(i);
        }
        assert!(
            (lo - 18.28).abs() < 0.1 && (hi - 28.60).abs() < 0.1,
            "{lo} {hi}"
        );
    }

    #[test]
    fn triton_is_retrograde_and_the_others_prograde() {
        let triton = &builtin_moons("neptune")[0];
        let (r, v) = triton.state_at(100.0);
        assert!(r.cross(&v).z < 0.0);
        for m in builtin_moons("jupiter") {
            let (r, v) = m.state_at(100.0);
            assert!(r.cross(&v).z > 0.0, "{}", m.name);
        }
    }

    #[test]
    fn a_circle_through_a_state_passes_through_it() {
        let io = moon("jupiter", "Io", 3e8);
        let (r, v) = io.state_at(0.0);
        let c = CircularOrbit::through(&r, &v, r.norm(), io.period_s());
        let (rc, vc) = c.state_at(0.0);
        assert!((rc - r).norm() < 1e-6 * r.norm());
        assert!(vc.normalize().dot(&v.normalize()) > 0.99);
    }
}
