//! The projection recurrent neural network (paper eq. 18 with a box): its right-hand side,
//! residual and linearisation.

mod projection;

pub use projection::{Linearization, Network};
