//! The rigid model on the paper's sample setup (issue 4's targets).

#[path = "jump_common.rs"]
mod common;

use common::*;
use spinejump::config::HindKnee;
use spinejump::RunConfig;

#[test]
fn rigid_static_guess_solves_beyond_4_45_m() {
    let o = spinejump::run::run(&RunConfig::default()).unwrap();
    let s = &o.summary;
    eprintln!(
        "rigid: D = {:.4} m after {} iterations, audit {:?}",
        s.d, s.iterations, o.energetics.audit
    );
    assert_solved_and_checked(&o);
    assert!(s.d >= 4.45, "D = {}", s.d);
    // D is 2 v_cx v_cz / g of the checked takeoff velocity.
    assert!((s.d - 2.0 * s.vx * s.vz / 9.81).abs() < 1e-9);
    assert!(s.theta_t2 <= 1e-9 && s.thetadot_t2 >= -1e-9);
    assert_energy_closes(&o, 1e-6);
    // Reported energy figures are consistent with each other.
    assert!(s.e_m >= s.e_m_positive && s.e_m_positive >= s.e_m_net);
    assert!(
        (s.cvr - s.e_k / s.e_m).abs() < 1e-12,
        "rigid has no spring energy"
    );
}

#[test]
fn hind_knee_backward_solves_and_jumps_shorter() {
    let mut c = RunConfig::default();
    c.pose.hind_knee = HindKnee::Backward;
    let o = spinejump::run::run(&c).unwrap();
    assert_solved_and_checked(&o);
    assert!(
        o.trajectory.q_legs.iter().all(|q| q[3] > 0.0),
        "hind knee stays backward"
    );
    assert!(o.summary.d < 4.45, "knee-backward D = {}", o.summary.d);
}

/// Multi-start: the static guess and seeds 0..=6 of the forward-moving guesses. With the
/// solver of this writing the static guess ends at 4.4942 m and seeds 2 and 4 reach the better
/// basin (4.7079 m); which start finds it depends on the solver's path, the best must.
#[test]
fn rigid_eight_starts_reach_4_70_m() {
    let mut c = RunConfig::default();
    c.guess.starts = 8;
    let o = spinejump::run::run(&c).unwrap();
    let s = &o.summary;
    eprintln!(
        "starts: {:?}",
        s.starts
            .iter()
            .map(|st| (st.kind.clone(), st.status.clone(), st.d))
            .collect::<Vec<_>>()
    );
    assert_solved_and_checked(&o);
    assert_eq!(s.starts.len(), 8);
    assert_eq!(s.starts[0].kind, "static");
    for (i, st) in s.starts.iter().enumerate().skip(1) {
        assert_eq!(st.seed, Some(i as u64 - 1), "{}", st.kind);
    }
    assert!(s.d >= 4.70, "best of 8: D = {}", s.d);
    // The kept start is the farthest solved one.
    let farthest = s
        .starts
        .iter()
        .filter(|st| st.status == "Solved" || st.status == "SolvedToAcceptableLevel")
        .map(|st| st.d)
        .fold(f64::MIN, f64::max);
    assert_eq!(s.d, farthest);
}

/// The forward-moving guesses are deterministic per seed and differ between seeds.
#[test]
fn seeded_guesses_are_deterministic_and_distinct() {
    let jump = spinejump::Jump::build(&RunConfig::default()).unwrap();
    let a = spinejump::guess::seeded_guess(&jump, 3);
    let b = spinejump::guess::seeded_guess(&jump, 3);
    let c = spinejump::guess::seeded_guess(&jump, 4);
    assert_eq!(a, b);
    assert_ne!(a, c);
    // They move forward and up: the takeoff node's torso is ahead of and above the start.
    let n = jump.schedule.n_intervals;
    let t = jump.decode(&a);
    assert!(t.q_body[n][0] > t.q_body[0][0] && t.q_body[n][1] > t.q_body[0][1]);
    assert!(
        t.qd_body[n][0] > 1.0 && t.qd_body[n][1] > 1.0,
        "{:?}",
        t.qd_body[n]
    );
}
