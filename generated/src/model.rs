//! The one interface every generated model implements.
//!
//! The application (transcription, checker, CLI) is generic over this trait, so a new spine
//! design is a new model file: `cargo build` generates a module whose unit struct implements
//! [`Model`], and [`crate::by_name`] finds it.
//!
//! # Conventions (shared by every generated model)
//! - SI units throughout: metres, radians, kilograms, seconds, newtons.
//! - Sagittal plane, `x` forward, `z` up, pitch `theta` positive nose-down
//!   (see `shared/spec/standing-jump.md`).
//! - A *generated function* takes one flat argument vector, the concatenation of its
//!   argument blocks ([`FunctionInfo::blocks`], e.g. `Q`, `Qd`, `Qdd`, `q`, `F`), plus the
//!   model's parameter vector (in the order of [`ModelInfo::params`]). Parameters are not
//!   differentiated; arguments are.
//! - Jacobian values are written in the order of [`FunctionInfo::jacobian`]; Hessian values
//!   (of the weighted sum `sum_i w_i * d2 f_i / dx2`) in the order of
//!   [`FunctionInfo::hessian`], lower triangle only (`row >= col`). Both patterns are fixed
//!   at generation time and contain structural nonzeros only.
//! - Matrices returned by [`Model::mass_matrix`] are dense, row-major, `n x n` with
//!   `n = ModelInfo::coordinates.len()`.

/// One model parameter: name, SI unit, the model file's default value, and what it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamInfo {
    pub name: &'static str,
    pub unit: &'static str,
    pub default: f64,
    pub doc: &'static str,
}

/// One argument block of a generated function, e.g. `Q` (generalized coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockInfo {
    /// Block name; the standard names are listed in [`blocks`].
    pub name: &'static str,
    /// Position of the block's first element in the concatenated argument vector.
    pub offset: usize,
    /// Names of the block's elements, e.g. `["x_h", "z_h", "theta", "l_s"]`.
    pub elements: &'static [&'static str],
}

impl BlockInfo {
    pub fn len(&self) -> usize {
        self.elements.len()
    }
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }
}

/// Shape and sparsity of one generated function `f(args; params) -> out`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunctionInfo {
    /// Function name; the standard names are listed in [`functions`].
    pub name: &'static str,
    /// What the function computes, in which frame and units.
    pub doc: &'static str,
    /// Argument blocks, in order; their lengths sum to [`FunctionInfo::n_args`].
    pub blocks: &'static [BlockInfo],
    /// Length of the concatenated argument vector.
    pub n_args: usize,
    /// Names of the outputs (their count is the output length).
    pub outputs: &'static [&'static str],
    /// Structural nonzeros of `d out / d args` as `(output row, argument column)`.
    pub jacobian: &'static [(usize, usize)],
    /// Structural nonzeros of the lower triangle of `sum_i w_i d2 out_i / d args2`
    /// as `(row, col)` with `row >= col`, both argument indices.
    pub hessian: &'static [(usize, usize)],
}

impl FunctionInfo {
    /// The block with this name, if the function takes it.
    pub fn block(&self, name: &str) -> Option<&'static BlockInfo> {
        self.blocks.iter().find(|b| b.name == name)
    }
}

/// Whether a spine spring acts through a potential-energy term (implicit, its force in `b`)
/// or through a separate force input `F_s` constrained by Hooke's law (explicit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpringForm {
    Implicit,
    Explicit,
}

/// The kind of the spine joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Prismatic,
    Revolute,
}

/// The elastic, lockable spine joint of a hybrid model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpineInfo {
    /// Index of the spine coordinate in `Q` (e.g. 3 for `l_s` in `[x_h, z_h, theta, l_s]`).
    pub coordinate: usize,
    pub kind: JointKind,
    pub form: SpringForm,
    /// Parameter holding the coordinate's value while locked before release (e.g. `l_s_min`).
    pub lock_initial: &'static str,
    /// Parameter holding the coordinate's value once locked again (e.g. `l_s_max`).
    pub lock_final: &'static str,
    /// Parameter names of the spring's stiffness and rest value (e.g. `k_s`, `l_rest`).
    pub stiffness: &'static str,
    pub rest: &'static str,
}

