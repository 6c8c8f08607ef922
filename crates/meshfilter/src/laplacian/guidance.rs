//! Guidance normals and geometric neighbourhoods of guided mesh normal
//! filtering (Zhang, Deng, Zhang, Bouaziz, Liu, "Guided Mesh Normal
//! Filtering", Pacific Graphics 2015, §4), for the sphere filter's
//! [`NormalWeights::Guided`](super::sphere::NormalWeights::Guided) mode.
//!
//! Every face `f` has a *patch* `P_f`: the face and the faces sharing a
//! vertex with it. A patch's consistency (smaller is flatter) is
//!
//! ```text
//! H(P) = D(P) · R(P),   D(P) = max_{a,b ∈ P} ‖n_a − n_b‖,
//! R(P) = max_{e ∈ E_P} φ(e) / (ε + Σ_{e ∈ E_P} φ(e)),   φ(e) = ‖n_a − n_b‖
//! ```
//!
//! over the patch's inner edges `E_P` (edges between two of its faces),
//! ε = 10⁻⁹: D is large across a feature, R is small when the variation is
//! spread evenly (noise) and large when it sits on one sharp line. The
//! guidance normal `g_i` is the area-weighted mean normal of the most
//! consistent patch containing face i (the patches `P_j`, j ∈ P_i). It
//! comes from one side of a nearby edge only, so the range kernel
//! `exp(−‖g_i − g_j‖²/2σ_r²)` does not average across edges even where
//! noise makes the faces' own normals disagree.
//!
//! The filter's neighbourhood Ω_i (the reference code's "geometrical"
//! default) is every face whose centroid lies within a radius of c_i,
//! reached from i through faces sharing a vertex.

use crate::graph::Csr;
use glam::DVec3;
use rayon::prelude::*;

/// ε of R(P): keeps a patch without variation finite.
const EPSILON: f64 = 1e-9;

/// Patches up to this size gather their normals on the stack.
const LOCAL: usize = 64;

/// The patches of every face and what their consistency needs, both fixed
/// by the connectivity.
#[derive(Debug, Clone)]
pub(crate) struct Guidance {
    /// Per face: its patch, sorted (the face itself included).
    patches: Csr,
    /// Per patch: its inner edges as pairs of positions in the patch's
    /// row (`inner[inner_ptr[f]..inner_ptr[f + 1]]`).
    inner_ptr: Vec<usize>,
    inner: Vec<[u16; 2]>,
}

impl Guidance {
    /// `ring`: the faces sharing a vertex with each face (not the face
    /// itself); `dual`: the faces sharing an edge.
    pub(crate) fn new(ring: &Csr, dual: &Csr) -> Self {
        let n = ring.node_count();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        let mut targets = Vec::with_capacity(ring.nnz() + n);
        for i in 0..n {
            let start = targets.len();
            // The ring is sorted and never holds the face itself.
            targets.extend_from_slice(ring.row(i));
            targets.push(i as u32);
            targets[start..].sort_unstable();
            offsets.push(targets.len());
        }
        let patches = Csr::from_parts(offsets, targets);
        // Inner edges: a dual-graph pair (a, b), a < b, both in the patch.
        // A patch of more than 65,536 faces (a vertex of that valence)
        // keeps only the pairs its positions can name.
        let rows: Vec<Vec<[u16; 2]>> = (0..n)
            .into_par_iter()
            .with_min_len(1024)
            .map(|f| {
                let faces = patches.row(f);
                let mut pairs = Vec::new();
                for (ka, &a) in faces.iter().enumerate() {
                    for &b in dual.row(a as usize) {
                        if b > a {
                            if let Ok(kb) = faces.binary_search(&b) {
                                if let (Ok(ka), Ok(kb)) = (u16::try_from(ka), u16::try_from(kb)) {
                                    pairs.push([ka, kb]);
                                }
                            }
                        }
                    }
                }
                pairs
            })
            .collect();
        let mut inner_ptr = Vec::with_capacity(n + 1);
        inner_ptr.push(0);
        let mut inner = Vec::with_capacity(rows.iter().map(Vec::len).sum());
        for r in rows {
            inner.extend_from_slice(&r);
            inner_ptr.push(inner.len());
        }
        Self {
            patches,
            inner_ptr,
            inner,
        }
    }

