//! # meshfilter
//!
//! Laplacian and linear anisotropic mesh filtering after G. Taubin, *Linear
//! Anisotropic Mesh Filtering* (IBM Research Report RC22213, 2001).
//!
//! The pipeline: a [`Mesh`] (positions + polygon faces) → its [`Topology`]
//! (edges, vertex graph, dual graph, boundaries) → [`mesh::geometry`] (normals,
//! areas, lengths) → Laplacian operators and filters that smooth signals on
//! those graphs. The library does no I/O and prints nothing; file formats live
//! in the `meshfilter-io` crate and the command line in `meshfilter-cli`.
//!
//! | module | paper | what it holds | may use |
//! |---|---|---|---|
//! | [`mesh`] | §1–2 | the mesh, topology, graphs, geometry, orientation, renumbering | `error` |
//! | [`laplacian`] | §3, §6–9 | the operators: isotropic, anisotropic 3×3, on the sphere (uniform, bilateral, guided weights); constraints and creases | `mesh`, `filter` (schedules) |
//! | [`filter`] | §4–5 | FIR schedules (Laplacian, Taubin λ\|μ, windowed sinc) and the one smoothing loop | `laplacian` (the step an operator takes), `cancel` |
//! | [`integrate`] | §7, §10 | phase 2: steps, Sun's update, ψ minimised exactly (Cholesky, CG) | `mesh`, `laplacian`, `filter`, `cancel` |
//! | [`denoise`] | §5, §11 | request → plan (presets, auto, scale choice) → run | all of the above |
//! | [`spectral`] | §4, §10 | eigenvalues and eigenvectors of the operators | `mesh`, `laplacian`, `filter`, `integrate` |
//! | [`measure`] | — | metrics against a ground truth, closest points, synthetic noise | `mesh` |
//! | [`design`] | §12 | subdivision and the dual mesh | `mesh`, `filter`, `integrate` |
//! | [`shapes`] | — | generated meshes for tests, benchmarks and the demo | `mesh` |
//! | [`cancel`], [`error`] | — | stopping a run from outside; the error types | — |
//!
//! ```
//! use meshfilter::{Mesh, Topology, mesh::geometry, glam::DVec3};
//! let mesh = Mesh::from_faces(
//!     vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
//!     &[[0u32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
//! )?;
//! let topology = Topology::new(&mesh);
//! assert!(topology.is_closed());
//! assert_eq!(topology.euler_characteristic(), 2);
//! let normals = geometry::face_normals(&mesh);
//! assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-12));
//! # Ok::<(), meshfilter::MeshError>(())
//! ```

pub mod cancel;
pub mod denoise;
pub mod design;
pub mod error;
pub mod filter;
pub mod integrate;
pub mod laplacian;
pub mod measure;
pub mod mesh;
pub mod shapes;
pub mod spectral;

pub use error::{Error, MeshError, Result};
pub use faer;
pub use glam;
pub use mesh::graph::Csr;
pub use mesh::topology::{EdgeKind, Topology};
pub use mesh::Mesh;
