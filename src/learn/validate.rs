//! Guess quality on fresh samples: the paper's Figs. 7 and 8 statistics (mean, standard
//! deviation and maximum of the initial-velocity error per component and in norm, and of the
//! terminal miss after J2 propagation) for the Keplerian guess and the network-corrected guess,
//! overall and per revolution count; plus the mean absolute error of the network per spherical
//! output component (magnitude km/s, azimuth rad, elevation rad), the paper's accuracy measure.
//!
//! Besides the row over all samples, one row covers only the *family-matched* samples, those
//! whose v_d is of the drawn orbit's own Keplerian family ([`family_matched`]). On the others
//! (0.1–1 % of Jupiter draws) v_d continues under J2 to another solution of the same leg than
//! the drawn one, km/s away, which no guess of a correction to v_d can be expected to reach;
//! they decide the means (see models/README.md).

use super::dataset::context;
use super::features::GuessContext;
use super::igg::{GuessModel, prior_velocity};
use super::samples::{Sample, direction_of, family_matched};
use crate::Vector3;
use crate::body::Body;
use crate::dynamics::{PropagationOptions, State, propagate};
use crate::kepler::{Transfer, to_spherical};
use serde::Serialize;

/// Mean, population standard deviation, median and maximum of a list.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Stats {
    pub mean: f64,
    pub std: f64,
    pub median: f64,
    pub max: f64,
}

impl Stats {
    pub fn of(values: &[f64]) -> Stats {
        if values.is_empty() {
            return Stats::default();
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let m = sorted.len();
        let median = if m % 2 == 1 {
            sorted[m / 2]
        } else {
            0.5 * (sorted[m / 2 - 1] + sorted[m / 2])
        };
        Stats {
            mean,
            std: var.sqrt(),
            median,
            max: sorted
                .iter()
                .fold(f64::NEG_INFINITY, |a, &b| a.max(b.abs())),
        }
    }
}

/// Error statistics of one guess (Keplerian or network) over a group of samples.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GuessErrors {
    /// Components x, y, z of v0_true - v_guess, km/s (max is of the absolute value).
    pub dv_components: [Stats; 3],
    /// |v0_true - v_guess|, km/s.
    pub dv_norm: Stats,
    /// |rf - r_f(guess)| after J2 propagation of the guess, km.
    pub miss_km: Stats,
}

/// One row of the validation table: a revolution count (or all of them).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ValidationRow {
    /// `None` for the rows over all revolution counts.
    pub revs: Option<u32>,
    /// Whether the row covers only the family-matched samples (see the module doc).
    pub family_matched_only: bool,
    pub count: usize,
    pub kepler: GuessErrors,
    pub network: GuessErrors,
    /// Mean absolute error of the predicted dv0 in spherical components
    /// (magnitude km/s, azimuth rad wrapped to [-pi, pi], elevation rad).
    pub mae_spherical: [f64; 3],
    /// Samples whose network guess misses by less than the Keplerian one.
    pub improved_fraction: f64,
}

/// The per-sample numbers everything else is computed from.
#[derive(Clone, Debug)]
struct Case {
    revs: u32,
    matched: bool,
    dv_kepler: Vector3<f64>,
    miss_kepler: f64,
    dv_net: Vector3<f64>,
    miss_net: f64,
    sph_err: [f64; 3],
}

