//! Propagation of a state under point-mass plus J2 gravity, optionally with the
//! state-transition matrix (STM) or only its velocity columns, by DOP853.
//!
//! Sources: the dynamics of [`super::j2`]; the variational equations
//! `dPhi/dt = A(t) Phi`, `A = [[0, I], [da/dr, 0]]`, `Phi(t0) = I`, e.g. Montenbruck & Gill,
//! *Satellite Orbits*, §7.2; the integrator of [`super::dop853`].
//!
//! Conventions: body-centred inertial frame, z along the spin axis; km, km/s, s. The state
//! array is `[x, y, z, vx, vy, vz]`. With the STM the integrated array is the state followed by
//! the columns of `Phi` (column `j` at `6 + 6 j .. 12 + 6 j`), so `stm[(i, j)] = d x_f_i / d x0_j`.
//!
//! Design choices (measured on the 10-revolution Jupiter orbit rp = 5 R_J, ra = 30 R_J,
//! i = 0.5 rad at the default tolerances; see `tests/propagation.rs` and
//! `benches/propagation.rs`):
//! - **Error control covers the 6 state components only**; the variational components ride
//!   along on the same steps. This keeps the step sequence, and therefore the final state,
//!   identical bit for bit to [`propagate`]'s, and it is cheaper: putting all 42 components
//!   into the norm took 1205 steps instead of 929 (+30 %) and about 45 % more time, for an
//!   STM that was already accurate enough. Measured against an STM integrated with every
//!   component in the error control at rel_tol 1e-15, the state-only STM differs by 6e-11
//!   (1 revolution) and 1.5e-8 (10 revolutions) in relative column norm (all-component
//!   control at 1e-12: 1.2e-11 and 1.5e-9); against central finite differences it agrees to
//!   about 7e-8, the differences' own error. The variational equations are linear with the
//!   same time scales as the state, so the steps chosen for the state serve them too.
//! - **Minimum radius**: `|r|` is checked at every accepted step; inside a step where
//!   `d|r|/dt = r.v/|r|` changes sign from decreasing to increasing (in the direction of
//!   integration), DOP853's 7th-order dense output (3 extra evaluations, about once per
//!   revolution) is built and the root of `r.v` is found on it by the Illinois method; `|r|`
//!   there is the step's minimum. The result is accurate to about the integration tolerance.
//! - The arc is not stopped at an impact: `impact` only reports `min_radius_km < R`.

use super::dop853::{
    DenseOutput, Dop853Options, Dop853Stats, IntegrationError, StepObserver, integrate,
};
use super::j2::J2Gravity;
use crate::body::Body;
use nalgebra::{Matrix6, Matrix6x3, Vector3};

/// A Cartesian state in the body-centred inertial frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Position, km.
    pub r: Vector3<f64>,
    /// Velocity, km/s.
    pub v: Vector3<f64>,
}

impl State {
    /// A state from position (km) and velocity (km/s).
    pub fn new(r: Vector3<f64>, v: Vector3<f64>) -> Self {
        State { r, v }
    }

    /// `[x, y, z, vx, vy, vz]` in km and km/s.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.r[0], self.r[1], self.r[2], self.v[0], self.v[1], self.v[2],
        ]
    }

    /// The inverse of [`State::to_array`].
    pub fn from_array(a: &[f64; 6]) -> Self {
        State {
            r: Vector3::new(a[0], a[1], a[2]),
            v: Vector3::new(a[3], a[4], a[5]),
        }
    }
}

/// Integration tolerances and limits for the propagation functions.
///
/// The error of each step is measured per state component with the scale
/// `abs_tol + rel_tol * |component|` (positions in km, velocities in km/s) and combined as an
/// RMS (see [`super::dop853`]).
///
/// Defaults: `rel_tol = 1e-12`; `abs_tol = 1e-12`, in km for positions and km/s for
/// velocities, which is below `rel_tol` times any orbital position or speed of interest
/// (1e-12 km/s is already rel_tol times 1 km/s), so the control is essentially relative and
/// the absolute part only matters for components near zero (a scaled absolute tolerance in
/// canonical units R, sqrt(mu/R) was tried and gave the same steps for the same accuracy);
/// `max_steps = 1_000_000` step attempts.
///
/// Accuracy measured with these settings (tests/propagation.rs; Jupiter, 10 revolutions):
/// - two-body orbit e = 0.5, rp = 5 R_J, back at its start after 10 periods: within 1.4e-3 km
///   and 4e-8 km/s at the defaults; within 1.7e-6 km and 4e-11 km/s at
///   `rel_tol = abs_tol = 1e-15`, the tightest useful setting. A 1e-6 km return is not
///   reached robustly at any tolerance in double precision (the error, mostly along-track,
///   still scales with the tolerance at 1e-15, a few ulps);
/// - J2 orbit rp = 5 R_J, ra = 30 R_J, i = 0.5: energy drift 5e-11 and h_z drift 5e-12
///   (relative) at the defaults; `rel_tol = 1e-13` brings the energy drift below 1e-11.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PropagationOptions {
    /// Relative tolerance per step (dimensionless).
    pub rel_tol: f64,
    /// Absolute tolerance per step, km for positions and km/s for velocities.
    pub abs_tol: f64,
    /// Most step attempts (accepted plus rejected) before failing.
    pub max_steps: usize,
    /// The integrator of plain propagations ([`super::propagate()`]); the variational
    /// propagations always use DOP853 in physical time.
    pub scheme: Scheme,
}

