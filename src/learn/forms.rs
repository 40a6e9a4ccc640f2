//! The eight sample forms of Yang et al. 2022, Eq. (7), built from one sample set, for the
//! paper's learning-feature study (Sec. III.B: Tables 2 and 3, Fig. 3).
//!
//! A [`Sample`] holds the true departure and arrival states [r0, v0], [rf, vf], the time of
//! flight, the Keplerian Lambert velocity v_d and the J2 arrival r_fd of [r0, v_d]; from it
//! dv0 = v0 - v_d and drf = rf - r_fd. [`SampleVariables`] computes every variable of
//! Table 2 once per sample, and each form is a fixed list of them ([`PaperForm::inputs_of`],
//! [`PaperForm::output_of`]):
//!
//! | form | inputs | width | output |
//! |---|---|---|---|
//! | S_v-Car | r0 (x, y, z), rf (x, y, z), tof | 7 | v0 (x, y, z) |
//! | S_v-Sph | r0 (r, az, el), rf (r, az, el), tof | 7 | v0 (v, az, el) |
//! | S_v-OEm | oe0, oef, tof | 13 | v0 (v, az, el) |
//! | S_dv1-Car | r0 (x, y, z), drf (x, y, z), tof | 7 | dv0 (x, y, z) |
//! | S_dv1-Sph | r0 (r, az, el), drf (r, az, el), tof | 7 | dv0 (v, az, el) |
//! | S_dv2-Car | r0 (x, y, z), v_d (x, y, z), drf (x, y, z), tof | 10 | dv0 (x, y, z) |
//! | S_dv2-Sph | r0 (r, az, el), v_d (v, az, el), drf (r, az, el), tof | 10 | dv0 (v, az, el) |
//! | S_dv2-OEm | oe_d, drf (r, az, el), tof | 10 | dv0 (v, az, el) |
//!
//! Readings of the paper, each checked against its Table 2:
//! - "Sph" is the (magnitude, azimuth, elevation) of a vector, and for drf and dv0 it is
//!   that of the *difference vector* (Table 2's drf-Sph magnitude has mean 1154 km and its
//!   azimuth the spread of a uniform angle, pi/sqrt(3) = 1.81), not the difference of two
//!   spherical triples. Azimuths are in (-pi, pi], as MATLAB's `cart2sph` returns them
//!   (Table 2's azimuth means are ~0 with std 1.81); elevations in [-pi/2, pi/2].
//! - `oe = [a, e, i, RAAN, argp, M]` are *mean* elements (first-order J2 short-period terms
//!   removed, [`crate::kepler::mean_elements`]), angles in [0, 2 pi): oe0 of the true
//!   departure state [r0, v0], oef of the true arrival state [rf, vf], oe_d of the Keplerian
//!   guess [r0, v_d]. S_v-OEm therefore sees v0 through oe0 and oef (the paper's Table 3 shows
//!   it: its a and e columns correlate with |v0| at -0.587 and 0.291).
//!
//! Units are the paper's Table 2 units: positions and a in body radii R, velocities km/s,
//! drf in km, tof in days, angles in rad. (Correlations and rho do not depend on units;
//! means and standard deviations do.) No other transform is applied: the training of
//! [`train_form`] standardises every column, the same for all forms.

use super::LearnError;
use super::network::{MlpConfig, TrainOptions, TrainResult, train};
use super::normalize::Standardizer;
use super::samples::Sample;
use crate::Vector3;
use crate::body::Body;
use crate::kepler::{KeplerError, mean_elements_from_state, to_spherical};
use serde::Serialize;
use std::f64::consts::{PI, TAU};

pub mod paper;

/// Seconds per day: tof is in days in Table 2.
pub const DAY_S: f64 = 86_400.0;

/// One variable group of Table 2 (a vector in one parameterisation, or tof).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Variable {
    R0Car,
    R0Sph,
    RfCar,
    RfSph,
    V0Car,
    V0Sph,
    Oe0,
    Oef,
    VdCar,
    VdSph,
    DrfCar,
    DrfSph,
    Oed,
    Tof,
    Dv0Car,
    Dv0Sph,
}

impl Variable {
    /// Table 2's rows, in its order.
    pub const ALL: [Variable; 16] = [
        Variable::R0Car,
        Variable::R0Sph,
        Variable::RfCar,
        Variable::RfSph,
        Variable::V0Car,
        Variable::V0Sph,
        Variable::Oe0,
        Variable::Oef,
        Variable::VdCar,
        Variable::VdSph,
        Variable::DrfCar,
        Variable::DrfSph,
        Variable::Oed,
        Variable::Tof,
        Variable::Dv0Car,
        Variable::Dv0Sph,
    ];

