//! Linear subdivision (paper §12, Fig. 11): the connectivity refinement that,
//! alternated with smoothing, designs piecewise smooth shapes.
//!
//! * A triangle mesh gets **triangle quadrisection**: a vertex at the
//!   midpoint of every edge, every triangle split into four (three corner
//!   triangles and the middle one).
//! * A mesh with any other face gets the **linear split into quads**: a
//!   vertex at every edge midpoint and at every face centroid, a k-gon split
//!   into k quads (corner, midpoint, centroid, midpoint). Triangles of a
//!   mixed mesh are split the same way, so the result is all quads.
//!
//! Nothing moves: old vertices keep their positions *and their indices*
//! (0..V), then come the edge midpoints in edge order, then the centroids.
//! Each level reports where every new element came from in the original
//! mesh ([`Origin`]), so vertex sets (fixed vertices) and edge sets
//! (creases) carry over: a fixed vertex stays fixed, and both halves of a
//! crease edge stay creases ([`Subdivision::carry_creases`]). Boundaries
//! carry over by themselves (a boundary edge's midpoint is on the boundary).

use crate::error::Result;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Where an element of the subdivided mesh lies in the original mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// It is this original vertex.
    Vertex(u32),
    /// It lies on this original edge (strictly between its ends).
    Edge(u32),
    /// It lies inside this original face.
    Face(u32),
}

/// A subdivided mesh and the map from its elements to the original's.
#[derive(Debug, Clone)]
pub struct Subdivision {
    /// The subdivided mesh.
    pub mesh: Mesh,
    /// Per new vertex: the original vertex it is, or the original edge or
    /// face it lies on.
    pub vertex_origin: Vec<Origin>,
    /// Per new face: the original face it is part of.
    pub face_origin: Vec<u32>,
}

/// Subdivides `mesh` `levels` times (0 returns a copy with identity maps).
///
/// # Errors
/// [`crate::MeshError::TooLarge`] when the result would exceed the mesh
/// size limits.
///
/// # Examples
/// ```
/// use meshfilter::{shapes, design::subdivide::subdivide};
/// let ico = shapes::icosphere(0); // 12 vertices, 30 edges, 20 triangles
/// let s = subdivide(&ico, 2)?;
/// // One level: V + E vertices, 4F triangles; the second level likewise.
/// assert_eq!(s.mesh.vertex_count(), 162);
/// assert_eq!(s.mesh.face_count(), 320);
/// // Old vertices keep their index and position.
/// assert_eq!(s.mesh.positions()[5], ico.positions()[5]);
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn subdivide(mesh: &Mesh, levels: usize) -> Result<Subdivision> {
    let original = Topology::new(mesh);
    let original_edges = original.edges();
    let mut current = Subdivision {
        mesh: mesh.clone(),
        vertex_origin: (0..mesh.vertex_count() as u32)
            .map(Origin::Vertex)
            .collect(),
        face_origin: (0..mesh.face_count() as u32).collect(),
    };
    for level in 0..levels {
        let topology = if level == 0 {
            None
        } else {
            Some(Topology::new(&current.mesh))
        };
        let topology = topology.as_ref().unwrap_or(&original);
        // The original element each of this level's edges lies on.
        let edge_origin = if level == 0 {
            (0..original_edges.len() as u32).map(Origin::Edge).collect()
        } else {
            current.edge_origins(original_edges, topology)
        };
        let (next, local_vertices, local_faces) = split_once(&current.mesh, topology)?;
        let vertex_origin = local_vertices
            .iter()
            .map(|o| match *o {
                Origin::Vertex(v) => current.vertex_origin[v as usize],
                Origin::Edge(e) => edge_origin[e as usize],
                Origin::Face(f) => Origin::Face(current.face_origin[f as usize]),
            })
            .collect();
        let face_origin = local_faces
            .iter()
            .map(|&f| current.face_origin[f as usize])
            .collect();
        current = Subdivision {
            mesh: next,
            vertex_origin,
            face_origin,
        };
    }
    Ok(current)
}

impl Subdivision {
    /// Per edge of `topology` (the subdivided mesh's): the original edge it
    /// is part of, or the original face it crosses. `original_edges` are the
    /// original topology's edges.
    pub fn edge_origins(&self, original_edges: &[[u32; 2]], topology: &Topology) -> Vec<Origin> {
        let edge_faces = topology.edge_faces();
        let on = |o: Origin, e: u32| match o {
            Origin::Edge(d) => d == e,
            Origin::Vertex(v) => original_edges[e as usize].contains(&v),
            Origin::Face(_) => false,
        };
        topology
            .edges()
            .iter()
            .enumerate()
            .map(|(k, &[a, b])| {
                let (oa, ob) = (
                    self.vertex_origin[a as usize],
                    self.vertex_origin[b as usize],
                );
                // An edge between two points of one original edge runs along
                // it (linear subdivision never cuts across a face between
                // two points of the same side).
                match (oa, ob) {
                    (Origin::Edge(e), other) | (other, Origin::Edge(e)) if on(other, e) => {
                        Origin::Edge(e)
                    }
                    _ => match edge_faces.row(k).first() {
                        Some(&f) => Origin::Face(self.face_origin[f as usize]),
                        None => Origin::Face(u32::MAX),
                    },
                }
            })
            .collect()
    }

