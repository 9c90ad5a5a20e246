//! A multifrontal sparse symmetric indefinite LDLᵀ with threshold partial pivoting (1×1 and
//! 2×2 pivots) and delayed pivots — the project's own factorization, in the spirit of MA57,
//! MUMPS and HSL_MA97 (Duff & Reid 1983; Duff 2004; Hogg & Scott 2013).
//!
//! **Symbolic phase** (once per pattern): faer's symbolic supernodal Cholesky provides the
//! fill-reducing ordering (AMD, postordered), the supernode partition (with faer's relaxed
//! amalgamation) and each supernode's row structure; the assembly tree joins a supernode to
//! the one holding its first off-diagonal row.
//!
//! **Numeric phase** (per call): the fronts are visited in a postorder of the assembly tree.
//! A front holds, in this order, the pivots its children could not eliminate (delayed), the
//! supernode's own columns, and its off-diagonal rows; the first two groups are *fully
//! summed*. The original entries and the children's contribution blocks are assembled
//! (extend-add), then the fully summed columns are eliminated with threshold pivoting:
//! a candidate column `j` is accepted as a 1×1 pivot if `|a_jj| ≥ u · max_{i≠j} |a_ij|`, and
//! with its largest fully summed off-diagonal partner `r` as a 2×2 pivot `P` if
//! `|P⁻¹| · (max_{i∉{j,r}} |a_ij|, max_{i∉{j,r}} |a_ir|)ᵀ ≤ (1/u, 1/u)` (MA57's test; the
//! column maxima run over the whole front, so the growth of the entries of `L` is at most
//! `1/u`). Candidates that pass neither test are **delayed**: passed, already updated, to the
//! parent front inside the contribution block. A root front has nothing left to delay to;
//! when no candidate passes there, the Bunch–Kaufman rule (α = (1+√17)/8) picks a pivot, which
//! always exists unless the remaining matrix has a zero column. The Schur complement of the
//! contribution block is one dense update after the front's pivots (in register tiles, see
//! [`subtract_products`]; faer's triangular `matmul` for very large blocks).
//!
//! The inertia is counted from the 1×1 and 2×2 blocks of `D` (Sylvester). A fully summed
//! column that is exactly zero, a pivot below [`ZERO_PIVOT`] in magnitude, or a non-finite
//! value make the factorization report [`LinearSolverError::Singular`].

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

use faer::linalg::matmul::triangular::{matmul as tri_matmul, BlockStructure};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Accum, MatMut, MatRef, Par, Side};

use super::pairing::paired_amd_order;
use super::parts::DisjointWrites;
use super::spinning_worker::SpinningWorker;
use super::subtree_schedule::{Schedule, TopStep};
use super::vector_width::with_avx2;
use super::{block_inertia, Inertia, LinearSolver, LinearSolverError, SymmetricPattern};

/// Pivots (1×1 values, 2×2 determinants) at or below this magnitude count as zero.
pub const ZERO_PIVOT: f64 = 1e-300;

/// Contribution-block updates with at least this many multiply-adds (`nc² ne`) use faer's
/// dense product; smaller ones a plain loop. Measured on the jump and OCP problems (fronts
/// below ~250 rows): calling faer's product per front made the *rest* of the program
/// (function evaluations, line search) 3–10× slower, presumably a CPU state left behind by
/// its wide-vector kernels, while the plain loop factorizes as fast; hence the high bar.
const DENSE_PRODUCT_MIN: usize = 1 << 20;

/// Number of parallel tasks the assembly tree is cut into (this machine's 2 cores; the cut,
/// and with it the arithmetic, does not depend on the threads actually available).
const PARALLEL_TASKS: usize = 2;

/// How long the subtree worker spins after a job before it parks: longer than the gap
/// between one interior-point iteration's factorization and the next (0.3–0.5 ms measured
/// on the jump), so that it is awake when the next one forks.
const WORKER_SPIN: std::time::Duration = std::time::Duration::from_millis(2);

/// Estimated fixed cost of a front (assembly, bookkeeping) in multiply-adds, for the cut.
const FRONT_OVERHEAD: f64 = 64.0;

/// Fronts of at most this many rows are zeroed whole (one call) rather than column by
/// column: most of the jump's 1 100 fronts have fewer than 10 rows.
const SMALL_FRONT: usize = 16;

/// Bunch–Kaufman's α = (1 + √17)/8, minimizing the element growth bound.
const BK_ALPHA: f64 = 0.640_388_203_202_208;

/// Rows whose diagonal is below this fraction of their largest off-diagonal entry count as
/// weak for the pairing of the AMD ordering (MA57's default pivot threshold).
const WEAK_DIAGONAL: f64 = 0.01;

/// Tuning of [`Multifrontal`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultifrontalParams {
    /// Pivot threshold `u` in (0, 0.5]: a pivot is accepted when it is at least `u` times the
    /// largest other entry of its column (MA57's `CNTL(1)`). Larger values are more stable
    /// (entries of `L` bounded by `1/u`) but delay more pivots. The default `1e-8` is
    /// IPOPT's `ma57_pivtol`: the interior-point method refines every solve and raises the
    /// threshold (see `max_threshold`) only when refinement cannot make a solve accurate. On
    /// the jump's KKT matrices it delays ~100 pivots per factorization where `u = 0.01`
    /// delays ~2 000, and factorizes 2–3× faster.
    pub threshold: f64,
    /// Largest threshold [`LinearSolver::increase_quality`] raises `threshold` to
    /// (`u ← u^{3/4}` per call; IPOPT's `ma57_pivtolmax`, `1e-4`).
    pub max_threshold: f64,
    /// With the AMD ordering: order the compressed graph in which every row with a weak
    /// diagonal is paired with a neighbour (see `pairing.rs`), computed from the values of
    /// the first factorization after `analyze`. Cuts the delayed pivots of KKT matrices.
    pub pair_weak_diagonals: bool,
    /// Factorize (and solve with) two independent parts of the assembly tree at once, on
    /// this thread and a second one that spins between jobs (see `subtree_schedule.rs` and
    /// `spinning_worker.rs`); the second thread is used only if the machine has a spare core
    /// and the call does not come from a job of a rayon pool with several threads (a sweep
    /// or multi-start already keeps the cores busy). The cut depends only on the symbolic
    /// structure, so every result is bit-identical with `false`, which runs the same tasks
    /// one after the other.
    pub parallel_subtrees: bool,
}

impl Default for MultifrontalParams {
    fn default() -> Self {
        MultifrontalParams {
            threshold: 1e-8,
            max_threshold: 1e-4,
            pair_weak_diagonals: true,
            parallel_subtrees: true,
        }
    }
}

/// Multifrontal LDLᵀ with threshold pivoting and delayed pivots (see the module docs).
pub struct Multifrontal {
    params: MultifrontalParams,
    ordering: crate::KktOrdering,
    /// The analyzed pattern, kept until the symbolic phase is done (it waits for the first
    /// values when the ordering pairs weak diagonals).
    pattern: Option<SymmetricPattern>,
    symbolic: Option<Symbolic>,
    numeric: Numeric,
    factored: bool,
    /// The second thread for the subtree tasks (see `parallel_subtrees`), spawned at the
    /// first factorization that has two tasks.
    worker: Option<SpinningWorker>,
    worker_tried: bool,
}

/// The result of the symbolic analysis.
struct Symbolic {
    n: usize,
    nnz: usize,
    /// `fwd[new] = old`.
    fwd: Vec<usize>,
    /// First column of each supernode, plus `n` at the end (permuted numbering).
    sn_begin: Vec<usize>,
    /// Off-diagonal row structure of supernode `s`: `sn_rows[sn_row_ptr[s]..sn_row_ptr[s+1]]`.
    sn_row_ptr: Vec<usize>,
    sn_rows: Vec<usize>,
    /// Number of children of each supernode in the assembly tree.
    n_children: Vec<usize>,
    /// Whether a supernode is a root of the assembly tree.
    is_root: Vec<bool>,
    /// The supernodes in execution order: the subtrees of parallel task 0, then of task 1,
    /// ... (each task's subtrees in postorder), then the sequential top of the tree in
    /// postorder.
    order: Vec<usize>,
    /// The execution positions of each subtree (task 0's first, in order).
    subtrees: Vec<Range<usize>>,
    /// The subtrees (indices of `subtrees`) of each parallel task; empty when the tree is
    /// not cut.
    task_subtrees: Vec<Range<usize>>,
    /// The subtrees (indices of `subtrees`) in the order the threads take them: highest
    /// priority first (see `Schedule::new` and [`factor_tree`]).
    handout: Vec<usize>,
    /// The sequential top, in postorder of the whole tree.
    top_plan: Vec<TopStep>,
    /// Per row (caller's numbering): the task whose fronts eliminate it, or
    /// [`super::SEPARATOR`] for the top's (see [`LinearSolver::row_parts`]).
    row_part: Vec<u8>,
    /// The lower triangle of the permuted matrix by column `j`, entries `a_ptr[j]..a_ptr[j+1]`:
    /// each one's row as its position in the front of `j`'s supernode not counting the
    /// delayed pivots that come first (the supernode's columns, then its off-diagonal
    /// rows; fixed by the symbolic structure, so a factorization need not look rows up),
    /// and the position of its value in the caller's value array (32 bits: read at every
    /// factorization, half the memory traffic of `usize`; [`Symbolic::new`] checks that
    /// the dimension and the number of entries fit).
    a_ptr: Vec<usize>,
    a_local: Vec<u32>,
    a_src: Vec<u32>,
}

/// One eliminated front, borrowed from a [`FactorStore`]: its rows (permuted global
/// indices, pivots first), `L` and `D`.
#[derive(Clone, Copy)]
struct NodeFactor<'a> {
    rows: &'a [usize],
    /// Number of pivots eliminated in this front.
    ne: usize,
    /// `L` restricted to the front's `ne` columns below the diagonal (unit diagonal
    /// implied), packed by columns: column `k` holds rows `k + 1..rows.len()` from
    /// [`packed_len`]`(nf, k)` on (its entry in row `k + 1` is zero inside a 2×2 pivot).
    l: &'a [f64],
    /// Diagonal of this front's block of `D`, in pivot order.
    diag: &'a [f64],
    /// `off[k] != 0` couples pivots `k` and `k + 1` in a 2×2 block of `D`.
    off: &'a [f64],
}

/// Length of the first `k` columns of a front's `L` below the diagonal (`nf` rows): where
/// column `k` starts in the packed storage of [`FactorStore::l`].
fn packed_len(nf: usize, k: usize) -> usize {
    k * nf - k * (k + 1) / 2
}

/// Where one front's factor lies in its [`FactorStore`].
#[derive(Clone, Copy)]
struct FrontSpan {
    rows: usize,
    nf: usize,
    ne: usize,
    l: usize,
    pivots: usize,
}

/// The factors of one sequence of fronts (a parallel task, or the top), in execution
/// order, each kind in one array: a factorization appends to them front after front and a
/// solve reads them in the same order (or its reverse), so both stream through memory
/// instead of visiting four separate allocations per front (most fronts are tiny: a
/// factorization of the jump's KKT matrix writes about a thousand of them).
#[derive(Default)]
struct FactorStore {
    spans: Vec<FrontSpan>,
    rows: Vec<usize>,
    /// `L` packed by columns below the diagonal ([`NodeFactor::l`]): the upper triangle of
    /// a front's pivot block is not kept, a quarter of `L` on the jump's KKT matrices, so
    /// that the solves sweep through it (on a hybrid KKT matrix 56 800 entries instead of 73 600,
    /// 455 KB instead of 589 KB) nearly fits in a 512 KB second-level cache.
    l: Vec<f64>,
    /// `D` in pivot order: the diagonal, and `off[k] != 0` coupling pivots `k`, `k + 1`.
    diag: Vec<f64>,
    off: Vec<f64>,
}

impl FactorStore {
    fn clear(&mut self) {
        self.spans.clear();
        self.rows.clear();
        self.l.clear();
        self.diag.clear();
        self.off.clear();
    }

