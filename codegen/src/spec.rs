//! What the generator emits a model module from: metadata plus expressions in one [`Graph`].
//!
//! This mirrors the modeler's `SymbolicModel` without depending on its expression arena
//! ([`crate::lower`] converts), so the generator can be tested on small hand-built inputs.
//! [`ModelSpec::validate`] checks everything the emitter relies on and reports the first
//! problem as a [`SpecError`] naming the model and item.

use crate::graph::{Graph, NodeId, Symbol};
use std::collections::{BTreeMap, BTreeSet};

/// One model parameter (SI unit, default from the model file).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// A Rust identifier (it becomes a field of `Params`), e.g. `m_B`.
    pub name: String,
    pub unit: String,
    pub default: f64,
    pub doc: String,
    /// The graph variable standing for this parameter.
    pub symbol: Symbol,
}

/// Kind of the spine joint (mirrors `generated::JointKind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpineKind {
    Prismatic,
    Revolute,
}

/// Spring formulation (mirrors `generated::SpringForm`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpineForm {
    Implicit,
    Explicit,
}

/// The elastic lockable spine (mirrors `generated::SpineInfo`).
#[derive(Debug, Clone, PartialEq)]
pub struct SpineSpec {
    pub coordinate: usize,
    pub kind: SpineKind,
    pub form: SpineForm,
    pub lock_initial: String,
    pub lock_final: String,
    pub stiffness: String,
    pub rest: String,
}

/// One argument block of a function: a name and its elements, each bound to a variable.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSpec {
    pub name: String,
    pub elements: Vec<(String, Symbol)>,
}

/// One generated function with its symbolic derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionSpec {
    /// A Rust identifier, e.g. `dynamics`.
    pub name: String,
    pub doc: String,
    /// Argument blocks; their concatenation is the function's flat argument vector.
    pub blocks: Vec<BlockSpec>,
    pub outputs: Vec<(String, NodeId)>,
    /// Structural nonzeros `(output row, argument column, value)`, in emission order.
    pub jacobian: Vec<(usize, usize, NodeId)>,
    /// One weight variable per output, free in the Hessian expressions.
    pub hessian_weights: Vec<Symbol>,
    /// Lower triangle (`row >= col`) of `sum_i w_i d2 out_i / d args2`.
    pub hessian: Vec<(usize, usize, NodeId)>,
}

impl FunctionSpec {
    /// Length of the flat argument vector.
    pub fn n_args(&self) -> usize {
        self.blocks.iter().map(|b| b.elements.len()).sum()
    }

    /// The argument variables in flat order.
    pub fn arg_symbols(&self) -> impl Iterator<Item = Symbol> + '_ {
        self.blocks
            .iter()
            .flat_map(|b| b.elements.iter().map(|(_, s)| *s))
    }
}

/// Everything one model module is generated from.
#[derive(Debug, Clone)]
pub struct ModelSpec {
    /// Model name = model file stem; becomes the module name (a Rust identifier).
    pub name: String,
    /// Model file path relative to the workspace root, e.g. `models/hybrid.toml`.
    pub source: String,
    pub doc: String,
    pub source_text: String,
    pub graph: Graph,
    pub coordinates: Vec<String>,
    /// Variables of the generalized coordinates and velocities, in coordinate order.
    pub q: Vec<Symbol>,
    pub qd: Vec<Symbol>,
    pub reduced: bool,
    pub params: Vec<ParamSpec>,
    pub points: Vec<String>,
    pub spine: Option<SpineSpec>,
    /// `n x n`, row-major rows.
    pub mass_matrix: Vec<Vec<NodeId>>,
    pub bias: Vec<NodeId>,
    pub gravity: Vec<NodeId>,
    pub functions: Vec<FunctionSpec>,
    /// Names of the graph's variables, for error messages.
    pub symbol_names: BTreeMap<Symbol, String>,
}

/// Why a [`ModelSpec`] cannot be emitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    #[error("model `{model}`: `{name}` ({what}) is not a valid Rust identifier")]
    BadIdentifier {
        model: String,
        what: &'static str,
        name: String,
    },
    #[error("model `{model}`: {what} `{name}` is defined twice")]
    Duplicate {
        model: String,
        what: &'static str,
        name: String,
    },
    #[error("model `{model}`: {what}")]
    Shape { model: String, what: String },
    #[error("model `{model}`, {item}: entry ({row}, {col}) is {problem}")]
    Pattern {
        model: String,
        item: String,
        row: usize,
        col: usize,
        problem: &'static str,
    },
    #[error("model `{model}`, {item}: node {node} is not in the graph")]
    MissingNode {
        model: String,
        item: String,
        node: u32,
    },
    #[error("model `{model}`, {item}: parameter `{name}` has a non-finite default {value}")]
    BadDefault {
        model: String,
        item: String,
        name: String,
        value: f64,
    },
}

/// Names the generated module defines itself; a function may not take them.
const RESERVED_FUNCTION_NAMES: &[&str] = &["mass_matrix", "bias", "gravity"];

