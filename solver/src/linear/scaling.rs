//! Symmetric equilibration: `D A D` with a positive diagonal `D` chosen so that every row of
//! the scaled matrix has infinity norm close to 1 (Ruiz 2001, "A scaling algorithm to
//! equilibrate both rows and columns norms in matrices", symmetric variant).
//!
//! By Sylvester's law of inertia `D A D` has the inertia of `A`, and `A x = b` is solved as
//! `(D A D) y = D b`, `x = D y`. Equilibration makes a pivot threshold (relative to the
//! largest entry of a column) meaningful on a matrix whose entries span many orders of
//! magnitude, as KKT matrices of badly scaled NLPs do.

use super::parts::{entry_owners, DisjointWrites};
use super::vector_width::with_avx2;
use super::{
    Inertia, LinearSolver, LinearSolverError, SpinningWorker, SymmetricPattern, SEPARATOR,
};

/// Ruiz's symmetric infinity-norm equilibration of the matrix with upper-triangle `values`
/// in `pattern`: at most `sweeps` passes of `d_i ← d_i / sqrt(max_j |d_i a_ij d_j|)`, stopping
/// early once every nonzero row norm lies within 10 % of 1. Rows that are entirely zero
/// keep `d_i = 1`. Returns `d` (length `pattern.dim`), every entry finite and positive when
/// the values are finite.
pub fn ruiz_scaling(pattern: &SymmetricPattern, values: &[f64], sweeps: usize) -> Vec<f64> {
    let mut work = Equilibration::default();
    work.compute(pattern, values, sweeps);
    work.d
}

/// The scaling of [`ruiz_scaling`] with its work vectors, kept between factorizations.
#[derive(Debug, Default)]
struct Equilibration {
    d: Vec<f64>,
    row_max: Vec<f64>,
    root: Vec<f64>,
}

impl Equilibration {
    /// `self.d` becomes [`ruiz_scaling`]`(pattern, values, sweeps)`.
    fn compute(&mut self, pattern: &SymmetricPattern, values: &[f64], sweeps: usize) {
        let n = pattern.dim;
        let Equilibration { d, row_max, root } = self;
        d.clear();
        d.resize(n, 1.0);
        row_max.resize(n, 0.0);
        root.resize(n, 0.0);
        for sweep in 0..sweeps {
            row_max.iter_mut().for_each(|r| *r = 0.0);
            // Before the first division every d_i is 1, and d_i |a_ij| d_j = |a_ij| exactly.
            if sweep == 0 {
                row_maxima::<false>(pattern, values, d, 0..n, row_max);
            } else {
                row_maxima::<true>(pattern, values, d, 0..n, row_max);
            }
            // The divisions in a loop of their own, which runs several to an instruction
            // (they were a third of a sweep's time).
            roots_of(row_max, root);
            for (di, &s) in d.iter_mut().zip(root.iter()) {
                *di /= s;
            }
            if row_max.iter().all(|&r| is_balanced(r)) {
                break;
            }
        }
    }
}

with_avx2! {
    /// `root[i] = root_of(row_max[i])`. The baseline copy takes one scalar square root at
    /// a time (a fifth of a serial sweep); the AVX2 copy four (the serial sweeps of the
    /// hybrid's 100th KKT matrix about 0.9 × as long, lower in 7 of 8 interleaved runs of a
    /// scratch loop).
    fn roots_of(row_max: &[f64], root: &mut [f64]) {
        for (s, &r) in root.iter_mut().zip(row_max) {
            *s = root_of(r);
        }
    }
}

/// The divisor of `d_i` for the row maximum `r`: `sqrt(r)`, or exactly 1 for rows that are
/// zero (or not finite).
fn root_of(r: f64) -> f64 {
    if r > 0.0 && r < f64::INFINITY {
        r.sqrt()
    } else {
        1.0
    }
}

