//! The vertex update of Sun, Rosin, Martin and Langbein, "Fast and
//! Effective Feature-Preserving Mesh Denoising" (TVCG 2007, eq. 8), the
//! one guided mesh normal filtering (Zhang et al. 2015) integrates its
//! normals with:
//!
//! ```text
//! x_i ← x_i + λ/|F_i| Σ_{f ∋ i} n_f (n_f · (c_f − x_i))      (λ = 1 in Sun et al.)
//! ```
//!
//! with `c_f` the centroid of face f at the current positions. On a
//! triangle, `c_f − x_i = ⅓ Σ_{k ∈ f} (x_k − x_i)`, so the step is
//! `λ/(3|F_i|) Σ_j C_ij (x_j − x_i)`: the anisotropic Laplacian's step
//! ([`super::AnisotropicLaplacian`], `c_i = 2|F_i|` on a triangle mesh,
//! interior or boundary vertex alike) with λ·⅔ — a test checks it. On
//! polygons the two differ: Sun et al.'s centroid also pulls a vertex
//! towards the face's non-adjacent corners.

use super::{par_fill, Smoother};
use crate::error::Result;
use crate::mesh::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::Mutex;

/// Sun et al.'s vertex update for a face-normal field.
///
/// With `N_i = Σ_{f ∋ i} n_f n_fᵀ` (fixed while the normals are), the
/// pull is `Σ_f n_f (n_f · c_f) − N_i x_i`: every face's `q_f = n_f (n_f ·
/// c_f)` (its corners gathered once, not once per corner), then every
/// vertex's `x_i + λ/|F_i| (Σ_f q_f − N_i x_i)`. Where the faces are
/// numbered along the vertices, a block of vertices computes the pulls of
/// its faces in a buffer of its own and sums them there, in one pass over
/// memory (`sun_step_1m`: 10.2 against 14.6 ms a step on the 10⁶-vertex
/// torus); otherwise all the pulls first, then all the vertices.
#[derive(Debug)]
pub struct SunUpdate<'a> {
    topology: &'a Topology,
    /// Per face: `n_f / √k` for a face of k corners, so that
    /// `q_f = n_f (n_f · Σ_corners x) / k` is `m (m · Σ x)`.
    scaled: Vec<DVec3>,
    fixed: Vec<bool>,
    /// Per vertex: the upper triangle of `N_i / |F_i|` (xx, xy, xz, yy,
    /// yz, zz) and `1/|F_i|` (0 for a vertex without faces).
    moments: Vec<[f64; 7]>,
    /// Per face: `q_f` of the current step (the step in two passes).
    pulls: Mutex<Vec<DVec3>>,
    /// Per block of [`VERTEX_BLOCK`] vertices, the faces around them as
    /// one index range, when the mesh's faces are numbered along its
    /// vertices; empty otherwise (the step then takes two passes).
    spans: Vec<(u32, u32)>,
}

/// Vertices per block of a step in one pass ([`SunUpdate::step`]).
const VERTEX_BLOCK: usize = 4096;

/// A block of vertices whose faces lie within this many indices computes
/// their pulls into a buffer of its own (a face near the block's edge once
/// per block it reaches); on a regular mesh numbered along its vertices a
/// block has about twice [`VERTEX_BLOCK`] faces.
const BLOCK_FACES: usize = 8 * VERTEX_BLOCK;

/// A block whose faces spread further: each face's pull is computed where
/// a vertex reads it (once per corner).
const SCATTERED: (u32, u32) = (0, u32::MAX);

/// The step goes in one pass unless more than one block in this many is
/// scattered, or the other blocks' ranges hold more than [`SPAN_EXCESS`]
/// times the faces.
const SCATTERED_SHARE: usize = 8;

/// See [`SCATTERED_SHARE`].
const SPAN_EXCESS: usize = 2;

/// The allocations of a [`SunUpdate`], kept from one round to the next
/// (their contents are rewritten).
#[derive(Debug, Default)]
pub(crate) struct SunBuffers {
    scaled: Vec<DVec3>,
    fixed: Vec<bool>,
    moments: Vec<[f64; 7]>,
    pulls: Vec<DVec3>,
    spans: Vec<(u32, u32)>,
}

impl<'a> SunUpdate<'a> {
    /// The update towards `face_normals` (one per face; zero normals pull
    /// nowhere but count in |F_i|, as in the reference code), with `fixed`
    /// vertices (empty, or one flag per vertex) held.
    ///
    /// # Errors
    /// [`crate::Error::SizeMismatch`] when `face_normals` or `fixed` does not match.
    pub fn new(topology: &'a Topology, face_normals: &[DVec3], fixed: &[bool]) -> Result<Self> {
        Self::with_buffers(topology, face_normals, fixed, SunBuffers::default())
    }