    /// Table 2's row label, e.g. `r0-Car`.
    pub fn name(self) -> &'static str {
        match self {
            Variable::R0Car => "r0-Car",
            Variable::R0Sph => "r0-Sph",
            Variable::RfCar => "rf-Car",
            Variable::RfSph => "rf-Sph",
            Variable::V0Car => "v0-Car",
            Variable::V0Sph => "v0-Sph",
            Variable::Oe0 => "oe0",
            Variable::Oef => "oef",
            Variable::VdCar => "vd-Car",
            Variable::VdSph => "vd-Sph",
            Variable::DrfCar => "drf-Car",
            Variable::DrfSph => "drf-Sph",
            Variable::Oed => "oe_d",
            Variable::Tof => "tof",
            Variable::Dv0Car => "dv0-Car",
            Variable::Dv0Sph => "dv0-Sph",
        }
    }

    /// Names of the components, with the variable's prefix (e.g. `x0`, `az_f`, `a_d`).
    pub fn components(self) -> &'static [&'static str] {
        match self {
            Variable::R0Car => &["x0", "y0", "z0"],
            Variable::R0Sph => &["r0", "az0", "el0"],
            Variable::RfCar => &["xf", "yf", "zf"],
            Variable::RfSph => &["rf", "az_f", "el_f"],
            Variable::V0Car => &["vx0", "vy0", "vz0"],
            Variable::V0Sph => &["v0", "az_v0", "el_v0"],
            Variable::Oe0 => &["a0", "e0", "i0", "raan0", "argp0", "M0"],
            Variable::Oef => &["a_f", "e_f", "i_f", "raan_f", "argp_f", "M_f"],
            Variable::VdCar => &["vxd", "vyd", "vzd"],
            Variable::VdSph => &["vd", "az_d", "el_d"],
            Variable::DrfCar => &["dxf", "dyf", "dzf"],
            Variable::DrfSph => &["drf", "daz_f", "del_f"],
            Variable::Oed => &["a_d", "e_d", "i_d", "raan_d", "argp_d", "M_d"],
            Variable::Tof => &["tof"],
            Variable::Dv0Car => &["dvx0", "dvy0", "dvz0"],
            Variable::Dv0Sph => &["dv0", "daz_v0", "del_v0"],
        }
    }

    /// Number of components.
    pub fn width(self) -> usize {
        self.components().len()
    }

    /// Units of the components, in Table 2's units.
    pub fn units(self) -> &'static str {
        match self {
            Variable::R0Car | Variable::RfCar => "R",
            Variable::R0Sph | Variable::RfSph => "R, rad, rad",
            Variable::V0Car | Variable::VdCar | Variable::Dv0Car => "km/s",
            Variable::V0Sph | Variable::VdSph | Variable::Dv0Sph => "km/s, rad, rad",
            Variable::Oe0 | Variable::Oef | Variable::Oed => "R, -, rad, rad, rad, rad",
            Variable::DrfCar => "km",
            Variable::DrfSph => "km, rad, rad",
            Variable::Tof => "day",
        }
    }

    /// The variable's values in one sample.
    pub fn values(self, v: &SampleVariables) -> &[f64] {
        match self {
            Variable::R0Car => &v.r0_car,
            Variable::R0Sph => &v.r0_sph,
            Variable::RfCar => &v.rf_car,
            Variable::RfSph => &v.rf_sph,
            Variable::V0Car => &v.v0_car,
            Variable::V0Sph => &v.v0_sph,
            Variable::Oe0 => &v.oe0,
            Variable::Oef => &v.oef,
            Variable::VdCar => &v.vd_car,
            Variable::VdSph => &v.vd_sph,
            Variable::DrfCar => &v.drf_car,
            Variable::DrfSph => &v.drf_sph,
            Variable::Oed => &v.oed,
            Variable::Tof => std::slice::from_ref(&v.tof_days),
            Variable::Dv0Car => &v.dv0_car,
            Variable::Dv0Sph => &v.dv0_sph,
        }
    }
}

