//! The derivative checker passes exact derivatives and catches a deliberately wrong one.

use solver::collection::{
    fault::FaultInjected, hock_schittkowski, optimal_control::Pendulum, DenseProblem,
};
use solver::{derivative_check, DerivativeCheckOptions, DerivativeKind, Problem};

#[test]
fn exact_derivatives_pass() {
    for p in hock_schittkowski::all() {
        let r = derivative_check(
            &p,
            &p.x0.iter().map(|v| v + 0.1).collect::<Vec<_>>(),
            &DerivativeCheckOptions::default(),
        )
        .unwrap();
        assert!(r.is_ok(), "{}: {:?}", p.name, r.mismatches);
        assert!(r.checked > 0);
    }
    let p = Pendulum::new(20);
    let mut x = vec![0.0; p.num_variables()];
    p.initial_point(&mut x);
    let r = derivative_check(&p, &x, &DerivativeCheckOptions::default()).unwrap();
    assert!(r.is_ok(), "{:?}", r.mismatches);
}

/// HS071 with one wrong Jacobian entry and one wrong Hessian entry.
fn wrong_hs071() -> FaultInjected<DenseProblem> {
    FaultInjected {
        jacobian: |_, v| {
            v[4 + 2] *= 1.5; // d c_1 / d x_2 wrong by 50 %
            Ok(())
        },
        hessian: |sigma, v| {
            v[0] += sigma * 0.5; // d²f/dx_0² off by 0.5
            Ok(())
        },
        ..FaultInjected::new(hock_schittkowski::by_name("HS071").unwrap())
    }
}

#[test]
fn wrong_derivatives_are_listed() {
    let p = wrong_hs071();
    let r = derivative_check(
        &p,
        &[1.0, 5.0, 5.0, 1.0],
        &DerivativeCheckOptions::default(),
    )
    .unwrap();
    let found: Vec<(DerivativeKind, usize, usize)> = r
        .mismatches
        .iter()
        .map(|m| (m.kind, m.row, m.col))
        .collect();
    // The wrong Jacobian entry also disagrees with the (right) Hessian of the constraints,
    // whose finite differences are taken from the Jacobian.
    assert_eq!(
        found,
        vec![
            (DerivativeKind::ObjectiveHessian, 0, 0),
            (DerivativeKind::Jacobian, 1, 2),
            (DerivativeKind::ConstraintHessian, 2, 2)
        ],
        "{:?}",
        r.mismatches
    );
}
