//! Initial guesses: the static guess (the initial posture held, forces balancing gravity) and
//! random forward-moving guesses for multi-start.

use crate::posture::Leg;
use crate::schedule::SpineMode;
use crate::trajectory::Trajectory;
use crate::transcription::Jump;
use rand::Rng;

/// A mean trajectory of the spine coordinate: the lock value before release, a linear ramp
/// while elastic, the final lock value after.
fn spine_value(jump: &Jump, k: usize) -> Option<(usize, f64)> {
    let s = jump.spine?;
    let sch = &jump.schedule;
    let v = match sch.spine_node(k) {
        SpineMode::LockedInitial => s.lock_initial,
        SpineMode::LockedFinal => s.lock_final,
        SpineMode::Elastic => {
            let f = (k - sch.release) as f64 / (sch.lock - sch.release) as f64;
            s.lock_initial + f * (s.lock_final - s.lock_initial)
        }
    };
    Some((s.coordinate, v))
}

/// Contact forces (and spine force) that best balance gravity at a resting pose, by least
/// squares on the generated dynamics residual with `F_x = 0`; `F_z` kept `>= F_min`.
fn balancing_forces(
    jump: &Jump,
    q: &[f64],
    q_legs: &[f64; 4],
    fore: bool,
    spring: &[f64],
) -> ([f64; 4], f64) {
    let n = q.len();
    let zero = vec![0.0; n];
    let residual =
        |f: &[f64; 4], fs: f64| jump.dynamics_residual(q, &zero, &zero, q_legs, f, fs, spring);
    let r0 = residual(&[0.0; 4], 0.0);
    // Unknowns: F_fz (fore stance only), F_hz, F_s (with a spine).
    let mut cols: Vec<(usize, Vec<f64>)> = Vec::new();
    let unit = |i: usize| {
        let mut f = [0.0; 4];
        f[i] = 1.0;
        f
    };
    if fore {
        cols.push((1, residual(&unit(1), 0.0)));
    }
    cols.push((3, residual(&unit(3), 0.0)));
    if jump.spine.is_some() {
        cols.push((4, residual(&[0.0; 4], 1.0)));
    }
    let a = nalgebra::DMatrix::from_fn(n, cols.len(), |r, c| cols[c].1[r] - r0[r]);
    let rhs = -nalgebra::DVector::from_column_slice(&r0);
    let u = a
        .svd(true, true)
        .solve(&rhs, 1e-12)
        .unwrap_or_else(|_| nalgebra::DVector::zeros(cols.len()));
    let mut f = [0.0; 4];
    let mut fs = 0.0;
    let f_min = jump.config.limits.f_min;
    for (j, (slot, _)) in cols.iter().enumerate() {
        if *slot == 4 {
            fs = u[j];
        } else {
            f[*slot] = u[j].max(f_min * 2.0);
        }
    }
    (f, fs)
}

/// The static guess: the initial state at every node (the spine coordinate at its lock values
/// and ramped in between), velocities zero, forces balancing gravity, the spring at its
/// configured value, accelerations from the dynamics.
pub fn static_guess(jump: &Jump) -> Vec<f64> {
    let sch = &jump.schedule;
    let p = &jump.posture;
    let mut q_body = Vec::new();
    for k in 0..sch.n_nodes() {
        let mut q = p.q_body.clone();
        if let Some((c, v)) = spine_value(jump, k) {
            q[c] = v;
        }
        q_body.push(q);
    }
    let n = p.q_body.len();
    let spring = jump
        .spine
        .map(|_| [jump.config.spring.k_s, jump.config.spring.l_rest]);
    let q_legs = vec![p.q_legs; sch.n_nodes()];
    finish(
        jump,
        q_body,
        vec![vec![0.0; n]; sch.n_nodes()],
        q_legs,
        spring,
        1.0,
        &mut None::<&mut rand::rngs::StdRng>,
    )
}

