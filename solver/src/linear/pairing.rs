//! A fill-reducing ordering that keeps likely 2×2 pivots together (the idea of MA57's and
//! MUMPS's compressed-graph orderings for augmented systems).
//!
//! In a KKT matrix the constraint rows have (nearly) zero diagonals. Plain AMD orders many of
//! them as leaves of the elimination tree, where they cannot be pivots (nothing to pair
//! with in the front) and are delayed upwards. Here every row whose diagonal is *weak*
//! (`|a_ii| ≤ u max_{j≠i} |a_ij|`) is matched greedily, rows with fewer neighbours first,
//! with the unmatched neighbour of largest `|a_ij|`; each pair becomes one vertex of a compressed graph, AMD orders that
//! graph, and each pair is expanded to two consecutive positions (partner first), so the two
//! are eliminated in the same front as a 2×2 pivot or as two 1×1 pivots.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

use super::SymmetricPattern;

/// The ordering as `fwd[new] = old`, computed from the `values` of one matrix with this
/// `pattern`; `u` is the weak-diagonal threshold. `Err` with a message if AMD fails.
pub(crate) fn paired_amd_order(
    pattern: &SymmetricPattern,
    values: &[f64],
    u: f64,
) -> Result<Vec<usize>, String> {
    let n = pattern.dim;
    let mut diag = vec![0.0f64; n];
    let mut off_max = vec![0.0f64; n];
    for j in 0..n {
        for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
            let i = pattern.row_idx[k];
            let a = values[k].abs();
            if i == j {
                diag[i] = a;
            } else {
                off_max[i] = off_max[i].max(a);
                off_max[j] = off_max[j].max(a);
            }
        }
    }
    // Neighbour lists with magnitudes, both triangles, in one array (row `i`'s at
    // `adj[adj_ptr[i]..adj_ptr[i + 1]]`, in the order the entries are met column by column).
    let (adj_ptr, adj) = grouped(n, |g| {
        for j in 0..n {
            for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                let i = pattern.row_idx[k];
                if i != j && values[k] != 0.0 {
                    let a = values[k].abs();
                    g.push(i, (j, a));
                    g.push(j, (i, a));
                }
            }
        }
    });
    let neighbours = |i: usize| &adj[adj_ptr[i]..adj_ptr[i + 1]];
    let weak = |i: usize| off_max[i] > 0.0 && diag[i] <= u * off_max[i];
    let mut mate = vec![usize::MAX; n];
    // Rows with fewer neighbours first: they have fewer partners to choose from.
    let mut order: Vec<usize> = (0..n).filter(|&i| weak(i)).collect();
    order.sort_by_key(|&i| neighbours(i).len());
    for i in order {
        if mate[i] != usize::MAX {
            continue;
        }
        let best = neighbours(i)
            .iter()
            .filter(|(j, _)| mate[*j] == usize::MAX)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some(&(j, _)) = best {
            mate[i] = j;
            mate[j] = i;
        }
    }
    // Compressed vertices: a pair is represented by its smaller index.
    let mut vertex = vec![usize::MAX; n];
    let mut members: Vec<[usize; 2]> = Vec::new();
    for i in 0..n {
        if vertex[i] != usize::MAX {
            continue;
        }
        let v = members.len();
        vertex[i] = v;
        if mate[i] != usize::MAX {
            vertex[mate[i]] = v;
            // The partner of the weak row goes first.
            let (a, b) = if weak(i) && !weak(mate[i]) {
                (mate[i], i)
            } else {
                (i, mate[i])
            };
            members.push([a, b]);
        } else {
            members.push([i, usize::MAX]);
        }
    }
    // The compressed graph's lower triangle by column, sorted and without duplicates.
    let nc = members.len();
    let (start, mut entries) = grouped(nc, |g| {
        for j in 0..n {
            for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                let (a, b) = (vertex[i], vertex[j]);
                if a != b {
                    g.push(a.max(b), a.min(b));
                }
            }
        }
    });
    let mut col_ptr = Vec::with_capacity(nc + 1);
    col_ptr.push(0);
    let mut row_idx = Vec::with_capacity(entries.len());
    for c in 0..nc {
        let column = &mut entries[start[c]..start[c + 1]];
        column.sort_unstable();
        let first = row_idx.len();
        for &r in column.iter() {
            if row_idx.len() == first || row_idx.last() != Some(&r) {
                row_idx.push(r);
            }
        }
        col_ptr.push(row_idx.len());
    }
    let graph = SymbolicSparseColMatRef::new_checked(nc, nc, &col_ptr, None, &row_idx);
    let mut perm = vec![0usize; nc];
    let mut perm_inv = vec![0usize; nc];
    let mut buffer = MemBuffer::try_new(amd::order_scratch::<usize>(nc, row_idx.len()))
        .map_err(|e| format!("{e:?}"))?;
    amd::order(
        &mut perm,
        &mut perm_inv,
        graph,
        amd::Control::default(),
        MemStack::new(&mut buffer),
    )
    .map_err(|e| format!("{e:?}"))?;
    let mut fwd = Vec::with_capacity(n);
    for &v in &perm {
        for &i in &members[v] {
            if i != usize::MAX {
                fwd.push(i);
            }
        }
    }
    Ok(fwd)
}

/// The `(key, value)` pairs that `pairs` pushes into its [`Grouping`] (it is called twice:
/// to count, then to fill), grouped by key in `0..n`, in the order pushed within a key (a
/// stable counting sort): key `k`'s values are `values[start[k]..start[k + 1]]` of the
/// returned `(start, values)`.
fn grouped<T: Copy + Default>(n: usize, pairs: impl Fn(&mut Grouping<T>)) -> (Vec<usize>, Vec<T>) {
    let mut g = Grouping {
        start: vec![0usize; n + 1],
        next: Vec::new(),
        values: Vec::new(),
    };
    pairs(&mut g);
    for k in 0..n {
        g.start[k + 1] += g.start[k];
    }
    g.values = vec![T::default(); g.start[n]];
    g.next = g.start.clone();
    pairs(&mut g);
    (g.start, g.values)
}

/// The sink of [`grouped`]'s pairs: its first pass counts them per key, its second places
/// them (plain loops pushing into it compile to far less than chained iterators).
struct Grouping<T> {
    /// Per key: the count (first pass, shifted by one), then the group's first position.
    start: Vec<usize>,
    /// Per key: the next free position (second pass; empty in the first).
    next: Vec<usize>,
    values: Vec<T>,
}

impl<T> Grouping<T> {
    fn push(&mut self, key: usize, value: T) {
        if self.next.is_empty() {
            self.start[key + 1] += 1;
        } else {
            self.values[self.next[key]] = value;
            self.next[key] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::grouped;

    /// Values land in their key's group, in the order yielded; empty keys get empty groups.
    #[test]
    fn grouping_is_a_stable_counting_sort() {
        let pairs = [(2, 'a'), (0, 'b'), (2, 'c'), (3, 'd'), (0, 'e'), (2, 'f')];
        let (start, values) = grouped(5, |g| {
            for &(k, v) in &pairs {
                g.push(k, v);
            }
        });
        assert_eq!(start, [0, 2, 2, 5, 6, 6]);
        assert_eq!(values, ['b', 'e', 'a', 'c', 'f', 'd']);
    }
}
