//! The one derivative machinery used for every generated function: structural sparsity,
//! the Jacobian with respect to every argument, and the lower triangle of the Hessian of
//! the multiplier-weighted sum of the outputs. No derivative anywhere is written by hand.

use crate::expr::{Arena, ExprError, ExprId, SymbolId};

/// One argument block of a function, e.g. `Q`: its name and its elements' names and
/// symbols, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    pub name: String,
    pub elements: Vec<(String, SymbolId)>,
}

/// A function `f(args; params) -> outputs` with its symbolic derivatives.
///
/// The argument vector is the concatenation of the blocks' elements; every other symbol in
/// the outputs is a parameter (not differentiated). A symbol that is both a parameter and
/// a block element (the spring design `[k_s, l_rest]`) is an argument of this function.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SymbolicFunction {
    pub name: String,
    /// What the function computes, in which frame and units.
    pub doc: String,
    pub blocks: Vec<Block>,
    pub outputs: Vec<(String, ExprId)>,
    /// Structural nonzeros `(output row, argument column, d out_row / d arg_col)`, sorted
    /// by row, then column.
    pub jacobian: Vec<(usize, usize, ExprId)>,
    /// One weight symbol `w_i` per output.
    pub hessian_weights: Vec<SymbolId>,
    /// Structural nonzeros `(row, col, sum_i w_i d2 out_i / d arg_row d arg_col)` with
    /// `row >= col`, sorted by row, then column.
    pub hessian: Vec<(usize, usize, ExprId)>,
}

impl SymbolicFunction {
    /// The argument symbols, in order (the blocks concatenated).
    pub fn arguments(&self) -> Vec<SymbolId> {
        self.blocks
            .iter()
            .flat_map(|b| b.elements.iter().map(|e| e.1))
            .collect()
    }

    /// Build the function and all its derivatives. `outputs` are canonicalized; every
    /// derivative is canonical and structurally nonzero; `weights` must hold at least one
    /// symbol per output.
    pub fn build(
        arena: &mut Arena,
        name: &str,
        doc: &str,
        blocks: Vec<Block>,
        outputs: Vec<(String, ExprId)>,
        weights: &[SymbolId],
    ) -> Result<SymbolicFunction, ExprError> {
        assert!(
            weights.len() >= outputs.len(),
            "one Hessian weight per output"
        );
        let ids: Vec<ExprId> = outputs.iter().map(|o| o.1).collect();
        let canon = arena.canonical_many(&ids)?;
        let outputs: Vec<(String, ExprId)> = outputs
            .into_iter()
            .zip(canon)
            .map(|((n, _), c)| (n, c))
            .collect();
        let args: Vec<SymbolId> = blocks
            .iter()
            .flat_map(|b| b.elements.iter().map(|e| e.1))
            .collect();

        // Jacobian: only arguments the output depends on can give a nonzero.
        let mut positions = Vec::new();
        let mut raw = Vec::new();
        for (row, (_, out)) in outputs.iter().enumerate() {
            let free = arena.free_symbols(&[*out]);
            for (col, &a) in args.iter().enumerate() {
                if free.binary_search(&a).is_ok() {
                    positions.push((row, col));
                    raw.push(arena.diff(*out, a));
                }
            }
        }
        let values = arena.canonical_many(&raw)?;
        let jacobian: Vec<(usize, usize, ExprId)> = positions
            .into_iter()
            .zip(values)
            .filter(|(_, v)| !arena.is_zero(*v))
            .map(|((r, c), v)| (r, c, v))
            .collect();

        // Hessian of sum_i w_i f_i, lower triangle, from the Jacobian entries.
        let mut terms: std::collections::BTreeMap<(usize, usize), Vec<ExprId>> =
            std::collections::BTreeMap::new();
        for &(row, col, d) in &jacobian {
            let free = arena.free_symbols(&[d]);
            let w = arena.symbol_expr(weights[row]);
            for (k, &a) in args.iter().enumerate().take(col + 1) {
                if free.binary_search(&a).is_ok() {
                    let dd = arena.diff(d, a);
                    if !arena.is_zero(dd) {
                        let weighted = arena.mul(w, dd);
                        terms.entry((col, k)).or_default().push(weighted);
                    }
                }
            }
        }
        let (positions, sums): (Vec<(usize, usize)>, Vec<ExprId>) = terms
            .into_iter()
            .map(|(pos, ts)| (pos, arena.sum(&ts)))
            .unzip();
        let values = arena.canonical_many(&sums)?;
        let hessian = positions
            .into_iter()
            .zip(values)
            .filter(|(_, v)| !arena.is_zero(*v))
            .map(|((r, c), v)| (r, c, v))
            .collect();
        arena.check()?;
        Ok(SymbolicFunction {
            name: name.to_string(),
            doc: doc.to_string(),
            blocks,
            outputs,
            jacobian,
            hessian_weights: weights[..ids.len()].to_vec(),
            hessian,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f = [x^2 y, sin(y)] over blocks A = [x], B = [y, z], parameter c unused.
    #[test]
    fn sparsity_jacobian_and_weighted_hessian() {
        let mut a = Arena::new();
        let x = a.symbol("x");
        let y = a.symbol("y");
        let z = a.symbol("z");
        let [xs, ys, zs] = [x, y, z].map(|e| a.as_symbol(e).unwrap());
        let w0 = a.symbol("w_0");
        let w1 = a.symbol("w_1");
        let ws = [w0, w1].map(|e| a.as_symbol(e).unwrap());
        let x2 = a.square(x);
        let f0 = a.mul(x2, y);
        let f1 = a.sin(y);
        let f = SymbolicFunction::build(
            &mut a,
            "f",
            "test",
            vec![
                Block {
                    name: "A".into(),
                    elements: vec![("x".into(), xs)],
                },
                Block {
                    name: "B".into(),
                    elements: vec![("y".into(), ys), ("z".into(), zs)],
                },
            ],
            vec![("f0".into(), f0), ("f1".into(), f1)],
            &ws,
        )
        .unwrap();
        let pattern: Vec<(usize, usize)> = f.jacobian.iter().map(|e| (e.0, e.1)).collect();
        assert_eq!(pattern, [(0, 0), (0, 1), (1, 1)]);
        let two_xy = a.parse("2*x*y").unwrap();
        let two_xy = a.canonical(two_xy).unwrap();
        assert_eq!(f.jacobian[0].2, two_xy);
        // H = w0 [[2y, 2x], [2x, 0]] + w1 [[0,0],[0,-sin y]] over (x, y); z absent.
        let pattern: Vec<(usize, usize)> = f.hessian.iter().map(|e| (e.0, e.1)).collect();
        assert_eq!(pattern, [(0, 0), (1, 0), (1, 1)]);
        let h11 = a.parse("-w_1*sin(y)").unwrap();
        let h11 = a.canonical(h11).unwrap();
        assert_eq!(f.hessian[2].2, h11);
        let h00 = a.parse("2*w_0*y").unwrap();
        let h00 = a.canonical(h00).unwrap();
        assert_eq!(f.hessian[0].2, h00);
        assert_eq!(f.hessian_weights, ws);
        assert_eq!(f.arguments(), [xs, ys, zs]);
    }
}
