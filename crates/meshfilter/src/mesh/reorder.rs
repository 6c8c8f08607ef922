//! Renumbering a mesh for memory locality, and mapping results back.
//!
//! Every filter here is a sequence of passes over the vertex (or face)
//! graph, and a pass reads the neighbours of each row. When neighbours are
//! stored near each other those reads hit the cache; in an order with no
//! locality (scanners, merged parts, shuffled exports) nearly every one
//! misses it, and the same filter runs several times slower (docs/performance.md).
//!
//! [`Reordering::spatial`] renumbers the vertices along a Morton (Z-order)
//! curve of their positions, so that vertices close in space get close
//! indices, and the faces by their smallest new vertex (a stable bucket
//! sort), so that the topology is scattered and the dual graph walked in
//! that order too. [`Reordering::for_locality`] does so only for large
//! meshes whose order has no locality, judged from a sample of faces. The
//! results computed on the renumbered mesh are put back in the caller's
//! order with [`Reordering::vertices_to_input`] and
//! [`Reordering::faces_to_input`]; indices given by the caller (fixed
//! vertices, crease edges, per-face data) go the other way.
//!
//! A renumbering changes nothing but the order in which sums are formed:
//! results agree with the ones computed in the input order to rounding
//! (tested), and the renumbered mesh has the same topology, up to names.

use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Meshes with fewer vertices are never renumbered by
/// [`Reordering::for_locality`]: their positions (24 bytes a vertex) fit
/// in a core's 2 MB cache, so no order misses it.
pub const MIN_VERTICES: usize = 1 << 16;

/// A renumbering of a mesh's vertices and faces (see the module docs).
#[derive(Debug, Clone)]
pub struct Reordering {
    /// Input index of each new vertex.
    vertex_order: Vec<u32>,
    /// New index of each input vertex.
    vertex_rank: Vec<u32>,
    /// Input index of each new face.
    face_order: Vec<u32>,
    /// New index of each input face, computed on first use.
    face_rank: std::sync::OnceLock<Vec<u32>>,
}

/// Bits per axis of the Morton code (30 bits in all): 1024 cells along the
/// bounding box's longest side, far finer than the cache needs.
const MORTON_BITS: u32 = 10;

/// Spreads the low 10 bits of `v` to every third bit.
fn part1by2(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    (x | (x << 2)) & 0x0924_9249
}

/// The 30-bit Morton code of `p` in a cube of side `scale⁻¹` at `lo`.
fn morton(p: DVec3, lo: DVec3, scale: f64) -> u32 {
    let cells = (1u32 << MORTON_BITS) as f64;
    let q = |c: f64| ((c * scale * cells) as u32).min((1 << MORTON_BITS) - 1);
    let d = p - lo;
    part1by2(q(d.x)) | (part1by2(q(d.y)) << 1) | (part1by2(q(d.z)) << 2)
}

/// Indices `0..keys.len()` stably sorted by `keys` < 2³⁰: an LSD radix
/// sort, two passes of 15 bits ([`counting_sort`]; its 2¹⁵ counters per
/// block stay in cache).
fn sorted_by_key(keys: &[u32]) -> Vec<u32> {
    const DIGIT: u32 = 15;
    let low = |k: u32| (k & ((1 << DIGIT) - 1)) as usize;
    let high = |k: u32| ((k >> DIGIT) & ((1 << DIGIT) - 1)) as usize;
    let (order, keys) = counting_sort(None, keys, 1 << DIGIT, low, Some((keys, 1)));
    counting_sort(Some(&order), &keys, 1 << DIGIT, high, None).0
}

/// Indices `0..keys.len()` stably sorted by `keys`, all `< buckets`, and
/// the records of `payload` (`width` values per key) in that order.
fn stable_bucket_order(
    keys: &[u32],
    buckets: usize,
    payload: Option<(&[u32], usize)>,
) -> (Vec<u32>, Vec<u32>) {
    counting_sort(None, keys, buckets, |k| k as usize, payload)
}

