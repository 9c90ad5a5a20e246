//! From the modeler's expression arena to the generator's [`Graph`].
//!
//! The arena writes subtraction as `a + (-1) b` and division as `a b^-1` (see
//! `modeler::expr::Node`); lowering keeps sums and products as they are but turns the
//! negative powers of a product into one division, `a b^-1 c^-2 -> (a) / (b c^2)`, which is
//! what a human would write and what the emitter prints with `/`. Symbols keep their arena
//! index (`Symbol(s.index())`), so a [`crate::spec`] can bind them by `SymbolId`.

use crate::graph::{Graph, GraphError, Node, NodeId, Rational, Symbol};
use modeler::expr::{Arena, ExprId, Node as ENode, SymbolId};

/// Converts arena expressions into one shared [`Graph`], memoizing per `ExprId`, so that
/// expressions shared between M, b, g and all functions stay shared.
pub struct Lowering<'a> {
    arena: &'a Arena,
    graph: Graph,
    map: Vec<Option<NodeId>>,
}

/// The graph variable of an arena symbol.
pub fn symbol(s: SymbolId) -> Symbol {
    Symbol(s.index() as u32)
}

impl<'a> Lowering<'a> {
    pub fn new(arena: &'a Arena) -> Self {
        Lowering {
            arena,
            graph: Graph::new(),
            map: vec![None; arena.len()],
        }
    }

    /// The node computing `id`.
    pub fn lower(&mut self, id: ExprId) -> Result<NodeId, GraphError> {
        if let Some(n) = self.map[id.index()] {
            return Ok(n);
        }
        for e in self.arena.topological(&[id]) {
            if self.map[e.index()].is_some() {
                continue;
            }
            let n = self.lower_node(e)?;
            self.map[e.index()] = Some(n);
        }
        Ok(self.map[id.index()].expect("the root is in its own topological order"))
    }

    /// Lowers a list of expressions.
    pub fn lower_all(&mut self, ids: &[ExprId]) -> Result<Vec<NodeId>, GraphError> {
        ids.iter().map(|&i| self.lower(i)).collect()
    }

    /// The finished graph.
    pub fn finish(self) -> Graph {
        self.graph
    }

    fn get(&self, e: ExprId) -> NodeId {
        self.map[e.index()].expect("operands are lowered first (topological order)")
    }

    fn lower_node(&mut self, e: ExprId) -> Result<NodeId, GraphError> {
        let node = match self.arena.node(e) {
            ENode::Const(r) => Node::Const(
                Rational::new(r.numer(), r.denom()).expect("the arena's rationals are normalized"),
            ),
            ENode::Symbol(s) => Node::Symbol(symbol(*s)),
            ENode::Add(ops) => Node::Add(ops.iter().map(|o| self.get(*o)).collect()),
            ENode::Mul(ops) => {
                let mut num = Vec::new();
                let mut den = Vec::new();
                for o in ops.iter() {
                    match self.arena.node(*o) {
                        ENode::Pow(b, k) if *k < 0 => {
                            let b = self.get(*b);
                            den.push(if *k == -1 {
                                b
                            } else {
                                self.graph.add(Node::Powi(b, -*k))?
                            });
                        }
                        _ => num.push(self.get(*o)),
                    }
                }
                if den.is_empty() {
                    Node::Mul(num)
                } else {
                    let n = self.product(num)?;
                    let d = self.product(den)?;
                    Node::Div(n, d)
                }
            }
            ENode::Pow(b, k) => Node::Powi(self.get(*b), *k),
            ENode::Sin(a) => Node::Sin(self.get(*a)),
            ENode::Cos(a) => Node::Cos(self.get(*a)),
            ENode::Sqrt(a) => Node::Sqrt(self.get(*a)),
        };
        self.graph.add(node)
    }

    fn product(&mut self, mut factors: Vec<NodeId>) -> Result<NodeId, GraphError> {
        match factors.len() {
            0 => Ok(self.graph.integer(1)),
            1 => Ok(factors.pop().expect("one factor")),
            _ => self.graph.add(Node::Mul(factors)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowered_expressions_evaluate_like_the_arena() {
        let mut a = Arena::new();
        let x = a.symbol("x");
        let y = a.symbol("y");
        let sx = a.sin(x);
        let cy = a.cos(y);
        let q = a.div(sx, cy);
        let p = a.pow(y, 3);
        let d = a.sub(q, p);
        let r = a.sqrt(x);
        let e = a.mul(d, r);
        let mut l = Lowering::new(&a);
        let n = l.lower(e).unwrap();
        let g = l.finish();
        let xs = a.as_symbol(x).unwrap();
        let vals = |s: Symbol| if s == symbol(xs) { 0.7 } else { -0.4 };
        let want = a.eval(e, &|s| if s == xs { 0.7 } else { -0.4 });
        assert!((g.eval(n, &vals) - want).abs() < 1e-14);
        // The quotient became a division, not a reciprocal power.
        let has_div = (0..g.len()).any(|i| matches!(g.node(NodeId(i as u32)), Node::Div(..)));
        assert!(has_div);
    }
}
