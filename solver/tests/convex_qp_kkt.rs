//! Property: on random feasible convex QPs the returned point satisfies the KKT conditions
//! (stationarity, primal feasibility, complementarity, multiplier signs).

use proptest::prelude::*;
use solver::{EvalResult, Problem, Settings, Solver, Status};

#[derive(Debug, Clone)]
struct Qp {
    n: usize,
    h: Vec<f64>, // dense n x n, symmetric positive definite
    c: Vec<f64>,
    a: Vec<f64>, // dense m x n
    gl: Vec<f64>,
    gu: Vec<f64>,
    xl: Vec<f64>,
    xu: Vec<f64>,
}

impl Problem for Qp {
    fn num_variables(&self) -> usize {
        self.n
    }
    fn num_constraints(&self) -> usize {
        self.gl.len()
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.copy_from_slice(&self.xl);
        u.copy_from_slice(&self.xu);
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.copy_from_slice(&self.gl);
        u.copy_from_slice(&self.gu);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.fill(0.0);
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        let n = self.n;
        let mut f = 0.0;
        for i in 0..n {
            f += self.c[i] * x[i];
            for j in 0..n {
                f += 0.5 * x[i] * self.h[i * n + j] * x[j];
            }
        }
        Ok(f)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
        let n = self.n;
        for i in 0..n {
            g[i] = self.c[i] + (0..n).map(|j| self.h[i * n + j] * x[j]).sum::<f64>();
        }
        Ok(())
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        let n = self.n;
        for (r, ci) in c.iter_mut().enumerate() {
            *ci = (0..n).map(|j| self.a[r * n + j] * x[j]).sum();
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.n;
        (0..self.gl.len())
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .collect()
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) -> EvalResult {
        v.copy_from_slice(&self.a);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..self.n)
            .flat_map(|i| (0..=i).map(move |j| (i, j)))
            .collect()
    }
    fn hessian_values(&self, _x: &[f64], s: f64, _l: &[f64], v: &mut [f64]) -> EvalResult {
        let n = self.n;
        let mut k = 0;
        for i in 0..n {
            for j in 0..=i {
                v[k] = s * self.h[i * n + j];
                k += 1;
            }
        }
        Ok(())
    }
}

fn qp_strategy() -> impl Strategy<Value = Qp> {
    (2usize..7, 0usize..3, 0usize..4).prop_flat_map(|(n, me, mi)| {
        let m = me + mi;
        (
            prop::collection::vec(-1.0f64..1.0, n * n),
            prop::collection::vec(-3.0f64..3.0, n),
            prop::collection::vec(-1.0f64..1.0, m * n),
            prop::collection::vec(-1.0f64..1.0, n),
            prop::collection::vec(0.0f64..1.0, mi),
            prop::collection::vec(0u8..4, n),
        )
            .prop_map(move |(l, c, a, xf, slack, kind)| {
                // H = L Lᵀ + 0.1 I
                let mut h = vec![0.0; n * n];
                for i in 0..n {
                    for j in 0..n {
                        h[i * n + j] = (0..n).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>()
                            + if i == j { 0.1 } else { 0.0 };
                    }
                }
                let ax: Vec<f64> = (0..m)
                    .map(|r| (0..n).map(|j| a[r * n + j] * xf[j]).sum())
                    .collect();
                let mut gl = Vec::new();
                let mut gu = Vec::new();
                for r in 0..me {
                    gl.push(ax[r]);
                    gu.push(ax[r]);
                }
                for k in 0..mi {
                    let r = me + k;
                    if k % 2 == 0 {
                        gl.push(ax[r] - slack[k]);
                        gu.push(f64::INFINITY);
                    } else {
                        gl.push(ax[r] - slack[k]);
                        gu.push(ax[r] + 0.5);
                    }
                }
                let mut xl = vec![f64::NEG_INFINITY; n];
                let mut xu = vec![f64::INFINITY; n];
                for j in 0..n {
                    match kind[j] {
                        1 => xl[j] = xf[j] - 0.3,
                        2 => xu[j] = xf[j] + 0.2,
                        3 => {
                            xl[j] = xf[j] - 0.5;
                            xu[j] = xf[j] + 0.5;
                        }
                        _ => {}
                    }
                }
                Qp {
                    n,
                    h,
                    c,
                    a,
                    gl,
                    gu,
                    xl,
                    xu,
                }
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
    #[test]
    fn kkt_conditions_hold(qp in qp_strategy()) {
        let sol = Solver::new(Settings::default()).unwrap().solve(&qp, None);
        // Equality rows with a rank-deficient Jacobian could be inconsistent only if A had
        // dependent rows; random rows are independent almost surely.
        prop_assert_eq!(sol.status, Status::Solved, "{}", sol.message);
        let tol = 1e-6;
        prop_assert!(sol.stats.dual_infeasibility <= tol, "stationarity {}", sol.stats.dual_infeasibility);
        prop_assert!(sol.stats.primal_infeasibility <= tol, "feasibility {}", sol.stats.primal_infeasibility);
        let scale = 1.0 + sol.lambda.iter().chain(&sol.z_lower).chain(&sol.z_upper).fold(0.0f64, |a, v| a.max(v.abs()));
        for j in 0..qp.n {
            prop_assert!(sol.z_lower[j] >= 0.0 && sol.z_upper[j] >= 0.0);
            if qp.xl[j].is_finite() { prop_assert!(sol.z_lower[j] * (sol.x[j] - qp.xl[j]) <= tol * scale); }
            if qp.xu[j].is_finite() { prop_assert!(sol.z_upper[j] * (qp.xu[j] - sol.x[j]) <= tol * scale); }
        }
        for r in 0..qp.gl.len() {
            if qp.gl[r] == qp.gu[r] { continue; }
            let l = sol.lambda[r];
            // IPOPT's sign convention: negative at an active lower bound, positive at an upper.
            let to_lower = sol.constraints[r] - qp.gl[r];
            let to_upper = qp.gu[r] - sol.constraints[r];
            if l < 0.0 { prop_assert!(-l * to_lower <= tol * scale, "row {} lambda {} gap {}", r, l, to_lower); }
            if l > 0.0 { prop_assert!(l * to_upper <= tol * scale, "row {} lambda {} gap {}", r, l, to_upper); }
        }
    }
}
