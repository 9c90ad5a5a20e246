//! Tree parallelism for the multifrontal factorization: the assembly tree is cut into
//! disjoint subtrees handed to parallel tasks and a sequential top that holds every ancestor
//! of them (the "layer L0" of MUMPS; Geist & Ng 1989, "Task scheduling for parallel sparse
//! Cholesky factorization").
//!
//! Starting from the tree's roots, the heaviest candidate subtree is repeatedly replaced by
//! its children (its own front moving to the top), and after every step the candidates are
//! packed into the tasks heaviest first, each to the least loaded task (LPT). The cut with
//! the smallest estimated time — the top's work plus the heaviest task's — is kept, if it
//! saves enough against doing everything in one sequence. The schedule depends only on the
//! symbolic structure, never on the number of threads that run it, so the factorization's
//! arithmetic (and every result) is the same whether the tasks run in parallel or one
//! after the other.
//!
//! A task is a list of whole subtrees, each of which is factorized on its own (its fronts
//! need nothing from outside it), so the factorization hands the subtrees out one at a
//! time to whichever thread is free, highest priority first (a subtree's own work and that
//! of the top's fronts that wait for it), while the calling thread also walks the top as
//! far as the finished subtrees allow: the tasks fix the work's split for the solves, the
//! subtrees are what the factorization hands out. The top's plan waits for a subtree only
//! at the step of its parent, which reads the subtree's contribution block where the
//! subtree left it.

use std::ops::Range;

/// A step of the sequential top, in postorder of the whole tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum TopStep {
    /// Factorize the front at this execution position.
    Front(usize),
    /// Put the place of the contribution block that the root of this subtree (an index of
    /// [`Schedule::subtrees`]) leaves for its parent on the top's stack, where a block
    /// computed in the top would be: the parent reads it from the subtree's own storage.
    Contribution { subtree: usize },
    /// Wait until this subtree is factorized: placed just before the step of its parent,
    /// the first that reads its block. So the top's fronts that do not need the subtree
    /// run before it is done (on the rigid jump's tree the top's chain of 34 fronts does
    /// not need the largest subtree until the root, but comes after it in postorder).
    Await { subtree: usize },
}

/// The result of [`Schedule::new`]; see the fields of the same names in `Symbolic`.
pub(super) struct Schedule {
    pub order: Vec<usize>,
    pub task_begin: Vec<usize>,
    pub subtrees: Vec<Range<usize>>,
    pub task_subtrees: Vec<Range<usize>>,
    pub handout: Vec<usize>,
    pub top_plan: Vec<TopStep>,
}

/// Do not split unless the estimated time drops below this fraction of the sequential one.
const MIN_SAVING: f64 = 0.8;
/// Do not split trees with less estimated work than this (in the units of `cost`, about
/// multiply-adds): below it the threads' hand-over costs more than it saves.
const MIN_WORK: f64 = 50_000.0;
/// At most this many subtrees are expanded while looking for a balanced cut.
const MAX_EXPANSIONS: usize = 256;

