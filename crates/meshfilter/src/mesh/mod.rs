//! The mesh and what is computed from its connectivity and positions
//! alone (paper §1–§2): [`Mesh`] itself, its [`topology`] (edges, vertex
//! and dual graphs, boundaries), [`graph`] (the CSR layout), [`geometry`]
//! (normals, areas, centroids), [`orientation`] (faces turned over),
//! [`reorder`] (renumbering for locality), [`tiles`] (tiles with exact
//! halos) and [`reduce`] (sums independent
//! of the thread count). It uses nothing else of the crate but its errors.
//!
//! The polygon mesh: f64 vertex positions and faces stored compactly.
//!
//! Faces are cycles of vertex indices of any degree ≥ 3 (docs/DESIGN.md §1). They
//! are stored as one flat index array plus an offsets array (CSR), never as
//! `Vec<Vec<_>>`: face `f` is `indices[offsets[f]..offsets[f + 1]]`.
//! Construction validates everything a filter relies on, so the algorithms
//! never need to re-check indices. Unreferenced vertices are allowed and kept.

pub mod geometry;
pub mod graph;
pub mod orientation;
pub mod reduce;
pub mod renumbered;
pub mod reorder;
pub mod tiles;
pub mod topology;

use crate::error::MeshError;
use glam::DVec3;
use rayon::prelude::*;
use std::sync::Arc;

/// Most face corners a mesh may have: the topology scatters two entries
/// per corner into arrays indexed by `u32` (about 2.1 · 10⁹ corners, 716
/// million triangles).
pub const MAX_CORNERS: usize = (u32::MAX / 2) as usize;

/// A polygon mesh with validated connectivity and finite coordinates.
///
/// The connectivity is shared (reference-counted): meshes made by
/// [`Mesh::with_positions`] and the [`crate::Topology`] built from a mesh
/// hold the same face arrays without copying them.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    positions: Vec<DVec3>,
    face_offsets: Arc<Vec<u32>>,
    face_indices: Arc<Vec<u32>>,
}

impl Mesh {
    /// Builds a mesh from positions, face offsets (length F + 1, starting at 0)
    /// and the flat list of face corners.
    ///
    /// # Errors
    /// A [`MeshError`] naming the first offending face or vertex: an index out
    /// of range, a face with fewer than 3 vertices, a vertex repeated inside a
    /// face, a coordinate that is not finite or beyond [`MAX_COORDINATE`], or
    /// malformed offsets.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{Mesh, glam::DVec3};
    /// let quad = Mesh::new(
    ///     vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y],
    ///     vec![0, 4],
    ///     vec![0, 1, 2, 3],
    /// )?;
    /// assert_eq!(quad.face_count(), 1);
    /// # Ok::<(), meshfilter::MeshError>(())
    /// ```
    pub fn new(
        positions: Vec<DVec3>,
        face_offsets: Vec<u32>,
        face_indices: Vec<u32>,
    ) -> Result<Self, MeshError> {
        if positions.len() >= u32::MAX as usize {
            return Err(MeshError::TooLarge {
                what: "vertices",
                count: positions.len(),
                max: u32::MAX as usize - 1,
            });
        }
        if face_indices.len() > MAX_CORNERS {
            return Err(MeshError::TooLarge {
                what: "face corners",
                count: face_indices.len(),
                max: MAX_CORNERS,
            });
        }
        validate_positions(&positions)?;
        validate_extent(&positions)?;
        if face_offsets.first() != Some(&0) {
            return Err(MeshError::BadOffsets("must start with 0".into()));
        }
        if *face_offsets.last().unwrap_or(&0) as usize != face_indices.len() {
            return Err(MeshError::BadOffsets(format!(
                "last offset must equal the number of corners ({})",
                face_indices.len()
            )));
        }
        if let Some(f) = face_offsets.windows(2).position(|w| w[1] < w[0]) {
            return Err(MeshError::BadOffsets(format!(
                "offset of face {f} decreases"
            )));
        }
        // Validate faces in parallel; report the first bad face, as a serial
        // scan would.
        let n = positions.len();
        let face_ok = |w: &[u32]| {
            let face = &face_indices[w[0] as usize..w[1] as usize];
            if let [a, b, c] = *face {
                // Triangles, nearly every face: branch-free.
                return ((a as usize) < n)
                    & ((b as usize) < n)
                    & ((c as usize) < n)
                    & (a != b)
                    & (b != c)
                    & (a != c);
            }
            face.len() >= 3
                && face.iter().all(|&i| (i as usize) < n)
                && face
                    .iter()
                    .enumerate()
                    .all(|(k, i)| !face[k + 1..].contains(i))
        };
        if let Some(f) = first_failing(face_offsets.len() - 1, |f| face_ok(&face_offsets[f..f + 2]))
        {
            let face = &face_indices[face_offsets[f] as usize..face_offsets[f + 1] as usize];
            validate_face(f, face, n)?;
        }
        Ok(Self {
            positions,
            face_offsets: Arc::new(face_offsets),
            face_indices: Arc::new(face_indices),
        })
    }

