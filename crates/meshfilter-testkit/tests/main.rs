//! Integration tests on the real meshes of `../shared/meshes` (one binary).

mod denoise;
mod io_roundtrip;
mod normals;
mod smoothing;
mod spectrum;
mod topology;
