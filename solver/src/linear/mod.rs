//! Sparse symmetric indefinite linear systems: the [`LinearSolver`] trait behind which the KKT
//! system is factorized, and its implementations: the project's own multifrontal LDLᵀ with
//! threshold pivoting and delayed pivots ([`Multifrontal`], the default), faer's sparse LDLᵀ
//! ([`FaerLdlt`]), and symmetric equilibration in front of either ([`Scaled`]).
//!
//! The interior-point method needs three things from a factorization: a symbolic analysis once
//! per sparsity pattern, a numeric factorization per iteration that reports the **inertia**
//! (numbers of positive, negative and zero eigenvalues), and solves with the factor.

mod dump;
mod faer_ldlt;
mod multifrontal;
mod pairing;
pub(crate) mod parts;
mod scaling;
mod spinning_worker;
mod subtree_schedule;
mod vector_width;

pub use dump::KktDump;
pub use faer_ldlt::{FaerLdlt, Variant};
pub use multifrontal::{Multifrontal, MultifrontalParams};
pub use scaling::{ruiz_scaling, Scaled};
pub use spinning_worker::SpinningWorker;
use std::ops::Range;

/// The sparsity pattern of a symmetric matrix: its upper triangle (`row <= col`) in
/// compressed-column form, row indices sorted and unique within each column, every diagonal
/// entry present.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SymmetricPattern {
    /// Dimension of the matrix.
    pub dim: usize,
    /// Column pointers, length `dim + 1`.
    pub col_ptr: Vec<usize>,
    /// Row indices, length `col_ptr[dim]`.
    pub row_idx: Vec<usize>,
}

impl SymmetricPattern {
    /// Builds the pattern from `(row, col)` pairs of either triangle (mirrored into the upper
    /// one, duplicates merged, all diagonal entries added). Returns the pattern and, for each
    /// input pair, the position of its value in the compressed value array.
    pub fn from_entries(dim: usize, entries: &[(usize, usize)]) -> (SymmetricPattern, Vec<usize>) {
        let mut cols: Vec<Vec<usize>> = (0..dim).map(|j| vec![j]).collect();
        for &(r, c) in entries {
            let (i, j) = if r <= c { (r, c) } else { (c, r) };
            cols[j].push(i);
        }
        let mut col_ptr = Vec::with_capacity(dim + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for col in &mut cols {
            col.sort_unstable();
            col.dedup();
            row_idx.extend_from_slice(col);
            col_ptr.push(row_idx.len());
        }
        let pattern = SymmetricPattern {
            dim,
            col_ptr,
            row_idx,
        };
        let positions = entries
            .iter()
            .map(|&(r, c)| {
                let (i, j) = if r <= c { (r, c) } else { (c, r) };
                pattern.position(i, j).expect("entry was inserted above")
            })
            .collect();
        (pattern, positions)
    }

    /// Position of the upper-triangle entry `(i, j)`, `i <= j`, in the value array.
    pub fn position(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[j], self.col_ptr[j + 1]);
        self.row_idx[a..b].binary_search(&i).ok().map(|k| a + k)
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// `y = A x` for the symmetric matrix with these upper-triangle `values` (see
    /// [`RowProduct`], which a caller multiplying often keeps).
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        RowProduct::new(self).rows(self, values, x, 0..self.dim, y);
    }
}

/// `y = A x` row by row for a symmetric matrix stored as a [`SymmetricPattern`]'s upper
/// triangle. Row `i`'s sum needs the entries of column `i` (above the diagonal, and the
/// diagonal) and those right of the diagonal in row `i`, which this index lists; the rows
/// are independent, so a caller can split them between threads. Each row's sum is taken in
/// the order of a sweep over the columns (column `i`'s entries from 0, then the entries of
/// the later columns one by one), so the bits do not depend on the split.
#[derive(Debug, Clone)]
pub struct RowProduct {
    /// Row `i`'s entries right of the diagonal, `(column, value position)` by increasing
    /// column, at `right[right_ptr[i]..right_ptr[i + 1]]`.
    right_ptr: Vec<usize>,
    right: Vec<(usize, usize)>,
}

impl RowProduct {
    pub fn new(pattern: &SymmetricPattern) -> RowProduct {
        let n = pattern.dim;
        let mut right_ptr = vec![0usize; n + 1];
        for (j, window) in pattern.col_ptr.windows(2).enumerate() {
            for &i in &pattern.row_idx[window[0]..window[1]] {
                if i != j {
                    right_ptr[i + 1] += 1;
                }
            }
        }
        for i in 0..n {
            right_ptr[i + 1] += right_ptr[i];
        }
        let mut next = right_ptr.clone();
        let mut right = vec![(0, 0); right_ptr[n]];
        for (j, window) in pattern.col_ptr.windows(2).enumerate() {
            for k in window[0]..window[1] {
                let i = pattern.row_idx[k];
                if i != j {
                    right[next[i]] = (j, k);
                    next[i] += 1;
                }
            }
        }
        RowProduct { right_ptr, right }
    }