    #[inline]
    fn view(&self, f: FrontSpan) -> NodeFactor<'_> {
        NodeFactor {
            rows: &self.rows[f.rows..f.rows + f.nf],
            ne: f.ne,
            l: &self.l[f.l..f.l + packed_len(f.nf, f.ne)],
            diag: &self.diag[f.pivots..f.pivots + f.ne],
            off: &self.off[f.pivots..f.pivots + f.ne],
        }
    }

    /// The fronts in the order stored.
    fn fronts(&self) -> impl DoubleEndedIterator<Item = NodeFactor<'_>> + ExactSizeIterator {
        self.spans.iter().map(|&f| self.view(f))
    }
}

/// A contribution block waiting for its parent on the contribution stack: `m` rows (the
/// first `n_delayed` of them delayed pivots) at `cb_rows[row_start..]`, and the lower
/// triangle of the dense Schur complement packed by columns at `cb_values[value_start..]`.
/// On the top's stack a block can instead be a subtree's (`subtree`), which holds it as
/// the only block of its own stack: the parent reads it there, once the subtree is done,
/// and the top keeps only its place (`row_start` and `value_start` then mark where the
/// top's arrays stood, for the pop).
#[derive(Clone, Copy)]
struct Contribution {
    row_start: usize,
    value_start: usize,
    m: usize,
    n_delayed: usize,
    subtree: Option<usize>,
}

/// A contribution block's rows and packed values.
struct BlockView<'a> {
    rows: &'a [usize],
    values: &'a [f64],
    n_delayed: usize,
}

/// One thread's scratch space for eliminating fronts.
#[derive(Default)]
struct FrontScratch {
    /// The current front, dense and column-major.
    front: Vec<f64>,
    /// `L₂ D` of the contribution block's update.
    work: Vec<f64>,
    /// Local position of a global index in the current front, kept only while a front with
    /// children places their rows (`usize::MAX` otherwise, as between fronts).
    pos: Vec<usize>,
    /// Positions in the current front of a child's contribution rows.
    child_pos: Vec<usize>,
}

/// The factors of one sequence of fronts — a subtree, or the sequential top — and its
/// stack of contribution blocks waiting for their parents.
#[derive(Default)]
struct Sequence {
    store: FactorStore,
    stack: Vec<Contribution>,
    cb_rows: Vec<usize>,
    cb_values: Vec<f64>,
    /// Pivots this sequence delayed in the last factorization.
    delayed: usize,
    /// Inertia of the pivots this sequence eliminated in the last factorization.
    inertia: Inertia,
    /// The rows this subtree's fronts eliminated (recorded with its factorization, for the
    /// solves; empty for the top).
    own_rows: Vec<usize>,
    /// Whether the calling thread, not the worker, factorized this subtree last (see
    /// [`Numeric::solve_lead`]).
    on_caller: bool,
}

/// A parallel task's share of a solve.
#[derive(Default)]
struct TaskSolve {
    /// The task's own copy of the solution vector (only the rows it touches are used).
    y: Vec<f64>,
    /// The top's rows the task's fronts update (see [`TaskSolve::record_top_rows`]); the
    /// rows they eliminate are their subtrees' [`Sequence::own_rows`].
    top_rows: Vec<usize>,
    /// All `false` between calls: which rows `record_top_rows` has taken.
    seen: Vec<bool>,
    /// A front's entries of `y`.
    local: Vec<f64>,
}

#[derive(Default)]
struct Numeric {
    /// The top's fronts (the subtrees' come first in the execution order of
    /// [`Symbolic::order`]).
    top: Sequence,
    /// The scratch of this thread (which also factorizes the top) and of the worker.
    scratch: [FrontScratch; 2],
    /// The subtrees' factors, each claimed by one thread during a factorization (see
    /// [`factor_tree`]); per factorization a subtree's lock is taken by the thread that
    /// factorizes it and twice by the top's front that reads its contribution block.
    subtrees: Vec<Mutex<Sequence>>,
    tasks: Vec<TaskSolve>,
    /// The task whose share of a solve this thread takes when the worker takes the other
    /// (set by each factorization): the one with more of the factors this thread wrote,
    /// which its cache still holds (ties: the one with more factors). Measured in the jump
    /// (`spinejump bench`, the choices alternating at every solve): against task 0 always,
    /// the larger task on this thread made the hybrid's two-thread solves 0.79–0.83 × as
    /// long and the rigid's 1.00 × (on both, this thread had factorized the larger task's
    /// largest subtree); against the larger task, this rule made the rigid's 0.95 × as
    /// long (on it, the worker factorizes the largest subtree and a share of the many
    /// small ones, dynamically, so the larger task is not always this thread's).
    solve_lead: usize,
    x: Vec<f64>,
    /// A front's entries of `x` in the top's solve.
    local: Vec<f64>,
    /// Pivots delayed at least once in the last factorization (a diagnostic).
    delayed: usize,
}

/// A subtree's factors through `&mut` access, which needs no locking (poisoning is
/// irrelevant here: a factorization that panicked is redone from scratch).
fn unlocked(cell: &mut Mutex<Sequence>) -> &mut Sequence {
    cell.get_mut().unwrap_or_else(PoisonError::into_inner)
}

/// A subtree's factors under its lock.
fn locked(cell: &Mutex<Sequence>) -> MutexGuard<'_, Sequence> {
    cell.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Multifrontal {
    /// A factorization with the given fill-reducing ordering and default parameters.
    pub fn new(ordering: crate::KktOrdering) -> Multifrontal {
        Multifrontal::with_params(ordering, MultifrontalParams::default())
    }

    /// A factorization with the given ordering and parameters; thresholds outside
    /// (0, 0.5] are clamped into it, and `max_threshold` to at least `threshold`.
    pub fn with_params(ordering: crate::KktOrdering, params: MultifrontalParams) -> Multifrontal {
        let clamp = |u: f64, default: f64| {
            if u.is_nan() {
                default
            } else {
                u.clamp(f64::MIN_POSITIVE, 0.5)
            }
        };
        let defaults = MultifrontalParams::default();
        let threshold = clamp(params.threshold, defaults.threshold);
        let max_threshold = clamp(params.max_threshold, defaults.max_threshold).max(threshold);
        Multifrontal {
            params: MultifrontalParams {
                threshold,
                max_threshold,
                ..params
            },
            ordering,
            pattern: None,
            symbolic: None,
            numeric: Numeric::default(),
            factored: false,
            worker: None,
            worker_tried: false,
        }
    }

    /// Number of pivots the last factorization delayed from a front to its parent (counted
    /// once per delay, so a pivot delayed twice counts twice).
    pub fn delayed_pivots(&self) -> usize {
        self.numeric.delayed
    }

    /// Size (rows) of the largest front of the last factorization and the number of fronts.
    pub fn largest_front(&self) -> (usize, usize) {
        self.numeric
            .fold_fronts((0, 0), |(max, count), f| (max.max(f.rows.len()), count + 1))
    }

    /// The pivot threshold the next factorization uses.
    pub fn threshold(&self) -> f64 {
        self.params.threshold
    }

    /// Number of subtree tasks the assembly tree is cut into (0 when it is not cut, or before
    /// the symbolic analysis), and whether a second thread runs them.
    pub fn subtree_tasks(&self) -> (usize, bool) {
        let tasks = self.symbolic.as_ref().map_or(0, |s| s.task_subtrees.len());
        (tasks, self.worker.is_some())
    }

    /// Number of 2×2 pivots in the last factorization.
    pub fn two_by_two_pivots(&self) -> usize {
        self.numeric.fold_fronts(0, |pairs, f| {
            pairs + f.off.iter().filter(|v| **v != 0.0).count()
        })
    }
}

impl LinearSolver for Multifrontal {
    fn analyze(&mut self, pattern: &SymmetricPattern) -> Result<(), LinearSolverError> {
        self.factored = false;
        self.symbolic = None;
        self.pattern = None;
        if pattern.col_ptr.len() != pattern.dim + 1
            || pattern.col_ptr[pattern.dim] != pattern.row_idx.len()
            || pattern.row_idx.iter().any(|&r| r >= pattern.dim)
        {
            return Err(LinearSolverError::Analysis("malformed pattern".into()));
        }
        if self.params.pair_weak_diagonals && self.ordering == crate::KktOrdering::Amd {
            self.pattern = Some(pattern.clone());
        } else {
            self.symbolic = Some(Symbolic::new(pattern, self.ordering, None)?);
        }
        Ok(())
    }

