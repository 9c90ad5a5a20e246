//! The initial posture: torso pose from `[x, z, theta]`, feet from the 3-link virtual legs,
//! joint angles by inverse kinematics.
//!
//! Everything geometric is read from the model itself through its generated `points` and
//! `torso` functions (hip positions, thigh and shank lengths, the body pitch a leg hangs
//! from), so any reduced model with the standard points works.

use crate::config::{ConfigError, HindKnee, PoseConfig};
use generated::{functions, Model};

/// Errors of the posture computation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PostureError {
    #[error("pose: initial posture unreachable: {0}")]
    Unreachable(String),
    #[error("model {model}: {what}")]
    Model { model: String, what: String },
}

impl From<PostureError> for ConfigError {
    fn from(e: PostureError) -> Self {
        ConfigError::invalid("pose", e.to_string())
    }
}

/// Which leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Leg {
    Fore,
    Hind,
}

impl Leg {
    /// Names of its points in `ModelInfo::points` (hip, knee, foot).
    pub fn point_names(self) -> [&'static str; 3] {
        match self {
            Leg::Fore => ["hip_f", "knee_f", "foot_f"],
            Leg::Hind => ["hip_h", "knee_h", "foot_h"],
        }
    }
    /// Indices of its `[hip, knee]` angles in `q`.
    pub fn joints(self) -> [usize; 2] {
        match self {
            Leg::Fore => [0, 1],
            Leg::Hind => [2, 3],
        }
    }
}

/// Where the model's functions and points are (looked up once by name).
#[derive(Clone)]
pub struct Geometry {
    pub model: &'static dyn Model,
    pub points_fn: usize,
    pub torso_fn: usize,
    /// Row of `[hip, knee, foot]` of each leg in the `points` output (x row; z is +1).
    pub fore_rows: [usize; 3],
    pub hind_rows: [usize; 3],
    /// Index of the pitch coordinate in `Q`.
    pub theta: usize,
}

impl std::fmt::Debug for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Geometry({})", self.model.info().name)
    }
}

impl Geometry {
    /// Look up the standard functions and points; a clear error names what is missing.
    pub fn new(model: &'static dyn Model) -> Result<Geometry, PostureError> {
        let info = model.info();
        let err = |what: String| PostureError::Model {
            model: info.name.to_string(),
            what,
        };
        let function = |name: &str| {
            info.function(name)
                .ok_or_else(|| err(format!("has no `{name}` function")))
        };
        let points_fn = function(functions::POINTS)?;
        let torso_fn = function(functions::TORSO)?;
        let point = |name: &str| {
            info.points
                .iter()
                .position(|p| *p == name)
                .map(|i| 2 * i)
                .ok_or_else(|| err(format!("has no point `{name}` (points: {:?})", info.points)))
        };
        let rows = |leg: Leg| -> Result<[usize; 3], PostureError> {
            let [h, k, f] = leg.point_names();
            Ok([point(h)?, point(k)?, point(f)?])
        };
        let theta = info
            .coordinates
            .iter()
            .position(|c| c.starts_with("theta"))
            .ok_or_else(|| {
                err(format!(
                    "has no pitch coordinate `theta*` in {:?}",
                    info.coordinates
                ))
            })?;
        Ok(Geometry {
            model,
            points_fn,
            torso_fn,
            fore_rows: rows(Leg::Fore)?,
            hind_rows: rows(Leg::Hind)?,
            theta,
        })
    }

    /// Rows of a leg's points.
    pub fn rows(&self, leg: Leg) -> [usize; 3] {
        match leg {
            Leg::Fore => self.fore_rows,
            Leg::Hind => self.hind_rows,
        }
    }

    /// All point positions `[x0, z0, x1, z1, ...]` at `(Q, q)`.
    pub fn points(&self, q_body: &[f64], q_legs: &[f64], params: &[f64]) -> Vec<f64> {
        let f = &self.model.info().functions[self.points_fn];
        let args = bind_qq(f, q_body, &[], q_legs);
        let mut out = vec![0.0; f.outputs.len()];
        self.model.eval(self.points_fn, &args, params, &mut out);
        out
    }

    /// Torso CoM `[p_cx, p_cz, v_cx, v_cz]` at `(Q, Qd)`.
    pub fn torso(&self, q_body: &[f64], qd_body: &[f64], params: &[f64]) -> [f64; 4] {
        let f = &self.model.info().functions[self.torso_fn];
        let args = bind_qq(f, q_body, qd_body, &[]);
        let mut out = vec![0.0; f.outputs.len()];
        self.model.eval(self.torso_fn, &args, params, &mut out);
        [out[0], out[1], out[2], out[3]]
    }

    /// A leg's hip position, thigh and shank lengths, and the pitch of the body it hangs from
    /// (`phi - pitch` is a segment's world angle), read from the model at `Q`.
    pub fn leg_frame(&self, leg: Leg, q_body: &[f64], params: &[f64]) -> LegFrame {
        let zero = [0.0; 4];
        let p = self.points(q_body, &zero, params);
        let [h, k, f] = self.rows(leg);
        let hip = [p[h], p[h + 1]];
        let knee = [p[k], p[k + 1]];
        let foot = [p[f], p[f + 1]];
        let thigh = [knee[0] - hip[0], knee[1] - hip[1]];
        let shank = [foot[0] - knee[0], foot[1] - knee[1]];
        // With q = 0 the thigh points along (sin(-pitch), -cos(-pitch)).
        let pitch = -(thigh[0]).atan2(-thigh[1]);
        LegFrame {
            hip,
            thigh: norm(thigh),
            shank: norm(shank),
            pitch,
        }
    }

