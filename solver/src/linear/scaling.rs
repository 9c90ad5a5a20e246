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
    let mut work = Equilibration::default();
    work.compute(pattern, values, sweeps);
    work.d
}

/// The scaling of [`ruiz_scaling`] with its work vectors, kept between factorizations.
#[derive(Debug, Default)]
struct Equilibration {
    d: Vec<f64>,
    row_max: Vec<f64>,
    root: Vec<f64>,
}

impl Equilibration {
    /// `self.d` becomes [`ruiz_scaling`]`(pattern, values, sweeps)`.
    fn compute(&mut self, pattern: &SymmetricPattern, values: &[f64], sweeps: usize) {
        let n = pattern.dim;
        let Equilibration { d, row_max, root } = self;
        d.clear();
        d.resize(n, 1.0);
        row_max.resize(n, 0.0);
        root.resize(n, 0.0);
        for sweep in 0..sweeps {
            // Before the first division every d_i is 1, and d_i |a_ij| d_j = |a_ij| exactly.
            if sweep == 0 {
                row_maxima::<false>(pattern, values, d, row_max);
            } else {
                row_maxima::<true>(pattern, values, d, row_max);
            }
            // The divisions in a loop of their own, which runs several to an instruction
            // (they were a third of a sweep's time); rows that are zero (or not finite)
            // divide by exactly 1.
            for (s, &r) in root.iter_mut().zip(row_max.iter()) {
                *s = if r > 0.0 && r < f64::INFINITY {
                    r.sqrt()
                } else {
                    1.0
                };
            }
            for (di, &s) in d.iter_mut().zip(root.iter()) {
                *di /= s;
            }
            let balanced = row_max
                .iter()
                .all(|&r| !(r > 0.0 && r < f64::INFINITY) || (1.0 - r).abs() <= 0.1);
            if balanced {
                break;
            }
        }
    }
}

/// `row_max[i] = max_j d_i |a_ij| d_j` over both triangles (with every `d_i` taken as 1
/// unless `SCALED`). `|d_i a_ij d_j| = d_i |a_ij| d_j` exactly (rounding is symmetric in
/// sign), and the maxima of column j's own row can be gathered in a register: entries of
/// later columns reach row j only through their row index.
fn row_maxima<const SCALED: bool>(
    pattern: &SymmetricPattern,
    values: &[f64],
    d: &[f64],
    row_max: &mut [f64],
) {
    row_max.iter_mut().for_each(|r| *r = 0.0);
    // The maxima are selects, not branches (which entry is largest is unpredictable;
    // measured 1.4x faster), and column j's own maximum is kept in two halves, so that the
    // chain of dependent comparisons is half as long; the maxima are the same.
    let larger = |a: f64, b: f64| if a > b { a } else { b };
    let scaled = |i: usize, v: f64, dj: f64| {
        if SCALED {
            d[i] * v.abs() * dj
        } else {
            v.abs()
        }
    };
    for j in 0..pattern.dim {
        let dj = if SCALED { d[j] } else { 1.0 };
        let (mut even, mut odd) = (0.0f64, 0.0f64);
        let range = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
        let (rows, vals) = (&pattern.row_idx[range.clone()], &values[range]);
        let (row_pairs, val_pairs) = (rows.chunks_exact(2), vals.chunks_exact(2));
        if let (&[i], &[v]) = (row_pairs.remainder(), val_pairs.remainder()) {
            let a = scaled(i, v, dj);
            row_max[i] = larger(a, row_max[i]);
            odd = a;
        }
        for (r, v) in row_pairs.zip(val_pairs) {
            let (a0, a1) = (scaled(r[0], v[0], dj), scaled(r[1], v[1], dj));
            row_max[r[0]] = larger(a0, row_max[r[0]]);
            row_max[r[1]] = larger(a1, row_max[r[1]]);
            even = larger(a0, even);
            odd = larger(a1, odd);
        }
        row_max[j] = larger(larger(even, odd), row_max[j]);
    }
}

/// `scaled = D A D` entry by entry (`d_i a_ij d_j`, in that order) over `pattern`'s
/// upper triangle. (A loop over slices: the iterator chain it replaces took three times as
/// long.)
fn scale_values(pattern: &SymmetricPattern, values: &[f64], d: &[f64], scaled: &mut [f64]) {
    for (j, &dj) in d.iter().enumerate() {
        let range = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
        let rows = &pattern.row_idx[range.clone()];
        for ((s, &v), &i) in scaled[range.clone()]
            .iter_mut()
            .zip(&values[range])
            .zip(rows)
        {
            *s = d[i] * v * dj;
        }
    }
}

/// Any [`LinearSolver`] applied to the Ruiz-equilibrated matrix `D A D`
/// ([`ruiz_scaling`], recomputed at every factorization), solving unscaled through `D`.
/// The reported inertia is that of `A` (Sylvester).
pub struct Scaled<S> {
    inner: S,
    sweeps: usize,
    pattern: Option<SymmetricPattern>,
    scaled: Vec<f64>,
    /// `D` (in `d`) and its work vectors.
    scaling: Equilibration,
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
            scaling: Equilibration::default(),
        }
    }

    /// The scaling `d` of the last factorization (empty before the first).
    pub fn scaling(&self) -> &[f64] {
        &self.scaling.d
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
        self.scaling.d.clear();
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
        self.scaling.compute(pattern, values, self.sweeps);
        self.scaled.resize(values.len(), 0.0);
        scale_values(pattern, values, &self.scaling.d, &mut self.scaled);
        self.inner.factorize(&self.scaled)
    }

    fn increase_quality(&mut self) -> bool {
        self.inner.increase_quality()
    }

    fn helper(&self) -> Option<&super::SpinningWorker> {
        self.inner.helper()
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolverError> {
        let d = &self.scaling.d;
        if rhs.len() != d.len() {
            return Err(LinearSolverError::Usage {
                expected: d.len(),
                got: rhs.len(),
            });
        }
        rhs.iter_mut().zip(d).for_each(|(b, d)| *b *= d);
        self.inner.solve(rhs)?;
        rhs.iter_mut()
            .zip(&self.scaling.d)
            .for_each(|(x, d)| *x *= d);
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
