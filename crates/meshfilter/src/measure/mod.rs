//! Measuring results (docs/DESIGN.md §6): [`metrics`] against a ground
//! truth with the same vertices (normal angle error, E_v, volume change,
//! tangential drift), [`closest`] points on a triangle mesh, [`noise`],
//! the deterministic synthetic noise of the experiments, and [`noise_level`],
//! the noise measured on a mesh without a ground truth. Uses [`crate::mesh`]
//! only.

pub mod closest;
pub mod metrics;
pub mod noise;
pub mod noise_level;