/// Whether a row with maximum `r` counts as equilibrated: within 10 % of 1, or zero.
fn is_balanced(r: f64) -> bool {
    !(r > 0.0 && r < f64::INFINITY) || (1.0 - r).abs() <= 0.1
}

/// The larger of `a` and `b` as a select, not a branch (which entry is largest is
/// unpredictable; measured 1.4x faster).
fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The equilibration split along the inner solver's two parts ([`LinearSolver::row_parts`]):
/// each part's columns, and its entries in separator columns, are swept on the thread that
/// factorizes that part, with its own copies of `D` and of the row maxima; the entries
/// between separator rows, and the separator rows' `D`, on this thread. Rows of different
/// parts share no entry, so a part's own row maxima are complete without the other part and
/// only the separator's are merged; maxima do not depend on the order they are taken in,
/// so `D` has the bits of the sweeps over the whole matrix.
struct PartedSweeps {
    parts: [PartSweep; 2],
    /// Entries `(position, row, column)` with both ends in the separator.
    separator_entries: Vec<(usize, usize, usize)>,
    separator_rows: Vec<usize>,
    /// Row maxima of `separator_entries` (indexed by row).
    separator_max: Vec<f64>,
}

/// One part's share of [`PartedSweeps`].
struct PartSweep {
    /// The part's columns (every entry of one is in a row of the part or of the separator).
    columns: Vec<usize>,
    /// Entries `(position, row, column)` of separator columns in the part's rows.
    entries: Vec<(usize, usize, usize)>,
    rows: Vec<usize>,
    /// `D`, current on the part's and the separator's rows.
    d: Vec<f64>,
    row_max: Vec<f64>,
}

impl PartedSweeps {
    /// The split of `pattern` by `parts` (see [`LinearSolver::row_parts`]), or `None` if
    /// `parts` is not such a split (a wrong length, another value, or an entry that joins
    /// the two parts).
    fn new(pattern: &SymmetricPattern, parts: &[u8]) -> Option<PartedSweeps> {
        let n = pattern.dim;
        let owners = entry_owners(pattern, parts)?;
        let mut split = [0u8, 1].map(|_| PartSweep {
            columns: Vec::new(),
            entries: Vec::new(),
            rows: Vec::new(),
            d: vec![1.0; n],
            row_max: vec![0.0; n],
        });
        let mut separator_entries = Vec::new();
        let mut separator_rows = Vec::new();
        for j in 0..n {
            match parts[j] {
                SEPARATOR => {
                    separator_rows.push(j);
                    for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                        let i = pattern.row_idx[k];
                        match owners[k] {
                            SEPARATOR => separator_entries.push((k, i, j)),
                            p => split[usize::from(p)].entries.push((k, i, j)),
                        }
                    }
                }
                p => {
                    split[usize::from(p)].columns.push(j);
                    split[usize::from(p)].rows.push(j);
                }
            }
        }
        Some(PartedSweeps {
            parts: split,
            separator_entries,
            separator_rows,
            separator_max: vec![0.0; n],
        })
    }

    /// `d` becomes [`ruiz_scaling`]`(pattern, values, sweeps)` and `scaled` becomes `D A D`
    /// as [`scale_values`] gives it, each part swept and scaled on the thread that
    /// factorizes it (`worker` the second part's), so that its scaled entries are in that
    /// thread's cache when its factorization reads them.
    fn compute(
        &mut self,
        pattern: &SymmetricPattern,
        values: &[f64],
        sweeps: usize,
        worker: &SpinningWorker,
        d: &mut Vec<f64>,
        scaled: &mut [f64],
    ) {
        let PartedSweeps {
            parts: [first, second],
            separator_entries,
            separator_rows,
            separator_max,
        } = self;
        for part in [&mut *first, &mut *second] {
            part.d.iter_mut().for_each(|v| *v = 1.0);
        }
        for sweep in 0..sweeps {
            // Before the first division every d_i is 1 (see `Equilibration::compute`).
            let with_d = sweep > 0;
            let (second_balanced, first_balanced) = worker.join(
                || second.sweep(pattern, values, separator_rows, with_d),
                || {
                    let balanced = first.sweep(pattern, values, separator_rows, with_d);
                    for &i in separator_rows.iter() {
                        separator_max[i] = 0.0;
                    }
                    if with_d {
                        entry_maxima::<true>(separator_entries, values, &first.d, separator_max);
                    } else {
                        entry_maxima::<false>(separator_entries, values, &first.d, separator_max);
                    }
                    balanced
                },
            );
            let mut balanced = first_balanced && second_balanced;
            for &i in separator_rows.iter() {
                let r = larger(
                    larger(first.row_max[i], second.row_max[i]),
                    separator_max[i],
                );
                let di = first.d[i] / root_of(r);
                first.d[i] = di;
                second.d[i] = di;
                balanced &= is_balanced(r);
            }
            if balanced {
                break;
            }
        }
        let out = DisjointWrites::new(scaled);
        let (out, pattern_ref) = (&out, pattern);
        worker.join(
            || second.scale(pattern_ref, values, out),
            || {
                first.scale(pattern_ref, values, out);
                for &(k, i, j) in separator_entries.iter() {
                    out.set(k, first.d[i] * values[k] * first.d[j]);
                }
            },
        );
        d.clear();
        d.extend_from_slice(&first.d);
        for &i in &second.rows {
            d[i] = second.d[i];
        }
    }
}

