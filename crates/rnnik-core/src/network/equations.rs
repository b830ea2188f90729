//! The equations interface the integrators see: the right-hand side, its linearisation, the
//! projection onto the feasible set and the merit (diffsol's `OdeEquations`).

use nalgebra::{DMatrix, DVector};

use super::Linearization;
use crate::Real;
use crate::problem::Evaluation;

/// A projected dynamical system `dz/dt = F(z)` on a set `Omega x R+^m` (`z = (x, y)`, `n`
/// joints then `m` multipliers), whose equilibria are the points an integrator looks for.
///
/// An integrator reads the problem only through this: the evaluation it fills holds the
/// linearisation (the task Jacobian for a Gauss-Newton Hessian, the constraint gradients), and
/// the active sets come from [`Equations::rhs_from`]. It never reads kinematics or the problem.
/// [`Network`](super::Network) is the one implementation.
pub trait Equations {
    /// Number of joints `n`.
    fn dof(&self) -> usize;

    /// Number of constraints `m`.
    fn constraint_count(&self) -> usize;

    /// The gain `lambda` (1/s of network time): the right-hand side is `lambda` times a
    /// projection residual.
    fn gain(&self) -> Real;

    /// The scaling `alpha` of the projection's argument.
    fn alpha(&self) -> Real;

    /// Evaluates the problem at `z`'s joint part into `eval`, with every derivative the
    /// right-hand side and its linearisation need. Does not allocate.
    fn evaluate(&self, eval: &mut Evaluation, z: &DVector<Real>);

    /// The right-hand side `F(z)` into `dz` from an evaluation already made at `z`; records the
    /// active sets in `linearization` when given.
    fn rhs_from(
        &self,
        eval: &Evaluation,
        z: &DVector<Real>,
        dz: &mut DVector<Real>,
        linearization: Option<&mut Linearization>,
    );

    /// Evaluates at `z` into `eval` and writes `F(z)` into `dz`.
    fn rhs(&self, eval: &mut Evaluation, z: &DVector<Real>, dz: &mut DVector<Real>) {
        self.evaluate(eval, z);
        self.rhs_from(eval, z, dz, None);
    }

    /// The residual from a right-hand side `dz`: zero exactly at an equilibrium.
    fn residual(&self, dz: &DVector<Real>) -> Real;

    /// The residual at `alpha = 1` from the evaluation at `z`, which cannot round to zero for a
    /// tiny `alpha` as [`Equations::residual`] can.
    fn unit_residual(&self, eval: &Evaluation, z: &DVector<Real>) -> Real;

    /// Puts `z` back into the feasible set; returns whether anything moved.
    fn project(&self, z: &mut DVector<Real>) -> bool;

    /// A merit whose decrease may accept a step where the residual alone would stall.
    fn merit(&self, eval: &Evaluation) -> Real;

    /// Adds to `hessian` (`n x n`) the curvature the Gauss-Newton Hessian `J^T J` of the task
    /// Jacobian in `eval` leaves out, for a model closer to the exact Hessian.
    fn add_curvature(&self, eval: &Evaluation, hessian: &mut DMatrix<Real>);
}
