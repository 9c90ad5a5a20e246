//! The multifrontal LDLᵀ with threshold pivoting and delayed pivots: inertia and solves on
//! matrices whose spectrum is known by construction, including the structures that defeat a
//! factorization without global pivoting (zero diagonals in leaf fronts, empty constraint rows
//! regularized by −δ_c, flat primal directions regularized by +δ_w next to entries of 1e9).

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use solver::linear::{
    Inertia, LinearSolver, LinearSolverError, LinearSolverKind, Multifrontal, MultifrontalParams,
    Scaled, SymmetricPattern,
};
use solver::KktOrdering;

/// A symmetric matrix from `(row, col, value)` triplets of either triangle (duplicates add).
fn assemble(dim: usize, triplets: &[(usize, usize, f64)]) -> (SymmetricPattern, Vec<f64>) {
    let entries: Vec<(usize, usize)> = triplets.iter().map(|&(i, j, _)| (i, j)).collect();
    let (pattern, pos) = SymmetricPattern::from_entries(dim, &entries);
    let mut values = vec![0.0; pattern.nnz()];
    for (k, &(_, _, v)) in triplets.iter().enumerate() {
        values[pos[k]] += v;
    }
    (pattern, values)
}

/// `Q diag(d) Qᵀ` restricted to a sparsity pattern is not similar to `diag(d)`; instead a
/// sparse matrix with known spectrum is built as `P (⊕ blocks) Pᵀ`: a random permutation of a
/// direct sum of small dense blocks `Q_b diag(d_b) Q_bᵀ` (Householder `Q_b`), so its
/// eigenvalues are the union of the `d_b`.
fn sparse_with_eigenvalues(
    d: &[f64],
    block: usize,
    rng: &mut StdRng,
) -> (SymmetricPattern, Vec<f64>) {
    let n = d.len();
    let mut perm: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        perm.swap(i, rng.random_range(0..=i));
    }
    let mut triplets = Vec::new();
    let mut start = 0;
    while start < n {
        let end = (start + block).min(n);
        let size = end - start;
        let v: Vec<f64> = (0..size).map(|_| rng.random_range(-1.0..1.0)).collect();
        let vv: f64 = v.iter().map(|x| x * x).sum();
        let q = |i: usize, j: usize| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j] / vv;
        for j in 0..size {
            for i in 0..=j {
                let value: f64 = (0..size).map(|l| q(i, l) * d[start + l] * q(j, l)).sum();
                triplets.push((perm[start + i], perm[start + j], value));
            }
        }
        start = end;
    }
    assemble(n, &triplets)
}

fn inertia_of(d: &[f64]) -> Inertia {
    Inertia {
        positive: d.iter().filter(|v| **v > 0.0).count(),
        negative: d.iter().filter(|v| **v < 0.0).count(),
        zero: 0,
    }
}

/// Relative residual `‖b − A x‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)` after one solve.
fn solve_residual(
    solver: &mut dyn LinearSolver,
    pattern: &SymmetricPattern,
    values: &[f64],
) -> f64 {
    let n = pattern.dim;
    let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
    let mut x = b.clone();
    solver.solve(&mut x).unwrap();
    let mut ax = vec![0.0; n];
    pattern.multiply(values, &x, &mut ax);
    let r = ax
        .iter()
        .zip(&b)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let amax = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let bmax = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    r / (amax * xmax + bmax)
}

/// The solvers under test: plain, equilibrated, and a strict threshold that delays often.
fn multifrontal_solvers(ordering: KktOrdering) -> Vec<(&'static str, Box<dyn LinearSolver>)> {
    vec![
        ("plain", Box::new(Multifrontal::new(ordering))),
        (
            "scaled",
            Box::new(Scaled::new(Multifrontal::new(ordering), 10)),
        ),
        (
            "u=0.5",
            Box::new(Multifrontal::with_params(
                ordering,
                MultifrontalParams {
                    threshold: 0.5,
                    ..Default::default()
                },
            )),
        ),
    ]
}

fn random_spectrum(n: usize, decades: f64, rng: &mut StdRng) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let mag = 10f64.powf(rng.random_range(-decades..decades));
            if rng.random_bool(0.5) {
                mag
            } else {
                -mag
            }
        })
        .collect()
}

