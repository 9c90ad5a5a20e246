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

/// Contact forces (and spine force) that best produce the accelerations `qdd` at `(q, qd)`,
/// by least squares on the generated dynamics residual; `F_z` kept `>= 2 F_min`. Without
/// `tangential` the horizontal forces are zero (a resting pose balanced against gravity);
/// with it they are fitted too and then clipped into 90 % of the friction cone.
#[allow(clippy::too_many_arguments)]
fn fitted_forces(
    jump: &Jump,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    q_legs: &[f64; 4],
    fore: bool,
    spring: &[f64],
    tangential: bool,
) -> ([f64; 4], f64) {
    let n = q.len();
    let residual =
        |f: &[f64; 4], fs: f64| jump.dynamics_residual(q, qd, qdd, q_legs, f, fs, spring);
    let r0 = residual(&[0.0; 4], 0.0);
    // Unknowns: F_fz (and F_fx) in fore stance, F_hz (and F_hx), F_s (with a spine).
    let mut cols: Vec<(usize, Vec<f64>)> = Vec::new();
    let unit = |i: usize| {
        let mut f = [0.0; 4];
        f[i] = 1.0;
        f
    };
    let mut slots = Vec::new();
    if fore {
        slots.push(1);
        if tangential {
            slots.push(0);
        }
    }
    slots.push(3);
    if tangential {
        slots.push(2);
    }
    for i in slots {
        cols.push((i, residual(&unit(i), 0.0)));
    }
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
            f[*slot] = u[j];
        }
    }
    let cone = 0.9 * jump.config.limits.mu;
    for foot in 0..2 {
        f[2 * foot + 1] = f[2 * foot + 1].max(f_min * 2.0);
        let lim = cone * f[2 * foot + 1];
        f[2 * foot] = f[2 * foot].clamp(-lim, lim);
    }
    if !fore {
        f[0] = 0.0;
        f[1] = 0.0;
    }
    (f, fs)
}

/// The static guess: the initial state at every node (the spine coordinate at its lock values
/// and ramped in between), velocities zero, forces balancing gravity, the spring at its
/// configured value, accelerations from the dynamics.
///
/// The spine force `F_s` is the fitted holding force on every interval, the elastic ones
/// included: the guess stays (as nearly as its contacts allow) at rest, so its accelerations
/// agree with its zero velocities, and only the Hooke rows, linear in `F_s`, are off. Taking
/// Hooke's force at the guessed spring instead leaves the spine unbalanced: on the sample
/// setup the resting guess's spine then accelerates at up to 11 m/s^2 (0.2 m/s^2 held), and
/// the hybrid run needs 287 iterations instead of 162 (same optimum; `spinejump bench`).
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
        false,
    )
}

/// The shape of a forward-moving guess: a counter-movement (the torso shifts and pitches to a
/// crouch, at rest), then a push along a straight line that ends at takeoff with a ballistic
/// velocity. Distances in m, angles in rad, times in s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushShape {
    /// Torso CoM shift of the crouch from the initial posture (x, z).
    pub crouch: [f64; 2],
    /// Pitch at the crouch (nose-down positive).
    pub crouch_pitch: f64,
    /// Duration of the push, which ends at takeoff `T2`.
    pub push_time: f64,
    /// Takeoff: flight distance aimed at (m) and the velocity's angle above `+x`.
    pub distance: f64,
    pub launch_angle: f64,
    /// Pitch at takeoff (nose-up, `<= 0`); the pitch rate follows from symmetric flight.
    pub takeoff_pitch: f64,
    /// Factor on the forces fitted to the motion (0.8 to 1.2 in random shapes).
    pub force_scale: f64,
}

