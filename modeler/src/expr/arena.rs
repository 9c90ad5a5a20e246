//! The hash-consed arena: nodes, ids, symbols, traversal.

use std::collections::{HashMap, HashSet};

use super::{ExprError, Rational};

/// Index of an expression node in its [`Arena`]. Two ids from the same arena are equal
/// exactly when the expressions are structurally equal (after the light simplification
/// done at construction). A node's operands always have smaller ids than the node, so
/// ascending id order is a topological order.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct ExprId(pub(crate) u32);

impl ExprId {
    /// Position of the node in the arena (`0..arena.len()`).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Index of an interned symbol. Symbols are numbered `0, 1, 2, ...` in the order they were
/// first interned, and a symbol keeps its id for the arena's lifetime. Slice-based
/// evaluators take the symbol values in this order.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct SymbolId(pub(crate) u32);

impl SymbolId {
    /// Position of the symbol in the arena's symbol table (`0..arena.symbol_count()`).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One node of the expression DAG.
///
/// Invariants kept by the arena's constructors (codegen and printers may rely on them):
/// - `Add` has at least two operands, none of them an `Add`; at most one operand is a
///   `Const`, and if present it is the first; the other operands are sorted by id and
///   pairwise distinct up to a rational factor (like terms are collected).
/// - `Mul` has at least two operands, none of them a `Mul`; at most one is a `Const`
///   (never 0 or 1), and if present it is the first; the other operands are sorted by id
///   and have pairwise distinct bases (powers of one base are merged).
/// - `Pow(base, e)` has `e` not in `{0, 1}` and a base that is not a `Const`, `Mul` or `Pow`.
/// - Subtraction is `a + (-1)*b`, division is `a * b^-1`: there are no separate nodes.
///
/// If an exact-arithmetic error was recorded ([`Arena::check`]), the node built by the
/// failing operation may break these invariants (it is kept unevaluated).
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// Exact rational constant.
    Const(Rational),
    /// A named symbol (coordinate, velocity, parameter, input, ...).
    Symbol(SymbolId),
    /// Sum of the operands.
    Add(Box<[ExprId]>),
    /// Product of the operands.
    Mul(Box<[ExprId]>),
    /// Integer power.
    Pow(ExprId, i32),
    /// Sine (radians).
    Sin(ExprId),
    /// Cosine (radians).
    Cos(ExprId),
    /// Principal (non-negative) square root.
    Sqrt(ExprId),
}

impl Node {
    /// The operands of this node, in order.
    pub fn children(&self) -> &[ExprId] {
        match self {
            Node::Const(_) | Node::Symbol(_) => &[],
            Node::Add(ops) | Node::Mul(ops) => ops,
            Node::Pow(b, _) => std::slice::from_ref(b),
            Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => std::slice::from_ref(a),
        }
    }
}

/// A flat, hash-consed store of expressions (egg style): `nodes[i]` refers only to nodes
/// with smaller indices, and each distinct node is stored once, so shared subexpressions
/// are shared ids (common-subexpression elimination falls out of construction).
///
/// Nodes are never removed or changed, so ids stay valid for the arena's lifetime; memo
/// tables for derivatives and canonical forms live in the arena too. An arena holds at
/// most `u32::MAX` nodes (beyond that, interning panics; memory runs out long before).
#[derive(Debug, Clone)]
pub struct Arena {
    nodes: Vec<Node>,
    index: HashMap<Node, ExprId>,
    symbol_names: Vec<String>,
    symbol_index: HashMap<String, SymbolId>,
    symbol_exprs: Vec<ExprId>,
    pub(crate) diff_memo: HashMap<(ExprId, SymbolId), ExprId>,
    /// Canonicalization state kept between calls (see `canonical.rs`).
    pub(crate) canon: Option<Box<super::canonical::CanonState>>,
    error: Option<ExprError>,
}

impl Default for Arena {
    fn default() -> Self {
        Arena::new()
    }
}

impl Arena {
    /// An empty arena (it pre-interns the constants 0 and 1).
    pub fn new() -> Arena {
        let mut arena = Arena {
            nodes: Vec::new(),
            index: HashMap::new(),
            symbol_names: Vec::new(),
            symbol_index: HashMap::new(),
            symbol_exprs: Vec::new(),
            diff_memo: HashMap::new(),
            canon: None,
            error: None,
        };
        arena.intern(Node::Const(Rational::ZERO));
        arena.intern(Node::Const(Rational::ONE));
        arena
    }

    /// Store `node` once; return the id of the existing copy if there is one.
    /// Callers must respect the [`Node`] invariants; the public constructors do.
    pub(crate) fn intern(&mut self, node: Node) -> ExprId {
        let next = self.nodes.len();
        match self.index.entry(node) {
            std::collections::hash_map::Entry::Occupied(o) => *o.get(),
            std::collections::hash_map::Entry::Vacant(v) => {
                let id = ExprId(u32::try_from(next).expect("arena exceeds u32::MAX nodes"));
                self.nodes.push(v.key().clone());
                v.insert(id);
                id
            }
        }
    }