    /// [`SunUpdate::new`] in the allocations of an earlier update
    /// ([`SunUpdate::into_buffers`]): the rounds of [`crate::denoise`]
    /// build one per round.
    pub(crate) fn with_buffers(
        topology: &'a Topology,
        face_normals: &[DVec3],
        fixed: &[bool],
        buffers: SunBuffers,
    ) -> Result<Self> {
        let n = topology.vertex_count();
        super::anisotropic::check_normals_and_fixed(topology, face_normals, fixed)?;
        let vf = topology.vertex_faces();
        let SunBuffers {
            mut scaled,
            fixed: mut held,
            mut moments,
            mut pulls,
            mut spans,
        } = buffers;
        moments.resize(n, [0.0; 7]);
        moments
            .par_iter_mut()
            .enumerate()
            .with_min_len(2048)
            .for_each(|(i, out)| {
                let faces = vf.row(i);
                let mut m = [0.0; 7];
                for &f in faces {
                    let v = face_normals[f as usize];
                    let terms = [
                        v.x * v.x,
                        v.x * v.y,
                        v.x * v.z,
                        v.y * v.y,
                        v.y * v.z,
                        v.z * v.z,
                    ];
                    for (a, t) in m.iter_mut().zip(terms) {
                        *a += t;
                    }
                }
                if !faces.is_empty() {
                    let inv = 1.0 / faces.len() as f64;
                    for a in &mut m[..6] {
                        *a *= inv;
                    }
                    m[6] = inv;
                }
                *out = m;
            });
        scaled.resize(topology.face_count(), DVec3::ZERO);
        par_fill(&mut scaled, |f| {
            face_normals[f] / (topology.face_vertices(f).len() as f64).sqrt()
        });
        held.clear();
        if fixed.is_empty() {
            held.resize(n, false);
        } else {
            held.extend_from_slice(fixed);
        }
        block_spans(topology, &mut spans);
        if spans.is_empty() {
            pulls.resize(topology.face_count(), DVec3::ZERO);
        }
        Ok(Self {
            topology,
            scaled,
            fixed: held,
            moments,
            pulls: Mutex::new(pulls),
            spans,
        })
    }

    /// The update's allocations, for [`SunUpdate::with_buffers`].
    pub(crate) fn into_buffers(self) -> SunBuffers {
        SunBuffers {
            scaled: self.scaled,
            fixed: self.fixed,
            moments: self.moments,
            pulls: self.pulls.into_inner().unwrap_or_else(|e| e.into_inner()),
            spans: self.spans,
        }
    }

    /// `q_f = n_f (n_f · c_f)` at positions `x`: on a triangle mesh
    /// (`corners`) the corners summed without the face offsets, in the
    /// same order.
    #[inline(always)]
    fn face_pull(&self, corners: Option<&[u32]>, x: &[DVec3], f: usize) -> DVec3 {
        let m = self.scaled[f];
        let sum = match corners {
            Some(c) => {
                let [a, b, d] = [c[3 * f], c[3 * f + 1], c[3 * f + 2]];
                x[a as usize] + x[b as usize] + x[d as usize]
            }
            None => {
                let corners = self.topology.face_vertices(f);
                corners.iter().map(|&k| x[k as usize]).sum::<DVec3>()
            }
        };
        m * m.dot(sum)
    }

    /// Vertex `i` after the step, `pull(f)` giving each face's `q_f`.
    #[inline(always)]
    fn step_at(&self, x: &[DVec3], pull: impl Fn(usize) -> DVec3, i: usize, lambda: f64) -> DVec3 {
        let xi = x[i];
        let m = &self.moments[i];
        if self.fixed[i] || m[6] == 0.0 {
            return xi;
        }
        let mut q = DVec3::ZERO;
        for &f in self.topology.vertex_faces().row(i) {
            q += pull(f as usize);
        }
        // (Σ q_f)/|F_i| − (N_i/|F_i|) x_i
        let nx = DVec3::new(
            m[0] * xi.x + m[1] * xi.y + m[2] * xi.z,
            m[1] * xi.x + m[3] * xi.y + m[4] * xi.z,
            m[2] * xi.x + m[4] * xi.y + m[5] * xi.z,
        );
        xi + lambda * (q * m[6] - nx)
    }
}