    /// The crease mask of the subdivided mesh (per edge of `topology`, its
    /// topology) from the original's (`creases`, per edge of `original`):
    /// every part of an original crease edge is a crease.
    pub fn carry_creases(
        &self,
        original: &Topology,
        creases: &[bool],
        topology: &Topology,
    ) -> Vec<bool> {
        if creases.is_empty() {
            return Vec::new();
        }
        self.edge_origins(original.edges(), topology)
            .iter()
            .map(|o| matches!(o, Origin::Edge(e) if creases.get(*e as usize) == Some(&true)))
            .collect()
    }

    /// The fixed-vertex mask of the subdivided mesh from the original's:
    /// original vertices keep their flag, new vertices are free.
    pub fn carry_fixed(&self, fixed: &[bool]) -> Vec<bool> {
        if fixed.is_empty() {
            return Vec::new();
        }
        self.vertex_origin
            .iter()
            .map(|o| matches!(o, Origin::Vertex(v) if fixed.get(*v as usize) == Some(&true)))
            .collect()
    }
}

/// One level: the new mesh and the origins of its vertices and faces in
/// `mesh` (whose topology is given).
fn split_once(mesh: &Mesh, topology: &Topology) -> Result<(Mesh, Vec<Origin>, Vec<u32>)> {
    let v = mesh.vertex_count();
    let edges = topology.edges();
    let quads = !mesh.is_triangle_mesh();
    let p = mesh.positions();
    let mut positions =
        Vec::with_capacity(v + edges.len() + if quads { mesh.face_count() } else { 0 });
    positions.extend_from_slice(p);
    // Exact midpoints: 0.5·(a + b) is correctly rounded for any a, b.
    positions.extend(
        edges
            .iter()
            .map(|&[a, b]| 0.5 * (p[a as usize] + p[b as usize])),
    );
    let mut vertex_origin: Vec<Origin> = (0..v as u32).map(Origin::Vertex).collect();
    vertex_origin.extend((0..edges.len() as u32).map(Origin::Edge));
    let corner_edges = topology.corner_edges();
    let offsets = mesh.face_offsets();
    let midpoint = |c: usize| v as u32 + corner_edges[c];
    let mut face_offsets = vec![0u32];
    let mut face_indices = Vec::new();
    let mut face_origin = Vec::new();
    let mut push = |corners: &[u32], f: usize, face_offsets: &mut Vec<u32>| {
        face_indices.extend_from_slice(corners);
        face_offsets.push(face_indices.len() as u32);
        face_origin.push(f as u32);
    };
    for (f, face) in mesh.faces().enumerate() {
        let base = offsets[f] as usize;
        let k = face.len();
        if quads {
            let c = positions.len() as u32;
            let centroid = face.iter().map(|&i| p[i as usize]).sum::<DVec3>() / k as f64;
            positions.push(centroid);
            vertex_origin.push(Origin::Face(f as u32));
            for (i, &corner) in face.iter().enumerate() {
                let before = base + (i + k - 1) % k;
                push(
                    &[corner, midpoint(base + i), c, midpoint(before)],
                    f,
                    &mut face_offsets,
                );
            }
        } else {
            let [a, b, c] = [face[0], face[1], face[2]];
            let [ab, bc, ca] = [midpoint(base), midpoint(base + 1), midpoint(base + 2)];
            push(&[a, ab, ca], f, &mut face_offsets);
            push(&[ab, b, bc], f, &mut face_offsets);
            push(&[ca, bc, c], f, &mut face_offsets);
            push(&[ab, bc, ca], f, &mut face_offsets);
        }
    }
    let next = Mesh::new(positions, face_offsets, face_indices)?;
    Ok((next, vertex_origin, face_origin))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn quadrisection_counts_midpoints_and_old_vertices_on_an_icosahedron() {
        let ico = shapes::icosphere(0);
        let t = Topology::new(&ico);
        assert_eq!(
            (ico.vertex_count(), t.edges().len(), ico.face_count()),
            (12, 30, 20)
        );
        let s = subdivide(&ico, 1).unwrap();
        // V + E vertices, 4F triangles; a closed triangle mesh has E' = 2E + 3F.
        assert_eq!(s.mesh.vertex_count(), 12 + 30);
        assert_eq!(s.mesh.face_count(), 80);
        assert!(s.mesh.is_triangle_mesh());
        let t1 = Topology::new(&s.mesh);
        assert_eq!(t1.edges().len(), 2 * 30 + 3 * 20);
        assert!(t1.is_closed());
        assert_eq!(t1.euler_characteristic(), 2);
        assert_eq!(&s.mesh.positions()[..12], ico.positions());
        for (e, &[a, b]) in t.edges().iter().enumerate() {
            let m = s.mesh.positions()[12 + e];
            assert_eq!(
                m,
                0.5 * (ico.positions()[a as usize] + ico.positions()[b as usize])
            );
            assert_eq!(s.vertex_origin[12 + e], Origin::Edge(e as u32));
        }
        // Orientation is kept: every new normal agrees with its parent's.
        let n0 = crate::mesh::geometry::face_normals(&ico);
        let n1 = crate::mesh::geometry::face_normals(&s.mesh);
        for (f, &o) in s.face_origin.iter().enumerate() {
            assert!(n1[f].dot(n0[o as usize]) > 0.999, "face {f}");
        }
        // Two levels: 42 + 120 vertices, 320 faces.
        let s2 = subdivide(&ico, 2).unwrap();
        assert_eq!((s2.mesh.vertex_count(), s2.mesh.face_count()), (162, 320));
    }

    #[test]
    fn quad_split_of_the_cube_by_hand() {
        let cube = shapes::cube(); // 8 vertices, 12 edges, 6 quads
        assert!(!cube.is_triangle_mesh());
        let s = subdivide(&cube, 1).unwrap();
        // V + E + F vertices; 4 quads per quad.
        assert_eq!(s.mesh.vertex_count(), 8 + 12 + 6);
        assert_eq!(s.mesh.face_count(), 24);
        assert!(s.mesh.faces().all(|f| f.len() == 4));
        let t = Topology::new(&s.mesh);
        assert_eq!(t.edges().len(), 48);
        assert!(t.is_closed());
        for f in 0..6 {
            let centroid = cube
                .face(f)
                .iter()
                .map(|&i| cube.positions()[i as usize])
                .sum::<DVec3>()
                / 4.0;
            assert_eq!(s.mesh.positions()[20 + f], centroid);
            assert_eq!(s.vertex_origin[20 + f], Origin::Face(f as u32));
        }
        let s2 = subdivide(&cube, 2).unwrap();
        assert_eq!(
            (s2.mesh.vertex_count(), s2.mesh.face_count()),
            (26 + 48 + 24, 96)
        );
    }

    #[test]
    fn creases_and_fixed_vertices_carry_over_two_levels() {
        let cube = shapes::cube();
        let t0 = Topology::new(&cube);
        // Mark one edge a crease and vertex 3 fixed.
        let mut creases = vec![false; t0.edges().len()];
        creases[4] = true;
        let [a, b] = t0.edges()[4];
        let mut fixed = vec![false; 8];
        fixed[3] = true;
        let s = subdivide(&cube, 2).unwrap();
        let t2 = Topology::new(&s.mesh);
        let carried = s.carry_creases(&t0, &creases, &t2);
        // The crease edge is cut into four, all creases; nothing else is.
        let marked: Vec<usize> = (0..carried.len()).filter(|&e| carried[e]).collect();
        assert_eq!(marked.len(), 4, "{marked:?}");
        let pa = cube.positions()[a as usize];
        let pb = cube.positions()[b as usize];
        for e in marked {
            for v in t2.edges()[e] {
                let p = s.mesh.positions()[v as usize];
                // On the segment ab.
                let d = (p - pa).cross(pb - pa).length();
                assert!(d < 1e-12);
            }
        }
        let fixed2 = s.carry_fixed(&fixed);
        assert_eq!(fixed2.iter().filter(|&&f| f).count(), 1);
        assert!(fixed2[3]);
        // Every original edge's parts: 4 × 12 edges lie on original edges.
        let origins = s.edge_origins(t0.edges(), &t2);
        assert_eq!(
            origins
                .iter()
                .filter(|o| matches!(o, Origin::Edge(_)))
                .count(),
            48
        );
    }

    #[test]
    fn an_open_mesh_keeps_its_boundary_and_degenerate_input_does_not_panic() {
        let grid = shapes::grid(3, 3);
        let s = subdivide(&grid, 1).unwrap();
        let t0 = Topology::new(&grid);
        let t1 = Topology::new(&s.mesh);
        let boundary0 = t0.boundary_vertices().iter().filter(|&&b| b).count();
        let boundary1 = t1.boundary_vertices().iter().filter(|&&b| b).count();
        assert_eq!(boundary1, 2 * boundary0);
        let degenerate = Mesh::from_faces(
            vec![DVec3::ZERO, DVec3::X, DVec3::X, DVec3::splat(3.0)],
            &[[0u32, 1, 2]],
        )
        .unwrap();
        let s = subdivide(&degenerate, 2).unwrap();
        assert!(s.mesh.positions().iter().all(|p| p.is_finite()));
        assert_eq!(s.mesh.positions()[3], DVec3::splat(3.0));
    }
}
