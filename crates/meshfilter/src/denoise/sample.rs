//! A sample of a mesh's surface as a mesh of its own: a few regions grown
//! from seeds spread over the face order, with the per-vertex, per-face and
//! per-edge masks of the denoising options carried over.
//!
//! [`crate::denoise::denoise_auto`] judges which preset suits a large mesh
//! on such a sample instead of running both presets on all of it: its
//! criterion is a mean over faces, which a sample of a few thousand faces
//! from several places estimates.

use super::{
    denoise, DenoiseOptions, Denoised, AUTO_SAMPLE_MARGIN, AUTO_SAMPLE_REGIONS,
    AUTO_SAMPLE_REGION_FACES,
};
use crate::error::Result;
use crate::laplacian::constraints::FaceConstraints;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;

/// Faces of a mesh taken into a sample, and the sample as a mesh.
pub(crate) struct Sample {
    /// The sample (its faces in the order of `faces`, vertices compacted).
    pub(crate) mesh: Mesh,
    /// The sample's faces, by index in the full mesh (increasing).
    faces: Vec<u32>,
    /// The sample's vertices, by index in the full mesh.
    vertices: Vec<u32>,
}

impl Sample {
    /// `regions` regions of up to `region_faces` faces each, grown
    /// breadth-first over faces sharing a vertex from seeds evenly spaced
    /// in the face order (spread over the surface when the order has
    /// locality, as the CLI's renumbering gives it; random seeds when it
    /// has none). Regions do not overlap.
    pub(crate) fn new(
        mesh: &Mesh,
        topology: &Topology,
        regions: usize,
        region_faces: usize,
    ) -> Result<Self> {
        let n = mesh.face_count();
        // Grown through shared vertices (the vertex-face lists the filters
        // build anyway), not through a dual graph built for this alone.
        let vertex_faces = topology.vertex_faces();
        let mut taken = vec![false; n];
        let mut faces: Vec<u32> = Vec::with_capacity(regions * region_faces);
        for k in 0..regions {
            let seed = (2 * k + 1) * n / (2 * regions);
            if seed >= n || taken[seed] {
                continue;
            }
            let start = faces.len();
            taken[seed] = true;
            faces.push(seed as u32);
            let mut head = start;
            while head < faces.len() && faces.len() - start < region_faces {
                let f = faces[head] as usize;
                head += 1;
                for &v in mesh.face(f) {
                    for &g in vertex_faces.row(v as usize) {
                        if faces.len() - start == region_faces {
                            break;
                        }
                        if !taken[g as usize] {
                            taken[g as usize] = true;
                            faces.push(g);
                        }
                    }
                }
            }
        }
        faces.sort_unstable();
        let mut index = vec![u32::MAX; mesh.vertex_count()];
        let mut vertices = Vec::new();
        let mut offsets = Vec::with_capacity(faces.len() + 1);
        offsets.push(0u32);
        let mut corners = Vec::new();
        for &f in &faces {
            for &v in mesh.face(f as usize) {
                if index[v as usize] == u32::MAX {
                    index[v as usize] = vertices.len() as u32;
                    vertices.push(v);
                }
                corners.push(index[v as usize]);
            }
            offsets.push(corners.len() as u32);
        }
        let positions = vertices
            .iter()
            .map(|&v| mesh.positions()[v as usize])
            .collect();
        Ok(Self {
            mesh: Mesh::new(positions, offsets, corners)?,
            faces,
            vertices,
        })
    }