impl Smoother for SunUpdate<'_> {
    fn node_count(&self) -> usize {
        self.fixed.len()
    }

    /// In one pass when the faces are numbered along the vertices (each
    /// block of vertices computes the pulls of its faces into a buffer of
    /// its own and sums them there), else in two (every face's pull, then
    /// every vertex): the same values summed in the same order either
    /// way. One pass writes and reads no array of pulls, a third of a
    /// step's memory traffic on a large mesh.
    fn step(&self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        let corners = self.topology.triangle_corners();
        if !self.spans.is_empty() {
            out.par_chunks_mut(VERTEX_BLOCK).enumerate().for_each_init(
                Vec::new,
                |buffer: &mut Vec<DVec3>, (b, block)| {
                    let first_vertex = b * VERTEX_BLOCK;
                    // Two loops, not one whose pull branches on the block's
                    // kind: that branch in the sum over a vertex's faces
                    // made the step about a third slower.
                    if self.spans[b] == SCATTERED {
                        let pull = |f: usize| self.face_pull(corners, x, f);
                        for (k, o) in block.iter_mut().enumerate() {
                            *o = self.step_at(x, pull, first_vertex + k, lambda);
                        }
                        return;
                    }
                    let (first, end) = (self.spans[b].0 as usize, self.spans[b].1 as usize);
                    buffer.clear();
                    buffer.extend((first..end).map(|f| self.face_pull(corners, x, f)));
                    let pull = |f: usize| buffer[f - first];
                    for (k, o) in block.iter_mut().enumerate() {
                        *o = self.step_at(x, pull, first_vertex + k, lambda);
                    }
                },
            );
            return;
        }
        let mut pulls = self.pulls.lock().unwrap_or_else(|e| e.into_inner());
        par_fill(&mut pulls, |f| self.face_pull(corners, x, f));
        let pulls = &*pulls;
        par_fill(out, |i| self.step_at(x, |f| pulls[f], i, lambda));
    }
}

