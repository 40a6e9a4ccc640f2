//! Sample forms: how a (departure, Keplerian guess, miss, tof) case becomes network inputs,
//! and how the network's outputs become a velocity correction.
//!
//! `dv2-sph` is the paper's S_dv2-Sph (Yang et al. 2022, Eq. 7): inputs r0, v_d, drf each as
//! (magnitude, azimuth, elevation) and tof (10 values); outputs dv0 as (magnitude, azimuth,
//! elevation). Units km, km/s, s, rad. The magnitudes of the two small vectors, |drf| and |dv0|,
//! span five orders of magnitude (a few m/s typically, km/s near degenerate geometry), so they
//! enter as log10 of km and km/s — the paper's Sec. III.B names logarithms among its
//! pretreatments; standardisation then happens in the model.
//!
//! Azimuth wrap-around: J2 gravity is symmetric about the spin axis, so a case and its copy
//! rotated about z have the same solution rotated. We therefore evaluate every form in the frame
//! rotated about z so that r0 has azimuth 0: each azimuth is measured from r0's azimuth and
//! wrapped to [0, 2 pi). The r0 azimuth column is then identically 0 (kept so the form keeps the
//! paper's 10 columns; its standard deviation of 0 standardises to a constant), the velocity's
//! azimuth sits near pi/2 (prograde) or 3 pi/2 (retrograde), away from the cut at 0 (radially
//! outward), and the predicted dv0 is rotated back. The remaining cut, in the azimuths of drf and
//! dv0, is inherent to a spherical output; `dv2-rtn` avoids it.
//!
//! `dv2-rtn` (ours) is the same information in the departure orbit's local frame: unit vectors
//! R = r0/|r0|, N = (r0 x v_d)/|r0 x v_d|, T = N x R. Inputs: |r0|/R_body, |v_d| / sqrt(mu/R_body),
//! radial and transverse v_d components over |v_d|, the frame's z-components (R_z, T_z, N_z: the
//! orientation relative to the equator that J2 sees), drf in (R, T, N) over R_body, and tof/T
//! (T the Keplerian period of [r0, v_d]); 11 values. Outputs: dv0 in (R, T, N). It has no angles,
//! hence no wrap. The signed small components are compressed with asinh: drf as
//! asinh(drf_i / 10 km), dv0 as asinh(dv0_i / 1 m/s), linear below those scales and
//! logarithmic above, so the loss weighs relative accuracy across the whole range.
//!
//! `dv2-lin` (ours) adds physics to `dv2-rtn`: three more inputs, the two-body linearised
//! correction dv_lin = (d r_f / d v0)^-1 drf at [r0, v_d] (the first step of a Newton iteration
//! with the Keplerian Jacobian, in (R, T, N), asinh-compressed like dv0), and the output becomes
//! the residual dv0 - dv_lin. The network then learns only what J2 and the nonlinearity add to
//! a cheap analytic step, instead of the inverse sensitivity matrix itself.
//!
//! `dv2-line` (ours) is for the legs [`near_line`] picks: rf within a few Keplerian misses of
//! r0's line (transfer angles near 0 or 180 deg, mod 360). There span(r0, rf), hence the
//! Keplerian plane and both local frames above, is set by rf's small offset from the line, which
//! J2 moves by about as much, so the true plane may be tens of degrees away (dv0 of 0.5–7 km/s).
//! The form therefore uses a frame fixed by r0 and the spin axis alone: L1 = r0/|r0|,
//! L3 = the unit part of z normal to L1 (x when r0 is polar), L2 = L3 x L1. Inputs: |r0|/R_body,
//! |rf|/R_body, L1_z, rf's L1 component over |rf| (about +-1), rf's offset from the line in L2
//! and L3 (asinh of offset / 100 km), |v_d| / sqrt(mu/R_body), v_d's L1, L2, L3 components over
//! |v_d|, tof/T (T of [r0, v_d]) and drf in (L1, L2, L3) (asinh of drf_i / 10 km); 14 values.
//! Outputs: dv0 in (L1, L2, L3), asinh of dv0_i / 10 m/s.
//!
//! `dv2-any` (ours) is `dv2-lin` in the body's own units, for one network that serves any
//! oblate body: lengths in R, velocities in sqrt(mu/R), times in sqrt(R^3/mu). In those units
//! two-body + J2 motion depends on J2 alone, so the inputs are `dv2-lin`'s with drf compressed
//! as asinh(drf_i / (1e-4 R)) and the velocities as asinh(v_i / (2e-5 sqrt(mu/R))) (7.1 km and
//! 0.84 m/s at Jupiter, near `dv2-lin`'s fixed 10 km and 1 m/s), plus J2 itself; 15 values.
//! Outputs: the residual dv0 - dv_lin in (R, T, N), asinh of its components over the same
//! velocity scale.

