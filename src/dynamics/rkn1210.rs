//! Propagation under point-mass plus J2 gravity by the embedded Runge–Kutta–Nyström pair
//! RKN12(10)17M of Dormand, El-Mikkawy & Prince, "High-order embedded Runge–Kutta–Nyström
//! formulae", IMA J. Numer. Anal. 7 (1987) 423–430.
//!
//! Why: `r'' = a(r)` has no velocity in its right-hand side, so a Nyström method integrates
//! it with three-component stages, and at the tolerances of a verification (1e-13 to 3e-15)
//! the 12th-order pair takes far fewer steps than DOP853 (measured against the reference legs
//! in `examples/verification_accuracy.rs`, logged in `docs/design/verification.md#rkn`).
//!
//! Choices:
//! - Physical time (a Sundman transformation would put `r'` into the right-hand side).
//! - Error: the RMS over the six components of the 12th-minus-10th-order difference, each
//!   scaled by `abs_tol + rel_tol * max(|y_old|, |y_new|)`; the step changes as
//!   `err^(-1/11)` (the estimate is of order 11 in h), bounded to [0.2, 5] per step.
//! - The minimum radius: the steps' ends, and where the radial rate turns from falling to
//!   rising within a step, the osculating two-body periapsis of the step's start (the J2
//!   part of one step's motion moves it by far less than any impact margin).
//! - The swept angle is summed over the steps as in [`super::sundman`].

use super::j2::J2Gravity;
use super::propagate::{Propagation, PropagationError, PropagationOptions, State, validate};
use super::sundman::step_angle;
use crate::body::Body;
use crate::dynamics::IntegrationError;
use nalgebra::Vector3;

const STAGES: usize = 17;

/// Nodes c_i.
const C: [f64; STAGES] = [
    0.0,
    0.02,
    0.04,
    0.1,
    0.133_333_333_333_333_33,
    0.16,
    0.05,
    0.2,
    0.25,
    0.333_333_333_333_333_3,
    0.5,
    0.555_555_555_555_555_6,
    0.75,
    0.857_142_857_142_857_1,
    0.945_216_222_272_014_3,
    1.0,
    1.0,
];

/// Position weights of the 12th-order solution.
const B: [f64; STAGES] = [
    0.012_127_868_517_185_414,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.086_297_462_515_688_75,
    0.252_546_958_118_714_7,
    -0.197_418_679_932_682_3,
    0.203_186_919_078_972_6,
    -0.020_775_808_077_714_918,
    0.109_678_048_745_020_14,
    0.038_065_132_526_466_504,
    0.011_634_068_804_324_23,
    0.004_658_029_704_024_878_5,
    0.0,
    0.0,
];

/// Velocity weights of the 12th-order solution.
const BP: [f64; STAGES] = [
    0.012_127_868_517_185_414,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.090_839_434_227_040_79,
    0.315_683_697_648_393_4,
    -0.263_224_906_576_909_7,
    0.304_780_378_618_458_9,
    -0.041_551_616_155_429_835,
    0.246_775_609_676_295_3,
    0.152_260_530_105_866_02,
    0.081_438_481_630_269_61,
    0.085_025_711_938_908_11,
    -0.009_155_189_630_077_963,
    0.025,
];

/// Position weights of the error estimate (12th minus 10th order).
const BT: [f64; STAGES] = [
    -0.004_880_833_389_821_577,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.014_038_126_584_857_338,
    -0.119_479_219_208_038_32,
    0.204_402_465_076_621_21,
    -0.132_268_149_222_379_1,
    0.110_530_692_997_616_89,
    -0.079_753_857_871_028_51,
    0.011_224_330_486_437_457,
    -0.004_671_596_801_593_694,
    0.000_858_041_347_328_284_1,
    0.0,
    0.0,
];

/// Velocity weights of the error estimate.
const BPT: [f64; STAGES] = [
    -0.004_880_833_389_821_577,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.014_776_975_352_481_408,
    -0.149_349_024_010_047_9,
    0.272_536_620_102_161_6,
    -0.198_402_223_833_568_62,
    0.221_061_385_995_233_78,
    -0.179_446_180_209_814_15,
    0.044_897_321_945_749_83,
    -0.032_701_177_611_155_86,
    0.015_662_325_288_859_434,
    -0.029_155_189_630_077_964,
    0.025,
];

