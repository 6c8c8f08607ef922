//! Crease edges (paper §1.2; docs/DESIGN.md §4): detected by dihedral
//! angle on pre-filtered normals, or given as vertex pairs. A crease cuts
//! the neighbourhoods of [`crate::laplacian::constraints`] (vertices smoothed along
//! it as along a curve) and the sphere filter's dual graph (normals not
//! averaged across it).
//!
//! Detection filters the face normals first, with the sphere Laplacian of
//! [`crate::laplacian::sphere`] and the smoothing loop of
//! [`crate::filter::smooth`]; this module sits above both and above
//! [`crate::laplacian::constraints`], which only consumes the crease mask.

use crate::error::{invalid, Result};
use crate::laplacian::constraints::FaceConstraints;
use crate::mesh::geometry::face_normals;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Sphere steps of [`crease_normals`]: enough to take the noise of a scan
/// out of the dihedral angles, few enough to keep a crease's.
pub const CREASE_PREFILTER_STEPS: usize = 20;

/// The face normals creases are detected on: the mesh's face normals after
/// [`CREASE_PREFILTER_STEPS`] steps of bilateral normal filtering (each
/// normal replaced by its edge neighbours' mean, weighted by area, distance
/// and normal similarity; Zheng et al. 2011). On a noisy mesh the raw
/// dihedral angles are mostly noise, so thresholding them marks the noise
/// as creases; the bilateral range kernel removes the noise and keeps the
/// large angles of real creases.
pub fn crease_normals(mesh: &Mesh, topology: &Topology) -> Result<Vec<DVec3>> {
    use crate::laplacian::sphere::{
        FaceNeighbours, NormalWeights, SphereLaplacian, DEFAULT_SIGMA_S,
    };
    let mut op = SphereLaplacian::new(
        mesh,
        topology,
        NormalWeights::Bilateral {
            sigma_c: None,
            sigma_s: DEFAULT_SIGMA_S,
        },
        FaceNeighbours::Edge,
        &FaceConstraints::none(),
    )?;
    let filter = crate::filter::Filter::laplacian(1.0, CREASE_PREFILTER_STEPS)?;
    let normals = face_normals(mesh);
    crate::filter::smooth::filtered(&mut op, &normals, &filter, Default::default(), &mut |_| {})
}

/// Crease edges by dihedral angle: a regular edge is a crease when the angle
/// between its two faces' normals exceeds `angle_degrees`, measured on the
/// pre-filtered normals of [`crease_normals`] (so that noise is not taken
/// for creases). Edges next to a degenerate face (normal 0) are never
/// creases.
///
/// # Errors
/// [`Error::InvalidParameter`](crate::Error::InvalidParameter) unless `0 ≤ angle_degrees ≤ 180`.
pub fn creases_by_angle(mesh: &Mesh, topology: &Topology, angle_degrees: f64) -> Result<Vec<bool>> {
    if !(0.0..=180.0).contains(&angle_degrees) {
        return Err(invalid(
            "crease angle",
            format!("{angle_degrees}° is outside 0..=180"),
        ));
    }
    let normals = crease_normals(mesh, topology)?;
    let cos_limit = angle_degrees.to_radians().cos();
    let ef = topology.edge_faces();
    Ok((0..topology.edges().len())
        .map(|e| {
            let fs = ef.row(e);
            if fs.len() != 2 {
                return false;
            }
            let (a, b) = (normals[fs[0] as usize], normals[fs[1] as usize]);
            a != DVec3::ZERO && b != DVec3::ZERO && a.dot(b) < cos_limit
        })
        .collect())
}

/// Crease edges from vertex pairs.
///
/// Shapes: `pairs` are vertex index pairs; the result has one flag per edge of `topology`.
///
/// # Errors
/// [`Error::InvalidParameter`](crate::Error::InvalidParameter) naming the first pair that is not an edge.
pub fn creases_from_pairs(topology: &Topology, pairs: &[(usize, usize)]) -> Result<Vec<bool>> {
    let mut mask = vec![false; topology.edges().len()];
    let n = topology.vertex_count();
    for (k, &(a, b)) in pairs.iter().enumerate() {
        let e = (a < n && b < n)
            .then(|| topology.find_edge(a as u32, b as u32))
            .flatten()
            .ok_or_else(|| {
                invalid(
                    "crease edge",
                    format!("pair {k} ({a}, {b}) is not an edge of the mesh"),
                )
            })?;
        mask[e as usize] = true;
    }
    Ok(mask)
}

/// The crease-edge mask of `--crease-angle` and `--creases`: the edges
/// above `angle_degrees` ([`creases_by_angle`]) and the `pairs`
/// ([`creases_from_pairs`]), their union; empty when neither is given.
///
/// # Errors
/// As [`creases_by_angle`] and [`creases_from_pairs`].
pub fn crease_mask(
    mesh: &Mesh,
    topology: &Topology,
    angle_degrees: Option<f64>,
    pairs: &[(usize, usize)],
) -> Result<Vec<bool>> {
    if angle_degrees.is_none() && pairs.is_empty() {
        return Ok(Vec::new());
    }
    let mut creases = vec![false; topology.edges().len()];
    if let Some(angle) = angle_degrees {
        let by_angle = creases_by_angle(mesh, topology, angle)?;
        creases.iter_mut().zip(by_angle).for_each(|(c, b)| *c |= b);
    }
    if !pairs.is_empty() {
        let given = creases_from_pairs(topology, pairs)?;
        creases.iter_mut().zip(given).for_each(|(c, b)| *c |= b);
    }
    Ok(creases)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::smooth::{apply_filter, LoopOptions};
    use crate::filter::Filter;
    use crate::laplacian::sphere::{
        FaceNeighbours, NormalWeights, SphereLaplacian, DEFAULT_SIGMA_S,
    };
    use crate::shapes;

    #[test]
    fn cube_with_creases_cut_keeps_its_normals_exactly() {
        let weights = [
            NormalWeights::Uniform,
            NormalWeights::Area,
            NormalWeights::Bilateral {
                sigma_c: None,
                sigma_s: DEFAULT_SIGMA_S,
            },
        ];
        for mesh in [shapes::cube(), shapes::fan_triangulated(&shapes::cube())] {
            let t = Topology::new(&mesh);
            let creases = creases_by_angle(&mesh, &t, 45.0).unwrap();
            assert_eq!(creases.iter().filter(|&&c| c).count(), 12);
            let c = FaceConstraints::none().with_creases(creases);
            let n = face_normals(&mesh);
            for w in weights {
                for nb in [FaceNeighbours::Edge, FaceNeighbours::Vertex] {
                    let mut op = SphereLaplacian::new(&mesh, &t, w, nb, &c).unwrap();
                    for f in [
                        Filter::laplacian(0.5, 100).unwrap(),
                        Filter::taubin(0.6307, -0.6732, 100).unwrap(),
                    ] {
                        let mut x = n.clone();
                        apply_filter(&mut op, &mut x, &f, LoopOptions::default(), &mut |_| {})
                            .unwrap();
                        assert_eq!(x, n, "{w:?} {nb:?}");
                    }
                }
            }
        }
    }
}
