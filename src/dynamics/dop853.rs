//! The Dormand–Prince 8(5,3) explicit Runge–Kutta integrator with step-size control and
//! dense output of order 7.
//!
//! Source: E. Hairer, S. P. Nørsett & G. Wanner, *Solving Ordinary Differential Equations I:
//! Nonstiff Problems*, 2nd ed., Springer 1993, §II.5 (method DOP853) and §II.4 (automatic
//! step-size control and the starting step, algorithm of the routine HINIT); the coefficients
//! are those of Hairer & Wanner's Fortran code `dop853.f` (version of 11 October 2004,
//! <http://www.unige.ch/~hairer/software.html>). The method is due to P. J. Prince &
//! J. R. Dormand, "High order embedded Runge-Kutta formulae", J. Comp. Appl. Math. 7 (1981).
//!
//! Conventions and choices, all as in `dop853.f` unless said otherwise:
//! - 12 stages per step, the last stage evaluated at the new point is reused as the first
//!   stage of the next step (FSAL), so an accepted step costs 12 evaluations of `f` and a
//!   rejected one 11.
//! - Error estimate: the 5th-order and 3rd-order embedded combinations, blended as
//!   `err = |h| * E5^2 / sqrt(m (E5^2 + 0.01 E3^2))` where `E5^2 = sum_i (e5_i/sc_i)^2`,
//!   `E3^2 = sum_i (e3_i/sc_i)^2`, `sc_i = atol + rtol * max(|y_i|, |y_new_i|)` and the sums
//!   run over the first `m = error_components` components only (a departure from `dop853.f`,
//!   which always uses all of them: it lets a caller leave variational equations out of the
//!   error control). A step is accepted when `err <= 1`.
//! - Step-size control: `h_new = h / clamp(err^(1/8) / 0.9, 1/6, 1/0.333)` (safety 0.9,
//!   `fac1 = 0.333`, `fac2 = 6`, no Lund stabilisation, `beta = 0`); after a rejection the
//!   step may not grow, and `|h| <= |t_end - t0|`.
//! - Starting step: HINIT's estimate (one extra evaluation of `f`), over the same components
//!   as the error norm.
//! - The last step is shortened to land on `t_end`, and the returned time is `t_end` exactly.
//!   Backward integration (`t_end < t0`) works the same way with negative steps.
//! - Failure instead of panics or silent NaNs: non-finite inputs, a step size collapsing
//!   below `1e-14 * max(|t|, |t_end - t0|)`, more than `max_steps` step attempts (accepted
//!   plus rejected), and a non-finite derivative. A step whose stages produce non-finite
//!   values is rejected and retried three times shorter; if that drives the step size to the
//!   minimum, the error is [`IntegrationError::NonFiniteDerivative`].
//! - Dense output (`dop853.f`'s CONTD8, 3 extra evaluations per step) is built only for the
//!   steps where a [`StepObserver`] asks for it.
//!
//! The integrator is generic over the state size `N` (a `[f64; N]` on the stack) and over the
//! right-hand side `F: FnMut(t, &y, &mut dy)`, so each use is monomorphised and inlined: no
//! heap allocation and no dynamic dispatch in the step loop. Time is in whatever unit `f`
//! uses (seconds in this crate).

/// Tolerances and limits for [`integrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dop853Options {
    /// Relative tolerance (dimensionless, > 0 or with `abs_tol > 0`).
    pub rel_tol: f64,
    /// Absolute tolerance, in the units of each state component (>= 0).
    pub abs_tol: f64,
    /// Most step attempts (accepted plus rejected) before giving up.
    pub max_steps: usize,
    /// How many leading state components take part in the error norm and the starting
    /// step estimate (`N` or more means all of them).
    pub error_components: usize,
}

impl Default for Dop853Options {
    fn default() -> Self {
        Dop853Options {
            rel_tol: 1e-12,
            abs_tol: 1e-12,
            max_steps: 1_000_000,
            error_components: usize::MAX,
        }
    }
}

/// Work counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Dop853Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error too large, or non-finite stages).
    pub rejected_steps: usize,
    /// Evaluations of the right-hand side, including the starting-step estimate and dense
    /// output.
    pub evaluations: usize,
}

/// Result of [`integrate`]: the state at `t_end` and the work counters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dop853Solution<const N: usize> {
    /// Final time, equal to the requested `t_end` bit for bit.
    pub t: f64,
    /// State at `t`.
    pub y: [f64; N],
    /// Work counters.
    pub stats: Dop853Stats,
}

/// Why an integration failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// An input (a time, a state component or a tolerance) is not finite or out of range.
    #[error("invalid integrator input: {what} = {value} ({why})")]
    InvalidInput {
        what: String,
        value: f64,
        why: &'static str,
    },
    /// The step size fell below the minimum (the problem looks singular or stiff there).
    #[error(
        "step size collapsed to {h:.3e} at t = {t:.4e} (minimum {h_min:.3e}); singular or stiff \
         problem"
    )]
    StepSizeTooSmall { t: f64, h: f64, h_min: f64 },
    /// More than `max_steps` step attempts were needed.
    #[error(
        "more than {max_steps} steps needed (stopped at t = {t:.4e} on the way to {t_end:.4e})"
    )]
    MaxStepsExceeded {
        max_steps: usize,
        t: f64,
        t_end: f64,
    },
    /// The right-hand side returned a non-finite value.
    #[error("non-finite derivative (NaN or infinity) at t = {t:.4e}")]
    NonFiniteDerivative { t: f64 },
}

/// Watches the accepted steps of an integration, and may ask for their dense output.
pub trait StepObserver<const N: usize> {
    /// Called after each accepted step from `(t_old, y_old)` to `(t_new, y_new)`. Return
    /// `true` to have [`StepObserver::dense`] called with this step's interpolant.
    #[inline(always)]
    fn accepted(&mut self, t_old: f64, y_old: &[f64; N], t_new: f64, y_new: &[f64; N]) -> bool {
        let _ = (t_old, y_old, t_new, y_new);
        false
    }

