//! The vertex graph of a [`super::Topology`]: every vertex's star (sorted,
//! unique neighbours), boundary flags and far-entry count, built by one of
//! two parallel scatters of the face corners that share their compaction.

use super::{BLOCK, LOCALITY_SPAN};
use crate::mesh::graph::{atomic_view, counts_to_cursors, counts_to_cursors_with_spare, Csr};
use rayon::prelude::*;

/// Stars (sorted, unique neighbours), boundary flags and the number of far
/// star entries of every vertex.
///
/// Meshes whose edges are manifold and consistently oriented (every
/// directed face edge unique; the usual case) take
/// [`stars_from_next_vertices`], which scatters one entry per corner;
/// [`stars_from_face_neighbours`] handles any mesh with two. Both give the
/// same result (tested), and the first gives up (`None`) as soon as it
/// meets a configuration it does not handle.
pub(super) fn build_stars(
    n: usize,
    face_offsets: &[u32],
    corners: &[u32],
) -> (Csr, Vec<bool>, usize) {
    // Guaranteed by `Mesh::new`: entry indices fit in u32.
    debug_assert!(corners.len() <= crate::mesh::MAX_CORNERS);
    let chunks = CornerChunks::new(n, face_offsets, corners);
    if scrambled(face_offsets, corners) {
        return stars_from_face_neighbours(&chunks);
    }
    stars_from_next_vertices(&chunks).unwrap_or_else(|| stars_from_face_neighbours(&chunks))
}

/// True when a sample of faces says the vertex order has no locality:
/// more than a quarter of 4096 faces spread over more than 2¹⁶ indices.
/// The reverse check of [`stars_from_next_vertices`] reads the row of
/// every neighbour; in such an order each read misses the cache and that
/// path is slower than the general one (1.6× on a shuffled 10⁶-vertex
/// torus), which reads rows only in order.
pub(crate) fn scrambled(face_offsets: &[u32], corners: &[u32]) -> bool {
    const SAMPLES: usize = 4096;
    const SPAN: u32 = 1 << 16;
    let faces = face_offsets.len() - 1;
    let step = faces.div_ceil(SAMPLES).max(1);
    let (mut sampled, mut far) = (0usize, 0usize);
    for f in (0..faces).step_by(step) {
        let face = &corners[face_offsets[f] as usize..face_offsets[f + 1] as usize];
        let (lo, hi) = face
            .iter()
            .fold((u32::MAX, 0), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        sampled += 1;
        far += usize::from(hi.saturating_sub(lo) > SPAN);
    }
    4 * far > sampled
}

/// The faces split into one chunk per thread with about equal corner
/// counts: the input of a parallel counting sort of the corners by vertex.
pub(super) struct CornerChunks<'a> {
    n: usize,
    face_offsets: &'a [u32],
    corners: &'a [u32],
    bounds: Vec<usize>,
}

impl<'a> CornerChunks<'a> {
    pub(super) fn new(n: usize, face_offsets: &'a [u32], corners: &'a [u32]) -> Self {
        let faces = face_offsets.len() - 1;
        let chunks = if corners.len() < 1 << 16 {
            1
        } else {
            rayon::current_num_threads().clamp(1, 16)
        };
        let bounds = (0..=chunks)
            .map(|c| {
                let target = corners.len() * c / chunks;
                face_offsets
                    .partition_point(|&o| (o as usize) < target)
                    .min(faces)
            })
            .collect();
        Self {
            n,
            face_offsets,
            corners,
            bounds,
        }
    }

    /// Corners per vertex in each chunk.
    fn counts(&self) -> Vec<Vec<u32>> {
        (0..self.bounds.len() - 1)
            .into_par_iter()
            .map(|c| {
                let mut count = vec![0u32; self.n];
                let lo = self.face_offsets[self.bounds[c]] as usize;
                let hi = self.face_offsets[self.bounds[c + 1]] as usize;
                for &v in &self.corners[lo..hi] {
                    count[v as usize] += 1;
                }
                count
            })
            .collect()
    }

