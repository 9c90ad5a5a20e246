//! Work split along the two parts a parallel factorization cuts the matrix into
//! ([`super::LinearSolver::row_parts`]): which part owns each entry of the pattern, and
//! writes into one array from both threads, each to the positions its part owns. The passes
//! over the matrix before its factorization that are split this way (the equilibration and
//! its scaling pass) leave each part's entries in the cache of the thread that factorizes
//! them. (The assembly of the KKT values, split the same way, was measured no faster than on
//! one thread in the jump, 25–35 against 28–37 µs per factorization, and stays whole.)

use super::{SymmetricPattern, SEPARATOR};

/// The owner of each entry (position) of `pattern` for the row parts `parts`: the part of its
/// column, or for a separator column the part of its row (the separator's if that is one
/// too). `None` if `parts` is not a split into two parts that share no entry (a wrong length,
/// a value other than 0, 1 or [`SEPARATOR`], or an entry joining parts 0 and 1).
pub(crate) fn entry_owners(pattern: &SymmetricPattern, parts: &[u8]) -> Option<Vec<u8>> {
    let n = pattern.dim;
    if parts.len() != n || parts.iter().any(|&p| p > 1 && p != SEPARATOR) {
        return None;
    }
    let mut owner = Vec::with_capacity(pattern.nnz());
    for j in 0..n {
        for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
            owner.push(match (parts[i], parts[j]) {
                (pi, SEPARATOR) => pi,
                (pi, pj) if pi == pj || pi == SEPARATOR => pj,
                _ => return None,
            });
        }
    }
    Some(owner)
}

/// Writes into one slice from two threads at once, each to positions no other thread
/// touches (the positions one owner of [`entry_owners`] owns).
pub(crate) struct DisjointWrites<'a> {
    start: *mut f64,
    len: usize,
    _slice: std::marker::PhantomData<&'a mut [f64]>,
}

// SAFETY: the slice is borrowed mutably for the wrapper's lifetime, and its users access
// disjoint positions (see the type's documentation); nobody else reads it meanwhile.
unsafe impl Sync for DisjointWrites<'_> {}

impl<'a> DisjointWrites<'a> {
    pub(crate) fn new(slice: &'a mut [f64]) -> DisjointWrites<'a> {
        DisjointWrites {
            start: slice.as_mut_ptr(),
            len: slice.len(),
            _slice: std::marker::PhantomData,
        }
    }

    /// Writes `value` at position `k` (in bounds; accessed by no other thread).
    pub(crate) fn set(&self, k: usize, value: f64) {
        assert!(k < self.len);
        // SAFETY: in bounds (checked), and no other thread accesses position `k`.
        unsafe { *self.start.add(k) = value }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each entry goes to its column's part, a separator column's to its row's; an entry
    /// joining the two parts, or another part number, is no split.
    #[test]
    fn entries_belong_to_their_column_or_else_their_row() {
        // Rows 0, 1 in part 0, row 2 in part 1, row 3 the separator.
        let entries = [(0, 1), (2, 3), (0, 3), (1, 3)];
        let (p, _) = SymmetricPattern::from_entries(4, &entries);
        let parts = [0, 0, 1, SEPARATOR];
        let owners = entry_owners(&p, &parts).expect("a split");
        let mut by_entry = Vec::new();
        for j in 0..4 {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                by_entry.push(((p.row_idx[k], j), owners[k]));
            }
        }
        assert_eq!(
            by_entry,
            [
                ((0, 0), 0),
                ((0, 1), 0),
                ((1, 1), 0),
                ((2, 2), 1),
                ((0, 3), 0),
                ((1, 3), 0),
                ((2, 3), 1),
                ((3, 3), SEPARATOR),
            ]
        );
        assert!(
            entry_owners(&p, &[0, 1, 1, SEPARATOR]).is_none(),
            "(0, 1) joins the parts"
        );
        assert!(entry_owners(&p, &[0, 0, 2, SEPARATOR]).is_none(), "part 2");
        assert!(entry_owners(&p, &[0, 0, 1]).is_none(), "length");
    }
}
