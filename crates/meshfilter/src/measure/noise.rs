//! Deterministic synthetic noise for experiments: Gaussian displacements of
//! vertex positions, along the vertex normals or in random directions,
//! optionally impulsive (only a fraction of the vertices moved).
//!
//! Random numbers come from SplitMix64 (one stream per vertex, keyed by the
//! seed and the vertex index, so the result does not depend on threads)
//! and the Box–Muller transform.

use crate::error::{invalid, Num, Result};
use crate::mesh::geometry::{face_normals, mean_edge_length, vertex_normals};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Direction of the displacements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NoiseDirection {
    /// Along the vertex normal (0 where the normal is 0).
    #[default]
    Normal,
    /// Independent Gaussian on each coordinate.
    Random,
}

/// SplitMix64 step.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform number in (0, 1].
fn uniform(state: &mut u64) -> f64 {
    ((splitmix(state) >> 11) as f64 + 1.0) / (1u64 << 53) as f64
}

/// A standard normal number (Box–Muller).
fn gaussian(state: &mut u64) -> f64 {
    let (u, v) = (uniform(state), uniform(state));
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Returns noisy positions: σ = `sigma` × the mean edge length.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for a negative or non-finite σ, or an
/// impulsive fraction outside (0, 1].
pub fn add_noise(
    mesh: &Mesh,
    topology: &Topology,
    sigma: f64,
    direction: NoiseDirection,
    impulsive: Option<f64>,
    seed: u64,
) -> Result<Vec<DVec3>> {
    if !(sigma >= 0.0 && sigma.is_finite()) {
        return Err(invalid(
            "sigma",
            format!("must be ≥ 0 and finite, got {}", Num(sigma)),
        ));
    }
    if let Some(f) = impulsive {
        if !(f > 0.0 && f <= 1.0) {
            return Err(invalid(
                "impulsive fraction",
                format!("must be in (0, 1], got {}", Num(f)),
            ));
        }
    }
    let scale = sigma * mean_edge_length(topology, mesh.positions());
    let normals = match direction {
        NoiseDirection::Normal => vertex_normals(topology, &face_normals(mesh)),
        NoiseDirection::Random => Vec::new(),
    };
    Ok(mesh
        .positions()
        .par_iter()
        .enumerate()
        .map(|(v, &p)| {
            let mut state = seed ^ (v as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93);
            splitmix(&mut state);
            if let Some(f) = impulsive {
                if uniform(&mut state) > f {
                    return p;
                }
            }
            match direction {
                NoiseDirection::Normal => p + scale * gaussian(&mut state) * normals[v],
                NoiseDirection::Random => {
                    p + scale
                        * DVec3::new(
                            gaussian(&mut state),
                            gaussian(&mut state),
                            gaussian(&mut state),
                        )
                }
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn deterministic_scaled_and_impulsive() {
        let m = shapes::icosphere(3);
        let t = Topology::new(&m);
        let a = add_noise(&m, &t, 0.3, NoiseDirection::Normal, None, 5).unwrap();
        assert_eq!(
            a,
            add_noise(&m, &t, 0.3, NoiseDirection::Normal, None, 5).unwrap()
        );
        assert_ne!(
            a,
            add_noise(&m, &t, 0.3, NoiseDirection::Normal, None, 6).unwrap()
        );
        let mel = mean_edge_length(&t, m.positions());
        let d: Vec<f64> = a
            .iter()
            .zip(m.positions())
            .map(|(p, q)| (*p - *q).length())
            .collect();
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        assert!((rms / mel - 0.3).abs() < 0.03, "rms {rms} vs {}", 0.3 * mel);
        // Along the normals: the displacement is (nearly) radial on a sphere.
        for (p, q) in a.iter().zip(m.positions()) {
            let d = *p - *q;
            assert!(d.cross(q.normalize()).length() <= 1e-2 * d.length());
        }
        let imp = add_noise(&m, &t, 0.3, NoiseDirection::Random, Some(0.1), 1).unwrap();
        let moved = imp
            .iter()
            .zip(m.positions())
            .filter(|(p, q)| p != q)
            .count();
        assert!(
            (moved as f64 / m.vertex_count() as f64 - 0.1).abs() < 0.03,
            "{moved}"
        );
        assert!(add_noise(&m, &t, -1.0, NoiseDirection::Normal, None, 1).is_err());
        assert!(add_noise(&m, &t, 0.1, NoiseDirection::Normal, Some(0.0), 1).is_err());
    }
}