    fn factorize(&mut self, values: &[f64]) -> Result<Inertia, LinearSolverError> {
        self.factored = false;
        // The values' length and finiteness, checked once for the analysis (which waits for
        // the first values) and the numeric phase alike.
        let usage = |expected| LinearSolverError::Usage {
            expected,
            got: values.len(),
        };
        let expected = match (&self.pattern, &self.symbolic) {
            (Some(pattern), _) => pattern.nnz(),
            (None, Some(sym)) => sym.nnz,
            (None, None) => return Err(usage(0)),
        };
        if values.len() != expected {
            return Err(usage(expected));
        }
        if !super::all_finite(values) {
            return Err(LinearSolverError::Singular);
        }
        if let Some(pattern) = &self.pattern {
            let fwd = paired_amd_order(pattern, values, WEAK_DIAGONAL)
                .map_err(LinearSolverError::Analysis)?;
            // The paired order should always give a consistent assembly tree; should faer's
            // symbolic analysis disagree, plain AMD is used instead.
            let symbolic = match Symbolic::new(pattern, self.ordering, Some(&fwd)) {
                Ok(s) => s,
                Err(_) => Symbolic::new(pattern, self.ordering, None)?,
            };
            self.symbolic = Some(symbolic);
            self.pattern = None;
        }
        let sym = self.symbolic.as_ref().ok_or(usage(0))?;
        if self.params.parallel_subtrees && sym.task_subtrees.len() == 2 && !self.worker_tried {
            self.worker_tried = true;
            // Inside a rayon job of a pool with several threads (a sweep, multi-start) the
            // cores are already busy; a one-thread pool (`sweep --jobs 1`) leaves them idle.
            if rayon::current_thread_index().is_none() || rayon::current_num_threads() == 1 {
                self.worker = SpinningWorker::spawn(WORKER_SPIN);
            }
        }
        let inertia =
            self.numeric
                .factorize(sym, values, self.params.threshold, self.worker.as_ref())?;
        self.factored = true;
        Ok(inertia)
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolverError> {
        let sym = match (&self.symbolic, self.factored) {
            (Some(s), true) => s,
            _ => {
                return Err(LinearSolverError::Usage {
                    expected: 0,
                    got: rhs.len(),
                })
            }
        };
        if rhs.len() != sym.n {
            return Err(LinearSolverError::Usage {
                expected: sym.n,
                got: rhs.len(),
            });
        }
        self.numeric.solve(sym, rhs, self.worker.as_ref());
        Ok(())
    }

    fn helper(&self) -> Option<&SpinningWorker> {
        self.worker.as_ref()
    }

    fn row_parts(&self) -> Option<&[u8]> {
        let sym = self.symbolic.as_ref()?;
        (sym.task_subtrees.len() == 2).then_some(sym.row_part.as_slice())
    }

    fn increase_quality(&mut self) -> bool {
        let p = &mut self.params;
        if p.threshold >= p.max_threshold {
            return false;
        }
        p.threshold = p.threshold.powf(0.75).min(p.max_threshold);
        true
    }
}

impl Symbolic {
    /// The analysis with faer's ordering for `ordering`, or with `custom` (`fwd[new] = old`).
    fn new(
        pattern: &SymmetricPattern,
        ordering: crate::KktOrdering,
        custom: Option<&[usize]>,
    ) -> Result<Symbolic, LinearSolverError> {
        let n = pattern.dim;
        let analysis = |msg: String| LinearSolverError::Analysis(msg);
        if pattern.col_ptr.len() != n + 1 || pattern.col_ptr[n] != pattern.row_idx.len() {
            return Err(analysis("malformed pattern".into()));
        }
        let (fwd, sn_begin, sn_row_ptr, sn_rows) = if n == 0 {
            (Vec::new(), vec![0], vec![0], Vec::new())
        } else {
            let sym = SymbolicSparseColMatRef::new_checked(
                n,
                n,
                &pattern.col_ptr,
                None,
                &pattern.row_idx,
            );
            let custom_perm = custom.map(|fwd| {
                let mut inv = vec![0; n];
                for (new, &old) in fwd.iter().enumerate() {
                    inv[old] = new;
                }
                (fwd.to_vec(), inv)
            });
            let faer_ordering = match (&custom_perm, ordering) {
                (Some((fwd, inv)), _) => {
                    SymmetricOrdering::Custom(PermRef::new_checked(fwd, inv, n))
                }
                (None, crate::KktOrdering::Amd) => SymmetricOrdering::Amd,
                (None, crate::KktOrdering::Natural) => SymmetricOrdering::Identity,
            };
            let symbolic = factorize_symbolic_cholesky(
                sym,
                Side::Upper,
                faer_ordering,
                CholeskySymbolicParams {
                    supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                    ..Default::default()
                },
            )
            .map_err(|e| analysis(format!("{e:?}")))?;
            let fwd: Vec<usize> = match symbolic.perm() {
                Some(p) => p.arrays().0.to_vec(),
                None => (0..n).collect(),
            };
            let mut sn_begin = Vec::new();
            let mut sn_row_ptr = vec![0];
            let mut sn_rows = Vec::new();
            match symbolic.raw() {
                SymbolicCholeskyRaw::Supernodal(s) => {
                    sn_begin.extend_from_slice(s.supernode_begin());
                    for k in 0..s.n_supernodes() {
                        let start = sn_rows.len();
                        sn_rows.extend_from_slice(s.supernode(k).pattern());
                        sn_rows[start..].sort_unstable();
                        sn_row_ptr.push(sn_rows.len());
                    }
                }
                // faer picks the simplicial structure when `L` has no off-diagonal entry
                // (a diagonal matrix): one supernode per column.
                SymbolicCholeskyRaw::Simplicial(s) => {
                    let (cp, ri) = (s.col_ptr(), s.row_idx());
                    for j in 0..n {
                        sn_begin.push(j);
                        let start = sn_rows.len();
                        sn_rows.extend(ri[cp[j]..cp[j + 1]].iter().copied().filter(|&r| r > j));
                        sn_rows[start..].sort_unstable();
                        sn_row_ptr.push(sn_rows.len());
                    }
                }
            }
            sn_begin.push(n);
            (fwd, sn_begin, sn_row_ptr, sn_rows)
        };
        let ns = sn_begin.len() - 1;
        let mut inv = vec![0; n];
        for (new, &old) in fwd.iter().enumerate() {
            inv[old] = new;
        }
        let mut col_sn = vec![0; n];
        for s in 0..ns {
            col_sn[sn_begin[s]..sn_begin[s + 1]].fill(s);
        }
        // Assembly tree: the parent holds the first off-diagonal row.
        let mut parent = vec![usize::MAX; ns];
        for s in 0..ns {
            if let Some(&r) = sn_rows[sn_row_ptr[s]..sn_row_ptr[s + 1]].first() {
                if r < sn_begin[s + 1] {
                    return Err(analysis("supernode pattern inside its own columns".into()));
                }
                parent[s] = col_sn[r];
            }
        }
        // Each supernode's rows must lie in its parent's front (the extend-add relies on it).
        let mut mark = vec![usize::MAX; n];
        for s in 0..ns {
            let p = parent[s];
            if p == usize::MAX {
                continue;
            }
            mark[sn_begin[p]..sn_begin[p + 1]].fill(s);
            for &r in &sn_rows[sn_row_ptr[p]..sn_row_ptr[p + 1]] {
                mark[r] = s;
            }
            if sn_rows[sn_row_ptr[s]..sn_row_ptr[s + 1]]
                .iter()
                .any(|&r| mark[r] != s)
            {
                return Err(analysis(format!(
                    "supernode {s} has rows outside its parent {p}"
                )));
            }
        }
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); ns];
        for s in 0..ns {
            if parent[s] != usize::MAX {
                children[parent[s]].push(s);
            }
        }
        let n_children = children.iter().map(Vec::len).collect();
        let is_root: Vec<bool> = parent.iter().map(|&p| p == usize::MAX).collect();
        let mut postorder = Vec::with_capacity(ns);
        let mut stack: Vec<(usize, usize)> = Vec::new();
        for root in (0..ns).filter(|&s| is_root[s]) {
            stack.push((root, 0));
            while let Some(&mut (s, ref mut next)) = stack.last_mut() {
                if *next < children[s].len() {
                    let c = children[s][*next];
                    *next += 1;
                    stack.push((c, 0));
                } else {
                    postorder.push(s);
                    stack.pop();
                }
            }
        }
        if postorder.len() != ns {
            return Err(analysis("the assembly tree has a cycle".into()));
        }
        let schedule = Schedule::new(
            &postorder,
            &children,
            &is_root,
            |s| {
                let cols = (sn_begin[s + 1] - sn_begin[s]) as f64;
                let rows = (sn_row_ptr[s + 1] - sn_row_ptr[s]) as f64;
                (cols + rows) * (cols + rows) + cols * rows * rows + FRONT_OVERHEAD
            },
            PARALLEL_TASKS,
        );
        let mut row_part = vec![super::SEPARATOR; n];
        for t in 0..schedule.task_subtrees.len().min(2) {
            for &s in &schedule.order[schedule.task_begin[t]..schedule.task_begin[t + 1]] {
                for c in sn_begin[s]..sn_begin[s + 1] {
                    row_part[fwd[c]] = t as u8;
                }
            }
        }
        // The permuted lower triangle, by column, with the source positions.
        let nnz = pattern.nnz();
        if u32::try_from(n.max(nnz)).is_err() {
            return Err(analysis(format!(
                "{n} rows and {nnz} entries: the factorization indexes them with 32 bits"
            )));
        }
        let mut count = vec![0usize; n + 1];
        let mut entries = Vec::with_capacity(nnz);
        for j in 0..n {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let i = pattern.row_idx[k];
                let (pi, pj) = (inv[i], inv[j]);
                let (row, col) = (pi.max(pj), pi.min(pj));
                count[col + 1] += 1;
                entries.push((row, col, k));
            }
        }
        for j in 0..n {
            count[j + 1] += count[j];
        }
        let a_ptr = count.clone();
        let mut next = count;
        let mut a_row = vec![0; nnz];
        let mut a_src = vec![0; nnz];
        for (row, col, k) in entries {
            // Both below 2³² (checked above).
            a_row[next[col]] = row as u32;
            a_src[next[col]] = k as u32;
            next[col] += 1;
        }
        // Every entry must fall inside its supernode's front (checks the conventions above);
        // its row becomes its position there.
        let mut mark = vec![usize::MAX; n];
        let mut local = vec![0u32; n];
        let mut a_local = vec![0u32; nnz];
        for s in 0..ns {
            let (b, e) = (sn_begin[s], sn_begin[s + 1]);
            let front_rows =
                (b..e).chain(sn_rows[sn_row_ptr[s]..sn_row_ptr[s + 1]].iter().copied());
            for (p, r) in front_rows.enumerate() {
                mark[r] = s;
                // Below 2³² (a front's rows are distinct rows of the matrix).
                local[r] = p as u32;
            }
            for c in b..e {
                for k in a_ptr[c]..a_ptr[c + 1] {
                    let r = a_row[k] as usize;
                    if mark[r] != s {
                        return Err(analysis(format!(
                            "entry ({r}, {c}) outside the structure of supernode {s}"
                        )));
                    }
                    a_local[k] = local[r];
                }
            }
        }
        Ok(Symbolic {
            n,
            nnz,
            fwd,
            sn_begin,
            sn_row_ptr,
            sn_rows,
            n_children,
            is_root,
            order: schedule.order,
            subtrees: schedule.subtrees,
            task_subtrees: schedule.task_subtrees,
            handout: schedule.handout,
            top_plan: schedule.top_plan,
            row_part,
            a_ptr,
            a_local,
            a_src,
        })
    }
}

/// Outcome of a pivot search at one step of a front.
enum Pivot {
    One(usize),
    Two(usize, usize),
    /// No candidate passes the threshold test (only outside a root front).
    None,
}

with_avx2! {
    /// Dense partial LDLᵀ of the `nfs` fully summed columns of the `nf × nf` column-major
    /// `front` (fully summed block stored in full, the rest in its lower triangle), with
    /// threshold pivoting. Pivots are moved to the leading positions (the same swaps applied to
    /// `rows`); their `L` overwrites the columns, `D` is appended to `diag`/`off`. Returns the
    /// number of eliminated pivots; the remaining fully summed columns are delayed.
    ///
    /// The AVX2 choice is made once per front here: the pivot search and the eliminations
    /// (`threshold_test`, `max_abs`, `eliminate_one`, `eliminate_two`, ...) are inlined into
    /// both copies. As separate calls (about 16 000 per factorization of the jump's KKT
    /// matrices, 9 700 of them each making its own AVX2 check; most on fronts of a few
    /// rows) they took 2.4 % more instructions.
    #[allow(clippy::too_many_arguments)]
    fn factor_front(
        front: &mut [f64],
        rows: &mut [usize],
        nf: usize,
        nfs: usize,
        u: f64,
        is_root: bool,
        diag: &mut Vec<f64>,
        off: &mut Vec<f64>,
    ) -> Result<usize, LinearSolverError> {
        let at = |i: usize, j: usize| i + j * nf;
        let mut k = 0;
        // Candidates in `untested..nfs` failed the test at an earlier step; they are retested
        // only when no fresh candidate passes (their columns change only through updates), which
        // keeps the search linear in the front size when many pivots must wait.
        let mut untested = nfs;
        while k < nfs {
            untested = untested.max(k);
            let mut choice = Pivot::None;
            // Threshold search: fresh candidates first, failures moved behind them.
            let j = k;
            while j < untested {
                match threshold_test(front, nf, nfs, k, j, u) {
                    Test::Pass(p) => {
                        choice = p;
                        break;
                    }
                    Test::ZeroColumn => return Err(LinearSolverError::Singular),
                    Test::Fail => {
                        untested -= 1;
                        swap_symmetric(front, rows, nf, nfs, j, untested);
                    }
                }
            }
            // Retest the earlier failures, except in a root front, where Bunch–Kaufman then
            // picks a stable pivot without the search (which would cost a pass over the
            // remaining block per pivot).
            if matches!(choice, Pivot::None) && !is_root {
                for j in untested..nfs {
                    match threshold_test(front, nf, nfs, k, j, u) {
                        Test::Pass(p) => {
                            choice = p;
                            break;
                        }
                        Test::ZeroColumn => return Err(LinearSolverError::Singular),
                        Test::Fail => {}
                    }
                }
            }
            if let Pivot::None = choice {
                if !is_root {
                    break;
                }
                choice = bunch_kaufman(front, nf, k);
            }
            match choice {
                Pivot::One(j) => {
                    swap_symmetric(front, rows, nf, nfs, k, j);
                    let d = front[at(k, k)];
                    if d.abs() <= ZERO_PIVOT || !d.is_finite() {
                        return Err(LinearSolverError::Singular);
                    }
                    eliminate_one(front, nf, nfs, k, d);
                    diag.push(d);
                    off.push(0.0);
                    k += 1;
                }
                Pivot::Two(j, r) => {
                    swap_symmetric(front, rows, nf, nfs, k, j);
                    let r = if r == k { j } else { r };
                    swap_symmetric(front, rows, nf, nfs, k + 1, r);
                    let (a, b, c) = (
                        front[at(k, k)],
                        front[at(k + 1, k)],
                        front[at(k + 1, k + 1)],
                    );
                    let det = a * c - b * b;
                    if det.abs() <= ZERO_PIVOT || !det.is_finite() || b == 0.0 {
                        return Err(LinearSolverError::Singular);
                    }
                    eliminate_two(front, nf, nfs, k, a, b, c, det);
                    diag.extend_from_slice(&[a, c]);
                    off.extend_from_slice(&[b, 0.0]);
                    k += 2;
                }
                Pivot::None => return Err(LinearSolverError::Singular),
            }
        }
        Ok(k)
    }
}

enum Test {
    Pass(Pivot),
    Fail,
    /// The candidate's column of the remaining matrix is zero.
    ZeroColumn,
}