use crate::Vector3;
use crate::body::Body;
use crate::kepler::j2_plane::line_frame;
use crate::kepler::to_spherical;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The sample forms a model can be trained on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SampleForm {
    /// The paper's S_dv2-Sph (10 inputs, 3 outputs).
    #[serde(rename = "dv2-sph")]
    Dv2Sph,
    /// Local-frame form (11 inputs, 3 outputs), see the module doc.
    #[serde(rename = "dv2-rtn")]
    Dv2Rtn,
    /// Local-frame form plus the two-body linearised correction (14 inputs, 3 outputs).
    #[serde(rename = "dv2-lin")]
    Dv2Lin,
    /// Frame of r0's line and the spin axis, for near-degenerate legs (14 inputs, 3 outputs).
    #[serde(rename = "dv2-line")]
    Dv2Line,
    /// `dv2-lin` in the body's units plus J2 (15 inputs, 3 outputs): one network for any body.
    #[serde(rename = "dv2-any")]
    Dv2Any,
}

impl SampleForm {
    pub const ALL: [SampleForm; 5] = [
        SampleForm::Dv2Sph,
        SampleForm::Dv2Rtn,
        SampleForm::Dv2Lin,
        SampleForm::Dv2Line,
        SampleForm::Dv2Any,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SampleForm::Dv2Sph => "dv2-sph",
            SampleForm::Dv2Rtn => "dv2-rtn",
            SampleForm::Dv2Lin => "dv2-lin",
            SampleForm::Dv2Line => "dv2-line",
            SampleForm::Dv2Any => "dv2-any",
        }
    }

    pub fn inputs(self) -> usize {
        match self {
            SampleForm::Dv2Sph => 10,
            SampleForm::Dv2Rtn => 11,
            SampleForm::Dv2Lin | SampleForm::Dv2Line => 14,
            SampleForm::Dv2Any => 15,
        }
    }

    /// Whether the form is in the body's own units with J2 as an input, so that one model
    /// serves every body.
    pub fn is_universal(self) -> bool {
        self == SampleForm::Dv2Any
    }

    pub const fn outputs(self) -> usize {
        3
    }
}

impl std::fmt::Display for SampleForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for SampleForm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SampleForm::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                format!(
                    "unknown sample form '{s}'; known: dv2-sph, dv2-rtn, dv2-lin, dv2-line, \
                     dv2-any"
                )
            })
    }
}

/// What the network sees of one leg: the departure position, the Keplerian guess, its J2 miss.
#[derive(Clone, Copy, Debug)]
pub struct GuessContext {
    pub r0: Vector3<f64>,
    /// The target position, km.
    pub rf: Vector3<f64>,
    pub v_d: Vector3<f64>,
    /// rf - r_fd: target minus where v_d arrives under J2, km.
    pub drf: Vector3<f64>,
    pub tof_s: f64,
}

/// rf counts as near r0's line when its distance from the line is below this many Keplerian
/// misses |drf| (the same test as `fast`'s plane search).
pub const LINE_GATE: f64 = 3.0;

