//! Reference physics written by hand from `shared/spec/standing-jump.md` and the paper's
//! matrices, independent of the model files and the generated code. The checker uses it to
//! re-evaluate a returned trajectory; tests compare the generated models against it.
//!
//! Three bodies are known: the rigid torso (`Q = [x, z, theta]`), the force-explicit hybrid
//! (`Q = [x_h, z_h, theta, l_s]`) and the revolute spine of `models/revolute.toml`
//! (`Q = [x_h, z_h, theta_h, phi]`, written from that file's comments: two half-bodies on a
//! mid-body pin, not from the paper). Units SI, pitches positive nose-down.
//!
//! The rigid and hybrid matrices are the paper's, typed in; the revolute's are assembled
//! from the half-bodies' velocity Jacobians (`M = sum m J_v^T J_v + I J_w^T J_w`,
//! `b = sum m J_v^T (Jdot_v Qd)`), a derivation of its own, so that neither shares code or
//! method with the model pipeline's symbolic Euler–Lagrange.

/// Which reduced body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    Rigid,
    Hybrid,
    /// Two half-bodies on a pin (`models/revolute.toml`): `phi` the fore half's pitch
    /// relative to the hind half's `theta_h`.
    Revolute,
}

/// The parameters the reference physics needs (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub m_b: f64,
    pub i_b: f64,
    pub l_b: f64,
    pub m_f: f64,
    pub m_h: f64,
    pub i_f: f64,
    pub i_h: f64,
    pub l_f: f64,
    pub l_h: f64,
    /// Thigh and shank lengths `[l_1, l_2, l_3, l_4]` (fore thigh, fore shank, hind thigh, hind shank).
    pub legs: [f64; 4],
    pub g: f64,
}

impl Params {
    /// The spec's table.
    pub fn spec() -> Params {
        Params {
            m_b: 22.5,
            i_b: 1.05,
            l_b: 0.8,
            m_f: 11.25,
            m_h: 11.25,
            i_f: 0.06,
            i_h: 0.06,
            l_f: 0.2,
            l_h: 0.2,
            legs: [0.34; 4],
            g: 9.81,
        }
    }

    /// Read the parameters from a model's named parameter list; missing ones keep the spec's value.
    pub fn from_named(names: &[&str], values: &[f64]) -> Params {
        let mut p = Params::spec();
        for (n, v) in names.iter().zip(values) {
            let v = *v;
            match *n {
                "m_B" => p.m_b = v,
                "I_B" => p.i_b = v,
                "l_B" => p.l_b = v,
                "m_f" => p.m_f = v,
                "m_h" => p.m_h = v,
                "I_f" => p.i_f = v,
                "I_h" => p.i_h = v,
                "l_f" => p.l_f = v,
                "l_h" => p.l_h = v,
                "l_1" => p.legs[0] = v,
                "l_2" => p.legs[1] = v,
                "l_3" => p.legs[2] = v,
                "l_4" => p.legs[3] = v,
                "g" => p.g = v,
                _ => {}
            }
        }
        p
    }
}

/// Body axis `e(theta) = (cos theta, -sin theta)`.
pub fn axis(theta: f64) -> [f64; 2] {
    [theta.cos(), -theta.sin()]
}

/// A segment direction at body-frame angle `phi` on a body pitched `theta`:
/// `(sin(phi - theta), -cos(phi - theta))`.
fn segment(phi: f64, theta: f64) -> [f64; 2] {
    [(phi - theta).sin(), -(phi - theta).cos()]
}

/// `d e(theta) / d theta = (-sin theta, -cos theta)`.
fn axis_derivative(theta: f64) -> [f64; 2] {
    [-theta.sin(), -theta.cos()]
}

fn add(a: [f64; 2], s: f64, b: [f64; 2]) -> [f64; 2] {
    [a[0] + s * b[0], a[1] + s * b[1]]
}

/// The generalized force of the force `f` at `point` on a coordinate that turns everything
/// beyond `pivot` nose-down (clockwise) about it: the moment `f_x r_z - f_z r_x`.
fn moment(f: [f64; 2], point: [f64; 2], pivot: [f64; 2]) -> f64 {
    f[0] * (point[1] - pivot[1]) - f[1] * (point[0] - pivot[0])
}

