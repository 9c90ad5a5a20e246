//! The inertia reported by every sparse LDLᵀ (faer's and the multifrontal one, plain and
//! equilibrated) is right on matrices with known inertia.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use solver::linear::{
    FaerLdlt, Inertia, LinearSolver, LinearSolverError, LinearSolverKind, SymmetricPattern, Variant,
};
use solver::KktOrdering;

/// Every linear solver the KKT system can use.
const ALL_KINDS: [LinearSolverKind; 4] = [
    LinearSolverKind::Multifrontal,
    LinearSolverKind::MultifrontalUnscaled,
    LinearSolverKind::FaerLdlt,
    LinearSolverKind::ScaledFaerLdlt,
];

/// `Q diag(d) Qᵀ` with a Householder reflection `Q` (exactly orthogonal), dense upper triangle.
fn with_eigenvalues(d: &[f64], rng: &mut StdRng) -> (SymmetricPattern, Vec<f64>) {
    let n = d.len();
    let v: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let q = |i: usize, j: usize| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j] / vv;
    let entries: Vec<(usize, usize)> = (0..n).flat_map(|j| (0..=j).map(move |i| (i, j))).collect();
    let (pattern, pos) = SymmetricPattern::from_entries(n, &entries);
    let mut values = vec![0.0; pattern.nnz()];
    for (k, &(i, j)) in entries.iter().enumerate() {
        values[pos[k]] = (0..n).map(|l| q(i, l) * d[l] * q(j, l)).sum();
    }
    (pattern, values)
}

fn inertia_of(d: &[f64]) -> Inertia {
    Inertia {
        positive: d.iter().filter(|v| **v > 0.0).count(),
        negative: d.iter().filter(|v| **v < 0.0).count(),
        zero: 0,
    }
}

#[test]
fn dense_matrices_with_known_spectrum() {
    let mut rng = StdRng::seed_from_u64(7);
    for trial in 0..40 {
        let n = rng.random_range(2..25);
        let d: Vec<f64> = (0..n)
            .map(|_| {
                let mag = 10f64.powf(rng.random_range(-1.0..1.0));
                if rng.random_bool(0.5) {
                    mag
                } else {
                    -mag
                }
            })
            .collect();
        let (pattern, values) = with_eigenvalues(&d, &mut rng);
        let kinds = [
            LinearSolverKind::Multifrontal,
            LinearSolverKind::MultifrontalUnscaled,
            LinearSolverKind::ScaledFaerLdlt,
        ];
        let solvers = [Variant::Simplicial, Variant::Supernodal]
            .into_iter()
            .map(|v| (format!("faer {v:?}"), Some(v), None))
            .chain(kinds.into_iter().map(|k| (format!("{k:?}"), None, Some(k))));
        for (variant, faer_variant, kind) in solvers {
            for ordering in [KktOrdering::Amd, KktOrdering::Natural] {
                let mut ldlt: Box<dyn LinearSolver> = match (faer_variant, kind) {
                    (Some(v), _) => Box::new(FaerLdlt::with_variant(ordering, v)),
                    (None, Some(k)) => k.build(ordering),
                    _ => unreachable!(),
                };
                ldlt.analyze(&pattern).unwrap();
                match ldlt.factorize(&values) {
                    Ok(inertia) => assert_eq!(
                        inertia,
                        inertia_of(&d),
                        "trial {trial} {variant} {ordering:?}"
                    ),
                    // Without pivoting an exactly zero leading minor is possible but not
                    // for these random reflections.
                    Err(e) => panic!("trial {trial}: {e}"),
                }
                // And the solve is accurate.
                let b: Vec<f64> = (0..n).map(|i| i as f64 - 3.0).collect();
                let mut x = b.clone();
                ldlt.solve(&mut x).unwrap();
                let mut ax = vec![0.0; n];
                pattern.multiply(&values, &x, &mut ax);
                let err = ax
                    .iter()
                    .zip(&b)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(err < 1e-8, "trial {trial}: residual {err}");
            }
        }
    }
}

/// A banded KKT matrix `[[H, Jᵀ], [J, −δ I]]` with `H` positive definite has inertia
/// `(n, m, 0)` for any `J`; with `H` negative definite on the null space of `J` it does not.
#[test]
fn kkt_matrices_have_n_positive_m_negative() {
    let mut rng = StdRng::seed_from_u64(11);
    let (n, m) = (300, 120);
    let mut entries = Vec::new();
    let mut vals = Vec::new();
    for i in 0..n {
        entries.push((i, i));
        vals.push(rng.random_range(1.0..3.0));
        if i + 1 < n {
            entries.push((i, i + 1));
            vals.push(rng.random_range(-0.3..0.3));
        }
    }
    for r in 0..m {
        for c in [2 * r, 2 * r + 1, 2 * r + 2] {
            entries.push((c, n + r));
            vals.push(rng.random_range(-1.0..1.0));
        }
        entries.push((n + r, n + r));
        vals.push(-1e-8);
    }
    let (pattern, pos) = SymmetricPattern::from_entries(n + m, &entries);
    let mut values = vec![0.0; pattern.nnz()];
    for (k, v) in vals.iter().enumerate() {
        values[pos[k]] += v;
    }
    for ordering in [KktOrdering::Amd, KktOrdering::Natural] {
        for kind in ALL_KINDS {
            let mut ldlt = kind.build(ordering);
            ldlt.analyze(&pattern).unwrap();
            assert_eq!(
                ldlt.factorize(&values).unwrap(),
                Inertia {
                    positive: n,
                    negative: m,
                    zero: 0
                },
                "{kind:?} {ordering:?}"
            );
        }
    }
    // Flip the Hessian: now it has n negative directions of which only m are compensated.
    let mut flipped = values.clone();
    for (k, &(i, j)) in entries.iter().enumerate() {
        if i < n && j < n {
            flipped[pos[k]] = -vals[k];
        }
    }
    for kind in ALL_KINDS {
        let mut ldlt = kind.build(KktOrdering::Amd);
        ldlt.analyze(&pattern).unwrap();
        let inertia = ldlt.factorize(&flipped).unwrap();
        assert_eq!(inertia.positive + inertia.negative, n + m, "{kind:?}");
        assert!(inertia.negative > m, "{kind:?} {inertia:?}");
    }
}