    /// Receives the dense output of the step just accepted, when `accepted` asked for it.
    fn dense(&mut self, dense: &DenseOutput<N>) {
        let _ = dense;
    }

    /// Asked after each accepted step (and its dense output): `true` ends the integration
    /// there, before `t_end` (an event the observer found, e.g. a time reached by a
    /// regularised integration whose independent variable is not time).
    #[inline(always)]
    fn stop(&mut self) -> bool {
        false
    }
}

/// An observer that watches nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl<const N: usize> StepObserver<N> for NoObserver {}

/// The 7th-order continuous extension of one accepted step (CONTD8 of `dop853.f`), valid
/// for `t` between the step's start and end.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseOutput<const N: usize> {
    t_old: f64,
    h: f64,
    cont: [[f64; N]; 8],
}

impl<const N: usize> DenseOutput<N> {
    /// Start time of the step.
    pub fn t_start(&self) -> f64 {
        self.t_old
    }

    /// End time of the step (`t_start + h`; the integrator's own end time may differ from it
    /// by rounding on the last step).
    pub fn t_end(&self) -> f64 {
        self.t_old + self.h
    }

    /// Interpolated component `i` at time `t`.
    #[inline]
    pub fn component(&self, i: usize, t: f64) -> f64 {
        let s = (t - self.t_old) / self.h;
        let s1 = 1.0 - s;
        let c = &self.cont;
        let conpar = c[4][i] + s * (c[5][i] + s1 * (c[6][i] + s * c[7][i]));
        c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * conpar)))
    }

    /// Interpolated state at time `t`.
    pub fn eval(&self, t: f64) -> [f64; N] {
        let mut y = [0.0; N];
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = self.component(i, t);
        }
        y
    }
}

/// Butcher tableau of DOP853, from `dop853.f` (Hairer & Wanner).
#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
mod tableau {
    pub const C2: f64 = 0.526001519587677318785587544488e-01;
    pub const C3: f64 = 0.789002279381515978178381316732e-01;
    pub const C4: f64 = 0.118350341907227396726757197510e+00;
    pub const C5: f64 = 0.281649658092772603273242802490e+00;
    pub const C6: f64 = 0.333333333333333333333333333333e+00;
    pub const C7: f64 = 0.25e+00;
    pub const C8: f64 = 0.307692307692307692307692307692e+00;
    pub const C9: f64 = 0.651282051282051282051282051282e+00;
    pub const C10: f64 = 0.6e+00;
    pub const C11: f64 = 0.857142857142857142857142857142e+00;
    pub const C14: f64 = 0.1e+00;
    pub const C15: f64 = 0.2e+00;
    pub const C16: f64 = 0.777777777777777777777777777778e+00;

    pub const B1: f64 = 5.42937341165687622380535766363e-2;
    pub const B6: f64 = 4.45031289275240888144113950566e0;
    pub const B7: f64 = 1.89151789931450038304281599044e0;
    pub const B8: f64 = -5.8012039600105847814672114227e0;
    pub const B9: f64 = 3.1116436695781989440891606237e-1;
    pub const B10: f64 = -1.52160949662516078556178806805e-1;
    pub const B11: f64 = 2.01365400804030348374776537501e-1;
    pub const B12: f64 = 4.47106157277725905176885569043e-2;

    pub const BHH1: f64 = 0.244094488188976377952755905512e+00;
    pub const BHH2: f64 = 0.733846688281611857341361741547e+00;
    pub const BHH3: f64 = 0.220588235294117647058823529412e-01;

    pub const ER1: f64 = 0.1312004499419488073250102996e-01;
    pub const ER6: f64 = -0.1225156446376204440720569753e+01;
    pub const ER7: f64 = -0.4957589496572501915214079952e+00;
    pub const ER8: f64 = 0.1664377182454986536961530415e+01;
    pub const ER9: f64 = -0.3503288487499736816886487290e+00;
    pub const ER10: f64 = 0.3341791187130174790297318841e+00;
    pub const ER11: f64 = 0.8192320648511571246570742613e-01;
    pub const ER12: f64 = -0.2235530786388629525884427845e-01;

    pub const A21: f64 = 5.26001519587677318785587544488e-2;
    pub const A31: f64 = 1.97250569845378994544595329183e-2;
    pub const A32: f64 = 5.91751709536136983633785987549e-2;
    pub const A41: f64 = 2.95875854768068491816892993775e-2;
    pub const A43: f64 = 8.87627564304205475450678981324e-2;
    pub const A51: f64 = 2.41365134159266685502369798665e-1;
    pub const A53: f64 = -8.84549479328286085344864962717e-1;
    pub const A54: f64 = 9.24834003261792003115737966543e-1;
    pub const A61: f64 = 3.7037037037037037037037037037e-2;
    pub const A64: f64 = 1.70828608729473871279604482173e-1;
    pub const A65: f64 = 1.25467687566822425016691814123e-1;
    pub const A71: f64 = 3.7109375e-2;
    pub const A74: f64 = 1.70252211019544039314978060272e-1;
    pub const A75: f64 = 6.02165389804559606850219397283e-2;
    pub const A76: f64 = -1.7578125e-2;
    pub const A81: f64 = 3.70920001185047927108779319836e-2;
    pub const A84: f64 = 1.70383925712239993810214054705e-1;
    pub const A85: f64 = 1.07262030446373284651809199168e-1;
    pub const A86: f64 = -1.53194377486244017527936158236e-2;
    pub const A87: f64 = 8.27378916381402288758473766002e-3;
    pub const A91: f64 = 6.24110958716075717114429577812e-1;
    pub const A94: f64 = -3.36089262944694129406857109825e0;
    pub const A95: f64 = -8.68219346841726006818189891453e-1;
    pub const A96: f64 = 2.75920996994467083049415600797e1;
    pub const A97: f64 = 2.01540675504778934086186788979e1;
    pub const A98: f64 = -4.34898841810699588477366255144e1;
    pub const A101: f64 = 4.77662536438264365890433908527e-1;
    pub const A104: f64 = -2.48811461997166764192642586468e0;
    pub const A105: f64 = -5.90290826836842996371446475743e-1;
    pub const A106: f64 = 2.12300514481811942347288949897e1;
    pub const A107: f64 = 1.52792336328824235832596922938e1;
    pub const A108: f64 = -3.32882109689848629194453265587e1;
    pub const A109: f64 = -2.03312017085086261358222928593e-2;
    pub const A111: f64 = -9.3714243008598732571704021658e-1;
    pub const A114: f64 = 5.18637242884406370830023853209e0;
    pub const A115: f64 = 1.09143734899672957818500254654e0;
    pub const A116: f64 = -8.14978701074692612513997267357e0;
    pub const A117: f64 = -1.85200656599969598641566180701e1;
    pub const A118: f64 = 2.27394870993505042818970056734e1;
    pub const A119: f64 = 2.49360555267965238987089396762e0;
    pub const A1110: f64 = -3.0467644718982195003823669022e0;
    pub const A121: f64 = 2.27331014751653820792359768449e0;
    pub const A124: f64 = -1.05344954667372501984066689879e1;
    pub const A125: f64 = -2.00087205822486249909675718444e0;
    pub const A126: f64 = -1.79589318631187989172765950534e1;
    pub const A127: f64 = 2.79488845294199600508499808837e1;
    pub const A128: f64 = -2.85899827713502369474065508674e0;
    pub const A129: f64 = -8.87285693353062954433549289258e0;
    pub const A1210: f64 = 1.23605671757943030647266201528e1;
    pub const A1211: f64 = 6.43392746015763530355970484046e-1;

