//! Compressed sparse row (CSR) adjacency: the one graph layout used everywhere.
//!
//! Node `i`'s neighbours are `targets[offsets[i]..offsets[i + 1]]`. Weights of
//! an operator live in flat arrays aligned with `targets`, so a Laplacian step
//! is a single pass over memory (DESIGN.md §7).

/// A directed graph (or any one-to-many relation) in CSR form.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Csr {
    offsets: Vec<usize>,
    targets: Vec<u32>,
}

impl Csr {
    /// Builds a CSR from per-node counts and a filler that is called once per
    /// source with a closure pushing `(source, target)` pairs in order.
    ///
    /// `pairs` must yield every pair twice in the same order: once to count and
    /// once to fill, so it is given as a re-iterable closure.
    pub fn from_pairs<I, F>(node_count: usize, pairs: F) -> Self
    where
        I: Iterator<Item = (u32, u32)>,
        F: Fn() -> I,
    {
        let mut offsets = vec![0usize; node_count + 1];
        for (s, _) in pairs() {
            offsets[s as usize + 1] += 1;
        }
        for i in 0..node_count {
            offsets[i + 1] += offsets[i];
        }
        let mut cursor = offsets[..node_count].to_vec();
        let mut targets = vec![0u32; offsets[node_count]];
        for (s, t) in pairs() {
            let c = &mut cursor[s as usize];
            targets[*c] = t;
            *c += 1;
        }
        Self { offsets, targets }
    }

    /// Builds a CSR directly from its arrays.
    ///
    /// # Panics
    /// If the offsets are not non-decreasing, do not start at 0 or do not end
    /// at `targets.len()` (an internal invariant, never user input).
    pub fn from_parts(offsets: Vec<usize>, targets: Vec<u32>) -> Self {
        assert_eq!(offsets.first(), Some(&0));
        assert_eq!(*offsets.last().unwrap(), targets.len());
        debug_assert!(offsets.windows(2).all(|w| w[0] <= w[1]));
        Self { offsets, targets }
    }

    /// Number of source nodes.
    #[inline]
    pub fn node_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Total number of stored entries.
    #[inline]
    pub fn nnz(&self) -> usize {
        self.targets.len()
    }

    /// Neighbours of node `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[u32] {
        &self.targets[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Index range of node `i`'s entries in [`Csr::targets`] (and in any
    /// array aligned with it).
    #[inline]
    pub fn row_range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// Number of neighbours of node `i`.
    #[inline]
    pub fn degree(&self, i: usize) -> usize {
        self.offsets[i + 1] - self.offsets[i]
    }

    /// The offsets array (length `node_count() + 1`).
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// The flat targets array.
    pub fn targets(&self) -> &[u32] {
        &self.targets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_pairs_groups_by_source_in_order() {
        let pairs = [(1u32, 7u32), (0, 3), (1, 2), (2, 9)];
        let g = Csr::from_pairs(4, || pairs.iter().copied());
        assert_eq!(g.row(0), &[3]);
        assert_eq!(g.row(1), &[7, 2]);
        assert_eq!(g.row(2), &[9]);
        assert_eq!(g.row(3), &[] as &[u32]);
        assert_eq!(g.nnz(), 4);
    }
}
