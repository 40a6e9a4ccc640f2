//! Trajectory export: the converged arcs of a scenario as a CCSDS Orbit Ephemeris Message
//! (OEM 2.0, KVN form, CCSDS 502.0-B-3) and as a CSV ephemeris.
//!
//! - States: [r0, v0] of the solve's verified v0 propagated under J2 by the production
//!   propagator (DOP853, [`crate::dynamics::sample_trajectory_at`]) at [`EXPORT_TOLERANCE`],
//!   sampled at departure + k·step and at the arrival (the last interval may be shorter).
//! - Time: the OEM is in TDB, the tool's own scale (no leap-second assumption about future
//!   dates enters its epochs); the CSV gives UTC dates (hifitime's conversion, as `run`
//!   prints) and the seconds past departure.
//! - Frame: the tool's states are in the body's equatorial inertial frame (z along the pole,
//!   x along the equator's ascending node on the ICRF equator). Where that frame is tied to
//!   the ICRF by an IAU pole (Jupiter, Mars, Earth) the OEM states are rotated into ICRF axes
//!   and REF_FRAME = ICRF. Elsewhere no standard frame name fits: the states stay in the body
//!   frame, REF_FRAME names it (`<BODY>_EQUATORIAL`, not a SANA value) and a COMMENT says
//!   so. The CSV is always in the body frame, the frame of every other number of the tool.

use crate::Vector3;
use crate::body::Body;
use crate::dynamics::{PropagationError, PropagationOptions, State, sample_trajectory_at};
use crate::kepler::Branch;
use crate::scenario::moons::body_to_icrf;
use crate::scenario::time::{calendar_text, utc_text};
use hifitime::TimeScale;

/// DOP853 tolerance of the exported states: tighter than the solvers' iterations (1e-12), so
/// that the samples' own error is well below the 1 m convergence tolerance on long arcs.
pub const EXPORT_TOLERANCE: f64 = 1e-13;
/// Most states one export writes (a 1-year arc at a 30 s step).
pub const MAX_STATES: usize = 1_100_000;

/// One converged arc to export.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportArc {
    /// The leg's number, from 1.
    pub leg: usize,
    pub name: String,
    pub revs: u32,
    pub branch: Branch,
    /// Departure, TDB s past J2000.
    pub depart_tdb_s: f64,
    /// The leg's r0 and rf, km, and the solve's verified miss, km.
    pub r0_km: Vector3<f64>,
    pub rf_km: Vector3<f64>,
    pub miss_km: f64,
    /// (s past departure, state in the body frame), from 0 to the tof.
    pub states: Vec<(f64, State)>,
}

/// Why an arc cannot be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("the step must be finite and > 0 s, got {0} s")]
    Step(f64),
    #[error(
        "{states} states at a step of {step_s} s over {tof_s} s: more than {MAX_STATES}; give a larger step"
    )]
    TooMany {
        states: f64,
        step_s: f64,
        tof_s: f64,
    },
    #[error("propagating the arc: {0}")]
    Propagation(#[from] PropagationError),
}

/// The times 0, step, 2 step, ... below `tof_s`, then `tof_s` (a last step shorter than a
/// hundredth of a second is merged into the arrival, so that two epochs never print alike).
pub fn sample_times(tof_s: f64, step_s: f64) -> Result<Vec<f64>, ExportError> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(ExportError::Step(step_s));
    }
    let n = (tof_s / step_s).ceil();
    if n + 1.0 > MAX_STATES as f64 {
        return Err(ExportError::TooMany {
            states: n + 1.0,
            step_s,
            tof_s,
        });
    }
    let mut t: Vec<f64> = (0..n as usize)
        .map(|k| k as f64 * step_s)
        .filter(|&t| t < tof_s - 1e-2)
        .collect();
    t.push(tof_s);
    Ok(t)
}

/// The states of the arc from [r0, v0] over `tof_s` at `step_s`.
pub fn arc_states(
    body: &Body,
    r0: &Vector3<f64>,
    v0: &Vector3<f64>,
    tof_s: f64,
    step_s: f64,
) -> Result<Vec<(f64, State)>, ExportError> {
    let times = sample_times(tof_s, step_s)?;
    let opts = PropagationOptions {
        rel_tol: EXPORT_TOLERANCE,
        abs_tol: EXPORT_TOLERANCE,
        ..PropagationOptions::default()
    };
    Ok(sample_trajectory_at(
        body,
        &State::new(*r0, *v0),
        tof_s,
        &times,
        &opts,
    )?)
}

/// What the OEM header and metadata say about the object.
#[derive(Clone, Debug, PartialEq)]
pub struct OemObject {
    pub object_name: String,
    pub object_id: String,
    /// The scenario's name, for a COMMENT.
    pub scenario: String,
}