    /// Per face of the sample: true when none of its vertices lies within
    /// `rings` edges of where the sample was cut out (a boundary vertex of
    /// the sample that is not one of the full mesh, `full`): the faces a
    /// filter run on the sample treats as it would on the full mesh, up to
    /// what reaches them from beyond that distance. `own`: the sample's
    /// topology.
    pub(crate) fn interior(&self, full: &Topology, own: &Topology, rings: usize) -> Vec<bool> {
        let stars = own.stars();
        let mut depth = vec![usize::MAX; self.vertices.len()];
        let mut front: Vec<usize> = (0..self.vertices.len())
            .filter(|&v| {
                own.boundary_vertices()[v] && !full.boundary_vertices()[self.vertices[v] as usize]
            })
            .collect();
        for &v in &front {
            depth[v] = 0;
        }
        for d in 1..rings {
            let mut next = Vec::new();
            for &v in &front {
                for &w in stars.row(v) {
                    if depth[w as usize] == usize::MAX {
                        depth[w as usize] = d;
                        next.push(w as usize);
                    }
                }
            }
            front = next;
        }
        (0..self.faces.len())
            .map(|f| {
                self.mesh
                    .face(f)
                    .iter()
                    .all(|&v| depth[v as usize] == usize::MAX)
            })
            .collect()
    }

    /// `options` for the sample: the masks restricted to its vertices,
    /// faces and edges (`full`: the full mesh's topology, `own`: the
    /// sample's). The boundary pre-smoothing is left out: the sample's
    /// boundary is mostly where it was cut out.
    pub(crate) fn options(
        &self,
        options: &DenoiseOptions,
        full: &Topology,
        own: &Topology,
    ) -> DenoiseOptions {
        let by_vertex = |mask: &[bool]| -> Vec<bool> {
            if mask.is_empty() {
                Vec::new()
            } else {
                self.vertices.iter().map(|&v| mask[v as usize]).collect()
            }
        };
        let mut o = options.clone();
        o.fixed_vertices = by_vertex(&options.fixed_vertices);
        let c = &options.face_constraints;
        o.face_constraints = FaceConstraints {
            fixed: if c.fixed.is_empty() {
                Vec::new()
            } else {
                self.faces.iter().map(|&f| c.fixed[f as usize]).collect()
            },
            creases: if c.creases.is_empty() {
                Vec::new()
            } else {
                own.edges()
                    .iter()
                    .map(|&[a, b]| {
                        full.find_edge(self.vertices[a as usize], self.vertices[b as usize])
                            .is_some_and(|e| c.creases.get(e as usize) == Some(&true))
                    })
                    .collect()
            },
        };
        o.boundary_presmoothing = None;
        o
    }
}

/// The sample a large mesh's choices are judged on ([`judge_on_sample`]'s
/// presets, the cad preset's scale): [`AUTO_SAMPLE_REGIONS`] regions cut
/// out as a mesh of their own, and its faces away from the cuts.
pub(super) struct JudgingSample<'a> {
    /// The full mesh's topology.
    pub(super) full: &'a Topology,
    pub(super) sample: Sample,
    /// The sample's own topology.
    pub(super) own: Topology,
    /// The faces judged: those with no vertex within
    /// [`AUTO_SAMPLE_MARGIN`] edges of a cut; `None` when that leaves none
    /// (a sample of thin strips), which is then judged on all its faces
    /// rather than on none.
    pub(super) interior: Option<Vec<bool>>,
}

impl<'a> JudgingSample<'a> {
    pub(super) fn new(mesh: &Mesh, full: &'a Topology) -> Result<Self> {
        let sample = Sample::new(mesh, full, AUTO_SAMPLE_REGIONS, AUTO_SAMPLE_REGION_FACES)?;
        let own = Topology::new(&sample.mesh);
        let interior = sample.interior(full, &own, AUTO_SAMPLE_MARGIN);
        let interior = interior.contains(&true).then_some(interior);
        Ok(Self {
            full,
            sample,
            own,
            interior,
        })
    }

    /// `o` run on the sample (its masks restricted to it), without the
    /// orientation repair.
    pub(super) fn denoise(&self, o: &DenoiseOptions) -> Result<Denoised> {
        let o = unrepaired(&self.sample.options(o, self.full, &self.own));
        denoise(&self.sample.mesh, &self.own, &o, &mut |_, _| {})
    }
}