/// The threshold tests of candidate `j` at step `k`: 1×1, else 2×2 with its largest fully
/// summed off-diagonal partner.
#[inline(always)]
fn threshold_test(front: &[f64], nf: usize, nfs: usize, k: usize, j: usize, u: f64) -> Test {
    let col = &front[j * nf..(j + 1) * nf];
    // The 1×1 test needs only the column's largest off-diagonal magnitude (one vectorized
    // scan); with the default threshold nearly every candidate passes it.
    // (A fresh candidate, `j = k`, has nothing above it: no call for the empty part.)
    let above = if j > k { max_abs(&col[k..j]) } else { 0.0 };
    let gamma = above.max(max_abs(&col[j + 1..]));
    let ajj = col[j].abs();
    if gamma == 0.0 && ajj == 0.0 {
        return Test::ZeroColumn;
    }
    if ajj > ZERO_PIVOT && ajj >= u * gamma {
        return Test::Pass(Pivot::One(j));
    }
    // The two largest off-diagonal magnitudes among the fully summed rows (the largest is
    // the 2×2 partner `r`), and the largest among the other rows.
    let (mut r, mut ar, mut ar2) = (usize::MAX, 0.0f64, 0.0f64);
    for (i, v) in col[..nfs].iter().enumerate().skip(k) {
        let a = v.abs();
        if i != j {
            if a > ar {
                ar2 = ar;
                ar = a;
                r = i;
            } else if a > ar2 {
                ar2 = a;
            }
        }
    }
    let rest = max_abs(&col[nfs..]);
    if r != usize::MAX && two_by_two_passes(front, nf, k, j, r, ar2.max(rest), u) {
        Test::Pass(Pivot::Two(j, r))
    } else {
        Test::Fail
    }
}

/// The largest magnitude in `v` (0 if empty), exact, with four independent running maxima:
/// a single one is a chain of dependent comparisons, and these scans over the fronts'
/// columns are a fifth of the factorization. The entries are finite (checked on input).
#[inline(always)]
fn max_abs(v: &[f64]) -> f64 {
    let mut m = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for (m, x) in m.iter_mut().zip(c) {
            let a = x.abs();
            if a > *m {
                *m = a;
            }
        }
    }
    let mut best = m[0].max(m[1]).max(m[2].max(m[3]));
    for x in tail {
        best = best.max(x.abs());
    }
    best
}

/// MA57's 2×2 test for the pivot `(j, r)` at step `k`; `gj` is the largest magnitude in
/// column `j` outside rows `j` and `r`.
#[inline(always)]
fn two_by_two_passes(
    front: &[f64],
    nf: usize,
    k: usize,
    j: usize,
    r: usize,
    gj: f64,
    u: f64,
) -> bool {
    let at = |i: usize, c: usize| i + c * nf;
    let (a, b, c) = (front[at(j, j)], front[at(r, j)], front[at(r, r)]);
    let det = a * c - b * b;
    if b == 0.0 || det.abs() <= ZERO_PIVOT || !det.is_finite() {
        return false;
    }
    let col_r = &front[at(0, r)..at(nf, r)];
    let (lo, hi) = (j.min(r), j.max(r));
    let gr = max_abs(&col_r[k..lo])
        .max(max_abs(&col_r[lo + 1..hi]))
        .max(max_abs(&col_r[hi + 1..]));
    let adet = det.abs();
    (c.abs() * gj + b.abs() * gr) * u <= adet && (b.abs() * gj + a.abs() * gr) * u <= adet
}

/// The Bunch–Kaufman pivot for column `k` of the remaining (fully summed) matrix.
#[inline(always)]
fn bunch_kaufman(front: &[f64], nf: usize, k: usize) -> Pivot {
    let at = |i: usize, c: usize| i + c * nf;
    let col_max_except = |col: usize, skip: usize| {
        let mut best = (usize::MAX, 0.0f64);
        for i in k..nf {
            let v = front[at(i, col)].abs();
            if i != skip && v > best.1 {
                best = (i, v);
            }
        }
        best
    };
    let akk = front[at(k, k)].abs();
    let (r, lambda) = col_max_except(k, k);
    if r == usize::MAX || akk >= BK_ALPHA * lambda {
        return Pivot::One(k);
    }
    let (_, sigma) = col_max_except(r, r);
    if akk * sigma >= BK_ALPHA * lambda * lambda {
        Pivot::One(k)
    } else if front[at(r, r)].abs() >= BK_ALPHA * sigma {
        Pivot::One(r)
    } else {
        Pivot::Two(k, r)
    }
}

/// Symmetric exchange of fully summed positions `a` and `b`.
#[inline(always)]
fn swap_symmetric(
    front: &mut [f64],
    rows: &mut [usize],
    nf: usize,
    nfs: usize,
    a: usize,
    b: usize,
) {
    if a == b {
        return;
    }
    let (a, b) = (a.min(b), a.max(b));
    // Columns a and b over all rows.
    let (left, right) = front.split_at_mut(b * nf);
    left[a * nf..(a + 1) * nf].swap_with_slice(&mut right[..nf]);
    // Rows a and b over the panel columns.
    for c in 0..nfs {
        front.swap(a + c * nf, b + c * nf);
    }
    rows.swap(a, b);
}

/// Eliminates the 1×1 pivot `d` at `k`: column `k` becomes `L`, the remaining panel
/// columns are updated (the contribution block is updated later, in one product).
#[inline(always)]
fn eliminate_one(front: &mut [f64], nf: usize, nfs: usize, k: usize, d: f64) {
    let (left, right) = front.split_at_mut((k + 1) * nf);
    let lk = &mut left[k * nf..(k + 1) * nf];
    let inv = 1.0 / d;
    for v in &mut lk[k + 1..] {
        *v *= inv;
    }
    for c in k + 1..nfs {
        let col = &mut right[(c - k - 1) * nf..(c - k) * nf];
        let f = lk[c] * d;
        if f == 0.0 {
            continue;
        }
        for (x, l) in col[k + 1..].iter_mut().zip(&lk[k + 1..]) {
            *x -= l * f;
        }
    }
}

/// Eliminates the 2×2 pivot `[[a, b], [b, c]]` (determinant `det`) at `k, k + 1`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn eliminate_two(
    front: &mut [f64],
    nf: usize,
    nfs: usize,
    k: usize,
    a: f64,
    b: f64,
    c: f64,
    det: f64,
) {
    let (left, right) = front.split_at_mut((k + 2) * nf);
    let (l0, l1) = left[k * nf..(k + 2) * nf].split_at_mut(nf);
    for i in k + 2..nf {
        let (x, y) = (l0[i], l1[i]);
        l0[i] = (c * x - b * y) / det;
        l1[i] = (a * y - b * x) / det;
    }
    l0[k + 1] = 0.0;
    for cc in k + 2..nfs {
        let col = &mut right[(cc - k - 2) * nf..(cc - k - 1) * nf];
        let (p, q) = (l0[cc], l1[cc]);
        let (f0, f1) = (a * p + b * q, b * p + c * q);
        if f0 == 0.0 && f1 == 0.0 {
            continue;
        }
        for i in k + 2..nf {
            col[i] -= l0[i] * f0 + l1[i] * f1;
        }
    }
}

impl FrontScratch {
    /// Sizes `pos` for an `n`-row matrix (all `usize::MAX`, as it stays between fronts).
    fn prepare(&mut self, n: usize) {
        if self.pos.len() != n {
            self.pos.clear();
            self.pos.resize(n, usize::MAX);
        }
    }
}

impl TaskSolve {
    /// Records the top's rows the task's `subtrees` update in a solve: those of their
    /// contribution blocks (the rows of each subtree's last front, its root, below the
    /// pivots), each once, though a row can border several subtrees (`n` rows in all).
    fn record_top_rows<'a>(&mut self, n: usize, subtrees: impl Iterator<Item = &'a Sequence>) {
        self.seen.resize(n, false);
        self.top_rows.clear();
        for sequence in subtrees {
            if let Some(root) = sequence.store.fronts().next_back() {
                for &g in &root.rows[root.ne..] {
                    if !self.seen[g] {
                        self.seen[g] = true;
                        self.top_rows.push(g);
                    }
                }
            }
        }
        for &g in &self.top_rows {
            self.seen[g] = false;
        }
    }
}

impl Sequence {
    /// Empties the contribution stack and the stored factors.
    fn reset(&mut self) {
        self.store.clear();
        self.stack.clear();
        self.cb_rows.clear();
        self.cb_values.clear();
        self.delayed = 0;
        self.inertia = Inertia::default();
        self.own_rows.clear();
    }

    /// Factorizes the fronts `order[range]` into this sequence's store (one per front, in
    /// order) with `scratch` (prepared for the matrix); leaves `scratch.pos` clean even
    /// after a failure.
    fn factor_fronts(
        &mut self,
        scratch: &mut FrontScratch,
        sym: &Symbolic,
        values: &[f64],
        u: f64,
        range: Range<usize>,
    ) -> Result<(), LinearSolverError> {
        self.reset();
        let result = sym.order[range]
            .iter()
            .try_for_each(|&s| self.factor_node(scratch, sym, values, u, s, &[]));
        if result.is_err() {
            scratch.pos.fill(usize::MAX);
        }
        // (`reset` emptied it.)
        for f in self.store.fronts() {
            self.own_rows.extend_from_slice(&f.rows[..f.ne]);
        }
        result
    }

    /// Pushes the place of the contribution block that subtree `subtree` leaves for its
    /// root's parent onto this sequence's (the top's) stack; the parent reads the block from
    /// the subtree (see [`Contribution`]), which need not be factorized yet.
    fn push_subtree_block(&mut self, subtree: usize) {
        self.stack.push(Contribution {
            row_start: self.cb_rows.len(),
            value_start: self.cb_values.len(),
            m: 0,
            n_delayed: 0,
            subtree: Some(subtree),
        });
    }