impl PartSweep {
    /// `d_i a_ij d_j` of the part's entries into `out` (in the order of [`scale_values`]).
    fn scale(&self, pattern: &SymmetricPattern, values: &[f64], out: &DisjointWrites) {
        let d = &self.d;
        for &j in &self.columns {
            let dj = d[j];
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                out.set(k, d[pattern.row_idx[k]] * values[k] * dj);
            }
        }
        for &(k, i, j) in &self.entries {
            out.set(k, d[i] * values[k] * d[j]);
        }
    }

    /// One sweep over the part's entries (every `d_i` taken as 1 unless `with_d`): the row
    /// maxima of its own rows (complete) and of the separator's rows (its share), then `D`
    /// of its own rows. Returns whether its own rows were balanced.
    fn sweep(
        &mut self,
        pattern: &SymmetricPattern,
        values: &[f64],
        separator_rows: &[usize],
        with_d: bool,
    ) -> bool {
        let PartSweep {
            columns,
            entries,
            rows,
            d,
            row_max,
        } = self;
        for &i in rows.iter().chain(separator_rows) {
            row_max[i] = 0.0;
        }
        let columns = columns.iter().copied();
        if with_d {
            row_maxima::<true>(pattern, values, d, columns, row_max);
            entry_maxima::<true>(entries, values, d, row_max);
        } else {
            row_maxima::<false>(pattern, values, d, columns, row_max);
            entry_maxima::<false>(entries, values, d, row_max);
        }
        let mut balanced = true;
        for &i in rows.iter() {
            let r = row_max[i];
            d[i] /= root_of(r);
            balanced &= is_balanced(r);
        }
        balanced
    }
}

/// `d_i |a_ij| d_j` (`|a_ij|` unless `SCALED`) of entry `(position, i, j)` of `values`,
/// in the order of [`row_maxima`].
fn scaled_magnitude<const SCALED: bool>(d: &[f64], i: usize, v: f64, dj: f64) -> f64 {
    if SCALED {
        d[i] * v.abs() * dj
    } else {
        v.abs()
    }
}