/// `o` without the orientation repair: [`denoise_auto`] judges the
/// results as filtered and repairs the kept one afterwards (as its options
/// ask), so that the repair never moves the choice.
pub(super) fn unrepaired(o: &DenoiseOptions) -> DenoiseOptions {
    o.clone().with_keep_orientation(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn regions_are_connected_disjoint_and_carry_their_masks() {
        let mesh = shapes::grid(100, 100);
        let topology = Topology::new(&mesh);
        let sample = Sample::new(&mesh, &topology, 4, 100).unwrap();
        assert_eq!(sample.faces.len(), 400);
        let own = Topology::new(&sample.mesh);
        // Four regions, each one piece (the grid's faces in row order put
        // the seeds a quarter of the grid apart).
        assert_eq!(own.component_count(), 4);
        // Positions and faces are the full mesh's.
        for (k, &f) in sample.faces.iter().enumerate() {
            let full: Vec<_> = mesh
                .face(f as usize)
                .iter()
                .map(|&v| mesh.positions()[v as usize])
                .collect();
            let mine: Vec<_> = sample
                .mesh
                .face(k)
                .iter()
                .map(|&v| sample.mesh.positions()[v as usize])
                .collect();
            assert_eq!(full, mine);
        }
        let mut face_constraints = FaceConstraints::none().with_boundary_fixed(&topology);
        face_constraints.creases = (0..topology.edges().len()).map(|e| e % 3 == 0).collect();
        let o = DenoiseOptions {
            fixed_vertices: topology.boundary_vertices().to_vec(),
            face_constraints,
            ..DenoiseOptions::default()
        };
        let s = sample.options(&o, &topology, &own);
        for (k, &v) in sample.vertices.iter().enumerate() {
            assert_eq!(s.fixed_vertices[k], o.fixed_vertices[v as usize]);
        }
        for (k, &f) in sample.faces.iter().enumerate() {
            assert_eq!(
                s.face_constraints.fixed[k],
                o.face_constraints.fixed[f as usize]
            );
        }
        for (e, &[a, b]) in own.edges().iter().enumerate() {
            let full = topology
                .find_edge(sample.vertices[a as usize], sample.vertices[b as usize])
                .unwrap();
            assert_eq!(s.face_constraints.creases[e], full % 3 == 0);
        }
    }

    #[test]
    fn the_interior_leaves_out_the_cut_and_keeps_the_mesh_s_own_boundary() {
        // A long strip: one region from its middle spans its width, so
        // part of the region's boundary is the strip's own.
        let mesh = shapes::grid(80, 4);
        let topology = Topology::new(&mesh);
        let sample = Sample::new(&mesh, &topology, 1, 200).unwrap();
        let own = Topology::new(&sample.mesh);
        let cut: Vec<bool> = (0..sample.vertices.len())
            .map(|v| {
                own.boundary_vertices()[v]
                    && !topology.boundary_vertices()[sample.vertices[v] as usize]
            })
            .collect();
        assert!(cut.iter().any(|&c| c));
        let interior = sample.interior(&topology, &own, 1);
        for (f, &inside) in interior.iter().enumerate() {
            let touches = sample.mesh.face(f).iter().any(|&v| cut[v as usize]);
            assert_eq!(inside, !touches, "face {f}");
        }
        // Faces on the grid's own boundary count, deeper margins keep fewer.
        assert!((0..interior.len()).any(|f| interior[f]
            && sample
                .mesh
                .face(f)
                .iter()
                .any(|&v| own.boundary_vertices()[v as usize])));
        let deeper = sample.interior(&topology, &own, 3);
        assert!(deeper.iter().zip(&interior).all(|(d, i)| !d || *i));
        assert!(deeper.iter().filter(|&&d| d).count() < interior.iter().filter(|&&i| i).count());
    }
}