    /// Calls `f` with the contribution block `cb` of this sequence's stack, read from its
    /// subtree in `external` when it is a subtree's (whose lock is held meanwhile).
    fn with_block<R>(
        &self,
        cb: &Contribution,
        external: &[Mutex<Sequence>],
        f: impl FnOnce(BlockView<'_>) -> R,
    ) -> R {
        fn view<'a>(owner: &'a Sequence, cb: &Contribution) -> BlockView<'a> {
            BlockView {
                rows: &owner.cb_rows[cb.row_start..cb.row_start + cb.m],
                values: &owner.cb_values[cb.value_start..cb.value_start + cb.m * (cb.m + 1) / 2],
                n_delayed: cb.n_delayed,
            }
        }
        match cb.subtree {
            None => f(view(self, cb)),
            Some(i) => {
                let owner = locked(&external[i]);
                debug_assert_eq!(owner.stack.len(), 1);
                let own = owner.stack[0];
                f(view(&owner, &own))
            }
        }
    }

    /// Assembles, factorizes and stores front `s`; its children's contribution blocks are the
    /// top `n_children[s]` of the stack (those of subtrees read from `external`, which
    /// must be factorized by now), and its own is pushed there (unless it is a root).
    fn factor_node(
        &mut self,
        scratch: &mut FrontScratch,
        sym: &Symbolic,
        values: &[f64],
        u: f64,
        s: usize,
        external: &[Mutex<Sequence>],
    ) -> Result<(), LinearSolverError> {
        // The front's rows and pivots are appended to the store (its span is recorded once
        // the front is eliminated); `assemble` needs `self` too, so the rows are lent out.
        let mut all_rows = std::mem::take(&mut self.store.rows);
        let first_row = all_rows.len();
        let nfs = self.assemble(scratch, sym, values, s, external, &mut all_rows);
        let rows = &mut all_rows[first_row..];
        let nf = rows.len();
        let store = &mut self.store;
        let first_pivot = store.diag.len();
        let ne = factor_front(
            &mut scratch.front,
            rows,
            nf,
            nfs,
            u,
            sym.is_root[s],
            &mut store.diag,
            &mut store.off,
        );
        if sym.n_children[s] > 0 {
            for &g in rows.iter() {
                scratch.pos[g] = usize::MAX;
            }
        }
        let rows = &all_rows[first_row..];
        let result = ne.and_then(|ne| {
            if sym.is_root[s] && ne < nfs {
                return Err(LinearSolverError::Singular);
            }
            let (diag, off) = (&store.diag[first_pivot..], &store.off[first_pivot..]);
            let inertia = block_inertia(diag, off).ok_or(LinearSolverError::Singular)?;
            self.inertia.positive += inertia.positive;
            self.inertia.negative += inertia.negative;
            self.delayed += nfs - ne;
            update_contribution(&mut scratch.front, &mut scratch.work, nf, nfs, diag, off);
            let first_l = store.l.len();
            for k in 0..ne {
                store
                    .l
                    .extend_from_slice(&scratch.front[k * nf + k + 1..(k + 1) * nf]);
            }
            store.spans.push(FrontSpan {
                rows: first_row,
                nf,
                ne,
                l: first_l,
                pivots: first_pivot,
            });
            Ok(ne)
        });
        if let Ok(ne) = result {
            if !sym.is_root[s] {
                self.push_contribution(&scratch.front, rows, nfs, ne);
            }
        }
        self.store.rows = all_rows;
        result.map(|_| ())
    }

    /// Builds front `s` in `front` (its global rows appended to `all_rows`; `pos` maps them
    /// back) from the original entries of its columns and its children's contribution
    /// blocks (subtrees' in `external`), which it pops off the stack. Returns the number of
    /// fully summed rows (delayed, then own columns).
    fn assemble(
        &mut self,
        scratch: &mut FrontScratch,
        sym: &Symbolic,
        values: &[f64],
        s: usize,
        external: &[Mutex<Sequence>],
        all_rows: &mut Vec<usize>,
    ) -> usize {
        let kids = self.stack.len() - sym.n_children[s];
        let first_row = all_rows.len();
        for cb in &self.stack[kids..] {
            self.with_block(cb, external, |block| {
                all_rows.extend_from_slice(&block.rows[..block.n_delayed]);
            });
        }
        let (b, e) = (sym.sn_begin[s], sym.sn_begin[s + 1]);
        all_rows.extend(b..e);
        let rows = &all_rows[first_row..];
        let nfs = rows.len();
        let delayed = nfs - (e - b);
        all_rows.extend_from_slice(&sym.sn_rows[sym.sn_row_ptr[s]..sym.sn_row_ptr[s + 1]]);
        let rows = &all_rows[first_row..];
        let nf = rows.len();
        let FrontScratch {
            front,
            pos,
            child_pos,
            ..
        } = scratch;
        // `pos` serves only to place the children's rows (most fronts are leaves).
        if sym.n_children[s] > 0 {
            for (p, &g) in rows.iter().enumerate() {
                pos[g] = p;
            }
        }
        // Only the lower triangle is assembled (the fully summed block's upper part is
        // mirrored below, the rest of the upper triangle is never read): zero just that.
        if front.len() < nf * nf {
            front.resize(nf * nf, 0.0);
        }
        if nf <= SMALL_FRONT {
            front[..nf * nf].fill(0.0);
        } else {
            for c in 0..nf {
                front[c * nf + c..(c + 1) * nf].fill(0.0);
            }
        }
        add_original_entries(front, nf, delayed, sym, b..e, values);
        // Extend-add of the children's contribution blocks into the lower triangle.
        // A child's rows map to increasing positions of the parent (its delayed pivots into
        // the parent's delayed block in order, the rest ascending like the parent's rows), so
        // its packed lower triangle lands in the parent's lower triangle column by column.
        for cb in &self.stack[kids..] {
            self.with_block(cb, external, |block| {
                child_pos.clear();
                child_pos.extend(block.rows.iter().map(|&g| pos[g]));
                debug_assert!(child_pos.windows(2).all(|w| w[0] < w[1]));
                extend_add(front, nf, child_pos, block.values);
            });
        }
        // The children's blocks are consumed: pop them (they are on top of the stack).
        if let Some(first) = self.stack.get(kids).copied() {
            self.cb_rows.truncate(first.row_start);
            self.cb_values.truncate(first.value_start);
            self.stack.truncate(kids);
        }
        // Mirror the fully summed block into its upper triangle.
        for c in 0..nfs {
            for r in c + 1..nfs {
                front[c + r * nf] = front[r + c * nf];
            }
        }
        nfs
    }

    /// Pushes the front's contribution block for its parent: the rows `rows[ne..]` (the
    /// delayed pivots first) and the lower triangle of `front` below the pivots.
    fn push_contribution(&mut self, front: &[f64], rows: &[usize], nfs: usize, ne: usize) {
        let nf = rows.len();
        let m = nf - ne;
        self.stack.push(Contribution {
            row_start: self.cb_rows.len(),
            value_start: self.cb_values.len(),
            m,
            n_delayed: nfs - ne,
            subtree: None,
        });
        self.cb_rows.extend_from_slice(&rows[ne..]);
        // One reservation, then a `memcpy` per column: 2.8 % fewer instructions in the whole
        // factorization than `extend` over each column's entries (whose per-entry length
        // bookkeeping outweighs the call even for the short columns most blocks have).
        self.cb_values.reserve(m * (m + 1) / 2);
        for q in 0..m {
            self.cb_values
                .extend_from_slice(&front[(ne + q) * nf + ne + q..(ne + q + 1) * nf]);
        }
    }
}

/// Adds the original entries of the supernode's columns `cols` (permuted numbering) to the
/// lower triangle of the `nf × nf` `front`, whose first `delayed` rows are pivots delayed
/// by its children and whose other rows are in the order of [`Symbolic::a_local`].
/// (The loops over slices handed in as arguments keep the compiler from reloading the
/// vectors' headers at every entry, as it must through `&mut self`.)
fn add_original_entries(
    front: &mut [f64],
    nf: usize,
    delayed: usize,
    sym: &Symbolic,
    cols: Range<usize>,
    values: &[f64],
) {
    let first = cols.start;
    for c in cols {
        let column = &mut front[(delayed + c - first) * nf + delayed..];
        let range = sym.a_ptr[c]..sym.a_ptr[c + 1];
        for (&row, &src) in sym.a_local[range.clone()].iter().zip(&sym.a_src[range]) {
            column[row as usize] += values[src as usize];
        }
    }
}

with_avx2! {
    /// Adds a child's contribution block (its lower triangle packed by columns in `values`,
    /// its rows at the increasing positions `local` of the parent) to the parent's `front`.
    fn extend_add(front: &mut [f64], nf: usize, local: &[usize], values: &[f64]) {
        let m = local.len();
        // Every target `local[q] nf + local[i]` is inside the `nf × nf` front when every
        // position is below `nf`: checked once per position here (`m` comparisons) rather
        // than per entry (`m (m + 1) / 2`), which took about as many instructions as the
        // additions.
        assert!(local.iter().all(|&p| p < nf) && front.len() >= nf * nf);
        assert!(values.len() >= m * (m + 1) / 2);
        let (front, values) = (front.as_mut_ptr(), values.as_ptr());
        let mut v = 0;
        for (q, &lq) in local.iter().enumerate() {
            let target = lq * nf;
            for &lp in &local[q..] {
                // SAFETY: `target + lp < nf²` and `v < m (m + 1) / 2` (asserted above).
                unsafe { *front.add(target + lp) += *values.add(v) };
                v += 1;
            }
        }
    }
}

/// The Schur complement of the contribution block: `C -= L₂ D L₂ᵀ` (lower triangle), with
/// `L₂` the rows below the fully summed ones of the `ne` eliminated columns of the `nf × nf`
/// `front`, and `D` the front's pivots (`diag`, `off`: `ne` of them, see [`FactorStore`]).
fn update_contribution(
    front: &mut [f64],
    work: &mut Vec<f64>,
    nf: usize,
    nfs: usize,
    diag: &[f64],
    off: &[f64],
) {
    let ne = diag.len();
    let nc = nf - nfs;
    if nc == 0 || ne == 0 {
        return;
    }
    // W = L₂ D (every entry is written below: no need to clear it first).
    if work.len() < nc * ne {
        work.resize(nc * ne, 0.0);
    }
    let work = &mut work[..nc * ne];
    let (l_part, c_part) = front.split_at_mut(nfs * nf);
    for block in pivot_blocks(diag, off) {
        match block {
            PivotBlock::Two(k, [d, o, d2]) => {
                for i in 0..nc {
                    let (x, y) = (l_part[nfs + i + k * nf], l_part[nfs + i + (k + 1) * nf]);
                    work[i + k * nc] = d * x + o * y;
                    work[i + (k + 1) * nc] = o * x + d2 * y;
                }
            }
            PivotBlock::One(k, d) => {
                for i in 0..nc {
                    work[i + k * nc] = d * l_part[nfs + i + k * nf];
                }
            }
        }
    }
    if nc * nc * ne >= DENSE_PRODUCT_MIN {
        let l2 = MatRef::from_column_major_slice_with_stride(&l_part[nfs..], nc, ne, nf);
        let w = MatRef::from_column_major_slice(work, nc, ne);
        let c = MatMut::from_column_major_slice_with_stride_mut(&mut c_part[nfs..], nc, nc, nf);
        tri_matmul(
            c,
            BlockStructure::TriangularLower,
            Accum::Add,
            w,
            BlockStructure::Rectangular,
            l2.transpose(),
            BlockStructure::Rectangular,
            -1.0,
            Par::Seq,
        );
        return;
    }
    // Small blocks: plain column updates (faer's product has a fixed cost).
    subtract_products(c_part, l_part, work, nf, nfs, ne);
}

/// Rows and columns of the contribution block updated together by [`subtract_products`].
const TILE: usize = 4;

/// `C -= W L₂ᵀ` for the `TILE × TILE` block of the contribution block at rows `i0..` and
/// columns `q0..` (see [`subtract_products`]), kept in registers across the pivots: its
/// entries form independent chains of subtractions, where a column at a time made one short
/// loop per pivot. Only the entries in columns from `col_from` on, in rows from `row_from`
/// on and on or below the diagonal are written back, so that a tile may overlap entries
/// already updated (they are recomputed and dropped). A tile on the diagonal also computes
/// with the stale values above it, which are never written back nor read elsewhere.
///
/// # Safety
/// `c_part` holds the block's `nc` columns of `nf` entries (`nc = nf − nfs`), `l_part` at
/// least `ne` columns of `nf`, `work` the `nc × ne` entries of `W`, and `q0, i0 ≤ nc − TILE`,
/// `q0 ≤ col_from`, `i0 ≤ row_from`: every access is then inside the slices.
/// [`subtract_products`] asserts the lengths once per block; checked indexing here, per
/// tile and pivot, took more instructions than the arithmetic (most tiles have one to
/// three pivots).
#[inline(always)]
unsafe fn subtract_tile(
    c_part: &mut [f64],
    l_part: &[f64],
    work: &[f64],
    (nf, nfs, ne): (usize, usize, usize),
    (q0, i0): (usize, usize),
    (col_from, row_from): (usize, usize),
) {
    debug_assert!(q0 + TILE <= nf - nfs && i0 + TILE <= nf - nfs);
    debug_assert!(q0 <= col_from && i0 <= row_from);
    let nc = nf - nfs;
    // Column `j` of the tile at `c + j nf`; pivot `k`'s entries of `W` at `w + k nc` and of
    // `L₂` at `l + k nf`.
    let c = c_part.as_mut_ptr().add(q0 * nf + nfs + i0);
    let (w, l) = (work.as_ptr().add(q0), l_part.as_ptr().add(nfs + i0));
    let mut acc = [[0.0f64; TILE]; TILE];
    for (j, a) in acc.iter_mut().enumerate() {
        *a = c.add(j * nf).cast::<[f64; TILE]>().read();
    }
    for k in 0..ne {
        let f = w.add(k * nc).cast::<[f64; TILE]>().read();
        let l = l.add(k * nf).cast::<[f64; TILE]>().read();
        for (a, f) in acc.iter_mut().zip(f) {
            for (a, l) in a.iter_mut().zip(l) {
                *a -= l * f;
            }
        }
    }
    for (j, a) in acc.iter().enumerate().skip(col_from - q0) {
        let col = c.add(j * nf);
        let first = (row_from.max(q0 + j) - i0).min(TILE);
        if first == 0 {
            col.cast::<[f64; TILE]>().write(*a);
        } else {
            for (r, &v) in a.iter().enumerate().skip(first) {
                col.add(r).write(v);
            }
        }
    }
}

