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

    /// Groups item indices by their source: row `v` lists, in increasing
    /// order, the `k` with `sources[k] == v` (e.g. the corners of each
    /// vertex). A parallel counting sort: each chunk of items counts its
    /// sources, the counts are turned into per-chunk cursors, then every
    /// chunk scatters its items in order, so the result is deterministic.
    ///
    /// # Panics
    /// If a source is `>= node_count` (an internal invariant: callers pass
    /// validated indices).
    pub fn group_indices(node_count: usize, sources: &[u32]) -> Self {
        use rayon::prelude::*;
        let chunks = if sources.len() < 1 << 16 {
            1
        } else {
            (2 * rayon::current_num_threads()).clamp(1, 16)
        };
        let chunk_len = sources.len().div_ceil(chunks).max(1);
        let mut counts: Vec<Vec<u32>> = sources
            .par_chunks(chunk_len)
            .map(|chunk| {
                let mut c = vec![0u32; node_count];
                for &s in chunk {
                    c[s as usize] += 1;
                }
                c
            })
            .collect();
        // Offsets, and each chunk's count turned into its start cursor.
        let mut offsets = vec![0usize; node_count + 1];
        let mut total = 0usize;
        for v in 0..node_count {
            offsets[v] = total;
            for c in counts.iter_mut() {
                let k = c[v] as usize;
                c[v] = total as u32;
                total += k;
            }
        }
        offsets[node_count] = total;
        assert!(total <= u32::MAX as usize || counts.is_empty());
        // Chunks write interleaved but distinct positions: relaxed atomic
        // stores make that safe without locks.
        use std::sync::atomic::{AtomicU32, Ordering};
        let slots: Vec<AtomicU32> = (0..total)
            .into_par_iter()
            .map(|_| AtomicU32::new(0))
            .collect();
        sources
            .par_chunks(chunk_len)
            .zip(counts.par_iter_mut())
            .enumerate()
            .for_each(|(ci, (chunk, cursor))| {
                for (k, &s) in chunk.iter().enumerate() {
                    let slot = &mut cursor[s as usize];
                    slots[*slot as usize].store((ci * chunk_len + k) as u32, Ordering::Relaxed);
                    *slot += 1;
                }
            });
        let targets = slots.into_par_iter().map(AtomicU32::into_inner).collect();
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