/// A random forward-moving guess: the torso moves forward and up along a cubic profile
/// (random displacement, final pitch), the stance legs follow by inverse kinematics, the
/// forces balance gravity with random scaling, the spring is random within its bounds.
pub fn random_guess<R: Rng>(jump: &Jump, rng: &mut R) -> Vec<f64> {
    let sch = &jump.schedule;
    let p = &jump.posture;
    let n = p.q_body.len();
    let th = jump.geometry.theta;
    let dx = rng.random_range(0.05..0.35);
    let dz = rng.random_range(0.0..0.25);
    let dth = rng.random_range(-0.5..0.0) - p.q_body[th].max(0.0) * rng.random_range(0.0..1.0);
    let horizon = sch.n_intervals as f64 * sch.time_step;
    let mut q_body = Vec::new();
    let mut qd_body = Vec::new();
    for k in 0..sch.n_nodes() {
        let s = k as f64 / sch.n_intervals as f64;
        let (pos, vel) = (s * s * s, 3.0 * s * s / horizon);
        let mut q = p.q_body.clone();
        let mut qd = vec![0.0; n];
        q[0] += dx * pos;
        q[1] += dz * pos;
        q[th] += dth * pos;
        qd[0] = dx * vel;
        qd[1] = dz * vel;
        qd[th] = dth * vel;
        if let Some((c, v)) = spine_value(jump, k) {
            q[c] = v;
        }
        q_body.push(q);
        qd_body.push(qd);
    }
    // Legs by inverse kinematics to the fixed feet; keep the previous angles when out of reach.
    let signs = crate::posture::knee_signs(jump.config.pose.hind_knee);
    let bounds = jump.joint_bounds();
    let mut q_legs = vec![p.q_legs; sch.n_nodes()];
    for k in 1..sch.n_nodes() {
        q_legs[k] = q_legs[k - 1];
        for (li, leg, foot) in [(0, Leg::Fore, p.fore_foot), (1, Leg::Hind, p.hind_foot)] {
            if leg == Leg::Fore && !sch.fore_stance_node(k) {
                continue;
            }
            if let Some(a) = jump
                .geometry
                .leg_ik(leg, &q_body[k], &jump.params, foot, signs[li])
            {
                let j = leg.joints();
                let inside = (0..2).all(|i| a[i] >= bounds[j[i]][0] && a[i] <= bounds[j[i]][1]);
                if inside {
                    q_legs[k][j[0]] = a[0];
                    q_legs[k][j[1]] = a[1];
                }
            }
        }
    }
    let spring = jump.spine.map(|_| {
        let s = &jump.config.spring;
        let lo = s
            .l_rest_min
            .unwrap_or(jump.spine.map_or(0.0, |sp| sp.lock_final));
        match s.mode {
            crate::config::SpringMode::Fixed => [s.k_s, s.l_rest],
            crate::config::SpringMode::Free => {
                let k = rng.random_range(s.k_s_bounds[0]..=s.k_s_bounds[1]);
                let l = rng.random_range(lo..=s.l_rest_max.max(lo));
                [k, l]
            }
        }
    });
    let scale = rng.random_range(0.8..1.3);
    finish(jump, q_body, qd_body, q_legs, spring, scale, &mut Some(rng))
}

fn finish<R: Rng>(
    jump: &Jump,
    q_body: Vec<Vec<f64>>,
    qd_body: Vec<Vec<f64>>,
    q_legs: Vec<[f64; 4]>,
    spring: Option<[f64; 2]>,
    scale: f64,
    rng: &mut Option<&mut R>,
) -> Vec<f64> {
    let sch = &jump.schedule;
    let n = q_body[0].len();
    let spring_vec: Vec<f64> = spring.map(|s| s.to_vec()).unwrap_or_default();
    let mut forces = Vec::new();
    let mut spring_force = Vec::new();
    for k in 0..sch.n_intervals {
        let fore = sch.fore_stance_interval(k);
        let (mut f, mut fs) = balancing_forces(jump, &q_body[k], &q_legs[k], fore, &spring_vec);
        f[1] *= scale;
        f[3] *= scale;
        if let Some(r) = rng.as_deref_mut() {
            let mu = jump.config.limits.mu;
            f[0] = if fore {
                r.random_range(0.0..0.3) * mu * f[1]
            } else {
                0.0
            };
            f[2] = r.random_range(0.0..0.3) * mu * f[3];
        }
        if let (Some(s), Some(sp)) = (jump.spine, spring) {
            if sch.spring_interval(k) {
                fs = sp[0] * (sp[1] - q_body[k][s.coordinate]);
            }
        }
        forces.push(f);
        spring_force.push(fs);
    }
    let mut t = Trajectory {
        time: (0..sch.n_nodes()).map(|k| sch.time(k)).collect(),
        qd_body,
        q_legs,
        forces,
        spring_force,
        qdd_start: vec![vec![0.0; n]; sch.n_intervals],
        qdd_end: vec![vec![0.0; n]; sch.n_intervals],
        spring,
        vx: 0.0,
        vz: 0.0,
        q_body,
    };
    jump.fill_accelerations(&mut t);
    let last = sch.n_intervals;
    let c = jump
        .geometry
        .torso(&t.q_body[last], &t.qd_body[last], &jump.params);
    let v_min = jump.config.limits.v_min;
    t.vx = c[2].max(v_min);
    t.vz = c[3].max(v_min);
    jump.encode(&t)
}
