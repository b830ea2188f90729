//! Linearly implicit Euler (the one-stage Rosenbrock method) with merit-based step control.
//!
//! A step solves `(I - h A) delta = h F(z)` with `A` the right-hand side's Jacobian (Gauss-Newton
//! Hessian, the projection's active sets; DESIGN §4). As `h` grows the step becomes a projected
//! Newton step on the KKT conditions, so the network settles in a handful of steps instead of
//! thousands, with the same equilibria.
//!
//! The structure of `A` makes the solve small: rows of joints held by the box and of disengaged
//! constraints decouple, and the engaged constraints can be eliminated, leaving one symmetric
//! positive definite `dof x dof` system, `(I + c H + c^2 G_E^T G_E) dx = r` with `c = h lambda alpha`,
//! whatever the number of obstacles.

use nalgebra::{DMatrix, DVector};

use super::statistics::{Statistics, StopReason};
use super::{Integrator, IntegratorSettings, check_stop};
use crate::Real;
use crate::kinematics::add_point_hessian_along;
use crate::network::{Linearization, Network};
use crate::problem::Evaluation;

/// Step growth after an accepted step, and cut after a rejected one.
const GROW: Real = 3.0;
const CUT: Real = 0.3;
/// First step of a cold run, in units of `1 / (lambda alpha)`.
const INITIAL_SCALED_STEP: Real = 10.0;
/// Once this many steps were rejected while the flange is farther than [`CURVATURE_ERROR`] (m) from
/// the target, the Hessian model adds the curvature term `-e . d2p` to Gauss-Newton's `J^T J`.
/// Gauss-Newton alone overshoots and crawls where the error cannot vanish (an unreachable target,
/// a joint on its limit); where it can, Gauss-Newton converges fast and takes the smallest joint
/// motion, which is what path tracking wants, so the term is left out there.
const CURVATURE_AFTER_REJECTIONS: usize = 3;
const CURVATURE_ERROR: Real = 1e-3;
/// Largest `c = h lambda alpha`: beyond this the elimination loses accuracy to conditioning.
const MAX_SCALED_STEP: Real = 1e7;

/// The linearly implicit integrator; see the module docs.
#[derive(Debug, Clone)]
pub struct Rosenbrock {
    lin: Linearization,
    /// Normal matrix, `dof x dof`; moved into the factorisation and back, never reallocated.
    normal: DMatrix<Real>,
    /// Hessian model of the cost at the current state, `dof x dof`.
    hessian: DMatrix<Real>,
    rhs: DVector<Real>,
    delta: DVector<Real>,
    trial: DVector<Real>,
    trial_dz: DVector<Real>,
    /// The step size (scaled, `c`) the last run ended with, reused by the next (warm start).
    last_scaled_step: Option<Real>,
}

impl Default for Rosenbrock {
    fn default() -> Self {
        Self::new(0, 0)
    }
}

impl Rosenbrock {
    /// Buffers for `dof` joints and `constraints` constraints.
    pub fn new(dof: usize, constraints: usize) -> Self {
        Self {
            lin: Linearization::new(dof, constraints),
            normal: DMatrix::zeros(dof, dof),
            hessian: DMatrix::zeros(dof, dof),
            rhs: DVector::zeros(dof),
            delta: DVector::zeros(dof + constraints),
            trial: DVector::zeros(dof + constraints),
            trial_dz: DVector::zeros(dof + constraints),
            last_scaled_step: None,
        }
    }

    /// Forgets the step size carried over from the previous run.
    pub fn reset(&mut self) {
        self.last_scaled_step = None;
    }

    /// Fills `self.hessian` with `J^T J`, plus `-e . d2p` when `curvature`.
    fn build_hessian(&mut self, network: &Network<'_>, eval: &Evaluation, curvature: bool) {
        let jp = &eval.position_jacobian;
        let n = network.dof();
        for col in 0..n {
            for row in col..n {
                let value = jp.column(row).dot(&jp.column(col));
                self.hessian[(row, col)] = value;
                self.hessian[(col, row)] = value;
            }
        }
        if curvature {
            let robot = network.problem.robot();
            add_point_hessian_along(robot, &eval.kinematics, &eval.position, n, &eval.error, -1.0, &mut self.hessian);
        }
    }