/// `row_max[i] = max(row_max[i], max_j d_i |a_ij| d_j)` over both triangles of the
/// upper-triangle `columns` (with every `d_i` taken as 1 unless `SCALED`); `row_max` is
/// indexed by row. `|d_i a_ij d_j| = d_i |a_ij| d_j` exactly (rounding is symmetric in
/// sign), and the maxima of column j's own row can be gathered in a register: entries of
/// later columns reach row j only through their row index.
fn row_maxima<const SCALED: bool>(
    pattern: &SymmetricPattern,
    values: &[f64],
    d: &[f64],
    columns: impl Iterator<Item = usize>,
    row_max: &mut [f64],
) {
    // Column j's own maximum is kept in two halves, so that the chain of dependent
    // comparisons is half as long; the maxima are the same.
    for j in columns {
        let dj = if SCALED { d[j] } else { 1.0 };
        let (mut even, mut odd) = (0.0f64, 0.0f64);
        let range = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
        let (rows, vals) = (&pattern.row_idx[range.clone()], &values[range]);
        let (row_pairs, val_pairs) = (rows.chunks_exact(2), vals.chunks_exact(2));
        if let (&[i], &[v]) = (row_pairs.remainder(), val_pairs.remainder()) {
            let a = scaled_magnitude::<SCALED>(d, i, v, dj);
            row_max[i] = larger(a, row_max[i]);
            odd = a;
        }
        for (r, v) in row_pairs.zip(val_pairs) {
            let a0 = scaled_magnitude::<SCALED>(d, r[0], v[0], dj);
            let a1 = scaled_magnitude::<SCALED>(d, r[1], v[1], dj);
            row_max[r[0]] = larger(a0, row_max[r[0]]);
            row_max[r[1]] = larger(a1, row_max[r[1]]);
            even = larger(a0, even);
            odd = larger(a1, odd);
        }
        row_max[j] = larger(larger(even, odd), row_max[j]);
    }
}

/// [`row_maxima`] over single entries `(position, row, column)`.
fn entry_maxima<const SCALED: bool>(
    entries: &[(usize, usize, usize)],
    values: &[f64],
    d: &[f64],
    row_max: &mut [f64],
) {
    for &(k, i, j) in entries {
        let dj = if SCALED { d[j] } else { 1.0 };
        let a = scaled_magnitude::<SCALED>(d, i, values[k], dj);
        row_max[i] = larger(a, row_max[i]);
        row_max[j] = larger(a, row_max[j]);
    }
}

/// `scaled = D A D` entry by entry (`d_i a_ij d_j`, in that order) over `pattern`'s
/// upper triangle. (A loop over slices: the iterator chain it replaces took three times as
/// long.)
fn scale_values(pattern: &SymmetricPattern, values: &[f64], d: &[f64], scaled: &mut [f64]) {
    for (j, &dj) in d.iter().enumerate() {
        let range = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
        let rows = &pattern.row_idx[range.clone()];
        for ((s, &v), &i) in scaled[range.clone()]
            .iter_mut()
            .zip(&values[range])
            .zip(rows)
        {
            *s = d[i] * v * dj;
        }
    }
}

/// Any [`LinearSolver`] applied to the Ruiz-equilibrated matrix `D A D`
/// ([`ruiz_scaling`], recomputed at every factorization), solving unscaled through `D`.
/// The reported inertia is that of `A` (Sylvester).
pub struct Scaled<S> {
    inner: S,
    sweeps: usize,
    pattern: Option<SymmetricPattern>,
    scaled: Vec<f64>,
    /// `D` (in `d`) and its work vectors.
    scaling: Equilibration,
    /// The sweeps split along the inner solver's parts, once it reports them (`parts_read`).
    parted: Option<PartedSweeps>,
    parts_read: bool,
}

impl<S: LinearSolver> Scaled<S> {
    /// Wraps `inner`, equilibrating with at most `sweeps` Ruiz passes (each pass takes the
    /// square root of the remaining imbalance; [`super::RUIZ_SWEEPS`] is the default).
    pub fn new(inner: S, sweeps: usize) -> Scaled<S> {
        Scaled {
            inner,
            sweeps,
            pattern: None,
            scaled: Vec::new(),
            scaling: Equilibration::default(),
            parted: None,
            parts_read: false,
        }
    }