/// The arcs as an OEM 2.0 KVN message, one segment per arc; `creation_utc` is the
/// CREATION_DATE (UTC, `YYYY-MM-DDThh:mm:ss`).
pub fn oem_text(body: &Body, object: &OemObject, arcs: &[ExportArc], creation_utc: &str) -> String {
    let rotation = body_to_icrf(&body.name);
    let center = body.name.to_ascii_uppercase();
    let (frame, frame_note) = match rotation {
        Some(_) => (
            "ICRF".to_string(),
            format!(
                "Axes: ICRF, rotated from {}'s equatorial inertial frame (IAU pole at J2000, its \
                 drift left out), the frame the J2 field is symmetric about",
                body.name
            ),
        ),
        None => (
            format!("{center}_EQUATORIAL"),
            format!(
                "Axes: {}'s equatorial inertial frame of j2lambert (z along the spin axis, x \
                 arbitrary in the equator): not a SANA frame, not tied to the ICRF",
                body.name
            ),
        ),
    };
    let to_frame = |v: &Vector3<f64>| rotation.map_or(*v, |m| m * v);
    let mut s = String::new();
    s += "CCSDS_OEM_VERS = 2.0\n";
    s += &format!("COMMENT Scenario: {}\n", one_line(&object.scenario));
    s += &format!(
        "COMMENT Two-body + J2 arcs of {} (mu {} km^3/s^2, R {} km, J2 {}) propagated by \
         DOP853 at rel./abs. tolerance {EXPORT_TOLERANCE:e} from each leg's verified v0\n",
        body.name, body.mu_km3_s2, body.radius_km, body.j2
    );
    s += &format!("CREATION_DATE = {creation_utc}\n");
    s += "ORIGINATOR = j2lambert\n";
    for a in arcs {
        let (first, last) = (&a.states[0], &a.states[a.states.len() - 1]);
        let epoch = |t: f64| calendar_text(a.depart_tdb_s, t, TimeScale::TDB, 9);
        s += "\nMETA_START\n";
        s += &format!("OBJECT_NAME = {}\n", one_line(&object.object_name));
        s += &format!("OBJECT_ID = {}\n", one_line(&object.object_id));
        s += &format!("CENTER_NAME = {center}\n");
        s += &format!("REF_FRAME = {frame}\n");
        s += "TIME_SYSTEM = TDB\n";
        s += &format!("START_TIME = {}\n", epoch(first.0));
        s += &format!("STOP_TIME = {}\n", epoch(last.0));
        s += "INTERPOLATION = HERMITE\n";
        s += "INTERPOLATION_DEGREE = 7\n";
        s += "META_STOP\n";
        s += &format!("COMMENT {frame_note}\n");
        s += &format!(
            "COMMENT Leg {} '{}', N = {} {}; departs {} UTC, arrives {} UTC; verified miss {:.3e} km\n",
            a.leg,
            one_line(&a.name),
            a.revs,
            a.branch,
            utc_text(a.depart_tdb_s),
            utc_text(a.depart_tdb_s + last.0),
            a.miss_km
        );
        for (t, st) in &a.states {
            let (r, v) = (to_frame(&st.r), to_frame(&st.v));
            s += &format!(
                "{} {:.7} {:.7} {:.7} {:.10} {:.10} {:.10}\n",
                epoch(*t),
                r.x,
                r.y,
                r.z,
                v.x,
                v.y,
                v.z
            );
        }
    }
    s
}

/// KVN values are one line: newlines in a name become spaces.
fn one_line(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}

/// The CSV ephemeris header.
pub const CSV_HEADER: &[&str] = &[
    "leg",
    "name",
    "revs",
    "branch",
    "epoch_utc",
    "t_from_departure_s",
    "x_km",
    "y_km",
    "z_km",
    "vx_km_s",
    "vy_km_s",
    "vz_km_s",
];

/// The arcs as a CSV ephemeris (body frame; UTC dates to the microsecond).
pub fn ephemeris_csv(arcs: &[ExportArc]) -> Result<String, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(CSV_HEADER)?;
    for a in arcs {
        for (t, st) in &a.states {
            w.write_record([
                a.leg.to_string(),
                a.name.clone(),
                a.revs.to_string(),
                a.branch.to_string(),
                format!("{}Z", calendar_text(a.depart_tdb_s, *t, TimeScale::UTC, 6)),
                t.to_string(),
                st.r.x.to_string(),
                st.r.y.to_string(),
                st.r.z.to_string(),
                st.v.x.to_string(),
                st.v.y.to_string(),
                st.v.z.to_string(),
            ])?;
        }
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_uniform_and_end_at_the_arrival() {
        let t = sample_times(150.0, 60.0).unwrap();
        assert_eq!(t, vec![0.0, 60.0, 120.0, 150.0]);
        assert_eq!(sample_times(120.0, 60.0).unwrap(), vec![0.0, 60.0, 120.0]);
        // A last step under 10 ms is merged into the arrival.
        assert_eq!(
            sample_times(120.001, 60.0).unwrap(),
            vec![0.0, 60.0, 120.001]
        );
        assert_eq!(
            sample_times(120.5, 60.0).unwrap(),
            vec![0.0, 60.0, 120.0, 120.5]
        );
        assert!(sample_times(10.0, 0.0).is_err());
        assert!(sample_times(1e9, 1e-3).is_err());
    }
}
