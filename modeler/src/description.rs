//! A validated model: parameters, the kinematic tree, points, contacts, spine.
//!
//! [`Description::parse`] reads a model file (TOML, see `models/README.md`) and checks every
//! rule a well-formed planar multibody model must satisfy, reporting the first violation as a
//! [`ModelError`] at `file:line:column` with what was expected there:
//! - names: identifiers, unique across parameters, coordinates, inputs (and the derived
//!   velocity/acceleration names `<coordinate>_dot`, `<coordinate>_ddot`);
//! - units: every formula's dimension is inferred from the parameters' units and must match
//!   its role (a mass in kg, a length in m, a stiffness in N/m or N m/rad, ...);
//! - the tree: every body is the child of exactly one joint, every chain reaches `world`
//!   (no cycles, nothing disconnected), a floating base hangs from `world`;
//! - coordinates: each joint coordinate is a generalized coordinate or a driven input,
//!   named once; bodies moved by driven joints are massless (the reduced model);
//! - points, contacts, actuators, torso and spine refer to things that exist.
//!
//! The result is plain data; [`crate::mechanics`] turns it into expressions.

use std::collections::HashMap;

use toml::Spanned;

use crate::error::{ModelError, Source};
use crate::expr::Arena;
use crate::formula::{parse_formula, Formula};
use crate::schema::{FormulaText, Name, RawJoint, RawModel};
use crate::units::Dimension;

/// A model parameter: the model file's default value, SI unit and description.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: String,
    pub unit: String,
    pub dimension: Dimension,
    pub default: f64,
    pub doc: String,
}

/// What a joint coordinate is: an entry of `Q` or of the driven input block `q`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coordinate {
    /// Index into [`Description::coordinates`].
    Generalized(usize),
    /// Index into [`Description::driven`].
    Driven(usize),
}

/// Mass properties of a body: mass (kg), inertia about the CoM (kg m^2), and the CoM in the
/// body frame `[along e, along n]` (m).
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    pub mass: Formula,
    pub inertia: Formula,
    pub com: [Formula; 2],
}

/// A rigid link; `inertial` is `None` for a massless link.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub inertial: Option<Inertial>,
}

/// The joint types. Vectors are in the parent frame, `[along e, along n]`, where a body
/// frame's axes at pitch `theta` (nose-down positive) are `e = (cos theta, -sin theta)` and
/// `n = (sin theta, cos theta)` in world `(x, z)`.
#[derive(Debug, Clone, PartialEq)]
pub enum JointType {
    /// Planar floating base on `world`: the child frame's origin at world `(x, z)`, its pitch
    /// `theta`, nose-down positive. Indices into [`Description::coordinates`].
    Floating { coordinates: [usize; 3] },
    /// Pin at `origin`; at coordinate 0 the child's `e` axis points along `zero_axis`, and it
    /// turns counter-clockwise (seen with x right, z up) as the coordinate grows when `ccw`.
    Revolute {
        coordinate: Coordinate,
        origin: [Formula; 2],
        zero_axis: [i32; 2],
        ccw: bool,
    },
    /// Slider: the child frame (same orientation as the parent's) sits at
    /// `origin + coordinate * axis`.
    Prismatic {
        coordinate: Coordinate,
        origin: [Formula; 2],
        axis: [i32; 2],
    },
}

/// A joint; `parent` is `None` for `world`. Bodies are indices into [`Description::bodies`].
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub parent: Option<usize>,
    pub child: usize,
    pub kind: JointType,
}

impl Joint {
    /// The joint's single coordinate (revolute and prismatic joints).
    pub fn coordinate(&self) -> Option<Coordinate> {
        match &self.kind {
            JointType::Floating { .. } => None,
            JointType::Revolute { coordinate, .. } | JointType::Prismatic { coordinate, .. } => {
                Some(*coordinate)
            }
        }
    }
}

/// A named point fixed on a body at `at = [along e, along n]` (m) in the body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub name: String,
    pub body: usize,
    pub at: [Formula; 2],
}

/// A point that can touch the ground, with the names of its force inputs `[F_x, F_z]`
/// (world frame, N).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    pub point: usize,
    pub forces: [String; 2],
}

/// A motor torque (revolute) or force (prismatic) named `name` on a joint coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    pub name: String,
    pub coordinate: Coordinate,
}

/// How the torso centre is computed from its bodies' CoMs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TorsoCentre {
    /// The mass-weighted centre of mass.
    Mass,
    /// The plain mean of the bodies' CoMs (the spec's `p_c = p_h + (l_s/2) e` of the hybrid
    /// torso; equal to the mass centre when the halves weigh the same).
    Midpoint,
}