    /// Calls `visit(v, next, prev)` for every corner of chunk `c` in face
    /// order: `v` the corner's vertex, `next` and `prev` its neighbours in
    /// the face.
    #[inline]
    fn for_each_corner(&self, c: usize, mut visit: impl FnMut(u32, u32, u32)) {
        for f in self.bounds[c]..self.bounds[c + 1] {
            let face =
                &self.corners[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize];
            let m = face.len();
            for (k, &v) in face.iter().enumerate() {
                let next = face[if k + 1 == m { 0 } else { k + 1 }];
                let prev = face[if k == 0 { m - 1 } else { k - 1 }];
                visit(v, next, prev);
            }
        }
    }

    /// Scatters `per_corner` values of every corner into its vertex's row
    /// of `entries` (rows laid out by `cursors`), in parallel by chunk.
    fn scatter<const K: usize>(
        &self,
        cursors: &mut [Vec<u32>],
        entries: &mut [u32],
        values: impl Fn(u32, u32) -> [u32; K] + Sync,
    ) {
        use std::sync::atomic::Ordering::Relaxed;
        let slots = atomic_view(entries);
        cursors.par_iter_mut().enumerate().for_each(|(c, cursor)| {
            self.for_each_corner(c, |v, next, prev| {
                let slot = &mut cursor[v as usize];
                for (k, value) in values(next, prev).into_iter().enumerate() {
                    slots[*slot as usize + k].store(value, Relaxed);
                }
                *slot += K as u32;
            });
        });
    }
}

/// The longest row [`stars_from_next_vertices`] scans for a reverse edge;
/// a vertex with more corners sends the mesh to
/// [`stars_from_face_neighbours`], so that the build stays linear in the
/// corners whatever the valences.
const MAX_SCANNED_ROW: usize = 256;

/// Marks an unused spare slot of [`stars_from_next_vertices`].
pub(super) const NO_VERTEX: u32 = u32::MAX;

/// Stars of a mesh whose every directed face edge `u → j` is unique:
/// `u`'s star is then its corners' next vertices, plus, across a boundary
/// edge `j → u` without a reverse, the vertex `j`. Rows get one entry per
/// corner and one spare slot (about 7 per vertex instead of 12): every
/// entry is checked for its reverse, and a missing one goes into the spare
/// slot of its end. `None` (the caller takes the general path) when a
/// vertex needs two spare slots (boundary loops touching at a vertex), a
/// row has a repeated entry (a singular or inconsistently oriented edge)
/// or a vertex has more than [`MAX_SCANNED_ROW`] corners.
pub(super) fn stars_from_next_vertices(chunks: &CornerChunks) -> Option<(Csr, Vec<bool>, usize)> {
    use std::sync::atomic::Ordering::Relaxed;
    let n = chunks.n;
    let mut cursors = chunks.counts();
    let mut row_offsets = counts_to_cursors_with_spare(&mut cursors, n, 1, 1);
    let mut entries = vec![0u32; row_offsets[n]];
    split_blocks(&mut entries, &row_offsets)
        .into_par_iter()
        .enumerate()
        .for_each(|(b, rows)| {
            let base = row_offsets[b * BLOCK];
            for v in b * BLOCK..((b + 1) * BLOCK).min(n) {
                rows[row_offsets[v + 1] - base - 1] = NO_VERTEX;
            }
        });
    chunks.scatter(&mut cursors, &mut entries, |next, _| [next]);

    // Every edge u → j needs j → u; a missing one makes u a boundary
    // vertex and goes into j's spare slot. (Repeated edges are found when
    // the rows are sorted: checking here costs a fifth of the build.)
    let mut leaves_boundary = vec![false; n];
    let complete = {
        let slots = atomic_view(&mut entries);
        let own = |v: usize| row_offsets[v]..row_offsets[v + 1] - 1;
        leaves_boundary
            .par_chunks_mut(BLOCK)
            .enumerate()
            .all(|(b, flags)| {
                for (k, u) in (b * BLOCK..((b + 1) * BLOCK).min(n)).enumerate() {
                    for s in own(u) {
                        let j = slots[s].load(Relaxed) as usize;
                        // The scan of j's row is quadratic in the valence
                        // (a fan's hub, faces repeated thousands of
                        // times): such meshes take the general path,
                        // which sorts each row once.
                        if own(j).len() > MAX_SCANNED_ROW {
                            return false;
                        }
                        // Branch-free: where u sits in j's row varies from
                        // row to row in real meshes.
                        let back = own(j).fold(false, |found, t| {
                            found | (slots[t].load(Relaxed) == u as u32)
                        });
                        if !back {
                            flags[k] = true;
                            let spare = &slots[row_offsets[j + 1] - 1];
                            if spare
                                .compare_exchange(NO_VERTEX, u as u32, Relaxed, Relaxed)
                                .is_err()
                            {
                                return false;
                            }
                        }
                    }
                }
                true
            })
    };
    if !complete {
        return None;
    }

    // Sort every row (its entries and a used spare), refuse repeats, and
    // compact each block's stars to the start of the block's slice.
    let blocks = n.div_ceil(BLOCK);
    let block_starts: Vec<usize> = (0..blocks).map(|b| row_offsets[b * BLOCK]).collect();
    // A vertex is on the boundary when an edge leaves it or enters it
    // without a reverse: `leaves_boundary` becomes the boundary flags.
    let mut boundary = leaves_boundary;
    let degree = &mut cursors[0];
    let block_len: Option<Vec<(usize, usize)>> = split_blocks(&mut entries, &row_offsets)
        .into_par_iter()
        .zip(degree.par_chunks_mut(BLOCK))
        .zip(boundary.par_chunks_mut(BLOCK))
        .enumerate()
        .map(|(b, ((rows, degree), boundary))| {
            let base = row_offsets[b * BLOCK];
            let (mut out, mut far) = (0, 0);
            for (k, v) in (b * BLOCK..((b + 1) * BLOCK).min(n)).enumerate() {
                let (lo, mut hi) = (row_offsets[v] - base, row_offsets[v + 1] - base);
                let entered = rows[hi - 1] != NO_VERTEX;
                if !entered {
                    hi -= 1;
                }
                boundary[k] |= entered;
                rows[lo..hi].sort_unstable();
                if rows[lo..hi].windows(2).any(|w| w[0] == w[1]) {
                    return None;
                }
                for i in lo..hi {
                    let value = rows[i];
                    far += usize::from((value as usize).abs_diff(v) >= LOCALITY_SPAN);
                    // out <= i: the write never overtakes the read.
                    rows[out] = value;
                    out += 1;
                }
                degree[k] = (hi - lo) as u32;
            }
            Some((out, far))
        })
        .collect();
    let (stars, far_entries) = compacted(
        entries,
        &mut row_offsets,
        degree,
        &block_starts,
        &block_len?,
    );
    Some((stars, boundary, far_entries))
}