    /// The scaling `d` of the last factorization (empty before the first).
    pub fn scaling(&self) -> &[f64] {
        &self.scaling.d
    }

    /// The wrapped solver (for its diagnostics, e.g. [`super::Multifrontal::delayed_pivots`]).
    pub fn inner(&self) -> &S {
        &self.inner
    }
}

impl<S: LinearSolver> LinearSolver for Scaled<S> {
    fn analyze(&mut self, pattern: &SymmetricPattern) -> Result<(), LinearSolverError> {
        self.inner.analyze(pattern)?;
        self.pattern = Some(pattern.clone());
        self.scaling.d.clear();
        self.parted = None;
        self.parts_read = false;
        Ok(())
    }

    fn factorize(&mut self, values: &[f64]) -> Result<Inertia, LinearSolverError> {
        let pattern = self.pattern.as_ref().ok_or(LinearSolverError::Usage {
            expected: 0,
            got: values.len(),
        })?;
        if values.len() != pattern.nnz() {
            return Err(LinearSolverError::Usage {
                expected: pattern.nnz(),
                got: values.len(),
            });
        }
        if !super::all_finite(values) {
            return Err(LinearSolverError::Singular);
        }
        // With two parts factorized side by side, each part's sweeps run on its thread.
        self.scaled.resize(values.len(), 0.0);
        match (self.inner.helper(), &mut self.parted) {
            (Some(worker), Some(parted)) => parted.compute(
                pattern,
                values,
                self.sweeps,
                worker,
                &mut self.scaling.d,
                &mut self.scaled,
            ),
            _ => {
                self.scaling.compute(pattern, values, self.sweeps);
                scale_values(pattern, values, &self.scaling.d, &mut self.scaled);
            }
        }
        let result = self.inner.factorize(&self.scaled);
        if !self.parts_read {
            if let Some(parts) = self.inner.row_parts() {
                self.parts_read = true;
                self.parted = PartedSweeps::new(pattern, parts);
            }
        }
        result
    }

    fn increase_quality(&mut self) -> bool {
        self.inner.increase_quality()
    }

    fn helper(&self) -> Option<&super::SpinningWorker> {
        self.inner.helper()
    }

    fn row_parts(&self) -> Option<&[u8]> {
        self.inner.row_parts()
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolverError> {
        let d = &self.scaling.d;
        if rhs.len() != d.len() {
            return Err(LinearSolverError::Usage {
                expected: d.len(),
                got: rhs.len(),
            });
        }
        rhs.iter_mut().zip(d).for_each(|(b, d)| *b *= d);
        self.inner.solve(rhs)?;
        rhs.iter_mut()
            .zip(&self.scaling.d)
            .for_each(|(x, d)| *x *= d);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Split along two parts that share no entry, the sweeps and the scaling on two threads
    /// give the whole matrix's `D` and `D A D` bit for bit: cold, with the early exit, and
    /// with the buffers reused.
    #[test]
    fn parted_sweeps_match_the_whole_matrix_bit_for_bit() {
        // Rows 0..40 are part 0, 40..80 part 1, 80..86 the separator: a chain in each part,
        // some rows of each part coupled to separator rows, a chain in the separator.
        let n = 86;
        let mut entries: Vec<(usize, usize)> = Vec::new();
        for i in (0..39).chain(40..79).chain(80..85) {
            entries.push((i, i + 1));
        }
        for i in (0..80).step_by(7) {
            entries.push((i, 80 + i % 6));
        }
        let (p, pos) = SymmetricPattern::from_entries(n, &entries);
        // Magnitudes 10^-6..10^6 of both signs, from a fixed sequence.
        let mut values = vec![0.0; p.nnz()];
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for v in values.iter_mut() {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            *v = 10f64.powf(12.0 * u - 6.0) * if state & 1 == 0 { 1.0 } else { -1.0 };
        }
        assert_eq!(pos.len(), entries.len());
        let parts: Vec<u8> = (0..n)
            .map(|i| match i {
                0..40 => 0,
                40..80 => 1,
                _ => SEPARATOR,
            })
            .collect();
        let worker = SpinningWorker::start(std::time::Duration::from_millis(2), false)
            .expect("a worker thread");
        let mut parted = PartedSweeps::new(&p, &parts).expect("a valid split");
        let mut d = Vec::new();
        let (mut scaled, mut want) = (vec![0.0; p.nnz()], vec![0.0; p.nnz()]);
        for sweeps in [1, 3, 40, 3] {
            scaled.fill(f64::NAN);
            parted.compute(&p, &values, sweeps, &worker, &mut d, &mut scaled);
            assert_eq!(d, ruiz_scaling(&p, &values, sweeps), "{sweeps} sweeps");
            scale_values(&p, &values, &d, &mut want);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&scaled),
                bits(&want),
                "every entry scaled, bit for bit"
            );
        }
        // Parts that share an entry, or another part number, are no split.
        let mut joined = parts.clone();
        joined[1] = 1;
        assert!(PartedSweeps::new(&p, &joined).is_none());
        joined[1] = 2;
        assert!(PartedSweeps::new(&p, &joined).is_none());
        // 40 sweeps end early, balanced.
        let rows = scaled_row_max(&p, &values, &ruiz_scaling(&p, &values, 40));
        assert!(rows.iter().all(|&r| is_balanced(r)));
    }

