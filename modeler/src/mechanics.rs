//! Planar multibody mechanics of a validated model: kinematics of the tree, energies, and
//! the Euler–Lagrange terms, as canonical expressions.
//!
//! # Frames and signs
//! Every body has a frame: an origin and two world unit vectors `e` (the body axis) and
//! `n` (the body's up), with `n` the counter-clockwise quarter turn of `e`. The floating
//! base at pitch `theta` (nose-down positive) has `e = (cos theta, -sin theta)`,
//! `n = (sin theta, cos theta)`. A body-frame vector `[a, b]` is `a e + b n` in the world.
//! Angular velocities are tracked counter-clockwise positive (so the base turns at
//! `-theta_dot`); the kinetic energy only needs their squares.
//!
//! # Terms
//! - positions of every CoM and point as expressions of `Q` (and of the driven angles `q`
//!   for the massless links of a reduced model);
//! - velocities by the chain rule `v = sum_i dp/dQ_i Qd_i`;
//! - `T = sum 1/2 m |v|^2 + 1/2 I w^2`, `V_g = sum m g z`, spine `V_s = 1/2 k (c - rest)^2`;
//! - `M = d2T/dQd2`; `b = Mdot Qd - dT/dQ` (+ `dV_s/dQ` in the implicit form, as the paper
//!   writes it), where `Mdot Qd = sum_k d(M Qd)/dQ_k Qd_k`; `g = dV_g/dQ`;
//! - contact points `p_c`, `J_c = dp_c/dQ`, `J_{c,q} = dp_c/dq`, `Jdot_c Qd`.
//!
//! Everything returned is in the canonical form of [`crate::expr`], so equal terms are
//! equal ids.

use crate::description::{Coordinate, Description, JointType, SpringForm, TorsoCentre};
use crate::expr::{Arena, ExprError, ExprId, Rational, SymbolId};

/// A body frame in the world: origin `(x, z)`, unit axes `e`, `n`, and the counter-clockwise
/// angular velocity (`None` below a driven joint, where the link is massless and its rate
/// is not a state).
#[derive(Debug, Clone)]
pub struct Frame {
    pub origin: [ExprId; 2],
    pub e: [ExprId; 2],
    pub n: [ExprId; 2],
    pub omega: Option<ExprId>,
}

/// The symbols of a model, by role.
#[derive(Debug, Clone)]
pub struct Symbols {
    /// Generalized coordinates `Q`, velocities `Qd` (`<name>_dot`), accelerations `Qdd`
    /// (`<name>_ddot`).
    pub q: Vec<SymbolId>,
    pub qd: Vec<SymbolId>,
    pub qdd: Vec<SymbolId>,
    /// Driven joint angles `q` (reduced models).
    pub driven: Vec<SymbolId>,
    /// Parameters, in the model's order.
    pub params: Vec<SymbolId>,
    /// Contact forces `[F_x, F_z]` per contact, flattened.
    pub forces: Vec<SymbolId>,
    /// Actuator torques, in the model's order.
    pub actuators: Vec<SymbolId>,
    /// The explicit spine force input `F_s`.
    pub spring_force: Option<SymbolId>,
}

/// All mechanical terms of a model, canonical.
#[derive(Debug, Clone)]
pub struct Mechanics {
    pub symbols: Symbols,
    /// One frame per body, in the description's body order.
    pub frames: Vec<Frame>,
    /// World CoM of every body (massless bodies: their frame origin).
    pub com: Vec<[ExprId; 2]>,
    /// World position of every point.
    pub points: Vec<[ExprId; 2]>,
    pub kinetic: ExprId,
    pub gravity_potential: ExprId,
    /// `1/2 k (c - rest)^2` of the spine, zero without a spine.
    pub spring_potential: ExprId,
    pub mass_matrix: Vec<Vec<ExprId>>,
    pub bias: Vec<ExprId>,
    pub gravity: Vec<ExprId>,
    /// Per contact: `J_c = dp_c/dQ` as two rows (x, z) of length `n`.
    pub contact_jacobians: Vec<[Vec<ExprId>; 2]>,
    /// Per contact: `Jdot_c Qd` (x, z), the velocity-product part of the contact point's
    /// acceleration (full models; over `Q` only).
    pub contact_bias: Vec<[ExprId; 2]>,
    /// Torso centre and its velocity, if the model declares a torso.
    pub torso: Option<[ExprId; 4]>,
}