/// Whether `ctx` is a near-degenerate leg, for which `dv2-line` is meant: rf's distance from
/// r0's line below [`LINE_GATE`] times the Keplerian guess's J2 miss.
pub fn near_line(ctx: &GuessContext) -> bool {
    let off = ctx.r0.normalize().cross(&ctx.rf).norm();
    off < LINE_GATE * ctx.drf.norm()
}

/// Scale of the asinh compression of rf's offset from r0's line in `dv2-line`, km.
const LINE_OFFSET_SCALE_KM: f64 = 100.0;
/// Scale of the asinh compression of dv0 components in `dv2-line`, km/s.
const LINE_DV_SCALE_KM_S: f64 = 1e-2;

fn kepler_period(body: &Body, r0: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let energy = 0.5 * v.norm_squared() - body.mu_km3_s2 / r0.norm();
    let a = -body.mu_km3_s2 / (2.0 * energy);
    if a > 0.0 { body.period_s(a) } else { f64::NAN }
}

/// The two-body linearised correction (d r_f / d v0)^-1 drf at the Keplerian guess, km/s;
/// NaN components when the sensitivity cannot be computed or is singular.
pub fn linear_correction(body: &Body, ctx: &GuessContext) -> Vector3<f64> {
    crate::kepler::position_velocity_sensitivity(body.mu_km3_s2, &ctx.r0, &ctx.v_d, ctx.tof_s)
        .ok()
        .and_then(|m| m.lu().solve(&ctx.drf))
        .unwrap_or_else(|| Vector3::repeat(f64::NAN))
}

/// Scale of the asinh compression of drf components in `dv2-rtn`, km.
const DRF_SCALE_KM: f64 = 10.0;
/// Scale of the asinh compression of dv0 components in `dv2-rtn`, km/s.
const DV_SCALE_KM_S: f64 = 1e-3;
/// Scale of `dv2-any`'s drf compression, in body radii (7.1 km at Jupiter).
const ANY_DRF_SCALE_R: f64 = 1e-4;
/// Scale of `dv2-any`'s velocity compression, in sqrt(mu/R) (0.84 m/s at Jupiter).
const ANY_DV_SCALE_V: f64 = 2e-5;

/// `dv2-any`'s scales for `body`: drf (km) and velocity (km/s).
fn any_scales(body: &Body) -> (f64, f64) {
    let vb = (body.mu_km3_s2 / body.radius_km).sqrt();
    (ANY_DRF_SCALE_R * body.radius_km, ANY_DV_SCALE_V * vb)
}

/// Largest correction (component or magnitude) an output decodes to, km/s, so an input far
/// outside the training set cannot make the asinh/log decoding explode. Ten times the training
/// cut: larger corrections than that were seen to be both rare and sometimes useful (Jupiter's
/// validation mean error rose from 8.7 to 14.3 m/s with a 1 km/s cap).
pub const MAX_DV_KM_S: f64 = 5.0;
/// Floor of log10 magnitudes, so an exactly zero vector stays finite (1e-12 km or km/s).
const LOG_FLOOR: f64 = -12.0;

fn log_mag(m: f64) -> f64 {
    m.log10().max(LOG_FLOOR)
}

/// Rotation about z by -angle (so a vector at azimuth `angle` lands at azimuth 0).
fn rotate_z(v: &Vector3<f64>, angle: f64) -> Vector3<f64> {
    let (s, c) = angle.sin_cos();
    Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z)
}

fn wrap_tau(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w >= TAU { 0.0 } else { w }
}

/// Local orbital frame (R, T, N) of the departure state [r0, v].
fn rtn(r0: &Vector3<f64>, v: &Vector3<f64>) -> [Vector3<f64>; 3] {
    let r_hat = r0.normalize();
    let n = r0.cross(v);
    let n_hat = n / n.norm();
    let t_hat = n_hat.cross(&r_hat);
    [r_hat, t_hat, n_hat]
}

impl SampleForm {
    /// Whether the form uses the two-body linearised correction ([`linear_correction`]).
    pub fn uses_linear_correction(self) -> bool {
        matches!(self, SampleForm::Dv2Lin | SampleForm::Dv2Any)
    }
}