    /// Inverse kinematics of one leg: `[q_hip, q_knee]` putting its foot at `foot`, with the
    /// knee's sign (`+1` knee-backward, `-1` knee-forward). `None` when out of reach.
    pub fn leg_ik(
        &self,
        leg: Leg,
        q_body: &[f64],
        params: &[f64],
        foot: [f64; 2],
        knee_sign: f64,
    ) -> Option<[f64; 2]> {
        let fr = self.leg_frame(leg, q_body, params);
        let d = [foot[0] - fr.hip[0], foot[1] - fr.hip[1]];
        let dist = norm(d);
        let (l1, l2) = (fr.thigh, fr.shank);
        let c = (dist * dist - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&c) || dist == 0.0 {
            return None;
        }
        let knee = knee_sign * c.acos();
        // World angle of the hip-to-foot line from the downward vertical, forward positive.
        let psi = d[0].atan2(-d[1]);
        let beta = (l2 * knee.sin()).atan2(l1 + l2 * knee.cos());
        Some([wrap_angle(psi - beta + fr.pitch), knee])
    }
}

/// A leg's attachment as seen by the inverse kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegFrame {
    pub hip: [f64; 2],
    pub thigh: f64,
    pub shank: f64,
    pub pitch: f64,
}

/// The angle in `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI {
        w + t
    } else {
        w
    }
}

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Concatenate `Q`, `Qd` and `q` blocks in the order a function asks for them.
fn bind_qq(f: &generated::FunctionInfo, q_body: &[f64], qd: &[f64], q_legs: &[f64]) -> Vec<f64> {
    let mut args = vec![0.0; f.n_args];
    for b in f.blocks {
        let src: &[f64] = match b.name {
            generated::blocks::Q => q_body,
            generated::blocks::QD => qd,
            generated::blocks::LEG_ANGLES => q_legs,
            _ => &[],
        };
        for (i, v) in src.iter().take(b.len()).enumerate() {
            args[b.offset + i] = *v;
        }
    }
    args
}

/// The initial state.
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    /// Generalized coordinates `Q_0`.
    pub q_body: Vec<f64>,
    /// Leg angles `q_0` (rad).
    pub q_legs: [f64; 4],
    /// Fore and hind foot positions on the ground (m).
    pub fore_foot: [f64; 2],
    pub hind_foot: [f64; 2],
}

/// Knee sign of each leg for an arrangement: fore knee-backward, hind as configured.
pub fn knee_signs(hind: HindKnee) -> [f64; 2] {
    [1.0, if hind == HindKnee::Forward { -1.0 } else { 1.0 }]
}

/// Compute the posture for `pose`; the spine coordinate (if any) sits at `spine_value`.
/// The knee magnitudes must lie in `knee_range`, else the posture is unreachable.
pub fn initial_posture(
    geometry: &Geometry,
    params: &[f64],
    pose: &PoseConfig,
    spine: Option<(usize, f64)>,
    knee_range: [f64; 2],
) -> Result<Posture, PostureError> {
    let info = geometry.model.info();
    let n = info.n_coordinates();
    if n < 3 {
        return Err(PostureError::Model {
            model: info.name.into(),
            what: "needs at least x, z and a pitch".into(),
        });
    }
    let mut q = vec![0.0; n];
    q[geometry.theta] = pose.theta_deg.to_radians();
    if let Some((i, v)) = spine {
        q[i] = v;
    }
    // Place the torso CoM at (x, z): the first two coordinates translate the base.
    let zero = vec![0.0; n];
    let c = geometry.torso(&q, &zero, params);
    q[0] += pose.x - c[0];
    q[1] += pose.z - c[1];
    let c = geometry.torso(&q, &zero, params);
    if (c[0] - pose.x).abs() > 1e-9 || (c[1] - pose.z).abs() > 1e-9 {
        return Err(PostureError::Model {
            model: info.name.into(),
            what: "its first two coordinates do not translate the torso".into(),
        });
    }
    let signs = knee_signs(pose.hind_knee);
    let mut q_legs = [0.0; 4];
    let mut feet = [[0.0; 2]; 2];
    for (li, (leg, alpha_deg)) in [(Leg::Fore, pose.alpha_f_deg), (Leg::Hind, pose.alpha_h_deg)]
        .into_iter()
        .enumerate()
    {
        let name = if leg == Leg::Fore { "fore" } else { "hind" };
        let fr = geometry.leg_frame(leg, &q, params);
        if fr.hip[1] <= 0.0 {
            return Err(PostureError::Unreachable(format!(
                "the {name} hip is at z = {:.4} m, not above the ground",
                fr.hip[1]
            )));
        }
        let a = alpha_deg.to_radians();
        let reach = fr.hip[1] / a.sin();
        let foot = [fr.hip[0] - reach * a.cos(), 0.0];
        let angles = geometry.leg_ik(leg, &q, params, foot, signs[li]).ok_or_else(|| {
            PostureError::Unreachable(format!(
                "the {name} foot at alpha = {alpha_deg} deg is {reach:.4} m from its hip; the leg reaches {:.4}..{:.4} m",
                (fr.thigh - fr.shank).abs(),
                fr.thigh + fr.shank
            ))
        })?;
        let mag = angles[1].abs();
        if mag < knee_range[0] - 1e-12 || mag > knee_range[1] + 1e-12 {
            return Err(PostureError::Unreachable(format!(
                "the {name} knee would bend {mag:.4} rad, outside the knee range {:?} rad",
                knee_range
            )));
        }
        let j = leg.joints();
        q_legs[j[0]] = angles[0];
        q_legs[j[1]] = angles[1];
        feet[li] = foot;
    }
    Ok(Posture {
        q_body: q,
        q_legs,
        fore_foot: feet[0],
        hind_foot: feet[1],
    })
}
