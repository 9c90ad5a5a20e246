//! The interior-point iteration (work in progress: returns `NumericalTrouble` for now).

use crate::{Problem, Settings, Solution, Statistics, Status, WarmStart};

pub(crate) fn solve(
    settings: &Settings,
    problem: &dyn Problem,
    warm_start: Option<&WarmStart>,
) -> Solution {
    let _ = (settings, warm_start);
    let n = problem.num_variables();
    let m = problem.num_constraints();
    let mut x = vec![0.0; n];
    problem.initial_point(&mut x);
    Solution {
        status: Status::NumericalTrouble,
        x,
        objective: f64::NAN,
        constraints: vec![0.0; m],
        lambda: vec![0.0; m],
        z_lower: vec![0.0; n],
        z_upper: vec![0.0; n],
        stats: Statistics::default(),
        history: Vec::new(),
        message: "the interior-point iteration is not implemented yet".into(),
    }
}