/// Every variable of Table 2 for one sample, in Table 2's units (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampleVariables {
    /// Departure position, R.
    pub r0_car: [f64; 3],
    /// Departure position (R, azimuth, elevation).
    pub r0_sph: [f64; 3],
    /// Arrival position, R.
    pub rf_car: [f64; 3],
    pub rf_sph: [f64; 3],
    /// True departure velocity, km/s.
    pub v0_car: [f64; 3],
    pub v0_sph: [f64; 3],
    /// Mean elements of [r0, v0]: a (R), e, i, RAAN, argp, M (rad).
    pub oe0: [f64; 6],
    /// Mean elements of [rf, vf].
    pub oef: [f64; 6],
    /// Keplerian Lambert velocity, km/s.
    pub vd_car: [f64; 3],
    pub vd_sph: [f64; 3],
    /// drf = rf - r_fd, km.
    pub drf_car: [f64; 3],
    /// (|drf| km, azimuth, elevation) of drf.
    pub drf_sph: [f64; 3],
    /// Mean elements of [r0, v_d].
    pub oed: [f64; 6],
    /// Time of flight, days.
    pub tof_days: f64,
    /// dv0 = v0 - v_d, km/s.
    pub dv0_car: [f64; 3],
    /// (|dv0| km/s, azimuth, elevation) of dv0.
    pub dv0_sph: [f64; 3],
}

/// (magnitude, azimuth in (-pi, pi], elevation) of `v`: MATLAB's `cart2sph` order and range.
pub fn spherical_signed(v: &Vector3<f64>) -> [f64; 3] {
    let [m, az, el] = to_spherical(v);
    [m, if az > PI { az - TAU } else { az }, el]
}

fn arr(v: &Vector3<f64>, scale: f64) -> [f64; 3] {
    [v.x * scale, v.y * scale, v.z * scale]
}

impl SampleVariables {
    /// The variables of `s` around `body`. Errors when a state has no mean elements (an
    /// unbound Keplerian guess, or one so eccentric that the first-order theory fails).
    pub fn from_sample(body: &Body, s: &Sample) -> Result<Self, KeplerError> {
        let rb = body.radius_km;
        let mean = |r: &Vector3<f64>, v: &Vector3<f64>| -> Result<[f64; 6], KeplerError> {
            let m = mean_elements_from_state(body.mu_km3_s2, rb, body.j2, r, v)?;
            let mut oe = m.to_array();
            oe[0] /= rb;
            Ok(oe)
        };
        let pos_sph = |r: &Vector3<f64>| {
            let mut p = spherical_signed(r);
            p[0] /= rb;
            p
        };
        let (drf, dv0) = (s.drf(), s.dv0());
        Ok(SampleVariables {
            r0_car: arr(&s.r0, 1.0 / rb),
            r0_sph: pos_sph(&s.r0),
            rf_car: arr(&s.rf, 1.0 / rb),
            rf_sph: pos_sph(&s.rf),
            v0_car: arr(&s.v0, 1.0),
            v0_sph: spherical_signed(&s.v0),
            oe0: mean(&s.r0, &s.v0)?,
            oef: mean(&s.rf, &s.vf)?,
            vd_car: arr(&s.v_d, 1.0),
            vd_sph: spherical_signed(&s.v_d),
            drf_car: arr(&drf, 1.0),
            drf_sph: spherical_signed(&drf),
            oed: mean(&s.r0, &s.v_d)?,
            tof_days: s.tof_s / DAY_S,
            dv0_car: arr(&dv0, 1.0),
            dv0_sph: spherical_signed(&dv0),
        })
    }

    /// Whether every value is finite.
    pub fn is_finite(&self) -> bool {
        Variable::ALL
            .iter()
            .all(|v| v.values(self).iter().all(|x| x.is_finite()))
    }
}

/// Why a sample was left out of the form set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Dropped {
    /// Index of the sample in the given list.
    pub index: usize,
    pub reason: String,
}

/// The variables of every usable sample, and the samples left out (a sample is kept only if
/// all eight forms can be built from it, so every form sees the same rows).
#[derive(Clone, Debug)]
pub struct FormSet {
    pub variables: Vec<SampleVariables>,
    pub dropped: Vec<Dropped>,
}

/// Builds the variables of every sample (in parallel, in order).
pub fn build_form_set(body: &Body, samples: &[Sample]) -> FormSet {
    use rayon::prelude::*;
    let results: Vec<Result<SampleVariables, String>> = samples
        .par_iter()
        .map(|s| match SampleVariables::from_sample(body, s) {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err("a variable is not finite".to_string()),
            Err(e) => Err(e.to_string()),
        })
        .collect();
    let mut set = FormSet {
        variables: Vec::with_capacity(samples.len()),
        dropped: Vec::new(),
    };
    for (index, r) in results.into_iter().enumerate() {
        match r {
            Ok(v) => set.variables.push(v),
            Err(reason) => set.dropped.push(Dropped { index, reason }),
        }
    }
    set
}