/// The revolute body's half-bodies: the pin, the fore half's CoM and the Jacobians of the
/// fore CoM's velocity with respect to `theta_h` and `phi` (the hind CoM's is `[I 0]`).
struct Halves {
    pin: [f64; 2],
    fore_com: [f64; 2],
    d_theta: [f64; 2],
    d_phi: [f64; 2],
}

impl Halves {
    fn new(p: &Params, q: &[f64]) -> Halves {
        let (th, tf) = (q[2], q[2] + q[3]);
        let pin = add(Body::base(q), p.l_h / 2.0, axis(th));
        let d_phi = {
            let d = axis_derivative(tf);
            [p.l_f / 2.0 * d[0], p.l_f / 2.0 * d[1]]
        };
        let d_theta = add(d_phi, p.l_h / 2.0, axis_derivative(th));
        Halves {
            pin,
            fore_com: add(pin, p.l_f / 2.0, axis(tf)),
            d_theta,
            d_phi,
        }
    }

    /// Row `d` (0 = x, 1 = z) of the fore CoM's velocity Jacobian with respect to
    /// `[x_h, z_h, theta_h, phi]`.
    fn jacobian_row(&self, d: usize) -> [f64; 4] {
        let mut row = [0.0; 4];
        row[d] = 1.0;
        row[2] = self.d_theta[d];
        row[3] = self.d_phi[d];
        row
    }

    /// The fore CoM's velocity `J_v Qd`.
    fn fore_velocity(&self, qd: &[f64]) -> [f64; 2] {
        [0, 1].map(|d| {
            let row = self.jacobian_row(d);
            (0..4).map(|i| row[i] * qd[i]).sum()
        })
    }

    /// `Jdot_v Qd` of the fore CoM: the centripetal accelerations of its two arms,
    /// `-(l_h/2) thetadot_h^2 e(theta_h) - (l_f/2) (thetadot_h + phidot)^2 e(theta_f)`.
    fn velocity_product(p: &Params, q: &[f64], qd: &[f64]) -> [f64; 2] {
        let (wh, wf) = (qd[2], qd[2] + qd[3]);
        let a = add([0.0; 2], -p.l_h / 2.0 * wh * wh, axis(q[2]));
        add(a, -p.l_f / 2.0 * wf * wf, axis(q[2] + q[3]))
    }
}

/// Positions of one leg's hip, knee, foot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPoints {
    pub hip: [f64; 2],
    pub knee: [f64; 2],
    pub foot: [f64; 2],
}

impl Body {
    /// Number of coordinates.
    pub fn n(self) -> usize {
        match self {
            Body::Rigid => 3,
            Body::Hybrid | Body::Revolute => 4,
        }
    }

    /// The pitch each leg hangs from, `[fore, hind]`: the torso's, or (revolute) each half's.
    fn leg_pitches(self, q: &[f64]) -> [f64; 2] {
        match self {
            Body::Rigid | Body::Hybrid => [q[2], q[2]],
            Body::Revolute => [q[2] + q[3], q[2]],
        }
    }

    /// The body whose coordinates have these names, if the reference knows it.
    pub fn from_coordinates(names: &[&str]) -> Option<Body> {
        match names {
            ["x", "z", "theta"] => Some(Body::Rigid),
            ["x_h", "z_h", "theta", "l_s"] => Some(Body::Hybrid),
            ["x_h", "z_h", "theta_h", "phi"] => Some(Body::Revolute),
            _ => None,
        }
    }

    /// The point the legs' contact moments are taken about (`p` or `p_h`) = `(Q_0, Q_1)`.
    fn base(q: &[f64]) -> [f64; 2] {
        [q[0], q[1]]
    }

    /// Fore and hind hip positions.
    pub fn hips(self, p: &Params, q: &[f64]) -> ([f64; 2], [f64; 2]) {
        let e = axis(q[2]);
        let base = Body::base(q);
        match self {
            Body::Rigid => (add(base, p.l_b / 2.0, e), add(base, -p.l_b / 2.0, e)),
            Body::Hybrid => (add(base, q[3] + p.l_f / 2.0, e), add(base, -p.l_h / 2.0, e)),
            Body::Revolute => (
                add(Halves::new(p, q).pin, p.l_f, axis(q[2] + q[3])),
                add(base, -p.l_h / 2.0, e),
            ),
        }
    }