/// `sum_i d e / d Q_i * Qd_i`: the time derivative of an expression of `Q` (parameters
/// and inputs constant).
pub fn time_derivative(arena: &mut Arena, e: ExprId, q: &[SymbolId], qd: &[SymbolId]) -> ExprId {
    let mut terms = Vec::with_capacity(q.len());
    for (&qi, &qdi) in q.iter().zip(qd) {
        let d = arena.diff(e, qi);
        if !arena.is_zero(d) {
            let v = arena.symbol_expr(qdi);
            terms.push(arena.mul(d, v));
        }
    }
    arena.sum(&terms)
}

/// World vector `a e + b n` of body-frame components `[a, b]`.
fn in_world(arena: &mut Arena, frame: &Frame, v: [ExprId; 2]) -> [ExprId; 2] {
    let mut out = [arena.zero(); 2];
    for (k, slot) in out.iter_mut().enumerate() {
        let ae = arena.mul(v[0], frame.e[k]);
        let bn = arena.mul(v[1], frame.n[k]);
        *slot = arena.add(ae, bn);
    }
    out
}

fn add2(arena: &mut Arena, a: [ExprId; 2], b: [ExprId; 2]) -> [ExprId; 2] {
    [arena.add(a[0], b[0]), arena.add(a[1], b[1])]
}

/// `n` from `e`: the counter-clockwise quarter turn `(x, z) -> (-z, x)`.
fn quarter_turn(arena: &mut Arena, e: [ExprId; 2]) -> [ExprId; 2] {
    [arena.neg(e[1]), e[0]]
}