impl Schedule {
    /// The schedule of the assembly tree given by its `postorder` (children before parents,
    /// subtrees contiguous), `children` and `is_root`, with `cost(s)` the estimated work of
    /// front `s`, for `n_tasks` tasks. With no worthwhile cut there are no tasks and the top
    /// is the whole postorder.
    pub fn new(
        postorder: &[usize],
        children: &[Vec<usize>],
        is_root: &[bool],
        cost: impl Fn(usize) -> f64,
        n_tasks: usize,
    ) -> Schedule {
        let ns = postorder.len();
        let mut step_of = vec![0; ns];
        let mut work = vec![0.0; ns];
        let mut size = vec![1usize; ns];
        for (step, &s) in postorder.iter().enumerate() {
            step_of[s] = step;
            work[s] += cost(s);
            size[s] += children[s].iter().map(|&c| size[c]).sum::<usize>();
            let w = work[s] + children[s].iter().map(|&c| work[c]).sum::<f64>();
            work[s] = w;
        }
        let roots: Vec<usize> = (0..ns).filter(|&s| is_root[s]).collect();
        let total: f64 = roots.iter().map(|&r| work[r]).sum();
        let bins = if n_tasks > 1 && total >= MIN_WORK {
            best_cut(&roots, children, &work, &cost, n_tasks, total)
        } else {
            None
        };
        let bins = bins.unwrap_or_default();
        // Execution order: each task's subtrees (in postorder), then the top.
        let mut order = Vec::with_capacity(ns);
        let mut task_begin = vec![0];
        let mut subtrees = Vec::new();
        let mut task_subtrees = Vec::new();
        let mut in_task = vec![usize::MAX; ns];
        // For a subtree root with a parent: the subtree's index.
        let mut handover = vec![None; ns];
        for (t, bin) in bins.iter().enumerate() {
            let mut subtree_roots = bin.clone();
            subtree_roots.sort_unstable_by_key(|&r| step_of[r]);
            let first_subtree = subtrees.len();
            for &r in &subtree_roots {
                let start = order.len();
                let first = step_of[r] + 1 - size[r];
                for &s in &postorder[first..=step_of[r]] {
                    in_task[s] = t;
                    order.push(s);
                }
                if !is_root[r] {
                    handover[r] = Some(subtrees.len());
                }
                subtrees.push(start..order.len());
            }
            task_subtrees.push(first_subtree..subtrees.len());
            task_begin.push(order.len());
        }
        // A subtree's priority: its own work and that of the top's fronts from its parent to
        // the root, which cannot begin before it is done (the longest path through it, the
        // "upward rank" of list scheduling). Highest first, ties by index.
        let mut parent = vec![usize::MAX; ns];
        for (s, kids) in children.iter().enumerate() {
            for &c in kids {
                parent[c] = s;
            }
        }
        let mut above = vec![0.0; ns];
        for &s in postorder.iter().rev() {
            if in_task[s] == usize::MAX {
                let p = parent[s];
                above[s] = cost(s) + if p == usize::MAX { 0.0 } else { above[p] };
            }
        }
        let priority = |i: usize| {
            let r = order[subtrees[i].end - 1];
            let p = parent[r];
            work[r] + if p == usize::MAX { 0.0 } else { above[p] }
        };
        let mut handout: Vec<usize> = (0..subtrees.len()).collect();
        handout.sort_by(|&a, &b| priority(b).total_cmp(&priority(a)).then(a.cmp(&b)));
        let mut top_plan = Vec::new();
        for &s in postorder {
            if in_task[s] == usize::MAX {
                top_plan.extend(
                    children[s]
                        .iter()
                        .filter_map(|&c| handover[c])
                        .map(|subtree| TopStep::Await { subtree }),
                );
                top_plan.push(TopStep::Front(order.len()));
                order.push(s);
            } else if let Some(subtree) = handover[s] {
                top_plan.push(TopStep::Contribution { subtree });
            }
        }
        Schedule {
            order,
            task_begin,
            subtrees,
            task_subtrees,
            handout,
            top_plan,
        }
    }
}

