//! Test meshes for the benches.
pub mod meshes;