impl Mechanics {
    /// Derive every term of `desc`, interning its symbols in `arena`. Symbol names: the
    /// coordinate names, `<coordinate>_dot`, `<coordinate>_ddot`, the driven names, the
    /// parameter names, the contact force names, the actuator names and `F_s`.
    pub fn derive(desc: &Description, arena: &mut Arena) -> Result<Mechanics, ExprError> {
        let sym = |arena: &mut Arena, name: &str| {
            let e = arena.symbol(name);
            arena.as_symbol(e).expect("a symbol node")
        };
        let symbols = Symbols {
            q: desc.coordinates.iter().map(|c| sym(arena, c)).collect(),
            qd: desc
                .coordinates
                .iter()
                .map(|c| sym(arena, &format!("{c}_dot")))
                .collect(),
            qdd: desc
                .coordinates
                .iter()
                .map(|c| sym(arena, &format!("{c}_ddot")))
                .collect(),
            driven: desc.driven.iter().map(|c| sym(arena, c)).collect(),
            params: desc.params.iter().map(|p| sym(arena, &p.name)).collect(),
            forces: desc
                .contacts
                .iter()
                .flat_map(|c| c.forces.iter())
                .map(|f| sym(arena, f))
                .collect(),
            actuators: desc.actuators.iter().map(|a| sym(arena, &a.name)).collect(),
            spring_force: match &desc.spine {
                Some(s) if s.form == SpringForm::Explicit => Some(sym(arena, "F_s")),
                _ => None,
            },
        };
        let s = &symbols;
        let coordinate = |arena: &Arena, c: Coordinate| match c {
            Coordinate::Generalized(i) => arena.symbol_expr(s.q[i]),
            Coordinate::Driven(i) => arena.symbol_expr(s.driven[i]),
        };
        let rate = |arena: &Arena, c: Coordinate| match c {
            Coordinate::Generalized(i) => Some(arena.symbol_expr(s.qd[i])),
            Coordinate::Driven(_) => None,
        };

        // Kinematics, parents first (the description orders the joints so).
        let world = Frame {
            origin: [arena.zero(); 2],
            e: [arena.one(), arena.zero()],
            n: [arena.zero(), arena.one()],
            omega: Some(arena.zero()),
        };
        let mut frames: Vec<Option<Frame>> = vec![None; desc.bodies.len()];
        for joint in &desc.joints {
            let parent = match joint.parent {
                None => world.clone(),
                Some(p) => frames[p].clone().expect("parents come first"),
            };
            let frame = match &joint.kind {
                JointType::Floating { coordinates } => {
                    let [x, z, theta] = coordinates.map(|i| arena.symbol_expr(s.q[i]));
                    let (c, sn) = (arena.cos(theta), arena.sin(theta));
                    let e = [c, arena.neg(sn)];
                    let thetad = arena.symbol_expr(s.qd[coordinates[2]]);
                    Frame {
                        origin: [x, z],
                        e,
                        n: quarter_turn(arena, e),
                        omega: Some(arena.neg(thetad)),
                    }
                }
                JointType::Revolute {
                    coordinate: c,
                    origin,
                    zero_axis,
                    ccw,
                } => {
                    let o = [
                        origin[0].build(arena, &s.params)?,
                        origin[1].build(arena, &s.params)?,
                    ];
                    let offset = in_world(arena, &parent, o);
                    let angle = coordinate(arena, *c);
                    let cos = arena.cos(angle);
                    let sin = if *ccw {
                        arena.sin(angle)
                    } else {
                        let sine = arena.sin(angle);
                        arena.neg(sine)
                    };
                    // zero_axis rotated by the (signed) joint angle, in parent components.
                    let [z1, z2] = zero_axis.map(|v| arena.int(i64::from(v)));
                    let (z1c, z2s) = (arena.mul(z1, cos), arena.mul(z2, sin));
                    let (z1s, z2c) = (arena.mul(z1, sin), arena.mul(z2, cos));
                    let local = [arena.sub(z1c, z2s), arena.add(z1s, z2c)];
                    let e = in_world(arena, &parent, local);
                    let omega = match (parent.omega, rate(arena, *c)) {
                        (Some(w), Some(r)) => {
                            let r = if *ccw { r } else { arena.neg(r) };
                            Some(arena.add(w, r))
                        }
                        _ => None,
                    };
                    Frame {
                        origin: add2(arena, parent.origin, offset),
                        e,
                        n: quarter_turn(arena, e),
                        omega,
                    }
                }
                JointType::Prismatic {
                    coordinate: c,
                    origin,
                    axis,
                } => {
                    let d = coordinate(arena, *c);
                    let mut local = [arena.zero(); 2];
                    for k in 0..2 {
                        let o = origin[k].build(arena, &s.params)?;
                        let a = arena.int(i64::from(axis[k]));
                        let slide = arena.mul(a, d);
                        local[k] = arena.add(o, slide);
                    }
                    let offset = in_world(arena, &parent, local);
                    let omega = match rate(arena, *c) {
                        Some(_) => parent.omega,
                        None => None,
                    };
                    Frame {
                        origin: add2(arena, parent.origin, offset),
                        e: parent.e,
                        n: parent.n,
                        omega,
                    }
                }
            };
            frames[joint.child] = Some(frame);
        }
        let frames: Vec<Frame> = frames
            .into_iter()
            .map(|f| f.expect("every body has a joint (validated)"))
            .collect();

        // CoMs, points, energies.
        let g = desc.gravity.build(arena, &s.params)?;
        let half = arena.constant(Rational::new(1, 2)?);
        let mut com = Vec::with_capacity(desc.bodies.len());
        let mut kinetic_terms = Vec::new();
        let mut potential_terms = Vec::new();
        let mut masses = Vec::with_capacity(desc.bodies.len());
        for (body, frame) in desc.bodies.iter().zip(&frames) {
            let Some(inertial) = &body.inertial else {
                com.push(frame.origin);
                masses.push(None);
                continue;
            };
            let c = [
                inertial.com[0].build(arena, &s.params)?,
                inertial.com[1].build(arena, &s.params)?,
            ];
            let offset = in_world(arena, frame, c);
            let p = add2(arena, frame.origin, offset);
            let m = inertial.mass.build(arena, &s.params)?;
            let inertia = inertial.inertia.build(arena, &s.params)?;
            let v = p.map(|x| time_derivative(arena, x, &s.q, &s.qd));
            let v2 = {
                let a = arena.square(v[0]);
                let b = arena.square(v[1]);
                arena.add(a, b)
            };
            let omega = frame
                .omega
                .expect("massive bodies are not below driven joints (validated)");
            let w2 = arena.square(omega);
            let translational = arena.product(&[half, m, v2]);
            let rotational = arena.product(&[half, inertia, w2]);
            kinetic_terms.push(translational);
            kinetic_terms.push(rotational);
            potential_terms.push(arena.product(&[m, g, p[1]]));
            com.push(p);
            masses.push(Some(m));
        }
        let kinetic_raw = arena.sum(&kinetic_terms);
        let gravity_potential_raw = arena.sum(&potential_terms);

        let mut points: Vec<[ExprId; 2]> = Vec::with_capacity(desc.points.len());
        for point in &desc.points {
            let frame = &frames[point.body];
            let at = [
                point.at[0].build(arena, &s.params)?,
                point.at[1].build(arena, &s.params)?,
            ];
            let offset = in_world(arena, frame, at);
            let p = add2(arena, frame.origin, offset);
            points.push(arena.canonical_many(&p)?.try_into().expect("two"));
        }

        // Spine potential.
        let spring_potential_raw = match &desc.spine {
            Some(spine) => {
                let c = arena.symbol_expr(s.q[spine.coordinate]);
                let k = arena.symbol_expr(s.params[spine.stiffness]);
                let rest = arena.symbol_expr(s.params[spine.rest]);
                let stretch = arena.sub(c, rest);
                let sq = arena.square(stretch);
                arena.product(&[half, k, sq])
            }
            None => arena.zero(),
        };

        // Euler–Lagrange terms.
        let n = s.q.len();
        let mut momentum = Vec::with_capacity(n);
        for &qdi in &s.qd {
            momentum.push(arena.diff(kinetic_raw, qdi));
        }
        let mut m_raw = Vec::with_capacity(n * n);
        for p in &momentum {
            for &qdj in &s.qd {
                m_raw.push(arena.diff(*p, qdj));
            }
        }
        let m_flat = arena.canonical_many(&m_raw)?;
        let mass_matrix: Vec<Vec<ExprId>> = m_flat.chunks(n).map(<[ExprId]>::to_vec).collect();
        // T rebuilt from the canonical M (T is exactly quadratic in Qd), so b is built
        // from compact terms: p_i = (M Qd)_i, T = 1/2 Qd^T M Qd.
        let qd_exprs: Vec<ExprId> = s.qd.iter().map(|&v| arena.symbol_expr(v)).collect();
        let mut p_terms = Vec::with_capacity(n);
        for row in &mass_matrix {
            let terms: Vec<ExprId> = row
                .iter()
                .zip(&qd_exprs)
                .map(|(&mij, &v)| arena.mul(mij, v))
                .collect();
            p_terms.push(arena.sum(&terms));
        }
        let t_terms: Vec<ExprId> = p_terms
            .iter()
            .zip(&qd_exprs)
            .map(|(&p, &v)| arena.mul(p, v))
            .collect();
        let twice_t = arena.sum(&t_terms);
        let kinetic_quadratic = arena.mul(half, twice_t);
        let mut bias_raw = Vec::with_capacity(n);
        for (&p_i, &q_i) in p_terms.iter().zip(&s.q) {
            let mdot_qd = time_derivative(arena, p_i, &s.q, &s.qd);
            let dt_dq = arena.diff(kinetic_quadratic, q_i);
            let mut b = arena.sub(mdot_qd, dt_dq);
            if matches!(&desc.spine, Some(sp) if sp.form == SpringForm::Implicit) {
                let dvs = arena.diff(spring_potential_raw, q_i);
                b = arena.add(b, dvs);
            }
            bias_raw.push(b);
        }
        let bias = arena.canonical_many(&bias_raw)?;
        let gravity_raw: Vec<ExprId> =
            s.q.iter()
                .map(|&qi| arena.diff(gravity_potential_raw, qi))
                .collect();
        let gravity = arena.canonical_many(&gravity_raw)?;

        // Contacts.
        let mut contact_jacobians = Vec::with_capacity(desc.contacts.len());
        let mut contact_bias = Vec::with_capacity(desc.contacts.len());
        for contact in &desc.contacts {
            let p: [ExprId; 2] = points[contact.point];
            let mut rows: [Vec<ExprId>; 2] = [Vec::new(), Vec::new()];
            let mut bias_pair = [arena.zero(); 2];
            for axis in 0..2 {
                let raw: Vec<ExprId> = s.q.iter().map(|&qi| arena.diff(p[axis], qi)).collect();
                rows[axis] = arena.canonical_many(&raw)?;
                // Jdot Qd = d/dt (J Qd) at fixed Qdd = sum_k d(J Qd)/dQ_k Qd_k.
                let jqd = time_derivative(arena, p[axis], &s.q, &s.qd);
                let jdot_qd = time_derivative(arena, jqd, &s.q, &s.qd);
                bias_pair[axis] = arena.canonical(jdot_qd)?;
            }
            contact_jacobians.push(rows);
            contact_bias.push(bias_pair);
        }

        // Torso centre.
        let torso = match &desc.torso {
            None => None,
            Some(t) => {
                let mut centre = [arena.zero(); 2];
                for axis in 0..2 {
                    let terms: Vec<ExprId> = match t.centre {
                        TorsoCentre::Midpoint => t.bodies.iter().map(|&b| com[b][axis]).collect(),
                        TorsoCentre::Mass => t
                            .bodies
                            .iter()
                            .map(|&b| {
                                arena.mul(masses[b].expect("torso bodies have mass"), com[b][axis])
                            })
                            .collect(),
                    };
                    let total = arena.sum(&terms);
                    let weight = match t.centre {
                        TorsoCentre::Midpoint => arena.int(t.bodies.len() as i64),
                        TorsoCentre::Mass => {
                            let ms: Vec<ExprId> =
                                t.bodies.iter().map(|&b| masses[b].expect("mass")).collect();
                            arena.sum(&ms)
                        }
                    };
                    centre[axis] = arena.div(total, weight);
                }
                let v = centre.map(|c| time_derivative(arena, c, &s.q, &s.qd));
                let all = arena.canonical_many(&[centre[0], centre[1], v[0], v[1]])?;
                Some([all[0], all[1], all[2], all[3]])
            }
        };

        let energies = arena.canonical_many(&[
            kinetic_quadratic,
            gravity_potential_raw,
            spring_potential_raw,
        ])?;
        let com = com
            .iter()
            .map(|c| arena.canonical_many(c).map(|v| [v[0], v[1]]))
            .collect::<Result<Vec<_>, _>>()?;
        arena.check()?;
        Ok(Mechanics {
            symbols,
            frames,
            com,
            points,
            kinetic: energies[0],
            gravity_potential: energies[1],
            spring_potential: energies[2],
            mass_matrix,
            bias,
            gravity,
            contact_jacobians,
            contact_bias,
            torso,
        })
    }
}