/// Stars of any mesh: one counting-sort scatter writes, for every corner,
/// the two face neighbours of its vertex (the next and the previous vertex
/// of the face) into that vertex's row; each row is then sorted and
/// deduplicated on its own. A neighbour seen once lies across a boundary
/// edge (one incident face), and the unique values form the star. Chunks
/// scatter in parallel into disjoint slots; rows are sorted afterwards, so
/// the result does not depend on the chunking.
///
/// Fresh memory is expensive (every new page is a kernel fault), so the
/// stars are compacted inside the scatter array and the scatter offsets
/// become the star offsets.
pub(super) fn stars_from_face_neighbours(chunks: &CornerChunks) -> (Csr, Vec<bool>, usize) {
    let n = chunks.n;
    let mut cursors = chunks.counts();
    // Row v holds two entries per corner of v.
    let mut row_offsets = counts_to_cursors(&mut cursors, n, 2);
    let blocks = n.div_ceil(BLOCK);
    let block_starts: Vec<usize> = (0..blocks).map(|b| row_offsets[b * BLOCK]).collect();
    let mut entries = vec![0u32; row_offsets[n]];
    chunks.scatter(&mut cursors, &mut entries, |next, prev| [next, prev]);

    // Sort and deduplicate every row, compacting each block's stars to the
    // start of the block's slice; the first cursor array is reused for the
    // degrees.
    let mut boundary = vec![false; n];
    let degree = &mut cursors[0];
    let block_len: Vec<(usize, usize)> = split_blocks(&mut entries, &row_offsets)
        .into_par_iter()
        .zip(degree.par_chunks_mut(BLOCK))
        .zip(boundary.par_chunks_mut(BLOCK))
        .enumerate()
        .map(|(b, ((rows, degree), boundary))| {
            let base = row_offsets[b * BLOCK];
            let (mut out, mut far) = (0, 0);
            for (k, v) in (b * BLOCK..((b + 1) * BLOCK).min(n)).enumerate() {
                let (lo, hi) = (row_offsets[v] - base, row_offsets[v + 1] - base);
                rows[lo..hi].sort_unstable();
                let first = out;
                let mut i = lo;
                while i < hi {
                    let value = rows[i];
                    let mut j = i + 1;
                    while j < hi && rows[j] == value {
                        j += 1;
                    }
                    boundary[k] |= j - i == 1;
                    far += usize::from((value as usize).abs_diff(v) >= LOCALITY_SPAN);
                    // out <= i: the write never overtakes the read.
                    rows[out] = value;
                    out += 1;
                    i = j;
                }
                degree[k] = (out - first) as u32;
            }
            (out, far)
        })
        .collect();
    let (stars, far_entries) =
        compacted(entries, &mut row_offsets, degree, &block_starts, &block_len);
    (stars, boundary, far_entries)
}

