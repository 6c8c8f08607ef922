//! Compressed sparse row (CSR) adjacency: the one graph layout used everywhere.
//!
//! Node `i`'s neighbours are `targets[offsets[i]..offsets[i + 1]]`. Weights of
//! an operator live in flat arrays aligned with `targets`, so a Laplacian step
//! is a single pass over memory (docs/DESIGN.md §7).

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
    /// Shapes: `sources` has one entry per item, each `< node_count`; the result has `node_count` rows.
    ///
    /// # Panics
    /// If a source is `>= node_count` (an internal invariant: callers pass
    /// validated indices).
    pub fn group_indices(node_count: usize, sources: &[u32]) -> Self {
        use rayon::prelude::*;
        use std::sync::atomic::Ordering::Relaxed;
        let chunks = if sources.len() < 1 << 16 {
            1
        } else {
            (2 * rayon::current_num_threads()).clamp(1, 16)
        };
        let chunk_len = sources.len().div_ceil(chunks).max(1);
        let mut cursors: Vec<Vec<u32>> = sources
            .par_chunks(chunk_len)
            .map(|chunk| {
                let mut c = vec![0u32; node_count];
                for &s in chunk {
                    c[s as usize] += 1;
                }
                c
            })
            .collect();
        let offsets = counts_to_cursors(&mut cursors, node_count, 1);
        let mut targets = vec![0u32; offsets[node_count]];
        let slots = atomic_view(&mut targets);
        sources
            .par_chunks(chunk_len)
            .zip(cursors.par_iter_mut())
            .enumerate()
            .for_each(|(ci, (chunk, cursor))| {
                for (k, &s) in chunk.iter().enumerate() {
                    let slot = &mut cursor[s as usize];
                    slots[*slot as usize].store((ci * chunk_len + k) as u32, Relaxed);
                    *slot += 1;
                }
            });
        Self { offsets, targets }
    }

    /// Builds a CSR of `node_count` rows in parallel: `fill(scratch, i,
    /// out)` appends row i's targets to `out` (it may reorder what it
    /// appended, never what was there). Rows are built in chunks, each
    /// into one buffer, so there is no allocation per row; `init` makes a
    /// thread's scratch space (a few per thread, not one per row).
    pub fn from_rows_par<S>(
        node_count: usize,
        init: impl Fn() -> S + Sync + Send,
        fill: impl Fn(&mut S, usize, &mut Vec<u32>) + Sync + Send,
    ) -> Self {
        use rayon::prelude::*;
        const ROWS: usize = 1024;
        let chunks: Vec<(Vec<u32>, Vec<u32>)> = (0..node_count.div_ceil(ROWS))
            .into_par_iter()
            .map_init(init, |scratch, c| {
                let rows = c * ROWS..((c + 1) * ROWS).min(node_count);
                let mut targets = Vec::new();
                let mut lengths = Vec::with_capacity(rows.len());
                for i in rows {
                    let start = targets.len();
                    fill(scratch, i, &mut targets);
                    lengths.push((targets.len() - start) as u32);
                }
                (targets, lengths)
            })
            .collect();
        let mut offsets = Vec::with_capacity(node_count + 1);
        offsets.push(0);
        for (_, lengths) in &chunks {
            for &l in lengths {
                offsets.push(offsets.last().copied().unwrap_or(0) + l as usize);
            }
        }
        // The chunks copied into place on every thread: a single thread's
        // copy was half the time of building a radius neighbourhood graph
        // of 5·10⁷ entries (the fresh pages it writes fault one at a time).
        // The zeroed allocation costs nothing until a page is written.
        let mut targets = vec![0u32; chunks.iter().map(|c| c.0.len()).sum()];
        let mut pieces = Vec::with_capacity(chunks.len());
        let mut rest = targets.as_mut_slice();
        for (t, _) in &chunks {
            let (piece, tail) = rest.split_at_mut(t.len());
            pieces.push(piece);
            rest = tail;
        }
        pieces
            .into_par_iter()
            .zip(chunks.par_iter())
            .for_each(|(piece, (t, _))| piece.copy_from_slice(t));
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

    /// The same rows with new entries (one per entry of `self`, in order).
    ///
    /// # Panics
    /// If `targets` has a different length (an internal invariant).
    pub fn with_targets(self, targets: Vec<u32>) -> Self {
        assert_eq!(targets.len(), self.targets.len());
        Self {
            offsets: self.offsets,
            targets,
        }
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

/// The counting-sort step shared by parallel CSR builds: `counts[c][v]` is
/// the number of items of chunk `c` whose source is `v`, each taking
/// `per_item` slots. Returns the row offsets (length `node_count + 1`) and
/// turns every count into that chunk's first slot in row `v`, so chunks can
/// then scatter in parallel into disjoint slots, in a deterministic order.
/// Runs block by block in parallel.
///
/// # Panics
/// If the slots do not fit `u32` cursors (an internal limit of 2³² entries).
pub(crate) fn counts_to_cursors(
    counts: &mut [Vec<u32>],
    node_count: usize,
    per_item: usize,
) -> Vec<usize> {
    counts_to_cursors_with_spare(counts, node_count, per_item, 0)
}

/// [`counts_to_cursors`] with `spare` more slots at the end of every row
/// (left for the caller to fill).
pub(crate) fn counts_to_cursors_with_spare(
    counts: &mut [Vec<u32>],
    node_count: usize,
    per_item: usize,
    spare: usize,
) -> Vec<usize> {
    use rayon::prelude::*;
    const BLOCK: usize = 2048;
    let blocks = node_count.div_ceil(BLOCK);
    let block_len = |b: usize| b * BLOCK..((b + 1) * BLOCK).min(node_count);
    let block_slots: Vec<usize> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let total: usize = counts
                .iter()
                .map(|c| c[block_len(b)].iter().map(|&k| k as usize).sum::<usize>())
                .sum();
            per_item * total + spare * block_len(b).len()
        })
        .collect();
    let mut block_starts = Vec::with_capacity(blocks + 1);
    let mut total = 0usize;
    for len in block_slots {
        block_starts.push(total);
        total += len;
    }
    assert!(total <= u32::MAX as usize, "too many CSR entries");
    let mut offsets = vec![0usize; node_count + 1];
    offsets[node_count] = total;
    let mut count_blocks: Vec<Vec<&mut [u32]>> = (0..blocks).map(|_| Vec::new()).collect();
    for count in counts.iter_mut() {
        for (b, part) in count.chunks_mut(BLOCK).enumerate() {
            count_blocks[b].push(part);
        }
    }
    offsets[..node_count]
        .par_chunks_mut(BLOCK)
        .zip(count_blocks)
        .enumerate()
        .for_each(|(b, (offsets, mut parts))| {
            let mut slot = block_starts[b];
            for (k, offset) in offsets.iter_mut().enumerate() {
                *offset = slot;
                for part in parts.iter_mut() {
                    let count = part[k] as usize;
                    part[k] = slot as u32;
                    slot += per_item * count;
                }
                slot += spare;
            }
        });
    offsets
}

