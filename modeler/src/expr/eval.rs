//! Numeric evaluation: one expression at a time, or many outputs through a compiled tape.

use std::collections::HashMap;

use super::{Arena, ExprError, ExprId, Node, SymbolId};

impl Arena {
    /// The value of `id` with each symbol's value given by `value_of` (radians for angles;
    /// whatever units the symbols carry). Shared subexpressions are evaluated once.
    pub fn eval(&self, id: ExprId, value_of: &dyn Fn(SymbolId) -> f64) -> f64 {
        let order = self.topological(&[id]);
        let mut values: HashMap<ExprId, f64> = HashMap::with_capacity(order.len());
        for &n in &order {
            let v = match self.node(n) {
                Node::Const(c) => c.to_f64(),
                Node::Symbol(s) => value_of(*s),
                Node::Add(ops) => ops.iter().map(|o| values[o]).sum(),
                Node::Mul(ops) => ops.iter().map(|o| values[o]).product(),
                Node::Pow(b, e) => values[b].powi(*e),
                Node::Sin(a) => values[a].sin(),
                Node::Cos(a) => values[a].cos(),
                Node::Sqrt(a) => values[a].sqrt(),
            };
            values.insert(n, v);
        }
        values[&id]
    }

    /// The value of `id` with `values[s.index()]` as the value of symbol `s`. Errors if a
    /// symbol that `id` uses has no entry.
    pub fn eval_slice(&self, id: ExprId, values: &[f64]) -> Result<f64, ExprError> {
        self.check_bound(&[id], values.len())?;
        Ok(self.eval(id, &|s| values[s.index()]))
    }

    fn check_bound(&self, roots: &[ExprId], given: usize) -> Result<(), ExprError> {
        match self.free_symbols(roots).last() {
            Some(&s) if s.index() >= given => Err(ExprError::UnboundSymbol {
                name: self.symbol_name(s).to_owned(),
                index: s.index(),
                given,
            }),
            _ => Ok(()),
        }
    }

    /// Compile `outputs` into a [`Program`]: a straight-line tape over the nodes they
    /// share, evaluated in topological order. Use it to evaluate many outputs at many
    /// points (tests at thousands of random states).
    pub fn compile(&self, outputs: &[ExprId]) -> Program {
        let order = self.topological(outputs);
        let slot: HashMap<ExprId, u32> = order
            .iter()
            .enumerate()
            .map(|(i, &id)| (id, i as u32))
            .collect();
        let mut operands: Vec<u32> = Vec::new();
        let mut ops = Vec::with_capacity(order.len());
        let mut needed_symbols = 0usize;
        for &id in &order {
            let range = |children: &[ExprId], operands: &mut Vec<u32>| {
                let start = operands.len() as u32;
                operands.extend(children.iter().map(|c| slot[c]));
                (start, operands.len() as u32)
            };
            ops.push(match self.node(id) {
                Node::Const(c) => Op::Const(c.to_f64()),
                Node::Symbol(s) => {
                    needed_symbols = needed_symbols.max(s.index() + 1);
                    Op::Symbol(s.0)
                }
                Node::Add(children) => {
                    let (a, b) = range(children, &mut operands);
                    Op::Add(a, b)
                }
                Node::Mul(children) => {
                    let (a, b) = range(children, &mut operands);
                    Op::Mul(a, b)
                }
                Node::Pow(b, e) => Op::Pow(slot[b], *e),
                Node::Sin(a) => Op::Sin(slot[a]),
                Node::Cos(a) => Op::Cos(slot[a]),
                Node::Sqrt(a) => Op::Sqrt(slot[a]),
            });
        }
        let symbol_names = (0..needed_symbols)
            .map(|i| self.symbol_name(SymbolId(i as u32)).to_owned())
            .collect();
        Program {
            ops,
            operands,
            outputs: outputs.iter().map(|o| slot[o]).collect(),
            symbol_names,
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Op {
    Const(f64),
    Symbol(u32),
    Add(u32, u32),
    Mul(u32, u32),
    Pow(u32, i32),
    Sin(u32),
    Cos(u32),
    Sqrt(u32),
}

/// A compiled, arena-independent evaluator for a fixed list of outputs
/// (see [`Arena::compile`]).
#[derive(Debug, Clone)]
pub struct Program {
    ops: Vec<Op>,
    operands: Vec<u32>,
    outputs: Vec<u32>,
    /// Names of symbols `0..n`, where `n - 1` is the largest symbol index used.
    symbol_names: Vec<String>,
}

impl Program {
    /// Number of outputs.
    pub fn output_count(&self) -> usize {
        self.outputs.len()
    }

    /// Minimum length of the symbol-value slice (largest used symbol index + 1).
    pub fn symbols_needed(&self) -> usize {
        self.symbol_names.len()
    }

    /// Evaluate every output: `values[s.index()]` is the value of symbol `s`; `out` must
    /// have [`Program::output_count`] entries.
    pub fn eval(&self, values: &[f64], out: &mut [f64]) -> Result<(), ExprError> {
        if values.len() < self.symbol_names.len() {
            let index = values.len();
            return Err(ExprError::UnboundSymbol {
                name: self.symbol_names[index].clone(),
                index,
                given: values.len(),
            });
        }
        if out.len() != self.outputs.len() {
            return Err(ExprError::OutputLength {
                given: out.len(),
                expected: self.outputs.len(),
            });
        }
        let mut reg = vec![0.0f64; self.ops.len()];
        for (i, op) in self.ops.iter().enumerate() {
            reg[i] = match *op {
                Op::Const(c) => c,
                Op::Symbol(s) => values[s as usize],
                Op::Add(a, b) => self.operands[a as usize..b as usize]
                    .iter()
                    .map(|&k| reg[k as usize])
                    .sum(),
                Op::Mul(a, b) => self.operands[a as usize..b as usize]
                    .iter()
                    .map(|&k| reg[k as usize])
                    .product(),
                Op::Pow(b, e) => reg[b as usize].powi(e),
                Op::Sin(a) => reg[a as usize].sin(),
                Op::Cos(a) => reg[a as usize].cos(),
                Op::Sqrt(a) => reg[a as usize].sqrt(),
            };
        }
        for (o, &k) in out.iter_mut().zip(&self.outputs) {
            *o = reg[k as usize];
        }
        Ok(())
    }

    /// Convenience: evaluate into a new vector.
    pub fn eval_vec(&self, values: &[f64]) -> Result<Vec<f64>, ExprError> {
        let mut out = vec![0.0; self.outputs.len()];
        self.eval(values, &mut out)?;
        Ok(out)
    }
}
