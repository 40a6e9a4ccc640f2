//! Independent extended-precision reference propagator (the bench's truths and the tests'
//! oracle): point mass + J2 in
//! double-double arithmetic, integrated by Gragg–Bulirsch–Stoer extrapolation (Hairer, Nørsett &
//! Wanner, Solving ODEs I, §II.9; Press et al., Numerical Recipes §17.3) in the Sundman time
//! s (dt = |r| ds, t carried as a state), so steps are uniform in eccentric anomaly and close
//! periapses cost no more than distant ones. Shares no code with `src/dynamics/` or the crate's
//! Kepler solver. Frame: body-centred inertial, z along the spin axis; km, km/s, s.

use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Double-double number hi + lo, |lo| <= ulp(hi)/2, ~106-bit mantissa (Dekker 1971; the QD
/// library of Hida, Li & Bailey 2001).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dd {
    pub hi: f64,
    pub lo: f64,
}

/// s + e == a + b exactly (Knuth's two-sum).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Two-sum for |a| >= |b|.
#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// p + e == a * b exactly.
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    pub const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };
    pub const PI: Dd = Dd {
        hi: std::f64::consts::PI,
        lo: 1.224_646_799_147_353_2e-16,
    };
    pub const TWO_PI: Dd = Dd {
        hi: std::f64::consts::TAU,
        lo: 2.449_293_598_294_706_4e-16,
    };
    pub const HALF_PI: Dd = Dd {
        hi: std::f64::consts::FRAC_PI_2,
        lo: 6.123_233_995_736_766e-17,
    };

    #[inline]
    pub fn new(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    #[inline]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    #[inline]
    pub fn abs(self) -> Dd {
        if self.hi < 0.0 { -self } else { self }
    }

    #[inline]
    pub fn sqr(self) -> Dd {
        let (p, e) = two_prod(self.hi, self.hi);
        let e = e + 2.0 * self.hi * self.lo;
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }

    /// One Newton correction of the f64 square root (QD's `sqrt`), good to the last Dd bit.
    pub fn sqrt(self) -> Dd {
        if self.hi <= 0.0 {
            assert!(self.hi == 0.0, "sqrt of a negative double-double");
            return Dd::ZERO;
        }
        let x = 1.0 / self.hi.sqrt();
        let ax = self.hi * x;
        let (hi, lo) = two_sum(ax, (self - Dd::new(ax).sqr()).hi * x * 0.5);
        Dd { hi, lo }
    }

    pub fn recip(self) -> Dd {
        Dd::ONE / self
    }

    #[inline]
    pub fn mul_f64(self, b: f64) -> Dd {
        let (p, e) = two_prod(self.hi, b);
        let (hi, lo) = quick_two_sum(p, e + self.lo * b);
        Dd { hi, lo }
    }

    pub fn div_f64(self, b: f64) -> Dd {
        let q1 = self.hi / b;
        let r = self - Dd::new(q1).mul_f64(b);
        let q2 = r.hi / b;
        let r = r - Dd::new(q2).mul_f64(b);
        let q3 = r.hi / b;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + q3
    }

    /// Sign-aware comparison on the exact value.
    pub fn cmp_dd(self, other: Dd) -> Ordering {
        let d = self - other;
        d.hi.partial_cmp(&0.0).expect("NaN in Dd comparison")
    }

    /// (sin x, cos x): reduction by the nearest multiple of pi/2, then Taylor series to 1e-34.
    /// Meant for |x| up to a few hundred (the reduction uses a Dd pi/2).
    pub fn sin_cos(self) -> (Dd, Dd) {
        let j = (self.hi / Dd::HALF_PI.hi).round();
        let y = self - Dd::HALF_PI.mul_f64(j);
        let y2 = y.sqr();
        let (mut s, mut term) = (y, y);
        let mut i = 1.0;
        while term.hi.abs() > 1e-34 {
            term = -(term * y2).div_f64((2.0 * i) * (2.0 * i + 1.0));
            s = s + term;
            i += 1.0;
        }
        let (mut c, mut term) = (Dd::ONE, Dd::ONE);
        let mut i = 1.0;
        while term.hi.abs() > 1e-34 {
            term = -(term * y2).div_f64((2.0 * i - 1.0) * (2.0 * i));
            c = c + term;
            i += 1.0;
        }
        match (j as i64).rem_euclid(4) {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }
}

impl From<f64> for Dd {
    fn from(x: f64) -> Dd {
        Dd::new(x)
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Add for Dd {
    type Output = Dd;
    /// QD's accurate ("IEEE") addition.
    #[inline]
    fn add(self, b: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Add<f64> for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, b: f64) -> Dd {
        let (s, e) = two_sum(self.hi, b);
        let (hi, lo) = quick_two_sum(s, e + self.lo);
        Dd { hi, lo }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, b: Dd) -> Dd {
        self + (-b)
    }
}

impl Sub<f64> for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, b: f64) -> Dd {
        self + (-b)
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, b: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, b.hi);
        let e = e + (self.hi * b.lo + self.lo * b.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }
}

impl Mul<f64> for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, b: f64) -> Dd {
        self.mul_f64(b)
    }
}

