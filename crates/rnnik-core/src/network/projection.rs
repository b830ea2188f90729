//! The network's right-hand side, on the state `z = (x, y)`: joint values and multipliers.
//!
//! ```text
//! dx/dt = lambda [ P_Omega(x - alpha (grad f(x) + grad g(x) y)) - x ]
//! dy/dt = lambda [ (y + alpha g(x))^+ - y ]
//! ```
//! Its equilibria are exactly the KKT points of the waypoint problem (see `docs/method.md`).

use nalgebra::{DMatrix, DVector};

use super::equations::Equations;
use crate::Real;
use crate::problem::{Bounds, Evaluation, Goal, Problem};

/// One waypoint's network: the problem, the box, the goal, the gain `lambda` and the scaling
/// `alpha`. Cheap to build: it borrows everything. Integrators see it as [`Equations`].
#[derive(Debug, Clone, Copy)]
pub struct Network<'a> {
    /// The planning problem.
    pub problem: &'a Problem,
    /// The box Omega.
    pub bounds: &'a Bounds,
    /// The target (world frame).
    pub goal: Goal,
    /// Gain `lambda` (1/s).
    pub gain: Real,
    /// Scaling `alpha` (> 0).
    pub alpha: Real,
}

/// Which parts of the projections are "on" at a state, and the pieces of the right-hand side's
/// Jacobian: `D` marks free box components, `E` marks `(y + alpha g) > 0`.
#[derive(Debug, Clone)]
pub struct Linearization {
    /// `D_i = 1` when `x_i - alpha w_i` lies strictly inside the box.
    pub free: Vec<bool>,
    /// `E_j = 1` when `y_j + alpha g_j > 0`.
    pub engaged: Vec<bool>,
}

impl Linearization {
    /// Sized for `dof` joints and `m` constraints.
    pub fn new(dof: usize, m: usize) -> Self {
        Self { free: vec![false; dof], engaged: vec![false; m] }
    }
}

impl Network<'_> {
    /// State dimension `n + m`.
    pub fn dim(&self) -> usize {
        self.dof() + self.constraint_count()
    }

    /// The KKT stationarity `|| P_Omega(x - grad L) - x ||` with `grad L = grad f + G^T y`, from
    /// the evaluation at `z` (alpha = 1, independent of the network's scaling).
    pub fn stationarity(&self, eval: &Evaluation, z: &DVector<Real>) -> Real {
        self.stationarity_squared(eval, z).sqrt()
    }

    /// [`Network::stationarity`] squared: the joint part of [`Equations::unit_residual`].
    fn stationarity_squared(&self, eval: &Evaluation, z: &DVector<Real>) -> Real {
        let n = self.dof();
        let (x, y) = z.as_slice().split_at(n);
        let grads = eval.constraint_gradients.as_slice();
        let (lower, upper) = (self.bounds.lower.as_slice(), self.bounds.upper.as_slice());
        let mut sum = 0.0;
        for i in 0..n {
            let mut w = eval.gradient[i];
            // Only engaged multipliers contribute (most are 0 among many far pairs).
            for (j, &yj) in y.iter().enumerate() {
                if yj != 0.0 {
                    w += grads[j * n + i] * yj;
                }
            }
            let step = (x[i] - w).clamp(lower[i], upper[i]) - x[i];
            sum += step * step;
        }
        sum
    }

    /// Fills `jac` ((n + m) x (n + m)) with the right-hand side's Jacobian at the evaluation,
    /// Gauss-Newton Hessian `H = J^T J` of the stacked tasks:
    /// `[lambda (D (I - alpha H) - I), -lambda alpha D G^T; lambda alpha E G, lambda (E - I)]`.
    pub fn jacobian(&self, eval: &Evaluation, lin: &Linearization, jac: &mut DMatrix<Real>) {
        let n = self.dof();
        let m = self.constraint_count();
        let (gain, alpha) = (self.gain, self.alpha);
        let jp = eval.task_jacobian();
        let g = &eval.constraint_gradients;
        for c in 0..n {
            for r in 0..n {
                let value = if lin.free[r] {
                    let h = jp.column(r).dot(&jp.column(c));
                    // lambda (D (I - alpha H) - I) on a free row: the identities cancel.
                    -gain * alpha * h
                } else if r == c {
                    -gain
                } else {
                    0.0
                };
                jac[(r, c)] = value;
            }
            for j in 0..m {
                jac[(n + j, c)] = if lin.engaged[j] { gain * alpha * g[(c, j)] } else { 0.0 };
            }
        }
        for j in 0..m {
            for r in 0..n {
                jac[(r, n + j)] = if lin.free[r] { -gain * alpha * g[(r, j)] } else { 0.0 };
            }
            for k in 0..m {
                jac[(n + k, n + j)] = if k == j && !lin.engaged[j] { -gain } else { 0.0 };
            }
        }
    }
}