/// How a plain propagation integrates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scheme {
    /// DOP853 in physical time.
    #[default]
    Dop853,
    /// DOP853 in Sundman's regularised time ([`super::sundman`]).
    Sundman,
    /// The Runge–Kutta–Nyström pair RKN12(10) in physical time ([`super::rkn1210`]): at
    /// tight tolerances far fewer steps for a far smaller error than either DOP853.
    Rkn1210,
}

impl Default for PropagationOptions {
    fn default() -> Self {
        PropagationOptions {
            rel_tol: 1e-12,
            abs_tol: 1e-12,
            max_steps: 1_000_000,
            scheme: Scheme::Dop853,
        }
    }
}

/// The outcome of one propagation.
#[derive(Clone, Debug, PartialEq)]
pub struct Propagation {
    /// State at the end of the arc (km, km/s).
    pub state: State,
    /// Accepted integration steps.
    pub steps: usize,
    /// Rejected integration steps.
    pub rejected_steps: usize,
    /// Evaluations of the equations of motion (of the extended system with the STM).
    pub evaluations: usize,
    /// Smallest distance from the body's centre along the arc, km (start and end included).
    pub min_radius_km: f64,
    /// Whether the arc passes below the body's reference radius (`min_radius_km < R`).
    pub impact: bool,
    /// With [`propagate_with_stm`]: `stm[(i, j)] = d x_f_i / d x0_j` for the state
    /// `x = [r, v]`; `None` otherwise.
    pub stm: Option<Matrix6<f64>>,
}

/// Why a propagation failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PropagationError {
    /// An input is not usable: `field` names it (`r0.x`, `v0.z`, `r0`, `tof_s`,
    /// `n_points`, ...).
    #[error("invalid input: {field} = {value} ({why})")]
    InvalidInput {
        field: String,
        value: f64,
        why: &'static str,
    },
    /// A body constant is not usable.
    #[error("invalid body '{name}': {field} = {value} ({why})")]
    InvalidBody {
        name: String,
        field: &'static str,
        value: f64,
        why: &'static str,
    },
    /// A tolerance or limit is not usable.
    #[error("invalid propagation option: {field} = {value} ({why})")]
    InvalidOptions {
        field: &'static str,
        value: f64,
        why: &'static str,
    },
    /// The integrator failed on the way.
    #[error("propagation failed: {0}")]
    Integration(#[from] IntegrationError),
}

