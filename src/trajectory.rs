//! A jump's trajectory in physical terms (per node and per interval), decoded from and
//! encoded into the NLP's decision vector.

use crate::assembly::Arg;
use crate::transcription::Jump;
use generated::blocks;

/// States per node, inputs per interval (SI units, radians).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Node times (s), `N + 1` of them (the decision vector's own under the free-times variant).
    pub time: Vec<f64>,
    /// `Q_k`, `Qd_k`, `q_k` per node.
    pub q_body: Vec<Vec<f64>>,
    pub qd_body: Vec<Vec<f64>>,
    pub q_legs: Vec<[f64; 4]>,
    /// `[F_fx, F_fz, F_hx, F_hz]` per interval (N; absent forces are 0).
    pub forces: Vec<[f64; 4]>,
    /// `F_s` per interval (N; 0 without a spine).
    pub spring_force: Vec<f64>,
    /// Accelerations at each interval's first and last node.
    pub qdd_start: Vec<Vec<f64>>,
    pub qdd_end: Vec<Vec<f64>>,
    /// `[k_s, l_rest]` (models with a spine).
    pub spring: Option<[f64; 2]>,
    /// Takeoff CoM velocity (m/s) as the NLP's auxiliary variables.
    pub vx: f64,
    pub vz: f64,
}

fn arg(x: &[f64], a: Arg) -> f64 {
    match a {
        Arg::Var(i) => x[i],
        Arg::Const(v) => v,
    }
}

impl Jump {
    /// The trajectory held in decision vector `x`.
    pub fn decode(&self, x: &[f64]) -> Trajectory {
        let l = &self.layout;
        let pick = |v: &[usize]| v.iter().map(|&i| x[i]).collect::<Vec<f64>>();
        Trajectory {
            time: self.node_times(x),
            q_body: l.nodes.iter().map(|n| pick(&n.q_body)).collect(),
            qd_body: l.nodes.iter().map(|n| pick(&n.qd_body)).collect(),
            q_legs: l.nodes.iter().map(|n| n.q_legs.map(|i| x[i])).collect(),
            forces: l
                .intervals
                .iter()
                .map(|iv| iv.forces.map(|a| arg(x, a)))
                .collect(),
            spring_force: l
                .intervals
                .iter()
                .map(|iv| iv.spring_force.map_or(0.0, |i| x[i]))
                .collect(),
            qdd_start: l.intervals.iter().map(|iv| pick(&iv.qdd_start)).collect(),
            qdd_end: l.intervals.iter().map(|iv| pick(&iv.qdd_end)).collect(),
            spring: l.spring.map(|s| s.map(|a| arg(x, a))),
            vx: x[l.vx],
            vz: x[l.vz],
        }
    }

    /// The decision vector of a trajectory (the inverse of [`Jump::decode`]; constants of the
    /// layout are not stored).
    pub fn encode(&self, t: &Trajectory) -> Vec<f64> {
        let l = &self.layout;
        let mut x = vec![0.0; l.n_variables];
        let mut put = |a: Arg, v: f64| {
            if let Arg::Var(i) = a {
                x[i] = v;
            }
        };
        for (k, n) in l.nodes.iter().enumerate() {
            for (i, &v) in n.q_body.iter().enumerate() {
                put(Arg::Var(v), t.q_body[k][i]);
            }
            for (i, &v) in n.qd_body.iter().enumerate() {
                put(Arg::Var(v), t.qd_body[k][i]);
            }
            for (i, &v) in n.q_legs.iter().enumerate() {
                put(Arg::Var(v), t.q_legs[k][i]);
            }
        }
        for (k, iv) in l.intervals.iter().enumerate() {
            for (i, &a) in iv.forces.iter().enumerate() {
                put(a, t.forces[k][i]);
            }
            if let Some(v) = iv.spring_force {
                put(Arg::Var(v), t.spring_force[k]);
            }
            for (i, &v) in iv.qdd_start.iter().enumerate() {
                put(Arg::Var(v), t.qdd_start[k][i]);
            }
            for (i, &v) in iv.qdd_end.iter().enumerate() {
                put(Arg::Var(v), t.qdd_end[k][i]);
            }
        }
        if let (Some(s), Some(v)) = (l.spring, t.spring) {
            put(s[0], v[0]);
            put(s[1], v[1]);
        }
        put(Arg::Var(l.vx), t.vx);
        put(Arg::Var(l.vz), t.vz);
        x
    }

    /// Evaluate generated function `function` on plain values given per block.
    pub fn call(&self, function: usize, given: &[(&str, &[f64])]) -> Vec<f64> {
        let f = &self.model.info().functions[function];
        let mut args = vec![0.0; f.n_args];
        for b in f.blocks {
            if let Some((_, v)) = given.iter().find(|(n, _)| *n == b.name) {
                args[b.offset..b.offset + b.len()].copy_from_slice(&v[..b.len()]);
            }
        }
        let mut out = vec![0.0; f.outputs.len()];
        self.model.eval(function, &args, &self.params, &mut out);
        out
    }

    /// The spring design `[k_s, l_rest]` of a trajectory as a block value.
    pub fn spring_values(&self, t: &Trajectory) -> Vec<f64> {
        t.spring.map(|s| s.to_vec()).unwrap_or_default()
    }

    /// Dynamics residual `M Qdd + b + g - J^T F - S F_s` with the generated function.
    #[allow(clippy::too_many_arguments)]
    pub fn dynamics_residual(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        q_legs: &[f64; 4],
        forces: &[f64; 4],
        f_s: f64,
        spring: &[f64],
    ) -> Vec<f64> {
        self.call(
            self.functions.dynamics,
            &[
                (blocks::Q, q),
                (blocks::QD, qd),
                (blocks::QDD, qdd),
                (blocks::LEG_ANGLES, q_legs),
                (blocks::CONTACT_FORCES, forces),
                (blocks::SPRING_FORCE, &[f_s]),
                (blocks::SPRING, spring),
            ],
        )
    }

    /// Accelerations solving the model's dynamics at a state under an input (generated `M`).
    #[allow(clippy::too_many_arguments)]
    pub fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        q_legs: &[f64; 4],
        forces: &[f64; 4],
        f_s: f64,
        spring: &[f64],
    ) -> Vec<f64> {
        let n = q.len();
        let zero = vec![0.0; n];
        let r = self.dynamics_residual(q, qd, &zero, q_legs, forces, f_s, spring);
        let mut m = vec![0.0; n * n];
        self.model.mass_matrix(q, &self.params, &mut m);
        let m = nalgebra::DMatrix::from_row_slice(n, n, &m);
        let rhs = -nalgebra::DVector::from_column_slice(&r);
        match m.lu().solve(&rhs) {
            Some(a) => a.iter().copied().collect(),
            None => zero,
        }
    }

    /// Set every interval's accelerations from its states and input (so that a guess
    /// satisfies the dynamics rows exactly).
    pub fn fill_accelerations(&self, t: &mut Trajectory) {
        let spring = self.spring_values(t);
        for k in 0..t.forces.len() {
            t.qdd_start[k] = self.accelerations(
                &t.q_body[k],
                &t.qd_body[k],
                &t.q_legs[k],
                &t.forces[k],
                t.spring_force[k],
                &spring,
            );
            t.qdd_end[k] = self.accelerations(
                &t.q_body[k + 1],
                &t.qd_body[k + 1],
                &t.q_legs[k + 1],
                &t.forces[k],
                t.spring_force[k],
                &spring,
            );
        }
    }
}