    /// Builds a mesh from positions and a list of faces (convenience for tests
    /// and small meshes).
    ///
    /// Shapes: `positions` one per vertex; `faces` one `[u32; K]` per face (for mixed face sizes use [`Mesh::new`]).
    ///
    /// # Errors
    /// As [`Mesh::new`].
    pub fn from_faces<F: AsRef<[u32]>>(
        positions: Vec<DVec3>,
        faces: &[F],
    ) -> Result<Self, MeshError> {
        let mut offsets = Vec::with_capacity(faces.len() + 1);
        let mut indices = Vec::new();
        offsets.push(0u32);
        for f in faces {
            indices.extend_from_slice(f.as_ref());
            if indices.len() > MAX_CORNERS {
                return Err(MeshError::TooLarge {
                    what: "face corners",
                    count: indices.len(),
                    max: MAX_CORNERS,
                });
            }
            offsets.push(indices.len() as u32);
        }
        Self::new(positions, offsets, indices)
    }

    /// A mesh from parts known to be valid: a renumbering of a valid mesh
    /// (see [`crate::mesh::reorder`]), so nothing is checked again.
    pub(crate) fn renumbered(
        positions: Vec<DVec3>,
        face_offsets: Vec<u32>,
        face_indices: Vec<u32>,
    ) -> Self {
        debug_assert_eq!(
            *face_offsets.last().unwrap_or(&0) as usize,
            face_indices.len()
        );
        Self {
            positions,
            face_offsets: Arc::new(face_offsets),
            face_indices: Arc::new(face_indices),
        }
    }

    /// Number of vertices (including unreferenced ones).
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.face_offsets.len() - 1
    }

    /// Vertex positions, one per vertex.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// The vertex cycle of face `f`.
    ///
    /// # Panics
    /// If `f >= face_count()`.
    #[inline]
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_indices[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }

    /// Iterates over the faces' vertex cycles.
    pub fn faces(&self) -> impl ExactSizeIterator<Item = &[u32]> + '_ {
        self.face_offsets
            .windows(2)
            .map(move |w| &self.face_indices[w[0] as usize..w[1] as usize])
    }

    /// Face offsets (length F + 1).
    pub fn face_offsets(&self) -> &[u32] {
        &self.face_offsets
    }

    /// The flat list of face corners.
    pub fn face_indices(&self) -> &[u32] {
        &self.face_indices
    }

    /// The shared face arrays (offsets, indices).
    pub(crate) fn shared_faces(&self) -> (Arc<Vec<u32>>, Arc<Vec<u32>>) {
        (self.face_offsets.clone(), self.face_indices.clone())
    }

    /// True when every face is a triangle.
    pub fn is_triangle_mesh(&self) -> bool {
        self.face_offsets.windows(2).all(|w| w[1] - w[0] == 3)
    }

    /// Returns a copy of this mesh with new positions (same connectivity).
    ///
    /// # Errors
    /// [`MeshError::BadOffsets`] if the count differs, or a coordinate that is
    /// not finite or beyond [`MAX_COORDINATE`].
    pub fn with_positions(&self, positions: Vec<DVec3>) -> Result<Self, MeshError> {
        self.check_new_positions(&positions)?;
        Ok(Self {
            positions,
            face_offsets: self.face_offsets.clone(),
            face_indices: self.face_indices.clone(),
        })
    }

    /// Refuses positions of the wrong count or with a non-finite coordinate.
    fn check_new_positions(&self, positions: &[DVec3]) -> Result<(), MeshError> {
        if positions.len() != self.positions.len() {
            return Err(MeshError::BadOffsets(format!(
                "expected {} positions, got {}",
                self.positions.len(),
                positions.len()
            )));
        }
        validate_positions(positions)
    }

    /// Replaces the positions in place, checking count and coordinates.
    ///
    /// # Errors
    /// As [`Mesh::with_positions`].
    pub fn set_positions(&mut self, positions: Vec<DVec3>) -> Result<(), MeshError> {
        self.check_new_positions(&positions)?;
        self.positions = positions;
        Ok(())
    }

    /// Axis-aligned bounding box `(min, max)` of all vertices; `None` when empty.
    pub fn bounding_box(&self) -> Option<(DVec3, DVec3)> {
        bounds(&self.positions)
    }

    /// Length of the bounding-box diagonal (0 for an empty mesh).
    pub fn bounding_box_diagonal(&self) -> f64 {
        self.bounding_box()
            .map_or(0.0, |(lo, hi)| (hi - lo).length())
    }
}