impl Div for Dd {
    type Output = Dd;
    /// Long division with three f64 quotient digits (QD's accurate division).
    fn div(self, b: Dd) -> Dd {
        let q1 = self.hi / b.hi;
        let r = self - b * q1;
        let q2 = r.hi / b.hi;
        let r = r - b * q2;
        let q3 = r.hi / b.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + q3
    }
}

type V3 = [Dd; 3];

fn dot(a: &V3, b: &V3) -> Dd {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: &V3) -> Dd {
    dot(a, a).sqrt()
}

fn to_dd3(a: [f64; 3]) -> V3 {
    a.map(Dd::new)
}

fn to_f64_3(a: &V3) -> [f64; 3] {
    a.map(Dd::to_f64)
}

/// Gravity field: mu (km^3/s^2) and 3/2 J2 R^2 (km^2), both in Dd.
struct Field {
    mu: Dd,
    j2_term: Dd,
}

impl Field {
    fn new(mu: f64, radius_km: f64, j2: f64) -> Field {
        Field {
            mu: Dd::new(mu),
            j2_term: Dd::new(radius_km).sqr() * j2 * 1.5,
        }
    }

    /// Acceleration (km/s^2) and |r| (km): -mu r/|r|^3 - (3/2) J2 mu R^2/|r|^5 [x(1 - 5 s^2),
    /// y(1 - 5 s^2), z(3 - 5 s^2)], s = z/|r|.
    fn accel(&self, r: &V3) -> (V3, Dd) {
        let r2 = dot(r, r);
        let rn = r2.sqrt();
        let inv_r2 = r2.recip();
        let mu_r3 = self.mu * inv_r2 / rn;
        let k = self.j2_term * inv_r2 * mu_r3;
        let five_s2 = r[2].sqr() * inv_r2 * 5.0;
        let cxy = mu_r3 + k * (Dd::ONE - five_s2);
        let cz = mu_r3 + k * (Dd::new(3.0) - five_s2);
        ([-(r[0] * cxy), -(r[1] * cxy), -(r[2] * cz)], rn)
    }
}

/// State in Sundman time: r (km), v (km/s), t (s).
type State = [Dd; 7];

fn pos(y: &State) -> V3 {
    [y[0], y[1], y[2]]
}

fn vel(y: &State) -> V3 {
    [y[3], y[4], y[5]]
}

/// d/ds of (r, v, t) with dt/ds = |r|.
fn deriv(field: &Field, y: &State) -> State {
    let (a, rn) = field.accel(&pos(y));
    [
        rn * y[3],
        rn * y[4],
        rn * y[5],
        rn * a[0],
        rn * a[1],
        rn * a[2],
        rn,
    ]
}

/// Extrapolation columns per step (order 2 K) and the per-step relative tolerance.
const K: usize = 12;
const RTOL: f64 = 1e-24;
/// Step numbers 2, 4, 6, ... of the harmonic double sequence.
const fn n_seq(j: usize) -> usize {
    2 * (j + 1)
}

/// Gragg–Bulirsch–Stoer integrator in Dd with fixed K columns.
struct Gbs {
    field: Field,
    /// 1 / ((n_j / n_{j-m})^2 - 1) for the Aitken–Neville recursion in h^2.
    coef: [[Dd; K]; K],
}

impl Gbs {
    fn new(field: Field) -> Gbs {
        let mut coef = [[Dd::ZERO; K]; K];
        for (j, row) in coef.iter_mut().enumerate() {
            for (m, c) in row.iter_mut().enumerate().take(j + 1).skip(1) {
                let ratio2 = Dd::new((n_seq(j) * n_seq(j)) as f64)
                    / Dd::new((n_seq(j - m) * n_seq(j - m)) as f64);
                *c = (ratio2 - Dd::ONE).recip();
            }
        }
        Gbs { field, coef }
    }

