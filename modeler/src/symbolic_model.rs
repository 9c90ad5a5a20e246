//! A loaded model: its Euler–Lagrange terms and the set of functions, with symbolic
//! derivatives, that the code generator turns into Rust (the contract with `codegen` and,
//! through `generated::ModelInfo`, with the application).
//!
//! # Function set
//! Argument blocks use the standard names of `generated::model::blocks`: `Q`, `Qd`, `Qdd`
//! (elements `<c>`, `<c>_dot`, `<c>_ddot`), `q` (driven angles), `F` (contact forces
//! `[F_fx, F_fz, F_hx, F_hz]`), `F_s` (explicit spine force), `spring` (`[stiffness, rest]`,
//! the same symbols as the parameters of those names: inside a function taking the block
//! they are arguments), and `tau` (actuator torques, full models). Empty blocks are left out.
//!
//! Reduced models (`driven` non-empty):
//! - `dynamics`: `M Qdd + b + g - J_c^T F - S F_s` (blocks `Q, Qd, Qdd, q, F` + `F_s` in the
//!   explicit form, + `spring` in the implicit one), one output per coordinate;
//! - `points`: world `x, z` of every point (blocks `Q, q`);
//! - `joint_torques`: `tau = -J_{c,q}^T F` per actuator (blocks `Q, q, F`);
//! - `torso`, `energy`, and `spring_force` for spine models (below).
//!
//! Full models:
//! - `dynamics`: `M Qdd + b + g - S^T tau - J_c^T F - S F_s` (blocks `Q, Qd, Qdd, tau, F`
//!   + `F_s` / `spring`);
//! - `points` (blocks `Q`), `contact_jacobian` (`J_c` row-major, rows `<point>_x`,
//!   `<point>_z` per contact; blocks `Q`), `contact_bias` (`Jdot_c Qd`; blocks `Q, Qd`);
//! - `torso`, `energy`, `spring_force`.
//!
//! Shared: `torso` = torso centre `[p_cx, p_cz, v_cx, v_cz]` (blocks `Q, Qd`); `energy` =
//! `[kinetic, gravity, spring]` potentials in J (blocks `Q, Qd` + `spring` with a spine; the
//! spring potential is `k (c - rest)^2 / 2` in both spring forms, zero without a spine);
//! `spring_force` = `[k (rest - c)]` (blocks `Q, spring`).
//!
//! Hessian weights are the symbols `w_0, w_1, ...` (one per output), shared by all functions.

use std::path::Path;

use crate::derivatives::{Block, SymbolicFunction};
use crate::description::{Coordinate, Description, SpringForm};
use crate::error::{ModelError, Source};
use crate::expr::{Arena, ExprError, ExprId, SymbolId};
use crate::mechanics::Mechanics;

/// A model parameter with its symbol in the model's arena.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: String,
    /// SI unit as written in the model file, e.g. `"kg m^2"`.
    pub unit: String,
    /// The model file's value.
    pub default: f64,
    pub doc: String,
    pub symbol: SymbolId,
}

/// The kind of the spine joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpineKind {
    Prismatic,
    Revolute,
}

/// The elastic, lockable spine (mirrors `generated::SpineInfo`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Spine {
    /// Index of the spine coordinate in `Q`.
    pub coordinate: usize,
    pub kind: SpineKind,
    pub form: SpringForm,
    /// Parameter names.
    pub lock_initial: String,
    pub lock_final: String,
    pub stiffness: String,
    pub rest: String,
}

/// Everything the code generator needs about one model.
#[derive(Debug, Clone)]
pub struct SymbolicModel {
    /// The file stem, e.g. `hybrid`.
    pub name: String,
    /// The model file's path relative to the workspace root, e.g. `models/hybrid.toml`.
    pub source: String,
    /// The model file's one-line description.
    pub doc: String,
    /// The model file's full text.
    pub source_text: String,
    /// The arena holding every expression below.
    pub arena: Arena,
    /// Names of the generalized coordinates.
    pub coordinates: Vec<String>,
    /// Symbols of `Q` and `Qd`, in coordinate order.
    pub q: Vec<SymbolId>,
    pub qd: Vec<SymbolId>,
    /// Massless driven legs (leg angles and contact forces are inputs).
    pub reduced: bool,
    pub params: Vec<Param>,
    /// Names of the points of the `points` function, in order.
    pub points: Vec<String>,
    pub spine: Option<Spine>,
    /// `M(Q)`, `b(Q, Qd)` and `g(Q)`, canonical, over `Q`, `Qd` and the parameters.
    pub mass_matrix: Vec<Vec<ExprId>>,
    pub bias: Vec<ExprId>,
    pub gravity: Vec<ExprId>,
    pub functions: Vec<SymbolicFunction>,
    /// The derivation's intermediate terms (frames, CoMs, energies, contact Jacobians).
    pub mechanics: Mechanics,
    /// The validated model file.
    pub description: Description,
}