#[test]
fn singular_matrix_is_reported() {
    // [[1, 1], [1, 1]] is singular.
    let (pattern, pos) = SymmetricPattern::from_entries(2, &[(0, 0), (0, 1), (1, 1)]);
    let mut values = vec![0.0; 3];
    for p in pos {
        values[p] = 1.0;
    }
    let mut ldlt = FaerLdlt::with_variant(KktOrdering::Natural, Variant::Simplicial);
    ldlt.analyze(&pattern).unwrap();
    assert_eq!(ldlt.factorize(&values), Err(LinearSolverError::Singular));
    // Using the factorization after a failure is an error, not a panic.
    let mut rhs = vec![1.0, 1.0];
    assert!(ldlt.solve(&mut rhs).is_err());
    for kind in ALL_KINDS {
        let mut ldlt = kind.build(KktOrdering::Amd);
        ldlt.analyze(&pattern).unwrap();
        assert_eq!(
            ldlt.factorize(&values),
            Err(LinearSolverError::Singular),
            "{kind:?}"
        );
        assert!(ldlt.solve(&mut rhs).is_err(), "{kind:?}");
    }
}

/// `[[H, Jᵀ], [J, −δ_c I]]` with `H = diag(0, …, 0, 1, …, 1)` singular but positive definite on
/// the null space of `J = [I, B]`: for δ_c = 0 the matrix is nonsingular with inertia
/// `(n, m, 0)`, but the unpivoted LDLᵀ meets zero pivots. The factorization must then either
/// find the right inertia (the pivoted fallback, which pivots only inside supernodes) or report
/// `Singular` — never a wrong inertia; with the δ_w = 1e-4 that the inertia correction tries
/// next, the inertia must be right.
#[test]
fn singular_hessian_block_with_full_rank_jacobian() {
    let mut rng = StdRng::seed_from_u64(5);
    let m = 40;
    let n = 2 * m;
    let mut entries = Vec::new();
    let mut vals = Vec::new();
    for i in 0..n {
        entries.push((i, i));
        vals.push(if i < m { 0.0 } else { 1.0 });
    }
    for r in 0..m {
        entries.push((r, n + r));
        vals.push(1.0);
        for c in [m + r, m + (r + 1) % m] {
            entries.push((c, n + r));
            vals.push(rng.random_range(-1.0..1.0));
        }
    }
    let (pattern, pos) = SymmetricPattern::from_entries(n + m, &entries);
    let mut values = vec![0.0; pattern.nnz()];
    for (k, v) in vals.iter().enumerate() {
        values[pos[k]] += v;
    }
    let expected = Inertia {
        positive: n,
        negative: m,
        zero: 0,
    };
    for (ordering, kind) in [KktOrdering::Amd, KktOrdering::Natural]
        .into_iter()
        .flat_map(|o| ALL_KINDS.into_iter().map(move |k| (o, k)))
    {
        let mut ldlt = kind.build(ordering);
        ldlt.analyze(&pattern).unwrap();
        match ldlt.factorize(&values) {
            Ok(inertia) => assert_eq!(inertia, expected, "{kind:?} {ordering:?}"),
            // A factorization with pivoting across fronts must find the inertia of this
            // nonsingular matrix; only faer's intranode pivoting may give up.
            Err(e) => {
                assert_eq!(e, LinearSolverError::Singular, "{kind:?} {ordering:?}");
                assert!(
                    matches!(
                        kind,
                        LinearSolverKind::FaerLdlt | LinearSolverKind::ScaledFaerLdlt
                    ),
                    "{kind:?} {ordering:?} must not report a nonsingular matrix singular"
                );
            }
        }
        let mut regularized = values.clone();
        for i in 0..n {
            regularized[pattern.position(i, i).unwrap()] += 1e-4;
        }
        assert_eq!(
            ldlt.factorize(&regularized).unwrap(),
            expected,
            "{ordering:?}"
        );
        let b: Vec<f64> = (0..n + m).map(|i| (i % 7) as f64 - 3.0).collect();
        let mut x = b.clone();
        ldlt.solve(&mut x).unwrap();
        let mut ax = vec![0.0; n + m];
        pattern.multiply(&regularized, &x, &mut ax);
        let err = ax
            .iter()
            .zip(&b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "{ordering:?}: residual {err}");
    }
}