    /// Entries row `i`'s sum reads (its column's and its right ones): a measure of its
    /// cost, for splitting the rows.
    pub fn row_entries(&self, pattern: &SymmetricPattern, i: usize) -> usize {
        pattern.col_ptr[i + 1] - pattern.col_ptr[i] + self.right_ptr[i + 1] - self.right_ptr[i]
    }

    /// `y[i - rows.start] = (A x)_i` for the rows `rows` of the matrix with `values`.
    pub fn rows(
        &self,
        pattern: &SymmetricPattern,
        values: &[f64],
        x: &[f64],
        rows: Range<usize>,
        y: &mut [f64],
    ) {
        for (i, yi) in rows.zip(y.iter_mut()) {
            let column = pattern.col_ptr[i]..pattern.col_ptr[i + 1];
            let own = pattern.row_idx[column.clone()]
                .iter()
                .zip(&values[column])
                .fold(0.0f64, |sum, (&r, &a)| sum + a * x[r]);
            *yi = self.right[self.right_ptr[i]..self.right_ptr[i + 1]]
                .iter()
                .fold(0.0 + own, |sum, &(j, k)| sum + values[k] * x[j]);
        }
    }
}

/// Numbers of positive, negative and zero eigenvalues of a symmetric matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Inertia {
    pub positive: usize,
    pub negative: usize,
    pub zero: usize,
}

/// Failures of a [`LinearSolver`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearSolverError {
    /// `analyze` was not called, or the value array does not match the pattern.
    #[error("the factorization was used before `analyze` or with {got} values for a pattern of {expected}")]
    Usage { expected: usize, got: usize },
    /// The symbolic analysis failed (e.g. out of memory).
    #[error("symbolic analysis failed: {0}")]
    Analysis(String),
    /// The matrix is numerically singular (a zero or non-finite pivot).
    #[error("the matrix is singular to working precision")]
    Singular,
}

/// A sparse symmetric indefinite factorization that reports inertia.
pub trait LinearSolver {
    /// Symbolic analysis (ordering, elimination tree) of `pattern`; done once per pattern.
    fn analyze(&mut self, pattern: &SymmetricPattern) -> Result<(), LinearSolverError>;
    /// Numeric factorization of the matrix with `values` (in the pattern's order). Returns
    /// the inertia, or [`LinearSolverError::Singular`] when a pivot is zero or not finite.
    fn factorize(&mut self, values: &[f64]) -> Result<Inertia, LinearSolverError>;
    /// Solves `A x = rhs` in place with the last successful factorization.
    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolverError>;
    /// Makes the next factorizations more accurate at some cost in speed (a larger pivot
    /// threshold); `false` when there is nothing left to increase. Called when solves with
    /// the factor stay inaccurate after iterative refinement (IPOPT's `IncreaseQuality`).
    fn increase_quality(&mut self) -> bool {
        false
    }
    /// The solver's second thread, if it has one: other work of the same solve may run on it
    /// between this solver's calls (the interior-point method evaluates a trial point's
    /// Hessian and constraints there).
    fn helper(&self) -> Option<&SpinningWorker> {
        None
    }
    /// For a solver that factorizes two parts of the matrix side by side (on
    /// [`LinearSolver::helper`]), the part of every row, `0` or `1`, or [`SEPARATOR`] for
    /// the rows factorized after both; rows of different parts share no entry. `None` before
    /// the symbolic analysis (which may wait for the first factorization) or without two
    /// parts. A wrapper can split its own passes over the matrix the same way
    /// ([`Scaled`] does), each part's on the thread that factorizes it.
    fn row_parts(&self) -> Option<&[u8]> {
        None
    }
}

/// The [`LinearSolver::row_parts`] value of the rows factorized after both parts.
pub const SEPARATOR: u8 = u8::MAX;

/// Which [`LinearSolver`] factorizes the KKT matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolverKind {
    /// The project's multifrontal LDLᵀ with threshold 1×1/2×2 pivoting and delayed pivots
    /// ([`Multifrontal`], threshold `u = 1e-8` raised up to `1e-4` when solves are
    /// inaccurate) on the Ruiz-equilibrated matrix ([`Scaled`]).
    /// Reads the inertia of nearly singular, badly scaled KKT matrices correctly.
    #[default]
    Multifrontal,
    /// The same without the equilibration.
    MultifrontalUnscaled,
    /// faer's unpivoted sparse LDLᵀ with faer's intranode Bunch–Kaufman as fallback
    /// ([`FaerLdlt`]). Fast, but its inertia can be wrong on nearly singular matrices.
    FaerLdlt,
    /// [`FaerLdlt`] on the Ruiz-equilibrated matrix.
    ScaledFaerLdlt,
}