impl PushShape {
    /// A random shape over the ranges a standing jump of this size explores: crouch shifts
    /// of 0.4 m back to 0.1 m forward and 0.1 m down to 0.15 m up, crouch pitches of -0.4 to 0.4 rad, push phases of 0.2
    /// to 0.5 s, takeoff angles of 30 to 60 degrees, aimed distances of 3 to 5.5 m, takeoff
    /// pitches of 0 to -0.6 rad, force factors of 0.8 to 1.2. (On the rigid sample setup, none of
    /// 7 pushes shorter than 0.2 s in a first sample of 40 shapes left the static guess's
    /// 4.4942 m basin; over these ranges 9 of 40 seeds end at 4.7079 m, 1 at 4.6994 m.)
    pub fn random<R: Rng>(rng: &mut R) -> PushShape {
        PushShape {
            crouch: [rng.random_range(-0.4..0.1), rng.random_range(-0.1..0.15)],
            crouch_pitch: rng.random_range(-0.4..0.4),
            push_time: rng.random_range(0.2..0.5),
            distance: rng.random_range(3.0..5.5),
            launch_angle: rng.random_range(30f64.to_radians()..60f64.to_radians()),
            takeoff_pitch: rng.random_range(-0.6..0.0),
            force_scale: rng.random_range(0.8..1.2),
        }
    }
}

/// The forward-moving guess of multi-start seed `seed`: [`random_guess`] from a generator
/// seeded with `seed` (rand's `StdRng`), so the same seed gives the same guess.
pub fn seeded_guess(jump: &Jump, seed: u64) -> Vec<f64> {
    use rand::SeedableRng;
    random_guess(jump, &mut rand::rngs::StdRng::seed_from_u64(seed))
}

/// A random forward-moving guess with a [`PushShape::random`] shape.
pub fn random_guess<R: Rng>(jump: &Jump, rng: &mut R) -> Vec<f64> {
    let shape = PushShape::random(rng);
    push_guess(jump, &shape, rng)
}

/// Smoothstep `3 s^2 - 2 s^3` on `[0, 1]` and its derivative.
fn smoothstep(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s))
}

/// The guess of `shape`: the torso (`x`, `z`, pitch; the other coordinates at their spine
/// values) follows the crouch at rest, then a cubic Hermite push from the crouch to takeoff,
/// reaching the ballistic velocity of `shape.distance` at `shape.launch_angle` and the pitch
/// rate of symmetric flight. The push displacement is what a constant acceleration to that
/// velocity covers in `push_time`. Stance legs follow by inverse kinematics (kept where out of
/// reach); forces are least-squares fits to the motion's accelerations, inside the friction
/// cones.
pub fn push_guess<R: Rng>(jump: &Jump, shape: &PushShape, rng: &mut R) -> Vec<f64> {
    let sch = &jump.schedule;
    let p = &jump.posture;
    let n = p.q_body.len();
    let th = jump.geometry.theta;
    let horizon = sch.n_intervals as f64 * sch.time_step;
    let g = jump.gravity;
    let push_time = shape.push_time.clamp(2.0 * sch.time_step, horizon);
    let t_crouch = horizon - push_time;
    let speed = (shape.distance * g / (2.0 * shape.launch_angle).sin().max(0.1)).sqrt();
    let v_t = [
        speed * shape.launch_angle.cos(),
        speed * shape.launch_angle.sin(),
    ];
    let w_t = -g * shape.takeoff_pitch / v_t[1].max(0.1);
    let start = [p.q_body[0], p.q_body[1], p.q_body[th]];
    let crouch = [
        start[0] + shape.crouch[0],
        start[1] + shape.crouch[1],
        shape.crouch_pitch,
    ];
    let end = [
        crouch[0] + 0.5 * v_t[0] * push_time,
        crouch[1] + 0.5 * v_t[1] * push_time,
        shape.takeoff_pitch,
    ];
    let end_rate = [v_t[0], v_t[1], w_t];
    let mut q_body = Vec::new();
    let mut qd_body = Vec::new();
    for k in 0..sch.n_nodes() {
        let t = k as f64 * sch.time_step;
        let mut q = p.q_body.clone();
        let mut qd = vec![0.0; n];
        for (c, i) in [0, 1, th].into_iter().enumerate() {
            let (pos, vel) = if t <= t_crouch {
                let (h, dh) = smoothstep(t / t_crouch.max(1e-9));
                (
                    start[c] + h * (crouch[c] - start[c]),
                    dh / t_crouch.max(1e-9) * (crouch[c] - start[c]),
                )
            } else {
                // Hermite from (crouch, rate 0) to (end, end_rate) over push_time.
                let s = (t - t_crouch) / push_time;
                let (h01, dh01) = (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s));
                let (h11, dh11) = (s * s * (s - 1.0), 3.0 * s * s - 2.0 * s);
                let d = end[c] - crouch[c];
                (
                    crouch[c] + h01 * d + h11 * push_time * end_rate[c],
                    (dh01 * d + dh11 * push_time * end_rate[c]) / push_time,
                )
            };
            q[i] = pos;
            qd[i] = vel;
        }
        if let Some((c, v)) = spine_value(jump, k) {
            q[c] = v;
        }
        q_body.push(q);
        qd_body.push(qd);
    }
    let q_legs = follow_feet(jump, &q_body);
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
    finish(
        jump,
        q_body,
        qd_body,
        q_legs,
        spring,
        shape.force_scale,
        true,
    )
}

