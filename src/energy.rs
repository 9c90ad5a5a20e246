//! Energetics of a jump (the spec's reported figures) and the energy audit.
//!
//! Motor work uses the joint torques at each interval's first node and forward-difference
//! joint speeds, as the constraints do: `E_m = sum |tau qdot| T_s`. The audit compares the
//! gain in mechanical energy of the body, `dE = dT + dV_g` from node 0 to takeoff, with what
//! went in: net motor work (torques averaged over each interval's nodes, the quadrature that
//! matches the trapezoidal rule) plus the work of the spine force. It also states the
//! discretization gaps that separate these from the reported figures: motor work with
//! first-node torques (the spec's `E_m`), and the spring potential released against the work
//! of a Hooke force held at each interval's first node; and the integrator's own balance with
//! the work of the generalized input forces `W_d = sum_k dQ_k . (F_k^start + F_k^end) / 2`.

use crate::trajectory::Trajectory;
use crate::transcription::Jump;
use generated::blocks;
use serde::Serialize;

/// Per-joint work (J): absolute, positive only, net.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointWork {
    pub absolute: f64,
    pub positive: f64,
    pub net: f64,
}

/// The energy audit (J unless noted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Audit {
    /// Gain of kinetic plus gravitational potential energy from node 0 to takeoff.
    pub delta_mechanical: f64,
    /// Net motor work (torques at each interval's first node, as reported in `E_m_net`).
    pub motor_work_net: f64,
    /// Net motor work with the torques averaged over each interval's two nodes (under the
    /// interval's force): the quadrature consistent with the trapezoidal rule.
    pub motor_work_trapezoid: f64,
    /// Spring energy released `V_s(0) - V_s(N)`.
    pub spring_released: f64,
    /// Work of the spine force as the dynamics apply it, `sum_k F_s,k (l_k+1 - l_k)`.
    pub spring_work: f64,
    /// `delta_mechanical - (motor_work_trapezoid + spring_work)`.
    pub residual: f64,
    /// `residual / delta_mechanical` (-).
    pub relative: f64,
    /// Work of the generalized input forces by the trapezoidal rule.
    pub integrator_work: f64,
    /// `(delta_mechanical - integrator_work) / delta_mechanical` (-): the integrator's own
    /// energy error.
    pub integrator_relative: f64,
    /// `(motor_work_trapezoid - motor_work_net) / delta_mechanical` (-): the discretization
    /// error of the reported motor work (torques held at the interval's first node).
    pub first_node_relative: f64,
    /// `(spring_work - spring_released) / delta_mechanical` (-): the discretization error of
    /// Hooke's law held at each interval's first node.
    pub spring_relative: f64,
}

/// The reported energy figures of a jump.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Energetics {
    /// Joint torques `[tau_1..tau_4]` per interval (N m), at the interval's first node.
    pub torques: Vec<[f64; 4]>,
    /// Joint speeds per interval (rad/s), forward differences.
    pub joint_speeds: Vec<[f64; 4]>,
    /// Work per joint.
    pub joints: [JointWork; 4],
    /// `E_m`: absolute motor work (J); positive-only and net sums.
    pub e_m: f64,
    pub e_m_positive: f64,
    pub e_m_net: f64,
    /// Spring preload energy `E_s = V_s(Q_0)` (J; 0 without a spine).
    pub e_s: f64,
    /// Kinetic energy at takeoff (J).
    pub e_k: f64,
    /// Conversion rate `E_k / (E_m + E_s)` (-).
    pub cvr: f64,
    pub audit: Audit,
}

impl Jump {
    /// `[T, V_g, V_s]` at a node from the generated `energy` function.
    fn node_energy(&self, t: &Trajectory, k: usize) -> [f64; 3] {
        let spring = self.spring_values(t);
        let e = self.call(
            self.functions.energy,
            &[
                (blocks::Q, &t.q_body[k]),
                (blocks::QD, &t.qd_body[k]),
                (blocks::SPRING, &spring),
            ],
        );
        [e[0], e[1], e.get(2).copied().unwrap_or(0.0)]
    }

    /// Generalized input force `J_c^T F + S F_s` at a configuration (from the generated
    /// dynamics residual at rest: `g - dynamics(Q, 0, 0, q, F, F_s)`).
    fn input_force(
        &self,
        q: &[f64],
        q_legs: &[f64; 4],
        forces: &[f64; 4],
        f_s: f64,
        spring: &[f64],
    ) -> Vec<f64> {
        let n = q.len();
        let zero = vec![0.0; n];
        let r = self.dynamics_residual(q, &zero, &zero, q_legs, forces, f_s, spring);
        let rest = self.dynamics_residual(q, &zero, &zero, q_legs, &[0.0; 4], 0.0, spring);
        // rest = b(Q, 0) + g(Q) (+ implicit spring); the difference is -(J^T F + S F_s).
        r.iter().zip(&rest).map(|(a, b)| b - a).collect()
    }