    /// Solves `(I - h A) delta = h F` for the linearisation in `self.lin` at the evaluation
    /// `eval`, with `F = dz`. Returns `false` when the normal matrix is not positive definite
    /// (only with non-finite numbers).
    fn solve_step(&mut self, network: &Network<'_>, eval: &Evaluation, dz: &DVector<Real>, h: Real) -> bool {
        let n = network.dof();
        let m = network.constraint_count();
        let gain = network.gain;
        let c = h * gain * network.alpha;
        let damped = h / (1.0 + h * gain);
        let g = &eval.constraint_gradients;
        let Self { lin, normal, hessian, rhs, delta, .. } = self;

        // Decoupled rows: joints held by the box and disengaged constraints.
        for i in 0..n {
            if !lin.free[i] {
                delta[i] = damped * dz[i];
            }
        }
        for j in 0..m {
            if !lin.engaged[j] {
                delta[n + j] = damped * dz[n + j];
            }
        }
        // Normal matrix over the free joints: I + c H + c^2 G_E^T G_E; identity rows for held ones.
        for col in 0..n {
            for row in 0..n {
                normal[(row, col)] = if !(lin.free[row] && lin.free[col]) {
                    if row == col { 1.0 } else { 0.0 }
                } else {
                    let mut value = c * hessian[(row, col)];
                    for j in 0..m {
                        if lin.engaged[j] {
                            value += c * c * g[(row, j)] * g[(col, j)];
                        }
                    }
                    if row == col { value + 1.0 } else { value }
                };
            }
        }
        // Right-hand side: h F_F - c H_FB dx_B - c G_NF^T dy_N - c G_EF^T (h F_E + c G_EB dx_B).
        for row in 0..n {
            if !lin.free[row] {
                rhs[row] = delta[row];
                continue;
            }
            let mut value = h * dz[row];
            for col in 0..n {
                if !lin.free[col] {
                    value -= c * hessian[(row, col)] * delta[col];
                }
            }
            for j in 0..m {
                if lin.engaged[j] {
                    let mut held = h * dz[n + j];
                    for col in 0..n {
                        if !lin.free[col] {
                            held += c * g[(col, j)] * delta[col];
                        }
                    }
                    value -= c * g[(row, j)] * held;
                } else {
                    value -= c * g[(row, j)] * delta[n + j];
                }
            }
            rhs[row] = value;
        }
        if !cholesky_solve_in_place(normal, rhs) {
            return false;
        }
        for i in 0..n {
            delta[i] = rhs[i];
        }
        // Engaged constraints: dy_E = h F_E + c G_E dx.
        for j in 0..m {
            if lin.engaged[j] {
                let mut value = h * dz[n + j];
                for i in 0..n {
                    value += c * g[(i, j)] * delta[i];
                }
                delta[n + j] = value;
            }
        }
        delta.iter().all(|v| v.is_finite())
    }
}

