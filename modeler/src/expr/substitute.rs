//! Substitution of expressions for symbols.

use std::collections::HashMap;

use super::{Arena, ExprId, Node, SymbolId};

impl Arena {
    /// `id` with every symbol `s` in `map` replaced by `map[s]` (simultaneously, not
    /// repeatedly: symbols inside the replacements are left alone). The result is rebuilt
    /// through the simplifying constructors, so e.g. substituting `m_1 -> 0` drops terms.
    pub fn substitute(&mut self, id: ExprId, map: &HashMap<SymbolId, ExprId>) -> ExprId {
        self.substitute_many(&[id], map)[0]
    }

    /// [`Arena::substitute`] for several roots at once (shared nodes are rebuilt once).
    pub fn substitute_many(
        &mut self,
        roots: &[ExprId],
        map: &HashMap<SymbolId, ExprId>,
    ) -> Vec<ExprId> {
        let mut done: HashMap<ExprId, ExprId> = HashMap::new();
        for n in self.topological(roots) {
            let r = |c: &ExprId| done[c];
            let new = match self.node(n).clone() {
                Node::Const(_) => n,
                Node::Symbol(s) => map.get(&s).copied().unwrap_or(n),
                Node::Add(ops) => {
                    let ops: Vec<ExprId> = ops.iter().map(r).collect();
                    self.sum(&ops)
                }
                Node::Mul(ops) => {
                    let ops: Vec<ExprId> = ops.iter().map(r).collect();
                    self.product(&ops)
                }
                Node::Pow(b, e) => {
                    let b = done[&b];
                    self.pow(b, e)
                }
                Node::Sin(a) => {
                    let a = done[&a];
                    self.sin(a)
                }
                Node::Cos(a) => {
                    let a = done[&a];
                    self.cos(a)
                }
                Node::Sqrt(a) => {
                    let a = done[&a];
                    self.sqrt(a)
                }
            };
            done.insert(n, new);
        }
        roots.iter().map(|r| done[r]).collect()
    }
}