#[test]
fn dense_and_sparse_matrices_with_known_spectrum() {
    let mut rng = StdRng::seed_from_u64(17);
    for trial in 0..60 {
        let n = rng.random_range(1..60);
        let block = if trial % 3 == 0 {
            n
        } else {
            rng.random_range(1..8)
        };
        let d = random_spectrum(n, 3.0, &mut rng);
        let (pattern, values) = sparse_with_eigenvalues(&d, block, &mut rng);
        for ordering in [KktOrdering::Amd, KktOrdering::Natural] {
            for (name, mut solver) in multifrontal_solvers(ordering) {
                solver.analyze(&pattern).unwrap();
                let inertia = solver.factorize(&values).unwrap();
                assert_eq!(
                    inertia,
                    inertia_of(&d),
                    "trial {trial} n {n} block {block} {name} {ordering:?}"
                );
                let res = solve_residual(solver.as_mut(), &pattern, &values);
                assert!(
                    res < 1e-12,
                    "trial {trial} {name} {ordering:?}: residual {res:e}"
                );
            }
        }
    }
}

/// A KKT matrix whose constraint rows (zero diagonal) are ordered first: every leaf front
/// starts with a zero pivot that can only be paired (2×2) or delayed.
#[test]
fn zero_diagonal_leaf_fronts_are_delayed_or_paired() {
    let mut rng = StdRng::seed_from_u64(3);
    // n primal variables with H = I, m = n/2 constraints each coupling two variables; the
    // natural order puts the constraints first, so the first pivots are exact zeros.
    let (n, m) = (40, 20);
    let mut triplets = Vec::new();
    for r in 0..m {
        for c in [2 * r, 2 * r + 1] {
            triplets.push((r, m + c, rng.random_range(0.5..1.5)));
        }
        triplets.push((r, r, 0.0));
    }
    for i in 0..n {
        triplets.push((m + i, m + i, 1.0));
    }
    let (pattern, values) = assemble(n + m, &triplets);
    let mut mf = Multifrontal::new(KktOrdering::Natural);
    mf.analyze(&pattern).unwrap();
    assert_eq!(
        mf.factorize(&values).unwrap(),
        Inertia {
            positive: n,
            negative: m,
            zero: 0
        }
    );
    assert!(
        mf.delayed_pivots() + mf.two_by_two_pivots() > 0,
        "the zero leading pivots must have been delayed or paired"
    );
    let res = solve_residual(&mut mf, &pattern, &values);
    assert!(res < 1e-12, "residual {res:e}");
}

/// The default threshold 1e-8 accepts a pivot 1e-7 times its column's largest entry, whose
/// factor has entries of 1e7 and solves correspondingly inaccurate; each
/// `increase_quality` raises the threshold (`u^{3/4}`) up to `max_threshold`, where the same
/// matrix takes a 2×2 pivot and solves to rounding error.
#[test]
fn increasing_quality_raises_the_threshold_until_the_tiny_pivot_is_refused() {
    let (pattern, values) = assemble(
        2,
        &[
            (0, 0, 1.234_567e-7),
            (0, 1, 0.987_654_321),
            (1, 1, 1.111_111),
        ],
    );
    let mut mf = Multifrontal::new(KktOrdering::Natural);
    assert_eq!(mf.threshold(), 1e-8);
    mf.analyze(&pattern).unwrap();
    let expected = Inertia {
        positive: 1,
        negative: 1,
        zero: 0,
    };
    assert_eq!(mf.factorize(&values).unwrap(), expected);
    assert_eq!(mf.two_by_two_pivots(), 0, "the tiny pivot passes u = 1e-8");
    let loose = solve_residual(&mut mf, &pattern, &values);
    let mut raised = Vec::new();
    while mf.increase_quality() {
        raised.push(mf.threshold());
    }
    assert_eq!(
        raised.len(),
        3,
        "1e-8 -> 1e-6 -> 3.2e-5 -> 1e-4: {raised:?}"
    );
    assert!((raised[0] - 1e-6).abs() < 1e-18);
    assert_eq!(
        *raised.last().unwrap(),
        MultifrontalParams::default().max_threshold
    );
    assert_eq!(mf.factorize(&values).unwrap(), expected);
    assert_eq!(mf.two_by_two_pivots(), 1, "u = 1e-4 refuses the tiny pivot");
    let strict = solve_residual(&mut mf, &pattern, &values);
    assert!(
        strict < 1e-15 && loose > 100.0 * strict,
        "{loose:e} -> {strict:e}"
    );
}

/// A chain whose leaf supernode is a single zero diagonal entry: it must be delayed to the
/// parent (it has no fully summed partner in its own front).
#[test]
fn a_zero_pivot_alone_in_a_leaf_is_delayed_to_the_parent() {
    // [[0, 1, 0], [1, 1, 1], [0, 1, 2]] in natural order: column 0 is a leaf front alone.
    let (pattern, values) = assemble(
        3,
        &[
            (0, 0, 0.0),
            (0, 1, 1.0),
            (1, 1, 1.0),
            (1, 2, 1.0),
            (2, 2, 2.0),
        ],
    );
    // Eigenvalues of this matrix: det = 0*(2-1) - 1*(2-0) = -2 < 0, trace 3: one negative.
    let mut mf = Multifrontal::with_params(KktOrdering::Natural, MultifrontalParams::default());
    mf.analyze(&pattern).unwrap();
    assert_eq!(
        mf.factorize(&values).unwrap(),
        Inertia {
            positive: 2,
            negative: 1,
            zero: 0
        }
    );
    let res = solve_residual(&mut mf, &pattern, &values);
    assert!(res < 1e-14, "residual {res:e}");
}