with_avx2! {
    /// `C -= W L₂ᵀ` (lower triangle) for the contribution block `C` in `c_part` (rows and
    /// columns from `nfs` on) with `L₂` in `l_part`, `W` being `nc × ne` in `work`, in tiles of
    /// 4 × 4 entries held in registers across the `ne` pivots; where the rows or columns do
    /// not divide into tiles, the last tile is shifted back to end at the block's edge and
    /// writes only the entries not updated yet. Every entry gets the operations of a
    /// column-by-column update in the same order (`c -= l f` pivot after pivot, a product
    /// then a difference), hence the same bits; only a pivot with `f = 0`, which that update
    /// skips, is subtracted as `l · 0` here, which can turn a `-0.0` into `+0.0`.
    #[inline(never)]
    fn subtract_products(
        c_part: &mut [f64],
        l_part: &[f64],
        work: &[f64],
        nf: usize,
        nfs: usize,
        ne: usize,
    ) {
        let nc = nf - nfs;
        if nc < TILE {
            subtract_products_columns(c_part, l_part, work, nf, nfs, ne);
            return;
        }
        // The lengths `subtract_tile` relies on (its offsets stay below them).
        assert!(c_part.len() >= nc * nf && l_part.len() >= ne * nf && work.len() >= nc * ne);
        let dims = (nf, nfs, ne);
        let mut col_from = 0;
        while col_from < nc {
            let q0 = col_from.min(nc - TILE);
            let mut i0 = q0;
            while i0 + TILE <= nc {
                // SAFETY: lengths asserted above; `q0, i0 ≤ nc − TILE`, `q0 ≤ col_from`.
                unsafe { subtract_tile(c_part, l_part, work, dims, (q0, i0), (col_from, i0)) };
                i0 += TILE;
            }
            if i0 < nc {
                // SAFETY: as above, with `nc − TILE < i0`.
                unsafe {
                    subtract_tile(c_part, l_part, work, dims, (q0, nc - TILE), (col_from, i0))
                };
            }
            col_from = q0 + TILE;
        }
    }
}

/// `C -= W L₂ᵀ` column by column, one pivot per pass, for contribution blocks narrower than
/// a tile (arguments as for [`subtract_products`], whose compiled copies it is inlined
/// into). (Two pivots per pass took 13 % fewer instructions in the column-by-column update
/// all blocks used until the tiles, but its rounding sent the paper's fixed spring from 107
/// to 149 iterations; the one-pivot arithmetic is the one every measurement used.)
#[inline(always)]
fn subtract_products_columns(
    c_part: &mut [f64],
    l_part: &[f64],
    work: &[f64],
    nf: usize,
    nfs: usize,
    ne: usize,
) {
    let nc = nf - nfs;
    for q in 0..nc {
        let col = &mut c_part[q * nf + nfs + q..(q + 1) * nf];
        for k in 0..ne {
            let f = work[q + k * nc];
            if f == 0.0 {
                continue;
            }
            let l = &l_part[k * nf + nfs + q..(k + 1) * nf];
            for (c, l) in col.iter_mut().zip(l) {
                *c -= l * f;
            }
        }
    }
}

/// Runs `job` on every task, two at a time on the `worker` and this thread if there is a
/// worker, this thread taking task `lead` (in the task order otherwise); returns the first
/// failure in task order.
fn run_tasks<T: Send>(
    worker: Option<&SpinningWorker>,
    tasks: &mut [T],
    lead: usize,
    job: impl Fn(usize, &mut T) -> Result<(), LinearSolverError> + Sync,
) -> Result<(), LinearSolverError> {
    match (worker, tasks) {
        (Some(worker), [first, second]) => {
            let job = &job;
            if lead == 0 {
                let (r1, r0) = worker.join(|| job(1, second), || job(0, first));
                r0.and(r1)
            } else {
                let (r0, r1) = worker.join(|| job(0, first), || job(1, second));
                r0.and(r1)
            }
        }
        (_, tasks) => tasks
            .iter_mut()
            .enumerate()
            .try_for_each(|(t, task)| job(t, task)),
    }
}

/// Sets the flag when dropped during a panic's unwinding.
struct FailOnUnwind<'a>(&'a AtomicBool);

impl Drop for FailOnUnwind<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.store(true, Ordering::Release);
        }
    }
}

/// A step of the top for [`factor_tree`]'s `top`: factorize the front at this execution
/// position (every subtree it reads is factorized by then), or put the place of this
/// subtree's contribution block on the top's stack.
enum TopWork {
    Front(usize),
    SubtreeBlock(usize),
}

/// Factorizes every subtree with `job(scratch, factors, index)` and the top with
/// `top(scratch, work)` for each step of `plan`, on this thread and, if there is one, the
/// `worker`, the top beside the subtrees. The subtrees are taken by whichever thread is
/// free in the order of `handout` (all of them, highest priority first, see
/// `Schedule::new`); this thread also walks the top's plan, each step as soon as it can: a
/// front waits for the subtrees whose blocks it reads (the plan's `Await` steps), and
/// while it waits this thread factorizes such a subtree if nobody has taken it yet, else
/// the next one not taken. So the top's fronts (a long chain on the rigid jump's tree, 28 %
/// of its work) run while the other thread still factorizes subtrees, the largest of which
/// only the root needs. Which thread factorizes a subtree, and when, never changes its
/// arithmetic, and the top's steps keep their order: the bits are those of one thread
/// doing everything in turn.
/// Returns the first failure this thread met, else the worker's; after a failure no new
/// subtree is begun.
fn factor_tree(
    worker: Option<&SpinningWorker>,
    scratch: &mut [FrontScratch; 2],
    subtrees: &[Mutex<Sequence>],
    handout: &[usize],
    plan: &[TopStep],
    job: impl Fn(&mut FrontScratch, &mut Sequence, usize) -> Result<(), LinearSolverError> + Sync,
    mut top: impl FnMut(&mut FrontScratch, TopWork) -> Result<(), LinearSolverError>,
) -> Result<(), LinearSolverError> {
    debug_assert_eq!(handout.len(), subtrees.len());
    let [mine, theirs] = scratch;
    let taken: Vec<AtomicBool> = subtrees.iter().map(|_| AtomicBool::new(false)).collect();
    let done: Vec<AtomicBool> = subtrees.iter().map(|_| AtomicBool::new(false)).collect();
    // Every subtree before `first_open` in `handout` is taken (a hint: others may be too).
    let first_open = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    // `here`: on this thread (not the worker).
    let run = |scratch: &mut FrontScratch, i: usize, here: bool| {
        // A job that panics on the worker would leave this thread waiting for its subtree:
        // the guard marks the failure while unwinding (the panic is resumed by `join`).
        let _guard = FailOnUnwind(&failed);
        let result = {
            let mut factors = locked(&subtrees[i]);
            factors.on_caller = here;
            job(scratch, &mut factors, i)
        };
        match result {
            Ok(()) => done[i].store(true, Ordering::Release),
            Err(_) => failed.store(true, Ordering::Release),
        }
        result
    };
    // (A plain load first: most of the subtrees a scan passes are taken already.)
    let claim =
        |i: usize| !taken[i].load(Ordering::Relaxed) && !taken[i].swap(true, Ordering::AcqRel);
    let next_open = || {
        let from = first_open.load(Ordering::Acquire);
        // Taken stays taken: what one scan passes, no later one needs to look at.
        let found = (from..handout.len()).find(|&q| claim(handout[q]));
        first_open.fetch_max(found.map_or(handout.len(), |q| q + 1), Ordering::AcqRel);
        found.map(|q| handout[q])
    };
    let run_open = |scratch: &mut FrontScratch, here: bool| {
        while !failed.load(Ordering::Acquire) {
            let Some(i) = next_open() else { break };
            run(scratch, i, here)?;
        }
        Ok(())
    };
    let mut walk_top = |scratch: &mut FrontScratch| {
        for &step in plan {
            match step {
                TopStep::Front(p) => top(scratch, TopWork::Front(p)),
                TopStep::Contribution { subtree } => top(scratch, TopWork::SubtreeBlock(subtree)),
                TopStep::Await { subtree } => {
                    while !done[subtree].load(Ordering::Acquire) {
                        if failed.load(Ordering::Acquire) {
                            // The failure is the other thread's, returned with its result.
                            return Ok(());
                        }
                        let i = if claim(subtree) {
                            Some(subtree)
                        } else {
                            next_open()
                        };
                        match i {
                            Some(i) => run(scratch, i, true)?,
                            None => std::hint::spin_loop(),
                        }
                    }
                    Ok(())
                }
            }
            .inspect_err(|_| failed.store(true, Ordering::Release))?;
        }
        // The subtrees that are whole trees (no top above them) may still be open.
        run_open(scratch, true)
    };
    match worker {
        Some(worker) => {
            let (theirs_result, mine_result) =
                worker.join(|| run_open(theirs, false), || walk_top(mine));
            mine_result.and(theirs_result)
        }
        None => walk_top(mine),
    }
}

