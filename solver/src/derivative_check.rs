//! A derivative checker in the spirit of IPOPT's `derivative_test`: compares a problem's
//! gradient, Jacobian and Hessian against central finite differences at a point and lists
//! every entry whose relative deviation exceeds a tolerance (including nonzeros missing from
//! the declared sparsity structure).
//!
//! Cost: `2n` evaluations of gradient and Jacobian, plus dense `n × n` and `m × n` work; meant
//! for small and medium problems or for a development run.

use crate::{EvalError, Problem};

/// Options of [`derivative_check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DerivativeCheckOptions {
    /// Relative step `h = perturbation · max(1, |x_j|)` (IPOPT `derivative_test_perturbation`
    /// is 1e-8 for forward differences; central differences use a larger default, 1e-6).
    pub perturbation: f64,
    /// An entry is reported when `|analytic − fd| / max(1, |analytic|)` exceeds this
    /// (IPOPT `derivative_test_tol`, 1e-4).
    pub tolerance: f64,
    /// Also check the Hessian (objective alone, and the sum of all constraint Hessians).
    pub second_order: bool,
}

impl Default for DerivativeCheckOptions {
    fn default() -> Self {
        DerivativeCheckOptions {
            perturbation: 1e-6,
            tolerance: 1e-4,
            second_order: true,
        }
    }
}

/// Which derivative an entry belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeKind {
    /// `∂f/∂x_col` (row is 0).
    Gradient,
    /// `∂c_row/∂x_col`.
    Jacobian,
    /// `∂²f/∂x_row∂x_col` (lower triangle).
    ObjectiveHessian,
    /// `Σ_j ∂²c_j/∂x_row∂x_col` (lower triangle).
    ConstraintHessian,
}

/// One deviating entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Mismatch {
    pub kind: DerivativeKind,
    pub row: usize,
    pub col: usize,
    /// The value the problem returned (0 when the entry is not in its structure).
    pub analytic: f64,
    pub finite_difference: f64,
    pub relative_error: f64,
}

/// The checker's findings.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Number of entries compared.
    pub checked: usize,
    pub mismatches: Vec<Mismatch>,
}

impl Report {
    /// No mismatch found.
    pub fn is_ok(&self) -> bool {
        self.mismatches.is_empty()
    }
}

/// Compares the derivatives of `problem` at `x` with central finite differences.
pub fn derivative_check(
    problem: &dyn Problem,
    x: &[f64],
    options: &DerivativeCheckOptions,
) -> Result<Report, EvalError> {
    let n = problem.num_variables();
    let m = problem.num_constraints();
    if x.len() != n {
        return Err(EvalError(format!(
            "the point has {} entries for {n} variables",
            x.len()
        )));
    }
    let jac_structure = problem.jacobian_structure();
    let mut report = Report::default();
    let mut grad = vec![0.0; n];
    problem.gradient(x, &mut grad)?;
    let mut jv = vec![0.0; jac_structure.len()];
    problem.jacobian_values(x, &mut jv)?;
    let mut jac = vec![0.0; m * n];
    for (k, &(r, c)) in jac_structure.iter().enumerate() {
        if r < m && c < n {
            jac[r * n + c] += jv[k];
        }
    }
    let second = options.second_order && problem.has_hessian();
    let (mut hf, mut hc) = (vec![0.0; n * n], vec![0.0; n * n]);
    if second {
        let hs = problem.hessian_structure();
        let mut hv = vec![0.0; hs.len()];
        problem.hessian_values(x, 1.0, &vec![0.0; m], &mut hv)?;
        for (k, &(r, c)) in hs.iter().enumerate() {
            hf[r.max(c) * n + r.min(c)] += hv[k];
        }
        problem.hessian_values(x, 0.0, &vec![1.0; m], &mut hv)?;
        for (k, &(r, c)) in hs.iter().enumerate() {
            hc[r.max(c) * n + r.min(c)] += hv[k];
        }
    }
    let mut xp = x.to_vec();
    let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
    let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
    let (mut jp, mut jm) = (
        vec![0.0; jac_structure.len()],
        vec![0.0; jac_structure.len()],
    );
    let check = |kind, row, col, analytic: f64, fd: f64, report: &mut Report| {
        report.checked += 1;
        let rel = (analytic - fd).abs() / analytic.abs().max(1.0);
        if rel > options.tolerance || !fd.is_finite() || !analytic.is_finite() {
            report.mismatches.push(Mismatch {
                kind,
                row,
                col,
                analytic,
                finite_difference: fd,
                relative_error: rel,
            });
        }
    };
    for j in 0..n {
        let h = options.perturbation * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        let fp = problem.objective(&xp)?;
        problem.constraints(&xp, &mut cp)?;
        if second {
            problem.gradient(&xp, &mut gp)?;
            problem.jacobian_values(&xp, &mut jp)?;
        }
        xp[j] = x[j] - h;
        let fm = problem.objective(&xp)?;
        problem.constraints(&xp, &mut cm)?;
        if second {
            problem.gradient(&xp, &mut gm)?;
            problem.jacobian_values(&xp, &mut jm)?;
        }
        xp[j] = x[j];
        check(
            DerivativeKind::Gradient,
            0,
            j,
            grad[j],
            (fp - fm) / (2.0 * h),
            &mut report,
        );
        for r in 0..m {
            check(
                DerivativeKind::Jacobian,
                r,
                j,
                jac[r * n + j],
                (cp[r] - cm[r]) / (2.0 * h),
                &mut report,
            );
        }
        if second {
            // Column j of the constraint-Hessian sum: d/dx_j of Σ_r ∇c_r = Jᵀ 1.
            let mut col = vec![0.0; n];
            for (k, &(_, c)) in jac_structure.iter().enumerate() {
                col[c] += (jp[k] - jm[k]) / (2.0 * h);
            }
            for i in j..n {
                check(
                    DerivativeKind::ObjectiveHessian,
                    i,
                    j,
                    hf[i * n + j],
                    (gp[i] - gm[i]) / (2.0 * h),
                    &mut report,
                );
                check(
                    DerivativeKind::ConstraintHessian,
                    i,
                    j,
                    hc[i * n + j],
                    col[i],
                    &mut report,
                );
            }
        }
    }
    Ok(report)
}
