//! Adaptive integrators for the network, behind one trait: explicit Dormand-Prince 5(4) and a
//! linearly implicit (Rosenbrock) method for the stiff case.

mod dopri5;
mod rosenbrock;
mod settings;
mod statistics;

pub use dopri5::Dopri5;
pub use rosenbrock::Rosenbrock;

pub use settings::{IntegratorKind, IntegratorSettings};
pub use statistics::{Statistics, StopReason};

use nalgebra::DVector;

use crate::Real;
use crate::network::Network;
use crate::problem::Evaluation;

/// An adaptive integrator of the network's ODE that runs until a stop criterion holds.
///
/// It sees the problem only through the network: the right-hand side, its residual and merit, and
/// the linearisation an [`Evaluation`] holds (task Jacobian, gradient, constraint values and
/// gradients, the box); it never reads kinematics. A new integrator is a new file here, a variant
/// of [`IntegratorKind`] and a line in [`IntegratorKind::build`]; the solver and its workspace do
/// not change.
///
/// Contract: on entry `z` lies in Omega x R+^m; on return `z` is the final state (still inside),
/// `eval` holds the problem evaluated at it and `dz` the right-hand side there, so the caller
/// reads the diagnostics without evaluating again. Buffers are sized for one state dimension
/// ([`Integrator::resize`]) and reused; a run does not allocate.
pub trait Integrator: Send + std::fmt::Debug {
    /// The name used to select it (`"dopri5"`, `"rosenbrock"`).
    fn name(&self) -> &'static str;

    /// Sizes the buffers for a state of dimension `n + m`.
    fn resize(&mut self, dof: usize, constraints: usize);

    /// Forgets what carries over from one run to the next (a step size): a cold solve then
    /// depends on its inputs alone.
    fn reset(&mut self);

    /// Integrates from `z` until converged, at an equilibrium, or at a cap.
    fn integrate(
        &mut self,
        network: &Network<'_>,
        eval: &mut Evaluation,
        z: &mut DVector<Real>,
        dz: &mut DVector<Real>,
        settings: &IntegratorSettings,
        stats: &mut Statistics,
    ) -> StopReason;
}

/// The stop test after an accepted step: `None` to go on.
#[inline]
pub(crate) fn check_stop(
    network: &Network<'_>,
    eval: &Evaluation,
    dz: &DVector<Real>,
    settings: &IntegratorSettings,
    stats: &Statistics,
) -> Option<StopReason> {
    if network.residual(dz) <= settings.tol {
        let reached =
            eval.position_error() <= settings.position_tol && eval.orientation_error() <= settings.orientation_tol;
        return Some(if reached { StopReason::Converged } else { StopReason::Equilibrium });
    }
    check_caps(network, settings, stats)
}

/// The caps on steps (accepted plus rejected) and right-hand-side evaluations, and the
/// cancellation flag every [`crate::cancel::CHECK_EVERY`] steps: `None` to go on.
#[inline]
pub(crate) fn check_caps(
    network: &Network<'_>,
    settings: &IntegratorSettings,
    stats: &Statistics,
) -> Option<StopReason> {
    let taken = stats.steps + stats.rejected;
    if taken % crate::cancel::CHECK_EVERY == 0
        && let Some(cancel) = network.cancel
        && cancel.is_cancelled()
    {
        return Some(StopReason::Cancelled);
    }
    if taken >= settings.max_steps {
        Some(StopReason::StepCap)
    } else if stats.rhs_evals >= settings.max_rhs_evals {
        Some(StopReason::EvaluationCap)
    } else {
        None
    }
}