/// The subtree roots of each task for the best cut found, or `None` if no cut saves enough.
fn best_cut(
    roots: &[usize],
    children: &[Vec<usize>],
    work: &[f64],
    cost: &impl Fn(usize) -> f64,
    n_tasks: usize,
    total: f64,
) -> Option<Vec<Vec<usize>>> {
    let mut candidates = roots.to_vec();
    let mut top_work = 0.0;
    let mut best: Option<(f64, Vec<Vec<usize>>)> = None;
    // Heaviest first; ties by index, so the cut is deterministic.
    let heavier = |a: &usize, b: &usize| work[*b].total_cmp(&work[*a]).then(a.cmp(b));
    for _ in 0..MAX_EXPANSIONS {
        candidates.sort_unstable_by(heavier);
        let mut load = vec![0.0f64; n_tasks];
        let mut bins = vec![Vec::new(); n_tasks];
        for &s in &candidates {
            let t = (0..n_tasks)
                .min_by(|&a, &b| load[a].total_cmp(&load[b]))
                .unwrap_or(0);
            load[t] += work[s];
            bins[t].push(s);
        }
        let estimate = top_work + load.iter().fold(0.0f64, |m, &l| m.max(l));
        if best.as_ref().is_none_or(|(e, _)| estimate < *e) {
            best = Some((estimate, bins));
        }
        let heaviest = candidates[0];
        // Every later cut keeps at least the top's work and spreads at most the rest evenly:
        // once that bound reaches the best estimate, no further expansion can win.
        let top_after = top_work + cost(heaviest);
        let bound = top_after + (total - top_after) / n_tasks as f64;
        if children[heaviest].is_empty() || best.as_ref().is_some_and(|(e, _)| bound >= *e) {
            break;
        }
        candidates.swap_remove(0);
        candidates.extend_from_slice(&children[heaviest]);
        top_work += cost(heaviest);
    }
    best.filter(|(estimate, _)| *estimate <= MIN_SAVING * total)
        .map(|(_, bins)| bins)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two chains of equal work under a root: one task per chain, the root on top; the top
    /// plan factorizes the root after taking both chains' contribution blocks.
    #[test]
    fn splits_two_equal_chains_under_a_root() {
        // 0 <- 1 <- 2 (chain a), 3 <- 4 <- 5 (chain b), both under 6.
        let children = vec![
            vec![],
            vec![0],
            vec![1],
            vec![],
            vec![3],
            vec![4],
            vec![2, 5],
        ];
        let is_root = [false, false, false, false, false, false, true];
        let postorder = [0, 1, 2, 3, 4, 5, 6];
        let s = Schedule::new(&postorder, &children, &is_root, |_| 1e5, 2);
        assert_eq!(s.task_begin, vec![0, 3, 6]);
        let mut tasks: Vec<Vec<usize>> = (0..2)
            .map(|t| s.order[s.task_begin[t]..s.task_begin[t + 1]].to_vec())
            .collect();
        tasks.sort();
        assert_eq!(tasks, vec![vec![0, 1, 2], vec![3, 4, 5]]);
        assert_eq!(s.order[6], 6);
        assert_eq!(s.subtrees.len(), 2);
        let subtrees: Vec<Range<usize>> = s
            .task_subtrees
            .iter()
            .flat_map(|r| s.subtrees[r.clone()].iter().cloned())
            .collect();
        assert_eq!(subtrees, vec![0..3, 3..6]);
        assert_eq!(
            s.top_plan,
            vec![
                TopStep::Contribution { subtree: 0 },
                TopStep::Contribution { subtree: 1 },
                TopStep::Await { subtree: 0 },
                TopStep::Await { subtree: 1 },
                TopStep::Front(6),
            ]
        );
    }

    /// The rigid jump's shape: a heavy subtree and a chain in the top with small subtrees
    /// hanging from it, under the root. The plan places the heavy subtree's block first
    /// (postorder) but waits for it only at the root, so the top's chain can be factorized
    /// meanwhile; each small subtree is awaited just before the front it hangs from.
    #[test]
    fn the_top_waits_for_a_subtree_only_at_its_parent() {
        // The heavy leaf 0 and the top front 8 under the root 9; the leaves 1, 2, 3 and
        // the front 7 (over the leaves 4, 5, 6) under 8.
        let mut children = vec![vec![]; 10];
        children[7] = vec![4, 5, 6];
        children[8] = vec![1, 2, 3, 7];
        children[9] = vec![0, 8];
        let mut is_root = [false; 10];
        is_root[9] = true;
        let postorder: Vec<usize> = (0..10).collect();
        let cost = |s: usize| match s {
            0 => 3e5,
            7..=9 => 1e4,
            _ => 1e5,
        };
        let s = Schedule::new(&postorder, &children, &is_root, cost, 2);
        // Tasks {2, 7's subtree} and {0, 1, 3}; the top is 8 and 9.
        assert_eq!(s.subtrees, vec![0..1, 1..5, 5..6, 6..7, 7..8]);
        assert_eq!(&s.order[8..], &[8, 9]);
        assert_eq!(
            s.top_plan,
            vec![
                TopStep::Contribution { subtree: 2 },
                TopStep::Contribution { subtree: 3 },
                TopStep::Contribution { subtree: 0 },
                TopStep::Contribution { subtree: 4 },
                TopStep::Contribution { subtree: 1 },
                TopStep::Await { subtree: 3 },
                TopStep::Await { subtree: 0 },
                TopStep::Await { subtree: 4 },
                TopStep::Await { subtree: 1 },
                TopStep::Front(8),
                TopStep::Await { subtree: 2 },
                TopStep::Front(9),
            ]
        );
    }

    /// Three chains of 3, 1 and 2 fronts under a root: the longest is one task, the other two
    /// the other (in postorder), and the threads are handed them heaviest first (the top is
    /// the root alone, above all three).
    #[test]
    fn subtrees_are_handed_out_heaviest_first() {
        // 0 <- 1 <- 2 (a), 3 (b), 4 <- 5 (c), all under 6.
        let children = vec![
            vec![],
            vec![0],
            vec![1],
            vec![],
            vec![],
            vec![4],
            vec![2, 3, 5],
        ];
        let is_root = [false, false, false, false, false, false, true];
        let postorder = [0, 1, 2, 3, 4, 5, 6];
        let s = Schedule::new(&postorder, &children, &is_root, |_| 1e5, 2);
        assert_eq!(s.subtrees, vec![0..3, 3..4, 4..6]);
        assert_eq!(s.task_subtrees, vec![0..1, 1..3]);
        assert_eq!(s.handout, vec![0, 2, 1]);
    }

    /// A subtree's priority counts the top's fronts that wait for it: b (one front) hangs
    /// under the top front 4 (cost 1.5) and the root, c (two fronts) under the root alone,
    /// so b goes before c, though c is heavier.
    #[test]
    fn subtrees_low_under_the_top_go_first() {
        // 0 <- 1 <- 2 (a) and 3 (b) under 4; 5 <- 6 (c); 4 and 6 under the root 7.
        let children = vec![
            vec![],
            vec![0],
            vec![1],
            vec![],
            vec![2, 3],
            vec![],
            vec![5],
            vec![4, 6],
        ];
        let is_root = [false, false, false, false, false, false, false, true];
        let postorder = [0, 1, 2, 3, 4, 5, 6, 7];
        let cost = |s: usize| if s == 4 { 1.5e5 } else { 1e5 };
        let s = Schedule::new(&postorder, &children, &is_root, cost, 2);
        assert_eq!(s.subtrees, vec![0..3, 3..4, 4..6]);
        assert_eq!(s.task_subtrees, vec![0..1, 1..3]);
        // a: 3 + 1.5 + 1, b: 1 + 1.5 + 1, c: 2 + 1.
        assert_eq!(s.handout, vec![0, 1, 2]);
    }

    /// A single chain cannot be split (no cut saves 20 %), and neither can a small tree or
    /// one task: everything is the top, in postorder.
    #[test]
    fn chains_small_trees_and_one_task_are_not_split() {
        let children = vec![vec![], vec![0], vec![1]];
        let is_root = [false, false, true];
        let postorder = [0, 1, 2];
        let sequential = |s: &Schedule| {
            s.task_begin == vec![0]
                && s.order == vec![0, 1, 2]
                && s.top_plan == vec![TopStep::Front(0), TopStep::Front(1), TopStep::Front(2)]
        };
        assert!(sequential(&Schedule::new(
            &postorder,
            &children,
            &is_root,
            |_| 1e5,
            2
        )));
        let two = vec![vec![], vec![], vec![0, 1]];
        assert!(sequential(&Schedule::new(
            &postorder,
            &two,
            &is_root,
            |_| 10.0,
            2
        )));
        assert!(sequential(&Schedule::new(
            &postorder,
            &two,
            &is_root,
            |_| 1e5,
            1
        )));
    }

    /// Two disconnected trees go to two tasks with no top at all; their roots hand over
    /// no contribution block.
    #[test]
    fn separate_trees_need_no_top() {
        let children = vec![vec![], vec![0], vec![], vec![2]];
        let is_root = [false, true, false, true];
        let postorder = [0, 1, 2, 3];
        let s = Schedule::new(&postorder, &children, &is_root, |_| 1e5, 2);
        assert_eq!(s.task_begin, vec![0, 2, 4]);
        assert!(s.top_plan.is_empty());
    }
}
