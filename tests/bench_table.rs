//! `spinejump bench`: its rows are the runs they time, and `--vs-ipopt` needs the `ipopt`
//! feature (with it, IPOPT gets the same NLP and start).

use spinejump::RunConfig;

/// The sample setup on a 0.05 s step with few iterations: the bookkeeping, not the optimum.
fn coarse() -> RunConfig {
    let mut c = RunConfig::default();
    c.schedule.time_step = 0.05;
    c.solver.max_iter = 200;
    c
}

#[test]
fn bench_rows_are_the_static_guess_runs_they_time() {
    let base = coarse();
    let rows = spinejump::bench::measure(&base, 1, false).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.model.as_str()).collect::<Vec<_>>(),
        ["rigid", "hybrid"]
    );
    for r in &rows {
        let mut c = base.clone();
        c.model = r.model.clone();
        let o = spinejump::run::run(&c).unwrap();
        assert_eq!(r.ours.status, o.summary.status, "{}", r.model);
        assert_eq!(r.ours.iterations, o.summary.iterations, "{}", r.model);
        assert_eq!(r.ours.distance, o.summary.d, "{}", r.model);
        // At a solution the objective is -v_cx v_cz of the takeoff, D = 2 v_cx v_cz / g.
        if r.ours.status == "Solved" {
            assert!((r.ours.distance + 2.0 * r.ours.objective / 9.81).abs() < 1e-6);
        }
        assert!(r.ours.evaluation + r.ours.factorization <= r.ours.wall);
        assert!(r.ipopt.is_none());
        // The factorization on one thread is the same arithmetic.
        assert_eq!(r.one_thread.iterations, r.ours.iterations, "{}", r.model);
        assert_eq!(r.one_thread.distance, r.ours.distance, "{}", r.model);
    }
    let text = spinejump::bench::format_rows(&rows, 1);
    assert!(text.contains("rigid") && text.contains("hybrid") && !text.contains("IPOPT"));
}

#[cfg(not(feature = "ipopt"))]
#[test]
fn vs_ipopt_without_the_feature_says_how_to_rebuild() {
    let e = spinejump::bench::measure(&coarse(), 1, true)
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("--features ipopt"), "{e}");
}

#[cfg(feature = "ipopt")]
#[test]
fn vs_ipopt_solves_the_same_nlp_from_the_same_start() {
    let mut base = coarse();
    base.solver.max_iter = 3000;
    let rows = spinejump::bench::measure(&base, 1, true).unwrap();
    let rigid = &rows[0];
    let ip = rigid.ipopt.as_ref().expect("IPOPT row");
    assert_eq!(ip.status, "Solved");
    assert!((ip.distance + 2.0 * ip.objective / 9.81).abs() < 1e-6);
    assert!(spinejump::bench::format_rows(&rows, 1).contains("wall-time ratio"));
}

/// The benchmark names the machine it ran on.
#[test]
fn the_machine_line_names_the_cpu_count() {
    let line = spinejump::bench::machine();
    let n = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert!(line.starts_with("machine: "), "{line}");
    assert!(line.ends_with(&format!(", {n} logical CPUs")), "{line}");
}

/// The host check times a real load: positive times, the median not below the best, and its
/// line says what it measured.
#[test]
fn the_host_check_times_its_load() {
    let c = spinejump::bench::host_check();
    assert!(c.best_ms > 0.0 && c.best_ms.is_finite(), "{c:?}");
    assert!(c.median_ms >= c.best_ms, "{c:?}");
    let line = c.to_string();
    assert!(
        line.starts_with("a 256 KB multiply-add load took "),
        "{line}"
    );
    assert!(line.contains("x the best"), "{line}");
}

/// With a second CPU the check also runs on a second thread at the same time, and its line
/// names both.
#[test]
fn the_host_check_runs_beside_a_second_thread() {
    let c = spinejump::bench::host_check_beside();
    assert!(c.this_thread.best_ms > 0.0, "{c:?}");
    let two_cpus = std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
    assert_eq!(c.second_thread.is_some(), two_cpus, "{c:?}");
    let line = c.to_string();
    assert!(line.starts_with("this thread: a 256 KB"), "{line}");
    if let Some(second) = c.second_thread {
        assert!(second.median_ms >= second.best_ms, "{c:?}");
        assert!(
            line.contains("; a second thread at the same time: a 256 KB"),
            "{line}"
        );
    }
}
