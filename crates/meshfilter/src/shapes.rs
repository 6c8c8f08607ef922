//! Generated meshes: deterministic shapes for tests, benchmarks and the demo.
//!
//! Each shape is built in code (no files), consistently oriented with
//! outward normals. Sizes are exact functions of the parameters, so a bench
//! on `torus(1000, 1000)` always means 10⁶ vertices and 2·10⁶ triangles.

use crate::mesh::Mesh;
use glam::DVec3;
use std::f64::consts::TAU;

/// A torus of `major × minor` vertices (major radius 1, minor radius 0.35),
/// split into `2 · major · minor` triangles.
///
/// # Panics
/// If `major < 3` or `minor < 3`.
pub fn torus(major: usize, minor: usize) -> Mesh {
    assert!(
        major >= 3 && minor >= 3,
        "a torus needs at least 3 × 3 vertices"
    );
    let (big_r, small_r) = (1.0, 0.35);
    let mut p = Vec::with_capacity(major * minor);
    for i in 0..major {
        let u = TAU * i as f64 / major as f64;
        for j in 0..minor {
            let v = TAU * j as f64 / minor as f64;
            let ring = big_r + small_r * v.cos();
            p.push(DVec3::new(
                ring * u.cos(),
                ring * u.sin(),
                small_r * v.sin(),
            ));
        }
    }
    let id = |i: usize, j: usize| ((i % major) * minor + (j % minor)) as u32;
    let mut faces = Vec::with_capacity(2 * major * minor);
    for i in 0..major {
        for j in 0..minor {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    Mesh::from_faces(p, &faces).expect("torus is valid")
}

/// A flat `nx × ny`-vertex grid on the unit square in the z = 0 plane,
/// triangulated, with one boundary loop.
///
/// # Panics
/// If `nx < 2` or `ny < 2`.
pub fn grid(nx: usize, ny: usize) -> Mesh {
    assert!(nx >= 2 && ny >= 2, "a grid needs at least 2 × 2 vertices");
    let mut p = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            p.push(DVec3::new(
                i as f64 / (nx - 1) as f64,
                j as f64 / (ny - 1) as f64,
                0.0,
            ));
        }
    }
    let id = |i: usize, j: usize| (j * nx + i) as u32;
    let mut faces = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::from_faces(p, &faces).expect("grid is valid")
}

/// An open, bumpy square patch with irregular edge lengths, in the spirit
/// of the paper's Fig. 1: an `n × n` grid over [−1, 1]² whose spacing grows
/// 3.5× from the centre outwards (x = u(0.55 + 0.45u²)), interior vertices
/// jittered by up to a quarter of the local spacing (deterministically),
/// lifted onto the smooth dome-shaped height field (y up)
/// y = 0.5 (1 − (x² + z²)/2) + 0.25 exp(−((x − 0.3)² + (z + 0.2)²)/0.1).
///
/// # Panics
/// If `n < 3`.
pub fn bumpy_patch(n: usize) -> Mesh {
    assert!(n >= 3, "a patch needs at least 3 × 3 vertices");
    let map = |u: f64| u * (0.55 + 0.45 * u * u);
    let hash = |k: usize| {
        let mut z = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xA5A5_5A5A;
        z = (z ^ (z >> 29)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z ^= z >> 32;
        (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let step = 2.0 / (n - 1) as f64;
    let mut p = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (mut u, mut v) = (-1.0 + i as f64 * step, -1.0 + j as f64 * step);
            if i > 0 && i + 1 < n && j > 0 && j + 1 < n {
                u += 0.5 * step * hash(2 * (j * n + i));
                v += 0.5 * step * hash(2 * (j * n + i) + 1);
            }
            let (x, z) = (map(u), map(v));
            let y = 0.5 * (1.0 - 0.5 * (x * x + z * z))
                + 0.25 * (-((x - 0.3).powi(2) + (z + 0.2).powi(2)) / 0.1).exp();
            p.push(DVec3::new(x, y, z));
        }
    }
    let id = |i: usize, j: usize| (j * n + i) as u32;
    let mut faces = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            // Wound so that the normals point up (+y).
            if (i + j) % 2 == 0 {
                faces.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
                faces.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            } else {
                faces.push([id(i, j), id(i, j + 1), id(i + 1, j)]);
                faces.push([id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)]);
            }
        }
    }
    Mesh::from_faces(p, &faces).expect("patch is valid")
}

