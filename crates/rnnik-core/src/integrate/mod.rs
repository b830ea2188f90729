//! Adaptive integrators for the network, behind one trait: explicit Dormand-Prince 5(4) and a
//! linearly implicit (Rosenbrock) method for the stiff case.

mod dopri5;
mod rosenbrock;
mod settings;
mod statistics;
mod stop;

pub use dopri5::Dopri5;
pub use rosenbrock::Rosenbrock;

pub use settings::{AnyIntegrator, IntegratorKind, IntegratorSettings};
pub use statistics::{Statistics, StopReason};
pub use stop::{SINGULAR_RATIO, StopTest, Tolerances};

use nalgebra::DVector;

use crate::Real;
use crate::network::Equations;
use crate::problem::Evaluation;

/// An adaptive integrator of a projected dynamical system that steps until the caller's stop
/// test says stop, or its own step control fails.
///
/// It sees the system only through [`Equations`]: the right-hand side, its residual and merit,
/// the projection, and the linearisation an [`Evaluation`] holds (task Jacobian, constraint
/// gradients); it never reads kinematics or the problem, and what a converged state is comes
/// from the [`StopTest`] it is handed. A new integrator is a new file here and one row in the
/// table of [`IntegratorKind`] (`settings.rs`); the solver and its workspace do not change.
///
/// Contract: on entry `z` lies in the feasible set; on return `z` is the final state (still
/// inside), `eval` holds the system evaluated at it and `dz` the right-hand side there, so the
/// caller reads the diagnostics without evaluating again. Buffers are sized for one state
/// dimension ([`Integrator::resize`]) and reused; a run does not allocate.
pub trait Integrator: Send + std::fmt::Debug {
    /// Sizes the buffers for a state of dimension `dof + constraints`.
    fn resize(&mut self, dof: usize, constraints: usize);

    /// Forgets what carries over from one run to the next (a step size): a cold solve then
    /// depends on its inputs alone.
    fn reset(&mut self);

    /// The step size (network time, s) the next run would start with, carried over from the
    /// last one; `None` when it would choose its own (after [`Integrator::reset`]).
    fn carried_step(&self) -> Option<Real> {
        None
    }

    /// Makes the next run start with a step of `step` (network time, s), or, with `None`,
    /// choose its own as after [`Integrator::reset`]. With [`Integrator::carried_step`] a
    /// caller can run something else in between and then resume where a track was.
    fn carry_step(&mut self, step: Option<Real>) {
        if step.is_none() {
            self.reset();
        }
    }

    /// The largest network scaling `alpha` the method is built for: the caller integrates the
    /// network with its `alpha` capped at this (every `alpha` has the same equilibria).
    fn max_alpha(&self) -> Real {
        Real::INFINITY
    }

    /// Integrates from `z` until `stop` says so or the step control fails. `settings` gives
    /// the step control's tolerances (`rtol`, `atol`, `min_step`).
    #[allow(clippy::too_many_arguments)]
    fn integrate<E: Equations + ?Sized, S: StopTest + ?Sized>(
        &mut self,
        equations: &E,
        eval: &mut Evaluation,
        z: &mut DVector<Real>,
        dz: &mut DVector<Real>,
        settings: &IntegratorSettings,
        stop: &S,
        stats: &mut Statistics,
    ) -> StopReason;
}