    /// Energetics and audit of a trajectory.
    pub fn energetics(&self, t: &Trajectory) -> Energetics {
        let spring = self.spring_values(t);
        let n_int = t.forces.len();
        let mut torques = Vec::with_capacity(n_int);
        let mut speeds = Vec::with_capacity(n_int);
        let mut joints = [JointWork {
            absolute: 0.0,
            positive: 0.0,
            net: 0.0,
        }; 4];
        let mut integrator_work = 0.0;
        let mut motor_trapezoid = 0.0;
        let mut spring_work = 0.0;
        for k in 0..n_int {
            let tau = self.call(
                self.functions.joint_torques,
                &[
                    (blocks::Q, &t.q_body[k]),
                    (blocks::LEG_ANGLES, &t.q_legs[k]),
                    (blocks::CONTACT_FORCES, &t.forces[k]),
                ],
            );
            let tau: [f64; 4] = std::array::from_fn(|j| tau[j]);
            // The interval's own step (the free-times variant stretches the phases).
            let ts = t.time[k + 1] - t.time[k];
            let qd: [f64; 4] = std::array::from_fn(|j| (t.q_legs[k + 1][j] - t.q_legs[k][j]) / ts);
            for j in 0..4 {
                let w = tau[j] * qd[j] * ts;
                joints[j].absolute += w.abs();
                joints[j].positive += w.max(0.0);
                joints[j].net += w;
            }
            let tau_end = self.call(
                self.functions.joint_torques,
                &[
                    (blocks::Q, &t.q_body[k + 1]),
                    (blocks::LEG_ANGLES, &t.q_legs[k + 1]),
                    (blocks::CONTACT_FORCES, &t.forces[k]),
                ],
            );
            for j in 0..4 {
                motor_trapezoid += 0.5 * (tau[j] + tau_end[j]) * qd[j] * ts;
            }
            if let Some(sp) = self.spine {
                let c = sp.coordinate;
                let (la, lb) = (t.q_body[k][c], t.q_body[k + 1][c]);
                match (sp.implicit, t.spring) {
                    // Implicit form: the potential's force at both nodes (exact for Hooke).
                    (true, Some([k_s, l_rest])) if self.schedule.spring_interval(k) => {
                        let w = 0.5 * k_s * ((l_rest - la) + (l_rest - lb)) * (lb - la);
                        spring_work += w;
                        integrator_work += w;
                    }
                    _ => spring_work += t.spring_force[k] * (lb - la),
                }
            }
            torques.push(tau);
            speeds.push(qd);
            let fa = self.input_force(
                &t.q_body[k],
                &t.q_legs[k],
                &t.forces[k],
                t.spring_force[k],
                &spring,
            );
            let fb = self.input_force(
                &t.q_body[k + 1],
                &t.q_legs[k + 1],
                &t.forces[k],
                t.spring_force[k],
                &spring,
            );
            for i in 0..fa.len() {
                integrator_work += (t.q_body[k + 1][i] - t.q_body[k][i]) * 0.5 * (fa[i] + fb[i]);
            }
        }
        let e0 = self.node_energy(t, 0);
        let e_n = self.node_energy(t, n_int);
        let e_m = joints.iter().map(|j| j.absolute).sum();
        let e_m_positive = joints.iter().map(|j| j.positive).sum();
        let e_m_net: f64 = joints.iter().map(|j| j.net).sum();
        let e_s = e0[2];
        let e_k = e_n[0];
        let delta = (e_n[0] + e_n[1]) - (e0[0] + e0[1]);
        let released = e0[2] - e_n[2];
        let residual = delta - (motor_trapezoid + spring_work);
        let scale = if delta.abs() > 0.0 { delta.abs() } else { 1.0 };
        Energetics {
            torques,
            joint_speeds: speeds,
            joints,
            e_m,
            e_m_positive,
            e_m_net,
            e_s,
            e_k,
            cvr: e_k / (e_m + e_s),
            audit: Audit {
                delta_mechanical: delta,
                motor_work_net: e_m_net,
                motor_work_trapezoid: motor_trapezoid,
                spring_released: released,
                spring_work,
                residual,
                relative: residual / scale,
                integrator_work,
                integrator_relative: (delta - integrator_work) / scale,
                first_node_relative: (motor_trapezoid - e_m_net) / scale,
                spring_relative: (spring_work - released) / scale,
            },
        }
    }
}
