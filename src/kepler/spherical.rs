//! Spherical coordinates of a vector: (magnitude, azimuth, elevation).
//!
//! Convention (the (magnitude, azimuth, elevation) triple of Yang et al. 2022, §III, whose
//! network inputs and outputs are vectors in this form):
//! azimuth = atan2(y, x) wrapped to [0, 2 pi), elevation = asin(z / |v|) in [-pi/2, pi/2]
//! (computed as atan2(z, hypot(x, y)), which is the same angle without the loss of precision
//! of asin near the poles). The zero vector maps to [0, 0, 0]. Units: the magnitude keeps the
//! vector's unit; angles in rad.

use crate::Vector3;
use std::f64::consts::TAU;

/// (magnitude, azimuth in [0, 2 pi), elevation in [-pi/2, pi/2]) of `v`; the zero vector gives
/// [0, 0, 0]. Non-finite components give non-finite output.
pub fn to_spherical(v: &Vector3<f64>) -> [f64; 3] {
    let rho = v.x.hypot(v.y);
    let mag = rho.hypot(v.z);
    if mag == 0.0 {
        return [0.0, 0.0, 0.0];
    }
    let mut az = v.y.atan2(v.x);
    if az < 0.0 {
        az += TAU;
    }
    if az >= TAU {
        az = 0.0;
    }
    // atan2 of -0.0 is -0.0; report +0.
    [mag, az + 0.0, v.z.atan2(rho)]
}

/// The vector with spherical coordinates `s` = [magnitude, azimuth, elevation].
pub fn from_spherical(s: &[f64; 3]) -> Vector3<f64> {
    let (se, ce) = s[2].sin_cos();
    let (sa, ca) = s[1].sin_cos();
    Vector3::new(s[0] * ce * ca, s[0] * ce * sa, s[0] * se)
}