/// Axis-aligned bounds `(min, max)` of `positions`; `None` when empty.
/// (Minimum and maximum are exact, so the parallel order does not matter.)
fn bounds(positions: &[DVec3]) -> Option<(DVec3, DVec3)> {
    let first = *positions.first()?;
    let join = |(lo, hi): (DVec3, DVec3), (a, b): (DVec3, DVec3)| (lo.min(a), hi.max(b));
    Some(
        positions
            .par_chunks(1 << 14)
            .map(|c| {
                c.iter()
                    .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
            })
            .reduce(|| (first, first), join),
    )
}

/// Smallest size (largest side of the bounding box) a mesh may have, unless
/// all its vertices coincide. Cotangents, areas and normal weights square
/// areas, that is fourth powers of lengths: at a mesh size of 1e-60 with
/// faces a million times smaller still, those stay above 1e-264, far from
/// the double underflow at 2e-308 where they lose their digits (below a mesh
/// size of about 1e-78 they are wrong by percents). No physical unit comes
/// near: the Planck length is 1.6e-35 m.
pub const MIN_EXTENT: f64 = 1e-60;

/// Largest coordinate magnitude a mesh may have. Areas and normal lengths
/// are squared (fourth powers of coordinates, times small constants), so
/// beyond about 1e77 they overflow to infinity and every normal, cotangent
/// and volume would be NaN; 1e75 leaves a margin and is far beyond any real
/// unit (a light year is 1e16 m).
pub const MAX_COORDINATE: f64 = 1e75;

pub(crate) fn validate_positions(positions: &[DVec3]) -> Result<(), MeshError> {
    let in_range = |p: DVec3| p.is_finite() && p.abs().max_element() <= MAX_COORDINATE;
    let Some(first_bad) = first_failing(positions.len(), |v| in_range(positions[v])) else {
        return Ok(());
    };
    for (v, p) in positions.iter().enumerate().skip(first_bad) {
        for (axis, value) in [('x', p.x), ('y', p.y), ('z', p.z)] {
            if !value.is_finite() {
                return Err(MeshError::NonFiniteCoordinate {
                    vertex: v,
                    axis,
                    value,
                });
            }
            if value.abs() > MAX_COORDINATE {
                return Err(MeshError::CoordinateOutOfRange {
                    vertex: v,
                    axis,
                    value,
                    limit: MAX_COORDINATE,
                });
            }
        }
    }
    Ok(())
}

/// Refuses a mesh smaller than [`MIN_EXTENT`] whose vertices do not all
/// coincide.
fn validate_extent(positions: &[DVec3]) -> Result<(), MeshError> {
    let extent = bounds(positions).map_or(0.0, |(lo, hi)| (hi - lo).max_element());
    if extent > 0.0 && extent < MIN_EXTENT {
        return Err(MeshError::TooSmall {
            extent,
            limit: MIN_EXTENT,
        });
    }
    Ok(())
}