    /// Gragg's modified midpoint rule over step `big_h` with `n` substeps (no smoothing).
    fn midpoint(&self, y0: &State, f0: &State, big_h: Dd, n: usize) -> State {
        let h = big_h.div_f64(n as f64);
        let h2 = h * 2.0;
        let mut z_prev = *y0;
        let mut z: State = std::array::from_fn(|i| y0[i] + h * f0[i]);
        for _ in 1..n {
            let f = deriv(&self.field, &z);
            let z_next: State = std::array::from_fn(|i| z_prev[i] + h2 * f[i]);
            z_prev = z;
            z = z_next;
        }
        z
    }

    /// One extrapolated step of size `big_h` in s: the highest-order estimate and its scaled
    /// error (<= 1 is within RTOL).
    fn step(&self, y0: &State, f0: &State, big_h: Dd) -> (State, f64) {
        let mut table: Vec<State> = Vec::with_capacity(K);
        let mut prev_row: Vec<State> = Vec::new();
        for j in 0..K {
            table.clear();
            table.push(self.midpoint(y0, f0, big_h, n_seq(j)));
            for m in 1..=j {
                let a = &table[m - 1];
                let b = &prev_row[m - 1];
                let c = self.coef[j][m];
                let t: State = std::array::from_fn(|i| a[i] + (a[i] - b[i]) * c);
                table.push(t);
            }
            std::mem::swap(&mut table, &mut prev_row);
        }
        let best = prev_row[K - 1];
        let lower = prev_row[K - 2];
        (best, scaled_error(y0, &best, &lower))
    }
}

/// Max over position, velocity and time of |best - lower| / (RTOL * scale), the time error
/// taken as the position error it causes (|v| dt against |r|).
fn scaled_error(y0: &State, best: &State, lower: &State) -> f64 {
    let d: State = std::array::from_fn(|i| best[i] - lower[i]);
    let r_scale = norm(&pos(y0)).to_f64().max(norm(&pos(best)).to_f64());
    let v_scale = norm(&vel(y0)).to_f64().max(norm(&vel(best)).to_f64());
    let dr = norm(&pos(&d)).to_f64();
    let dv = norm(&vel(&d)).to_f64();
    let dt = d[6].to_f64().abs();
    let e = (dr / r_scale).max(dv / v_scale).max(dt * v_scale / r_scale);
    e / RTOL
}

/// Arrival state of the reference propagation.
#[derive(Clone, Debug)]
pub struct RefArc {
    pub r: [f64; 3],
    pub v: [f64; 3],
    /// Smallest |r| along the arc (km), periapsis passages refined.
    pub min_radius_km: f64,
    /// Accepted extrapolation steps.
    pub steps: usize,
    /// Angle swept about the centre, rad, positive in the sense of the motion: the sum over
    /// the accepted steps (each well under half a turn) of the angle between their end
    /// positions about the step start's angular momentum.
    pub swept_rad: f64,
}

/// The angle from `r0` to `r1` about `r0 x v0`, in (-pi, pi], in f64.
fn step_angle(r0: [f64; 3], v0: [f64; 3], r1: [f64; 3]) -> f64 {
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let c = cross(r0, r1);
    let h = cross(r0, v0);
    dot(c, c).sqrt().copysign(dot(c, h)).atan2(dot(r0, r1))
}

