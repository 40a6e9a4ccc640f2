//! Per-column standardisation: `z = (x - mean) / std`.
//!
//! Fitted once on the training set and stored with the model, so that inference applies
//! exactly the same transform. `std` is the population standard deviation (divided by `n`).
//! A column whose values are all equal has no spread: its `mean` is set to that value and
//! its `std` to 1, so it standardises to exactly 0 instead of dividing by zero.

use super::{LearnError, check_finite};
use serde::{Deserialize, Serialize};

/// Column means and standard deviations of a feature matrix.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Standardizer {
    /// Mean of each column.
    pub mean: Vec<f64>,
    /// Standard deviation of each column (positive; 1 for a constant column).
    pub std: Vec<f64>,
}

impl Standardizer {
    /// Fits on a row-major matrix of `ncols` columns (`data.len()` a positive multiple of
    /// `ncols`). Errors on no rows, a ragged length or a non-finite value.
    pub fn fit(data: &[f64], ncols: usize) -> Result<Self, LearnError> {
        if ncols == 0 {
            return Err(LearnError::InvalidConfig(
                "standardizer with 0 columns".into(),
            ));
        }
        if data.is_empty() {
            return Err(LearnError::EmptyData(
                "no rows to fit a standardizer on".into(),
            ));
        }
        if !data.len().is_multiple_of(ncols) {
            return Err(LearnError::LengthMismatch {
                what: format!("standardizer data ({ncols} columns)"),
                expected: data.len().div_ceil(ncols) * ncols,
                got: data.len(),
            });
        }
        check_finite("standardizer data", data, ncols)?;
        let n = (data.len() / ncols) as f64;
        let mut mean = vec![0.0; ncols];
        let mut lo = vec![f64::INFINITY; ncols];
        let mut hi = vec![f64::NEG_INFINITY; ncols];
        for row in data.chunks_exact(ncols) {
            for (j, &v) in row.iter().enumerate() {
                mean[j] += v;
                lo[j] = lo[j].min(v);
                hi[j] = hi[j].max(v);
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        // Two-pass variance: accurate when |mean| >> std.
        let mut var = vec![0.0; ncols];
        for row in data.chunks_exact(ncols) {
            for (j, &v) in row.iter().enumerate() {
                let d = v - mean[j];
                var[j] += d * d;
            }
        }
        let mut std = vec![1.0; ncols];
        for j in 0..ncols {
            if lo[j] == hi[j] {
                mean[j] = lo[j];
            } else {
                let s = (var[j] / n).sqrt();
                std[j] = if s > 0.0 && s.is_finite() { s } else { 1.0 };
            }
        }
        Ok(Standardizer { mean, std })
    }

    /// Fits on a list of equal-length rows.
    pub fn fit_rows(rows: &[Vec<f64>]) -> Result<Self, LearnError> {
        let ncols = rows.first().map_or(0, Vec::len);
        if rows.is_empty() {
            return Err(LearnError::EmptyData(
                "no rows to fit a standardizer on".into(),
            ));
        }
        let mut flat = Vec::with_capacity(rows.len() * ncols);
        for (i, r) in rows.iter().enumerate() {
            if r.len() != ncols {
                return Err(LearnError::LengthMismatch {
                    what: format!("standardizer row {i}"),
                    expected: ncols,
                    got: r.len(),
                });
            }
            flat.extend_from_slice(r);
        }
        Self::fit(&flat, ncols)
    }

    /// The identity transform on `n` columns (mean 0, std 1).
    pub fn identity(n: usize) -> Self {
        Standardizer {
            mean: vec![0.0; n],
            std: vec![1.0; n],
        }
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.mean.len()
    }

    /// True when there are no columns.
    pub fn is_empty(&self) -> bool {
        self.mean.is_empty()
    }

    /// Standardises one row: `out[j] = (x[j] - mean[j]) / std[j]`.
    ///
    /// # Panics
    /// If `x` or `out` is not [`len`](Self::len) long.
    #[inline]
    pub fn apply(&self, x: &[f64], out: &mut [f64]) {
        assert!(x.len() == self.len() && out.len() == self.len());
        for (((o, &v), &m), &s) in out.iter_mut().zip(x).zip(&self.mean).zip(&self.std) {
            *o = (v - m) / s;
        }
    }

    /// Undoes [`apply`](Self::apply) on one row: `out[j] = z[j] * std[j] + mean[j]`.
    ///
    /// # Panics
    /// If `z` or `out` is not [`len`](Self::len) long.
    #[inline]
    pub fn invert(&self, z: &[f64], out: &mut [f64]) {
        assert!(z.len() == self.len() && out.len() == self.len());
        for (((o, &v), &m), &s) in out.iter_mut().zip(z).zip(&self.mean).zip(&self.std) {
            *o = v * s + m;
        }
    }

    /// Undoes [`apply`](Self::apply) in place.
    #[inline]
    pub fn invert_in_place(&self, z: &mut [f64]) {
        assert!(z.len() == self.len());
        for ((v, &m), &s) in z.iter_mut().zip(&self.mean).zip(&self.std) {
            *v = *v * s + m;
        }
    }

    /// Standardises every row of a row-major matrix into a new one (for training sets).
    pub fn apply_matrix(&self, data: &[f64]) -> Result<Vec<f64>, LearnError> {
        self.check_matrix(data)?;
        let mut out = vec![0.0; data.len()];
        for (x, o) in data
            .chunks_exact(self.len())
            .zip(out.chunks_exact_mut(self.len()))
        {
            self.apply(x, o);
        }
        Ok(out)
    }

    /// Un-standardises every row of a row-major matrix into a new one.
    pub fn invert_matrix(&self, data: &[f64]) -> Result<Vec<f64>, LearnError> {
        self.check_matrix(data)?;
        let mut out = vec![0.0; data.len()];
        for (z, o) in data
            .chunks_exact(self.len())
            .zip(out.chunks_exact_mut(self.len()))
        {
            self.invert(z, o);
        }
        Ok(out)
    }

    fn check_matrix(&self, data: &[f64]) -> Result<(), LearnError> {
        if self.is_empty() || !data.len().is_multiple_of(self.len()) {
            return Err(LearnError::LengthMismatch {
                what: format!("matrix of {} columns", self.len()),
                expected: data.len().div_ceil(self.len().max(1)) * self.len(),
                got: data.len(),
            });
        }
        Ok(())
    }

    /// Checks that mean and std have the same length, are finite, and std is positive.
    pub fn validate(&self) -> Result<(), LearnError> {
        if self.mean.len() != self.std.len() {
            return Err(LearnError::InvalidModel(format!(
                "standardizer has {} means but {} stds",
                self.mean.len(),
                self.std.len()
            )));
        }
        for (j, (&m, &s)) in self.mean.iter().zip(&self.std).enumerate() {
            if !m.is_finite() || !s.is_finite() || s <= 0.0 {
                return Err(LearnError::InvalidModel(format!(
                    "standardizer column {j}: mean {m}, std {s} (need finite, std > 0)"
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_known_values() {
        let s = Standardizer::fit(&[1.0, 10.0, 3.0, 10.0], 2).unwrap();
        assert_eq!(s.mean, vec![2.0, 10.0]);
        assert_eq!(s.std, vec![1.0, 1.0]);
        let mut z = [0.0; 2];
        s.apply(&[3.0, 10.0], &mut z);
        assert_eq!(z, [1.0, 0.0]);
    }

    #[test]
    fn constant_column_with_inexact_mean_maps_to_zero() {
        let s = Standardizer::fit(&[0.1, 0.1, 0.1], 1).unwrap();
        assert_eq!(s.mean, vec![0.1]);
        assert_eq!(s.std, vec![1.0]);
        let mut z = [1.0];
        s.apply(&[0.1], &mut z);
        assert_eq!(z, [0.0]);
    }

    #[test]
    fn fit_errors() {
        assert!(matches!(
            Standardizer::fit(&[], 3),
            Err(LearnError::EmptyData(_))
        ));
        assert!(matches!(
            Standardizer::fit(&[1.0, 2.0, 3.0], 2),
            Err(LearnError::LengthMismatch { .. })
        ));
        match Standardizer::fit(&[1.0, 2.0, 3.0, f64::NAN], 2) {
            Err(LearnError::NonFinite { row, col, .. }) => assert_eq!((row, col), (1, 1)),
            other => panic!("{other:?}"),
        }
        assert!(Standardizer::fit_rows(&[vec![1.0], vec![1.0, 2.0]]).is_err());
    }
}