    // Stages 14-16, used only by the dense output.
    pub const A141: f64 = 5.61675022830479523392909219681e-2;
    pub const A147: f64 = 2.53500210216624811088794765333e-1;
    pub const A148: f64 = -2.46239037470802489917441475441e-1;
    pub const A149: f64 = -1.24191423263816360469010140626e-1;
    pub const A1410: f64 = 1.5329179827876569731206322685e-1;
    pub const A1411: f64 = 8.20105229563468988491666602057e-3;
    pub const A1412: f64 = 7.56789766054569976138603589584e-3;
    pub const A1413: f64 = -8.298e-3;
    pub const A151: f64 = 3.18346481635021405060768473261e-2;
    pub const A156: f64 = 2.83009096723667755288322961402e-2;
    pub const A157: f64 = 5.35419883074385676223797384372e-2;
    pub const A158: f64 = -5.49237485713909884646569340306e-2;
    pub const A1511: f64 = -1.08347328697249322858509316994e-4;
    pub const A1512: f64 = 3.82571090835658412954920192323e-4;
    pub const A1513: f64 = -3.40465008687404560802977114492e-4;
    pub const A1514: f64 = 1.41312443674632500278074618366e-1;
    pub const A161: f64 = -4.28896301583791923408573538692e-1;
    pub const A166: f64 = -4.69762141536116384314449447206e0;
    pub const A167: f64 = 7.68342119606259904184240953878e0;
    pub const A168: f64 = 4.06898981839711007970213554331e0;
    pub const A169: f64 = 3.56727187455281109270669543021e-1;
    pub const A1613: f64 = -1.39902416515901462129418009734e-3;
    pub const A1614: f64 = 2.9475147891527723389556272149e0;
    pub const A1615: f64 = -9.15095847217987001081870187138e0;

    // Dense-output coefficients, rows 4 to 7 of CONTD8's polynomial.
    pub const D41: f64 = -0.84289382761090128651353491142e+01;
    pub const D46: f64 = 0.56671495351937776962531783590e+00;
    pub const D47: f64 = -0.30689499459498916912797304727e+01;
    pub const D48: f64 = 0.23846676565120698287728149680e+01;
    pub const D49: f64 = 0.21170345824450282767155149946e+01;
    pub const D410: f64 = -0.87139158377797299206789907490e+00;
    pub const D411: f64 = 0.22404374302607882758541771650e+01;
    pub const D412: f64 = 0.63157877876946881815570249290e+00;
    pub const D413: f64 = -0.88990336451333310820698117400e-01;
    pub const D414: f64 = 0.18148505520854727256656404962e+02;
    pub const D415: f64 = -0.91946323924783554000451984436e+01;
    pub const D416: f64 = -0.44360363875948939664310572000e+01;
    pub const D51: f64 = 0.10427508642579134603413151009e+02;
    pub const D56: f64 = 0.24228349177525818288430175319e+03;
    pub const D57: f64 = 0.16520045171727028198505394887e+03;
    pub const D58: f64 = -0.37454675472269020279518312152e+03;
    pub const D59: f64 = -0.22113666853125306036270938578e+02;
    pub const D510: f64 = 0.77334326684722638389603898808e+01;
    pub const D511: f64 = -0.30674084731089398182061213626e+02;
    pub const D512: f64 = -0.93321305264302278729567221706e+01;
    pub const D513: f64 = 0.15697238121770843886131091075e+02;
    pub const D514: f64 = -0.31139403219565177677282850411e+02;
    pub const D515: f64 = -0.93529243588444783865713862664e+01;
    pub const D516: f64 = 0.35816841486394083752465898540e+02;
    pub const D61: f64 = 0.19985053242002433820987653617e+02;
    pub const D66: f64 = -0.38703730874935176555105901742e+03;
    pub const D67: f64 = -0.18917813819516756882830838328e+03;
    pub const D68: f64 = 0.52780815920542364900561016686e+03;
    pub const D69: f64 = -0.11573902539959630126141871134e+02;
    pub const D610: f64 = 0.68812326946963000169666922661e+01;
    pub const D611: f64 = -0.10006050966910838403183860980e+01;
    pub const D612: f64 = 0.77771377980534432092869265740e+00;
    pub const D613: f64 = -0.27782057523535084065932004339e+01;
    pub const D614: f64 = -0.60196695231264120758267380846e+02;
    pub const D615: f64 = 0.84320405506677161018159903784e+02;
    pub const D616: f64 = 0.11992291136182789328035130030e+02;
    pub const D71: f64 = -0.25693933462703749003312586129e+02;
    pub const D76: f64 = -0.15418974869023643374053993627e+03;
    pub const D77: f64 = -0.23152937917604549567536039109e+03;
    pub const D78: f64 = 0.35763911791061412378285349910e+03;
    pub const D79: f64 = 0.93405324183624310003907691704e+02;
    pub const D710: f64 = -0.37458323136451633156875139351e+02;
    pub const D711: f64 = 0.10409964950896230045147246184e+03;
    pub const D712: f64 = 0.29840293426660503123344363579e+02;
    pub const D713: f64 = -0.43533456590011143754432175058e+02;
    pub const D714: f64 = 0.96324553959188282948394950600e+02;
    pub const D715: f64 = -0.39177261675615439165231486172e+02;
    pub const D716: f64 = -0.14972683625798562581422125276e+03;
}