fn sph_error(truth: &Vector3<f64>, pred: &Vector3<f64>) -> [f64; 3] {
    let (a, b) = (to_spherical(truth), to_spherical(pred));
    let daz = (a[1] - b[1] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    [(a[0] - b[0]).abs(), daz.abs(), (a[2] - b[2]).abs()]
}

/// The guess the solvers would start from for a sample's leg: the network's correction of the
/// prior velocity ([`prior_velocity`]: v_d, or near r0's line v_d moved into the first-order J2
/// plane), or the prior itself when the network gives no usable correction. A prior whose
/// propagation fails (its orbit dips into the body) gives way to v_d, as in the solvers' start.
pub fn network_guess(
    model: &GuessModel,
    body: &Body,
    s: &Sample,
    opts: &PropagationOptions,
) -> Vector3<f64> {
    let direction = direction_of(&State::new(s.r0, s.v0));
    let prior = prior_velocity(
        body,
        &Transfer::new(s.r0, s.rf, s.tof_s, s.revs, s.branch, direction),
        &s.v_d,
    );
    let moved = (prior != s.v_d)
        .then(|| propagate(body, &State::new(s.r0, prior), s.tof_s, opts).ok())
        .flatten();
    let (prior, ctx) = match moved {
        Some(end) => (
            prior,
            GuessContext {
                v_d: prior,
                drf: s.rf - end.state.r,
                ..context(s)
            },
        ),
        None => (s.v_d, context(s)),
    };
    prior
        + model
            .correction_for(body, &ctx)
            .unwrap_or_else(Vector3::zeros)
}

fn evaluate(
    body: &Body,
    model: &GuessModel,
    s: &Sample,
    opts: &PropagationOptions,
) -> Option<Case> {
    let v_g = network_guess(model, body, s, opts);
    let end = propagate(body, &State::new(s.r0, v_g), s.tof_s, opts).ok()?;
    Some(Case {
        revs: s.revs,
        matched: family_matched(body, s),
        dv_kepler: s.dv0(),
        miss_kepler: s.drf().norm(),
        dv_net: s.v0 - v_g,
        miss_net: (s.rf - end.state.r).norm(),
        sph_err: sph_error(&s.dv0(), &(v_g - s.v_d)),
    })
}

fn errors(
    cases: &[&Case],
    dv: impl Fn(&Case) -> Vector3<f64>,
    miss: impl Fn(&Case) -> f64,
) -> GuessErrors {
    let comp = |k: usize| Stats::of(&cases.iter().map(|c| dv(c)[k]).collect::<Vec<_>>());
    GuessErrors {
        dv_components: [comp(0), comp(1), comp(2)],
        dv_norm: Stats::of(&cases.iter().map(|c| dv(c).norm()).collect::<Vec<_>>()),
        miss_km: Stats::of(&cases.iter().map(|c| miss(c)).collect::<Vec<_>>()),
    }
}

fn row(revs: Option<u32>, family_matched_only: bool, cases: &[&Case]) -> ValidationRow {
    let n = cases.len().max(1) as f64;
    let mut mae = [0.0; 3];
    for c in cases {
        for (m, e) in mae.iter_mut().zip(c.sph_err) {
            *m += e / n;
        }
    }
    ValidationRow {
        revs,
        family_matched_only,
        count: cases.len(),
        kepler: errors(cases, |c| c.dv_kepler, |c| c.miss_kepler),
        network: errors(cases, |c| c.dv_net, |c| c.miss_net),
        mae_spherical: mae,
        improved_fraction: cases.iter().filter(|c| c.miss_net < c.miss_kepler).count() as f64 / n,
    }
}

/// The validation table: one row over all samples, one over the family-matched ones, then one
/// per revolution count present (all samples).
/// A sample the model gives no usable guess for counts with the Keplerian guess (what the
/// solvers start from then); samples whose guess could not be propagated are left out and
/// counted in the second return value.
pub fn validate_model(
    model: &GuessModel,
    samples: &[Sample],
    opts: &PropagationOptions,
) -> (Vec<ValidationRow>, usize) {
    validate_model_for(model, &model.body, samples, opts)
}

fn cases_of(
    model: &GuessModel,
    body: &Body,
    samples: &[Sample],
    opts: &PropagationOptions,
) -> Vec<Option<Case>> {
    use rayon::prelude::*;
    samples
        .par_iter()
        .map(|s| evaluate(body, model, s, opts))
        .collect()
}

/// [`validate_model`] on samples of `body` (a universal model's leg body; for one body's model,
/// its own).
pub fn validate_model_for(
    model: &GuessModel,
    body: &Body,
    samples: &[Sample],
    opts: &PropagationOptions,
) -> (Vec<ValidationRow>, usize) {
    rows_of(cases_of(model, body, samples, opts))
}

/// The validation rows of one model's cases, and how many samples it could not evaluate.
fn rows_of(cases: Vec<Option<Case>>) -> ModelRows {
    let failed = cases.iter().filter(|c| c.is_none()).count();
    let cases: Vec<Case> = cases.into_iter().flatten().collect();
    let all: Vec<&Case> = cases.iter().collect();
    let matched: Vec<&Case> = cases.iter().filter(|c| c.matched).collect();
    let mut rows = vec![row(None, false, &all), row(None, true, &matched)];
    let max_rev = cases.iter().map(|c| c.revs).max().unwrap_or(0);
    for n in 0..=max_rev {
        let group: Vec<&Case> = cases.iter().filter(|c| c.revs == n).collect();
        if !group.is_empty() {
            rows.push(row(Some(n), false, &group));
        }
    }
    (rows, failed)
}

/// The revolution counts of [`compare_models`]'s second group, N 0..=10: the range of the
/// per-body models' training sets.
pub const COMPARED_UP_TO: u32 = 10;

/// One guess's accuracy over a group of samples, for [`compare_models`].
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GuessSummary {
    /// Median |v0_true - v_guess| over the group, km/s.
    pub dv_median_km_s: f64,
    /// Mean |v0_true - v_guess| over the group's family-matched samples, km/s.
    pub dv_mean_matched_km_s: f64,
    /// Median terminal miss of the guess under J2, km.
    pub miss_median_km: f64,
}

impl GuessSummary {
    fn of(all: &[(bool, f64, f64)]) -> GuessSummary {
        let dv: Vec<f64> = all.iter().map(|c| c.1).collect();
        let matched: Vec<f64> = all.iter().filter(|c| c.0).map(|c| c.1).collect();
        let miss: Vec<f64> = all.iter().map(|c| c.2).collect();
        GuessSummary {
            dv_median_km_s: Stats::of(&dv).median,
            dv_mean_matched_km_s: Stats::of(&matched).mean,
            miss_median_km: Stats::of(&miss).median,
        }
    }
}

/// The Keplerian guess and each model on the same samples: one group over every revolution
/// count (`revs: None`), one over N 0..=[`COMPARED_UP_TO`] (`revs: None`, `up_to` set), then one
/// per N.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    pub revs: Option<u32>,
    /// With `revs: None`: the group is N 0..=up_to.
    pub up_to: Option<u32>,
    /// Samples in the group every model could evaluate.
    pub count: usize,
    pub matched: usize,
    pub kepler: GuessSummary,
    /// In the order of the models given.
    pub models: Vec<GuessSummary>,
}