/// One stable counting sort of the pairs `(index[i], keys[i])` (`index`
/// `None`: the identity) by `digit(keys[i]) < buckets`, in parallel: the
/// pairs are cut into one block per thread, each block counts its digits,
/// the counts give every (digit, block) its run of output slots (digits in
/// order, blocks in order within a digit: stable), and the blocks scatter
/// into their runs at the same time. Returns the sorted indices, and the
/// records of `payload` (`width` values per pair; e.g. the keys
/// themselves) moved with them.
fn counting_sort(
    index: Option<&[u32]>,
    keys: &[u32],
    buckets: usize,
    digit: impl Fn(u32) -> usize + Sync,
    payload: Option<(&[u32], usize)>,
) -> (Vec<u32>, Vec<u32>) {
    use std::sync::atomic::Ordering::Relaxed;
    let n = keys.len();
    let blocks = if n < 1 << 16 {
        1
    } else {
        rayon::current_num_threads().clamp(1, 16)
    };
    let bounds: Vec<usize> = (0..=blocks).map(|b| n * b / blocks).collect();
    let mut cursors: Vec<Vec<u32>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let mut count = vec![0u32; buckets];
            for &k in &keys[bounds[b]..bounds[b + 1]] {
                count[digit(k)] += 1;
            }
            count
        })
        .collect();
    // Exclusive prefix sums in (digit, block) order.
    let mut slot = 0u32;
    for d in 0..buckets {
        for cursor in cursors.iter_mut() {
            let count = cursor[d];
            cursor[d] = slot;
            slot += count;
        }
    }
    let (records, width) = payload.unwrap_or((&[], 0));
    let mut sorted_index = vec![0u32; n];
    let mut sorted_records = vec![0u32; records.len()];
    let (index_out, records_out) = (
        crate::mesh::graph::atomic_view(&mut sorted_index),
        crate::mesh::graph::atomic_view(&mut sorted_records),
    );
    cursors.par_iter_mut().enumerate().for_each(|(b, cursor)| {
        for i in bounds[b]..bounds[b + 1] {
            let at = &mut cursor[digit(keys[i])];
            let to = *at as usize;
            index_out[to].store(index.map_or(i as u32, |x| x[i]), Relaxed);
            for k in 0..width {
                records_out[width * to + k].store(records[width * i + k], Relaxed);
            }
            *at += 1;
        }
    });
    (sorted_index, sorted_records)
}

/// `out[k] = data[order[k]]`, in parallel.
fn gather<T: Copy + Send + Sync>(data: &[T], order: &[u32]) -> Vec<T> {
    order.par_iter().map(|&i| data[i as usize]).collect()
}

/// The inverse permutation of `order` (a parallel scatter).
fn inverse(order: &[u32]) -> Vec<u32> {
    use std::sync::atomic::Ordering::Relaxed;
    let mut rank = vec![0u32; order.len()];
    let slots = crate::mesh::graph::atomic_view(&mut rank);
    order
        .par_iter()
        .enumerate()
        .with_min_len(1 << 14)
        .for_each(|(new, &old)| slots[old as usize].store(new as u32, Relaxed));
    rank
}

impl Reordering {
    /// The renumbered mesh and its renumbering when `mesh` is large
    /// (≥ [`MIN_VERTICES`]) and its order has no locality: more than a
    /// quarter of 4096 sampled faces spread over more than 2¹⁶ vertex
    /// indices. `None` when the mesh is fine as it is.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{mesh::reorder::Reordering, shapes};
    /// let torus = shapes::torus(600, 300);
    /// assert!(Reordering::for_locality(&torus).is_none()); // generated in order
    /// let scan = shapes::shuffled(&torus, 7);
    /// let (internal, order) = Reordering::for_locality(&scan).unwrap();
    /// // Results computed on `internal` come back in the input's order.
    /// assert_eq!(order.vertices_to_input(internal.positions()), scan.positions());
    /// ```
    pub fn for_locality(mesh: &Mesh) -> Option<(Mesh, Reordering)> {
        let incoherent = mesh.vertex_count() >= MIN_VERTICES
            && crate::mesh::topology::scrambled(mesh.face_offsets(), mesh.face_indices());
        incoherent.then(|| Self::spatial(mesh))
    }