/// Whether `s` is a plain (non-raw, non-keyword) Rust identifier.
pub fn is_identifier(s: &str) -> bool {
    syn::parse_str::<syn::Ident>(s).is_ok() && !s.starts_with("r#")
}

impl ModelSpec {
    /// Checks names, shapes, patterns and node references. The emitter assumes a valid spec.
    pub fn validate(&self) -> Result<(), SpecError> {
        let model = || self.name.clone();
        let ident = |what: &'static str, name: &str| {
            if is_identifier(name) {
                Ok(())
            } else {
                Err(SpecError::BadIdentifier {
                    model: model(),
                    what,
                    name: name.to_string(),
                })
            }
        };
        let shape = |what: String| SpecError::Shape {
            model: model(),
            what,
        };
        ident("model name", &self.name)?;
        let n = self.coordinates.len();
        if n == 0 {
            return Err(shape("the model has no generalized coordinates".into()));
        }
        if self.q.len() != n || self.qd.len() != n {
            return Err(shape(format!(
                "{n} coordinates but {} Q and {} Qd variables",
                self.q.len(),
                self.qd.len()
            )));
        }
        let mut seen = BTreeSet::new();
        for p in &self.params {
            ident("parameter", &p.name)?;
            if !seen.insert(p.name.as_str()) {
                return Err(SpecError::Duplicate {
                    model: model(),
                    what: "parameter",
                    name: p.name.clone(),
                });
            }
            if !p.default.is_finite() {
                return Err(SpecError::BadDefault {
                    model: model(),
                    item: "params".into(),
                    name: p.name.clone(),
                    value: p.default,
                });
            }
        }
        if self.mass_matrix.len() != n || self.mass_matrix.iter().any(|r| r.len() != n) {
            return Err(shape(format!("the mass matrix is not {n} x {n}")));
        }
        if self.bias.len() != n || self.gravity.len() != n {
            return Err(shape(format!(
                "b has {} and g has {} entries, expected {n}",
                self.bias.len(),
                self.gravity.len()
            )));
        }
        let check_node = |item: &str, id: NodeId| {
            if self.graph.contains(id) {
                Ok(())
            } else {
                Err(SpecError::MissingNode {
                    model: model(),
                    item: item.to_string(),
                    node: id.0,
                })
            }
        };
        for &id in self
            .mass_matrix
            .iter()
            .flatten()
            .chain(&self.bias)
            .chain(&self.gravity)
        {
            check_node("M, b, g", id)?;
        }
        if let Some(s) = &self.spine {
            if s.coordinate >= n {
                return Err(shape(format!(
                    "spine coordinate {} out of range (n = {n})",
                    s.coordinate
                )));
            }
        }
        let mut fnames = BTreeSet::new();
        for f in &self.functions {
            ident("function", &f.name)?;
            if RESERVED_FUNCTION_NAMES.contains(&f.name.as_str()) || !fnames.insert(&f.name) {
                return Err(SpecError::Duplicate {
                    model: model(),
                    what: "function (or a name the module defines: mass_matrix, bias, gravity)",
                    name: f.name.clone(),
                });
            }
            let item = format!("function `{}`", f.name);
            let mut bnames = BTreeSet::new();
            for b in &f.blocks {
                if !bnames.insert(b.name.as_str()) {
                    return Err(SpecError::Duplicate {
                        model: model(),
                        what: "argument block",
                        name: format!("{}.{}", f.name, b.name),
                    });
                }
            }
            let mut args = BTreeSet::new();
            if !f.arg_symbols().all(|s| args.insert(s)) {
                return Err(shape(format!(
                    "{item}: one variable appears twice among the arguments"
                )));
            }
            let n_out = f.outputs.len();
            let n_args = f.n_args();
            for (name, id) in &f.outputs {
                check_node(&format!("{item} output `{name}`"), *id)?;
            }
            if f.hessian_weights.len() != n_out {
                return Err(shape(format!(
                    "{item}: {} Hessian weights for {n_out} outputs",
                    f.hessian_weights.len()
                )));
            }
            let pattern = |what: &str,
                           entries: &[(usize, usize, NodeId)],
                           rows: usize,
                           lower: bool|
             -> Result<(), SpecError> {
                let mut seen = BTreeSet::new();
                for &(r, c, id) in entries {
                    let problem = if r >= rows || c >= n_args {
                        Some("out of range")
                    } else if lower && r < c {
                        Some("above the diagonal (the Hessian pattern is the lower triangle)")
                    } else if !seen.insert((r, c)) {
                        Some("listed twice")
                    } else {
                        None
                    };
                    if let Some(problem) = problem {
                        return Err(SpecError::Pattern {
                            model: model(),
                            item: format!("{item} {what}"),
                            row: r,
                            col: c,
                            problem,
                        });
                    }
                    check_node(&format!("{item} {what}"), id)?;
                }
                Ok(())
            };
            pattern("Jacobian", &f.jacobian, n_out, false)?;
            pattern("Hessian", &f.hessian, n_args, true)?;
        }
        Ok(())
    }
}