/// [`linear_correction`] when `form` uses it (zero otherwise: it is not read).
pub fn form_linear_correction(form: SampleForm, body: &Body, ctx: &GuessContext) -> Vector3<f64> {
    if form.uses_linear_correction() {
        linear_correction(body, ctx)
    } else {
        Vector3::zeros()
    }
}

/// The raw (unstandardised) network inputs of `ctx` in `form`, written into `out`.
pub fn encode_inputs(form: SampleForm, body: &Body, ctx: &GuessContext, out: &mut [f64]) {
    let lin = form_linear_correction(form, body, ctx);
    encode_inputs_with(form, body, ctx, &lin, out)
}

/// [`encode_inputs`] given the form's linearised correction `lin` (from
/// [`form_linear_correction`]), so that a guess computes it once for inputs and outputs.
pub fn encode_inputs_with(
    form: SampleForm,
    body: &Body,
    ctx: &GuessContext,
    lin: &Vector3<f64>,
    out: &mut [f64],
) {
    match form {
        SampleForm::Dv2Sph => {
            let phi = ctx.r0.y.atan2(ctx.r0.x);
            let vecs = [ctx.r0, ctx.v_d, ctx.drf];
            for (k, v) in vecs.iter().enumerate() {
                let s = to_spherical(&rotate_z(v, phi));
                out[3 * k] = if k == 2 { log_mag(s[0]) } else { s[0] };
                out[3 * k + 1] = if k == 0 { 0.0 } else { wrap_tau(s[1]) };
                out[3 * k + 2] = s[2];
            }
            out[9] = ctx.tof_s;
        }
        SampleForm::Dv2Lin => {
            encode_inputs(SampleForm::Dv2Rtn, body, ctx, &mut out[..11]);
            let [r_hat, t_hat, n_hat] = rtn(&ctx.r0, &ctx.v_d);
            for (k, u) in [r_hat, t_hat, n_hat].iter().enumerate() {
                out[11 + k] = (lin.dot(u) / DV_SCALE_KM_S).asinh();
            }
        }
        SampleForm::Dv2Any => {
            encode_inputs(SampleForm::Dv2Rtn, body, ctx, &mut out[..11]);
            let (drf_scale, dv_scale) = any_scales(body);
            let frame = rtn(&ctx.r0, &ctx.v_d);
            for (k, u) in frame.iter().enumerate() {
                out[7 + k] = (ctx.drf.dot(u) / drf_scale).asinh();
                out[11 + k] = (lin.dot(u) / dv_scale).asinh();
            }
            out[14] = body.j2;
        }
        SampleForm::Dv2Rtn => {
            let rb = body.radius_km;
            let vb = (body.mu_km3_s2 / rb).sqrt();
            let [r_hat, t_hat, n_hat] = rtn(&ctx.r0, &ctx.v_d);
            let vmag = ctx.v_d.norm();
            let r = ctx.r0.norm();
            let period = kepler_period(body, &ctx.r0, &ctx.v_d);
            out[0] = r / rb;
            out[1] = vmag / vb;
            out[2] = ctx.v_d.dot(&r_hat) / vmag;
            out[3] = ctx.v_d.dot(&t_hat) / vmag;
            out[4] = r_hat.z;
            out[5] = t_hat.z;
            out[6] = n_hat.z;
            out[7] = (ctx.drf.dot(&r_hat) / DRF_SCALE_KM).asinh();
            out[8] = (ctx.drf.dot(&t_hat) / DRF_SCALE_KM).asinh();
            out[9] = (ctx.drf.dot(&n_hat) / DRF_SCALE_KM).asinh();
            out[10] = ctx.tof_s / period;
        }
        SampleForm::Dv2Line => {
            let rb = body.radius_km;
            let vb = (body.mu_km3_s2 / rb).sqrt();
            let l = line_frame(&ctx.r0);
            let (rf, vmag) = (ctx.rf.norm(), ctx.v_d.norm());
            out[0] = ctx.r0.norm() / rb;
            out[1] = rf / rb;
            out[2] = l[0].z;
            out[3] = ctx.rf.dot(&l[0]) / rf;
            out[4] = (ctx.rf.dot(&l[1]) / LINE_OFFSET_SCALE_KM).asinh();
            out[5] = (ctx.rf.dot(&l[2]) / LINE_OFFSET_SCALE_KM).asinh();
            out[6] = vmag / vb;
            for k in 0..3 {
                out[7 + k] = ctx.v_d.dot(&l[k]) / vmag;
                out[11 + k] = (ctx.drf.dot(&l[k]) / DRF_SCALE_KM).asinh();
            }
            out[10] = ctx.tof_s / kepler_period(body, &ctx.r0, &ctx.v_d);
        }
    }
}

