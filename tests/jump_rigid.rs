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

/// Multi-start (slow in the test profile; `spinejump paper` runs it too).
#[test]
#[ignore]
fn rigid_eight_starts_reach_4_70_m() {
    let mut c = RunConfig::default();
    c.guess.starts = 8;
    let o = spinejump::run::run(&c).unwrap();
    assert_solved_and_checked(&o);
    assert_eq!(o.summary.starts.len(), 8);
    assert!(o.summary.d >= 4.70, "best of 8: D = {}", o.summary.d);
}
