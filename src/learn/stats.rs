//! The learning-feature statistics of Yang et al. 2022, Sec. III.B: per-variable mean,
//! standard deviation and magnitude-difference coefficient (Eq. 9), and the Pearson
//! correlation between inputs and outputs (Eq. 10).
//!
//! Definitions (n values X_1..X_n of one variable):
//! - mean X̄ = sum X_j / n; standard deviation sigma = sqrt(sum (X_j - X̄)^2 / n) (the
//!   population form, as Eq. 9 writes it);
//! - magnitude-difference coefficient rho = log10(max |X| / min(|X| > 0)): how many decades
//!   the absolute values span (the paper's "log" is base 10: its |r0| in [5, 30] R_J gives
//!   rho = 0.777 = log10 6);
//! - Pearson R = sum (X_j - X̄)(Y_j - Ȳ) / (n sigma_X sigma_Y). Eq. 10 as printed omits the
//!   1/n, without which R would not lie in [-1, 1]; we use the standard coefficient.
//!
//! Both are computed in two passes (means first), which stays accurate when |mean| >> sigma.
//! Values are assumed finite (the callers drop rows with a non-finite value); a variable
//! without spread has no correlation, reported as NaN, and one without a non-zero value
//! has no rho (NaN).

use serde::Serialize;

/// Distribution of one variable: Table 2's three numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ColumnStats {
    pub mean: f64,
    /// Population standard deviation (divided by n).
    pub std: f64,
    /// Magnitude-difference coefficient log10(max|X| / min(|X| > 0)); NaN when no value is
    /// non-zero.
    pub rho: f64,
}

/// Mean and population standard deviation of `values` (NaN, NaN when empty).
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// The magnitude-difference coefficient rho = log10(max|X| / min(|X| > 0)) of Eq. 9; NaN
/// when no value is non-zero, 0 when all non-zero values have the same magnitude.
pub fn magnitude_difference(values: &[f64]) -> f64 {
    let mut lo = f64::INFINITY;
    let mut hi: f64 = 0.0;
    for v in values.iter().map(|v| v.abs()) {
        if v > 0.0 {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if hi > 0.0 {
        (hi / lo).log10()
    } else {
        f64::NAN
    }
}

/// [`ColumnStats`] of one variable.
pub fn stats_of(values: &[f64]) -> ColumnStats {
    let (mean, std) = mean_std(values);
    ColumnStats {
        mean,
        std,
        rho: magnitude_difference(values),
    }
}

/// Column `col` of a row-major matrix with `ncols` columns.
pub fn column(data: &[f64], ncols: usize, col: usize) -> Vec<f64> {
    data.chunks_exact(ncols).map(|row| row[col]).collect()
}

/// [`ColumnStats`] of every column of a row-major matrix with `ncols` columns.
pub fn column_stats(data: &[f64], ncols: usize) -> Vec<ColumnStats> {
    (0..ncols)
        .map(|c| stats_of(&column(data, ncols, c)))
        .collect()
}

/// Pearson's correlation coefficient of two equally long lists (Eq. 10); NaN when either
/// has no spread or they are empty.
///
/// # Panics
/// If the lengths differ.
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len(), "pearson: lists of different lengths");
    if x.is_empty() {
        return f64::NAN;
    }
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx == 0.0 || syy == 0.0 {
        return f64::NAN;
    }
    (sxy / (sxx.sqrt() * syy.sqrt())).clamp(-1.0, 1.0)
}

/// The Pearson matrix of Table 3: `r[o][i]` is the correlation of output column `o` of `y`
/// (row-major, `ny` columns) with input column `i` of `x` (row-major, `nx` columns), so the
/// outputs are the rows, as the paper prints it.
///
/// # Panics
/// If `x` and `y` do not hold the same number of rows.
pub fn pearson_matrix(x: &[f64], nx: usize, y: &[f64], ny: usize) -> Vec<Vec<f64>> {
    assert_eq!(
        x.len() / nx.max(1),
        y.len() / ny.max(1),
        "pearson_matrix: different row counts"
    );
    let xs: Vec<Vec<f64>> = (0..nx).map(|c| column(x, nx, c)).collect();
    (0..ny)
        .map(|o| {
            let yo = column(y, ny, o);
            xs.iter().map(|xi| pearson(xi, &yo)).collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        let s = stats_of(&[0.0, -0.5, 2.0, 50.0]);
        assert_eq!(s.mean, 12.875);
        assert!((s.rho - 2.0).abs() < 1e-15);
        assert!(magnitude_difference(&[0.0, 0.0]).is_nan());
        assert_eq!(magnitude_difference(&[-3.0, 3.0]), 0.0);
        assert!(pearson(&[1.0, 1.0], &[1.0, 2.0]).is_nan());
        let (m, sd) = mean_std(&[1.0, 3.0]);
        assert_eq!((m, sd), (2.0, 1.0));
    }
}