use tableau::*;

/// Safety factor of the step-size controller.
const SAFE: f64 = 0.9;
/// `1/fac1`: a step may shrink by at most this factor (`fac1 = 0.333`).
const FACC1: f64 = 1.0 / 0.333;
/// `1/fac2`: a step may grow by at most the factor `fac2 = 6`.
const FACC2: f64 = 1.0 / 6.0;
/// Minimum step relative to `max(|t|, |t_end - t0|)`.
const H_MIN_REL: f64 = 1e-14;

/// `out = y + h * sum_j coef_j * k_j`, component by component.
macro_rules! stage {
    ($out:ident = $y:ident + $h:ident * ($c0:expr, $k0:ident $(; $c:expr, $k:ident)*)) => {
        for i in 0..N {
            $out[i] = $y[i] + $h * ($c0 * $k0[i] $(+ $c * $k[i])*);
        }
    };
}

/// Integrates `dy/dt = f(t, y)` from `(t0, y0)` to `t_end` (forward or backward) with DOP853.
///
/// `f(t, y, dy)` writes the derivative into `dy`. The observer sees every accepted step (pass
/// `&mut NoObserver` when nothing needs watching). `t_end == t0` returns `y0` without
/// evaluating `f` beyond one finiteness check of the initial derivative.
#[inline]
pub fn integrate<const N: usize, F, O>(
    f: F,
    t0: f64,
    y0: &[f64; N],
    t_end: f64,
    opts: &Dop853Options,
    observer: &mut O,
) -> Result<Dop853Solution<N>, IntegrationError>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
    O: StepObserver<N>,
{
    integrate_from_step(f, t0, y0, t_end, opts, observer, None)
}

