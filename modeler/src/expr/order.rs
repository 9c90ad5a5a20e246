//! A structural total order on expressions that does not depend on node ids.

use std::cmp::Ordering;

use super::{Arena, ExprId, Node};

fn rank(node: &Node) -> u8 {
    match node {
        Node::Const(_) => 0,
        Node::Symbol(_) => 1,
        Node::Pow(..) => 2,
        Node::Mul(_) => 3,
        Node::Add(_) => 4,
        Node::Sqrt(_) => 5,
        Node::Sin(_) => 6,
        Node::Cos(_) => 7,
    }
}

impl Arena {
    /// A total order on expressions by their structure: node kind, then constant value,
    /// symbol name, or operands (sorted by this order and compared lexicographically).
    /// Equal ids compare equal; distinct ids never compare equal. Unlike id order it does
    /// not depend on the order in which nodes were created, so choices made with it (which
    /// sign of an angle is the normalized one, the order of printed terms) are the same in
    /// every arena.
    pub fn structural_cmp(&self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (na, nb) = (self.node(a), self.node(b));
        match rank(na).cmp(&rank(nb)) {
            Ordering::Equal => {}
            o => return o,
        }
        match (na, nb) {
            (Node::Const(x), Node::Const(y)) => x.cmp(y),
            (Node::Symbol(x), Node::Symbol(y)) => self.symbol_name(*x).cmp(self.symbol_name(*y)),
            (Node::Pow(b1, e1), Node::Pow(b2, e2)) => {
                self.structural_cmp(*b1, *b2).then(e1.cmp(e2))
            }
            (Node::Add(x), Node::Add(y)) | (Node::Mul(x), Node::Mul(y)) => {
                // Operands are stored in id order; compare them in structural order so the
                // result does not depend on ids.
                let sorted = |ops: &[ExprId]| {
                    let mut v = ops.to_vec();
                    v.sort_by(|&p, &q| self.structural_cmp(p, q));
                    v
                };
                let (x, y) = (sorted(x), sorted(y));
                for (&p, &q) in x.iter().zip(y.iter()) {
                    match self.structural_cmp(p, q) {
                        Ordering::Equal => {}
                        o => return o,
                    }
                }
                x.len().cmp(&y.len())
            }
            (Node::Sin(x), Node::Sin(y))
            | (Node::Cos(x), Node::Cos(y))
            | (Node::Sqrt(x), Node::Sqrt(y)) => self.structural_cmp(*x, *y),
            _ => unreachable!("equal ranks imply equal node kinds"),
        }
    }
}
