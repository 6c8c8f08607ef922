//! # meshfilter
//!
//! Laplacian and linear anisotropic mesh filtering after G. Taubin, *Linear
//! Anisotropic Mesh Filtering* (IBM Research Report RC22213, 2001).
//!
//! The pipeline: a [`Mesh`] (positions + polygon faces) → its [`Topology`]
//! (edges, vertex graph, dual graph, boundaries) → [`geometry`] (normals,
//! areas, lengths) → Laplacian operators and filters that smooth signals on
//! those graphs. The library does no I/O and prints nothing; file formats live
//! in the `meshfilter-io` crate and the command line in `meshfilter-cli`.
//!
//! ```
//! use meshfilter::{Mesh, Topology, geometry, glam::DVec3};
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
pub mod closest;
pub mod constraints;
pub mod creases;
pub mod denoise;
pub mod dual;
pub mod error;
pub mod exp;
pub mod filter;
pub mod geometry;
pub mod graph;
pub mod integrate;
pub mod laplacian;
pub mod mesh;
pub mod metrics;
pub mod noise;
pub mod orientation;
pub mod reduce;
pub mod reorder;
pub mod shapes;
pub mod smooth;
pub mod sparse;
pub mod spectral;
pub mod subdivide;
pub mod topology;
mod vector_solve;

pub use error::{Error, MeshError, Result};
pub use faer;
pub use glam;
pub use graph::Csr;
pub use mesh::Mesh;
pub use topology::{EdgeKind, Topology};