/// [`integrate`] whose first step tries `first_step` (its size; the direction is that of
/// `t_end - t0`) instead of HINIT's estimate: for a short remainder of an arc whose step size is
/// already known, which then takes one step instead of HINIT's cautious start.
#[inline]
pub fn integrate_from_step<const N: usize, F, O>(
    mut f: F,
    t0: f64,
    y0: &[f64; N],
    t_end: f64,
    opts: &Dop853Options,
    observer: &mut O,
    first_step: Option<f64>,
) -> Result<Dop853Solution<N>, IntegrationError>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
    O: StepObserver<N>,
{
    validate(t0, y0, t_end, opts)?;
    let m = opts.error_components.clamp(1, N.max(1));
    let (rtol, atol) = (opts.rel_tol, opts.abs_tol);

    let mut stats = Dop853Stats::default();
    let mut t = t0;
    let mut y = *y0;
    let mut k1 = [0.0; N];
    f(t, &y, &mut k1);
    stats.evaluations += 1;
    if !all_finite(&k1) {
        return Err(IntegrationError::NonFiniteDerivative { t });
    }
    if t_end == t0 {
        return Ok(Dop853Solution { t, y, stats });
    }

    let span = t_end - t0;
    let dir = span.signum();
    let hmax = span.abs();
    let h_min_base = H_MIN_REL * hmax;

    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut h = match first_step.filter(|h| h.is_finite() && *h != 0.0) {
        Some(h0) => dir * h0.abs().min(hmax),
        None => {
            stats.evaluations += 1;
            let norm = ErrorNorm { m, rtol, atol };
            hinit(&mut f, t, &y, &k1, span, &norm, (&mut k2, &mut k3))
        }
    };

    let mut k4 = [0.0; N];
    let mut k5 = [0.0; N];
    let mut k6 = [0.0; N];
    let mut k7 = [0.0; N];
    let mut k8 = [0.0; N];
    let mut k9 = [0.0; N];
    let mut k10 = [0.0; N];
    let mut k11 = [0.0; N];
    let mut k12 = [0.0; N];
    let mut k13 = [0.0; N];
    let mut ys = [0.0; N];
    let mut y_new = [0.0; N];
    let mut incr = [0.0; N];

    let mut reject = false;
    let mut last_failure_nonfinite = false;
    let mut attempts = 0usize;

    loop {
        if attempts >= opts.max_steps {
            return Err(IntegrationError::MaxStepsExceeded {
                max_steps: opts.max_steps,
                t,
                t_end,
            });
        }
        let h_min = h_min_base.max(H_MIN_REL * t.abs());
        if h.is_nan() || h.abs() < h_min {
            return Err(if last_failure_nonfinite {
                IntegrationError::NonFiniteDerivative { t }
            } else {
                IntegrationError::StepSizeTooSmall { t, h, h_min }
            });
        }
        let mut last = false;
        if (t + 1.01 * h - t_end) * dir > 0.0 {
            h = t_end - t;
            last = true;
        }
        attempts += 1;

        // The twelve stages.
        stage!(ys = y + h * (A21, k1));
        f(t + C2 * h, &ys, &mut k2);
        stage!(ys = y + h * (A31, k1; A32, k2));
        f(t + C3 * h, &ys, &mut k3);
        stage!(ys = y + h * (A41, k1; A43, k3));
        f(t + C4 * h, &ys, &mut k4);
        stage!(ys = y + h * (A51, k1; A53, k3; A54, k4));
        f(t + C5 * h, &ys, &mut k5);
        stage!(ys = y + h * (A61, k1; A64, k4; A65, k5));
        f(t + C6 * h, &ys, &mut k6);
        stage!(ys = y + h * (A71, k1; A74, k4; A75, k5; A76, k6));
        f(t + C7 * h, &ys, &mut k7);
        stage!(ys = y + h * (A81, k1; A84, k4; A85, k5; A86, k6; A87, k7));
        f(t + C8 * h, &ys, &mut k8);
        stage!(ys = y + h * (A91, k1; A94, k4; A95, k5; A96, k6; A97, k7; A98, k8));
        f(t + C9 * h, &ys, &mut k9);
        stage!(ys = y + h * (A101, k1; A104, k4; A105, k5; A106, k6; A107, k7; A108, k8; A109, k9));
        f(t + C10 * h, &ys, &mut k10);
        stage!(ys = y + h * (A111, k1; A114, k4; A115, k5; A116, k6; A117, k7; A118, k8;
            A119, k9; A1110, k10));
        f(t + C11 * h, &ys, &mut k11);
        let t_new = if last { t_end } else { t + h };
        stage!(ys = y + h * (A121, k1; A124, k4; A125, k5; A126, k6; A127, k7; A128, k8;
            A129, k9; A1210, k10; A1211, k11));
        f(t_new, &ys, &mut k12);
        stats.evaluations += 11;

        // 8th-order solution and the blended 5th/3rd-order error estimate.
        for i in 0..N {
            incr[i] = B1 * k1[i]
                + B6 * k6[i]
                + B7 * k7[i]
                + B8 * k8[i]
                + B9 * k9[i]
                + B10 * k10[i]
                + B11 * k11[i]
                + B12 * k12[i];
            y_new[i] = y[i] + h * incr[i];
        }
        let mut err5 = 0.0;
        let mut err3 = 0.0;
        for i in 0..m {
            let sk = atol + rtol * y[i].abs().max(y_new[i].abs());
            // The 8th-order increment minus the 3rd-order one (bhh), as in dop853.f.
            let e3 = incr[i] - BHH1 * k1[i] - BHH2 * k9[i] - BHH3 * k12[i];
            let e5 = ER1 * k1[i]
                + ER6 * k6[i]
                + ER7 * k7[i]
                + ER8 * k8[i]
                + ER9 * k9[i]
                + ER10 * k10[i]
                + ER11 * k11[i]
                + ER12 * k12[i];
            err3 += (e3 / sk) * (e3 / sk);
            err5 += (e5 / sk) * (e5 / sk);
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h.abs() * err5 * (1.0 / (m as f64 * deno)).sqrt();

        let mut finite = err.is_finite() && all_finite(&y_new);
        if finite && err <= 1.0 {
            f(t_new, &y_new, &mut k13);
            stats.evaluations += 1;
            finite = all_finite(&k13);
        }
        if !finite {
            // Non-finite stages: retry much shorter, never longer.
            last_failure_nonfinite = true;
            stats.rejected_steps += 1;
            reject = true;
            h /= FACC1;
            continue;
        }

        // err^(1/8) by three square roots: much cheaper than powf, and on the critical path.
        let fac11 = err.sqrt().sqrt().sqrt();
        let fac = FACC2.max(FACC1.min(fac11 / SAFE));
        let mut h_new = h / fac;

        if err <= 1.0 {
            stats.steps += 1;
            last_failure_nonfinite = false;

            if observer.accepted(t, &y, t_new, &y_new) {
                let ks = [&k1, &k6, &k7, &k8, &k9, &k10, &k11, &k12, &k13];
                let dense = build_dense(&mut f, (t, h), &y, &y_new, ks);
                stats.evaluations += 3;
                observer.dense(&dense);
            }

            y = y_new;
            k1 = k13;
            t = t_new;
            if last || observer.stop() {
                return Ok(Dop853Solution { t, y, stats });
            }
            if h_new.abs() > hmax {
                h_new = dir * hmax;
            }
            if reject {
                h_new = dir * h_new.abs().min(h.abs());
            }
            reject = false;
        } else {
            h_new = h / FACC1.min(fac11 / SAFE);
            reject = true;
            stats.rejected_steps += 1;
        }
        h = h_new;
    }
}

/// Checks times, the initial state and the options.
fn validate<const N: usize>(
    t0: f64,
    y0: &[f64; N],
    t_end: f64,
    opts: &Dop853Options,
) -> Result<(), IntegrationError> {
    let bad =
        |what: String, value: f64, why| Err(IntegrationError::InvalidInput { what, value, why });
    if !t0.is_finite() {
        return bad("t0".into(), t0, "must be finite");
    }
    if !t_end.is_finite() {
        return bad("t_end".into(), t_end, "must be finite");
    }
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return bad(format!("y0[{i}]"), y0[i], "must be finite");
    }
    if !(opts.rel_tol.is_finite() && opts.rel_tol >= 0.0) {
        return bad("rel_tol".into(), opts.rel_tol, "must be finite and >= 0");
    }
    if !(opts.abs_tol.is_finite() && opts.abs_tol >= 0.0) {
        return bad("abs_tol".into(), opts.abs_tol, "must be finite and >= 0");
    }
    if opts.rel_tol == 0.0 && opts.abs_tol == 0.0 {
        return bad(
            "rel_tol".into(),
            0.0,
            "rel_tol and abs_tol cannot both be 0",
        );
    }
    if opts.max_steps == 0 {
        return bad("max_steps".into(), 0.0, "must be at least 1");
    }
    Ok(())
}