impl SymbolicModel {
    /// The function with this name.
    pub fn function(&self, name: &str) -> Option<&SymbolicFunction> {
        self.functions.iter().find(|f| f.name == name)
    }
}

/// Load, validate and derive the model file at `path`. The model name is the file stem;
/// errors read `file:line:column: expected ...`.
pub fn load_model(path: &Path) -> Result<SymbolicModel, ModelError> {
    let display = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ModelError {
        file: display.clone(),
        line: 1,
        column: 1,
        message: format!("expected a readable model file: {e}"),
    })?;
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| ModelError {
            file: display.clone(),
            line: 1,
            column: 1,
            message: "expected a model file named NAME.toml with a UTF-8 name".to_string(),
        })?;
    parse_model(name, &workspace_relative(path), &display, &text)
}

/// Derive a model from its text (e.g. `ModelInfo::source_text`). `source` is recorded as
/// the model's source path; `file` names the text in error messages.
pub fn parse_model(
    name: &str,
    source: &str,
    file: &str,
    text: &str,
) -> Result<SymbolicModel, ModelError> {
    let src = Source { name: file, text };
    let description = Description::parse(name, &src)?;
    // Expression-engine failures (exact-arithmetic overflow) are reported at the file start:
    // they are not tied to one place.
    build(description, source, text).map_err(|e| {
        src.error(
            0,
            format!("expected a model whose terms can be derived exactly: {e}"),
        )
    })
}

/// `path` relative to the enclosing Cargo workspace root (the nearest ancestor whose
/// `Cargo.toml` has a `[workspace]` table), with `/` separators; the path as given when
/// there is none.
fn workspace_relative(path: &Path) -> String {
    let absolute = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let mut dir = absolute.parent();
    while let Some(d) = dir {
        let manifest = d.join("Cargo.toml");
        if let Ok(text) = std::fs::read_to_string(&manifest) {
            if text.lines().any(|l| l.trim() == "[workspace]") {
                if let Ok(rel) = absolute.strip_prefix(d) {
                    return rel
                        .components()
                        .map(|c| c.as_os_str().to_string_lossy().into_owned())
                        .collect::<Vec<_>>()
                        .join("/");
                }
            }
        }
        dir = d.parent();
    }
    path.display().to_string()
}

fn block(arena: &Arena, name: &str, symbols: &[SymbolId]) -> Option<Block> {
    if symbols.is_empty() {
        return None;
    }
    Some(Block {
        name: name.to_string(),
        elements: symbols
            .iter()
            .map(|&s| (arena.symbol_name(s).to_string(), s))
            .collect(),
    })
}