/// The bodies whose centre the `torso` function reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Torso {
    pub bodies: Vec<usize>,
    pub centre: TorsoCentre,
}

/// How the spine spring enters the equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpringForm {
    /// As a potential `k (coordinate - rest)^2 / 2`; its gradient is part of `b`.
    Implicit,
    /// As a force input `F_s` acting along the coordinate (Hooke's law is a constraint).
    Explicit,
}

/// The elastic, lockable spine joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Spine {
    pub joint: usize,
    /// Index of the spine coordinate in [`Description::coordinates`].
    pub coordinate: usize,
    pub revolute: bool,
    pub form: SpringForm,
    /// Parameter indices.
    pub stiffness: usize,
    pub rest: usize,
    pub lock_initial: usize,
    pub lock_final: usize,
}

/// A validated model file.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    /// The file stem.
    pub name: String,
    pub doc: String,
    pub params: Vec<Param>,
    /// Gravitational acceleration (m/s^2), acting along `-z`.
    pub gravity: Formula,
    /// Names of the generalized coordinates `Q`.
    pub coordinates: Vec<String>,
    /// Names of the driven joint coordinates (an input block `q`; empty for a full model).
    pub driven: Vec<String>,
    pub bodies: Vec<Body>,
    /// Joints ordered so that a body's joint comes before the joints of its children.
    pub joints: Vec<Joint>,
    pub points: Vec<Point>,
    pub contacts: Vec<Contact>,
    pub actuators: Vec<Actuator>,
    pub torso: Option<Torso>,
    pub spine: Option<Spine>,
}

impl Description {
    /// Whether leg joint angles and contact forces are inputs (massless, driven legs).
    pub fn reduced(&self) -> bool {
        !self.driven.is_empty()
    }

    /// Index of the parameter with this name.
    pub fn param(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }

    /// Read and validate a model file. `name` is the model name (the file stem) and
    /// `source.name` the file name used in error messages.
    pub fn parse(name: &str, source: &Source) -> Result<Description, ModelError> {
        let raw: RawModel = toml::from_str(source.text).map_err(|e| {
            let offset = e.span().map_or(0, |s| s.start);
            source.error(offset, toml_message(e.message()))
        })?;
        Checker {
            source,
            names: HashMap::new(),
            params: Vec::new(),
        }
        .check(name, raw)
    }
}

/// Rephrase serde's messages so that every one says what was expected.
fn toml_message(message: &str) -> String {
    let message = message.trim();
    if let Some(field) = message.strip_prefix("missing field ") {
        format!("expected key {field} in this table, it is missing")
    } else if let Some(rest) = message.strip_prefix("unknown field ") {
        match rest.split_once(", expected ") {
            Some((field, expected)) => format!("expected {expected}, found unknown key {field}"),
            None => format!("unexpected key {rest}"),
        }
    } else if message == "duplicate key" {
        "expected each key once per table, found a duplicate key".to_string()
    } else if message.starts_with("invalid") || message.contains("expected") {
        message.to_string()
    } else {
        format!("expected valid TOML: {message}")
    }
}

struct Checker<'a> {
    source: &'a Source<'a>,
    /// Every symbol name: what it names and where it was first declared.
    names: HashMap<String, (String, usize)>,
    params: Vec<Param>,
}

type Checked<T> = Result<T, ModelError>;

fn at<T>(s: &Spanned<T>) -> usize {
    s.span().start
}

