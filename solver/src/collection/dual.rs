//! Forward-mode automatic differentiation to second order, for small dense test problems:
//! every [`Dual`] carries a value, a gradient and (optionally) a lower-triangular Hessian with
//! respect to the problem's variables. The derivatives are exact up to rounding.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value with its first and (when `order == 2`) second derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Dual {
    /// The value.
    pub v: f64,
    /// Gradient (empty for a constant).
    pub g: Vec<f64>,
    /// Lower triangle of the Hessian, row-major `(i, j), j <= i` (empty unless second order).
    pub h: Vec<f64>,
}

impl Dual {
    /// A constant.
    pub fn constant(v: f64) -> Dual {
        Dual {
            v,
            g: Vec::new(),
            h: Vec::new(),
        }
    }

    /// The variables `x` as independent duals of the given order (0, 1 or 2).
    pub fn variables(x: &[f64], order: u8) -> Vec<Dual> {
        let n = x.len();
        (0..n)
            .map(|i| {
                if order == 0 {
                    return Dual::constant(x[i]);
                }
                let mut g = vec![0.0; n];
                g[i] = 1.0;
                let h = if order >= 2 {
                    vec![0.0; n * (n + 1) / 2]
                } else {
                    Vec::new()
                };
                Dual { v: x[i], g, h }
            })
            .collect()
    }

    /// `φ(self)` given `φ(v)`, `φ'(v)`, `φ''(v)`.
    fn chain(&self, f: f64, d1: f64, d2: f64) -> Dual {
        let g: Vec<f64> = self.g.iter().map(|a| d1 * a).collect();
        let mut h: Vec<f64> = self.h.iter().map(|a| d1 * a).collect();
        if !h.is_empty() {
            let n = self.g.len();
            let mut k = 0;
            for i in 0..n {
                for j in 0..=i {
                    h[k] += d2 * self.g[i] * self.g[j];
                    k += 1;
                }
            }
        }
        Dual { v: f, g, h }
    }

    pub fn powi(&self, p: i32) -> Dual {
        let v = self.v;
        let d1 = if p == 0 {
            0.0
        } else {
            p as f64 * v.powi(p - 1)
        };
        let d2 = if p == 0 || p == 1 {
            0.0
        } else {
            (p * (p - 1)) as f64 * v.powi(p - 2)
        };
        self.chain(v.powi(p), d1, d2)
    }
    pub fn sqrt(&self) -> Dual {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }
    pub fn exp(&self) -> Dual {
        let e = self.v.exp();
        self.chain(e, e, e)
    }
    pub fn ln(&self) -> Dual {
        let v = self.v;
        self.chain(v.ln(), 1.0 / v, -1.0 / (v * v))
    }
    pub fn sin(&self) -> Dual {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    pub fn cos(&self) -> Dual {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    pub fn recip(&self) -> Dual {
        let v = self.v;
        self.chain(1.0 / v, -1.0 / (v * v), 2.0 / (v * v * v))
    }
}

fn zip_add(a: &[f64], b: &[f64], sa: f64, sb: f64) -> Vec<f64> {
    match (a.is_empty(), b.is_empty()) {
        (true, true) => Vec::new(),
        (false, true) => a.iter().map(|x| sa * x).collect(),
        (true, false) => b.iter().map(|x| sb * x).collect(),
        (false, false) => a.iter().zip(b).map(|(x, y)| sa * x + sb * y).collect(),
    }
}

impl Add for &Dual {
    type Output = Dual;
    fn add(self, o: &Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            g: zip_add(&self.g, &o.g, 1.0, 1.0),
            h: zip_add(&self.h, &o.h, 1.0, 1.0),
        }
    }
}
impl Sub for &Dual {
    type Output = Dual;
    fn sub(self, o: &Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            g: zip_add(&self.g, &o.g, 1.0, -1.0),
            h: zip_add(&self.h, &o.h, 1.0, -1.0),
        }
    }
}
impl Mul for &Dual {
    type Output = Dual;
    fn mul(self, o: &Dual) -> Dual {
        let g = zip_add(&self.g, &o.g, o.v, self.v);
        let mut h = zip_add(&self.h, &o.h, o.v, self.v);
        if !h.is_empty() && !self.g.is_empty() && !o.g.is_empty() {
            let n = self.g.len();
            let mut k = 0;
            for i in 0..n {
                for j in 0..=i {
                    h[k] += self.g[i] * o.g[j] + o.g[i] * self.g[j];
                    k += 1;
                }
            }
        }
        Dual {
            v: self.v * o.v,
            g,
            h,
        }
    }
}
impl Div for &Dual {
    type Output = Dual;
    fn div(self, o: &Dual) -> Dual {
        self * &o.recip()
    }
}
impl Neg for &Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        self.chain(-self.v, -1.0, 0.0)
    }
}

macro_rules! forward_ops {
    ($($tr:ident $m:ident),*) => {$(
        impl $tr<Dual> for Dual { type Output = Dual; fn $m(self, o: Dual) -> Dual { (&self).$m(&o) } }
        impl $tr<&Dual> for Dual { type Output = Dual; fn $m(self, o: &Dual) -> Dual { (&self).$m(o) } }
        impl $tr<Dual> for &Dual { type Output = Dual; fn $m(self, o: Dual) -> Dual { self.$m(&o) } }
        impl $tr<f64> for Dual { type Output = Dual; fn $m(self, o: f64) -> Dual { (&self).$m(&Dual::constant(o)) } }
        impl $tr<f64> for &Dual { type Output = Dual; fn $m(self, o: f64) -> Dual { self.$m(&Dual::constant(o)) } }
        impl $tr<Dual> for f64 { type Output = Dual; fn $m(self, o: Dual) -> Dual { (&Dual::constant(self)).$m(&o) } }
        impl $tr<&Dual> for f64 { type Output = Dual; fn $m(self, o: &Dual) -> Dual { (&Dual::constant(self)).$m(o) } }
    )*};
}
forward_ops!(Add add, Sub sub, Mul mul, Div div);

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        -&self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_rule_and_chain_rule() {
        let x = Dual::variables(&[2.0, 3.0], 2);
        // f = x0^2 x1 + sin(x1)
        let f = &x[0].powi(2) * &x[1] + x[1].sin();
        assert!((f.v - (12.0 + 3f64.sin())).abs() < 1e-15);
        assert!((f.g[0] - 12.0).abs() < 1e-15);
        assert!((f.g[1] - (4.0 + 3f64.cos())).abs() < 1e-15);
        // Hessian lower: (0,0) = 2 x1 = 6, (1,0) = 2 x0 = 4, (1,1) = -sin(x1)
        assert!((f.h[0] - 6.0).abs() < 1e-15);
        assert!((f.h[1] - 4.0).abs() < 1e-15);
        assert!((f.h[2] + 3f64.sin()).abs() < 1e-15);
    }
}