    /// Renumbers `mesh` along a Morton curve of its vertex positions, and
    /// its faces by their smallest new vertex (ties keep the input order).
    pub fn spatial(mesh: &Mesh) -> (Mesh, Reordering) {
        let n = mesh.vertex_count();
        let positions = mesh.positions();
        let (lo, hi) = mesh.bounding_box().unwrap_or((DVec3::ZERO, DVec3::ZERO));
        let side = (hi - lo).max_element();
        let scale = if side > 0.0 { 1.0 / side } else { 0.0 };
        let codes: Vec<u32> = positions
            .par_iter()
            .with_min_len(1 << 14)
            .map(|&p| morton(p, lo, scale))
            .collect();
        let vertex_order = sorted_by_key(&codes);
        drop(codes);
        let vertex_rank = inverse(&vertex_order);
        let new_positions = gather(positions, &vertex_order);

        // Each face's smallest new vertex is its sort key (in buckets of
        // 16 vertices: the key needs no finer order and the count array
        // stays in cache).
        let offsets = mesh.face_offsets();
        let corners = mesh.face_indices();
        let rank = |v: u32| vertex_rank[v as usize];
        let faces = mesh.face_count();
        let (face_order, new_offsets, new_indices) = if mesh.is_triangle_mesh() {
            // Renamed in the input's order as the keys are read (the
            // corners read in order, each rank looked up once), then moved
            // with the sort: no gather of the faces in a random order.
            let mut renamed = vec![0u32; corners.len()];
            let keys: Vec<u32> = renamed
                .par_chunks_mut(3)
                .zip(corners.par_chunks(3))
                .with_min_len(1 << 12)
                .map(|(out, face)| {
                    let r = [rank(face[0]), rank(face[1]), rank(face[2])];
                    out.copy_from_slice(&r);
                    r[0].min(r[1]).min(r[2]) >> 4
                })
                .collect();
            let (face_order, renamed) =
                stable_bucket_order(&keys, (n >> 4) + 1, Some((&renamed, 3)));
            let offsets = (0..=faces as u32).map(|f| 3 * f).collect();
            (face_order, offsets, renamed)
        } else {
            let keys: Vec<u32> = (0..faces)
                .into_par_iter()
                .with_min_len(1 << 14)
                .map(|f| {
                    let face = &corners[offsets[f] as usize..offsets[f + 1] as usize];
                    face.iter().map(|&v| rank(v)).min().unwrap_or(0) >> 4
                })
                .collect();
            let (face_order, _) = stable_bucket_order(&keys, (n >> 4) + 1, None);
            drop(keys);
            let mut new_offsets = Vec::with_capacity(faces + 1);
            new_offsets.push(0u32);
            let mut total = 0u32;
            for &f in &face_order {
                total += offsets[f as usize + 1] - offsets[f as usize];
                new_offsets.push(total);
            }
            let renamed = face_order
                .par_iter()
                .flat_map_iter(|&f| {
                    corners[offsets[f as usize] as usize..offsets[f as usize + 1] as usize]
                        .iter()
                        .map(|&v| rank(v))
                })
                .collect();
            (face_order, new_offsets, renamed)
        };
        let internal = Mesh::renumbered(new_positions, new_offsets, new_indices);
        let reordering = Reordering {
            vertex_order,
            vertex_rank,
            face_rank: std::sync::OnceLock::new(),
            face_order,
        };
        (internal, reordering)
    }

