//! The hybrid (elastic, lockable spine) model on the paper's sample setup.
//!
//! Issue 4's requirements: with the co-optimized spring and with the paper's fixed spring the
//! solve converges, the independent checker passes every family (the spine's too), the spring
//! lies inside its bounds and the energy audit closes.

#[path = "jump_common.rs"]
mod common;

use common::*;
use spinejump::config::SpringMode;
use spinejump::run::RunOutcome;
use spinejump::RunConfig;

fn hybrid() -> RunConfig {
    RunConfig {
        model: "hybrid".into(),
        ..RunConfig::default()
    }
}

fn paper_spring() -> RunConfig {
    let mut c = hybrid();
    c.spring.mode = SpringMode::Fixed;
    c.spring.k_s = 180.0;
    c.spring.l_rest = 0.7832;
    c
}

/// Solved, and every checked family within tolerance, the spine's included.
fn assert_solved_with_spine(o: &RunOutcome) {
    assert_solved_and_checked(o);
    assert_checked(
        o,
        &[
            "dynamics",
            "hooke",
            "spine_lock",
            "spine_range",
            "spring_bounds",
            "takeoff",
        ],
    );
}

#[test]
fn hybrid_co_optimized_spring_solves_inside_its_bounds() {
    let o = spinejump::run::run(&hybrid()).unwrap();
    let s = &o.summary;
    eprintln!(
        "hybrid: {} D = {:.4} m, k_s = {:?}, l_rest = {:?}, {} iterations",
        s.status, s.d, s.k_s, s.l_rest, s.iterations
    );
    assert_solved_with_spine(&o);
    let (k, l) = (s.k_s.unwrap(), s.l_rest.unwrap());
    assert!((1.0 - 1e-9..=300.0 + 1e-9).contains(&k), "k_s = {k}");
    assert!((0.6 - 1e-9..=1.0 + 1e-9).contains(&l), "l_rest = {l}");
    assert!(k * (l - 0.4) <= 150.0 + 1e-6, "preload {}", k * (l - 0.4));
    // E_s is the preload energy of the spring found.
    assert!((s.e_s - 0.5 * k * (l - 0.4) * (l - 0.4)).abs() < 1e-9);
    // A real forward jump, reported beside the rigid one whatever it is (4.6934 m here).
    assert!(s.d > 4.0, "D = {}", s.d);
    assert_energy_closes(&o, 1e-3);
}

#[test]
fn hybrid_with_the_papers_spring_solves() {
    let o = spinejump::run::run(&paper_spring()).unwrap();
    eprintln!(
        "hybrid, paper's spring: {} D = {:.4} m, {} iterations",
        o.summary.status, o.summary.d, o.summary.iterations
    );
    assert_solved_with_spine(&o);
    assert_eq!(
        (o.summary.k_s, o.summary.l_rest),
        (Some(180.0), Some(0.7832))
    );
    assert_energy_closes(&o, 1e-3);
}
