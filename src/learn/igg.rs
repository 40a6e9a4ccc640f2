//! The intelligent guess generator (IGG, Yang et al. 2022, Sec. IV): a trained model of one body
//! applied to a leg's Keplerian solution and its J2 miss, giving the velocity correction dv0.
//!
//! A [`GuessModel`] is a [`Model`] plus what its metadata says about its training: the body
//! (constants must match the leg's), the sample form and the sampling box. A leg outside the box
//! is flagged by [`GuessModel::in_training_range`]; the guess is still given.

use super::LearnError;
use super::features::{
    GuessContext, MAX_DV_KM_S, SampleForm, decode_outputs_with, encode_inputs_with,
    form_linear_correction, inputs_finite,
};
use super::model_file::Model;
use super::ranges::SampleRanges;
use crate::Vector3;
use crate::body::Body;
use crate::kepler::Transfer;
use crate::kepler::j2_plane::{J2Constants, j2_plane_solution};

/// A model ready to produce guesses, with the facts its metadata records.
#[derive(Clone, Debug)]
pub struct GuessModel {
    pub model: Model,
    pub body: Body,
    pub form: SampleForm,
    pub ranges: SampleRanges,
}

fn extra<T: serde::de::DeserializeOwned>(
    model: &Model,
    key: &str,
    name: &str,
) -> Result<T, LearnError> {
    let v = model
        .meta
        .extra
        .get(key)
        .ok_or_else(|| LearnError::ModelFile {
            file: name.to_string(),
            message: format!("metadata has no '{key}' field"),
        })?;
    serde_json::from_value(v.clone()).map_err(|e| LearnError::ModelFile {
        file: name.to_string(),
        message: format!("metadata field '{key}': {e}"),
    })
}

impl GuessModel {
    /// Reads body, form and ranges from the model's metadata and checks they fit the network.
    pub fn from_model(model: Model, name_for_errors: &str) -> Result<Self, LearnError> {
        let body: Body = extra(&model, "body", name_for_errors)?;
        let form: SampleForm = extra(&model, "form", name_for_errors)?;
        let ranges: SampleRanges = extra(&model, "ranges", name_for_errors)?;
        if form.is_universal() && ranges.j2.is_none() {
            return Err(LearnError::ModelFile {
                file: name_for_errors.to_string(),
                message: format!(
                    "form {form} serves any body, but the metadata's 'ranges' does not say the \
                     J2 range it was trained on (field 'j2': [min, max])"
                ),
            });
        }
        if model.inputs() != form.inputs() || model.outputs() != form.outputs() {
            return Err(LearnError::ModelFile {
                file: name_for_errors.to_string(),
                message: format!(
                    "form {form} needs {} inputs and {} outputs, the network has {} and {}",
                    form.inputs(),
                    form.outputs(),
                    model.inputs(),
                    model.outputs()
                ),
            });
        }
        Ok(GuessModel {
            model,
            body,
            form,
            ranges,
        })
    }

    /// Whether one model serves every body (form `dv2-any`, trained on a universal box).
    pub fn is_universal(&self) -> bool {
        self.form.is_universal()
    }

    /// The J2 range a universal model was trained on.
    pub fn j2_range(&self) -> Option<[f64; 2]> {
        self.ranges.j2
    }

    /// Whether the model can give `body` a guess: a universal model serves any body, one
    /// body's model only its own constants.
    pub fn serves(&self, body: &Body) -> bool {
        self.is_universal() || self.matches_body(body)
    }