#[test]
fn singular_and_malformed_input_is_reported() {
    // [[1, 1], [1, 1]] is singular; so is a matrix with an empty row.
    let (pattern, values) = assemble(2, &[(0, 0, 1.0), (0, 1, 1.0), (1, 1, 1.0)]);
    let (empty, empty_values) = assemble(3, &[(0, 0, 1.0), (1, 1, 0.0), (2, 2, -1.0)]);
    for ordering in [KktOrdering::Amd, KktOrdering::Natural] {
        for (name, mut solver) in multifrontal_solvers(ordering) {
            solver.analyze(&pattern).unwrap();
            assert_eq!(
                solver.factorize(&values),
                Err(LinearSolverError::Singular),
                "{name}"
            );
            let mut rhs = vec![1.0, 1.0];
            assert!(solver.solve(&mut rhs).is_err(), "{name}");
            assert!(matches!(
                solver.factorize(&[1.0]),
                Err(LinearSolverError::Usage { .. })
            ));
            assert_eq!(
                solver.factorize(&[1.0, f64::NAN, 1.0]),
                Err(LinearSolverError::Singular)
            );
            solver.analyze(&empty).unwrap();
            assert_eq!(
                solver.factorize(&empty_values),
                Err(LinearSolverError::Singular),
                "{name}"
            );
        }
    }
    let mut unanalyzed = Multifrontal::new(KktOrdering::Amd);
    assert!(unanalyzed.factorize(&[1.0]).is_err());
    assert!(unanalyzed.solve(&mut [1.0]).is_err());
}

/// The hybrid jump's KKT structure in miniature: `[[W + δ_w I, Jᵀ], [J, −δ_c I]]` with
/// δ_w = δ_c = 1e-9, `W` positive semidefinite with curvatures up to 1e9, constraint
/// coefficients up to 1e9, every third block with an empty constraint row (eigenvalue exactly
/// −δ_c) and two flat primal directions per block (in the null space of `W` and `J`,
/// eigenvalue +δ_w), hidden by an orthogonal mixing of three variables. Since `W + δ_w I` is
/// positive definite and δ_c > 0 the inertia is exactly `(n, m, 0)`. The flat directions mix
/// only with entries of order 1, so a backward-stable factorization (errors of order
/// ε · 10 ≪ 1e-9 there) can read it: a pivoting factorization must. (faer's LDLᵀ with its
/// intranode fallback does not: trial 0 in the natural order reads (122, 67) for (120, 69).)
#[test]
fn kkt_with_empty_rows_and_flat_directions_next_to_huge_entries() {
    let mut rng = StdRng::seed_from_u64(23);
    let (dw, dc) = (1e-9, 1e-9);
    for trial in 0..6 {
        let nb = 30;
        let n = 4 * nb;
        let mut triplets = Vec::new();
        let mut rows: Vec<Vec<(usize, f64)>> = Vec::new();
        for b in 0..nb {
            let x0 = 4 * b;
            // x0: curvature up to 1e9, unmixed.
            triplets.push((x0, x0, 10f64.powf(rng.random_range(0.0..9.0)) + dw));
            // x1..x3 = Q y, curvature diag(h, 0, 0) in y (Householder Q).
            let v: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
            let vv: f64 = v.iter().map(|x| x * x).sum();
            let q = |i: usize, j: usize| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j] / vv;
            let h = rng.random_range(1.0..10.0);
            for j in 0..3 {
                for i in 0..=j {
                    let w = q(i, 0) * h * q(j, 0) + if i == j { dw } else { 0.0 };
                    triplets.push((x0 + 1 + i, x0 + 1 + j, w));
                }
            }
            // Row a: huge on x0, order 1 on the curved direction y0 = q(·, 0).
            let mut a = vec![(x0, 10f64.powf(rng.random_range(0.0..9.0)))];
            a.extend((0..3).map(|i| (x0 + 1 + i, q(i, 0))));
            rows.push(a);
            // Row b: couples x0 with the next block's x0, with huge coefficients.
            if b + 1 < nb {
                rows.push(vec![
                    (x0, 10f64.powf(rng.random_range(0.0..9.0))),
                    (x0 + 4, 10f64.powf(rng.random_range(0.0..9.0))),
                ]);
            }
            if b % 3 == 0 {
                rows.push(Vec::new());
            }
        }
        let m = rows.len();
        for (r, row) in rows.iter().enumerate() {
            for &(c, v) in row {
                triplets.push((c, n + r, v));
            }
            triplets.push((n + r, n + r, -dc));
        }
        let (pattern, values) = assemble(n + m, &triplets);
        // With the AMD ordering (the default) both kinds read it at the default threshold
        // 1e-8; in the natural order, where zero-diagonal pivots meet the huge entries in the
        // same fronts, the threshold must be MA57's 0.01 (measured: equilibrated, every
        // threshold from 1e-8 to 1e-3 misreads trial 1; unequilibrated, 1e-8 misreads
        // trial 0) -- one reason the interior-point method raises the threshold when its
        // solves stay inaccurate.
        let strict = MultifrontalParams {
            threshold: 0.01,
            ..Default::default()
        };
        let solvers: [(&str, Box<dyn LinearSolver>); 4] = [
            (
                "default AMD",
                LinearSolverKind::Multifrontal.build(KktOrdering::Amd),
            ),
            (
                "unscaled AMD",
                LinearSolverKind::MultifrontalUnscaled.build(KktOrdering::Amd),
            ),
            (
                "u=0.01 natural",
                Box::new(Scaled::new(
                    Multifrontal::with_params(KktOrdering::Natural, strict),
                    10,
                )),
            ),
            (
                "unscaled u=0.01 natural",
                Box::new(Multifrontal::with_params(KktOrdering::Natural, strict)),
            ),
        ];
        for (name, mut solver) in solvers {
            solver.analyze(&pattern).unwrap();
            assert_eq!(
                solver.factorize(&values).unwrap(),
                Inertia {
                    positive: n,
                    negative: m,
                    zero: 0
                },
                "trial {trial} {name}"
            );
        }
    }
}