    /// Area-weighted mean normal and consistency H of face f's patch.
    fn patch(&self, normals: &[DVec3], areas: &[f64], f: usize) -> (f64, DVec3) {
        let faces = self.patches.row(f);
        let mut stack = [DVec3::ZERO; LOCAL];
        let mut heap = Vec::new();
        let local: &mut [DVec3] = if faces.len() <= LOCAL {
            &mut stack[..faces.len()]
        } else {
            heap.resize(faces.len(), DVec3::ZERO);
            &mut heap
        };
        let mut mean = DVec3::ZERO;
        for (l, &a) in local.iter_mut().zip(faces) {
            *l = normals[a as usize];
            mean += areas[a as usize] * *l;
        }
        // max ‖n_a − n_b‖ over the pairs.
        let mut spread = 0.0f64;
        for (k, &na) in local.iter().enumerate() {
            for &nb in &local[k + 1..] {
                spread = spread.max((na - nb).length_squared());
            }
        }
        let (mut largest, mut total) = (0.0f64, 0.0);
        for &[a, b] in &self.inner[self.inner_ptr[f]..self.inner_ptr[f + 1]] {
            let jump = (local[a as usize] - local[b as usize]).length();
            largest = largest.max(jump);
            total += jump;
        }
        let consistency = spread.sqrt() * largest / (total + EPSILON);
        (consistency, mean.normalize_or_zero())
    }

    /// The guidance normal of every face from the current `normals` and
    /// the face `areas` (written into `out`; `scratch` holds the patches'
    /// results).
    pub(crate) fn compute(
        &self,
        normals: &[DVec3],
        areas: &[f64],
        scratch: &mut Vec<(f64, DVec3)>,
        out: &mut [DVec3],
    ) {
        let n = self.patches.node_count();
        scratch.resize(n, (0.0, DVec3::ZERO));
        scratch
            .par_iter_mut()
            .enumerate()
            .with_min_len(512)
            .for_each(|(f, s)| *s = self.patch(normals, areas, f));
        let patches = &*scratch;
        out.par_iter_mut()
            .enumerate()
            .with_min_len(2048)
            .for_each(|(i, g)| {
                // The first most consistent candidate, in index order.
                let mut best = (f64::INFINITY, normals[i]);
                for &j in self.patches.row(i) {
                    let candidate = patches[j as usize];
                    if candidate.0 < best.0 {
                        best = candidate;
                    }
                }
                *g = best.1;
            });
    }
}

/// Per face, the faces (not itself) whose centroids lie within `radius`
/// of its own, reached through `ring` (faces sharing a vertex) over faces
/// that are themselves within the radius: the reference code's
/// breadth-first search. Sorted rows.
pub(crate) fn radius_neighbourhoods(ring: &Csr, centroids: &[DVec3], radius: f64) -> Csr {
    let n = ring.node_count();
    let r2 = radius * radius;
    // Blocks of faces share one visit-stamp array (stamp = the face).
    let block = (n / 32).max(1024);
    let rows: Vec<Vec<u32>> = (0..n.div_ceil(block))
        .into_par_iter()
        .flat_map_iter(|b| {
            let mut seen = vec![u32::MAX; n];
            let mut queue = Vec::new();
            (b * block..((b + 1) * block).min(n)).map(move |i| {
                let stamp = i as u32;
                seen[i] = stamp;
                queue.clear();
                queue.push(i as u32);
                let mut head = 0;
                let mut out = Vec::new();
                while head < queue.len() {
                    let f = queue[head] as usize;
                    head += 1;
                    for &g in ring.row(f) {
                        let g = g as usize;
                        if seen[g] != stamp {
                            seen[g] = stamp;
                            if (centroids[g] - centroids[i]).length_squared() <= r2 {
                                queue.push(g as u32);
                                out.push(g as u32);
                            }
                        }
                    }
                }
                out.sort_unstable();
                out
            })
        })
        .collect();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0);
    let mut targets = Vec::with_capacity(rows.iter().map(Vec::len).sum());
    for r in rows {
        targets.extend_from_slice(&r);
        offsets.push(targets.len());
    }
    Csr::from_parts(offsets, targets)
}
