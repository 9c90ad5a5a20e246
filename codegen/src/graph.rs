//! The generator's input expressions: a small hash-consed graph of scalar operations.
//!
//! The code generator knows Rust syntax, not mechanics. Its input is this flat graph (egg
//! style: a `Vec` of nodes, each referring only to earlier nodes), so that
//! - node order is a topological order (children before parents), which the emitter walks
//!   without recursion;
//! - identical nodes share one [`NodeId`], so a subexpression used twice is one node and
//!   common-subexpression elimination reduces to counting uses.
//!
//! [`crate::lower`] fills a graph from the modeler's expression arena; tests and small
//! hand-written inputs build one directly.

use std::collections::HashMap;

/// Index of a node in a [`Graph`]. Nodes only refer to smaller ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

/// A free variable of the graph (an argument, parameter or Hessian weight once bound by a
/// function). Its meaning comes from the [`crate::spec`] that uses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Symbol(pub u32);

/// An exact rational constant `num / den`, `den > 0`, in lowest terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rational {
    num: i128,
    den: i128,
}

impl Rational {
    /// `num / den` reduced to lowest terms; `None` if `den == 0` or the value does not fit
    /// (`i128::MIN` cannot be negated).
    pub fn new(num: i128, den: i128) -> Option<Self> {
        if den == 0 || num == i128::MIN || den == i128::MIN {
            return None;
        }
        let g = gcd(num.unsigned_abs(), den.unsigned_abs()) as i128;
        let g = if g == 0 { 1 } else { g };
        let sign = if den < 0 { -1 } else { 1 };
        Some(Rational {
            num: sign * num / g,
            den: sign * den / g,
        })
    }

    /// The integer `n`.
    pub fn integer(n: i128) -> Self {
        Rational { num: n, den: 1 }
    }

    pub fn numerator(&self) -> i128 {
        self.num
    }

    pub fn denominator(&self) -> i128 {
        self.den
    }

    pub fn is_negative(&self) -> bool {
        self.num < 0
    }

    /// The nearest `f64` when numerator and denominator are exactly representable
    /// (|n|, d < 2^53): IEEE division is correctly rounded. Larger values are rounded twice.
    pub fn to_f64(&self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// `-self` (always representable since `num != i128::MIN`).
    pub fn neg(&self) -> Self {
        Rational {
            num: -self.num,
            den: self.den,
        }
    }
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

/// One scalar operation. Operands are earlier nodes of the same graph.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Node {
    /// An exact rational constant.
    Const(Rational),
    /// A free variable.
    Symbol(Symbol),
    /// Sum of two or more terms, in the given order.
    Add(Vec<NodeId>),
    /// Product of two or more factors, in the given order.
    Mul(Vec<NodeId>),
    Neg(NodeId),
    /// `numerator / denominator`.
    Div(NodeId, NodeId),
    /// Integer power.
    Powi(NodeId, i32),
    Sin(NodeId),
    Cos(NodeId),
    Sqrt(NodeId),
}

impl Node {
    /// Calls `f` on every operand, in order (none for constants and symbols).
    pub fn for_each_child(&self, mut f: impl FnMut(NodeId)) {
        match self {
            Node::Const(_) | Node::Symbol(_) => {}
            Node::Add(v) | Node::Mul(v) => v.iter().copied().for_each(f),
            Node::Neg(a) | Node::Powi(a, _) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => f(*a),
            Node::Div(a, b) => {
                f(*a);
                f(*b);
            }
        }
    }
}

/// Errors while building a graph.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GraphError {
    #[error("node {operand} used by node {node} does not exist yet (operands must come first)")]
    ForwardReference { node: u32, operand: u32 },
    #[error("node {node}: {kind} needs at least two operands")]
    TooFewOperands { node: u32, kind: &'static str },
    #[error("graph has more than u32::MAX nodes")]
    TooLarge,
}

/// A hash-consed, topologically ordered expression graph.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, NodeId>,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `node` (or returns the id of the identical node already present). Operands must
    /// already exist, so ids stay topologically ordered.
    pub fn add(&mut self, node: Node) -> Result<NodeId, GraphError> {
        if let Some(&id) = self.index.get(&node) {
            return Ok(id);
        }
        let next = u32::try_from(self.nodes.len()).map_err(|_| GraphError::TooLarge)?;
        let mut bad = None;
        node.for_each_child(|c| {
            if c.0 >= next && bad.is_none() {
                bad = Some(c.0);
            }
        });
        if let Some(operand) = bad {
            return Err(GraphError::ForwardReference {
                node: next,
                operand,
            });
        }
        match &node {
            Node::Add(v) if v.len() < 2 => {
                return Err(GraphError::TooFewOperands {
                    node: next,
                    kind: "Add",
                })
            }
            Node::Mul(v) if v.len() < 2 => {
                return Err(GraphError::TooFewOperands {
                    node: next,
                    kind: "Mul",
                })
            }
            _ => {}
        }
        let id = NodeId(next);
        self.index.insert(node.clone(), id);
        self.nodes.push(node);
        Ok(id)
    }

