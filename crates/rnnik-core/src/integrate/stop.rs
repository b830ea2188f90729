//! The stop test an integrator is handed: when a run has converged, reached an equilibrium short
//! of it, or hit a cap. The integrator only steps; what a converged waypoint means is the
//! caller's (diffsol's methods step, the caller stops them).

use nalgebra::DVector;

use super::settings::IntegratorSettings;
use super::statistics::{Statistics, StopReason};
use crate::Real;
use crate::cancel::{CHECK_EVERY, CancelToken};
use crate::network::Equations;
use crate::problem::Evaluation;

/// Below this ratio of the task Jacobian's smallest to largest singular value an equilibrium
/// short of the target counts as singular.
pub const SINGULAR_RATIO: Real = 1e-3;

/// Decides, after each step, whether an integration stops and why.
pub trait StopTest {
    /// At the start and after every accepted step: `z` is the state that `eval` and `dz` (the
    /// right-hand side) were made at, `equations` the system integrated. `None` to go on.
    fn accepted<E: Equations + ?Sized>(
        &self,
        equations: &E,
        eval: &Evaluation,
        z: &DVector<Real>,
        dz: &DVector<Real>,
        stats: &Statistics,
    ) -> Option<StopReason>;

    /// After every rejected step, from the counters alone. `None` to go on.
    fn rejected(&self, stats: &Statistics) -> Option<StopReason>;
}

/// The solver's stop test: converged when the network residual is at most `tol` (at the
/// network's `alpha` and at `alpha = 1`: the first alone rounds to zero for a tiny `alpha`, a
/// false equilibrium) and every task's error within its tolerance; an equilibrium (singular or
/// not) when only the residual is; and the caps on steps and right-hand-side evaluations, and
/// the cancellation flag every [`CHECK_EVERY`] steps.
#[derive(Debug, Clone, Copy)]
pub struct Tolerances<'a> {
    /// The tolerances and caps.
    pub settings: &'a IntegratorSettings,
    /// Checked every [`CHECK_EVERY`] steps, when given.
    pub cancel: Option<&'a CancelToken>,
    /// Steps (accepted and rejected) after which the run stops at [`StopReason::StepCap`]: the
    /// settings' `max_steps`, or less for an attempt a restart may follow.
    pub max_steps: usize,
    /// Steps after which a run still farther than `give_up_error` (m) from the target stops at
    /// [`StopReason::StepCap`]: an attempt a restart follows gives up where a fresh start is
    /// cheaper than its own continuation.
    pub give_up_after: usize,
    /// See `give_up_after` (m).
    pub give_up_error: Real,
}

impl<'a> Tolerances<'a> {
    /// The stop test of `settings`, with its own step cap.
    pub fn new(settings: &'a IntegratorSettings, cancel: Option<&'a CancelToken>) -> Self {
        Self {
            settings,
            cancel,
            max_steps: settings.max_steps,
            give_up_after: usize::MAX,
            give_up_error: Real::INFINITY,
        }
    }
}

impl StopTest for Tolerances<'_> {
    #[inline]
    fn accepted<E: Equations + ?Sized>(
        &self,
        equations: &E,
        eval: &Evaluation,
        z: &DVector<Real>,
        dz: &DVector<Real>,
        stats: &Statistics,
    ) -> Option<StopReason> {
        let settings = self.settings;
        if equations.residual(dz) <= settings.tol
            && (equations.alpha() == 1.0 || equations.unit_residual(eval, z) <= settings.tol)
        {
            let reached =
                eval.position_error() <= settings.position_tol && eval.orientation_error() <= settings.orientation_tol;
            if reached {
                return Some(StopReason::Converged);
            }
            let ratio = eval.conditioning();
            return Some(if ratio < SINGULAR_RATIO { StopReason::Singular { ratio } } else { StopReason::Equilibrium });
        }
        if stats.steps + stats.rejected >= self.give_up_after && eval.position_error() > self.give_up_error {
            return Some(StopReason::StepCap);
        }
        self.rejected(stats)
    }

    #[inline]
    fn rejected(&self, stats: &Statistics) -> Option<StopReason> {
        let taken = stats.steps + stats.rejected;
        if taken % CHECK_EVERY == 0
            && let Some(cancel) = self.cancel
            && cancel.is_cancelled()
        {
            return Some(StopReason::Cancelled);
        }
        if taken >= self.max_steps {
            Some(StopReason::StepCap)
        } else if stats.rhs_evals >= self.settings.max_rhs_evals {
            Some(StopReason::EvaluationCap)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DVector, Point3};

    use super::{StopTest, Tolerances};
    use crate::Real;
    use crate::integrate::{Integrator, IntegratorKind, IntegratorSettings, Statistics, StopReason};
    use crate::model::Robot;
    use crate::network::{Equations, Network};
    use crate::problem::{Bounds, Evaluation, Problem};

    /// Stops after `after` accepted steps, whatever the state: the integrator must obey.
    struct AfterSteps {
        after: usize,
    }

    impl StopTest for AfterSteps {
        fn accepted<E: Equations + ?Sized>(
            &self,
            _: &E,
            _: &Evaluation,
            _: &DVector<Real>,
            _: &DVector<Real>,
            stats: &Statistics,
        ) -> Option<StopReason> {
            (stats.steps >= self.after).then_some(StopReason::Equilibrium)
        }

        fn rejected(&self, _: &Statistics) -> Option<StopReason> {
            None
        }
    }

    #[test]
    fn the_caller_decides_when_an_integration_stops() {
        let problem = Problem::new(Robot::pa10(), Vec::new(), 0.01).unwrap_or_else(|e| panic!("{e}"));
        let bounds = Bounds::joint_limits(problem.robot());
        let network = Network {
            problem: &problem,
            bounds: &bounds,
            goal: Point3::new(0.5, 0.2, 0.6).into(),
            gain: 1.0,
            alpha: 1.0,
        };
        let q0: Vec<Real> = [0.0, 30.0, 0.0, 60.0, 0.0, 45.0, 0.0].iter().map(|v: &Real| v.to_radians()).collect();
        let settings = IntegratorSettings::default();
        for kind in IntegratorKind::ALL {
            let mut integrator = kind.build(problem.dof(), 0);
            let mut eval = problem.evaluation();
            let (mut z, mut dz) = (DVector::from_column_slice(&q0), DVector::zeros(7));
            let mut stats = Statistics::default();
            let stop = AfterSteps { after: 2 };
            let reason = integrator.integrate(&network, &mut eval, &mut z, &mut dz, &settings, &stop, &mut stats);
            assert_eq!((reason, stats.steps), (StopReason::Equilibrium, 2), "{kind:?}");
            // The same run under the solver's test goes on to convergence.
            integrator.reset();
            z.copy_from_slice(&q0);
            let mut stats = Statistics::default();
            let tolerances = Tolerances::new(&settings, None);
            let reason = integrator.integrate(&network, &mut eval, &mut z, &mut dz, &settings, &tolerances, &mut stats);
            assert_eq!(reason, StopReason::Converged, "{kind:?}");
            assert!(stats.steps > 2 && eval.position_error() <= settings.position_tol, "{kind:?}: {stats:?}");
        }
    }
}