/// Propagates (r0, v0) over `tof_s` under point mass + J2 to Dd precision (per-step relative
/// tolerance 1e-24).
/// mu km^3/s^2, radius km, j2 dimensionless.
pub fn propagate_reference(
    mu: f64,
    radius_km: f64,
    j2: f64,
    r0: [f64; 3],
    v0: [f64; 3],
    tof_s: f64,
) -> RefArc {
    assert!(tof_s >= 0.0, "negative time of flight");
    let gbs = Gbs::new(Field::new(mu, radius_km, j2));
    let r0d = to_dd3(r0);
    let v0d = to_dd3(v0);
    let mut y: State = [r0d[0], r0d[1], r0d[2], v0d[0], v0d[1], v0d[2], Dd::ZERO];
    let mut min_r = norm(&r0d).to_f64();
    let tof = Dd::new(tof_s);
    if tof_s == 0.0 {
        return RefArc {
            r: r0,
            v: v0,
            min_radius_km: min_r,
            steps: 0,
            swept_rad: 0.0,
        };
    }
    // ~0.05 rad of eccentric anomaly: ds = dE / sqrt(mu / a) and |v| >= sqrt(mu / a) near
    // periapsis.
    let mut h = 0.05 / norm(&v0d).to_f64();
    let mut steps = 0;
    let mut rejects = 0;
    let mut swept_rad = 0.0;
    loop {
        let f0 = deriv(&gbs.field, &y);
        let (y1, err) = gbs.step(&y, &f0, Dd::new(h));
        let fac = step_factor(err);
        if err.is_nan() || err > 1.0 {
            rejects += 1;
            assert!(
                rejects < 1000,
                "reference integrator: too many rejected steps"
            );
            h *= fac.min(0.7);
            continue;
        }
        steps += 1;
        assert!(steps < 10_000_000, "reference integrator: too many steps");
        if y1[6].cmp_dd(tof) != Ordering::Less {
            let (y_end, s_end) = land_on_time(&gbs, &y, &f0, h, &y1, tof);
            min_r = min_r.min(periapsis_in_step(&gbs, &y, &f0, s_end, &y_end));
            min_r = min_r.min(norm(&pos(&y_end)).to_f64());
            let r_end = to_f64_3(&pos(&y_end));
            swept_rad += step_angle(to_f64_3(&pos(&y)), to_f64_3(&vel(&y)), r_end);
            return RefArc {
                r: r_end,
                v: to_f64_3(&vel(&y_end)),
                min_radius_km: min_r,
                steps,
                swept_rad,
            };
        }
        min_r = min_r.min(periapsis_in_step(&gbs, &y, &f0, h, &y1));
        min_r = min_r.min(norm(&pos(&y1)).to_f64());
        swept_rad += step_angle(to_f64_3(&pos(&y)), to_f64_3(&vel(&y)), to_f64_3(&pos(&y1)));
        y = y1;
        h *= fac;
    }
}

/// New step over old from the scaled error (Hairer's safety factors), clamped to [0.2, 4].
fn step_factor(err: f64) -> f64 {
    if !err.is_finite() {
        return 0.2;
    }
    let expo = 1.0 / (2 * K - 1) as f64;
    (0.94 * (0.65 / err.max(1e-300)).powf(expo)).clamp(0.2, 4.0)
}

/// The state at t = tof inside the accepted step y -> y1 (size h): Newton on the Sundman step
/// sigma (dt/ds = |r|), each iterate re-integrated from y, to a residual below 1e-15 tof, then
/// a second-order Taylor correction for that residual. Returns the state and its step sigma.
fn land_on_time(gbs: &Gbs, y: &State, f0: &State, h: f64, y1: &State, tof: Dd) -> (State, f64) {
    let dt_left = tof - y[6];
    let mut sigma = h * (dt_left / (y1[6] - y[6])).to_f64();
    let mut ys = *y1;
    for _ in 0..12 {
        ys = gbs.step(y, f0, Dd::new(sigma)).0;
        let res = (tof - ys[6]).to_f64();
        let rn = norm(&pos(&ys)).to_f64();
        if res.abs() <= 1e-15 * tof.hi.max(1.0) {
            break;
        }
        sigma = (sigma + res / rn).clamp(0.0, h);
    }
    // Residual dt is tiny: r += v dt + a dt^2 / 2, v += a dt.
    let dt = tof - ys[6];
    let (a, _) = gbs.field.accel(&pos(&ys));
    for i in 0..3 {
        let vi = ys[3 + i];
        ys[i] = ys[i] + vi * dt + a[i] * dt.sqr() * 0.5;
        ys[3 + i] = vi + a[i] * dt;
    }
    ys[6] = tof;
    (ys, sigma)
}