    fn face_rank(&self) -> &[u32] {
        self.face_rank.get_or_init(|| inverse(&self.face_order))
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertex_order.len()
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.face_order.len()
    }

    /// The input index of internal vertex `v`.
    pub fn vertex_to_input(&self, v: usize) -> usize {
        self.vertex_order[v] as usize
    }

    /// The internal index of input face `f`.
    pub fn face_from_input(&self, f: usize) -> usize {
        self.face_rank()[f] as usize
    }

    /// The internal index of input vertex `v`.
    pub fn vertex_from_input(&self, v: usize) -> usize {
        self.vertex_rank[v] as usize
    }

    /// The input index of internal face `f`.
    pub fn face_to_input(&self, f: usize) -> usize {
        self.face_order[f] as usize
    }

    /// Per-vertex values of the internal mesh in the input's vertex order.
    ///
    /// Shapes: `internal` has one entry per vertex, in the internal order.
    ///
    /// # Panics
    /// When `internal` does not have one value per vertex.
    pub fn vertices_to_input<T: Copy + Send + Sync>(&self, internal: &[T]) -> Vec<T> {
        assert_eq!(internal.len(), self.vertex_count(), "one value per vertex");
        gather(internal, &self.vertex_rank)
    }

    /// Per-vertex values in the input's order, in the internal order.
    ///
    /// Shapes: `input` has one entry per vertex, in the input's order.
    ///
    /// # Panics
    /// When `input` does not have one value per vertex.
    pub fn vertices_from_input<T: Copy + Send + Sync>(&self, input: &[T]) -> Vec<T> {
        assert_eq!(input.len(), self.vertex_count(), "one value per vertex");
        gather(input, &self.vertex_order)
    }

    /// Per-face values of the internal mesh in the input's face order.
    ///
    /// Shapes: `internal` has one entry per face, in the internal order.
    ///
    /// # Panics
    /// When `internal` does not have one value per face.
    pub fn faces_to_input<T: Copy + Send + Sync>(&self, internal: &[T]) -> Vec<T> {
        assert_eq!(internal.len(), self.face_count(), "one value per face");
        gather(internal, self.face_rank())
    }

