//! Tests that run the built `meshfilter` binary: exit codes, messages,
//! files. One test binary, one module per command (like ripgrep's
//! `tests/`), sharing the helpers of `common`.

mod auto;
mod batch;
mod behaviour_lock;
mod common;
mod convert;
mod demo;
mod denoise;
mod docs;
mod errors;
mod flips;
mod hardening;
mod help;
mod info;
mod integrate;
mod knob_defaults;
mod layouts;
mod normals;
mod reliability;
mod render;
mod smooth;
mod spectrum;
mod studio;
mod studio_fuzz;
mod subdivide;
mod threads;
mod tiles;
