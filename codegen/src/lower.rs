//! From the modeler's expression arena to the generator's [`Graph`].
//!
//! The arena writes subtraction as `a + (-1) b` and division as `a b^-1` (see
//! `modeler::expr::Node`); lowering keeps sums and products as they are but turns the
//! negative powers of a product into one division, `a b^-1 c^-2 -> (a) / (b c^2)`, which is
//! what a human would write and what the emitter prints with `/`. Symbols keep their arena
//! index (`Symbol(s.index())`), so a [`crate::spec`] can bind them by `SymbolId`.

use crate::graph::{Graph, GraphError, Node, NodeId, Rational, Symbol};
use crate::spec::{BlockSpec, FunctionSpec, ModelSpec, ParamSpec, SpineForm, SpineKind, SpineSpec};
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

/// The generator's input for one modeler model: every expression of M, b, g and of all
/// functions lowered into one shared graph (so shared subexpressions stay shared), names
/// and patterns copied.
pub fn model_spec(m: &modeler::SymbolicModel) -> Result<ModelSpec, GraphError> {
    let mut l = Lowering::new(&m.arena);
    let mass_matrix = m
        .mass_matrix
        .iter()
        .map(|row| l.lower_all(row))
        .collect::<Result<Vec<_>, _>>()?;
    let bias = l.lower_all(&m.bias)?;
    let gravity = l.lower_all(&m.gravity)?;
    let mut roots: Vec<ExprId> = m.bias.iter().chain(&m.gravity).copied().collect();
    roots.extend(m.mass_matrix.iter().flatten());
    let mut functions = Vec::with_capacity(m.functions.len());
    for f in &m.functions {
        let lower_entries = |l: &mut Lowering, v: &[(usize, usize, ExprId)]| {
            v.iter()
                .map(|&(r, c, e)| Ok((r, c, l.lower(e)?)))
                .collect::<Result<Vec<_>, GraphError>>()
        };
        let outputs = f
            .outputs
            .iter()
            .map(|(n, e)| Ok((n.clone(), l.lower(*e)?)))
            .collect::<Result<Vec<_>, GraphError>>()?;
        let jacobian = lower_entries(&mut l, &f.jacobian)?;
        let hessian = lower_entries(&mut l, &f.hessian)?;
        roots.extend(f.outputs.iter().map(|o| o.1));
        roots.extend(f.jacobian.iter().map(|e| e.2));
        roots.extend(f.hessian.iter().map(|e| e.2));
        functions.push(FunctionSpec {
            name: f.name.clone(),
            doc: f.doc.clone(),
            blocks: f
                .blocks
                .iter()
                .map(|b| BlockSpec {
                    name: b.name.clone(),
                    elements: b
                        .elements
                        .iter()
                        .map(|(n, s)| (n.clone(), symbol(*s)))
                        .collect(),
                })
                .collect(),
            outputs,
            jacobian,
            hessian_weights: f.hessian_weights.iter().map(|s| symbol(*s)).collect(),
            hessian,
        });
    }
    let mut named: Vec<SymbolId> = m.arena.free_symbols(&roots);
    named.extend(&m.q);
    named.extend(&m.qd);
    named.extend(m.params.iter().map(|p| p.symbol));
    let symbol_names = named
        .into_iter()
        .map(|s| (symbol(s), m.arena.symbol_name(s).to_string()))
        .collect();
    Ok(ModelSpec {
        name: m.name.clone(),
        source: m.source.clone(),
        doc: m.doc.clone(),
        source_text: m.source_text.clone(),
        graph: l.finish(),
        coordinates: m.coordinates.clone(),
        q: m.q.iter().map(|s| symbol(*s)).collect(),
        qd: m.qd.iter().map(|s| symbol(*s)).collect(),
        reduced: m.reduced,
        params: m
            .params
            .iter()
            .map(|p| ParamSpec {
                name: p.name.clone(),
                unit: p.unit.clone(),
                default: p.default,
                doc: p.doc.clone(),
                symbol: symbol(p.symbol),
            })
            .collect(),
        points: m.points.clone(),
        spine: m.spine.as_ref().map(|s| SpineSpec {
            coordinate: s.coordinate,
            kind: match s.kind {
                modeler::SpineKind::Prismatic => SpineKind::Prismatic,
                modeler::SpineKind::Revolute => SpineKind::Revolute,
            },
            form: match s.form {
                modeler::description::SpringForm::Implicit => SpineForm::Implicit,
                modeler::description::SpringForm::Explicit => SpineForm::Explicit,
            },
            lock_initial: s.lock_initial.clone(),
            lock_final: s.lock_final.clone(),
            stiffness: s.stiffness.clone(),
            rest: s.rest.clone(),
        }),
        mass_matrix,
        bias,
        gravity,
        functions,
        symbol_names,
    })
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