/// The first index in `0..len` for which `ok` is false, checked in
/// parallel over large chunks (per-item parallel iterators cost more than the
/// check itself).
fn first_failing(len: usize, ok: impl Fn(usize) -> bool + Sync) -> Option<usize> {
    const CHUNK: usize = 1 << 16;
    (0..len.div_ceil(CHUNK))
        .into_par_iter()
        .find_map_first(|c| (c * CHUNK..len.min((c + 1) * CHUNK)).find(|&i| !ok(i)))
}

/// Checks one face: degree ≥ 3, indices in range, no repeated vertex.
pub(crate) fn validate_face(f: usize, face: &[u32], vertex_count: usize) -> Result<(), MeshError> {
    if face.len() < 3 {
        return Err(MeshError::TooFewVertices {
            face: f,
            count: face.len(),
        });
    }
    for &i in face {
        if i as usize >= vertex_count {
            return Err(MeshError::IndexOutOfRange {
                face: f,
                index: i as i64,
                vertex_count,
            });
        }
    }
    // Faces are short: a quadratic scan beats hashing for all practical degrees.
    for (k, &i) in face.iter().enumerate() {
        if face[k + 1..].contains(&i) {
            return Err(MeshError::RepeatedVertex { face: f, vertex: i });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_beyond_the_supported_range_are_rejected() {
        let tri = [[0u32, 1, 2]];
        let at = |x: f64| vec![DVec3::ZERO, DVec3::new(x, 0.0, 0.0), DVec3::Y];
        assert!(Mesh::from_faces(at(MAX_COORDINATE), &tri).is_ok());
        let err = Mesh::from_faces(at(-1e76), &tri).unwrap_err();
        assert!(matches!(
            err,
            MeshError::CoordinateOutOfRange {
                vertex: 1,
                axis: 'x',
                ..
            }
        ));
        let mesh = Mesh::from_faces(at(1.0), &tri).unwrap();
        assert!(mesh.with_positions(at(1e80)).is_err());
    }

    #[test]
    fn meshes_smaller_than_the_supported_size_are_rejected() {
        let tri = [[0u32, 1, 2]];
        let scaled = |s: f64| vec![DVec3::ZERO, DVec3::X * s, DVec3::Y * s];
        assert!(Mesh::from_faces(scaled(MIN_EXTENT), &tri).is_ok());
        let err = Mesh::from_faces(scaled(1e-80), &tri).unwrap_err();
        assert!(matches!(err, MeshError::TooSmall { extent, .. } if extent == 1e-80));
        assert!(err.to_string().contains("1e-60"), "{err}");
        // Far from the origin, the size is what counts, not the coordinates.
        let far = vec![DVec3::splat(1e-90), DVec3::X, DVec3::Y];
        assert!(Mesh::from_faces(far, &tri).is_ok());
        // All vertices at one point: no size, accepted (every face degenerate).
        assert!(Mesh::from_faces(vec![DVec3::ONE; 3], &tri).is_ok());
    }

    fn tri() -> Vec<DVec3> {
        vec![DVec3::ZERO, DVec3::X, DVec3::Y]
    }

    #[test]
    fn errors_name_the_element() {
        assert_eq!(
            Mesh::from_faces(tri(), &[[0u32, 1, 3]]).unwrap_err(),
            MeshError::IndexOutOfRange {
                face: 0,
                index: 3,
                vertex_count: 3
            }
        );
        assert_eq!(
            Mesh::from_faces(tri(), &[vec![0u32, 1]]).unwrap_err(),
            MeshError::TooFewVertices { face: 0, count: 2 }
        );
        assert_eq!(
            Mesh::from_faces(tri(), &[[0u32, 1, 2], [0, 1, 1]]).unwrap_err(),
            MeshError::RepeatedVertex { face: 1, vertex: 1 }
        );
        let mut p = tri();
        p[2].y = f64::NAN;
        assert!(matches!(
            Mesh::from_faces(p, &[[0u32, 1, 2]]).unwrap_err(),
            MeshError::NonFiniteCoordinate {
                vertex: 2,
                axis: 'y',
                ..
            }
        ));
    }

    #[test]
    fn unreferenced_vertices_are_kept() {
        let mut p = tri();
        p.push(DVec3::splat(5.0));
        let m = Mesh::from_faces(p, &[[0u32, 1, 2]]).unwrap();
        assert_eq!(m.vertex_count(), 4);
        assert_eq!(m.face(0), &[0, 1, 2]);
    }
}