/// A row-major matrix of the given variables side by side, one row per sample.
pub fn variables_matrix(vars: &[Variable], rows: &[SampleVariables]) -> Vec<f64> {
    let width: usize = vars.iter().map(|v| v.width()).sum();
    let mut out = Vec::with_capacity(width * rows.len());
    for r in rows {
        for v in vars {
            out.extend_from_slice(v.values(r));
        }
    }
    out
}

/// The eight sample forms of Eq. (7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum PaperForm {
    VCar,
    VSph,
    VOem,
    Dv1Car,
    Dv1Sph,
    Dv2Car,
    Dv2Sph,
    Dv2Oem,
}

impl PaperForm {
    /// In the paper's order (Eq. 7, Table 3).
    pub const ALL: [PaperForm; 8] = [
        PaperForm::VCar,
        PaperForm::VSph,
        PaperForm::VOem,
        PaperForm::Dv1Car,
        PaperForm::Dv1Sph,
        PaperForm::Dv2Car,
        PaperForm::Dv2Sph,
        PaperForm::Dv2Oem,
    ];

    /// The paper's name, e.g. `S_dv2-Sph`.
    pub fn name(self) -> &'static str {
        match self {
            PaperForm::VCar => "S_v-Car",
            PaperForm::VSph => "S_v-Sph",
            PaperForm::VOem => "S_v-OEm",
            PaperForm::Dv1Car => "S_dv1-Car",
            PaperForm::Dv1Sph => "S_dv1-Sph",
            PaperForm::Dv2Car => "S_dv2-Car",
            PaperForm::Dv2Sph => "S_dv2-Sph",
            PaperForm::Dv2Oem => "S_dv2-OEm",
        }
    }

    /// The input variables, in the column order of Eq. (7).
    pub fn inputs_of(self) -> &'static [Variable] {
        use Variable::*;
        match self {
            PaperForm::VCar => &[R0Car, RfCar, Tof],
            PaperForm::VSph => &[R0Sph, RfSph, Tof],
            PaperForm::VOem => &[Oe0, Oef, Tof],
            PaperForm::Dv1Car => &[R0Car, DrfCar, Tof],
            PaperForm::Dv1Sph => &[R0Sph, DrfSph, Tof],
            PaperForm::Dv2Car => &[R0Car, VdCar, DrfCar, Tof],
            PaperForm::Dv2Sph => &[R0Sph, VdSph, DrfSph, Tof],
            PaperForm::Dv2Oem => &[Oed, DrfSph, Tof],
        }
    }

    /// The output variable (3 components).
    pub fn output_of(self) -> Variable {
        match self {
            PaperForm::VCar => Variable::V0Car,
            PaperForm::VSph | PaperForm::VOem => Variable::V0Sph,
            PaperForm::Dv1Car | PaperForm::Dv2Car => Variable::Dv0Car,
            PaperForm::Dv1Sph | PaperForm::Dv2Sph | PaperForm::Dv2Oem => Variable::Dv0Sph,
        }
    }

    /// Number of inputs: 7, 7, 13, 7, 7, 10, 10, 10 in the paper's order.
    pub fn inputs(self) -> usize {
        self.inputs_of().iter().map(|v| v.width()).sum()
    }

    /// Number of outputs (3).
    pub fn outputs(self) -> usize {
        self.output_of().width()
    }

    /// Component names of the inputs, in column order.
    pub fn input_names(self) -> Vec<&'static str> {
        self.inputs_of()
            .iter()
            .flat_map(|v| v.components().iter().copied())
            .collect()
    }

    /// Component names of the outputs.
    pub fn output_names(self) -> Vec<&'static str> {
        self.output_of().components().to_vec()
    }

    /// The form's raw (unstandardised) inputs and outputs over `rows`, row-major.
    pub fn matrices(self, rows: &[SampleVariables]) -> (Vec<f64>, Vec<f64>) {
        (
            variables_matrix(self.inputs_of(), rows),
            variables_matrix(&[self.output_of()], rows),
        )
    }
}

impl std::fmt::Display for PaperForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a trained form's network gets wrong, in physical units, on its validation rows: the
/// error |v0_predicted - v0| of the departure velocity it stands for (km/s), beside that of
/// the Keplerian guess |v_d - v0| on the same rows. Unlike the MSE of standardised outputs,
/// this compares forms with different outputs on one scale.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VelocityErrors {
    pub median_km_s: f64,
    pub mean_km_s: f64,
    /// 90th percentile.
    pub p90_km_s: f64,
    /// Median |v_d - v0| of the same rows: the Keplerian guess without any network.
    pub keplerian_median_km_s: f64,
}

