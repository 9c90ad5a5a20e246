//! A discretized optimal control problem of any size: a damped-free pendulum brought from
//! rest at θ = 1 rad to the origin with bounded torque, implicit-Euler transcription.
//!
//! Stage `k = 0..=N` holds `(θ_k, ω_k, u_k)` at indices `3k, 3k+1, 3k+2` (a stage-wise,
//! banded layout). Objective `Σ h (θ_k² + 0.1 ω_k² + u_k²)`; constraints per step
//! `θ_{k+1} − θ_k − h ω_{k+1} = 0` and `ω_{k+1} − ω_k + h sin θ_{k+1} − h u_k = 0`; bounds
//! `|u| <= 0.2`, `ω >= −1`; the initial state is fixed through `x_L == x_U`.

use crate::{EvalResult, Problem};

/// The pendulum problem with `steps` time steps over a horizon of `horizon` seconds.
#[derive(Debug, Clone)]
pub struct Pendulum {
    pub steps: usize,
    pub horizon: f64,
}

impl Pendulum {
    /// `steps` steps over 10 s.
    pub fn new(steps: usize) -> Pendulum {
        Pendulum {
            steps,
            horizon: 10.0,
        }
    }
    fn h(&self) -> f64 {
        self.horizon / self.steps as f64
    }
}

impl Problem for Pendulum {
    fn num_variables(&self) -> usize {
        3 * (self.steps + 1)
    }
    fn num_constraints(&self) -> usize {
        2 * self.steps
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for k in 0..=self.steps {
            lower[3 * k] = f64::NEG_INFINITY;
            upper[3 * k] = f64::INFINITY;
            lower[3 * k + 1] = -1.0;
            upper[3 * k + 1] = f64::INFINITY;
            lower[3 * k + 2] = -0.2;
            upper[3 * k + 2] = 0.2;
        }
        lower[0] = 1.0;
        upper[0] = 1.0;
        lower[1] = 0.0;
        upper[1] = 0.0;
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.iter_mut().for_each(|v| *v = 0.0);
        upper.iter_mut().for_each(|v| *v = 0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        for k in 0..=self.steps {
            let t = k as f64 / self.steps as f64;
            x[3 * k] = 1.0 - t;
            x[3 * k + 1] = 0.0;
            x[3 * k + 2] = 0.0;
        }
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        let h = self.h();
        Ok((0..=self.steps)
            .map(|k| h * (x[3 * k].powi(2) + 0.1 * x[3 * k + 1].powi(2) + x[3 * k + 2].powi(2)))
            .sum())
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
        let h = self.h();
        for k in 0..=self.steps {
            g[3 * k] = 2.0 * h * x[3 * k];
            g[3 * k + 1] = 0.2 * h * x[3 * k + 1];
            g[3 * k + 2] = 2.0 * h * x[3 * k + 2];
        }
        Ok(())
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        let h = self.h();
        for k in 0..self.steps {
            let (th, om, u) = (x[3 * k], x[3 * k + 1], x[3 * k + 2]);
            let (th1, om1) = (x[3 * k + 3], x[3 * k + 4]);
            c[2 * k] = th1 - th - h * om1;
            c[2 * k + 1] = om1 - om + h * th1.sin() - h * u;
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut s = Vec::with_capacity(7 * self.steps);
        for k in 0..self.steps {
            let (r0, r1) = (2 * k, 2 * k + 1);
            s.extend([(r0, 3 * k + 3), (r0, 3 * k), (r0, 3 * k + 4)]);
            s.extend([
                (r1, 3 * k + 4),
                (r1, 3 * k + 1),
                (r1, 3 * k + 3),
                (r1, 3 * k + 2),
            ]);
        }
        s
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> EvalResult {
        let h = self.h();
        for k in 0..self.steps {
            let th1 = x[3 * k + 3];
            v[7 * k..7 * k + 7].copy_from_slice(&[1.0, -1.0, -h, 1.0, -1.0, h * th1.cos(), -h]);
        }
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        (0..3 * (self.steps + 1)).map(|i| (i, i)).collect()
    }
    fn hessian_values(&self, x: &[f64], sigma: f64, lambda: &[f64], v: &mut [f64]) -> EvalResult {
        let h = self.h();
        for k in 0..=self.steps {
            v[3 * k] = sigma * 2.0 * h;
            v[3 * k + 1] = sigma * 0.2 * h;
            v[3 * k + 2] = sigma * 2.0 * h;
            if k > 0 {
                v[3 * k] -= lambda[2 * (k - 1) + 1] * h * x[3 * k].sin();
            }
        }
        Ok(())
    }
}