impl Checker<'_> {
    fn err(&self, offset: usize, message: impl Into<String>) -> ModelError {
        self.source.error(offset, message)
    }

    fn identifier(&self, name: &Name, what: &str) -> Checked<()> {
        let text = name.get_ref();
        let mut chars = text.chars();
        let ok = matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok {
            return Err(self.err(
                self.string_start(name),
                format!(
                    "expected {what} to be an identifier (letters, digits, `_`), found \"{text}\""
                ),
            ));
        }
        if matches!(text.as_str(), "sin" | "cos" | "sqrt" | "world") {
            return Err(self.err(
                self.string_start(name),
                format!("expected {what} other than the reserved word `{text}`"),
            ));
        }
        Ok(())
    }

    /// Register a symbol name, which must be unique across the model.
    fn symbol(&mut self, name: &str, what: &str, offset: usize) -> Checked<()> {
        if name
            .strip_prefix("w_")
            .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()))
        {
            return Err(self.err(
                offset,
                format!("expected a name other than `{name}`: `w_<digits>` names the Hessian weights of generated functions"),
            ));
        }
        if let Some((other, first)) = self.names.get(name) {
            let (line, col) = crate::error::line_column(self.source.text, *first);
            return Err(self.err(
                offset,
                format!("expected a unique name, but `{name}` is already {other} (line {line}, column {col})"),
            ));
        }
        self.names
            .insert(name.to_string(), (what.to_string(), offset));
        Ok(())
    }

    /// Byte offset of the first character inside a string literal (after its quotes).
    fn string_start<T>(&self, s: &Spanned<T>) -> usize {
        let start = s.span().start;
        let rest = &self.source.text[start.min(self.source.text.len())..];
        if rest.starts_with("\"\"\"") || rest.starts_with("'''") {
            start + 3
        } else if rest.starts_with('"') || rest.starts_with('\'') {
            start + 1
        } else {
            start
        }
    }

    fn lookup_param(&self, name: &str) -> Option<(usize, Dimension)> {
        self.params
            .iter()
            .position(|p| p.name == name)
            .map(|i| (i, self.params[i].dimension))
    }

    fn param_ref(&self, name: &Name, expected: Dimension, what: &str) -> Checked<usize> {
        let offset = self.string_start(name);
        let (index, dim) = self.lookup_param(name.get_ref()).ok_or_else(|| {
            self.err(
                offset,
                format!(
                    "expected {what}: a parameter declared in [parameters], found undefined `{}`",
                    name.get_ref()
                ),
            )
        })?;
        if dim != expected {
            return Err(self.err(
                offset,
                format!(
                    "expected {what} in {expected}, but parameter `{}` has unit \"{}\" ({dim})",
                    name.get_ref(),
                    self.params[index].unit
                ),
            ));
        }
        Ok(index)
    }

    fn formula(
        &self,
        text: &Spanned<FormulaText>,
        expected: Dimension,
        what: &str,
    ) -> Checked<Formula> {
        let start = self.string_start(text);
        let lookup = |name: &str| self.lookup_param(name);
        let (formula, dim) = parse_formula(&text.get_ref().text, &lookup).map_err(|e| {
            let offset = if text.get_ref().quoted {
                start + e.offset
            } else {
                start
            };
            self.err(offset, format!("in {what}: {}", e.message))
        })?;
        // Constant parts must be exact (no division by the constant zero, no square root of
        // a negative constant): build the formula in a scratch arena and ask it.
        let mut scratch = Arena::new();
        let symbols: Vec<_> = self
            .params
            .iter()
            .map(|p| {
                let e = scratch.symbol(&p.name);
                scratch.as_symbol(e).expect("a symbol")
            })
            .collect();
        let exact = formula
            .build(&mut scratch, &symbols)
            .and_then(|_| scratch.check());
        if let Err(e) = exact {
            return Err(self.err(
                start,
                format!("expected {what} that can be evaluated exactly: {e}"),
            ));
        }
        // The constant zero is a zero of any unit.
        let zero = matches!(formula, Formula::Number(n) if n.num == 0);
        if dim != expected && !zero {
            return Err(self.err(
                start,
                format!(
                    "expected {what} in {expected}, found a formula in {dim}: \"{}\"",
                    text.get_ref().text
                ),
            ));
        }
        Ok(formula)
    }

    fn vector(&self, v: &Spanned<Vec<Spanned<FormulaText>>>, what: &str) -> Checked<[Formula; 2]> {
        if v.get_ref().len() != 2 {
            return Err(self.err(
                at(v),
                format!(
                    "expected {what} as 2 entries [along e, along n], found {}",
                    v.get_ref().len()
                ),
            ));
        }
        Ok([
            self.formula(&v.get_ref()[0], Dimension::LENGTH, what)?,
            self.formula(&v.get_ref()[1], Dimension::LENGTH, what)?,
        ])
    }

    fn unit_axis(&self, v: &Spanned<Vec<Spanned<f64>>>, what: &str) -> Checked<[i32; 2]> {
        let values: Vec<f64> = v.get_ref().iter().map(|x| *x.get_ref()).collect();
        let axis = match values.as_slice() {
            [a, b] if [*a, *b] == [1.0, 0.0] => [1, 0],
            [a, b] if [*a, *b] == [-1.0, 0.0] => [-1, 0],
            [a, b] if [*a, *b] == [0.0, 1.0] => [0, 1],
            [a, b] if [*a, *b] == [0.0, -1.0] => [0, -1],
            _ => {
                return Err(self.err(
                    at(v),
                    format!("expected {what} as one of [1, 0], [-1, 0], [0, 1], [0, -1] (parent frame [along e, along n]), found {values:?}"),
                ))
            }
        };
        Ok(axis)
    }

    fn names_list(&mut self, list: &Spanned<Vec<Name>>, what: &str) -> Checked<Vec<String>> {
        let mut out = Vec::new();
        for name in list.get_ref() {
            self.identifier(name, what)?;
            self.symbol(name.get_ref(), what, self.string_start(name))?;
            out.push(name.get_ref().clone());
        }
        Ok(out)
    }

    fn check(mut self, model_name: &str, raw: RawModel) -> Checked<Description> {
        // Parameters first: every formula refers to them.
        for (name, param) in &raw.parameters.get_ref().0 {
            self.identifier(name, "a parameter name")?;
            self.symbol(name.get_ref(), "a parameter", at(name))?;
            let p = param.get_ref();
            let dimension = Dimension::parse_unit(p.unit.get_ref())
                .map_err(|m| self.err(self.string_start(&p.unit), m))?;
            if !p.value.get_ref().is_finite() {
                return Err(self.err(at(&p.value), "expected a finite parameter value"));
            }
            self.params.push(Param {
                name: name.get_ref().clone(),
                unit: p.unit.get_ref().clone(),
                dimension,
                default: *p.value.get_ref(),
                doc: p.doc.get_ref().clone(),
            });
        }
        let gravity = self.formula(
            &raw.gravity,
            Dimension::ACCELERATION,
            "the gravitational acceleration `gravity`",
        )?;

        // Coordinates and their derived velocity/acceleration names.
        if raw.coordinates.get_ref().is_empty() {
            return Err(self.err(
                at(&raw.coordinates),
                "expected at least one generalized coordinate in `coordinates`",
            ));
        }
        let coordinates = self.names_list(&raw.coordinates, "a generalized coordinate")?;
        for (c, name) in coordinates.iter().zip(raw.coordinates.get_ref()) {
            let offset = self.string_start(name);
            self.symbol(
                &format!("{c}_dot"),
                &format!("the velocity of `{c}`"),
                offset,
            )?;
            self.symbol(
                &format!("{c}_ddot"),
                &format!("the acceleration of `{c}`"),
                offset,
            )?;
        }
        let driven = match &raw.driven {
            Some(list) => self.names_list(list, "a driven joint coordinate")?,
            None => Vec::new(),
        };

        // Bodies.
        let mut bodies = Vec::new();
        let mut body_index: HashMap<String, usize> = HashMap::new();
        for body in raw.bodies.get_ref() {
            let b = body.get_ref();
            self.identifier(&b.name, "a body name")?;
            if body_index.contains_key(b.name.get_ref()) {
                return Err(self.err(
                    self.string_start(&b.name),
                    format!(
                        "expected a unique body name, `{}` is declared twice",
                        b.name.get_ref()
                    ),
                ));
            }
            let what = |role: &str| format!("the {role} of body `{}`", b.name.get_ref());
            let inertial = match (&b.mass, &b.inertia) {
                (None, None) => {
                    if let Some(com) = &b.com {
                        return Err(self.err(
                            at(com),
                            format!("expected `mass` and `inertia` for body `{}` with a `com`; a massless body has none of the three", b.name.get_ref()),
                        ));
                    }
                    None
                }
                (Some(mass), Some(inertia)) => Some(Inertial {
                    mass: self.formula(mass, Dimension::MASS, &what("mass"))?,
                    inertia: self.formula(inertia, Dimension::INERTIA, &what("inertia about the CoM"))?,
                    com: match &b.com {
                        Some(com) => self.vector(com, &what("centre of mass"))?,
                        None => [Formula::zero(), Formula::zero()],
                    },
                }),
                (Some(_), None) | (None, Some(_)) => {
                    return Err(self.err(
                        at(body),
                        format!("expected both `mass` and `inertia` for body `{}` (or neither, for a massless body)", b.name.get_ref()),
                    ))
                }
            };
            body_index.insert(b.name.get_ref().clone(), bodies.len());
            bodies.push(Body {
                name: b.name.get_ref().clone(),
                inertial,
            });
        }
        if bodies.is_empty() {
            return Err(self.err(at(&raw.bodies), "expected at least one body in [[bodies]]"));
        }

        // Joints and the tree.
        let mut joints = Vec::new();
        let mut joint_of_body: Vec<Option<usize>> = vec![None; bodies.len()];
        let mut joint_names: HashMap<String, usize> = HashMap::new();
        let mut coordinate_used: HashMap<String, usize> = HashMap::new();
        let mut joint_spans = Vec::new();
        for joint in raw.joints.get_ref() {
            let j = joint.get_ref();
            self.identifier(&j.name, "a joint name")?;
            if joint_names.contains_key(j.name.get_ref()) {
                return Err(self.err(
                    self.string_start(&j.name),
                    format!(
                        "expected a unique joint name, `{}` is declared twice",
                        j.name.get_ref()
                    ),
                ));
            }
            let body_ref = |name: &Name, role: &str, allow_world: bool| -> Checked<Option<usize>> {
                if allow_world && name.get_ref() == "world" {
                    return Ok(None);
                }
                match body_index.get(name.get_ref()) {
                    Some(&i) => Ok(Some(i)),
                    None => {
                        let mut valid: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
                        if allow_world {
                            valid.insert(0, "world");
                        }
                        Err(self.err(
                            self.string_start(name),
                            format!(
                                "expected the {role} of joint `{}` to be one of {}, found `{}`",
                                j.name.get_ref(),
                                valid.join(", "),
                                name.get_ref()
                            ),
                        ))
                    }
                }
            };
            let parent = body_ref(&j.parent, "parent", true)?;
            let child = body_ref(&j.child, "child", false)?.expect("child is never world");
            if let Some(other) = joint_of_body[child] {
                let other_name: &Joint = &joints[other];
                return Err(self.err(
                    self.string_start(&j.child),
                    format!("expected each body to be the child of one joint, but `{}` is already the child of joint `{}`", j.child.get_ref(), other_name.name),
                ));
            }
            if parent == Some(child) {
                return Err(self.err(
                    self.string_start(&j.parent),
                    format!(
                        "expected the parent of joint `{}` to differ from its child",
                        j.name.get_ref()
                    ),
                ));
            }
            let kind = self.joint_type(
                j,
                parent.is_none(),
                &coordinates,
                &driven,
                &mut coordinate_used,
            )?;
            joint_of_body[child] = Some(joints.len());
            joint_names.insert(j.name.get_ref().clone(), joints.len());
            joint_spans.push(joint.span().start);
            joints.push(Joint {
                name: j.name.get_ref().clone(),
                parent,
                child,
                kind,
            });
        }
        for (i, b) in bodies.iter().enumerate() {
            if joint_of_body[i].is_none() {
                let decl = raw.bodies.get_ref()[i].span().start;
                return Err(self.err(
                    decl,
                    format!("expected body `{}` to be connected: it is the child of no joint (the tree is disconnected)", b.name),
                ));
            }
        }
        // Every chain of parents must reach the world: otherwise the joints form a cycle.
        let mut depth: Vec<Option<usize>> = vec![None; bodies.len()];
        for start in 0..bodies.len() {
            let mut chain = vec![start];
            let mut body = start;
            loop {
                if depth[body].is_some() {
                    break;
                }
                let joint = &joints[joint_of_body[body].expect("checked above")];
                match joint.parent {
                    None => {
                        depth[body] = Some(0);
                        break;
                    }
                    Some(p) => {
                        if let Some(at_p) = chain.iter().position(|&b| b == p) {
                            // Each body's parent follows it: `a -> b` reads "a hangs from b".
                            let names: Vec<&str> = chain[at_p..]
                                .iter()
                                .chain(std::iter::once(&p))
                                .map(|&b| bodies[b].name.as_str())
                                .collect();
                            let first = joint_of_body[p].expect("checked above");
                            return Err(self.err(
                                joint_spans[first],
                                format!("expected the joints to form a tree rooted at `world`, but bodies hang from each other in a cycle: {}", names.join(" -> ")),
                            ));
                        }
                        chain.push(p);
                        body = p;
                    }
                }
            }
            // Unwind the chain, assigning depths from the known end.
            for w in (0..chain.len()).rev() {
                let b = chain[w];
                if depth[b].is_none() {
                    let parent = joints[joint_of_body[b].expect("checked")]
                        .parent
                        .expect("not root");
                    depth[b] = Some(depth[parent].expect("assigned") + 1);
                }
            }
        }
        // Order joints parents-first (stable within a depth: file order).
        let mut order: Vec<usize> = (0..joints.len()).collect();
        order.sort_by_key(|&j| depth[joints[j].child]);
        let mut position = vec![0; joints.len()];
        for (new, &old) in order.iter().enumerate() {
            position[old] = new;
        }
        for name in coordinates.iter().chain(driven.iter()) {
            if !coordinate_used.contains_key(name) {
                let offset = self.names[name].1;
                return Err(self.err(
                    offset,
                    format!("expected coordinate `{name}` to be moved by a joint (`coordinate`/`coordinates` of a [[joints]] entry), but no joint uses it"),
                ));
            }
        }

        // Mass rules: driven joints move massless bodies only; a generalized coordinate must
        // move some mass (else M is singular).
        let subtree = |root: usize| -> Vec<usize> {
            (0..bodies.len())
                .filter(|&b| {
                    let mut cur = b;
                    loop {
                        if cur == root {
                            return true;
                        }
                        match joints[joint_of_body[cur].expect("checked")].parent {
                            Some(p) => cur = p,
                            None => return false,
                        }
                    }
                })
                .collect()
        };
        for (j, joint) in joints.iter().enumerate() {
            let below = subtree(joint.child);
            let driven_joint = matches!(joint.coordinate(), Some(Coordinate::Driven(_)));
            if driven_joint {
                if let Some(&b) = below.iter().find(|&&b| bodies[b].inertial.is_some()) {
                    return Err(self.err(
                        joint_spans[j],
                        format!("expected body `{}` to be massless: it is moved by the driven joint `{}` (driven joints only move massless links; make its coordinate a generalized coordinate for a full model)", bodies[b].name, joint.name),
                    ));
                }
            } else if !below.iter().any(|&b| bodies[b].inertial.is_some()) {
                return Err(self.err(
                    joint_spans[j],
                    format!("expected some mass below joint `{}`: its coordinates are generalized coordinates, so a massless subtree makes the mass matrix singular (list the coordinate in `driven` instead)", joint.name),
                ));
            }
        }

        // Points.
        let mut points = Vec::new();
        let mut point_index: HashMap<String, usize> = HashMap::new();
        for point in &raw.points {
            let p = point.get_ref();
            self.identifier(&p.name, "a point name")?;
            if point_index.contains_key(p.name.get_ref()) {
                return Err(self.err(
                    self.string_start(&p.name),
                    format!(
                        "expected a unique point name, `{}` is declared twice",
                        p.name.get_ref()
                    ),
                ));
            }
            let body = *body_index.get(p.body.get_ref()).ok_or_else(|| {
                self.err(
                    self.string_start(&p.body),
                    format!(
                        "expected the body of point `{}` to be one of {}, found `{}`",
                        p.name.get_ref(),
                        bodies
                            .iter()
                            .map(|b| b.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                        p.body.get_ref()
                    ),
                )
            })?;
            let at_ = self.vector(
                &p.at,
                &format!("the location of point `{}`", p.name.get_ref()),
            )?;
            point_index.insert(p.name.get_ref().clone(), points.len());
            points.push(Point {
                name: p.name.get_ref().clone(),
                body,
                at: at_,
            });
        }

        // Contacts.
        let mut contacts = Vec::new();
        for contact in &raw.contacts {
            let c = contact.get_ref();
            let point = *point_index.get(c.point.get_ref()).ok_or_else(|| {
                self.err(
                    self.string_start(&c.point),
                    format!(
                        "expected a contact point declared in [[points]], found `{}`",
                        c.point.get_ref()
                    ),
                )
            })?;
            if contacts.iter().any(|k: &Contact| k.point == point) {
                return Err(self.err(
                    self.string_start(&c.point),
                    format!(
                        "expected each point in one contact only, `{}` is listed twice",
                        c.point.get_ref()
                    ),
                ));
            }
            let forces = self.names_list(&c.forces, "a contact force input")?;
            let forces: [String; 2] = forces.try_into().map_err(|v: Vec<String>| {
                self.err(
                    at(&c.forces),
                    format!(
                        "expected 2 force names [F_x, F_z] for contact `{}`, found {}",
                        c.point.get_ref(),
                        v.len()
                    ),
                )
            })?;
            contacts.push(Contact { point, forces });
        }

        // Actuators.
        let mut actuators = Vec::new();
        for actuator in &raw.actuators {
            let a = actuator.get_ref();
            self.identifier(&a.name, "an actuator name")?;
            self.symbol(a.name.get_ref(), "an actuator", self.string_start(&a.name))?;
            let coordinate = joints
                .iter()
                .filter_map(|j| j.coordinate())
                .find(|c| self.coordinate_name(*c, &coordinates, &driven) == a.coordinate.get_ref())
                .ok_or_else(|| {
                    self.err(
                        self.string_start(&a.coordinate),
                        format!("expected the coordinate of a revolute or prismatic joint for actuator `{}`, found `{}`", a.name.get_ref(), a.coordinate.get_ref()),
                    )
                })?;
            if actuators
                .iter()
                .any(|x: &Actuator| x.coordinate == coordinate)
            {
                return Err(self.err(
                    self.string_start(&a.coordinate),
                    format!(
                        "expected one actuator per coordinate, `{}` already has one",
                        a.coordinate.get_ref()
                    ),
                ));
            }
            actuators.push(Actuator {
                name: a.name.get_ref().clone(),
                coordinate,
            });
        }

        // Torso.
        let torso = match &raw.torso {
            None => None,
            Some(t) => {
                let t = t.get_ref();
                let centre = match t.centre.get_ref().as_str() {
                    "mass" => TorsoCentre::Mass,
                    "midpoint" => TorsoCentre::Midpoint,
                    other => {
                        return Err(self.err(
                            self.string_start(&t.centre),
                            format!(
                                "expected torso centre \"mass\" or \"midpoint\", found \"{other}\""
                            ),
                        ))
                    }
                };
                let mut list = Vec::new();
                for name in t.bodies.get_ref() {
                    let b = *body_index.get(name.get_ref()).ok_or_else(|| {
                        self.err(
                            self.string_start(name),
                            format!(
                                "expected a torso body declared in [[bodies]], found `{}`",
                                name.get_ref()
                            ),
                        )
                    })?;
                    if bodies[b].inertial.is_none() {
                        return Err(self.err(
                            self.string_start(name),
                            format!(
                                "expected a torso body with mass, `{}` is massless",
                                name.get_ref()
                            ),
                        ));
                    }
                    if list.contains(&b) {
                        return Err(self.err(
                            self.string_start(name),
                            format!(
                                "expected each torso body once, `{}` is listed twice",
                                name.get_ref()
                            ),
                        ));
                    }
                    list.push(b);
                }
                if list.is_empty() {
                    return Err(self.err(at(&t.bodies), "expected at least one torso body"));
                }
                Some(Torso {
                    bodies: list,
                    centre,
                })
            }
        };

        // Spine.
        let spine = match &raw.spine {
            None => None,
            Some(s) => {
                let s = s.get_ref();
                let joint = *joint_names.get(s.joint.get_ref()).ok_or_else(|| {
                    self.err(
                        self.string_start(&s.joint),
                        format!(
                            "expected the spine joint to be one of the [[joints]] ({}), found `{}`",
                            joints
                                .iter()
                                .map(|j| j.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", "),
                            s.joint.get_ref()
                        ),
                    )
                })?;
                let (coordinate, revolute) = match (&joints[joint].kind, joints[joint].coordinate()) {
                    (JointType::Revolute { .. }, Some(Coordinate::Generalized(c))) => (c, true),
                    (JointType::Prismatic { .. }, Some(Coordinate::Generalized(c))) => (c, false),
                    _ => {
                        return Err(self.err(
                            self.string_start(&s.joint),
                            format!("expected the spine joint `{}` to be a revolute or prismatic joint whose coordinate is a generalized coordinate", s.joint.get_ref()),
                        ))
                    }
                };
                let form = match s.form.get_ref().as_str() {
                    "implicit" => SpringForm::Implicit,
                    "explicit" => SpringForm::Explicit,
                    other => {
                        return Err(self.err(
                            self.string_start(&s.form),
                            format!(
                            "expected spring form \"implicit\" or \"explicit\", found \"{other}\""
                        ),
                        ))
                    }
                };
                let (stiff_dim, value_dim) = if revolute {
                    (Dimension::TORSIONAL_STIFFNESS, Dimension::NONE)
                } else {
                    (Dimension::LINEAR_STIFFNESS, Dimension::LENGTH)
                };
                let spine = Spine {
                    joint,
                    coordinate,
                    revolute,
                    form,
                    stiffness: self.param_ref(&s.stiffness, stiff_dim, "the spine stiffness")?,
                    rest: self.param_ref(&s.rest, value_dim, "the spine rest value")?,
                    lock_initial: self.param_ref(
                        &s.lock_initial,
                        value_dim,
                        "the spine's initial lock value",
                    )?,
                    lock_final: self.param_ref(
                        &s.lock_final,
                        value_dim,
                        "the spine's final lock value",
                    )?,
                };
                if form == SpringForm::Explicit {
                    self.symbol("F_s", "the explicit spine force input", at(&s.form))?;
                }
                Some(spine)
            }
        };

        // Reorder joints parents-first and remap nothing else (bodies keep their indices).
        let joints: Vec<Joint> = order.iter().map(|&j| joints[j].clone()).collect();
        let spine = spine.map(|s| Spine {
            joint: position[s.joint],
            ..s
        });

        Ok(Description {
            name: model_name.to_string(),
            doc: raw.doc.get_ref().clone(),
            params: self.params,
            gravity,
            coordinates,
            driven,
            bodies,
            joints,
            points,
            contacts,
            actuators,
            torso,
            spine,
        })
    }

    fn coordinate_name<'c>(
        &self,
        c: Coordinate,
        coordinates: &'c [String],
        driven: &'c [String],
    ) -> &'c str {
        match c {
            Coordinate::Generalized(i) => &coordinates[i],
            Coordinate::Driven(i) => &driven[i],
        }
    }

    fn joint_type(
        &self,
        j: &RawJoint,
        on_world: bool,
        coordinates: &[String],
        driven: &[String],
        used: &mut HashMap<String, usize>,
    ) -> Checked<JointType> {
        let joint = j.name.get_ref();
        let mut claim = |name: &Name, allow_driven: bool| -> Checked<Coordinate> {
            let offset = self.string_start(name);
            let n = name.get_ref();
            let c = if let Some(i) = coordinates.iter().position(|c| c == n) {
                Coordinate::Generalized(i)
            } else if let Some(i) = driven.iter().position(|c| c == n) {
                if !allow_driven {
                    return Err(self.err(offset, format!("expected a generalized coordinate for the floating base `{joint}`, `{n}` is driven")));
                }
                Coordinate::Driven(i)
            } else {
                return Err(self.err(
                    offset,
                    format!("expected a coordinate listed in `coordinates` ({}) or `driven` ({}), found `{n}`", coordinates.join(", "), driven.join(", ")),
                ));
            };
            if used.insert(n.clone(), offset).is_some() {
                return Err(self.err(
                    offset,
                    format!(
                        "expected each coordinate to be moved by one joint, `{n}` is used twice"
                    ),
                ));
            }
            Ok(c)
        };
        let forbid = |present: bool, key: &str, kind: &str| -> Checked<()> {
            if present {
                Err(self.err(
                    at(&j.kind),
                    format!("expected no `{key}` in {kind} joint `{joint}`"),
                ))
            } else {
                Ok(())
            }
        };
        let require = |key: &str, kind: &str| -> ModelError {
            self.err(
                at(&j.kind),
                format!("expected key `{key}` in {kind} joint `{joint}`, it is missing"),
            )
        };
        match j.kind.get_ref().as_str() {
            "floating" => {
                forbid(j.coordinate.is_some(), "coordinate", "floating")?;
                forbid(j.origin.is_some(), "origin", "floating")?;
                forbid(j.axis.is_some(), "axis", "floating")?;
                forbid(j.zero_axis.is_some(), "zero_axis", "floating")?;
                forbid(j.sense.is_some(), "sense", "floating")?;
                if !on_world {
                    return Err(self.err(self.string_start(&j.parent), format!("expected parent \"world\" for the floating base `{joint}`")));
                }
                let list = j.coordinates.as_ref().ok_or_else(|| require("coordinates", "floating"))?;
                if list.get_ref().len() != 3 {
                    return Err(self.err(at(list), format!("expected 3 coordinates [x, z, theta] for floating joint `{joint}`, found {}", list.get_ref().len())));
                }
                let mut idx = [0usize; 3];
                for (k, name) in list.get_ref().iter().enumerate() {
                    match claim(name, false)? {
                        Coordinate::Generalized(i) => idx[k] = i,
                        Coordinate::Driven(_) => unreachable!("claim rejects driven"),
                    }
                }
                Ok(JointType::Floating { coordinates: idx })
            }
            kind @ ("revolute" | "prismatic") => {
                forbid(j.coordinates.is_some(), "coordinates", kind)?;
                let coordinate = claim(j.coordinate.as_ref().ok_or_else(|| require("coordinate", kind))?, true)?;
                let origin = match &j.origin {
                    Some(o) => self.vector(o, &format!("the origin of joint `{joint}`"))?,
                    None => [Formula::zero(), Formula::zero()],
                };
                if kind == "revolute" {
                    forbid(j.axis.is_some(), "axis", kind)?;
                    let zero = j.zero_axis.as_ref().ok_or_else(|| require("zero_axis", kind))?;
                    let zero_axis = self.unit_axis(zero, &format!("the zero_axis of joint `{joint}`"))?;
                    let sense = j.sense.as_ref().ok_or_else(|| require("sense", kind))?;
                    let ccw = match sense.get_ref().as_str() {
                        "ccw" => true,
                        "cw" => false,
                        other => {
                            return Err(self.err(self.string_start(sense), format!("expected sense \"ccw\" or \"cw\", found \"{other}\"")))
                        }
                    };
                    Ok(JointType::Revolute { coordinate, origin, zero_axis, ccw })
                } else {
                    forbid(j.zero_axis.is_some(), "zero_axis", kind)?;
                    forbid(j.sense.is_some(), "sense", kind)?;
                    let axis = j.axis.as_ref().ok_or_else(|| require("axis", kind))?;
                    let axis = self.unit_axis(axis, &format!("the axis of joint `{joint}`"))?;
                    Ok(JointType::Prismatic { coordinate, origin, axis })
                }
            }
            other => Err(self.err(
                self.string_start(&j.kind),
                format!("expected joint type \"floating\", \"revolute\" or \"prismatic\", found \"{other}\""),
            )),
        }
    }
}