    /// Record the first exact-arithmetic error (later ones are dropped).
    pub(crate) fn record(&mut self, error: ExprError) {
        if self.error.is_none() {
            self.error = Some(error);
        }
    }

    /// `Err` with the first exact-arithmetic error met while building expressions (for
    /// example a division by the constant zero in a model file), `Ok` if there was none.
    /// Call this after building from untrusted input.
    pub fn check(&self) -> Result<(), ExprError> {
        match &self.error {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    /// The node with this id.
    pub fn node(&self, id: ExprId) -> &Node {
        &self.nodes[id.index()]
    }

    /// Number of nodes stored.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: the arena holds at least the constants 0 and 1.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// All ids in ascending (topological) order.
    pub fn ids(&self) -> impl Iterator<Item = ExprId> + '_ {
        (0..self.nodes.len() as u32).map(ExprId)
    }

    /// The symbol expression for `name`, interning the name on first use. Names are
    /// stored verbatim (printers show them as given; LaTeX turns `_x` into a subscript).
    pub fn symbol(&mut self, name: &str) -> ExprId {
        if let Some(&s) = self.symbol_index.get(name) {
            return self.symbol_exprs[s.index()];
        }
        let s = SymbolId(self.symbol_names.len() as u32);
        self.symbol_names.push(name.to_owned());
        self.symbol_index.insert(name.to_owned(), s);
        let e = self.intern(Node::Symbol(s));
        self.symbol_exprs.push(e);
        e
    }

    /// Several symbols at once, e.g. the generalized coordinates.
    pub fn symbols(&mut self, names: &[&str]) -> Vec<ExprId> {
        names.iter().map(|n| self.symbol(n)).collect()
    }

    /// The id of an already interned symbol name.
    pub fn symbol_id(&self, name: &str) -> Option<SymbolId> {
        self.symbol_index.get(name).copied()
    }

    /// The symbol of a `Symbol` node, `None` for any other node.
    pub fn as_symbol(&self, id: ExprId) -> Option<SymbolId> {
        match self.node(id) {
            Node::Symbol(s) => Some(*s),
            _ => None,
        }
    }

    /// The name a symbol was interned with.
    pub fn symbol_name(&self, s: SymbolId) -> &str {
        &self.symbol_names[s.index()]
    }

    /// The expression node of a symbol.
    pub fn symbol_expr(&self, s: SymbolId) -> ExprId {
        self.symbol_exprs[s.index()]
    }

    /// Number of interned symbols (symbol ids are `0..symbol_count()`).
    pub fn symbol_count(&self) -> usize {
        self.symbol_names.len()
    }

    /// The value of a `Const` node, `None` for any other node.
    pub fn as_const(&self, id: ExprId) -> Option<Rational> {
        match self.node(id) {
            Node::Const(c) => Some(*c),
            _ => None,
        }
    }

    /// True if `id` is the constant zero.
    pub fn is_zero(&self, id: ExprId) -> bool {
        self.as_const(id).is_some_and(|c| c.is_zero())
    }

    /// Every node reachable from `roots` (roots included), in ascending id order — a
    /// topological order: each node comes after all of its operands. Codegen emits one
    /// binding per entry.
    pub fn topological(&self, roots: &[ExprId]) -> Vec<ExprId> {
        let mut seen: HashSet<ExprId> = HashSet::new();
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if seen.insert(id) {
                stack.extend(self.node(id).children().iter().copied());
            }
        }
        let mut order: Vec<ExprId> = seen.into_iter().collect();
        order.sort_unstable();
        order
    }

    /// Like [`Arena::topological`], but nodes for which `done` holds are neither returned
    /// nor looked through (for memoized passes that only visit new nodes).
    pub(crate) fn topological_pending(
        &self,
        roots: &[ExprId],
        done: impl Fn(ExprId) -> bool,
    ) -> Vec<ExprId> {
        let mut seen: HashSet<ExprId> = HashSet::new();
        let mut stack: Vec<ExprId> = roots.iter().copied().filter(|&r| !done(r)).collect();
        while let Some(id) = stack.pop() {
            if seen.insert(id) {
                stack.extend(
                    self.node(id)
                        .children()
                        .iter()
                        .copied()
                        .filter(|&c| !done(c)),
                );
            }
        }
        let mut order: Vec<ExprId> = seen.into_iter().collect();
        order.sort_unstable();
        order
    }

    /// The symbols `roots` depend on, sorted by id.
    pub fn free_symbols(&self, roots: &[ExprId]) -> Vec<SymbolId> {
        let mut syms: Vec<SymbolId> = self
            .topological(roots)
            .into_iter()
            .filter_map(|id| self.as_symbol(id))
            .collect();
        syms.sort_unstable();
        syms
    }

    /// True if `id` depends on the symbol `s`.
    pub fn depends_on(&self, id: ExprId, s: SymbolId) -> bool {
        self.topological(&[id])
            .into_iter()
            .any(|n| self.as_symbol(n) == Some(s))
    }

    /// Number of distinct nodes reachable from `roots` (a size measure for DAGs).
    pub fn dag_size(&self, roots: &[ExprId]) -> usize {
        self.topological(roots).len()
    }
}
