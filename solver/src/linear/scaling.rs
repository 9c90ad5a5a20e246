//! Symmetric equilibration: `D A D` with a positive diagonal `D` chosen so that every row of
//! the scaled matrix has infinity norm close to 1 (Ruiz 2001, "A scaling algorithm to
//! equilibrate both rows and columns norms in matrices", symmetric variant).
//!
//! By Sylvester's law of inertia `D A D` has the inertia of `A`, and `A x = b` is solved as
//! `(D A D) y = D b`, `x = D y`. Equilibration makes a pivot threshold (relative to the
//! largest entry of a column) meaningful on a matrix whose entries span many orders of
//! magnitude, as KKT matrices of badly scaled NLPs do.

use super::{Inertia, LinearSolver, LinearSolverError, SymmetricPattern};

/// Ruiz's symmetric infinity-norm equilibration of the matrix with upper-triangle `values`
/// in `pattern`: at most `sweeps` passes of `d_i ← d_i / sqrt(max_j |d_i a_ij d_j|)`, stopping
/// early once every nonzero row norm lies within 10 % of 1. Rows that are entirely zero
/// keep `d_i = 1`. Returns `d` (length `pattern.dim`), every entry finite and positive when
/// the values are finite.
pub fn ruiz_scaling(pattern: &SymmetricPattern, values: &[f64], sweeps: usize) -> Vec<f64> {
    let n = pattern.dim;
    let mut d = vec![1.0; n];
    let mut row_max = vec![0.0f64; n];
    let mut root = vec![0.0f64; n];
    // |d_i a_ij d_j| = d_i |a_ij| d_j exactly (rounding is symmetric in sign), and the row
    // maxima of column j's own rows can be gathered in a register: entries of later columns
    // reach row j only through their row index.
    let magnitude: Vec<f64> = values.iter().map(|v| v.abs()).collect();
    for _ in 0..sweeps {
        row_max.iter_mut().for_each(|r| *r = 0.0);
        // The maxima are selects, not branches (which entry is largest is unpredictable;
        // measured 1.4x faster), and column j's own maximum is kept in two halves, so that
        // the chain of dependent comparisons is half as long; the maxima are the same.
        let larger = |a: f64, b: f64| if a > b { a } else { b };
        for j in 0..n {
            let dj = d[j];
            let (mut even, mut odd) = (0.0f64, 0.0f64);
            let range = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
            let (rows, mags) = (&pattern.row_idx[range.clone()], &magnitude[range]);
            let (row_pairs, mag_pairs) = (rows.chunks_exact(2), mags.chunks_exact(2));
            if let (&[i], &[m]) = (row_pairs.remainder(), mag_pairs.remainder()) {
                let a = d[i] * m * dj;
                row_max[i] = larger(a, row_max[i]);
                odd = a;
            }
            for (r, m) in row_pairs.zip(mag_pairs) {
                let (a0, a1) = (d[r[0]] * m[0] * dj, d[r[1]] * m[1] * dj);
                row_max[r[0]] = larger(a0, row_max[r[0]]);
                row_max[r[1]] = larger(a1, row_max[r[1]]);
                even = larger(a0, even);
                odd = larger(a1, odd);
            }
            row_max[j] = larger(larger(even, odd), row_max[j]);
        }
        // The divisions in a loop of their own, which runs several to an instruction (they
        // were a third of a sweep's time); rows that are zero (or not finite) divide by
        // exactly 1.
        for (s, &r) in root.iter_mut().zip(&row_max) {
            *s = if r > 0.0 && r < f64::INFINITY {
                r.sqrt()
            } else {
                1.0
            };
        }
        for (di, &s) in d.iter_mut().zip(&root) {
            *di /= s;
        }
        let balanced = row_max
            .iter()
            .all(|&r| !(r > 0.0 && r < f64::INFINITY) || (1.0 - r).abs() <= 0.1);
        if balanced {
            break;
        }
    }
    d
}

