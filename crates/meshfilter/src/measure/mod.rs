//! Measuring results (docs/DESIGN.md §6): [`metrics`] against a ground
//! truth with the same vertices (normal angle error, E_v, volume change,
//! tangential drift), [`closest`] points on a triangle mesh, and [`noise`],
//! the deterministic synthetic noise of the experiments. Uses [`crate::mesh`]
//! only.

pub mod closest;
pub mod metrics;
pub mod noise;
