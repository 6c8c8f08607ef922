//! Shape design and resampling (paper §12): linear [`subdivide`]sion (Fig.
//! 11) and the [`dual`] mesh with its resampling. Uses [`crate::mesh`] and
//! the operators of [`crate::laplacian`].

pub mod dual;
pub mod subdivide;