/// `data` viewed as atomics, so that the chunks of a parallel scatter can
/// write their distinct slots without locks (relaxed stores compile to
/// plain stores; the join that ends the scatter orders them before reads).
pub(crate) fn atomic_view(data: &mut [u32]) -> &[std::sync::atomic::AtomicU32] {
    // SAFETY: AtomicU32 has the same size, alignment and bit validity as
    // u32, and `data` stays exclusively borrowed while the view lives.
    unsafe { &*(data as *mut [u32] as *const [std::sync::atomic::AtomicU32]) }
}

/// Sorts `out[start..]` and removes its repeated values (what comes before
/// `start` is left alone).
pub(crate) fn sort_dedup_tail(out: &mut Vec<u32>, start: usize) {
    out[start..].sort_unstable();
    let mut kept = start;
    for r in start..out.len() {
        if kept == start || out[r] != out[kept - 1] {
            out[kept] = out[r];
            kept += 1;
        }
    }
    out.truncate(kept);
}

/// Disjoint sets over `0..n` (union-find with path halving), the one
/// used for components, fans around a vertex and manifoldness checks.
///
/// A union keeps the smaller root, so every set's root is its smallest
/// member: labels read off with [`UnionFind::find`] do not depend on the
/// order of the unions.
#[derive(Debug, Clone)]
pub struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    /// `n` singleton sets.
    pub fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
        }
    }

    /// Makes it `n` singleton sets again, keeping the allocation.
    pub fn reset(&mut self, n: usize) {
        self.parent.clear();
        self.parent.extend(0..n as u32);
    }

    /// The root (smallest member) of `x`'s set.
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }

    /// Joins the sets of `a` and `b`; true when they were different.
    pub fn union(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        self.parent[hi as usize] = lo;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_built_in_parallel_chunks_equal_the_sequential_rows() {
        // 3,000 rows span three chunks; row i holds i % 7 values, some
        // repeated and unsorted, then sorted and deduplicated in place.
        let row =
            |i: usize| -> Vec<u32> { (0..i % 7).map(|k| ((i * 31 + k * 17) % 5) as u32).collect() };
        let g = Csr::from_rows_par(
            3000,
            || (),
            |_, i, out| {
                let start = out.len();
                out.extend(row(i));
                sort_dedup_tail(out, start);
            },
        );
        assert_eq!(g.node_count(), 3000);
        for i in 0..3000 {
            let mut want = row(i);
            want.sort_unstable();
            want.dedup();
            assert_eq!(g.row(i), &want[..], "row {i}");
        }
        let mut v = vec![4, 3, 9, 9, 1, 3];
        sort_dedup_tail(&mut v, 2);
        assert_eq!(v, [4, 3, 1, 3, 9]);
    }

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

    #[test]
    fn group_indices_lists_items_in_order_across_chunks() {
        // Enough items for several parallel chunks.
        let n = 1000;
        let sources: Vec<u32> = (0..200_000u64)
            .map(|k| ((k * 7919 + 3) % n) as u32)
            .collect();
        let g = Csr::group_indices(n as usize, &sources);
        assert_eq!(g.nnz(), sources.len());
        for v in 0..n as usize {
            let expected: Vec<u32> = (0..sources.len() as u32)
                .filter(|&k| sources[k as usize] as usize == v)
                .collect();
            assert_eq!(g.row(v), &expected[..], "row {v}");
        }
    }
}