    /// Both legs' points: `[fore, hind]`.
    pub fn legs(self, p: &Params, q: &[f64], q_legs: &[f64; 4]) -> [LegPoints; 2] {
        let (hf, hh) = self.hips(p, q);
        let [th_f, th_h] = self.leg_pitches(q);
        let leg = |hip: [f64; 2], th: f64, qh: f64, qk: f64, l1: f64, l2: f64| {
            let knee = add(hip, l1, segment(qh, th));
            let foot = add(knee, l2, segment(qh + qk, th));
            LegPoints { hip, knee, foot }
        };
        [
            leg(hf, th_f, q_legs[0], q_legs[1], p.legs[0], p.legs[1]),
            leg(hh, th_h, q_legs[2], q_legs[3], p.legs[2], p.legs[3]),
        ]
    }

    /// Joint torques `tau = -J_{c,q}^T F` of both legs, `[tau_1..tau_4]` (N m).
    pub fn joint_torques(
        self,
        p: &Params,
        q: &[f64],
        q_legs: &[f64; 4],
        forces: &[f64; 4],
    ) -> [f64; 4] {
        let pitches = self.leg_pitches(q);
        let mut tau = [0.0; 4];
        for leg in 0..2 {
            let th = pitches[leg];
            let (qh, qk) = (q_legs[2 * leg], q_legs[2 * leg + 1]);
            let (l1, l2) = (p.legs[2 * leg], p.legs[2 * leg + 1]);
            let f = [forces[2 * leg], forces[2 * leg + 1]];
            // d segment(phi)/d phi = (cos(phi - theta), sin(phi - theta)).
            let d1 = [(qh - th).cos(), (qh - th).sin()];
            let d2 = [(qh + qk - th).cos(), (qh + qk - th).sin()];
            let dk = [l2 * d2[0], l2 * d2[1]];
            let dh = [l1 * d1[0] + dk[0], l1 * d1[1] + dk[1]];
            tau[2 * leg] = -(f[0] * dh[0] + f[1] * dh[1]);
            tau[2 * leg + 1] = -(f[0] * dk[0] + f[1] * dk[1]);
        }
        tau
    }

    /// Mass matrix (row-major `n x n`): the paper's `M_r` / `M_s`.
    pub fn mass_matrix(self, p: &Params, q: &[f64]) -> Vec<f64> {
        match self {
            Body::Rigid => vec![p.m_b, 0.0, 0.0, 0.0, p.m_b, 0.0, 0.0, 0.0, p.i_b],
            Body::Hybrid => {
                let (s, c, l) = (q[2].sin(), q[2].cos(), q[3]);
                let (mf, mb, ib) = (p.m_f, p.m_f + p.m_h, p.i_f + p.i_h);
                vec![
                    mb,
                    0.0,
                    -mf * s * l,
                    mf * c, //
                    0.0,
                    mb,
                    -mf * c * l,
                    -mf * s, //
                    -mf * s * l,
                    -mf * c * l,
                    mf * l * l + ib,
                    0.0, //
                    mf * c,
                    -mf * s,
                    0.0,
                    mf,
                ]
            }
            Body::Revolute => {
                let h = Halves::new(p, q);
                let mut m = vec![0.0; 16];
                m[0] = p.m_h;
                m[5] = p.m_h;
                m[10] = p.i_h + p.i_f;
                m[11] = p.i_f;
                m[14] = p.i_f;
                m[15] = p.i_f;
                for d in 0..2 {
                    let row = h.jacobian_row(d);
                    for i in 0..4 {
                        for j in 0..4 {
                            m[i * 4 + j] += p.m_f * row[i] * row[j];
                        }
                    }
                }
                m
            }
        }
    }

    /// `b(Q, Qd)` (the force-explicit form: no spring term).
    pub fn bias(self, p: &Params, q: &[f64], qd: &[f64]) -> Vec<f64> {
        match self {
            Body::Rigid => vec![0.0; 3],
            Body::Hybrid => {
                let (s, c, l) = (q[2].sin(), q[2].cos(), q[3]);
                let (thd, ld) = (qd[2], qd[3]);
                let mf = p.m_f;
                vec![
                    -mf * thd * (2.0 * s * ld + c * l * thd),
                    mf * s * l * thd * thd - 2.0 * mf * c * ld * thd,
                    2.0 * mf * ld * l * thd,
                    -mf * l * thd * thd,
                ]
            }
            Body::Revolute => {
                let h = Halves::new(p, q);
                let a = Halves::velocity_product(p, q, qd);
                let mut b = vec![0.0; 4];
                for d in 0..2 {
                    for (bi, ji) in b.iter_mut().zip(h.jacobian_row(d)) {
                        *bi += p.m_f * ji * a[d];
                    }
                }
                b
            }
        }
    }