/// Smallest |r| at a periapsis (r.v from < 0 to >= 0) inside the step y -> y1 of size h, found
/// by Newton on r.v(sigma) with d(r.v)/ds = |r| (v^2 + r.a); infinity when there is none.
fn periapsis_in_step(gbs: &Gbs, y: &State, f0: &State, h: f64, y1: &State) -> f64 {
    let g0 = dot(&pos(y), &vel(y)).to_f64();
    let g1 = dot(&pos(y1), &vel(y1)).to_f64();
    if !(g0 < 0.0 && g1 >= 0.0) {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, h);
    let mut sigma = h * g0 / (g0 - g1);
    let mut best = f64::INFINITY;
    for _ in 0..30 {
        let ys = gbs.step(y, f0, Dd::new(sigma)).0;
        let (r, v) = (pos(&ys), vel(&ys));
        let (a, rn) = gbs.field.accel(&r);
        best = best.min(rn.to_f64());
        let g = dot(&r, &v).to_f64();
        // |r| is stationary here: r.v at 1e-13 |r||v| leaves |r| right to ~1e-26 relative.
        if g.abs() <= 1e-13 * rn.to_f64() * norm(&v).to_f64() {
            break;
        }
        if g < 0.0 {
            lo = sigma;
        } else {
            hi = sigma;
        }
        let dg = (rn * (dot(&v, &v) + dot(&r, &a))).to_f64();
        let mut next = sigma - g / dg;
        if !(next >= lo && next <= hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - sigma).abs() <= 1e-12 * h {
            break;
        }
        sigma = next;
    }
    best
}

/// Analytic two-body arrival (r, v) after `tof_s` from (r0, v0), elliptic orbits only: Kepler's
/// equation in the eccentric-anomaly change dE solved by Newton in Dd, then Lagrange f and g.
pub fn kepler_reference(mu: f64, r0: [f64; 3], v0: [f64; 3], tof_s: f64) -> ([f64; 3], [f64; 3]) {
    let mu_d = Dd::new(mu);
    let r0d = to_dd3(r0);
    let v0d = to_dd3(v0);
    let r0n = norm(&r0d);
    let alpha = Dd::new(2.0) / r0n - dot(&v0d, &v0d) / mu_d; // 1 / a
    assert!(alpha.hi > 0.0, "kepler_reference: orbit is not elliptic");
    let a = alpha.recip();
    let sqrt_a = a.sqrt();
    let n = (mu_d * alpha * alpha * alpha).sqrt();
    // e sin E0 and e cos E0.
    let c1 = dot(&r0d, &v0d) / (mu_d * a).sqrt();
    let c2 = Dd::ONE - r0n * alpha;
    // Whole revolutions leave the state unchanged: reduce the mean anomaly change to [0, 2 pi).
    let m_total = n * tof_s;
    let revs = (m_total / Dd::TWO_PI).hi.floor();
    let m = m_total - Dd::TWO_PI * revs;
    let t_red = m / n;
    // F(E) = E - c2 sin E + c1 (1 - cos E) - M, increasing (e < 1); bracketed Newton in f64,
    // then polish in Dd.
    let (c1f, c2f, mf) = (c1.to_f64(), c2.to_f64(), m.to_f64());
    let ecc = (c1f * c1f + c2f * c2f).sqrt();
    let (mut lo, mut hi) = (mf - 2.0 * ecc - 1e-9, mf + 2.0 * ecc + 1e-9);
    let mut e_f = mf;
    for _ in 0..200 {
        let (s, c) = e_f.sin_cos();
        let fv = e_f - c2f * s + c1f * (1.0 - c) - mf;
        if fv < 0.0 {
            lo = e_f;
        } else {
            hi = e_f;
        }
        let dfv = 1.0 - c2f * c + c1f * s;
        let mut next = e_f - fv / dfv;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - e_f).abs() < 1e-15 {
            e_f = next;
            break;
        }
        e_f = next;
    }
    let mut de = Dd::new(e_f);
    for _ in 0..3 {
        let (s, c) = de.sin_cos();
        let fv = de - c2 * s + c1 * (Dd::ONE - c) - m;
        let dfv = Dd::ONE - c2 * c + c1 * s;
        de = de - fv / dfv;
    }
    let (s, c) = de.sin_cos();
    let one_c = Dd::ONE - c;
    let rn = a - (a - r0n) * c + dot(&r0d, &v0d) / mu_d.sqrt() * sqrt_a * s;
    let f = Dd::ONE - a / r0n * one_c;
    let g = t_red - (de - s) / n;
    let fdot = -((mu_d * a).sqrt() / (rn * r0n) * s);
    let gdot = Dd::ONE - a / rn * one_c;
    let r: V3 = std::array::from_fn(|i| f * r0d[i] + g * v0d[i]);
    let v: V3 = std::array::from_fn(|i| fdot * r0d[i] + gdot * v0d[i]);
    (to_f64_3(&r), to_f64_3(&v))
}