impl Numeric {
    /// `f` folded over every stored front, in execution order (the subtrees', then the
    /// top's).
    fn fold_fronts<T>(&self, init: T, mut f: impl FnMut(T, NodeFactor<'_>) -> T) -> T {
        let mut acc = init;
        for cell in &self.subtrees {
            for front in locked(cell).store.fronts() {
                acc = f(acc, front);
            }
        }
        for front in self.top.store.fronts() {
            acc = f(acc, front);
        }
        acc
    }

    /// Factorizes the subtrees and the top (on two threads if there is a `worker`, see
    /// [`factor_tree`]); returns the inertia.
    fn factorize(
        &mut self,
        sym: &Symbolic,
        values: &[f64],
        u: f64,
        worker: Option<&SpinningWorker>,
    ) -> Result<Inertia, LinearSolverError> {
        self.tasks
            .resize_with(sym.task_subtrees.len(), TaskSolve::default);
        self.subtrees
            .resize_with(sym.subtrees.len(), Mutex::default);
        for scratch in &mut self.scratch {
            scratch.prepare(sym.n);
        }
        let top = &mut self.top;
        top.reset();
        let subtrees = &self.subtrees;
        let result = factor_tree(
            worker,
            &mut self.scratch,
            subtrees,
            &sym.handout,
            &sym.top_plan,
            |scratch, factors, i| {
                factors.factor_fronts(scratch, sym, values, u, sym.subtrees[i].clone())
            },
            |scratch, work| match work {
                TopWork::Front(p) => {
                    top.factor_node(scratch, sym, values, u, sym.order[p], subtrees)
                }
                TopWork::SubtreeBlock(subtree) => {
                    top.push_subtree_block(subtree);
                    Ok(())
                }
            },
        );
        if result.is_err() {
            // (A failed subtree leaves its scratch clean, a failed top front does not.)
            self.scratch[0].pos.fill(usize::MAX);
        }
        result?;
        for (task, range) in self.tasks.iter_mut().zip(&sym.task_subtrees) {
            task.record_top_rows(
                sym.n,
                self.subtrees[range.clone()]
                    .iter_mut()
                    .map(|c| &*unlocked(c)),
            );
        }
        // Per task: (factors this thread wrote, all factors).
        let mut stored = |range: &Range<usize>| -> (usize, usize) {
            self.subtrees[range.clone()]
                .iter_mut()
                .map(|c| {
                    let factors = unlocked(c);
                    let size = factors.store.l.len() + factors.store.rows.len();
                    (if factors.on_caller { size } else { 0 }, size)
                })
                .fold((0, 0), |(h, a), (sh, sa)| (h + sh, a + sa))
        };
        self.solve_lead = match sym.task_subtrees.as_slice() {
            [first, second] if stored(second) > stored(first) => 1,
            _ => 0,
        };
        let top = &self.top;
        let mut inertia = top.inertia;
        self.delayed = top.delayed;
        for cell in &mut self.subtrees {
            let factors = unlocked(cell);
            inertia.positive += factors.inertia.positive;
            inertia.negative += factors.inertia.negative;
            self.delayed += factors.delayed;
        }
        Ok(inertia)
    }

    /// Solves with the factor: forward substitution in the tasks (each on its own copy of
    /// the vector, their updates of the top's rows added in task order), then in the top;
    /// backward substitution in the top, then in the tasks.
    fn solve(&mut self, sym: &Symbolic, rhs: &mut [f64], worker: Option<&SpinningWorker>) {
        // `x` (permuted numbering) holds only the rows the top eliminates; each task keeps
        // the rows it eliminates in its own `y`, read from and written back to `rhs`
        // directly (the top's fronts neither read nor write them).
        let x = &mut self.x;
        x.resize(sym.n, 0.0);
        for front in self.top.store.fronts() {
            for &g in &front.rows[..front.ne] {
                x[g] = rhs[sym.fwd[g]];
            }
        }
        let subtrees: Vec<&Sequence> = self.subtrees.iter_mut().map(|c| &*unlocked(c)).collect();
        // Forward: each task starts from its own rows of `rhs` and zeros in the top's rows.
        {
            let rhs = &*rhs;
            let _ = run_tasks(worker, &mut self.tasks, self.solve_lead, |t, ws| {
                ws.y.resize(sym.n, 0.0);
                let own = &subtrees[sym.task_subtrees[t].clone()];
                for g in eliminated_rows(own) {
                    ws.y[g] = rhs[sym.fwd[g]];
                }
                for &g in &ws.top_rows {
                    ws.y[g] = 0.0;
                }
                for factors in own {
                    forward(&factors.store, &mut ws.y, &mut ws.local);
                }
                Ok(())
            });
        }
        for ws in &self.tasks {
            for &g in &ws.top_rows {
                x[g] += ws.y[g];
            }
        }
        forward(&self.top.store, x, &mut self.local);
        backward(&self.top.store, x, &mut self.local);
        // Backward: each task reads the top's solved rows and writes only its own.
        {
            let x = &*x;
            let out = DisjointWrites::new(rhs);
            let out = &out;
            let _ = run_tasks(worker, &mut self.tasks, self.solve_lead, |t, ws| {
                let own = &subtrees[sym.task_subtrees[t].clone()];
                for &g in &ws.top_rows {
                    ws.y[g] = x[g];
                }
                for factors in own.iter().rev() {
                    backward(&factors.store, &mut ws.y, &mut ws.local);
                }
                // The tasks' rows are disjoint, and neither is a row of the top's.
                for g in eliminated_rows(own) {
                    out.set(sym.fwd[g], ws.y[g]);
                }
                Ok(())
            });
        }
        for front in self.top.store.fronts() {
            for &g in &front.rows[..front.ne] {
                rhs[sym.fwd[g]] = x[g];
            }
        }
    }
}

/// The rows that the fronts of `subtrees` (one task's) eliminate, subtree after subtree.
fn eliminated_rows<'a>(subtrees: &'a [&'a Sequence]) -> impl Iterator<Item = usize> + 'a {
    subtrees.iter().flat_map(|f| f.own_rows.iter().copied())
}

/// A block of a front's `D`: a 1×1 pivot `d` at `k`, or the 2×2 pivot
/// `[[a, b], [b, c]]` at `k, k + 1`.
enum PivotBlock {
    One(usize, f64),
    Two(usize, [f64; 3]),
}

/// The blocks of a front's `D` (its diagonal and off-diagonal, see [`FactorStore`]), in
/// pivot order.
fn pivot_blocks<'a>(diag: &'a [f64], off: &'a [f64]) -> impl Iterator<Item = PivotBlock> + 'a {
    let mut k = 0;
    std::iter::from_fn(move || {
        let d = *diag.get(k)?;
        let o = off[k];
        if o != 0.0 {
            let block = PivotBlock::Two(k, [d, o, diag[k + 1]]);
            k += 2;
            Some(block)
        } else {
            k += 1;
            Some(PivotBlock::One(k - 1, d))
        }
    })
}

/// The front's entries of `x` in `w`, and its size and number of pivots; `None` (and `w`
/// untouched) for a front that eliminated nothing.
fn gather(node: &NodeFactor, x: &[f64], w: &mut Vec<f64>) -> Option<(usize, usize)> {
    if node.ne == 0 {
        return None;
    }
    w.clear();
    w.extend(node.rows.iter().map(|&g| x[g]));
    Some((node.rows.len(), node.ne))
}

/// Forward substitution with `L`, then `D⁻¹`, front by front in the given order.
fn forward(store: &FactorStore, x: &mut [f64], w: &mut Vec<f64>) {
    for node in store.fronts() {
        let node = &node;
        let Some((nf, ne)) = gather(node, x, w) else {
            continue;
        };
        let mut rest = node.l;
        for k in 0..ne {
            let (col, tail) = rest.split_at(nf - k - 1);
            rest = tail;
            let (head, below) = w[..nf].split_at_mut(k + 1);
            let xk = head[k];
            if xk != 0.0 {
                for (v, l) in below.iter_mut().zip(col) {
                    *v -= l * xk;
                }
            }
        }
        for block in pivot_blocks(node.diag, node.off) {
            match block {
                PivotBlock::Two(k, [d, o, c]) => {
                    let det = d * c - o * o;
                    let (p, q) = (w[k], w[k + 1]);
                    w[k] = (c * p - o * q) / det;
                    w[k + 1] = (d * q - o * p) / det;
                }
                PivotBlock::One(k, d) => w[k] /= d,
            }
        }
        for (&g, v) in node.rows.iter().zip(w.iter()) {
            x[g] = *v;
        }
    }
}

/// Backward substitution with `Lᵀ`, front by front in the reverse of the given order.
fn backward(store: &FactorStore, x: &mut [f64], w: &mut Vec<f64>) {
    for node in store.fronts().rev() {
        let node = &node;
        let Some((nf, ne)) = gather(node, x, w) else {
            continue;
        };
        let mut rest = node.l;
        for k in (0..ne).rev() {
            let (front_part, col) = rest.split_at(rest.len() - (nf - k - 1));
            rest = front_part;
            let (head, below) = w[..nf].split_at_mut(k + 1);
            let dot: f64 = col.iter().zip(&*below).map(|(l, v)| l * v).sum();
            head[k] -= dot;
        }
        for (&g, v) in node.rows[..ne].iter().zip(w.iter()) {
            x[g] = *v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The KKT matrix of a linear optimal-control problem with `steps` stages (states
    /// `x_k ∈ R²`, controls `u_k`, one parameter `p` in every dynamics constraint
    /// `x_{k+1} = A_k x_k + B_k u_k + c_k p`), with a positive definite Hessian and `−1e-8`
    /// on the constraint diagonal: its inertia is `(n, m, 0)`. Like the jump's, its
    /// assembly tree is two long chains meeting at the root.
    fn chain_kkt(steps: usize) -> (SymmetricPattern, Vec<f64>, Inertia) {
        let n = 3 * (steps + 1) + 1;
        let m = 2 * steps;
        let p = n - 1;
        let mut next = pseudo_random();
        let mut triplets = Vec::new();
        for i in 0..n {
            triplets.push((i, i, 5.5 + 4.5 * next()));
        }
        for k in 0..=steps {
            triplets.push((3 * k, 3 * k + 2, 0.1 * next()));
        }
        for k in 0..steps {
            for j in 0..2 {
                let r = n + 2 * k + j;
                triplets.push((r, r, -1e-8));
                triplets.push((r, 3 * (k + 1) + j, 1.0));
                for i in 0..3 {
                    triplets.push((r, 3 * k + i, next()));
                }
                triplets.push((r, p, next()));
            }
        }
        let (pattern, values) = assembled(n + m, &triplets);
        let inertia = Inertia {
            positive: n,
            negative: m,
            zero: 0,
        };
        (pattern, values, inertia)
    }

    /// A deterministic pseudo-random sequence in (−1, 1).
    fn pseudo_random() -> impl FnMut() -> f64 {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// The pattern and values of the symmetric matrix with entries `(row, col, value)`.
    fn assembled(dim: usize, triplets: &[(usize, usize, f64)]) -> (SymmetricPattern, Vec<f64>) {
        let entries: Vec<(usize, usize)> = triplets.iter().map(|&(i, j, _)| (i, j)).collect();
        let (pattern, pos) = SymmetricPattern::from_entries(dim, &entries);
        let mut values = vec![0.0; pattern.nnz()];
        for (&at, &(_, _, v)) in pos.iter().zip(triplets) {
            values[at] += v;
        }
        (pattern, values)
    }

    /// The tiled contribution-block update gives the column-by-column update's numbers for
    /// every block shape (tiles whole, shifted back at the edges, blocks narrower than a
    /// tile), with some `W` entries zero, and leaves the entries above the block's diagonal
    /// alone; the AVX2 and baseline copies alike.
    #[test]
    fn tiled_schur_update_matches_the_column_update() {
        let mut next = pseudo_random();
        for nc in 1..=13 {
            for nfs in 1..=5 {
                for ne in 1..=nfs {
                    let nf = nfs + nc;
                    let front: Vec<f64> = (0..nf * nf).map(|_| next()).collect();
                    let work: Vec<f64> = (0..nc * ne)
                        .map(|i| if i % 5 == 3 { 0.0 } else { next() })
                        .collect();
                    let run = |tiled: bool| {
                        let mut f = front.clone();
                        let (l_part, c_part) = f.split_at_mut(nfs * nf);
                        if tiled {
                            subtract_products(c_part, l_part, &work, nf, nfs, ne);
                        } else {
                            subtract_products_columns(c_part, l_part, &work, nf, nfs, ne);
                        }
                        f
                    };
                    let expected = run(false);
                    let dispatched = run(true);
                    let baseline = super::super::vector_width::with_baseline(|| run(true));
                    for got in [&dispatched, &baseline] {
                        for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
                            let (row, col) = (i % nf, i / nf);
                            let shape = format!("nc {nc} nfs {nfs} ne {ne} entry ({row}, {col})");
                            if col >= nfs && row < col {
                                assert_eq!(g.to_bits(), front[i].to_bits(), "{shape}");
                            } else {
                                assert!(
                                    g == e && (g.to_bits() == e.to_bits() || *g == 0.0),
                                    "{shape}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// The dense kernels' AVX2 copies compute the baseline's bits: a factorization and solve
    /// of a chain KKT matrix (many small fronts) and of a dense indefinite one (one front of
    /// 60 rows, 1×1 and 2×2 pivots) give the same inertia, `D` and solution either way.
    #[test]
    fn avx2_kernels_give_the_baseline_bits() {
        let mut next = pseudo_random();
        let (n, m) = (44, 16);
        let mut dense = Vec::new();
        for j in 0..n + m {
            for i in 0..=j {
                let v = if j >= n && i >= n {
                    if i == j {
                        -1e-8
                    } else {
                        0.0
                    }
                } else if i == j {
                    0.3 * next()
                } else {
                    next()
                };
                dense.push((i, j, v));
            }
        }
        let (chain, chain_values, _) = chain_kkt(40);
        let (dense, dense_values) = assembled(n + m, &dense);
        for (pattern, values) in [(&chain, &chain_values), (&dense, &dense_values)] {
            let run = || {
                let params = MultifrontalParams {
                    parallel_subtrees: false,
                    ..Default::default()
                };
                let mut solver = Multifrontal::with_params(crate::KktOrdering::Amd, params);
                solver.analyze(pattern).unwrap();
                let inertia = solver.factorize(values).unwrap();
                let mut x: Vec<f64> = (0..pattern.dim).map(|i| (i as f64 * 0.37).sin()).collect();
                solver.solve(&mut x).unwrap();
                let d: Vec<u64> = solver.numeric.fold_fronts(Vec::new(), |mut d, f| {
                    d.extend(f.diag.iter().map(|v| v.to_bits()));
                    d
                });
                (
                    inertia,
                    d,
                    x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                )
            };
            let dispatched = run();
            let baseline = super::super::vector_width::with_baseline(run);
            assert!(dispatched.1.len() > 10);
            assert_eq!(dispatched, baseline);
        }
    }

    /// A sequential solver, and one with a worker thread of its own (whatever other tests
    /// hold).
    fn sequential_and_two_threads() -> (Multifrontal, Multifrontal) {
        let sequential = MultifrontalParams {
            parallel_subtrees: false,
            ..Default::default()
        };
        let one = Multifrontal::with_params(crate::KktOrdering::Amd, sequential);
        let mut two = Multifrontal::new(crate::KktOrdering::Amd);
        two.worker = SpinningWorker::start(WORKER_SPIN, false);
        two.worker_tried = true;
        assert!(two.worker.is_some(), "a worker thread");
        (one, two)
    }

    /// Behind the equilibration, the two-thread factorization (its sweeps and scaling split
    /// along the parts from the second factorization on) solves bit for bit as the
    /// sequential one, with the right inertia.
    #[test]
    fn scaled_two_thread_factorization_matches_the_sequential_one_bit_for_bit() {
        let (pattern, values, inertia) = chain_kkt(400);
        let (one, two) = sequential_and_two_threads();
        let mut one = super::super::Scaled::new(one, super::super::RUIZ_SWEEPS);
        let mut two = super::super::Scaled::new(two, super::super::RUIZ_SWEEPS);
        let b: Vec<f64> = (0..pattern.dim).map(|i| (i % 5) as f64 - 2.0).collect();
        one.analyze(&pattern).unwrap();
        two.analyze(&pattern).unwrap();
        // Different values at each factorization, as in an interior-point run.
        for round in 0..3 {
            let v: Vec<f64> = values
                .iter()
                .map(|x| x * (1.0 + 0.1 * round as f64))
                .collect();
            let mut solutions = Vec::new();
            for s in [&mut one, &mut two] {
                assert_eq!(s.factorize(&v).unwrap(), inertia);
                let mut x = b.clone();
                s.solve(&mut x).unwrap();
                solutions.push(x);
            }
            assert!(two.row_parts().is_some());
            assert_eq!(one.scaling(), two.scaling(), "round {round}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&solutions[0]), bits(&solutions[1]), "round {round}");
        }
    }

    /// The parts reported for a cut tree are its two tasks' rows, which share no entry of
    /// the matrix, and the top's; before the analysis there are none.
    #[test]
    fn row_parts_share_no_entry() {
        let (pattern, values, _) = chain_kkt(400);
        let mut mf = Multifrontal::new(crate::KktOrdering::Amd);
        mf.analyze(&pattern).unwrap();
        assert!(mf.row_parts().is_none());
        mf.factorize(&values).unwrap();
        let parts = mf.row_parts().expect("two parts").to_vec();
        let count = |p: u8| parts.iter().filter(|&&x| x == p).count();
        assert!(count(0) > 0 && count(1) > 0 && count(super::super::SEPARATOR) > 0);
        for j in 0..pattern.dim {
            for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                assert!(
                    parts[i] == parts[j]
                        || parts[i] == super::super::SEPARATOR
                        || parts[j] == super::super::SEPARATOR,
                    "entry ({i}, {j}) joins parts {} and {}",
                    parts[i],
                    parts[j]
                );
            }
        }
    }

    /// The tree of a long chain is cut into two tasks; run on two threads they give the
    /// sequential run's factorization and solutions bit for bit (also after the worker has
    /// parked), with the right inertia and an accurate solve.
    #[test]
    fn subtree_tasks_on_two_threads_match_the_sequential_run_bit_for_bit() {
        let (pattern, values, inertia) = chain_kkt(400);
        let (mut one, mut two) = sequential_and_two_threads();
        let x_true: Vec<f64> = (0..pattern.dim).map(|i| (i % 7) as f64 - 3.0).collect();
        let mut b = vec![0.0; pattern.dim];
        pattern.multiply(&values, &x_true, &mut b);
        for round in 0..2 {
            let mut solutions = Vec::new();
            for mf in [&mut one, &mut two] {
                if round == 0 {
                    mf.analyze(&pattern).unwrap();
                }
                assert_eq!(mf.factorize(&values).unwrap(), inertia);
                let mut x = b.clone();
                mf.solve(&mut x).unwrap();
                solutions.push(x);
            }
            assert_eq!(one.subtree_tasks(), (2, false));
            assert_eq!(two.subtree_tasks(), (2, true));
            assert_eq!(solutions[0], solutions[1]);
            let error = solutions[1]
                .iter()
                .zip(&x_true)
                .fold(0.0f64, |e, (x, t)| e.max((x - t).abs()));
            assert!(error < 1e-8, "error {error:e}");
            let pivots = |mf: &Multifrontal| -> Vec<f64> {
                mf.numeric.fold_fronts(Vec::new(), |mut p, f| {
                    p.extend(f.diag.iter().chain(f.off));
                    p
                })
            };
            assert_eq!(pivots(&one), pivots(&two));
            std::thread::sleep(WORKER_SPIN * 2);
        }
    }

    /// The solve's task `lead` always runs on the calling thread (the worker gets the other
    /// one, or the caller runs both), either way round; the first failure in task order is
    /// returned, whichever thread ran it.
    #[test]
    fn the_calling_thread_takes_the_lead_task_of_a_solve() {
        use std::thread::{self, ThreadId};
        let worker = SpinningWorker::start(std::time::Duration::from_millis(50), false).unwrap();
        let here = thread::current().id();
        for lead in [0, 1] {
            for _ in 0..20 {
                let mut ran: [Option<ThreadId>; 2] = [None, None];
                run_tasks(Some(&worker), &mut ran, lead, |_, r| {
                    *r = Some(thread::current().id());
                    Ok(())
                })
                .unwrap();
                assert_eq!(ran[lead], Some(here), "lead {lead}");
                assert!(ran[1 - lead].is_some());
            }
            let mut tasks = [0usize, 1];
            let failure = run_tasks(Some(&worker), &mut tasks, lead, |t, _| {
                Err(LinearSolverError::Analysis(format!("task {t}")))
            });
            assert_eq!(failure, Err(LinearSolverError::Analysis("task 0".into())));
        }
    }

    /// The subtrees are taken in the hand-out order by whichever thread is free, while this
    /// thread walks the top: each subtree is factorized exactly once, every top step runs in
    /// the plan's order and a contribution only after its subtree is done, this thread
    /// factorizes a needed subtree itself when nobody has taken it (here the worker's jobs
    /// sleep, and it takes from the other end of the chain); a failure, of a subtree or of
    /// the top, stops the hand-out and is returned, without a panic.
    #[test]
    fn subtrees_and_the_top_go_to_whichever_thread_is_free() {
        use std::time::Duration;
        let worker = SpinningWorker::start(Duration::from_millis(50), false).unwrap();
        let count = 40;
        let subtrees: Vec<Mutex<Sequence>> = (0..count).map(|_| Mutex::default()).collect();
        let mut scratch: [FrontScratch; 2] = Default::default();
        let here = std::thread::current().id();
        // A chain: top front `i` reads subtree `i`'s block; the hand-out starts at the end.
        let plan: Vec<TopStep> = (0..count)
            .flat_map(|i| {
                [
                    TopStep::Contribution { subtree: i },
                    TopStep::Await { subtree: i },
                    TopStep::Front(i),
                ]
            })
            .collect();
        let handout: Vec<usize> = (0..count).rev().collect();
        let runs: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
        let finished: Vec<AtomicBool> = (0..count).map(|_| AtomicBool::new(false)).collect();
        let order = [Mutex::new(Vec::new()), Mutex::new(Vec::new())];
        let mut steps = Vec::new();
        factor_tree(
            Some(&worker),
            &mut scratch,
            &subtrees,
            &handout,
            &plan,
            |_, _, i| {
                runs[i].fetch_add(1, Ordering::Relaxed);
                let mine = std::thread::current().id() == here;
                order[usize::from(mine)].lock().unwrap().push(i);
                std::thread::sleep(Duration::from_millis(if mine { 1 } else { 20 }));
                finished[i].store(true, Ordering::Release);
                Ok(())
            },
            |_, work| {
                steps.push(match work {
                    TopWork::Front(p) => {
                        // A front runs only once the subtree whose block it reads is done.
                        assert!(finished[p].load(Ordering::Acquire), "front {p} ran early");
                        TopStep::Front(p)
                    }
                    TopWork::SubtreeBlock(subtree) => TopStep::Contribution { subtree },
                });
                Ok(())
            },
        )
        .unwrap();
        assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1));
        let without_waits: Vec<TopStep> = plan
            .iter()
            .copied()
            .filter(|step| !matches!(step, TopStep::Await { .. }))
            .collect();
        assert_eq!(steps, without_waits);
        // The worker's subtrees come in the hand-out order; this thread took the chain's
        // from its start, faster than the worker from its end.
        let theirs = order[0].lock().unwrap().clone();
        assert!(theirs.windows(2).all(|w| w[0] > w[1]), "{theirs:?}");
        let mine = order[1].lock().unwrap().clone();
        assert!(mine.len() > count / 2, "this thread took {mine:?}");
        assert_eq!(mine[0], 0);
        // Each subtree remembers which thread factorized it (the solves follow that).
        for (i, factors) in subtrees.iter().enumerate() {
            assert_eq!(locked(factors).on_caller, mine.contains(&i), "subtree {i}");
        }
        // Failures: of the subtree the chain needs first, and of the top's first front.
        for failing_subtree in [true, false] {
            let begun = AtomicUsize::new(0);
            let result = factor_tree(
                Some(&worker),
                &mut scratch,
                &subtrees,
                &handout,
                &plan,
                |_, _, i| {
                    begun.fetch_add(1, Ordering::Relaxed);
                    if std::thread::current().id() != here {
                        std::thread::sleep(Duration::from_millis(5));
                    }
                    if failing_subtree && i == 0 {
                        Err(LinearSolverError::Singular)
                    } else {
                        Ok(())
                    }
                },
                |_, work| match work {
                    TopWork::Front(0) if !failing_subtree => Err(LinearSolverError::Singular),
                    _ => Ok(()),
                },
            );
            assert_eq!(result, Err(LinearSolverError::Singular));
            assert!(begun.load(Ordering::Relaxed) < count);
        }
        // One thread: everything in turn, the failure returned.
        let mut taken = Vec::new();
        let sequential = factor_tree(
            None,
            &mut scratch,
            &subtrees,
            &handout,
            &plan,
            |_, _, i| {
                if i == 5 {
                    Err(LinearSolverError::Singular)
                } else {
                    Ok(())
                }
            },
            |_, work| {
                if let TopWork::Front(p) = work {
                    taken.push(p);
                }
                Ok(())
            },
        );
        assert_eq!(sequential, Err(LinearSolverError::Singular));
        assert_eq!(taken, vec![0, 1, 2, 3, 4]);
    }

    /// A job that panics on the worker, on a subtree the top waits for, is resumed as a
    /// panic here instead of leaving this thread waiting for the subtree forever.
    #[test]
    fn a_panic_on_the_worker_is_resumed_not_waited_for() {
        use std::time::Duration;
        let (sender, receiver) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let worker = SpinningWorker::start(Duration::from_millis(50), false).unwrap();
            let subtrees: Vec<Mutex<Sequence>> = (0..4).map(|_| Mutex::default()).collect();
            let mut scratch: [FrontScratch; 2] = Default::default();
            let here = std::thread::current().id();
            // The top's first front takes long enough for the worker to take subtree 3.
            let plan = [TopStep::Front(0), TopStep::Await { subtree: 3 }];
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                factor_tree(
                    Some(&worker),
                    &mut scratch,
                    &subtrees,
                    &[3, 2, 1, 0],
                    &plan,
                    |_, _, i| {
                        if std::thread::current().id() != here && i == 3 {
                            panic!("a bug in subtree {i}");
                        }
                        Ok(())
                    },
                    |_, work| {
                        if let TopWork::Front(_) = work {
                            std::thread::sleep(Duration::from_millis(100));
                        }
                        Ok(())
                    },
                )
            }));
            let _ = sender.send(outcome.is_err());
        });
        let panicked = receiver
            .recv_timeout(Duration::from_secs(10))
            .expect("the factorization waited for the panicked subtree");
        assert!(panicked);
    }
}