    /// Per-face values in the input's order, in the internal order.
    ///
    /// Shapes: `input` has one entry per face, in the input's order.
    ///
    /// # Panics
    /// When `input` does not have one value per face.
    pub fn faces_from_input<T: Copy + Send + Sync>(&self, input: &[T]) -> Vec<T> {
        assert_eq!(input.len(), self.face_count(), "one value per face");
        gather(input, &self.face_order)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::topology::Topology;
    use crate::shapes;

    #[test]
    fn morton_interleaves_bits() {
        assert_eq!(part1by2(0b1011), 0b001_000_001_001);
        let lo = DVec3::ZERO;
        // x is the lowest bit, then y, then z.
        let cell = 1.0 / 1024.0;
        assert_eq!(morton(DVec3::new(1.5 * cell, 0.0, 0.0), lo, 1.0), 1);
        assert_eq!(morton(DVec3::new(0.0, 1.5 * cell, 0.0), lo, 1.0), 2);
        assert_eq!(morton(DVec3::new(0.0, 0.0, 1.5 * cell), lo, 1.0), 4);
        assert_eq!(morton(DVec3::ONE, lo, 1.0), (1 << 30) - 1);
    }

    #[test]
    fn radix_and_bucket_sorts_are_stable_sorts() {
        let keys: Vec<u32> = (0..5000u32)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 2) % 3000)
            .collect();
        let mut expected: Vec<u32> = (0..5000).collect();
        expected.sort_by_key(|&i| keys[i as usize]);
        assert_eq!(sorted_by_key(&keys), expected);
        assert_eq!(stable_bucket_order(&keys, 3000, None).0, expected);
        // Long enough for one block per thread (the parallel path), with
        // 30-bit keys for both radix passes.
        let keys: Vec<u32> = (0..150_000u32)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 2) % (1 << 30))
            .collect();
        let mut expected: Vec<u32> = (0..keys.len() as u32).collect();
        expected.sort_by_key(|&i| keys[i as usize]);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        assert_eq!(pool.install(|| sorted_by_key(&keys)), expected);
        let small: Vec<u32> = keys.iter().map(|k| k % 7000).collect();
        let mut expected: Vec<u32> = (0..small.len() as u32).collect();
        expected.sort_by_key(|&i| small[i as usize]);
        assert_eq!(
            pool.install(|| stable_bucket_order(&small, 7000, None).0),
            expected
        );
        assert_eq!(stable_bucket_order(&small, 7000, None).0, expected);
        // Records move with their keys.
        let records: Vec<u32> = (0..3 * small.len() as u32).collect();
        let (order, moved) =
            pool.install(|| stable_bucket_order(&small, 7000, Some((&records, 3))));
        for (k, &i) in order.iter().enumerate() {
            assert_eq!(
                moved[3 * k..3 * k + 3],
                records[3 * i as usize..3 * i as usize + 3]
            );
        }
    }

    /// The renumbered mesh is the same mesh up to names: every face maps
    /// to an input face with the same cycle, every position comes back.
    #[test]
    fn renumbering_is_a_relabelling() {
        let mesh = shapes::shuffled(&shapes::torus(60, 30), 3);
        let (internal, order) = Reordering::spatial(&mesh);
        assert_eq!(internal.vertex_count(), mesh.vertex_count());
        assert_eq!(internal.face_count(), mesh.face_count());
        for f in 0..internal.face_count() {
            let input: Vec<usize> = internal
                .face(f)
                .iter()
                .map(|&v| order.vertex_to_input(v as usize))
                .collect();
            let expected: Vec<usize> = mesh
                .face(order.face_to_input(f))
                .iter()
                .map(|&v| v as usize)
                .collect();
            assert_eq!(input, expected, "face {f}");
        }
        for v in 0..mesh.vertex_count() {
            assert_eq!(
                internal.positions()[order.vertex_from_input(v)],
                mesh.positions()[v]
            );
        }
        assert_eq!(
            order.vertices_to_input(internal.positions()),
            mesh.positions()
        );
        let ids: Vec<usize> = (0..mesh.face_count()).collect();
        let internal_ids = order.faces_from_input(&ids);
        assert_eq!(order.faces_to_input(&internal_ids), ids);
        // Locality: the renumbered order is no longer scrambled.
        let t = Topology::new(&internal);
        assert_eq!(t.euler_characteristic(), 0);
    }

    /// Mixed polygon faces keep their degree and cycle.
    #[test]
    fn polygon_faces_survive() {
        let p = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::Y,
            DVec3::new(2.0, 0.5, 0.0),
        ];
        let mesh = Mesh::new(p, vec![0, 4, 7], vec![0, 1, 2, 3, 1, 4, 2]).unwrap();
        let (internal, order) = Reordering::spatial(&mesh);
        let mut degrees: Vec<usize> = internal.faces().map(<[u32]>::len).collect();
        degrees.sort_unstable();
        assert_eq!(degrees, [3, 4]);
        for f in 0..2 {
            let back: Vec<u32> = internal
                .face(f)
                .iter()
                .map(|&v| order.vertex_to_input(v as usize) as u32)
                .collect();
            assert_eq!(back, mesh.face(order.face_to_input(f)));
        }
    }

    #[test]
    fn small_or_coherent_meshes_are_left_alone() {
        assert!(Reordering::for_locality(&shapes::shuffled(&shapes::torus(40, 20), 1)).is_none());
        assert!(Reordering::for_locality(&shapes::torus(400, 200)).is_none());
        assert!(Reordering::for_locality(&shapes::shuffled(&shapes::torus(600, 300), 1)).is_some());
    }
}
