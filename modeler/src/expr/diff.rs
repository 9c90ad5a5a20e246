//! Exact symbolic differentiation, memoized per `(expression, symbol)` in the arena.

use super::{Arena, ExprId, Node, Rational, SymbolId};

impl Arena {
    /// `d id / d s`, exact. Results are memoized in the arena, so differentiating many
    /// entries that share subexpressions costs each shared node once.
    pub fn diff(&mut self, id: ExprId, s: SymbolId) -> ExprId {
        if let Some(&d) = self.diff_memo.get(&(id, s)) {
            return d;
        }
        let memo = &self.diff_memo;
        let pending = self.topological_pending(&[id], |n| memo.contains_key(&(n, s)));
        for n in pending {
            let d = self.diff_node(n, s);
            self.diff_memo.insert((n, s), d);
        }
        self.diff_memo[&(id, s)]
    }

    /// Derivative of one node, given the memoized derivatives of its operands.
    fn diff_node(&mut self, n: ExprId, s: SymbolId) -> ExprId {
        let d = |arena: &Arena, c: ExprId| arena.diff_memo[&(c, s)];
        match self.node(n).clone() {
            Node::Const(_) => self.zero(),
            Node::Symbol(t) => {
                if t == s {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(ops) => {
                let terms: Vec<ExprId> = ops.iter().map(|&o| d(self, o)).collect();
                self.sum(&terms)
            }
            Node::Mul(ops) => {
                let mut terms = Vec::new();
                for i in 0..ops.len() {
                    let di = d(self, ops[i]);
                    if self.is_zero(di) {
                        continue;
                    }
                    let mut factors: Vec<ExprId> = ops.to_vec();
                    factors[i] = di;
                    terms.push(self.product(&factors));
                }
                self.sum(&terms)
            }
            Node::Pow(b, e) => {
                let db = d(self, b);
                if self.is_zero(db) {
                    return self.zero();
                }
                let k = self.int(e as i64);
                // e - 1 cannot overflow for the stored exponents unless e == i32::MIN.
                let p = match e.checked_sub(1) {
                    Some(e1) => self.pow(b, e1),
                    None => {
                        let inv = self.pow(b, -1);
                        let pe = self.pow(b, e);
                        self.mul(pe, inv)
                    }
                };
                self.product(&[k, p, db])
            }
            Node::Sin(a) => {
                let da = d(self, a);
                if self.is_zero(da) {
                    return self.zero();
                }
                let c = self.cos(a);
                self.mul(c, da)
            }
            Node::Cos(a) => {
                let da = d(self, a);
                if self.is_zero(da) {
                    return self.zero();
                }
                let sn = self.sin(a);
                let m = self.int(-1);
                self.product(&[m, sn, da])
            }
            Node::Sqrt(a) => {
                let da = d(self, a);
                if self.is_zero(da) {
                    return self.zero();
                }
                let half = self.constant(Rational::new(1, 2).expect("1/2 is a valid rational"));
                let r = self.sqrt(a);
                let inv = self.pow(r, -1);
                self.product(&[half, da, inv])
            }
        }
    }

    /// `[d f / d s for s in wrt]`.
    pub fn gradient(&mut self, f: ExprId, wrt: &[SymbolId]) -> Vec<ExprId> {
        wrt.iter().map(|&s| self.diff(f, s)).collect()
    }

    /// Row-major Jacobian: `result[i][j] = d fs[i] / d wrt[j]`.
    pub fn jacobian(&mut self, fs: &[ExprId], wrt: &[SymbolId]) -> Vec<Vec<ExprId>> {
        fs.iter().map(|&f| self.gradient(f, wrt)).collect()
    }

    /// Hessian: `result[i][j] = d2 f / d wrt[i] d wrt[j]` (symmetric; both triangles are
    /// filled, and by hash-consing mixed partials usually share ids).
    pub fn hessian(&mut self, f: ExprId, wrt: &[SymbolId]) -> Vec<Vec<ExprId>> {
        let g = self.gradient(f, wrt);
        self.jacobian(&g, wrt)
    }
}