    /// True when `body` has this model's constants (name aside).
    pub fn matches_body(&self, body: &Body) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
        close(self.body.mu_km3_s2, body.mu_km3_s2)
            && close(self.body.radius_km, body.radius_km)
            && close(self.body.j2, body.j2)
    }

    /// The predicted correction dv0 (km/s), or None when the inputs are not finite (e.g. the
    /// Keplerian guess is unbound) or the output is unusable: not finite, or larger than
    /// [`MAX_DV_KM_S`] (in `dv2-lin` a near-singular two-body sensitivity can make the linear part
    /// explode: 150 km/s was seen on a Saturn validation case).
    pub fn correction(&self, ctx: &GuessContext) -> Option<Vector3<f64>> {
        self.correction_for(&self.body, ctx)
    }

    /// [`Self::correction`] for a leg of `body`: a universal model encodes the leg in that
    /// body's units and J2; one body's model ignores `body` (the caller checks [`Self::serves`]).
    pub fn correction_for(&self, body: &Body, ctx: &GuessContext) -> Option<Vector3<f64>> {
        let body = if self.is_universal() {
            body
        } else {
            &self.body
        };
        let mut x = [0.0; 16];
        let n = self.form.inputs();
        let lin = form_linear_correction(self.form, body, ctx);
        encode_inputs_with(self.form, body, ctx, &lin, &mut x[..n]);
        if !inputs_finite(&x[..n]) {
            return None;
        }
        let mut y = [0.0; 3];
        self.model.predict(&x[..n], &mut y);
        let dv = decode_outputs_with(self.form, body, ctx, &lin, &y);
        (dv.iter().all(|c| c.is_finite()) && dv.norm() <= MAX_DV_KM_S).then_some(dv)
    }

    /// Whether the departure state [r0, v] and tof lie inside the box the model was trained
    /// on (periapsis, apoapsis, inclination and tof in periods; a little slack at the edges).
    pub fn in_training_range(&self, r0: &Vector3<f64>, v: &Vector3<f64>, tof_s: f64) -> bool {
        self.in_training_range_for(&self.body, r0, v, tof_s)
    }

    /// [`Self::in_training_range`] for a leg of `body`: a universal model's box is in that
    /// body's radii and periods, and its J2 must lie in the trained range.
    pub fn in_training_range_for(
        &self,
        body: &Body,
        r0: &Vector3<f64>,
        v: &Vector3<f64>,
        tof_s: f64,
    ) -> bool {
        self.outside_range(body, r0, v, tof_s).is_none()
    }

    /// The first quantity of the leg [r0, v, tof] (of `body`) that lies outside the box the
    /// model was trained on, with a little slack at the edges; `None` inside.
    pub fn outside_range(
        &self,
        body: &Body,
        r0: &Vector3<f64>,
        v: &Vector3<f64>,
        tof_s: f64,
    ) -> Option<RangeMiss> {
        let body = if self.is_universal() {
            body
        } else {
            &self.body
        };
        let g = &self.ranges;
        let miss = |quantity, value, lo, hi| {
            Some(RangeMiss {
                quantity,
                value,
                range: [lo, hi],
            })
        };
        if let Some([lo, hi]) = g.j2
            && !(lo..=hi).contains(&body.j2)
        {
            return miss(RangeQuantity::J2, body.j2, lo, hi);
        }
        let el = crate::kepler::elements_from_state(body.mu_km3_s2, r0, v).ok();
        let Some(el) = el.filter(|el| el.e < 1.0 && el.a_km > 0.0) else {
            let e = el.map_or(f64::NAN, |el| el.e);
            return miss(RangeQuantity::Eccentricity, e, 0.0, 1.0);
        };
        let r = body.radius_km;
        let (rp, ra) = (el.a_km * (1.0 - el.e) / r, el.a_km * (1.0 + el.e) / r);
        let slack = 1.02;
        let periods = tof_s / body.period_s(el.a_km);
        if !(rp >= g.rp_min_r / slack && rp <= g.rp_max_r * slack) {
            return miss(RangeQuantity::Periapsis, rp, g.rp_min_r, g.rp_max_r);
        }
        if ra > g.ra_max_r * slack {
            return miss(RangeQuantity::Apoapsis, ra, rp, g.ra_max_r);
        }
        if !(el.i_rad >= g.inc_min_rad - 0.01 && el.i_rad <= g.inc_max_rad + 0.01) {
            return miss(
                RangeQuantity::Inclination,
                el.i_rad,
                g.inc_min_rad,
                g.inc_max_rad,
            );
        }
        if periods > g.tof_max_periods * slack {
            return miss(
                RangeQuantity::TofPeriods,
                periods,
                g.tof_min_periods,
                g.tof_max_periods,
            );
        }
        None
    }
}

/// What of a leg lies outside a model's training box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RangeQuantity {
    J2,
    /// The guess's orbit is not elliptic.
    Eccentricity,
    /// Periapsis radius, in body radii.
    Periapsis,
    /// Apoapsis radius, in body radii.
    Apoapsis,
    /// Inclination, rad.
    Inclination,
    /// Time of flight, in periods of the guess's orbit.
    TofPeriods,
}

/// A leg's value of one quantity and the range the model was trained on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeMiss {
    pub quantity: RangeQuantity,
    pub value: f64,
    pub range: [f64; 2],
}

impl std::fmt::Display for RangeMiss {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [lo, hi] = self.range;
        let v = self.value;
        match self.quantity {
            RangeQuantity::J2 => write!(f, "J2 {v:.4e} is outside the trained {lo}..{hi}"),
            RangeQuantity::Eccentricity => {
                write!(f, "the guess's orbit is not elliptic (e = {v:.4})")
            }
            RangeQuantity::Periapsis => {
                write!(f, "periapsis {v:.3} R is outside the trained {lo}..{hi} R")
            }
            RangeQuantity::Apoapsis => write!(f, "apoapsis {v:.3} R is above the trained {hi} R"),
            RangeQuantity::Inclination => write!(
                f,
                "inclination {v:.4} rad is outside the trained {lo:.4}..{hi:.4} rad"
            ),
            RangeQuantity::TofPeriods => {
                write!(f, "tof {v:.3} periods is above the trained {hi} periods")
            }
        }
    }
}

/// The velocity the network corrects for a leg whose Keplerian solution is `v_d`: `v_d` itself,
/// or, when rf lies near r0's line, `v_d` moved into the first-order secular J2 plane
/// ([`j2_plane_solution`]), where the Keplerian plane may be tens of degrees off. The caller
/// propagates it under J2 for the network's drf input, as it would `v_d`.
pub fn prior_velocity(body: &Body, t: &Transfer, v_d: &Vector3<f64>) -> Vector3<f64> {
    let c = J2Constants {
        mu_km3_s2: body.mu_km3_s2,
        radius_km: body.radius_km,
        j2: body.j2,
    };
    j2_plane_solution(&c, t, v_d).map_or(*v_d, |s| s.v0)
}