/// An icosphere: the icosahedron with each triangle split `level` times
/// into four, vertices projected on the unit sphere.
/// It has `10 · 4^level + 2` vertices.
pub fn icosphere(level: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut p: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|a| DVec3::from_array(*a).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid = std::collections::HashMap::new();
        let mut midpoint = |a: u32, b: u32, p: &mut Vec<DVec3>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                p.push(((p[a as usize] + p[b as usize]) * 0.5).normalize());
                (p.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut p);
            let bc = midpoint(b, c, &mut p);
            let ca = midpoint(c, a, &mut p);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh::from_faces(p, &faces).expect("icosphere is valid")
}

/// The cube `[-1, 1]³` as six quads.
pub fn cube() -> Mesh {
    let p = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            )
        })
        .collect();
    let faces = [
        [0u32, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    Mesh::from_faces(p, &faces).expect("cube is valid")
}

/// `mesh` with its vertices and faces renumbered in a pseudo-random order
/// (deterministic for a `seed`), corners kept in their cyclic order: the
/// same surface as many scanned or merged files store it. For tests of order
/// independence and for benchmarks.
///
/// # Examples
/// ```
/// use meshfilter::shapes;
/// let torus = shapes::torus(12, 8);
/// let scrambled = shapes::shuffled(&torus, 7);
/// assert_eq!(scrambled.vertex_count(), torus.vertex_count());
/// assert_ne!(scrambled.positions(), torus.positions());
/// ```
pub fn shuffled(mesh: &Mesh, seed: u64) -> Mesh {
    let n = mesh.vertex_count();
    // xorshift64; the state must not be 0.
    let mut state = seed ^ 0x9E37_79B9_7F4A_7C15;
    let mut next = |bound: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % bound as u64) as usize
    };
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, next(i + 1));
    }
    let mut new_index = vec![0u32; n];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new as u32;
    }
    let positions = order.iter().map(|&old| mesh.positions()[old]).collect();
    let mut faces: Vec<Vec<u32>> = mesh
        .faces()
        .map(|f| f.iter().map(|&v| new_index[v as usize]).collect())
        .collect();
    for i in (1..faces.len()).rev() {
        faces.swap(i, next(i + 1));
    }
    Mesh::from_faces(positions, &faces).expect("a renumbering of a valid mesh is valid")
}

/// `mesh` with every polygon split into a fan of triangles around its first
/// corner (same vertices; a triangle mesh is returned as it is).
pub fn fan_triangulated(mesh: &Mesh) -> Mesh {
    let faces: Vec<[u32; 3]> = mesh
        .faces()
        .flat_map(|f| (1..f.len() - 1).map(move |k| [f[0], f[k], f[k + 1]]))
        .collect();
    Mesh::from_faces(mesh.positions().to_vec(), &faces).expect("fans of a valid mesh are valid")
}

/// A flat disk of `n` triangles around one vertex (vertex 0, valence `n`):
/// the fan-triangulated cap of a CAD cylinder, at its extreme.
pub fn fan(n: usize) -> Mesh {
    let mut p = vec![DVec3::ZERO];
    p.extend((0..n).map(|k| {
        let t = TAU * k as f64 / n as f64;
        DVec3::new(t.cos(), t.sin(), 0.0)
    }));
    let faces: Vec<[u32; 3]> = (0..n)
        .map(|k| [0, 1 + k as u32, 1 + ((k + 1) % n) as u32])
        .collect();
    Mesh::from_faces(p, &faces).expect("a fan is a valid mesh")
}