    /// `g(Q)`.
    pub fn gravity(self, p: &Params, q: &[f64]) -> Vec<f64> {
        match self {
            Body::Rigid => vec![0.0, p.g * p.m_b, 0.0],
            Body::Hybrid => {
                let mf = p.m_f;
                let mb = p.m_f + p.m_h;
                vec![
                    0.0,
                    p.g * mb,
                    -p.g * mf * q[2].cos() * q[3],
                    -p.g * mf * q[2].sin(),
                ]
            }
            Body::Revolute => {
                let fore = Halves::new(p, q).jacobian_row(1);
                let mut g = vec![0.0, p.g * p.m_h, 0.0, 0.0];
                for (gi, ji) in g.iter_mut().zip(fore) {
                    *gi += p.g * p.m_f * ji;
                }
                g
            }
        }
    }

    /// Generalized force of the contact forces at the feet of `q_legs` and the spine force.
    pub fn generalized_force(
        self,
        p: &Params,
        q: &[f64],
        q_legs: &[f64; 4],
        forces: &[f64; 4],
        f_s: f64,
    ) -> Vec<f64> {
        let legs = self.legs(p, q, q_legs);
        let base = Body::base(q);
        let e = axis(q[2]);
        let mut out = vec![0.0; self.n()];
        for (i, leg) in legs.iter().enumerate() {
            let f = [forces[2 * i], forces[2 * i + 1]];
            out[0] += f[0];
            out[1] += f[1];
            out[2] += moment(f, leg.foot, base);
            if i == 0 {
                match self {
                    Body::Rigid => {}
                    Body::Hybrid => out[3] += f[0] * e[0] + f[1] * e[1],
                    Body::Revolute => out[3] += moment(f, leg.foot, Halves::new(p, q).pin),
                }
            }
        }
        if self != Body::Rigid {
            out[3] += f_s;
        }
        out
    }

    /// Accelerations `M^-1 (F - b - g)`.
    pub fn acceleration(
        self,
        p: &Params,
        q: &[f64],
        qd: &[f64],
        q_legs: &[f64; 4],
        forces: &[f64; 4],
        f_s: f64,
    ) -> Vec<f64> {
        let n = self.n();
        let m = nalgebra::DMatrix::from_row_slice(n, n, &self.mass_matrix(p, q));
        let f = self.generalized_force(p, q, q_legs, forces, f_s);
        let b = self.bias(p, q, qd);
        let g = self.gravity(p, q);
        let rhs = nalgebra::DVector::from_iterator(n, (0..n).map(|i| f[i] - b[i] - g[i]));
        let a = m
            .lu()
            .solve(&rhs)
            .unwrap_or_else(|| nalgebra::DVector::from_element(n, f64::NAN));
        a.iter().copied().collect()
    }

    /// Torso CoM position and velocity `[p_cx, p_cz, v_cx, v_cz]` (hybrid: `p_h + (l_s/2) e`;
    /// revolute: the midpoint of the half-bodies' CoMs, as its model file defines it).
    pub fn torso(self, p: &Params, q: &[f64], qd: &[f64]) -> [f64; 4] {
        match self {
            Body::Revolute => {
                let h = Halves::new(p, q);
                let vf = h.fore_velocity(qd);
                [
                    (q[0] + h.fore_com[0]) / 2.0,
                    (q[1] + h.fore_com[1]) / 2.0,
                    (qd[0] + vf[0]) / 2.0,
                    (qd[1] + vf[1]) / 2.0,
                ]
            }
            Body::Rigid => [q[0], q[1], qd[0], qd[1]],
            Body::Hybrid => {
                let (s, c, l) = (q[2].sin(), q[2].cos(), q[3]);
                [
                    q[0] + l / 2.0 * c,
                    q[1] - l / 2.0 * s,
                    qd[0] + qd[3] / 2.0 * c - l / 2.0 * s * qd[2],
                    qd[1] - qd[3] / 2.0 * s - l / 2.0 * c * qd[2],
                ]
            }
        }
    }