/// The stage matrix a_ij (row i, j < i), whose rows sum to c_i^2 / 2.
const A: [[f64; STAGES]; STAGES] = {
    let mut a = [[0.0; STAGES]; STAGES];
    a[1][0] = 0.0002;
    a[2] = row(&[0.000_266_666_666_666_666_7, 0.000_533_333_333_333_333_4]);
    a[3] = row(&[
        0.002_916_666_666_666_667,
        -0.004_166_666_666_666_667,
        0.006_25,
    ]);
    a[4] = row(&[
        0.001_646_090_534_979_423_8,
        0.0,
        0.005_486_968_449_931_412_5,
        0.001_755_829_903_978_052_1,
    ]);
    a[5] = row(&[
        0.001_945_6,
        0.0,
        0.007_151_746_031_746_032,
        0.002_912_711_111_111_111_3,
        0.000_789_942_857_142_857_1,
    ]);
    a[6] = row(&[
        0.000_566_406_25,
        0.0,
        0.000_880_973_048_941_798_9,
        -0.000_436_921_296_296_296_3,
        0.000_339_006_696_428_571_43,
        -9.946_469_907_407_407e-5,
    ]);
    a[7] = row(&[
        0.003_083_333_333_333_333_3,
        0.0,
        0.0,
        0.001_777_777_777_777_777_9,
        0.0027,
        0.001_578_282_828_282_828_3,
        0.010_860_606_060_606_06,
    ]);
    a[8] = row(&[
        0.003_651_839_374_801_13,
        0.0,
        0.003_965_171_714_072_343,
        0.003_197_258_262_930_628_4,
        0.008_221_467_306_855_435,
        -0.001_313_092_695_957_237_9,
        0.009_771_586_968_064_868,
        0.003_755_769_069_232_834,
    ]);
    a[9] = row(&[
        0.003_707_241_068_718_501,
        0.0,
        0.005_082_045_854_555_286,
        0.001_174_708_002_175_412,
        -0.021_147_629_915_126_993,
        0.060_104_636_981_078_81,
        0.020_105_734_768_506_19,
        -0.028_350_750_122_933_58,
        0.014_879_568_918_581_932,
    ]);
    a[10] = row(&[
        0.035_125_376_560_733_44,
        0.0,
        -0.008_615_749_195_138_479,
        -0.005_791_448_051_007_917,
        1.945_554_823_782_616,
        -3.435_123_867_456_513_7,
        -0.109_307_011_074_752_21,
        2.349_638_311_899_516_6,
        -0.756_009_408_687_022_9,
        0.109_528_972_221_569_27,
    ]);
    a[11] = row(&[
        0.020_527_792_537_482_496,
        0.0,
        -0.007_286_446_764_480_18,
        -0.002_115_355_607_961_840_3,
        0.927_580_796_872_352_2,
        -1.652_282_484_425_736_7,
        -0.021_079_563_005_686_57,
        1.206_536_432_620_787_2,
        -0.413_714_477_001_066_1,
        0.090_798_739_828_096_54,
        0.005_355_552_600_533_985,
    ]);
    a[12] = row(&[
        -0.143_240_788_755_455_15,
        0.0,
        0.012_528_703_773_091_817,
        0.006_826_019_163_969_827,
        -4.799_555_395_574_387,
        5.698_625_043_951_941_5,
        0.755_343_036_952_364_5,
        -0.127_554_878_582_810_84,
        -1.960_592_605_111_738_4,
        0.918_560_905_663_526_2,
        -0.238_800_855_052_844_32,
        0.159_110_813_572_342_16,
    ]);
    a[13] = row(&[
        0.804_501_920_552_048_9,
        0.0,
        -0.016_658_527_067_011_247,
        -0.021_415_834_042_629_735,
        16.827_235_928_962_466,
        -11.172_835_357_176_098,
        -3.377_159_297_226_324,
        -15.243_326_655_360_846,
        17.179_835_738_215_417,
        -5.437_719_239_823_995,
        1.387_867_161_836_465_5,
        -0.592_582_773_265_281_2,
        0.029_603_873_171_297_354,
    ]);
    a[14] = row(&[
        -0.913_296_766_697_358,
        0.0,
        0.002_411_272_575_780_517_8,
        0.017_658_122_693_861_74,
        -14.851_649_779_720_384,
        2.158_970_867_004_575_7,
        3.997_915_583_117_88,
        28.434_151_800_232_232,
        -25.259_364_354_941_6,
        7.733_878_542_362_238,
        -1.891_302_894_847_867_4,
        1.001_484_507_022_471_8,
        0.004_641_199_599_109_052,
        0.011_218_755_022_148_957,
    ]);
    a[15] = row(&[
        -0.275_196_297_205_593_96,
        0.0,
        0.036_611_888_779_154_92,
        0.009_789_519_688_231_562,
        -12.293_062_345_886_211,
        14.207_226_453_937_903,
        1.586_647_690_678_953_7,
        2.457_773_532_759_594_6,
        -8.935_193_694_403_273,
        4.373_672_731_613_407,
        -1.834_718_176_544_949_2,
        1.159_208_528_906_149_1,
        -0.017_290_253_165_383_924,
        0.019_325_977_904_460_768,
        0.005_204_442_937_554_993,
    ]);
    a[16] = row(&[
        1.307_639_184_740_405_9,
        0.0,
        0.017_364_109_189_745_843,
        -0.018_544_456_454_265_796,
        14.811_522_032_867_726,
        9.383_176_308_482_47,
        -5.228_426_199_944_542_5,
        -48.951_280_525_847_65,
        38.297_096_034_337_926,
        -10.587_381_336_975_98,
        2.433_230_437_622_627_5,
        -1.045_340_604_257_544_4,
        0.071_773_209_508_672_6,
        0.002_162_210_970_808_278_3,
        0.007_009_595_759_602_514,
        0.0,
    ]);
    a
};