fn build(desc: Description, source: &str, text: &str) -> Result<SymbolicModel, ExprError> {
    let mut arena = Arena::new();
    let mech = Mechanics::derive(&desc, &mut arena)?;
    let s = mech.symbols.clone();
    let n = s.q.len();
    let a = &mut arena;
    let expr = |a: &Arena, sym: SymbolId| a.symbol_expr(sym);

    let spring_block: Vec<SymbolId> = match &desc.spine {
        Some(sp) => vec![s.params[sp.stiffness], s.params[sp.rest]],
        None => Vec::new(),
    };
    let explicit = matches!(&desc.spine, Some(sp) if sp.form == SpringForm::Explicit);
    let implicit = matches!(&desc.spine, Some(sp) if sp.form == SpringForm::Implicit);

    // Generalized contact force J_c^T F, per coordinate.
    let mut contact_force = vec![a.zero(); n];
    for (c, rows) in mech.contact_jacobians.iter().enumerate() {
        for (axis, row) in rows.iter().enumerate() {
            let f = expr(a, s.forces[2 * c + axis]);
            for (slot, &j) in contact_force.iter_mut().zip(row) {
                let term = a.mul(j, f);
                *slot = a.add(*slot, term);
            }
        }
    }

    // Residual M Qdd + b + g - J_c^T F - S F_s (- S^T tau for full models).
    let mut residual = Vec::with_capacity(n);
    for (i, row) in mech.mass_matrix.iter().enumerate() {
        let mut terms: Vec<ExprId> = row
            .iter()
            .zip(&s.qdd)
            .map(|(&m_ij, &qdd_j)| {
                let qdd = expr(a, qdd_j);
                a.mul(m_ij, qdd)
            })
            .collect();
        terms.push(mech.bias[i]);
        terms.push(mech.gravity[i]);
        terms.push(a.neg(contact_force[i]));
        residual.push(a.sum(&terms));
    }
    if let (Some(sp), Some(fs)) = (&desc.spine, s.spring_force) {
        let f = expr(a, fs);
        residual[sp.coordinate] = a.sub(residual[sp.coordinate], f);
    }
    if !desc.reduced() {
        for (act, &tau) in desc.actuators.iter().zip(&s.actuators) {
            if let Coordinate::Generalized(i) = act.coordinate {
                let t = expr(a, tau);
                residual[i] = a.sub(residual[i], t);
            }
        }
    }

    // One weight per output of the largest function (dynamics, points, joint torques, torso,
    // energy, contact Jacobian and bias).
    let max_outputs = n
        .max(2 * desc.points.len())
        .max(desc.actuators.len())
        .max(2 * desc.contacts.len() * n)
        .max(4);
    let weights: Vec<SymbolId> = (0..max_outputs)
        .map(|i| {
            let e = a.symbol(&format!("w_{i}"));
            a.as_symbol(e).expect("symbol")
        })
        .collect();

    let q_block = block(a, "Q", &s.q);
    let qd_block = block(a, "Qd", &s.qd);
    let qdd_block = block(a, "Qdd", &s.qdd);
    let driven_block = block(a, "q", &s.driven);
    let force_block = block(a, "F", &s.forces);
    let fs_block = s.spring_force.and_then(|f| block(a, "F_s", &[f]));
    let spring = block(a, "spring", &spring_block);
    let tau_block = if desc.reduced() {
        None
    } else {
        block(a, "tau", &s.actuators)
    };
    let blocks =
        |list: Vec<&Option<Block>>| -> Vec<Block> { list.into_iter().flatten().cloned().collect() };

    let mut functions = Vec::new();
    let coordinate_names: Vec<String> = desc.coordinates.clone();
    let named = |names: &[String], values: &[ExprId]| -> Vec<(String, ExprId)> {
        names.iter().cloned().zip(values.iter().copied()).collect()
    };

    // dynamics
    let dynamics_blocks = if desc.reduced() {
        blocks(vec![
            &q_block,
            &qd_block,
            &qdd_block,
            &driven_block,
            &force_block,
            if explicit { &fs_block } else { &None },
            if implicit { &spring } else { &None },
        ])
    } else {
        blocks(vec![
            &q_block,
            &qd_block,
            &qdd_block,
            &tau_block,
            &force_block,
            if explicit { &fs_block } else { &None },
            if implicit { &spring } else { &None },
        ])
    };
    let dynamics_doc = if desc.reduced() {
        "Inverse-dynamics residual M(Q) Qdd + b(Q, Qd) + g(Q) - J_c^T F - S F_s (N or N m per coordinate); J_c = d foot / d Q at fixed q."
    } else {
        "Inverse-dynamics residual M(Q) Qdd + b(Q, Qd) + g(Q) - S^T tau - J_c^T F - S F_s (N or N m per coordinate)."
    };
    functions.push(SymbolicFunction::build(
        a,
        "dynamics",
        dynamics_doc,
        dynamics_blocks,
        named(&coordinate_names, &residual),
        &weights,
    )?);

    // points
    if !desc.points.is_empty() {
        let mut outputs = Vec::new();
        for (p, xy) in desc.points.iter().zip(&mech.points) {
            outputs.push((format!("{}_x", p.name), xy[0]));
            outputs.push((format!("{}_z", p.name), xy[1]));
        }
        functions.push(SymbolicFunction::build(
            a,
            "points",
            "World positions (x, z) of the model's points, in m.",
            blocks(vec![&q_block, &driven_block]),
            outputs,
            &weights,
        )?);
    }

    // joint torques (reduced): tau = -J_{c,q}^T F.
    if desc.reduced() && !desc.actuators.is_empty() && !desc.contacts.is_empty() {
        let mut outputs = Vec::new();
        for act in &desc.actuators {
            let Coordinate::Driven(j) = act.coordinate else {
                continue;
            };
            let mut terms = Vec::new();
            for (c, contact) in desc.contacts.iter().enumerate() {
                for axis in 0..2 {
                    let d = a.diff(mech.points[contact.point][axis], s.driven[j]);
                    let f = expr(a, s.forces[2 * c + axis]);
                    terms.push(a.mul(d, f));
                }
            }
            let total = a.sum(&terms);
            outputs.push((act.name.clone(), a.neg(total)));
        }
        if !outputs.is_empty() {
            functions.push(SymbolicFunction::build(
                a,
                "joint_torques",
                "Joint torques tau = -J_{c,q}^T F of the stance legs (N m): the motor torques holding the feet against the ground forces.",
                blocks(vec![&q_block, &driven_block, &force_block]),
                outputs,
                &weights,
            )?);
        }
    }

    // torso
    if let Some(t) = mech.torso {
        let names = ["p_cx", "p_cz", "v_cx", "v_cz"].map(String::from);
        functions.push(SymbolicFunction::build(
            a,
            "torso",
            "Torso centre [p_cx, p_cz] (m) and its velocity [v_cx, v_cz] (m/s), world frame.",
            blocks(vec![&q_block, &qd_block]),
            named(&names, &t),
            &weights,
        )?);
    }

    // energy
    {
        let names = ["kinetic", "gravity", "spring"].map(String::from);
        functions.push(SymbolicFunction::build(
            a,
            "energy",
            "[kinetic energy, gravity potential, spine spring potential] (J); the spring potential is k (c - rest)^2 / 2, zero without a spine.",
            blocks(vec![&q_block, &qd_block, &spring]),
            named(&names, &[mech.kinetic, mech.gravity_potential, mech.spring_potential]),
            &weights,
        )?);
    }

    // spring force
    if let Some(sp) = &desc.spine {
        let c = expr(a, s.q[sp.coordinate]);
        let k = expr(a, s.params[sp.stiffness]);
        let rest = expr(a, s.params[sp.rest]);
        let stretch = a.sub(rest, c);
        let force = a.mul(k, stretch);
        functions.push(SymbolicFunction::build(
            a,
            "spring_force",
            "Hooke's law [stiffness * (rest - coordinate)] of the spine spring (N, or N m for a revolute spine); positive pushes the coordinate up.",
            blocks(vec![&q_block, &spring]),
            vec![("spring_force".to_string(), force)],
            &weights,
        )?);
    }

    // full models: contact Jacobian and bias
    if !desc.reduced() && !desc.contacts.is_empty() {
        let mut jac = Vec::new();
        let mut bias = Vec::new();
        for (contact, (rows, jb)) in desc
            .contacts
            .iter()
            .zip(mech.contact_jacobians.iter().zip(&mech.contact_bias))
        {
            let point = &desc.points[contact.point].name;
            for (axis, label) in ["x", "z"].iter().enumerate() {
                for (i, c) in desc.coordinates.iter().enumerate() {
                    jac.push((format!("{point}_{label}_d_{c}"), rows[axis][i]));
                }
                bias.push((format!("{point}_{label}"), jb[axis]));
            }
        }
        functions.push(SymbolicFunction::build(
            a,
            "contact_jacobian",
            "Contact Jacobian J_c = d p_c / d Q, row-major: for each contact point its x row then its z row (m per coordinate unit).",
            blocks(vec![&q_block]),
            jac,
            &weights,
        )?);
        functions.push(SymbolicFunction::build(
            a,
            "contact_bias",
            "Jdot_c Qd: the velocity-product part of each contact point's acceleration (x, z), m/s^2.",
            blocks(vec![&q_block, &qd_block]),
            bias,
            &weights,
        )?);
    }

    let params = desc
        .params
        .iter()
        .zip(&s.params)
        .map(|(p, &symbol)| Param {
            name: p.name.clone(),
            unit: p.unit.clone(),
            default: p.default,
            doc: p.doc.clone(),
            symbol,
        })
        .collect();
    let spine = desc.spine.as_ref().map(|sp| Spine {
        coordinate: sp.coordinate,
        kind: if sp.revolute {
            SpineKind::Revolute
        } else {
            SpineKind::Prismatic
        },
        form: sp.form,
        lock_initial: desc.params[sp.lock_initial].name.clone(),
        lock_final: desc.params[sp.lock_final].name.clone(),
        stiffness: desc.params[sp.stiffness].name.clone(),
        rest: desc.params[sp.rest].name.clone(),
    });
    arena.check()?;
    Ok(SymbolicModel {
        name: desc.name.clone(),
        source: source.to_string(),
        doc: desc.doc.clone(),
        source_text: text.to_string(),
        coordinates: desc.coordinates.clone(),
        q: s.q.clone(),
        qd: s.qd.clone(),
        reduced: desc.reduced(),
        params,
        points: desc.points.iter().map(|p| p.name.clone()).collect(),
        spine,
        mass_matrix: mech.mass_matrix.clone(),
        bias: mech.bias.clone(),
        gravity: mech.gravity.clone(),
        functions,
        arena,
        mechanics: mech,
        description: desc,
    })
}