/// Everything the application needs to know about a model without evaluating it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    /// Model name, the model file's stem (`rigid`, `hybrid`, ...).
    pub name: &'static str,
    /// Path of the model file the module was generated from, relative to the workspace root.
    pub source: &'static str,
    /// One-line description from the model file.
    pub doc: &'static str,
    /// The model file's full text, embedded so that tools (e.g. `spinejump model show`) can
    /// re-derive and print the symbolic terms without the source tree.
    pub source_text: &'static str,
    /// Names of the generalized coordinates `Q` (the order of every `Q`/`Qd`/`Qdd` block).
    pub coordinates: &'static [&'static str],
    /// Reduced (massless, driven legs: leg angles and contact forces are inputs) or full.
    pub reduced: bool,
    /// Parameters, in the order of every `params` slice.
    pub params: &'static [ParamInfo],
    /// Names of the points whose world positions the `points` function returns, two rows
    /// (`x`, `z`) each, in this order.
    pub points: &'static [&'static str],
    /// The elastic spine, if the model has one.
    pub spine: Option<SpineInfo>,
    /// The generated functions, indexed as in [`Model::eval`].
    pub functions: &'static [FunctionInfo],
}

impl ModelInfo {
    /// Index of the named function in [`ModelInfo::functions`].
    pub fn function(&self, name: &str) -> Option<usize> {
        self.functions.iter().position(|f| f.name == name)
    }
    /// Index of the named parameter in [`ModelInfo::params`].
    pub fn param(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
    /// The model file's parameter values, in order.
    pub fn default_params(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.default).collect()
    }
    /// Number of generalized coordinates.
    pub fn n_coordinates(&self) -> usize {
        self.coordinates.len()
    }
}

/// A generated model. Object safe: the application holds `&'static dyn Model`.
///
/// Every method writes into caller-provided slices (no allocation on the hot path) and
/// panics only on wrong slice lengths, which is a programming error of the caller.
pub trait Model: Sync + Send {
    fn info(&self) -> &'static ModelInfo;

    /// Evaluate function `function` (index into [`ModelInfo::functions`]).
    fn eval(&self, function: usize, args: &[f64], params: &[f64], out: &mut [f64]);

    /// Values of the function's Jacobian, in the order of [`FunctionInfo::jacobian`].
    fn jacobian(&self, function: usize, args: &[f64], params: &[f64], values: &mut [f64]);

    /// Values of the lower triangle of `sum_i weights[i] * d2 out_i / d args2`, in the order
    /// of [`FunctionInfo::hessian`].
    fn hessian(
        &self,
        function: usize,
        args: &[f64],
        params: &[f64],
        weights: &[f64],
        values: &mut [f64],
    );

    /// Mass matrix `M(Q)` (row-major, `n x n`), the Hessian of the kinetic energy in `Qd`.
    fn mass_matrix(&self, q: &[f64], params: &[f64], out: &mut [f64]);

    /// `b(Q, Qd)`: Coriolis and centrifugal terms (`Mdot Qd - dT/dQ`); in the implicit spring
    /// form also the spring's `dV_s/dQ`, as the paper writes it.
    fn bias(&self, q: &[f64], qd: &[f64], params: &[f64], out: &mut [f64]);

    /// `g(Q) = dV_gravity/dQ`.
    fn gravity(&self, q: &[f64], params: &[f64], out: &mut [f64]);
}

/// Standard argument block names.
pub mod blocks {
    /// Generalized coordinates `Q` (names in [`super::ModelInfo::coordinates`]).
    pub const Q: &str = "Q";
    /// Generalized velocities.
    pub const QD: &str = "Qd";
    /// Generalized accelerations.
    pub const QDD: &str = "Qdd";
    /// Leg joint angles `[q_1, q_2, q_3, q_4]` = fore hip, fore knee, hind hip, hind knee
    /// (reduced models: an input).
    pub const LEG_ANGLES: &str = "q";
    /// Ground reaction forces `[F_fx, F_fz, F_hx, F_hz]` (N, world frame).
    pub const CONTACT_FORCES: &str = "F";
    /// Spine spring force `F_s` (explicit form; N, positive pushes the halves apart).
    pub const SPRING_FORCE: &str = "F_s";
    /// Spring design `[stiffness, rest]` (e.g. `[k_s, l_rest]`), an argument wherever a
    /// function depends on it so that it can be co-optimized; the `params` entries of the
    /// same names are then ignored by that function.
    pub const SPRING: &str = "spring";
}