/// Leg angles that keep the stance feet on their initial points (inverse kinematics with the
/// arrangement's knee signs); where a foot is out of reach or the angles leave their ranges
/// the previous node's angles are kept; a swing leg keeps its liftoff angles.
fn follow_feet(jump: &Jump, q_body: &[Vec<f64>]) -> Vec<[f64; 4]> {
    let sch = &jump.schedule;
    let p = &jump.posture;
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
    q_legs
}

/// Forces (fitted to the motion if `moving`, else balancing gravity at rest, times `scale`),
/// spine forces (Hooke's law on the elastic intervals if `moving`, else the fitted holding
/// force), accelerations from the dynamics, takeoff velocity: the decision vector.
fn finish(
    jump: &Jump,
    q_body: Vec<Vec<f64>>,
    qd_body: Vec<Vec<f64>>,
    q_legs: Vec<[f64; 4]>,
    spring: Option<[f64; 2]>,
    scale: f64,
    moving: bool,
) -> Vec<f64> {
    let sch = &jump.schedule;
    let n = q_body[0].len();
    let spring_vec: Vec<f64> = spring.map(|s| s.to_vec()).unwrap_or_default();
    let mut forces = Vec::new();
    let mut spring_force = Vec::new();
    let zero = vec![0.0; n];
    for k in 0..sch.n_intervals {
        let fore = sch.fore_stance_interval(k);
        let (mut f, mut fs) = if moving {
            // A moving guess: forces fitted to the interval's mean acceleration.
            let qdd: Vec<f64> = (0..n)
                .map(|i| (qd_body[k + 1][i] - qd_body[k][i]) / sch.time_step)
                .collect();
            fitted_forces(
                jump,
                &q_body[k],
                &qd_body[k],
                &qdd,
                &q_legs[k],
                fore,
                &spring_vec,
                true,
            )
        } else {
            fitted_forces(
                jump,
                &q_body[k],
                &zero,
                &zero,
                &q_legs[k],
                fore,
                &spring_vec,
                false,
            )
        };
        for v in f.iter_mut() {
            *v *= scale;
        }
        // A moving guess takes the spring's own force; the static one keeps its holding force.
        if let (Some(s), Some(sp), true) = (jump.spine, spring, moving) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RunConfig;

    /// On the elastic intervals the static guess holds the spine: its spine accelerations stay
    /// small (Hooke's force at the guessed spring would push the halves apart at up to
    /// 11 m/s^2 on the sample setup).
    #[test]
    fn static_guess_holds_the_spine_on_elastic_intervals() {
        let config = RunConfig {
            model: "hybrid".into(),
            ..RunConfig::default()
        };
        let jump = Jump::build(&config).unwrap();
        let spine = jump.spine.unwrap().coordinate;
        let x = static_guess(&jump);
        let sch = &jump.schedule;
        assert!(sch.release < sch.lock);
        let worst = (sch.release..sch.lock)
            .flat_map(|k| {
                let iv = &jump.layout.intervals[k];
                [iv.qdd_start[spine], iv.qdd_end[spine]]
            })
            .map(|i| x[i].abs())
            .fold(0.0, f64::max);
        assert!(worst < 1.0, "spine acceleration {worst} m/s^2");
    }
}
