//! The network's starting velocity for the DNN-seeded methods (Yang et al. 2022, Sec. IV, the
//! IGG): propagate the Keplerian solution v_d under J2 to get its miss drf, feed
//! [r0, v_d, drf, tof] to the body's guess model, and start from v_d + dv0.

use super::Leg;
use super::shooting::{Shooter, Stop};
use super::stage::Note;
use crate::Vector3;
use crate::dynamics::PropagationOptions;
use crate::learn::features::GuessContext;
use crate::learn::igg::{GuessModel, prior_velocity};

/// A starting velocity and, when it is not the network's, why.
pub struct Start {
    pub v0: Vector3<f64>,
    /// A note for the solution (no model, body mismatch, leg outside the model's training
    /// box, no usable guess).
    pub note: Option<Note>,
}

/// The model to use for `leg`, or the note that says why there is none.
pub fn usable_model<'m>(leg: &Leg, model: Option<&'m GuessModel>) -> Result<&'m GuessModel, Note> {
    let Some(model) = model else {
        return Err(Note::NoNetwork {
            body: leg.body.name.clone(),
        });
    };
    if !model.serves(&leg.body) {
        return Err(Note::NetworkForOtherBody {
            model: model.body.name.clone(),
            body: leg.body.name.clone(),
        });
    }
    Ok(model)
}

/// The network-corrected start from the Keplerian velocity `v_d`: the network's correction of
/// [`prior_velocity`] (v_d, or, near r0's line and with no normal given, v_d moved into the
/// first-order J2 plane), which is propagated once (counted) at `prop`. Falls back to `v_d`
/// with a note when there is no usable model.
pub fn network_start(
    sh: &mut Shooter,
    v_d: Vector3<f64>,
    model: Option<&GuessModel>,
    prop: PropagationOptions,
) -> Result<Start, Stop> {
    let model = match usable_model(sh.leg, model) {
        Ok(m) => m,
        Err(note) => {
            return Ok(Start {
                v0: v_d,
                note: Some(note),
            });
        }
    };
    let leg = sh.leg;
    // A given normal names the plane.
    let prior = match leg.normal {
        Some(_) => v_d,
        None => prior_velocity(&leg.body, &leg.transfer(), &v_d),
    };
    let saved = sh.iteration_propagation;
    sh.iteration_propagation = prop;
    let mut start = (prior, sh.evaluate(prior));
    if start.1.is_err() && prior != v_d {
        // The prior's orbit could not be propagated (e.g. it dips into the body): use v_d's.
        start = (v_d, sh.evaluate(v_d));
    }
    sh.iteration_propagation = saved;
    Ok(corrected_start(leg, model, start.0, -start.1?.deviation))
}

/// v_d plus the network's correction for the Keplerian miss `drf` = rf - r_f(v_d).
pub fn corrected_start(
    leg: &Leg,
    model: &GuessModel,
    v_d: Vector3<f64>,
    drf: Vector3<f64>,
) -> Start {
    let ctx = GuessContext {
        r0: leg.r0,
        rf: leg.rf,
        v_d,
        drf,
        tof_s: leg.tof_s,
    };
    let mut note = None;
    if let Some(miss) = model.outside_range(&leg.body, &leg.r0, &v_d, leg.tof_s) {
        // The universal model is not trusted outside its box: a body of another J2 or orbit
        // size gets the Keplerian guess. One body's model still guesses, with a warning.
        if model.is_universal() {
            return Start {
                v0: v_d,
                note: Some(Note::OutsideUniversal {
                    why: miss.to_string(),
                }),
            };
        }
        note = Some(Note::OutsideTraining {
            model: model.body.name.clone(),
        });
    }
    match model.correction_for(&leg.body, &ctx) {
        Some(dv) => Start { v0: v_d + dv, note },
        None => Start {
            v0: v_d,
            note: Some(Note::NoUsableGuess),
        },
    }
}