/// Random sparse KKT-shaped matrices `[[H, Jᵀ], [J, 0]]` with an indefinite `H` that has many
/// zero diagonal entries, so that fronts delay pivots in every ordering: the inertia must
/// equal the count of signs of the dense eigenvalues (faer's dense self-adjoint eigen
/// solver), and solves must be accurate. Matrices whose smallest |λ| is not resolved by the
/// dense eigenvalues (below 1e-8 max|a_ij|) are skipped (counted, and required to be rare).
#[test]
fn random_sparse_kkt_matrices_match_dense_eigenvalues() {
    let mut rng = StdRng::seed_from_u64(29);
    let mut checked = 0;
    for trial in 0..120 {
        let n = rng.random_range(4..40);
        let m = rng.random_range(1..=n / 2 + 1);
        let mut triplets = Vec::new();
        for i in 0..n {
            // A third of the diagonal is exactly zero, the rest of either sign.
            let d = match rng.random_range(0..3) {
                0 => 0.0,
                1 => rng.random_range(0.1..10.0),
                _ => -rng.random_range(0.1..10.0),
            };
            triplets.push((i, i, d));
            for _ in 0..2 {
                let j = rng.random_range(0..n);
                if j != i {
                    triplets.push((i, j, rng.random_range(-3.0..3.0)));
                }
            }
        }
        for r in 0..m {
            triplets.push((n + r, n + r, 0.0));
            for _ in 0..rng.random_range(1..4) {
                let c = rng.random_range(0..n);
                triplets.push((c, n + r, 10f64.powf(rng.random_range(-2.0..2.0))));
            }
        }
        let dim = n + m;
        let (pattern, values) = assemble(dim, &triplets);
        let mut dense = faer::Mat::<f64>::zeros(dim, dim);
        for j in 0..dim {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let i = pattern.row_idx[k];
                dense[(i, j)] = values[k];
                dense[(j, i)] = values[k];
            }
        }
        let eig = dense.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        let amax = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if eig.iter().any(|l| l.abs() < 1e-8 * amax) {
            continue;
        }
        checked += 1;
        let expected = inertia_of(&eig);
        for ordering in [KktOrdering::Amd, KktOrdering::Natural] {
            for (name, mut solver) in multifrontal_solvers(ordering) {
                solver.analyze(&pattern).unwrap();
                assert_eq!(
                    solver.factorize(&values).unwrap(),
                    expected,
                    "trial {trial} n {n} m {m} {name} {ordering:?}"
                );
                let res = solve_residual(solver.as_mut(), &pattern, &values);
                assert!(
                    res < 1e-10,
                    "trial {trial} {name} {ordering:?}: residual {res:e}"
                );
            }
        }
    }
    assert!(
        checked >= 60,
        "only {checked} of 120 matrices were resolved"
    );
}
