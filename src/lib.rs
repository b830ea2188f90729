//! `rnnik`: the facade crate. It re-exports [`rnnik_core`] and owns the workspace's integration
//! tests (`tests/`) and criterion benches (`benches/`).
pub use rnnik_core::*;
