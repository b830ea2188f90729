//! The projection recurrent neural network (paper eq. 18 with a box): its right-hand side,
//! residual and linearisation, behind the equations interface the integrators see.

mod equations;
mod projection;

pub use equations::Equations;
pub use projection::{Linearization, Network};