/// Fills `spans` with each block's range of faces ([`SunUpdate::spans`]),
/// [`SCATTERED`] for a block whose faces spread over more than
/// [`BLOCK_FACES`] indices (a seam of a closed grid, the first and last
/// rows meeting), or leaves it empty when the faces are not numbered
/// along the vertices ([`SCATTERED_SHARE`]).
fn block_spans(topology: &Topology, spans: &mut Vec<(u32, u32)>) {
    let (n, vf) = (topology.vertex_count(), topology.vertex_faces());
    spans.clear();
    spans.par_extend((0..n.div_ceil(VERTEX_BLOCK)).into_par_iter().map(|b| {
        let vertices = b * VERTEX_BLOCK..((b + 1) * VERTEX_BLOCK).min(n);
        let (lo, hi) = vertices
            .flat_map(|v| vf.row(v).iter().copied())
            .fold((u32::MAX, 0), |(lo, hi), f| (lo.min(f), hi.max(f + 1)));
        match (lo, hi) {
            _ if lo > hi => (0, 0),
            _ if (hi - lo) as usize > BLOCK_FACES => SCATTERED,
            span => span,
        }
    }));
    let scattered = spans.iter().filter(|&&s| s == SCATTERED).count();
    let held: usize = spans
        .iter()
        .filter(|&&s| s != SCATTERED)
        .map(|&(lo, hi)| (hi - lo) as usize)
        .sum();
    if scattered * SCATTERED_SHARE > spans.len() || held > SPAN_EXCESS * topology.face_count() {
        spans.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laplacian::AnisotropicLaplacian;
    use crate::measure::noise::{add_noise, NoiseDirection};
    use crate::mesh::geometry::face_normals;
    use crate::mesh::Mesh;
    use crate::shapes;

    #[test]
    fn an_update_in_used_buffers_steps_as_a_new_one() {
        let (a, b) = (shapes::icosphere(3), shapes::grid(6, 5));
        let (ta, tb) = (Topology::new(&a), Topology::new(&b));
        let mut fixed = vec![false; b.vertex_count()];
        fixed[4] = true;
        let x = add_noise(&b, &tb, 0.3, NoiseDirection::Random, None, 3).unwrap();
        for mask in [&fixed[..], &[]] {
            let normals = face_normals(&b.with_positions(x.clone()).unwrap());
            let fresh = SunUpdate::new(&tb, &normals, mask).unwrap();
            let buffers = SunUpdate::new(&ta, &face_normals(&a), &[])
                .unwrap()
                .into_buffers();
            let reused = SunUpdate::with_buffers(&tb, &normals, mask, buffers).unwrap();
            let (mut p, mut q) = (x.clone(), x.clone());
            fresh.step(&x, 1.0, &mut p);
            reused.step(&x, 1.0, &mut q);
            assert_eq!(p, q);
            assert_eq!(p[4] == x[4], !mask.is_empty());
        }
    }

    /// A grid of `nx × ny` quads in the plane, numbered row by row.
    fn quad_grid(nx: usize, ny: usize) -> Mesh {
        let at = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
        let positions = (0..=ny)
            .flat_map(|j| (0..=nx).map(move |i| DVec3::new(i as f64, j as f64, 0.0)))
            .collect();
        let mut indices = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                indices.extend([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        let offsets = (0..=nx * ny).map(|f| 4 * f as u32).collect();
        Mesh::new(positions, offsets, indices).unwrap()
    }

    #[test]
    fn the_step_in_one_pass_gives_the_two_pass_bits() {
        // Triangles and quads, several blocks of vertices, a fixed vertex.
        // The long torus's first and last rows meet: the blocks there are
        // scattered.
        for mesh in [shapes::torus(1200, 60), quad_grid(300, 60)] {
            let t = Topology::new(&mesh);
            let x = add_noise(&mesh, &t, 0.3, NoiseDirection::Random, None, 5).unwrap();
            let normals = face_normals(&mesh.with_positions(x.clone()).unwrap());
            let mut fixed = vec![false; mesh.vertex_count()];
            fixed[7] = true;
            let one = SunUpdate::new(&t, &normals, &fixed).unwrap();
            assert!(one.spans.len() > 2, "{}", one.spans.len());
            let scattered = one.spans.contains(&SCATTERED);
            assert_eq!(scattered, t.triangle_corners().is_some(), "only the torus");
            let mut two = SunUpdate::new(&t, &normals, &fixed).unwrap();
            two.spans.clear();
            two.pulls = Mutex::new(vec![DVec3::ZERO; t.face_count()]);
            let (mut a, mut b) = (x.clone(), x.clone());
            one.step(&x, 0.8, &mut a);
            two.step(&x, 0.8, &mut b);
            assert_eq!(a, b);
            assert_eq!(a[7], x[7]);
            assert!(a.iter().zip(&x).filter(|(p, q)| p != q).count() > x.len() / 2);
        }
        // Faces numbered at random: two passes.
        let mesh = shapes::shuffled(&shapes::torus(200, 100), 3);
        let t = Topology::new(&mesh);
        let sun = SunUpdate::new(&t, &face_normals(&mesh), &[]).unwrap();
        assert!(sun.spans.is_empty());
    }

    #[test]
    fn on_triangles_it_is_the_anisotropic_step_with_two_thirds_of_lambda() {
        // A closed mesh and one with a boundary.
        for mesh in [shapes::icosphere(2), shapes::grid(6, 5)] {
            let t = Topology::new(&mesh);
            let x = add_noise(&mesh, &t, 0.3, NoiseDirection::Random, None, 3).unwrap();
            let normals = face_normals(&mesh);
            let sun = SunUpdate::new(&t, &normals, &[]).unwrap();
            let aniso = AnisotropicLaplacian::new(&t, &normals, &[]).unwrap();
            let (mut a, mut b) = (x.clone(), x.clone());
            sun.step(&x, 0.9, &mut a);
            aniso.step(&x, 0.9 * 2.0 / 3.0, &mut b);
            let worst = a
                .iter()
                .zip(&b)
                .map(|(p, q)| (*p - *q).length())
                .fold(0.0, f64::max);
            assert!(worst < 1e-12, "{worst:e}");
            assert!(a.iter().zip(&x).any(|(p, q)| (*p - *q).length() > 1e-3));
        }
    }

    #[test]
    fn own_normals_leave_a_triangle_mesh_and_fixed_vertices_in_place() {
        let mesh = shapes::icosphere(2);
        let t = Topology::new(&mesh);
        let sun = SunUpdate::new(&t, &face_normals(&mesh), &[]).unwrap();
        let mut out = mesh.positions().to_vec();
        sun.step(mesh.positions(), 1.0, &mut out);
        let moved = out
            .iter()
            .zip(mesh.positions())
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f64::max);
        assert!(moved < 1e-12, "{moved:e}");
        let mut fixed = vec![false; mesh.vertex_count()];
        fixed[3] = true;
        let up = vec![DVec3::Z; mesh.face_count()];
        let sun = SunUpdate::new(&t, &up, &fixed).unwrap();
        sun.step(mesh.positions(), 1.0, &mut out);
        assert_eq!(out[3], mesh.positions()[3]);
        assert!(SunUpdate::new(&t, &up[1..], &[]).is_err());
    }
}
