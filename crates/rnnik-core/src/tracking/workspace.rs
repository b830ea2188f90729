//! The reusable per-thread workspace of a solver: nothing in a solve allocates outside it.

use nalgebra::DVector;

use super::solution::Solution;
use crate::Real;
use crate::integrate::{Dopri5, Rosenbrock};
use crate::problem::{Bounds, Evaluation, Problem};

/// Scratch memory for [`Solver`](super::Solver): the problem evaluation, the box, the network
/// state and the integrator's buffers. Make one per thread with
/// [`Solver::workspace`](super::Solver::workspace) and reuse it for every solve.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) eval: Evaluation,
    pub(crate) bounds: Bounds,
    pub(crate) z: DVector<Real>,
    pub(crate) dz: DVector<Real>,
    pub(crate) dopri5: Dopri5,
    pub(crate) rosenbrock: Rosenbrock,
    /// Scratch solution for the waypoints of a track.
    pub(crate) solution: Solution,
    pub(crate) dof: usize,
    pub(crate) constraints: usize,
}

impl Workspace {
    /// A workspace for `problem`.
    pub(crate) fn new(problem: &Problem) -> Self {
        let (dof, constraints) = (problem.dof(), problem.constraint_count());
        Self {
            eval: problem.evaluation(),
            bounds: Bounds::joint_limits(problem.robot()),
            z: DVector::zeros(dof + constraints),
            dz: DVector::zeros(dof + constraints),
            dopri5: Dopri5::new(dof, constraints),
            rosenbrock: Rosenbrock::new(dof, constraints),
            solution: Solution::new(dof, constraints),
            dof,
            constraints,
        }
    }

    /// Whether the workspace was made for a problem of this size.
    pub(crate) fn fits(&self, problem: &Problem) -> bool {
        self.dof == problem.dof() && self.constraints == problem.constraint_count()
    }
}
