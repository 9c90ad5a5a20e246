//! faer's sparse LDLᵀ without pivoting, with faer's intranode Bunch–Kaufman LBLᵀ as fallback.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::lblt::factor::LbltParams;
use faer::linalg::cholesky::ldlt::factor::{LdltParams, LdltRegularization};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, IntranodeLbltRef, LdltRef,
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

use super::{block_inertia, Inertia, LinearSolver, LinearSolverError, SymmetricPattern};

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
///
/// When the unpivoted factorization meets a zero pivot (which the ordering can cause in a
/// nonsingular indefinite matrix) it retries with faer's supernodal Bunch–Kaufman LBLᵀ, which
/// pivots with 1×1 and 2×2 blocks inside each supernode; the inertia is then read from the
/// blocks. Only if that also fails is the matrix reported singular.
pub struct FaerLdlt {
    ordering: crate::KktOrdering,
    variant: Variant,
    state: Option<Analyzed>,
    pivoted: Option<Pivoted>,
    use_pivoted: bool,
    factored: bool,
}

struct Pivoted {
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    subdiag: Vec<f64>,
    perm_fwd: Vec<usize>,
    perm_inv: Vec<usize>,
    buffer: MemBuffer,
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
            pivoted: None,
            use_pivoted: false,
            factored: false,
        }
    }

    /// Supernodal diagonal of a factor.
    fn supernodal_diagonal(
        s: &faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky<usize>,
        l_values: &[f64],
    ) -> Vec<f64> {
        let lref = faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef::new(s, l_values);
        let mut d = Vec::with_capacity(s.ncols());
        for k in 0..s.n_supernodes() {
            let val = lref.supernode(k).val();
            for j in 0..val.ncols() {
                d.push(val[(j, j)]);
            }
        }
        d
    }

    /// The pivoted fallback; `None` if it fails too.
    fn factorize_pivoted(&mut self, values: &[f64]) -> Option<Inertia> {
        let state = self.state.as_ref()?;
        let n = state.pattern.dim;
        if self.pivoted.is_none() {
            let sym = SymbolicSparseColMatRef::new_checked(
                n,
                n,
                &state.pattern.col_ptr,
                None,
                &state.pattern.row_idx,
            );
            let ordering = match self.ordering {
                crate::KktOrdering::Amd => SymmetricOrdering::Amd,
                crate::KktOrdering::Natural => SymmetricOrdering::Identity,
            };
            let symbolic = factorize_symbolic_cholesky(
                sym,
                Side::Upper,
                ordering,
                CholeskySymbolicParams {
                    supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                    ..Default::default()
                },
            )
            .ok()?;
            let req = StackReq::any_of(&[
                symbolic.factorize_numeric_intranode_lblt_scratch::<f64>(
                    Par::Seq,
                    Spec::<LbltParams, f64>::default(),
                ),
                symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
            ]);
            let buffer = MemBuffer::try_new(req).ok()?;
            self.pivoted = Some(Pivoted {
                l_values: vec![0.0; symbolic.len_val()],
                subdiag: vec![0.0; n],
                perm_fwd: vec![0; n],
                perm_inv: vec![0; n],
                symbolic,
                buffer,
            });
        }
        let pv = self.pivoted.as_mut()?;
        let sym = SymbolicSparseColMatRef::new_checked(
            n,
            n,
            &state.pattern.col_ptr,
            None,
            &state.pattern.row_idx,
        );
        let a = SparseColMatRef::new(sym, values);
        let stack = MemStack::new(&mut pv.buffer);
        let _ = pv.symbolic.factorize_numeric_intranode_lblt(
            &mut pv.l_values,
            &mut pv.subdiag,
            &mut pv.perm_fwd,
            &mut pv.perm_inv,
            a,
            Side::Upper,
            Par::Seq,
            stack,
            Spec::<LbltParams, f64>::default(),
        );
        let SymbolicCholeskyRaw::Supernodal(s) = pv.symbolic.raw() else {
            return None;
        };
        if pv.l_values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let d = Self::supernodal_diagonal(s, &pv.l_values);
        block_inertia(&d, &pv.subdiag)
    }

    /// The diagonal of `D` of the last factorization (in the permuted order).
    fn diagonal(state: &Analyzed) -> Vec<f64> {
        match state.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let cp = s.col_ptr();
                (0..s.ncols()).map(|j| state.l_values[cp[j]]).collect()
            }
            SymbolicCholeskyRaw::Supernodal(s) => Self::supernodal_diagonal(s, &state.l_values),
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
        self.pivoted = None;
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
        if !super::all_finite(values) {
            return Err(LinearSolverError::Singular);
        }
        // Once the pivoted factorization was needed, start with it (the pattern of zero
        // pivots rarely changes between iterations); fall back to the unpivoted one.
        if self.use_pivoted {
            if let Some(inertia) = self.factorize_pivoted(values) {
                self.factored = true;
                return Ok(inertia);
            }
        }
        let state = self.state.as_mut().expect("checked above");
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
        let unpivoted = if result.is_err() {
            None
        } else {
            let d = Self::diagonal(state);
            block_inertia(&d, &vec![0.0; d.len()])
        };
        let inertia = match unpivoted {
            Some(inertia) => {
                self.use_pivoted = false;
                inertia
            }
            None => match self.factorize_pivoted(values) {
                Some(inertia) => {
                    self.use_pivoted = true;
                    inertia
                }
                None => return Err(LinearSolverError::Singular),
            },
        };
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
        let mat = MatMut::from_column_major_slice_mut(rhs, n, 1);
        match (&mut self.pivoted, self.use_pivoted) {
            (Some(pv), true) => {
                let perm = PermRef::new_checked(&pv.perm_fwd, &pv.perm_inv, n);
                let lref = IntranodeLbltRef::new(&pv.symbolic, &pv.l_values, &pv.subdiag, perm);
                let stack = MemStack::new(&mut pv.buffer);
                lref.solve_in_place_with_conj(Conj::No, mat, Par::Seq, stack);
            }
            _ => {
                let lref = LdltRef::new(&state.symbolic, &state.l_values);
                let stack = MemStack::new(&mut state.buffer);
                lref.solve_in_place_with_conj(Conj::No, mat, Par::Seq, stack);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `[[0, 1], [1, 0]]` has no LDLᵀ without pivoting; the pivoted fallback factorizes it
    /// with one 2×2 block and reports one positive and one negative eigenvalue.
    #[test]
    fn zero_leading_pivot_uses_the_pivoted_fallback() {
        let (p, pos) = SymmetricPattern::from_entries(2, &[(0, 0), (0, 1), (1, 1)]);
        let mut values = vec![0.0; 3];
        values[pos[1]] = 1.0;
        let mut f = FaerLdlt::with_variant(crate::KktOrdering::Natural, Variant::Simplicial);
        f.analyze(&p).unwrap();
        assert_eq!(
            f.factorize(&values).unwrap(),
            Inertia {
                positive: 1,
                negative: 1,
                zero: 0
            }
        );
        let mut rhs = vec![2.0, 3.0];
        f.solve(&mut rhs).unwrap();
        assert!(
            (rhs[0] - 3.0).abs() < 1e-14 && (rhs[1] - 2.0).abs() < 1e-14,
            "{rhs:?}"
        );
    }
}