const fn row(values: &[f64]) -> [f64; STAGES] {
    let mut r = [0.0; STAGES];
    let mut i = 0;
    while i < values.len() {
        r[i] = values[i];
        i += 1;
    }
    r
}

/// Smallest step over the span's scale before the step is said to have collapsed.
const MIN_STEP_RATIO: f64 = 1e-12;

/// Propagates `s0` for `tof_s > 0` seconds by RKN12(10) in physical time; returns the
/// propagation and the angle the arc sweeps about the body's centre, rad (positive in the
/// sense of the motion). A non-positive `tof_s` is an invalid input.
pub fn propagate_rkn_swept(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<(Propagation, f64), PropagationError> {
    validate(body, s0, tof_s, opts)?;
    if tof_s <= 0.0 {
        return Err(PropagationError::InvalidInput {
            field: "tof_s".into(),
            value: tof_s,
            why: "must be positive for RKN12(10)",
        });
    }
    let g = J2Gravity::new(body);
    let mu = body.mu_km3_s2;
    let (rtol, atol) = (opts.rel_tol, opts.abs_tol);
    let mut r = s0.r;
    let mut v = s0.v;
    let mut t = 0.0;
    let mut k = [Vector3::zeros(); STAGES];
    k[0] = g.acceleration(&r);
    // First step: a small fraction of the local dynamical time; the controller grows it.
    let mut h = (0.01 * (r.norm().powi(3) / mu).sqrt()).min(tof_s);
    let h_min = MIN_STEP_RATIO * tof_s;
    let (mut steps, mut rejected, mut evaluations) = (0usize, 0usize, 1usize);
    let mut min_r = r.norm();
    let mut swept = 0.0;
    loop {
        if steps + rejected >= opts.max_steps {
            return Err(IntegrationError::MaxStepsExceeded {
                max_steps: opts.max_steps,
                t,
                t_end: tof_s,
            }
            .into());
        }
        let last = t + h >= tof_s;
        let hs = if last { tof_s - t } else { h };
        for i in 1..STAGES {
            let mut sum = Vector3::zeros();
            for (j, kj) in k.iter().enumerate().take(i) {
                if A[i][j] != 0.0 {
                    sum += A[i][j] * kj;
                }
            }
            let ri = r + hs * (C[i] * v + hs * sum);
            k[i] = g.acceleration(&ri);
        }
        evaluations += STAGES - 1;
        let (mut sb, mut sbp, mut sbt, mut sbpt) = (
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        for (i, ki) in k.iter().enumerate() {
            sb += B[i] * ki;
            sbp += BP[i] * ki;
            sbt += BT[i] * ki;
            sbpt += BPT[i] * ki;
        }
        let r_new = r + hs * v + hs * hs * sb;
        let v_new = v + hs * sbp;
        if !(r_new.iter().chain(v_new.iter()).all(|c| c.is_finite())) {
            return Err(IntegrationError::NonFiniteDerivative { t }.into());
        }
        let er = hs * hs * sbt;
        let ev = hs * sbpt;
        let mut sum = 0.0;
        for c in 0..3 {
            let sr = atol + rtol * r[c].abs().max(r_new[c].abs());
            let sv = atol + rtol * v[c].abs().max(v_new[c].abs());
            sum += (er[c] / sr).powi(2) + (ev[c] / sv).powi(2);
        }
        let err = (sum / 6.0).sqrt();
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-1.0 / 11.0)).clamp(0.2, 5.0)
        };
        if err <= 1.0 {
            steps += 1;
            swept += step_angle(&r, &v, &r_new);
            let rate_old = r.dot(&v);
            let rate_new = r_new.dot(&v_new);
            min_r = min_r.min(r_new.norm());
            if rate_old < 0.0 && rate_new > 0.0 {
                min_r = min_r.min(osculating_periapsis_km(mu, &r, &v).max(0.0));
            }
            t += hs;
            r = r_new;
            v = v_new;
            if last {
                break;
            }
            k[0] = g.acceleration(&r);
            evaluations += 1;
            h = hs * factor;
        } else {
            rejected += 1;
            h = hs * factor.min(1.0);
        }
        if h < h_min {
            return Err(IntegrationError::StepSizeTooSmall { t, h, h_min }.into());
        }
    }
    let min_radius_km = min_r.min(r.norm());
    let p = Propagation {
        state: State::new(r, v),
        steps,
        rejected_steps: rejected,
        evaluations,
        min_radius_km,
        impact: min_radius_km < body.radius_km,
        stm: None,
    };
    Ok((p, swept))
}

