//! From samples to a training set in one sample form, and the training recipe that turns a
//! sample set into a guess model with its metadata filled in.

use super::LearnError;
use super::features::{GuessContext, SampleForm, encode_inputs, encode_outputs, inputs_finite};
use super::igg::GuessModel;
use super::model_file::Model;
use super::network::{MlpConfig, TrainOptions, TrainResult, train};
use super::normalize::Standardizer;
use super::ranges::SampleRanges;
use super::samples::{Sample, family_matched};
use crate::body::Body;

/// Samples whose Keplerian guess is further than this from the truth are left out of
/// training (km/s). They are the ~1 % of draws with transfer angles near 0 or 180 deg, where
/// the Keplerian plane or branch is far from the perturbed one; no smooth map from the
/// form's inputs reaches them and, kept, they dominate the mean-square loss.
pub const DEFAULT_MAX_DV_KM_S: f64 = 0.5;

/// A row-major training set.
#[derive(Clone, Debug)]
pub struct Dataset {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub inputs: usize,
    pub rows: usize,
    /// Samples dropped because a feature was not finite.
    pub dropped_nonfinite: usize,
    /// Samples dropped because |dv0| exceeded the cut.
    pub dropped_outliers: usize,
    /// Samples dropped because v_d is not of the drawn orbit's family ([`family_matched`]).
    pub dropped_mismatched: usize,
}

/// The form's context of one sample: what the network sees at solve time.
pub fn context(s: &Sample) -> GuessContext {
    GuessContext {
        r0: s.r0,
        rf: s.rf,
        v_d: s.v_d,
        drf: s.drf(),
        tof_s: s.tof_s,
    }
}

/// Encodes `samples` in `form`, dropping rows with non-finite features or |dv0| > max_dv, and,
/// with `matched_only`, those whose v_d is not of the drawn orbit's own Keplerian family.
pub fn build_dataset(
    form: SampleForm,
    body: &Body,
    samples: &[Sample],
    max_dv_km_s: f64,
    matched_only: bool,
) -> Dataset {
    let ni = form.inputs();
    let mut d = Dataset {
        x: Vec::with_capacity(samples.len() * ni),
        y: Vec::with_capacity(samples.len() * 3),
        inputs: ni,
        rows: 0,
        dropped_nonfinite: 0,
        dropped_outliers: 0,
        dropped_mismatched: 0,
    };
    let mut row = vec![0.0; ni];
    for s in samples {
        if s.dv0().norm() > max_dv_km_s {
            d.dropped_outliers += 1;
            continue;
        }
        if matched_only && !family_matched(body, s) {
            d.dropped_mismatched += 1;
            continue;
        }
        let ctx = context(s);
        // A universal form sees each sample in its own J2 (the set's units are `body`'s).
        let own;
        let b = if form.is_universal() {
            own = Body {
                j2: s.j2,
                ..body.clone()
            };
            &own
        } else {
            body
        };
        encode_inputs(form, b, &ctx, &mut row);
        let out = encode_outputs(form, b, &ctx, &s.dv0());
        if !inputs_finite(&row) || !inputs_finite(&out) {
            d.dropped_nonfinite += 1;
            continue;
        }
        d.x.extend_from_slice(&row);
        d.y.extend_from_slice(&out);
        d.rows += 1;
    }
    d
}

/// What a training run was given, recorded in the model's metadata.
#[derive(Clone, Debug)]
pub struct Recipe {
    pub body: Body,
    pub ranges: SampleRanges,
    pub form: SampleForm,
    pub config: MlpConfig,
    pub options: TrainOptions,
    pub max_dv_km_s: f64,
    /// Train only on samples whose v_d is of the drawn orbit's family.
    pub matched_only: bool,
    pub sample_seed: u64,
    /// Wall time of sample generation, when this run generated them.
    pub sample_seconds: Option<f64>,
}

/// Standardises, trains and wraps the result as a guess model with full metadata.
pub fn train_guess_model(
    recipe: &Recipe,
    samples: &[Sample],
) -> Result<(GuessModel, TrainResult), LearnError> {
    let data = build_dataset(
        recipe.form,
        &recipe.body,
        samples,
        recipe.max_dv_km_s,
        recipe.matched_only,
    );
    if data.rows == 0 {
        return Err(LearnError::EmptyData(format!(
            "no usable samples out of {} (dropped {} non-finite, {} with |dv0| > {} km/s, {} \
             whose v_d is of another family than the drawn orbit)",
            samples.len(),
            data.dropped_nonfinite,
            data.dropped_outliers,
            recipe.max_dv_km_s,
            data.dropped_mismatched
        )));
    }
    let in_norm = Standardizer::fit(&data.x, data.inputs)?;
    let out_norm = Standardizer::fit(&data.y, 3)?;
    let xs = in_norm.apply_matrix(&data.x)?;
    let ys = out_norm.apply_matrix(&data.y)?;
    let mut config = recipe.config;
    config.inputs = data.inputs;
    config.outputs = 3;
    let result = train(&config, &xs, &ys, &recipe.options)?;
    let mut model = Model::from_training(&result, &recipe.options, in_norm, out_norm)?;
    let ex = &mut model.meta.extra;
    let value = |r: Result<serde_json::Value, serde_json::Error>| r.expect("metadata serialises");
    ex.insert("body".into(), value(serde_json::to_value(&recipe.body)));
    ex.insert("form".into(), value(serde_json::to_value(recipe.form)));
    ex.insert("ranges".into(), value(serde_json::to_value(&recipe.ranges)));
    ex.insert(
        "samples".into(),
        serde_json::json!({
            "generated": samples.len(),
            "used": data.rows,
            "dropped_nonfinite": data.dropped_nonfinite,
            "dropped_outliers": data.dropped_outliers,
            "dropped_mismatched": data.dropped_mismatched,
            "max_dv_km_s": recipe.max_dv_km_s,
            "matched_only": recipe.matched_only,
            "seed": recipe.sample_seed,
            "generation_seconds": recipe.sample_seconds,
        }),
    );
    let guess = GuessModel::from_model(model, &recipe.body.name)?;
    Ok((guess, result))
}