/// The raw network targets for a correction `dv0` (km/s) of the case `ctx`.
pub fn encode_outputs(
    form: SampleForm,
    body: &Body,
    ctx: &GuessContext,
    dv0: &Vector3<f64>,
) -> [f64; 3] {
    match form {
        SampleForm::Dv2Lin => {
            let residual = dv0 - linear_correction(body, ctx);
            encode_outputs(SampleForm::Dv2Rtn, body, ctx, &residual)
        }
        SampleForm::Dv2Any => {
            let residual = dv0 - linear_correction(body, ctx);
            let (_, dv_scale) = any_scales(body);
            rtn(&ctx.r0, &ctx.v_d).map(|u| (residual.dot(&u) / dv_scale).asinh())
        }
        SampleForm::Dv2Sph => {
            let phi = ctx.r0.y.atan2(ctx.r0.x);
            let s = to_spherical(&rotate_z(dv0, phi));
            [log_mag(s[0]), wrap_tau(s[1]), s[2]]
        }
        SampleForm::Dv2Rtn => {
            let [r_hat, t_hat, n_hat] = rtn(&ctx.r0, &ctx.v_d);
            [r_hat, t_hat, n_hat].map(|u| (dv0.dot(&u) / DV_SCALE_KM_S).asinh())
        }
        SampleForm::Dv2Line => {
            line_frame(&ctx.r0).map(|u| (dv0.dot(&u) / LINE_DV_SCALE_KM_S).asinh())
        }
    }
}

/// The velocity correction (km/s, inertial frame) that raw network outputs stand for.
pub fn decode_outputs(
    form: SampleForm,
    body: &Body,
    ctx: &GuessContext,
    out: &[f64; 3],
) -> Vector3<f64> {
    let lin = form_linear_correction(form, body, ctx);
    decode_outputs_with(form, body, ctx, &lin, out)
}

/// [`decode_outputs`] given the form's linearised correction (see [`encode_inputs_with`]).
pub fn decode_outputs_with(
    form: SampleForm,
    body: &Body,
    ctx: &GuessContext,
    lin: &Vector3<f64>,
    out: &[f64; 3],
) -> Vector3<f64> {
    match form {
        SampleForm::Dv2Lin => lin + decode_outputs(SampleForm::Dv2Rtn, body, ctx, out),
        SampleForm::Dv2Any => {
            let (_, dv_scale) = any_scales(body);
            let limit = (MAX_DV_KM_S / dv_scale).asinh();
            let c = out.map(|o| o.clamp(-limit, limit).sinh() * dv_scale);
            let [r_hat, t_hat, n_hat] = rtn(&ctx.r0, &ctx.v_d);
            lin + r_hat * c[0] + t_hat * c[1] + n_hat * c[2]
        }
        SampleForm::Dv2Sph => {
            let phi = ctx.r0.y.atan2(ctx.r0.x);
            let mag = 10f64.powf(out[0].min(MAX_DV_KM_S.log10()));
            let local = crate::kepler::from_spherical(&[mag, out[1], out[2]]);
            rotate_z(&local, -phi)
        }
        SampleForm::Dv2Rtn => {
            let [r_hat, t_hat, n_hat] = rtn(&ctx.r0, &ctx.v_d);
            let limit = (MAX_DV_KM_S / DV_SCALE_KM_S).asinh();
            let c = out.map(|o| o.clamp(-limit, limit).sinh() * DV_SCALE_KM_S);
            r_hat * c[0] + t_hat * c[1] + n_hat * c[2]
        }
        SampleForm::Dv2Line => {
            let l = line_frame(&ctx.r0);
            let limit = (MAX_DV_KM_S / LINE_DV_SCALE_KM_S).asinh();
            let c = out.map(|o| o.clamp(-limit, limit).sinh() * LINE_DV_SCALE_KM_S);
            l[0] * c[0] + l[1] * c[1] + l[2] * c[2]
        }
    }
}

