//! Helpers shared by the jump tests (included with `#[path]`; not a test target of its own).
#![allow(dead_code)]

use spinejump::run::RunOutcome;
use spinejump::RunConfig;

/// The sample setup with `model`, or for the revolute model its own configuration
/// (`configs/revolute.toml`: the sample posture is out of its legs' reach).
pub fn model_config(model: &str) -> RunConfig {
    RunConfig::for_model(std::path::Path::new(env!("CARGO_MANIFEST_DIR")), model).unwrap()
}

/// Checker tolerance on every family (units of the constraint).
pub const CHECK_TOL: f64 = 1e-6;

/// The run solved, and every checked family is within tolerance.
pub fn assert_solved_and_checked(o: &RunOutcome) {
    let s = &o.summary;
    assert!(
        o.best().solution.status.is_success(),
        "{}: status {}",
        s.model,
        s.status
    );
    assert_checked(
        o,
        &[
            "initial_state",
            "dynamics",
            "stance_foot",
            "clearance",
            "joint_range",
            "joint_speed",
            "torque",
            "friction",
            "normal_force",
            "takeoff",
        ],
    );
}

/// Every checked family is within tolerance, nothing was left unchecked, and each of
/// `families` was checked (whatever the solver's status).
pub fn assert_checked(o: &RunOutcome, families: &[&str]) {
    for f in &o.check.families {
        assert!(
            f.max_violation <= CHECK_TOL,
            "{}: checker family {} violated by {:.3e} at {}",
            o.summary.model,
            f.family,
            f.max_violation,
            f.at
        );
    }
    assert!(o.check.unchecked.is_empty(), "{:?}", o.check.unchecked);
    for family in families {
        assert!(
            o.check.family(family).is_some(),
            "family {family} not checked"
        );
    }
}

/// The energy audit: the integrator's own balance (gain in kinetic + potential energy against
/// the trapezoidal work of the generalized input forces, contact and spine) closes to `tol`;
/// the motor-side balance (net motor work with torques averaged over each interval, plus the
/// spine force's work) closes to `tol` or within its stated discretization error, bounded by
/// the difference between the two motor-work quadratures (first-node and trapezoidal torques).
pub fn assert_energy_closes(o: &RunOutcome, tol: f64) {
    let a = &o.energetics.audit;
    assert!(a.delta_mechanical > 100.0, "{a:?}");
    assert!(
        a.integrator_relative.abs() <= tol,
        "integrator balance {:.3e}: {a:?}",
        a.integrator_relative
    );
    let bound = tol.max(a.first_node_relative.abs());
    assert!(
        a.relative.abs() <= bound,
        "energy audit residual {:.3e} above its bound {bound:.3e}: {a:?}",
        a.relative
    );
}