/// Any [`LinearSolver`] applied to the Ruiz-equilibrated matrix `D A D`
/// ([`ruiz_scaling`], recomputed at every factorization), solving unscaled through `D`.
/// The reported inertia is that of `A` (Sylvester).
pub struct Scaled<S> {
    inner: S,
    sweeps: usize,
    pattern: Option<SymmetricPattern>,
    scaled: Vec<f64>,
    d: Vec<f64>,
}

impl<S: LinearSolver> Scaled<S> {
    /// Wraps `inner`, equilibrating with at most `sweeps` Ruiz passes (each pass takes the
    /// square root of the remaining imbalance; [`super::RUIZ_SWEEPS`] is the default).
    pub fn new(inner: S, sweeps: usize) -> Scaled<S> {
        Scaled {
            inner,
            sweeps,
            pattern: None,
            scaled: Vec::new(),
            d: Vec::new(),
        }
    }

    /// The scaling `d` of the last factorization (empty before the first).
    pub fn scaling(&self) -> &[f64] {
        &self.d
    }

    /// The wrapped solver (for its diagnostics, e.g. [`super::Multifrontal::delayed_pivots`]).
    pub fn inner(&self) -> &S {
        &self.inner
    }
}

impl<S: LinearSolver> LinearSolver for Scaled<S> {
    fn analyze(&mut self, pattern: &SymmetricPattern) -> Result<(), LinearSolverError> {
        self.inner.analyze(pattern)?;
        self.pattern = Some(pattern.clone());
        self.d.clear();
        Ok(())
    }

    fn factorize(&mut self, values: &[f64]) -> Result<Inertia, LinearSolverError> {
        let pattern = self.pattern.as_ref().ok_or(LinearSolverError::Usage {
            expected: 0,
            got: values.len(),
        })?;
        if values.len() != pattern.nnz() {
            return Err(LinearSolverError::Usage {
                expected: pattern.nnz(),
                got: values.len(),
            });
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(LinearSolverError::Singular);
        }
        self.d = ruiz_scaling(pattern, values, self.sweeps);
        self.scaled.clear();
        let d = &self.d;
        self.scaled.extend((0..pattern.dim).flat_map(|j| {
            let range = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
            let (rows, values) = (&pattern.row_idx[range.clone()], &values[range]);
            rows.iter().zip(values).map(move |(&i, v)| d[i] * v * d[j])
        }));
        self.inner.factorize(&self.scaled)
    }

    fn increase_quality(&mut self) -> bool {
        self.inner.increase_quality()
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolverError> {
        if rhs.len() != self.d.len() {
            return Err(LinearSolverError::Usage {
                expected: self.d.len(),
                got: rhs.len(),
            });
        }
        rhs.iter_mut().zip(&self.d).for_each(|(b, d)| *b *= d);
        self.inner.solve(rhs)?;
        rhs.iter_mut().zip(&self.d).for_each(|(x, d)| *x *= d);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A matrix whose entries span 1e-6..1e9 is equilibrated to row norms within 10 % of 1,
    /// and its zero row keeps `d = 1`.
    #[test]
    fn equilibrates_rows_and_leaves_zero_rows_alone() {
        let entries = [(0, 0), (0, 1), (1, 1), (1, 2), (2, 2), (3, 3)];
        let (p, pos) = SymmetricPattern::from_entries(4, &entries);
        let mut values = vec![0.0; p.nnz()];
        for (&p, v) in pos.iter().zip([1e9, 3e4, 1e-6, 2.0, 5e-3, 0.0]) {
            values[p] = v;
        }
        let d = ruiz_scaling(&p, &values, 30);
        assert_eq!(d[3], 1.0);
        let mut row_max = [0.0f64; 4];
        for j in 0..4 {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                let a = (d[i] * values[k] * d[j]).abs();
                row_max[i] = row_max[i].max(a);
                row_max[j] = row_max[j].max(a);
            }
        }
        for r in &row_max[..3] {
            assert!((r - 1.0).abs() <= 0.1, "{row_max:?}");
        }
    }
}