#[inline(always)]
fn all_finite<const N: usize>(v: &[f64; N]) -> bool {
    // x * 0 is 0 for finite x and NaN for an infinity or a NaN: one branch-free pass.
    v.iter().fold(0.0, |acc, x| acc + x * 0.0) == 0.0
}

/// HINIT of `dop853.f`: a starting step from an explicit Euler step and the requirement
/// `|h|^8 * max(|f0|, |f'|) = 0.01` in the weighted norm (one evaluation of `f`).
/// `span` is the signed length of the integration, `(y1, f1)` scratch space.
#[inline]
fn hinit<const N: usize, F>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    span: f64,
    norm: &ErrorNorm,
    (y1, f1): (&mut [f64; N], &mut [f64; N]),
) -> f64
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let ErrorNorm { m, rtol, atol } = *norm;
    let (dir, hmax) = (span.signum(), span.abs());
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for i in 0..m {
        let sk = atol + rtol * y[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (y[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(hmax) * dir;
    for i in 0..N {
        y1[i] = y[i] + h * f0[i];
    }
    f(t + h, y1, f1);
    let mut der2 = 0.0;
    for i in 0..m {
        let sk = atol + rtol * y[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h.abs();
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 || !der12.is_finite() {
        (h.abs() * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / 8.0)
    };
    (100.0 * h.abs()).min(h1).min(hmax) * dir
}

/// The weighted error norm's settings: the first `m` components, weights atol + rtol |y_i|.
#[derive(Clone, Copy)]
struct ErrorNorm {
    m: usize,
    rtol: f64,
    atol: f64,
}

/// Three more stages and the CONTD8 coefficients of the step `t -> t + h` (`ks`: the stages
/// k1, k6 .. k13).
#[inline(never)]
fn build_dense<const N: usize, F>(
    f: &mut F,
    (t, h): (f64, f64),
    y: &[f64; N],
    y_new: &[f64; N],
    ks: [&[f64; N]; 9],
) -> DenseOutput<N>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let [k1, k6, k7, k8, k9, k10, k11, k12, k13] = ks;
    let mut cont = [[0.0; N]; 8];
    for i in 0..N {
        let ydiff = y_new[i] - y[i];
        let bspl = h * k1[i] - ydiff;
        cont[0][i] = y[i];
        cont[1][i] = ydiff;
        cont[2][i] = bspl;
        cont[3][i] = ydiff - h * k13[i] - bspl;
        cont[4][i] = D41 * k1[i]
            + D46 * k6[i]
            + D47 * k7[i]
            + D48 * k8[i]
            + D49 * k9[i]
            + D410 * k10[i]
            + D411 * k11[i]
            + D412 * k12[i];
        cont[5][i] = D51 * k1[i]
            + D56 * k6[i]
            + D57 * k7[i]
            + D58 * k8[i]
            + D59 * k9[i]
            + D510 * k10[i]
            + D511 * k11[i]
            + D512 * k12[i];
        cont[6][i] = D61 * k1[i]
            + D66 * k6[i]
            + D67 * k7[i]
            + D68 * k8[i]
            + D69 * k9[i]
            + D610 * k10[i]
            + D611 * k11[i]
            + D612 * k12[i];
        cont[7][i] = D71 * k1[i]
            + D76 * k6[i]
            + D77 * k7[i]
            + D78 * k8[i]
            + D79 * k9[i]
            + D710 * k10[i]
            + D711 * k11[i]
            + D712 * k12[i];
    }
    let mut ys = [0.0; N];
    let mut k14 = [0.0; N];
    let mut k15 = [0.0; N];
    let mut k16 = [0.0; N];
    stage!(ys = y + h * (A141, k1; A147, k7; A148, k8; A149, k9; A1410, k10; A1411, k11;
        A1412, k12; A1413, k13));
    f(t + C14 * h, &ys, &mut k14);
    stage!(ys = y + h * (A151, k1; A156, k6; A157, k7; A158, k8; A1511, k11; A1512, k12;
        A1513, k13; A1514, k14));
    f(t + C15 * h, &ys, &mut k15);
    stage!(ys = y + h * (A161, k1; A166, k6; A167, k7; A168, k8; A169, k9; A1613, k13;
        A1614, k14; A1615, k15));
    f(t + C16 * h, &ys, &mut k16);
    for i in 0..N {
        cont[4][i] =
            h * (cont[4][i] + D413 * k13[i] + D414 * k14[i] + D415 * k15[i] + D416 * k16[i]);
        cont[5][i] =
            h * (cont[5][i] + D513 * k13[i] + D514 * k14[i] + D515 * k15[i] + D516 * k16[i]);
        cont[6][i] =
            h * (cont[6][i] + D613 * k13[i] + D614 * k14[i] + D615 * k15[i] + D616 * k16[i]);
        cont[7][i] =
            h * (cont[7][i] + D713 * k13[i] + D714 * k14[i] + D715 * k15[i] + D716 * k16[i]);
    }
    DenseOutput { t_old: t, h, cont }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of the tableau as (c_i, [(j, a_ij)]), stages 2..=12 and 14..=16 (1-based).
    fn rows() -> Vec<(f64, Vec<f64>)> {
        let row = |c: f64, a: &[(usize, f64)]| {
            let mut v = vec![0.0; 16];
            for &(j, x) in a {
                v[j - 1] = x;
            }
            (c, v)
        };
        vec![
            row(C2, &[(1, A21)]),
            row(C3, &[(1, A31), (2, A32)]),
            row(C4, &[(1, A41), (3, A43)]),
            row(C5, &[(1, A51), (3, A53), (4, A54)]),
            row(C6, &[(1, A61), (4, A64), (5, A65)]),
            row(C7, &[(1, A71), (4, A74), (5, A75), (6, A76)]),
            row(C8, &[(1, A81), (4, A84), (5, A85), (6, A86), (7, A87)]),
            row(
                C9,
                &[(1, A91), (4, A94), (5, A95), (6, A96), (7, A97), (8, A98)],
            ),
            row(
                C10,
                &[
                    (1, A101),
                    (4, A104),
                    (5, A105),
                    (6, A106),
                    (7, A107),
                    (8, A108),
                    (9, A109),
                ],
            ),
            row(
                C11,
                &[
                    (1, A111),
                    (4, A114),
                    (5, A115),
                    (6, A116),
                    (7, A117),
                    (8, A118),
                    (9, A119),
                    (10, A1110),
                ],
            ),
            row(
                1.0,
                &[
                    (1, A121),
                    (4, A124),
                    (5, A125),
                    (6, A126),
                    (7, A127),
                    (8, A128),
                    (9, A129),
                    (10, A1210),
                    (11, A1211),
                ],
            ),
            row(
                C14,
                &[
                    (1, A141),
                    (7, A147),
                    (8, A148),
                    (9, A149),
                    (10, A1410),
                    (11, A1411),
                    (12, A1412),
                    (13, A1413),
                ],
            ),
            row(
                C15,
                &[
                    (1, A151),
                    (6, A156),
                    (7, A157),
                    (8, A158),
                    (11, A1511),
                    (12, A1512),
                    (13, A1513),
                    (14, A1514),
                ],
            ),
            row(
                C16,
                &[
                    (1, A161),
                    (6, A166),
                    (7, A167),
                    (8, A168),
                    (9, A169),
                    (13, A1613),
                    (14, A1614),
                    (15, A1615),
                ],
            ),
        ]
    }

    #[test]
    fn tableau_row_sums_and_quadrature_conditions() {
        for (k, (c, a)) in rows().iter().enumerate() {
            let s: f64 = a.iter().sum();
            assert!((s - c).abs() < 1e-14, "row {k}: sum {s} vs c {c}");
        }
        // sum b_i c_i^(q-1) = 1/q for q = 1..=8 (the 8th-order quadrature conditions).
        let bc = [
            (B1, 0.0),
            (B6, C6),
            (B7, C7),
            (B8, C8),
            (B9, C9),
            (B10, C10),
            (B11, C11),
            (B12, 1.0),
        ];
        for q in 1..=8 {
            let s: f64 = bc.iter().map(|&(b, c)| b * c.powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-13, "q = {q}: {s}");
        }
        // Order conditions with the matrix A (stages 1..=12): b.A c^(q-1) = 1/(q(q+1)) and
        // b.A.A c^(q-1) = 1/(q(q+1)(q+2)), trees of order up to 8.
        let mut a = [[0.0f64; 12]; 12];
        let mut c = [0.0f64; 12];
        for (k, (ck, row)) in rows().iter().take(11).enumerate() {
            c[k + 1] = *ck;
            a[k + 1].copy_from_slice(&row[..12]);
        }
        let mut b = [0.0f64; 12];
        for (i, v) in [
            (0, B1),
            (5, B6),
            (6, B7),
            (7, B8),
            (8, B9),
            (9, B10),
            (10, B11),
            (11, B12),
        ] {
            b[i] = v;
        }
        let mat_vec = |v: &[f64; 12]| {
            let mut out = [0.0; 12];
            for i in 0..12 {
                out[i] = (0..12).map(|j| a[i][j] * v[j]).sum();
            }
            out
        };
        let dot = |u: &[f64; 12], v: &[f64; 12]| (0..12).map(|i| u[i] * v[i]).sum::<f64>();
        for q in 1..=7 {
            let cq = c.map(|x| x.powi(q - 1));
            let ac = mat_vec(&cq);
            let want = 1.0 / (q * (q + 1)) as f64;
            assert!((dot(&b, &ac) - want).abs() < 1e-13, "b.A.c^{}", q - 1);
            if q <= 6 {
                let aac = mat_vec(&ac);
                let want = 1.0 / (q * (q + 1) * (q + 2)) as f64;
                assert!((dot(&b, &aac) - want).abs() < 1e-13, "b.A.A.c^{}", q - 1);
            }
        }
        let er = [ER1, ER6, ER7, ER8, ER9, ER10, ER11, ER12];
        assert!(er.iter().sum::<f64>().abs() < 1e-13);
        assert!((BHH1 + BHH2 + BHH3 - 1.0).abs() < 1e-15);
    }

    /// y'' = -y as a first-order system; exact solution (cos t, -sin t).
    fn oscillator(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }

    #[test]
    fn accuracy_improves_with_tolerance_and_lands_on_t_end() {
        let t_end = 10.0 * std::f64::consts::PI + 0.123;
        let mut last_err = f64::INFINITY;
        let mut last_evals = 0;
        for tol in [1e-6, 1e-9, 1e-12] {
            let opts = Dop853Options {
                rel_tol: tol,
                abs_tol: tol,
                ..Default::default()
            };
            let sol =
                integrate(oscillator, 0.0, &[1.0, 0.0], t_end, &opts, &mut NoObserver).unwrap();
            assert_eq!(sol.t, t_end);
            let err = (sol.y[0] - t_end.cos()).abs() + (sol.y[1] + t_end.sin()).abs();
            assert!(err < 100.0 * tol, "tol {tol}: error {err:e}");
            assert!(err < last_err && sol.stats.evaluations > last_evals);
            assert_eq!(
                sol.stats.evaluations,
                2 + 12 * sol.stats.steps + 11 * sol.stats.rejected_steps,
                "{:?}",
                sol.stats
            );
            last_err = err;
            last_evals = sol.stats.evaluations;
        }
    }

    #[test]
    fn backward_integration_inverts_forward() {
        let opts = Dop853Options::default();
        let y0 = [0.3, -1.2];
        let fwd = integrate(oscillator, 2.0, &y0, 9.5, &opts, &mut NoObserver).unwrap();
        let back = integrate(oscillator, 9.5, &fwd.y, 2.0, &opts, &mut NoObserver).unwrap();
        assert_eq!(back.t, 2.0);
        assert!((back.y[0] - y0[0]).abs() < 1e-11 && (back.y[1] - y0[1]).abs() < 1e-11);
    }

    #[test]
    fn exponential_reaches_e() {
        let opts = Dop853Options {
            rel_tol: 1e-13,
            abs_tol: 0.0,
            ..Default::default()
        };
        let f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = y[0];
        let sol = integrate(f, 0.0, &[1.0], 1.0, &opts, &mut NoObserver).unwrap();
        assert!(
            (sol.y[0] - std::f64::consts::E).abs() < 1e-12,
            "{}",
            sol.y[0]
        );
    }

    struct Collect {
        worst: f64,
        steps_seen: usize,
    }

    impl StepObserver<2> for Collect {
        fn accepted(&mut self, _t0: f64, _y0: &[f64; 2], _t1: f64, _y1: &[f64; 2]) -> bool {
            self.steps_seen += 1;
            true
        }
        fn dense(&mut self, d: &DenseOutput<2>) {
            let (a, b) = (d.t_start(), d.t_end());
            assert_eq!(d.eval(a), d.cont[0]);
            for k in 1..10 {
                let t = a + (b - a) * k as f64 / 10.0;
                let y = d.eval(t);
                let e = (y[0] - t.cos()).abs() + (y[1] + t.sin()).abs();
                self.worst = self.worst.max(e);
            }
        }
    }

    #[test]
    fn dense_output_is_accurate_inside_steps() {
        let opts = Dop853Options {
            rel_tol: 1e-10,
            abs_tol: 1e-10,
            ..Default::default()
        };
        let mut obs = Collect {
            worst: 0.0,
            steps_seen: 0,
        };
        let sol = integrate(oscillator, 0.0, &[1.0, 0.0], 20.0, &opts, &mut obs).unwrap();
        assert_eq!(obs.steps_seen, sol.stats.steps);
        assert!(obs.worst < 1e-8, "dense error {:e}", obs.worst);
        assert_eq!(
            sol.stats.evaluations,
            2 + 15 * sol.stats.steps + 11 * sol.stats.rejected_steps
        );
    }

    #[test]
    fn error_control_can_ignore_trailing_components() {
        // The second system carries a copy of the oscillator that is ignored by the error
        // norm: the steps, and the leading components, are identical to the plain run.
        let opts = Dop853Options::default();
        let plain = integrate(oscillator, 0.0, &[1.0, 0.0], 7.0, &opts, &mut NoObserver).unwrap();
        let f4 = |_t: f64, y: &[f64; 4], dy: &mut [f64; 4]| {
            dy[0] = y[1];
            dy[1] = -y[0];
            dy[2] = y[3];
            dy[3] = -4.0 * y[2];
        };
        let o2 = Dop853Options {
            error_components: 2,
            ..opts
        };
        let ext = integrate(f4, 0.0, &[1.0, 0.0, 1.0, 0.0], 7.0, &o2, &mut NoObserver).unwrap();
        assert_eq!(plain.stats.steps, ext.stats.steps);
        assert_eq!(&plain.y[..], &ext.y[..2]);
    }

    #[test]
    fn failures_are_errors_not_panics() {
        let opts = Dop853Options::default();
        // Blow-up at t = 1: y' = y^2, y(0) = 1.
        let blow = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = y[0] * y[0];
        let e = integrate(blow, 0.0, &[1.0], 2.0, &opts, &mut NoObserver).unwrap_err();
        assert!(
            matches!(
                e,
                IntegrationError::StepSizeTooSmall { .. }
                    | IntegrationError::NonFiniteDerivative { .. }
            ),
            "{e}"
        );
        if let IntegrationError::StepSizeTooSmall { t, .. } = e {
            assert!((t - 1.0).abs() < 1e-3, "{t}");
        }

        let few = Dop853Options {
            max_steps: 5,
            ..opts
        };
        let e = integrate(oscillator, 0.0, &[1.0, 0.0], 100.0, &few, &mut NoObserver).unwrap_err();
        assert!(
            matches!(e, IntegrationError::MaxStepsExceeded { max_steps: 5, .. }),
            "{e}"
        );

        let nan = |_t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = f64::NAN;
        let e = integrate(nan, 0.0, &[1.0], 1.0, &opts, &mut NoObserver).unwrap_err();
        assert_eq!(e, IntegrationError::NonFiniteDerivative { t: 0.0 });

        // Finite at the start, NaN beyond t = 0.5.
        let later = |t: f64, y: &[f64; 1], dy: &mut [f64; 1]| {
            dy[0] = if t > 0.5 { f64::NAN } else { -y[0] }
        };
        let e = integrate(later, 0.0, &[1.0], 1.0, &opts, &mut NoObserver).unwrap_err();
        match e {
            IntegrationError::NonFiniteDerivative { t } => assert!((t - 0.5).abs() < 1e-6, "{t}"),
            other => panic!("unexpected {other}"),
        }

        let e = integrate(
            oscillator,
            0.0,
            &[f64::NAN, 0.0],
            1.0,
            &opts,
            &mut NoObserver,
        );
        assert!(e.unwrap_err().to_string().contains("y0[0]"));
        let e = integrate(
            oscillator,
            0.0,
            &[1.0, 0.0],
            f64::INFINITY,
            &opts,
            &mut NoObserver,
        );
        assert!(e.unwrap_err().to_string().contains("t_end"));
        let bad = Dop853Options {
            rel_tol: -1.0,
            ..opts
        };
        let e = integrate(oscillator, 0.0, &[1.0, 0.0], 1.0, &bad, &mut NoObserver);
        assert!(e.unwrap_err().to_string().contains("rel_tol"));
    }

    #[test]
    fn zero_span_returns_start() {
        let sol = integrate(
            oscillator,
            3.0,
            &[0.5, 0.25],
            3.0,
            &Dop853Options::default(),
            &mut NoObserver,
        )
        .unwrap();
        assert_eq!(sol.t, 3.0);
        assert_eq!(sol.y, [0.5, 0.25]);
        assert_eq!(sol.stats.steps, 0);
    }
}