/// The compaction both builders end with: the stars from rows compacted
/// block by block, and the total far-entry count. Block `b`'s
/// `blocks_done[b] = (length, far entries)` star entries start at
/// `block_starts[b]`. Star offsets overwrite the row offsets; blocks then
/// move left into place, in order, so a move never overwrites data still
/// to be moved.
pub(super) fn compacted(
    mut entries: Vec<u32>,
    row_offsets: &mut Vec<usize>,
    degree: &[u32],
    block_starts: &[usize],
    blocks_done: &[(usize, usize)],
) -> (Csr, usize) {
    let far_entries = blocks_done.iter().map(|&(_, far)| far).sum();
    let block_len: Vec<usize> = blocks_done.iter().map(|&(len, _)| len).collect();
    let n = row_offsets.len() - 1;
    let blocks = block_starts.len();
    let dest_starts = prefix_sum(block_len.iter().copied());
    row_offsets[..n]
        .par_chunks_mut(BLOCK)
        .zip(degree.par_chunks(BLOCK))
        .enumerate()
        .for_each(|(b, (offsets, degree))| {
            let mut total = dest_starts[b];
            for (offset, &d) in offsets.iter_mut().zip(degree) {
                *offset = total;
                total += d as usize;
            }
        });
    row_offsets[n] = dest_starts[blocks];
    for b in 0..blocks {
        let src = block_starts[b];
        entries.copy_within(src..src + block_len[b], dest_starts[b]);
    }
    entries.truncate(dest_starts[blocks]);
    entries.shrink_to_fit();
    (
        Csr::from_parts(std::mem::take(row_offsets), entries),
        far_entries,
    )
}

/// Face of every corner, in parallel: binary search the face of a chunk's
/// first corner, then walk.
pub(super) fn corner_faces_of(offsets: &[u32], corners: usize) -> Vec<u32> {
    let mut corner_faces = vec![0u32; corners];
    corner_faces
        .par_chunks_mut(4096)
        .enumerate()
        .for_each(|(chunk, out)| {
            let start = chunk * 4096;
            let mut f = offsets.partition_point(|&o| o as usize <= start) - 1;
            for (k, slot) in out.iter_mut().enumerate() {
                while offsets[f + 1] as usize <= start + k {
                    f += 1;
                }
                *slot = f as u32;
            }
        });
    corner_faces
}

/// `[0, a0, a0 + a1, …]`.
pub(super) fn prefix_sum(counts: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut out = Vec::with_capacity(counts.size_hint().0 + 1);
    out.push(0);
    let mut total = 0;
    for c in counts {
        total += c;
        out.push(total);
    }
    out
}

/// Splits `data` into the slices owned by consecutive blocks of [`BLOCK`]
/// nodes, where node `i` owns `data[offsets[i]..offsets[i + 1]]`.
pub(super) fn split_blocks<'a, T>(mut data: &'a mut [T], offsets: &[usize]) -> Vec<&'a mut [T]> {
    let nodes = offsets.len() - 1;
    let mut out = Vec::with_capacity(nodes.div_ceil(BLOCK));
    for b in 0..nodes.div_ceil(BLOCK) {
        let len = offsets[((b + 1) * BLOCK).min(nodes)] - offsets[b * BLOCK];
        let (head, tail) = std::mem::take(&mut data).split_at_mut(len);
        out.push(head);
        data = tail;
    }
    out
}
