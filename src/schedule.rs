//! The contact and spine schedule in node indices.
//!
//! Times are converted once to integer node indices (`k = (T - T0) / T_s`); everything else
//! works with indices, so "is node k before liftoff?" is exact.

use crate::config::{ConfigError, ScheduleConfig};

/// Event nodes of a jump. Nodes are `0..=n_intervals`; interval `k` joins nodes `k`, `k + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Number of intervals `N = (T2 - T0) / T_s`; takeoff is node `N`.
    pub n_intervals: usize,
    /// Fore-foot liftoff node `K1`: the fore foot is on the ground at nodes `0..=K1` and pushes
    /// on intervals `0..K1`.
    pub liftoff: usize,
    /// Spine release node `K3`: locked at `l_s,min` at nodes `0..=K3`.
    pub release: usize,
    /// Spine lock node `K4`: locked at the final value at nodes `K4..=N`.
    pub lock: usize,
    /// Time step `T_s` (s).
    pub time_step: f64,
    /// Start time `T0` (s).
    pub start: f64,
}

impl Schedule {
    /// Convert and check a schedule: every event a whole number of steps after `T0`,
    /// `T0 < T1 < T2`, and (models with a spine) `T0 <= T3 < T4 <= T2`.
    pub fn new(config: &ScheduleConfig, has_spine: bool) -> Result<Schedule, ConfigError> {
        let [t0, t1, t2, t3, t4] = config.times;
        let ts = config.time_step;
        if !(ts.is_finite() && ts > 0.0) {
            return Err(ConfigError::invalid(
                "schedule.time_step",
                format!("must be > 0, got {ts}"),
            ));
        }
        let names = ["T0", "T1", "T2", "T3", "T4"];
        let mut nodes = [0usize; 5];
        for (i, &t) in config.times.iter().enumerate() {
            let field = format!("schedule.times[{i}] ({})", names[i]);
            if !t.is_finite() {
                return Err(ConfigError::invalid(
                    field,
                    format!("must be finite, got {t}"),
                ));
            }
            let steps = (t - t0) / ts;
            let rounded = steps.round();
            if (steps - rounded).abs() > 1e-6 * steps.abs().max(1.0) {
                return Err(ConfigError::invalid(
                    field,
                    format!(
                        "{t} s is not T0 plus a whole number of time steps T_s = {ts} s \
                         ({steps:.4} steps)"
                    ),
                ));
            }
            if rounded < 0.0 {
                return Err(ConfigError::invalid(
                    field,
                    format!("{t} s lies before T0 = {t0} s"),
                ));
            }
            nodes[i] = rounded as usize;
        }
        let order = |field: &str, rule: String| Err(ConfigError::invalid(field, rule));
        if !(t0 < t1) {
            return order(
                "schedule.times",
                format!("needs T0 < T1 (got T0 = {t0}, T1 = {t1})"),
            );
        }
        if !(t1 < t2) {
            return order(
                "schedule.times",
                format!("needs T1 < T2 (got T1 = {t1}, T2 = {t2})"),
            );
        }
        if has_spine {
            if !(t3 < t4) {
                return order(
                    "schedule.times",
                    format!("needs T3 < T4 (got T3 = {t3}, T4 = {t4})"),
                );
            }
            if !(t4 <= t2) {
                return order(
                    "schedule.times",
                    format!(
                        "needs T4 <= T2: the spine locks before takeoff (got T4 = {t4}, T2 = {t2})"
                    ),
                );
            }
        }
        Ok(Schedule {
            n_intervals: nodes[2],
            liftoff: nodes[1],
            release: nodes[3],
            lock: nodes[4],
            time_step: ts,
            start: t0,
        })
    }

    /// Time of node `k` (s).
    pub fn time(&self, k: usize) -> f64 {
        self.start + k as f64 * self.time_step
    }

    /// Number of nodes `N + 1`.
    pub fn n_nodes(&self) -> usize {
        self.n_intervals + 1
    }

    /// Whether the fore foot is on the ground at node `k`.
    pub fn fore_stance_node(&self, k: usize) -> bool {
        k <= self.liftoff
    }

    /// Whether the fore foot pushes on interval `k`.
    pub fn fore_stance_interval(&self, k: usize) -> bool {
        k < self.liftoff
    }

    /// The spine's mode at node `k`.
    pub fn spine_node(&self, k: usize) -> SpineMode {
        if k <= self.release {
            SpineMode::LockedInitial
        } else if k >= self.lock {
            SpineMode::LockedFinal
        } else {
            SpineMode::Elastic
        }
    }

    /// Whether Hooke's law holds on interval `k` (`[T3, T4)`).
    pub fn spring_interval(&self, k: usize) -> bool {
        k >= self.release && k < self.lock
    }
}

/// The spine's state at a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpineMode {
    LockedInitial,
    Elastic,
    LockedFinal,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_schedule_in_nodes() {
        let s = Schedule::new(&ScheduleConfig::default(), true).unwrap();
        assert_eq!(
            (s.n_intervals, s.liftoff, s.release, s.lock),
            (50, 25, 20, 40)
        );
        assert_eq!(s.spine_node(20), SpineMode::LockedInitial);
        assert_eq!(s.spine_node(21), SpineMode::Elastic);
        assert_eq!(s.spine_node(40), SpineMode::LockedFinal);
        assert!(s.spring_interval(20) && s.spring_interval(39) && !s.spring_interval(40));
        assert!(s.fore_stance_node(25) && !s.fore_stance_interval(25));
    }

    #[test]
    fn not_a_multiple_names_the_field() {
        let c = ScheduleConfig {
            times: [0.0, 0.51, 1.0, 0.4, 0.8],
            time_step: 0.02,
        };
        let e = Schedule::new(&c, true).unwrap_err().to_string();
        assert!(e.contains("T1") && e.contains("whole number"), "{e}");
    }

    #[test]
    fn out_of_order_is_rejected() {
        let c = ScheduleConfig {
            times: [0.0, 0.5, 1.0, 0.8, 0.4],
            time_step: 0.02,
        };
        let e = Schedule::new(&c, true).unwrap_err().to_string();
        assert!(e.contains("T3 < T4"), "{e}");
        // Without a spine T3 and T4 do not matter.
        assert!(Schedule::new(&c, false).is_ok());
        let c = ScheduleConfig {
            times: [0.0, 1.0, 0.5, 0.4, 0.5],
            time_step: 0.02,
        };
        assert!(Schedule::new(&c, false)
            .unwrap_err()
            .to_string()
            .contains("T1 < T2"));
    }
}