/// Standard function names. Every reduced jumping model provides `dynamics`, `points`,
/// `joint_torques`, `torso` and `energy`; models with a spine also `spring_force`.
pub mod functions {
    /// Inverse-dynamics residual `M(Q) Qdd + b(Q, Qd) + g(Q) - J_c^T F - S F_s`.
    /// Blocks `Q, Qd, Qdd, q, F` (+ `F_s` explicit, + `spring` implicit). Output length `n`.
    /// `J_c = d foot / d Q` at fixed `q`.
    pub const DYNAMICS: &str = "dynamics";
    /// World positions of the points in [`super::ModelInfo::points`]
    /// (`hip_f, knee_f, foot_f, hip_h, knee_h, foot_h`), two rows each. Blocks `Q, q`.
    pub const POINTS: &str = "points";
    /// Joint torques `tau = -J_{c,q}^T F` per leg, `[tau_1..tau_4]` (N m). Blocks `Q, q, F`.
    pub const JOINT_TORQUES: &str = "joint_torques";
    /// Torso CoM `[p_cx, p_cz, v_cx, v_cz]` (m, m/s). Blocks `Q, Qd`.
    pub const TORSO: &str = "torso";
    /// `[kinetic, gravity potential, spring potential]` (J). Blocks `Q, Qd` (+ `spring`).
    pub const ENERGY: &str = "energy";
    /// Hooke's law `[stiffness * (rest - coordinate)]`. Blocks `Q, spring`.
    pub const SPRING_FORCE: &str = "spring_force";
}

/// Slots of [`sin_cos`]'s per-thread memory (a power of two).
const TRIG_SLOTS: usize = 1024;

thread_local! {
    /// `(x.to_bits(), sin x, cos x)`, direct-mapped by a hash of the bits; every slot holds
    /// a true entry from the start (`x = +0`).
    static TRIG: [std::cell::Cell<(u64, f64, f64)>; TRIG_SLOTS] =
        const { [const { std::cell::Cell::new((0, 0.0, 1.0)) }; TRIG_SLOTS] };
}

/// `x.sin_cos()`, remembered per thread: the generated functions evaluated at one point of a
/// trajectory (a node's dynamics, their Jacobian and Hessian, its contact points and joint
/// torques, the neighbouring interval's dynamics) take the sines and cosines of the same few
/// angles, and `sin_cos` was about a quarter of the second thread's evaluation of the jump's
/// Hessian and constraints (perf, session 14). A value found here is the one `x.sin_cos()`
/// returned for the same bits, so results do not change. Generated code calls it for every
/// `sin`/`cos` pair of one argument. Measured in `spinejump bench --repeat 9` (three runs
/// each way, alternating, a temporary switch): the line search's first trial point, whose
/// Hessian and constraints the second thread evaluates, 80–93 µs against 93–101 µs on the
/// rigid, 104–118 µs against 112–119 µs on the hybrid.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let bits = x.to_bits();
    let slot =
        (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - TRIG_SLOTS.trailing_zeros())) as usize;
    TRIG.with(|memory| {
        let entry = &memory[slot];
        let (key, s, c) = entry.get();
        if key == bits {
            (s, c)
        } else {
            let (s, c) = x.sin_cos();
            entry.set((bits, s, c));
            (s, c)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// The memory gives `f64::sin_cos`'s bits on first use and on repeats, for more values
    /// than it has slots (so entries are replaced), signed zeros, infinities and NaN.
    #[test]
    fn sin_cos_gives_the_bits_of_f64_sin_cos() {
        let mut xs: Vec<f64> = (0..5000).map(|i| (i as f64 * 0.731).sin() * 40.0).collect();
        xs.extend([
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e300,
            -1e-300,
            f64::MIN_POSITIVE,
        ]);
        for round in 0..3 {
            for &x in &xs {
                let (s, c) = sin_cos(x);
                let (ws, wc) = x.sin_cos();
                assert_eq!(
                    (s.to_bits(), c.to_bits()),
                    (ws.to_bits(), wc.to_bits()),
                    "x = {x:e}, round {round}"
                );
            }
        }
    }
}
