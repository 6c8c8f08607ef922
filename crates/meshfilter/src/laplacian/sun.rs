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
/// A step is two passes. With `N_i = Σ_{f ∋ i} n_f n_fᵀ` (fixed while the
/// normals are), the pull is `Σ_f n_f (n_f · c_f) − N_i x_i`: first every
/// face's `q_f = n_f (n_f · c_f)` (its corners gathered once, not once per
/// corner), then every vertex's `x_i + λ/|F_i| (Σ_f q_f − N_i x_i)`.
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
    /// Per face: `q_f` of the current step.
    pulls: Mutex<Vec<DVec3>>,
}

/// The allocations of a [`SunUpdate`], kept from one round to the next
/// (their contents are rewritten).
#[derive(Debug, Default)]
pub(crate) struct SunBuffers {
    scaled: Vec<DVec3>,
    fixed: Vec<bool>,
    moments: Vec<[f64; 7]>,
    pulls: Vec<DVec3>,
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
        pulls.resize(topology.face_count(), DVec3::ZERO);
        Ok(Self {
            topology,
            scaled,
            fixed: held,
            moments,
            pulls: Mutex::new(pulls),
        })
    }

    /// The update's allocations, for [`SunUpdate::with_buffers`].
    pub(crate) fn into_buffers(self) -> SunBuffers {
        SunBuffers {
            scaled: self.scaled,
            fixed: self.fixed,
            moments: self.moments,
            pulls: self.pulls.into_inner().unwrap_or_else(|e| e.into_inner()),
        }
    }

    /// `q_f = n_f (n_f · c_f)` at positions `x`.
    #[inline]
    fn face_pull(&self, x: &[DVec3], f: usize) -> DVec3 {
        let corners = self.topology.face_vertices(f);
        let sum = corners.iter().map(|&k| x[k as usize]).sum::<DVec3>();
        let m = self.scaled[f];
        m * m.dot(sum)
    }

    #[inline]
    fn step_at(&self, x: &[DVec3], pulls: &[DVec3], i: usize, lambda: f64) -> DVec3 {
        let xi = x[i];
        let m = &self.moments[i];
        if self.fixed[i] || m[6] == 0.0 {
            return xi;
        }
        let mut q = DVec3::ZERO;
        for &f in self.topology.vertex_faces().row(i) {
            q += pulls[f as usize];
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

    fn step(&self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        let mut pulls = self.pulls.lock().unwrap_or_else(|e| e.into_inner());
        match self.topology.triangle_corners() {
            // Triangles: the corners without the face offsets, summed in
            // the same order.
            Some(corners) => par_fill(&mut pulls, |f| {
                let [a, b, c] = [corners[3 * f], corners[3 * f + 1], corners[3 * f + 2]];
                let m = self.scaled[f];
                m * m.dot(x[a as usize] + x[b as usize] + x[c as usize])
            }),
            None => par_fill(&mut pulls, |f| self.face_pull(x, f)),
        }
        let pulls = &*pulls;
        par_fill(out, |i| self.step_at(x, pulls, i, lambda));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laplacian::AnisotropicLaplacian;
    use crate::measure::noise::{add_noise, NoiseDirection};
    use crate::mesh::geometry::face_normals;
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
