//! Sparse symmetric indefinite linear systems: the [`LinearSolver`] trait behind which the KKT
//! system is factorized, and its faer implementation [`FaerLdlt`].
//!
//! The interior-point method needs three things from a factorization: a symbolic analysis once
//! per sparsity pattern, a numeric factorization per iteration that reports the **inertia**
//! (numbers of positive, negative and zero eigenvalues), and solves with the factor.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::{LdltParams, LdltRegularization};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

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

    /// `y = A x` for the symmetric matrix with these upper-triangle `values`.
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.dim {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[k];
                let a = values[k];
                y[i] += a * x[j];
                if i != j {
                    y[j] += a * x[i];
                }
            }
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
}

/// Which faer factorization variant to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Variant {
    /// Let faer decide from the estimated flop counts.
    #[default]
    Auto,
    /// Column-by-column (good for very sparse factors).
    Simplicial,
    /// Dense supernodal blocks (good for more fill).
    Supernodal,
}

/// Sparse LDLᵀ without pivoting (faer), with a fill-reducing ordering. The inertia is read
/// from the signs of `D`; by Sylvester's law of inertia it is the matrix's inertia whenever
/// the factorization exists. Pivots below `1e-300` in magnitude count as singular.
pub struct FaerLdlt {
    ordering: crate::KktOrdering,
    variant: Variant,
    state: Option<Analyzed>,
    factored: bool,
}

struct Analyzed {
    pattern: SymmetricPattern,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    buffer: MemBuffer,
}

impl FaerLdlt {
    /// A factorization with the given ordering and faer's automatic variant choice.
    pub fn new(ordering: crate::KktOrdering) -> FaerLdlt {
        FaerLdlt::with_variant(ordering, Variant::Auto)
    }

    /// A factorization with the given ordering and variant.
    pub fn with_variant(ordering: crate::KktOrdering, variant: Variant) -> FaerLdlt {
        FaerLdlt {
            ordering,
            variant,
            state: None,
            factored: false,
        }
    }

    /// The diagonal of `D` of the last factorization (in the permuted order).
    fn diagonal(state: &Analyzed) -> Vec<f64> {
        match state.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let cp = s.col_ptr();
                (0..s.ncols()).map(|j| state.l_values[cp[j]]).collect()
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let lref = faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef::new(
                    s,
                    &state.l_values,
                );
                let mut d = Vec::with_capacity(s.ncols());
                for k in 0..s.n_supernodes() {
                    let node = lref.supernode(k);
                    let val = node.val();
                    for j in 0..val.ncols() {
                        d.push(val[(j, j)]);
                    }
                }
                d
            }
        }
    }
}

impl LinearSolver for FaerLdlt {
    fn analyze(&mut self, pattern: &SymmetricPattern) -> Result<(), LinearSolverError> {
        let n = pattern.dim;
        let sym =
            SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let ordering = match self.ordering {
            crate::KktOrdering::Amd => SymmetricOrdering::Amd,
            crate::KktOrdering::Natural => SymmetricOrdering::Identity,
        };
        let threshold = match self.variant {
            Variant::Auto => SupernodalThreshold::AUTO,
            Variant::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
            Variant::Supernodal => SupernodalThreshold::FORCE_SUPERNODAL,
        };
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Upper,
            ordering,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: threshold,
                ..Default::default()
            },
        )
        .map_err(|e| LinearSolverError::Analysis(format!("{e:?}")))?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_ldlt_scratch::<f64>(
                Par::Seq,
                Spec::<LdltParams, f64>::default(),
            ),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let buffer =
            MemBuffer::try_new(req).map_err(|e| LinearSolverError::Analysis(format!("{e:?}")))?;
        let l_values = vec![0.0; symbolic.len_val()];
        self.state = Some(Analyzed {
            pattern: pattern.clone(),
            symbolic,
            l_values,
            buffer,
        });
        self.factored = false;
        Ok(())
    }

    fn factorize(&mut self, values: &[f64]) -> Result<Inertia, LinearSolverError> {
        self.factored = false;
        let state = self.state.as_mut().ok_or(LinearSolverError::Usage {
            expected: 0,
            got: values.len(),
        })?;
        if values.len() != state.pattern.nnz() {
            return Err(LinearSolverError::Usage {
                expected: state.pattern.nnz(),
                got: values.len(),
            });
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(LinearSolverError::Singular);
        }
        let n = state.pattern.dim;
        let sym = SymbolicSparseColMatRef::new_checked(
            n,
            n,
            &state.pattern.col_ptr,
            None,
            &state.pattern.row_idx,
        );
        let a = SparseColMatRef::new(sym, values);
        let stack = MemStack::new(&mut state.buffer);
        let result = state.symbolic.factorize_numeric_ldlt(
            &mut state.l_values,
            a,
            Side::Upper,
            LdltRegularization::default(),
            Par::Seq,
            stack,
            Spec::<LdltParams, f64>::default(),
        );
        if result.is_err() {
            return Err(LinearSolverError::Singular);
        }
        let d = Self::diagonal(state);
        let mut inertia = Inertia::default();
        for v in d {
            if !v.is_finite() {
                return Err(LinearSolverError::Singular);
            }
            if v.abs() < 1e-300 {
                inertia.zero += 1;
            } else if v > 0.0 {
                inertia.positive += 1;
            } else {
                inertia.negative += 1;
            }
        }
        if inertia.zero > 0 {
            return Err(LinearSolverError::Singular);
        }
        self.factored = true;
        Ok(inertia)
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolverError> {
        let state = match (&mut self.state, self.factored) {
            (Some(s), true) => s,
            _ => {
                return Err(LinearSolverError::Usage {
                    expected: 0,
                    got: rhs.len(),
                })
            }
        };
        if rhs.len() != state.pattern.dim {
            return Err(LinearSolverError::Usage {
                expected: state.pattern.dim,
                got: rhs.len(),
            });
        }
        let n = rhs.len();
        let lref = LdltRef::new(&state.symbolic, &state.l_values);
        let stack = MemStack::new(&mut state.buffer);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, 1);
        lref.solve_in_place_with_conj(Conj::No, mat, Par::Seq, stack);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_merges_duplicates_and_mirrors() {
        let (p, pos) = SymmetricPattern::from_entries(3, &[(1, 0), (0, 1), (2, 2), (2, 0)]);
        assert_eq!(p.col_ptr, vec![0, 1, 3, 5]);
        assert_eq!(p.row_idx, vec![0, 0, 1, 0, 2]);
        assert_eq!(pos, vec![1, 1, 4, 3]);
    }
}