/// Inputs are usable: finite everywhere (an unbound or degenerate guess is not).
pub fn inputs_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx() -> GuessContext {
        GuessContext {
            r0: Vector3::new(-3.0e5, 4.0e5, 1.0e4),
            rf: Vector3::new(2.9e5, -4.1e5, 2.0e4),
            v_d: Vector3::new(-10.0, -7.0, 2.0),
            drf: Vector3::new(120.0, -800.0, 35.0),
            tof_s: 5.0e5,
        }
    }

    #[test]
    fn outputs_round_trip_in_every_form() {
        let body = Body::builtin("jupiter").unwrap();
        let c = ctx();
        let dv = Vector3::new(-0.012, 0.004, -0.0021);
        for form in SampleForm::ALL {
            let enc = encode_outputs(form, &body, &c, &dv);
            let back = decode_outputs(form, &body, &c, &enc);
            assert!((back - dv).norm() < 1e-13 * dv.norm(), "{form}: {back:?}");
            let mut x = vec![0.0; form.inputs()];
            encode_inputs(form, &body, &c, &mut x);
            assert!(inputs_finite(&x), "{form}: {x:?}");
        }
    }

    #[test]
    fn the_line_gate_and_frame() {
        let mut c = ctx();
        assert!(!near_line(&c));
        // rf 1000 km off r0's line, with a Keplerian miss of about 800 km: gated.
        let l = line_frame(&c.r0);
        c.rf = -c.r0 * 1.5 + l[1] * 1000.0;
        assert!(near_line(&c));
        for (i, a) in l.iter().enumerate() {
            for (j, b) in l.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((a.dot(b) - want).abs() < 1e-12, "{i}, {j}");
            }
        }
        assert!(l[2].z > 0.0 && l[1].cross(&l[2]).dot(&l[0]) > 0.0);
        // A polar r0 still gets a frame.
        let polar = line_frame(&Vector3::new(0.0, 0.0, 7e4));
        assert!(polar.iter().all(|u| (u.norm() - 1.0).abs() < 1e-12));
    }

    #[test]
    fn sph_form_is_invariant_under_rotation_about_z() {
        let body = Body::builtin("jupiter").unwrap();
        let c = ctx();
        let rot = |v: &Vector3<f64>| rotate_z(v, 1.234);
        let c2 = GuessContext {
            r0: rot(&c.r0),
            rf: rot(&c.rf),
            v_d: rot(&c.v_d),
            drf: rot(&c.drf),
            tof_s: c.tof_s,
        };
        let (mut a, mut b) = ([0.0; 10], [0.0; 10]);
        encode_inputs(SampleForm::Dv2Sph, &body, &c, &mut a);
        encode_inputs(SampleForm::Dv2Sph, &body, &c2, &mut b);
        for k in 0..10 {
            assert!((a[k] - b[k]).abs() < 1e-9 * (1.0 + a[k].abs()), "col {k}");
        }
        assert_eq!(a[1], 0.0);
        assert!((0.0..TAU).contains(&a[4]));
        assert!("dv2-sph".parse::<SampleForm>().is_ok() && "x".parse::<SampleForm>().is_err());
    }
}