    /// The node with this id. Panics on an id from another graph that is out of range.
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.0 as usize]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Whether `id` names a node of this graph.
    pub fn contains(&self, id: NodeId) -> bool {
        (id.0 as usize) < self.nodes.len()
    }

    // Convenience constructors (no simplification: the graph stores what it is given).

    pub fn constant(&mut self, value: Rational) -> NodeId {
        self.add(Node::Const(value))
            .expect("a constant has no operands")
    }

    pub fn integer(&mut self, n: i128) -> NodeId {
        self.constant(Rational::integer(n))
    }

    pub fn symbol(&mut self, s: Symbol) -> NodeId {
        self.add(Node::Symbol(s)).expect("a symbol has no operands")
    }

    /// Evaluates `id` with `value(symbol)` for the free variables (reference semantics of
    /// the emitted code, used by tests).
    pub fn eval(&self, id: NodeId, value: &dyn Fn(Symbol) -> f64) -> f64 {
        let mut vals = vec![0.0f64; id.0 as usize + 1];
        for (i, node) in self.nodes[..=id.0 as usize].iter().enumerate() {
            let v = |n: &NodeId| vals[n.0 as usize];
            vals[i] = match node {
                Node::Const(r) => r.to_f64(),
                Node::Symbol(s) => value(*s),
                Node::Add(t) => t.iter().map(v).sum(),
                Node::Mul(t) => t.iter().map(v).product(),
                Node::Neg(a) => -v(a),
                Node::Div(a, b) => v(a) / v(b),
                Node::Powi(a, n) => v(a).powi(*n),
                Node::Sin(a) => v(a).sin(),
                Node::Cos(a) => v(a).cos(),
                Node::Sqrt(a) => v(a).sqrt(),
            };
        }
        vals[id.0 as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_nodes_share_an_id() {
        let mut g = Graph::new();
        let x = g.symbol(Symbol(0));
        let y = g.symbol(Symbol(1));
        let a = g.add(Node::Mul(vec![x, y])).unwrap();
        let b = g.add(Node::Mul(vec![x, y])).unwrap();
        assert_eq!(a, b);
        assert_eq!(g.len(), 3);
        let c = g.add(Node::Mul(vec![y, x])).unwrap();
        assert_ne!(
            a, c,
            "the graph keeps operand order; canonical order is the modeler's job"
        );
    }

    #[test]
    fn forward_references_and_short_sums_are_rejected() {
        let mut g = Graph::new();
        let x = g.symbol(Symbol(0));
        assert_eq!(
            g.add(Node::Sin(NodeId(5))),
            Err(GraphError::ForwardReference {
                node: 1,
                operand: 5
            })
        );
        assert!(matches!(
            g.add(Node::Add(vec![x])),
            Err(GraphError::TooFewOperands { .. })
        ));
        assert!(matches!(
            g.add(Node::Div(x, NodeId(1))),
            Err(GraphError::ForwardReference { .. })
        ));
    }

    #[test]
    fn rationals_are_reduced_with_positive_denominators() {
        let r = Rational::new(6, -4).unwrap();
        assert_eq!((r.numerator(), r.denominator()), (-3, 2));
        assert_eq!(Rational::new(1, 0), None);
        assert_eq!(Rational::new(0, 7).unwrap(), Rational::integer(0));
        assert_eq!(Rational::new(1, 3).unwrap().to_f64(), 1.0 / 3.0);
    }

    #[test]
    fn eval_follows_the_node_semantics() {
        let mut g = Graph::new();
        let x = g.symbol(Symbol(0));
        let two = g.integer(2);
        let s = g.add(Node::Sin(x)).unwrap();
        let p = g.add(Node::Powi(s, 2)).unwrap();
        let d = g.add(Node::Div(p, two)).unwrap();
        let v = g.eval(d, &|_| 0.3);
        assert!((v - 0.3f64.sin().powi(2) / 2.0).abs() < 1e-15);
    }
}