    /// Linear momentum of the whole torso (kg m/s): `m_B v` (rigid), `m_h v_h + m_f v_f`
    /// with `v_f = v_h + ldot_s e + l_s thetadot de/dtheta` (hybrid) or the fore half's CoM
    /// velocity (revolute). Written from the bodies' velocities, not from the mass matrix.
    pub fn linear_momentum(self, p: &Params, q: &[f64], qd: &[f64]) -> [f64; 2] {
        match self {
            Body::Rigid => [p.m_b * qd[0], p.m_b * qd[1]],
            Body::Hybrid => {
                let (s, c, l) = (q[2].sin(), q[2].cos(), q[3]);
                let (thd, ld) = (qd[2], qd[3]);
                // e = (c, -s), de/dtheta = (-s, -c).
                let vf = [qd[0] + ld * c - l * thd * s, qd[1] - ld * s - l * thd * c];
                [p.m_h * qd[0] + p.m_f * vf[0], p.m_h * qd[1] + p.m_f * vf[1]]
            }
            Body::Revolute => {
                let vf = Halves::new(p, q).fore_velocity(qd);
                [p.m_h * qd[0] + p.m_f * vf[0], p.m_h * qd[1] + p.m_f * vf[1]]
            }
        }
    }

    /// Kinetic energy `Qd^T M Qd / 2` and gravity potential (J).
    pub fn energy(self, p: &Params, q: &[f64], qd: &[f64]) -> (f64, f64) {
        let n = self.n();
        let m = self.mass_matrix(p, q);
        let mut t = 0.0;
        for i in 0..n {
            for j in 0..n {
                t += 0.5 * qd[i] * m[i * n + j] * qd[j];
            }
        }
        let v = match self {
            Body::Rigid => p.m_b * p.g * q[1],
            Body::Hybrid => p.g * (p.m_h * q[1] + p.m_f * (q[1] - q[3] * q[2].sin())),
            Body::Revolute => p.g * (p.m_h * q[1] + p.m_f * Halves::new(p, q).fore_com[1]),
        };
        (t, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generalized force equals `J^T F` from a finite difference of the foot positions,
    /// and the mass matrix is the Hessian of a kinetic energy written from the CoM velocities.
    #[test]
    fn generalized_force_is_the_foot_jacobian_transpose() {
        let p = Params::spec();
        let q = [0.1, 0.3, 0.2, 0.5];
        let ql = [0.3, 1.2, -0.2, -1.0];
        let f = [3.0, 40.0, -5.0, 60.0];
        for body in [Body::Hybrid, Body::Revolute] {
            foot_forces_match_finite_differences(body, &p, &q, &ql, &f);
        }
    }

    fn foot_forces_match_finite_differences(
        body: Body,
        p: &Params,
        q: &[f64; 4],
        ql: &[f64; 4],
        f: &[f64; 4],
    ) {
        let (p, q, ql, f) = (*p, *q, *ql, *f);
        let gf = body.generalized_force(&p, &q, &ql, &f, 0.0);
        let h = 1e-6;
        for i in 0..4 {
            let mut a = q;
            let mut b = q;
            a[i] += h;
            b[i] -= h;
            let (la, lb) = (body.legs(&p, &a, &ql), body.legs(&p, &b, &ql));
            let mut expect = 0.0;
            for leg in 0..2 {
                let d = [
                    (la[leg].foot[0] - lb[leg].foot[0]) / (2.0 * h),
                    (la[leg].foot[1] - lb[leg].foot[1]) / (2.0 * h),
                ];
                expect += f[2 * leg] * d[0] + f[2 * leg + 1] * d[1];
            }
            assert!(
                (gf[i] - expect).abs() < 1e-6,
                "{body:?} coordinate {i}: {} vs {expect}",
                gf[i]
            );
        }
    }

    /// The revolute body's kinetic energy from its mass matrix is the one written from the
    /// half-bodies' CoM velocities, and its `b + g` is what Lagrange's equation gives from
    /// that energy and the potential (by finite differences).
    #[test]
    fn revolute_mass_matrix_and_bias_follow_from_the_energy() {
        let p = Params {
            l_f: 0.4,
            l_h: 0.4,
            i_f: 0.075,
            i_h: 0.075,
            ..Params::spec()
        };
        let body = Body::Revolute;
        let q = [0.1, 0.4, -0.2, 0.5];
        let qd = [0.7, -0.3, 1.1, -2.0];
        // The fore CoM and its velocity written out, independently of `Halves`.
        let (a, b) = (p.l_h / 2.0, p.l_f / 2.0);
        let fore_z = |q: &[f64]| q[1] - a * q[2].sin() - b * (q[2] + q[3]).sin();
        let lagrangian = |q: &[f64], qd: &[f64]| {
            let (th, tf, wh, wf) = (q[2], q[2] + q[3], qd[2], qd[2] + qd[3]);
            let vf = [
                qd[0] - a * th.sin() * wh - b * tf.sin() * wf,
                qd[1] - a * th.cos() * wh - b * tf.cos() * wf,
            ];
            let t = 0.5 * p.m_h * (qd[0] * qd[0] + qd[1] * qd[1])
                + 0.5 * p.m_f * (vf[0] * vf[0] + vf[1] * vf[1])
                + 0.5 * p.i_h * qd[2] * qd[2]
                + 0.5 * p.i_f * (qd[2] + qd[3]).powi(2);
            t - p.g * (p.m_h * q[1] + p.m_f * fore_z(q))
        };
        let (t, v) = body.energy(&p, &q, &qd);
        assert!((t - v - lagrangian(&q, &qd)).abs() < 1e-12, "energy");
        // d/dt dL/dQd - dL/dQ at Qdd = 0 is b + g: along the free motion q + s qd.
        let e = 1e-3;
        let dl_dqd = |q: &[f64], qd: &[f64], i: usize| {
            let (mut a, mut b) = (qd.to_vec(), qd.to_vec());
            a[i] += e;
            b[i] -= e;
            (lagrangian(q, &a) - lagrangian(q, &b)) / (2.0 * e)
        };
        let bias = body.bias(&p, &q, &qd);
        let grav = body.gravity(&p, &q);
        for i in 0..4 {
            let ahead: Vec<f64> = (0..4).map(|j| q[j] + e * qd[j]).collect();
            let behind: Vec<f64> = (0..4).map(|j| q[j] - e * qd[j]).collect();
            let ddt = (dl_dqd(&ahead, &qd, i) - dl_dqd(&behind, &qd, i)) / (2.0 * e);
            let (mut a, mut b) = (q.to_vec(), q.to_vec());
            a[i] += e;
            b[i] -= e;
            let dl_dq = (lagrangian(&a, &qd) - lagrangian(&b, &qd)) / (2.0 * e);
            let want = ddt - dl_dq;
            assert!(
                (bias[i] + grav[i] - want).abs() < 1e-5 * (1.0 + want.abs()),
                "b + g [{i}]: {} vs {want}",
                bias[i] + grav[i]
            );
        }
    }

    #[test]
    fn hybrid_at_full_length_has_rigid_hip_spacing() {
        let p = Params::spec();
        let (hf, hh) = Body::Hybrid.hips(&p, &[0.0, 0.3, 0.0, 0.6]);
        assert!(((hf[0] - hh[0]) - p.l_b).abs() < 1e-12);
    }

    #[test]
    fn torques_are_minus_jq_transpose_f() {
        let p = Params::spec();
        let q = [0.0, 0.3, 0.1];
        let mut ql = [0.3, 1.2, -0.2, -1.0];
        let f = [3.0, 40.0, -5.0, 60.0];
        let tau = Body::Rigid.joint_torques(&p, &q, &ql, &f);
        let h = 1e-6;
        for j in 0..4 {
            let leg = j / 2;
            let base = ql;
            ql[j] += h;
            let a = Body::Rigid.legs(&p, &q, &ql)[leg].foot;
            ql[j] -= 2.0 * h;
            let b = Body::Rigid.legs(&p, &q, &ql)[leg].foot;
            ql = base;
            let expect = -(f[2 * leg] * (a[0] - b[0]) + f[2 * leg + 1] * (a[1] - b[1])) / (2.0 * h);
            assert!((tau[j] - expect).abs() < 1e-6);
        }
    }
}