/// Compares `models` (each evaluated for `body`, as [`validate_model_for`]) with the Keplerian
/// guess on `samples`. A sample any model could not evaluate is left out for all, so every
/// column is over the same samples; their number is the second return value.
pub fn compare_models(
    models: &[&GuessModel],
    body: &Body,
    samples: &[Sample],
    opts: &PropagationOptions,
) -> (Vec<Comparison>, usize) {
    let per_model: Vec<Vec<Option<Case>>> = models
        .iter()
        .map(|m| cases_of(m, body, samples, opts))
        .collect();
    compare_cases(&per_model, samples)
}

/// One model's validation rows and the number of samples it could not evaluate.
pub type ModelRows = (Vec<ValidationRow>, usize);

/// Each model's [`validate_model_for`] rows, and [`compare_models`]' comparison, from one
/// evaluation of every model on every sample.
pub fn validate_models(
    models: &[&GuessModel],
    body: &Body,
    samples: &[Sample],
    opts: &PropagationOptions,
) -> (Vec<ModelRows>, Vec<Comparison>, usize) {
    let per_model: Vec<Vec<Option<Case>>> = models
        .iter()
        .map(|m| cases_of(m, body, samples, opts))
        .collect();
    let (comparison, left_out) = compare_cases(&per_model, samples);
    let reports = per_model.into_iter().map(rows_of).collect();
    (reports, comparison, left_out)
}

fn compare_cases(per_model: &[Vec<Option<Case>>], samples: &[Sample]) -> (Vec<Comparison>, usize) {
    let usable: Vec<usize> = (0..samples.len())
        .filter(|&i| per_model.iter().all(|c| c[i].is_some()))
        .collect();
    let failed = samples.len() - usable.len();
    let case = |m: usize, i: usize| per_model[m][i].as_ref().expect("usable");
    let group = |(revs, up_to): (Option<u32>, Option<u32>)| -> Option<Comparison> {
        let idx: Vec<usize> = usable
            .iter()
            .copied()
            .filter(|&i| revs.is_none_or(|n| samples[i].revs == n))
            .filter(|&i| up_to.is_none_or(|n| samples[i].revs <= n))
            .collect();
        if per_model.is_empty() || idx.is_empty() {
            return None;
        }
        let kep: Vec<(bool, f64, f64)> = idx
            .iter()
            .map(|&i| {
                let c = case(0, i);
                (c.matched, c.dv_kepler.norm(), c.miss_kepler)
            })
            .collect();
        Some(Comparison {
            revs,
            up_to,
            count: idx.len(),
            matched: kep.iter().filter(|c| c.0).count(),
            kepler: GuessSummary::of(&kep),
            models: (0..per_model.len())
                .map(|m| {
                    let net: Vec<(bool, f64, f64)> = idx
                        .iter()
                        .map(|&i| {
                            let c = case(m, i);
                            (c.matched, c.dv_net.norm(), c.miss_net)
                        })
                        .collect();
                    GuessSummary::of(&net)
                })
                .collect(),
        })
    };
    let max_rev = usable.iter().map(|&i| samples[i].revs).max().unwrap_or(0);
    let rows = [(None, None), (None, Some(COMPARED_UP_TO))]
        .into_iter()
        .chain((0..=max_rev).map(|n| (Some(n), None)))
        .filter_map(group)
        .collect();
    (rows, failed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_a_known_list() {
        let s = Stats::of(&[1.0, -3.0, 2.0, 4.0]);
        assert_eq!(s.mean, 1.0);
        assert_eq!(s.median, 1.5);
        assert_eq!(s.max, 4.0);
        assert!((s.std - 6.5f64.sqrt()).abs() < 1e-15);
        assert_eq!(Stats::of(&[]), Stats::default());
    }

    #[test]
    fn spherical_error_wraps_azimuth() {
        let a = Vector3::new(1.0, -1e-3, 0.0);
        let b = Vector3::new(1.0, 1e-3, 0.0);
        let e = sph_error(&a, &b);
        assert!(e[1] < 2.1e-3, "{e:?}");
    }
}