impl Equations for Network<'_> {
    fn dof(&self) -> usize {
        self.problem.dof()
    }

    fn constraint_count(&self) -> usize {
        self.problem.constraint_count()
    }

    fn gain(&self) -> Real {
        self.gain
    }

    fn alpha(&self) -> Real {
        self.alpha
    }

    /// The problem at `z`'s joint part for the network's goal, derivatives included.
    fn evaluate(&self, eval: &mut Evaluation, z: &DVector<Real>) {
        self.problem.evaluate(eval, &z.as_slice()[..self.dof()], &self.goal, true);
    }

    fn rhs_from(
        &self,
        eval: &Evaluation,
        z: &DVector<Real>,
        dz: &mut DVector<Real>,
        mut linearization: Option<&mut Linearization>,
    ) {
        let n = self.dof();
        let m = self.constraint_count();
        let (gain, alpha) = (self.gain, self.alpha);
        let zs = z.as_slice();
        let (x, y) = zs.split_at(n);
        let (dx, dy) = dz.as_mut_slice().split_at_mut(n);
        // w = grad f + G^T y: start from grad f, add the columns of G^T (grad g_j) with y_j > 0.
        dx.copy_from_slice(eval.gradient.as_slice());
        let grads = eval.constraint_gradients.as_slice();
        for (j, &yj) in y.iter().enumerate() {
            if yj != 0.0 {
                for (w, &g) in dx.iter_mut().zip(&grads[j * n..(j + 1) * n]) {
                    *w += g * yj;
                }
            }
        }
        let (lower, upper) = (self.bounds.lower.as_slice(), self.bounds.upper.as_slice());
        let mut free = linearization.as_deref_mut().map(|lin| &mut lin.free[..]);
        for i in 0..n {
            let step = alpha * dx[i];
            let trial = x[i] - step;
            let (lo, hi) = (lower[i], upper[i]);
            let inside = trial > lo && trial < hi;
            if let Some(free) = free.as_deref_mut() {
                free[i] = inside;
            }
            // Inside the box the projection is the identity and the difference is exactly
            // -alpha w: computing it as (x - alpha w) - x would round it to 0 once alpha w falls
            // below the spacing of x (a false equilibrium at a tiny alpha).
            dx[i] = gain * if inside { -step } else { trial.clamp(lo, hi) - x[i] };
        }
        let constraints = eval.constraints.as_slice();
        let mut engaged = linearization.map(|lin| &mut lin.engaged[..]);
        for j in 0..m {
            let step = alpha * constraints[j];
            let shifted = y[j] + step;
            if let Some(engaged) = engaged.as_deref_mut() {
                engaged[j] = shifted > 0.0;
            }
            // (y + alpha g)^+ - y, exactly alpha g where it is positive (see above).
            dy[j] = gain * if shifted > 0.0 { step } else { -y[j] };
        }
    }

    /// `|| [P(x - alpha F) - x ; (y + alpha g)^+ - y] || / alpha` from a right-hand side `dz`
    /// (which is `lambda` times that vector). Zero exactly at a KKT point.
    #[inline]
    fn residual(&self, dz: &DVector<Real>) -> Real {
        dz.norm() / (self.gain * self.alpha)
    }

    /// `|| [P_Omega(x - grad L) - x ; (y + g)^+ - y] ||` with `grad L = grad f + G^T y`. It is
    /// zero exactly at a KKT point too, but, unlike [`Equations::residual`], it cannot round to
    /// zero for a tiny `alpha` (where `x - alpha grad L` rounds to `x`), so the stop test asks
    /// for both.
    fn unit_residual(&self, eval: &Evaluation, z: &DVector<Real>) -> Real {
        let y = &z.as_slice()[self.dof()..];
        let mut sum = self.stationarity_squared(eval, z);
        for (yj, gj) in y.iter().zip(eval.constraints.iter()) {
            let step = (yj + gj).max(0.0) - yj;
            sum += step * step;
        }
        sum.sqrt()
    }

    /// Puts `z` back into Omega x R+^m (the set a trajectory of the network never leaves).
    fn project(&self, z: &mut DVector<Real>) -> bool {
        let n = self.dof();
        let (x, y) = z.as_mut_slice().split_at_mut(n);
        let mut moved = self.bounds.clip(x);
        for yj in y {
            if *yj < 0.0 {
                *yj = 0.0;
                moved = true;
            }
        }
        moved
    }

    /// `f + sum_j max(0, g_j)` (m^2 and m): what a step must lower to be accepted by the
    /// linearly implicit integrator when the residual alone would stall.
    #[inline]
    fn merit(&self, eval: &Evaluation) -> Real {
        eval.cost + eval.constraints.iter().map(|g| g.max(0.0)).sum::<Real>()
    }

    /// The tasks' curvature ([`Problem::add_curvature`]).
    fn add_curvature(&self, eval: &Evaluation, hessian: &mut DMatrix<Real>) {
        self.problem.add_curvature(eval, &self.goal, hessian);
    }
}