impl Integrator for Rosenbrock {
    fn name(&self) -> &'static str {
        "rosenbrock"
    }

    fn resize(&mut self, dof: usize, constraints: usize) {
        if self.delta.len() != dof + constraints || self.rhs.len() != dof {
            *self = Self::new(dof, constraints);
        }
    }

    fn integrate(
        &mut self,
        network: &Network<'_>,
        eval: &mut Evaluation,
        z: &mut DVector<Real>,
        dz: &mut DVector<Real>,
        settings: &IntegratorSettings,
        stats: &mut Statistics,
    ) -> StopReason {
        let scale = network.gain * network.alpha;
        let n = network.dof();
        network.problem.evaluate(eval, &z.as_slice()[..n], &network.target, true);
        network.rhs_from(eval, z, dz, Some(&mut self.lin));
        stats.rhs_evals += 1;
        if let Some(stop) = check_stop(network, eval, dz, settings, stats) {
            return stop;
        }
        let mut residual = network.residual(dz);
        let mut merit = network.merit(eval);
        let mut scaled = self.last_scaled_step.unwrap_or(INITIAL_SCALED_STEP);
        loop {
            let h = scaled / scale;
            if h.is_nan() || h < settings.min_step {
                network.problem.evaluate(eval, &z.as_slice()[..n], &network.target, true);
                network.rhs_from(eval, z, dz, None);
                stats.rhs_evals += 1;
                return StopReason::Stalled { step: h };
            }
            stats.jacobian_evals += 1;
            let curvature = stats.rejected >= CURVATURE_AFTER_REJECTIONS && eval.position_error() > CURVATURE_ERROR;
            self.build_hessian(network, eval, curvature);
            let mut solved = self.solve_step(network, eval, dz, h);
            if !solved && curvature {
                // The curvature made the model indefinite at this step size: fall back to Gauss-Newton.
                self.build_hessian(network, eval, false);
                solved = self.solve_step(network, eval, dz, h);
            }
            if solved {
                self.trial.copy_from(z);
                self.trial += &self.delta;
                network.project(&mut self.trial);
                // Evaluate at the trial point: `eval` now describes it, not `z`.
                network.problem.evaluate(eval, &self.trial.as_slice()[..n], &network.target, true);
                network.rhs_from(eval, &self.trial, &mut self.trial_dz, None);
                stats.rhs_evals += 1;
            }
            let trial_residual = if solved { network.residual(&self.trial_dz) } else { Real::INFINITY };
            let trial_merit = if solved { network.merit(eval) } else { Real::INFINITY };
            if trial_residual < residual || trial_merit < merit {
                stats.steps += 1;
                std::mem::swap(z, &mut self.trial);
                dz.copy_from(&self.trial_dz);
                // The active sets at the accepted state, for the next linearisation.
                network.rhs_from(eval, z, &mut self.trial_dz, Some(&mut self.lin));
                residual = trial_residual;
                merit = trial_merit;
                self.last_scaled_step = Some(scaled);
                scaled = (scaled * GROW).min(MAX_SCALED_STEP);
                if let Some(stop) = check_stop(network, eval, dz, settings, stats) {
                    return stop;
                }
            } else {
                stats.rejected += 1;
                scaled *= CUT;
                // `eval` describes the rejected trial; restore it to `z` before the next solve.
                network.problem.evaluate(eval, &z.as_slice()[..n], &network.target, true);
                stats.rhs_evals += 1;
                if stats.steps + stats.rejected >= settings.max_steps {
                    network.rhs_from(eval, z, dz, None);
                    return StopReason::StepCap;
                }
                if stats.rhs_evals >= settings.max_rhs_evals {
                    network.rhs_from(eval, z, dz, None);
                    return StopReason::EvaluationCap;
                }
            }
        }
    }
}

/// Solves `A x = b` for symmetric positive definite `A` by an in-place Cholesky factorisation
/// (`A` is overwritten by its factor, `b` by `x`). Returns `false`, with both clobbered but still
/// allocated, when `A` is not positive definite. nalgebra's `Cholesky` consumes the matrix and
/// drops it on failure, which would cost an allocation on exactly the steps that fail.
fn cholesky_solve_in_place(a: &mut DMatrix<Real>, b: &mut DVector<Real>) -> bool {
    let n = b.len();
    for j in 0..n {
        let mut diagonal = a[(j, j)];
        for k in 0..j {
            diagonal -= a[(j, k)] * a[(j, k)];
        }
        if diagonal.is_nan() || diagonal <= 0.0 || diagonal.is_infinite() {
            return false;
        }
        let root = diagonal.sqrt();
        a[(j, j)] = root;
        for i in (j + 1)..n {
            let mut value = a[(i, j)];
            for k in 0..j {
                value -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = value / root;
        }
    }
    // Forward then backward substitution with the lower factor L (A = L L^T).
    for i in 0..n {
        let mut value = b[i];
        for k in 0..i {
            value -= a[(i, k)] * b[k];
        }
        b[i] = value / a[(i, i)];
    }
    for i in (0..n).rev() {
        let mut value = b[i];
        for k in (i + 1)..n {
            value -= a[(k, i)] * b[k];
        }
        b[i] = value / a[(i, i)];
    }
    true
}
