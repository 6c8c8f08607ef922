//! Library integration tests on the real meshes of `tests/data/meshes` (one binary).

mod denoise;
mod dual;
mod guided;
mod noise_level;
mod normals;
mod scale;
mod smoothing;
mod solve;
mod spectrum;
mod strength;
mod topology;