/// Propagates `s0` under point-mass plus J2 gravity for `tof_s` seconds (negative: backward;
/// zero: returns `s0`) in physical time, whatever `opts.scheme` says ([`super::propagate()`]
/// dispatches on it).
pub fn propagate_physical(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<Propagation, PropagationError> {
    validate(body, s0, tof_s, opts)?;
    let g = J2Gravity::new(body);
    let rhs = |_t: f64, y: &[f64; 6], dy: &mut [f64; 6]| state_rhs(&g, y, dy);
    let (y, stats, min_r) = run(rhs, s0.to_array(), tof_s, opts)?;
    Ok(finish(body, &y, stats, min_r, None))
}

/// Propagates `s0` like [`propagate`] and also integrates the 36 variational equations for the
/// full state-transition matrix `d(final state)/d(initial state)`.
pub fn propagate_with_stm(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<Propagation, PropagationError> {
    validate(body, s0, tof_s, opts)?;
    let g = J2Gravity::new(body);
    let mut y0 = [0.0; 42];
    y0[..6].copy_from_slice(&s0.to_array());
    for j in 0..6 {
        y0[6 + 6 * j + j] = 1.0;
    }
    let rhs = |_t: f64, y: &[f64; 42], dy: &mut [f64; 42]| variational_rhs(&g, y, dy);
    let (y, stats, min_r) = run(rhs, y0, tof_s, opts)?;
    let stm = Matrix6::from_fn(|i, j| y[6 + 6 * j + i]);
    Ok(finish(body, &y, stats, min_r, Some(stm)))
}

/// Only the velocity columns: d(final state)/d(v0), a 6x3 block (18 variational equations
/// instead of 36), for shooting solvers. `block[(i, j)] = d x_f_i / d v0_j`; the returned
/// [`Propagation`] has `stm: None`.
pub fn propagate_with_velocity_partials(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<(Propagation, Matrix6x3<f64>), PropagationError> {
    validate(body, s0, tof_s, opts)?;
    let g = J2Gravity::new(body);
    let mut y0 = [0.0; 24];
    y0[..6].copy_from_slice(&s0.to_array());
    for j in 0..3 {
        y0[6 + 6 * j + 3 + j] = 1.0;
    }
    let rhs = |_t: f64, y: &[f64; 24], dy: &mut [f64; 24]| variational_rhs(&g, y, dy);
    let (y, stats, min_r) = run(rhs, y0, tof_s, opts)?;
    let block = Matrix6x3::from_fn(|i, j| y[6 + 6 * j + i]);
    Ok((finish(body, &y, stats, min_r, None), block))
}

/// Equations of motion of `[r, v]`.
#[inline(always)]
pub(crate) fn state_rhs(g: &J2Gravity, y: &[f64; 6], dy: &mut [f64; 6]) {
    let a = g.acceleration(&Vector3::new(y[0], y[1], y[2]));
    dy[0] = y[3];
    dy[1] = y[4];
    dy[2] = y[5];
    dy[3] = a[0];
    dy[4] = a[1];
    dy[5] = a[2];
}

/// Equations of motion of `[r, v]` followed by `(N - 6) / 6` variational columns
/// `[dr; dv]`, each obeying `d/dt [dr; dv] = [dv; (da/dr) dr]`.
#[inline(always)]
fn variational_rhs<const N: usize>(g: &J2Gravity, y: &[f64; N], dy: &mut [f64; N]) {
    let (a, grad) = g.acceleration_and_gradient(&Vector3::new(y[0], y[1], y[2]));
    dy[0] = y[3];
    dy[1] = y[4];
    dy[2] = y[5];
    dy[3] = a[0];
    dy[4] = a[1];
    dy[5] = a[2];
    let columns = (N - 6) / 6;
    for c in 0..columns {
        let o = 6 + 6 * c;
        let (x0, x1, x2) = (y[o], y[o + 1], y[o + 2]);
        dy[o] = y[o + 3];
        dy[o + 1] = y[o + 4];
        dy[o + 2] = y[o + 5];
        dy[o + 3] = grad[(0, 0)] * x0 + grad[(0, 1)] * x1 + grad[(0, 2)] * x2;
        dy[o + 4] = grad[(1, 0)] * x0 + grad[(1, 1)] * x1 + grad[(1, 2)] * x2;
        dy[o + 5] = grad[(2, 0)] * x0 + grad[(2, 1)] * x1 + grad[(2, 2)] * x2;
    }
}

/// Integrator options for these propagations: the error norm covers the state only.
pub(crate) fn dop_options(opts: &PropagationOptions) -> Dop853Options {
    Dop853Options {
        rel_tol: opts.rel_tol,
        abs_tol: opts.abs_tol,
        max_steps: opts.max_steps,
        error_components: 6,
    }
}

/// Integrates over `[0, tof_s]` while tracking the minimum radius.
#[inline(always)]
fn run<const N: usize, F>(
    rhs: F,
    y0: [f64; N],
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<([f64; N], Dop853Stats, f64), PropagationError>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let mut watch = MinRadius::new(&y0, tof_s);
    let sol = integrate(rhs, 0.0, &y0, tof_s, &dop_options(opts), &mut watch)?;
    Ok((sol.y, sol.stats, watch.min_r))
}

fn finish<const N: usize>(
    body: &Body,
    y: &[f64; N],
    stats: Dop853Stats,
    min_r: f64,
    stm: Option<Matrix6<f64>>,
) -> Propagation {
    let state = State::new(
        Vector3::new(y[0], y[1], y[2]),
        Vector3::new(y[3], y[4], y[5]),
    );
    let min_radius_km = min_r.min(state.r.norm());
    Propagation {
        state,
        steps: stats.steps,
        rejected_steps: stats.rejected_steps,
        evaluations: stats.evaluations,
        min_radius_km,
        impact: min_radius_km < body.radius_km,
        stm,
    }
}

/// Checks the body, the initial state, the time of flight and the options.
pub(crate) fn validate(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<(), PropagationError> {
    let bad_body = |field, value, why| {
        Err(PropagationError::InvalidBody {
            name: body.name.clone(),
            field,
            value,
            why,
        })
    };
    if !(body.mu_km3_s2.is_finite() && body.mu_km3_s2 > 0.0) {
        return bad_body("mu_km3_s2", body.mu_km3_s2, "must be finite and positive");
    }
    if !(body.radius_km.is_finite() && body.radius_km > 0.0) {
        return bad_body("radius_km", body.radius_km, "must be finite and positive");
    }
    if !body.j2.is_finite() {
        return bad_body("j2", body.j2, "must be finite");
    }
    let bad = |field: String, value, why| Err(PropagationError::InvalidInput { field, value, why });
    const NAMES: [&str; 6] = ["r0.x", "r0.y", "r0.z", "v0.x", "v0.y", "v0.z"];
    for (name, value) in NAMES.iter().zip(s0.to_array()) {
        if !value.is_finite() {
            return bad(name.to_string(), value, "must be finite (km, km/s)");
        }
    }
    let r = s0.r.norm();
    if !(r > 0.0 && r.is_finite()) {
        return bad(
            "r0".into(),
            r,
            "|r| must be positive and finite: gravity is singular at the centre",
        );
    }
    if !tof_s.is_finite() {
        return bad("tof_s".into(), tof_s, "must be finite (s)");
    }
    let bad_opt = |field, value, why| Err(PropagationError::InvalidOptions { field, value, why });
    if !(opts.rel_tol.is_finite() && opts.rel_tol >= 0.0) {
        return bad_opt("rel_tol", opts.rel_tol, "must be finite and >= 0");
    }
    if !(opts.abs_tol.is_finite() && opts.abs_tol >= 0.0) {
        return bad_opt("abs_tol", opts.abs_tol, "must be finite and >= 0");
    }
    if opts.rel_tol == 0.0 && opts.abs_tol == 0.0 {
        return bad_opt("rel_tol", 0.0, "rel_tol and abs_tol cannot both be 0");
    }
    if opts.max_steps == 0 {
        return bad_opt("max_steps", 0.0, "must be at least 1");
    }
    Ok(())
}

/// Tracks the minimum of `|r|` over the accepted steps, refining it on the dense output of
/// the steps that contain a local minimum.
pub(crate) struct MinRadius {
    /// Smallest radius seen so far, km.
    pub min_r: f64,
    /// +1 forward, -1 backward.
    dir: f64,
}

impl MinRadius {
    pub(crate) fn new<const N: usize>(y0: &[f64; N], tof_s: f64) -> Self {
        MinRadius {
            min_r: norm3(y0[0], y0[1], y0[2]),
            dir: if tof_s < 0.0 { -1.0 } else { 1.0 },
        }
    }
}

#[inline(always)]
fn norm3(x: f64, y: f64, z: f64) -> f64 {
    (x * x + y * y + z * z).sqrt()
}

#[inline(always)]
fn radial_rate<const N: usize>(y: &[f64; N]) -> f64 {
    y[0] * y[3] + y[1] * y[4] + y[2] * y[5]
}

impl<const N: usize> StepObserver<N> for MinRadius {
    #[inline(always)]
    fn accepted(&mut self, _t_old: f64, y_old: &[f64; N], _t_new: f64, y_new: &[f64; N]) -> bool {
        let r = norm3(y_new[0], y_new[1], y_new[2]);
        if r < self.min_r {
            self.min_r = r;
        }
        // |r| decreasing at the start and increasing at the end, in the direction of travel.
        radial_rate(y_old) * self.dir < 0.0 && radial_rate(y_new) * self.dir > 0.0
    }

    fn dense(&mut self, dense: &DenseOutput<N>) {
        let (ta, tb) = (dense.t_start(), dense.t_end());
        let rv = |t: f64| {
            let c = |i| dense.component(i, t);
            c(0) * c(3) + c(1) * c(4) + c(2) * c(5)
        };
        let t_min = illinois_root(rv, ta, tb);
        let r = norm3(
            dense.component(0, t_min),
            dense.component(1, t_min),
            dense.component(2, t_min),
        );
        if r < self.min_r {
            self.min_r = r;
        }
    }
}

/// A root of `g` between `a` and `b`, where `g(a)` and `g(b)` have opposite signs, by the
/// Illinois variant of regula falsi (falls back to the best end if the signs agree).
fn illinois_root<G: Fn(f64) -> f64>(g: G, a: f64, b: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (g(a), g(b));
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 || fa * fb > 0.0 {
        return b;
    }
    // |r| is flat at its minimum, so a time 1e-10 of the step off changes it negligibly.
    let tol = 1e-10 * (b - a).abs();
    let mut side = 0i8;
    let mut c_prev = f64::INFINITY;
    for _ in 0..60 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = g(c);
        if fc == 0.0 || (c - c_prev).abs() <= tol {
            return c;
        }
        c_prev = c;
        if fc * fb > 0.0 {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (a + b)
}