    /// The largest scaled magnitude of each row of `D A D`.
    fn scaled_row_max(p: &SymmetricPattern, values: &[f64], d: &[f64]) -> Vec<f64> {
        let mut row_max = vec![0.0f64; p.dim];
        for j in 0..p.dim {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                let a = (d[i] * values[k] * d[j]).abs();
                row_max[i] = row_max[i].max(a);
                row_max[j] = row_max[j].max(a);
            }
        }
        row_max
    }

    /// A matrix whose entries span 1e-6..1e9 is equilibrated to row norms within 10 % of 1,
    /// and its zero row keeps `d = 1`.
    #[test]
    fn equilibrates_rows_and_leaves_zero_rows_alone() {
        let entries = [(0, 0), (0, 1), (1, 1), (1, 2), (2, 2), (3, 3)];
        let (p, pos) = SymmetricPattern::from_entries(4, &entries);
        let mut values = vec![0.0; p.nnz()];
        for (&p, v) in pos.iter().zip([1e9, 3e4, 1e-6, 2.0, 5e-3, 0.0]) {
            values[p] = v;
        }
        let d = ruiz_scaling(&p, &values, 30);
        assert_eq!(d[3], 1.0);
        let row_max = scaled_row_max(&p, &values, &d);
        for r in &row_max[..3] {
            assert!((r - 1.0).abs() <= 0.1, "{row_max:?}");
        }
    }

    /// The AVX2 copy of the roots' loop gives the baseline's bits (a correctly rounded
    /// square root either way), on rows of all kinds: zero, tiny, huge and ordinary.
    #[test]
    fn avx2_roots_give_the_baseline_bits() {
        let n = 37;
        let entries: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| [(i, i), (i, (i * 7 + 3) % n)])
            .collect();
        let (p, pos) = SymmetricPattern::from_entries(n, &entries);
        let mut values = vec![0.0; p.nnz()];
        for (k, &at) in pos.iter().enumerate() {
            let magnitude = [1e-300, 1e-9, 0.37, 3.0, 1e8, 1e300][k % 6];
            values[at] = if k % 11 == 5 {
                0.0
            } else {
                magnitude * (1.0 + k as f64 / 7.0)
            };
        }
        let dispatched = ruiz_scaling(&p, &values, 3);
        let baseline = super::super::vector_width::with_baseline(|| ruiz_scaling(&p, &values, 3));
        let bits = |d: &[f64]| d.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&dispatched), bits(&baseline));
        assert!(dispatched.iter().all(|v| v.is_finite() && *v > 0.0));
    }
}