/// Ruiz sweeps used by the scaled kinds of [`LinearSolverKind`]. Each sweep takes roughly the
/// square root of the remaining imbalance of the row norms, so two bring a spread of 1e9
/// down to about 180 -- enough for the relative pivot threshold of 1e-8. Measured against
/// 10 sweeps (5eea8f9): three gave the same iterations and optima on the jump (rigid,
/// hybrid, the paper's spring, knee backward) and the HS set. Two against three (9f90270):
/// the same iterations on those four jumps and on all 53 HS problems, the same optima in
/// every run of `spinejump paper --variants all` (19 147 against 19 212 iterations over all
/// its starts) and the factorization of the hybrid's 100th KKT matrix 0.90 × as long
/// (one thread, the two alternating, median of 2 000 each). One sweep: 0.86 ×, but HS061
/// took 16 iterations instead of 11 and the study's starts 1.3 % more in all.
pub const RUIZ_SWEEPS: usize = 2;

impl LinearSolverKind {
    /// A fresh solver of this kind with the given fill-reducing ordering (the multifrontal
    /// kinds with their parallel subtree tasks, see [`Self::build_with`]).
    pub fn build(self, ordering: crate::KktOrdering) -> Box<dyn LinearSolver> {
        self.build_with(ordering, true)
    }

    /// A fresh solver of this kind; `parallel` sets the multifrontal kinds'
    /// [`MultifrontalParams::parallel_subtrees`] (results are the same either way).
    pub fn build_with(self, ordering: crate::KktOrdering, parallel: bool) -> Box<dyn LinearSolver> {
        let multifrontal = || {
            let params = MultifrontalParams {
                parallel_subtrees: parallel,
                ..Default::default()
            };
            Multifrontal::with_params(ordering, params)
        };
        match self {
            LinearSolverKind::Multifrontal => Box::new(Scaled::new(multifrontal(), RUIZ_SWEEPS)),
            LinearSolverKind::MultifrontalUnscaled => Box::new(multifrontal()),
            LinearSolverKind::FaerLdlt => Box::new(FaerLdlt::new(ordering)),
            LinearSolverKind::ScaledFaerLdlt => {
                Box::new(Scaled::new(FaerLdlt::new(ordering), RUIZ_SWEEPS))
            }
        }
    }
}

/// Inertia from a block diagonal given by `d` and the 2×2 couplings `subdiag`
/// (`subdiag[j] != 0` couples `j` and `j + 1`). `None` if a block is singular or not finite.
pub(crate) fn block_inertia(d: &[f64], subdiag: &[f64]) -> Option<Inertia> {
    let mut inertia = Inertia::default();
    let mut j = 0;
    while j < d.len() {
        if j + 1 < d.len() && subdiag[j] != 0.0 {
            let (a, b, c) = (d[j], subdiag[j], d[j + 1]);
            let det = a * c - b * b;
            if !det.is_finite() || det == 0.0 {
                return None;
            }
            if det < 0.0 {
                inertia.positive += 1;
                inertia.negative += 1;
            } else if a + c > 0.0 {
                inertia.positive += 2;
            } else {
                inertia.negative += 2;
            }
            j += 2;
        } else {
            let v = d[j];
            if !v.is_finite() || v.abs() < 1e-300 {
                return None;
            }
            if v > 0.0 {
                inertia.positive += 1;
            } else {
                inertia.negative += 1;
            }
            j += 1;
        }
    }
    Some(inertia)
}

