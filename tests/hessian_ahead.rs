//! The Hessian evaluated ahead on the factorization's second thread
//! (`solver::Problem::concurrent`, which the jump NLP allows) changes nothing but the time:
//! the rigid sample setup solved from the static guess with it and without it (the same NLP
//! behind a wrapper that does not allow concurrent calls) reaches the same iterates bit for
//! bit, and with a spare core most iterations use a Hessian evaluated ahead. (The only test
//! in this file, so that the process's one spare-core worker is free for it.)

use solver::collection::fault::FaultInjected;
use solver::Solver;
use spinejump::solve::StartedAt;
use spinejump::transcription::Jump;
use spinejump::RunConfig;

#[test]
fn hessians_evaluated_ahead_change_nothing_but_the_time() {
    let mut c = RunConfig::default();
    c.model = "rigid".into();
    let jump = Jump::build(&c).unwrap();
    let x0 = spinejump::guess::static_guess(&jump);
    let solver = Solver::new(spinejump::solve::settings(&c.solver)).unwrap();
    let problem = StartedAt {
        nlp: &jump.nlp,
        x0: &x0,
    };
    let beside = solver.solve(&problem, None);
    let alone = solver.solve(&FaultInjected::new(problem), None);
    assert!(beside.status.is_success(), "{:?}", beside.status);
    assert_eq!(
        alone.stats.hessians_ahead, 0,
        "the wrapper keeps every call here"
    );
    assert_eq!(alone.stats.iterations, beside.stats.iterations);
    assert_eq!(alone.stats.factorizations, beside.stats.factorizations);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&alone.x),
        bits(&beside.x),
        "the same iterates, bit for bit"
    );
    assert_eq!(bits(&alone.lambda), bits(&beside.lambda));
    eprintln!(
        "{} iterations, {} Hessians evaluated ahead",
        beside.stats.iterations, beside.stats.hessians_ahead
    );
    if std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2 {
        assert!(
            2 * beside.stats.hessians_ahead > beside.stats.iterations,
            "with a spare core most iterations use a Hessian evaluated ahead"
        );
    }
}