/// A form's training run and its velocity errors.
#[derive(Clone, Debug)]
pub struct FormTraining {
    pub result: TrainResult,
    pub velocity_errors: VelocityErrors,
}

impl PaperForm {
    /// The departure velocity (km/s) that a raw (unstandardised) output of the form stands
    /// for on the sample `row`: v0 itself, or v_d plus the correction, from Cartesian or
    /// spherical components.
    pub fn decode_velocity(self, row: &SampleVariables, out: &[f64]) -> Vector3<f64> {
        let o = Vector3::new(out[0], out[1], out[2]);
        let sph = || crate::kepler::from_spherical(&[out[0], out[1], out[2]]);
        let vd = Vector3::from(row.vd_car);
        match self.output_of() {
            Variable::V0Car => o,
            Variable::V0Sph => sph(),
            Variable::Dv0Car => vd + o,
            _ => vd + sph(),
        }
    }
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k]
}

/// Trains the network `config` (its input and output counts are set from the form) on one
/// form over `rows`: every input and output column standardised (z-score, fitted on all
/// rows), then [`train`] with `opts`. With the same `opts.seed` and the same rows, every form
/// gets the same validation split and minibatch order. The reported MSE is of standardised
/// outputs (a fraction of each output's variance); [`FormTraining::velocity_errors`] puts
/// the best-epoch network's validation predictions in km/s.
pub fn train_form(
    form: PaperForm,
    rows: &[SampleVariables],
    config: &MlpConfig,
    opts: &TrainOptions,
) -> Result<FormTraining, LearnError> {
    if rows.is_empty() {
        return Err(LearnError::EmptyData(format!("no samples for {form}")));
    }
    let (x, y) = form.matrices(rows);
    let (ni, no) = (form.inputs(), form.outputs());
    let sx = Standardizer::fit(&x, ni)?;
    let sy = Standardizer::fit(&y, no)?;
    let (xs, ys) = (sx.apply_matrix(&x)?, sy.apply_matrix(&y)?);
    let config = MlpConfig {
        inputs: ni,
        outputs: no,
        ..*config
    };
    let result = train(&config, &xs, &ys, opts)?;
    let (mut err, mut kep) = (Vec::new(), Vec::new());
    let mut out = vec![0.0; no];
    for &i in &result.validation_rows {
        result.weights.forward(&xs[i * ni..(i + 1) * ni], &mut out);
        sy.invert_in_place(&mut out);
        let v = form.decode_velocity(&rows[i], &out);
        let v0 = Vector3::from(rows[i].v0_car);
        err.push((v - v0).norm());
        kep.push(Vector3::from(rows[i].dv0_car).norm());
    }
    err.sort_by(f64::total_cmp);
    kep.sort_by(f64::total_cmp);
    let velocity_errors = VelocityErrors {
        median_km_s: quantile(&err, 0.5),
        mean_km_s: err.iter().sum::<f64>() / err.len().max(1) as f64,
        p90_km_s: quantile(&err, 0.9),
        keplerian_median_km_s: quantile(&kep, 0.5),
    };
    Ok(FormTraining {
        result,
        velocity_errors,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_match_the_paper_and_its_table_3() {
        let widths: Vec<usize> = PaperForm::ALL.iter().map(|f| f.inputs()).collect();
        assert_eq!(widths, [7, 7, 13, 7, 7, 10, 10, 10]);
        for f in PaperForm::ALL {
            assert_eq!(f.outputs(), 3);
            assert_eq!(f.input_names().len(), f.inputs());
            let p = paper::table3(f);
            assert_eq!(p.len(), 3, "{f}");
            assert!(p.iter().all(|r| r.len() == f.inputs()), "{f}");
        }
        for v in Variable::ALL {
            let p = paper::table2(v);
            assert!(p.iter().all(|c| c.len() == v.width()), "{}", v.name());
        }
    }

    #[test]
    fn signed_azimuth() {
        let s = spherical_signed(&Vector3::new(1.0, -1.0, 0.0));
        assert!((s[1] + PI / 4.0).abs() < 1e-15);
        let s = spherical_signed(&Vector3::new(-1.0, 0.0, 1.0));
        assert!((s[1] - PI).abs() < 1e-15 && (s[2] - PI / 4.0).abs() < 1e-15);
    }
}