/// Whether every entry of `values` is finite (neither NaN nor infinite), tested on the
/// exponent bits with one branch per 16 entries: the factorizations check every matrix they
/// are handed, and `iter().any(|v| !v.is_finite())` branched per entry (200 one-thread
/// factorizations of the hybrid's 100th KKT matrix, two checks each: 1.719 G instructions
/// in all before, 1.699 G with this; a scratch loop timed 8–11 µs against 3–7 µs per check on
/// its 13 822 values).
pub(crate) fn all_finite(values: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let not_finite = |x: &f64| x.to_bits() & EXPONENT == EXPONENT;
    let chunks = values.chunks_exact(16);
    let tail = chunks.remainder();
    for chunk in chunks {
        if chunk.iter().fold(false, |any, x| any | not_finite(x)) {
            return false;
        }
    }
    !tail.iter().any(not_finite)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NaN and both infinities are found in the blocks and in the tail; the finite extremes
    /// (largest, smallest normal, subnormal, signed zero) pass.
    #[test]
    fn all_finite_finds_nan_and_infinities_anywhere() {
        let finite = [
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -0.0,
            0.0,
            1.0,
        ];
        for len in [0, 1, 15, 16, 17, 40] {
            let values: Vec<f64> = (0..len).map(|i| finite[i % finite.len()]).collect();
            assert!(all_finite(&values), "length {len}");
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN] {
                for at in 0..len {
                    let mut v = values.clone();
                    v[at] = bad;
                    assert!(!all_finite(&v), "{bad} at {at} of {len}");
                }
            }
        }
    }

    #[test]
    fn pattern_merges_duplicates_and_mirrors() {
        let (p, pos) = SymmetricPattern::from_entries(3, &[(1, 0), (0, 1), (2, 2), (2, 0)]);
        assert_eq!(p.col_ptr, vec![0, 1, 3, 5]);
        assert_eq!(p.row_idx, vec![0, 0, 1, 0, 2]);
        assert_eq!(pos, vec![1, 1, 4, 3]);
    }

    /// The row-by-row product has the bits of a sweep over the columns that adds each
    /// entry into both of its rows (the product it replaced), on a pattern with random
    /// entries and on one with a column without its diagonal, for any split of the rows.
    #[test]
    fn row_product_has_the_bits_of_the_column_sweep() {
        fn column_sweep(p: &SymmetricPattern, values: &[f64], x: &[f64]) -> Vec<f64> {
            let mut y = vec![0.0; p.dim];
            for j in 0..p.dim {
                let mut yj = 0.0;
                for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                    let i = p.row_idx[k];
                    if i == j {
                        yj += values[k] * x[j];
                    } else {
                        y[i] += values[k] * x[j];
                        yj += values[k] * x[i];
                    }
                }
                y[j] += yj;
            }
            y
        }
        let mut seed = 12345u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let dim = 60;
        let entries: Vec<(usize, usize)> = (0..400)
            .map(|_| {
                (
                    (next() * dim as f64) as usize,
                    (next() * dim as f64) as usize,
                )
            })
            .collect();
        let (random, _) = SymmetricPattern::from_entries(dim, &entries);
        let gappy = SymmetricPattern {
            dim: 3,
            col_ptr: vec![0, 1, 2, 4],
            row_idx: vec![0, 0, 1, 2],
        };
        for p in [random, gappy] {
            // Magnitudes over many decades, so that the order of the sums shows in the bits.
            let values: Vec<f64> = (0..p.nnz())
                .map(|_| (next() - 0.5) * 10f64.powi((next() * 16.0) as i32 - 8))
                .collect();
            let x: Vec<f64> = (0..p.dim).map(|_| next() - 0.3).collect();
            let want = column_sweep(&p, &values, &x);
            let product = RowProduct::new(&p);
            for split in [0, p.dim / 3, p.dim] {
                let mut y = vec![f64::NAN; p.dim];
                let (low, high) = y.split_at_mut(split);
                product.rows(&p, &values, &x, 0..split, low);
                product.rows(&p, &values, &x, split..p.dim, high);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&y), bits(&want), "split at {split}");
            }
        }
    }

    /// The product equals the dense one, also for a hand-built pattern whose column 1 lacks
    /// its diagonal.
    #[test]
    fn multiply_matches_the_dense_product() {
        let dense = |p: &SymmetricPattern, v: &[f64]| {
            let mut a = vec![vec![0.0; p.dim]; p.dim];
            for j in 0..p.dim {
                for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                    let i = p.row_idx[k];
                    a[i][j] = v[k];
                    a[j][i] = v[k];
                }
            }
            a
        };
        let (full, _) = SymmetricPattern::from_entries(4, &[(0, 1), (1, 3), (0, 3), (2, 3)]);
        let gappy = SymmetricPattern {
            dim: 3,
            col_ptr: vec![0, 1, 2, 4],
            row_idx: vec![0, 0, 1, 2],
        };
        for p in [full, gappy] {
            let v: Vec<f64> = (0..p.nnz()).map(|k| 1.5 - k as f64 * 0.7).collect();
            let x: Vec<f64> = (0..p.dim).map(|i| 0.3 + i as f64).collect();
            let mut y = vec![f64::NAN; p.dim];
            p.multiply(&v, &x, &mut y);
            let a = dense(&p, &v);
            for i in 0..p.dim {
                let want: f64 = (0..p.dim).map(|j| a[i][j] * x[j]).sum();
                assert!(
                    (y[i] - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "row {i}"
                );
            }
        }
    }
}