/// Periapsis radius of the two-body orbit through (r, v), km (0 for a radial or degenerate
/// orbit).
fn osculating_periapsis_km(mu: f64, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let h = r.cross(v);
    let p = h.norm_squared() / mu;
    let e = (v.cross(&h) / mu - r / r.norm()).norm();
    let rp = p / (1.0 + e);
    if rp.is_finite() { rp } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coefficients_satisfy_the_nystrom_row_sum_and_weight_conditions() {
        for i in 0..STAGES {
            let s: f64 = A[i].iter().sum();
            assert!(
                (s - C[i] * C[i] / 2.0).abs() < 1e-13,
                "row {i}: {s} against {}",
                C[i] * C[i] / 2.0
            );
        }
        let sum = |w: &[f64; STAGES]| w.iter().sum::<f64>();
        assert!((sum(&B) - 0.5).abs() < 1e-14);
        assert!((sum(&BP) - 1.0).abs() < 1e-14);
        assert!(sum(&BT).abs() < 1e-14);
        assert!(sum(&BPT).abs() < 1e-14);
        // Order conditions b . c = 1/6 and b' . c = 1/2 (exact quadrature of t and t^2/2).
        let dot = |w: &[f64; STAGES], p: i32| (0..STAGES).map(|i| w[i] * C[i].powi(p)).sum();
        let bc: f64 = dot(&B, 1);
        let bpc: f64 = dot(&BP, 1);
        assert!((bc - 1.0 / 6.0).abs() < 1e-14, "{bc}");
        assert!((bpc - 0.5).abs() < 1e-14, "{bpc}");
        // Quadrature conditions up to order 12: b . c^p = 1/((p+1)(p+2)), b' . c^p = 1/(p+1).
        for p in 0..=10 {
            let want = 1.0 / ((p + 1) * (p + 2)) as f64;
            assert!((dot(&B, p) - want).abs() < 1e-13, "b . c^{p}");
        }
        for p in 0..=11 {
            let want = 1.0 / (p + 1) as f64;
            assert!((dot(&BP, p) - want).abs() < 1e-13, "b' . c^{p}");
        }
    }
}
