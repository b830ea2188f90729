//! Linearly implicit Euler (the one-stage Rosenbrock method) with merit-based step control.
//!
//! A step solves `(I - h A) delta = h F(z)` with `A` the right-hand side's Jacobian (Gauss-Newton
//! Hessian, the projection's active sets). As `h` grows the step becomes a projected
//! Newton step on the KKT conditions, so the network settles in a handful of steps instead of
//! thousands, with the same equilibria.
//!
//! The structure of `A` makes the solve small: rows of joints held by the box and of disengaged
//! constraints decouple, and the engaged constraints can be eliminated, leaving one symmetric
//! positive definite `dof x dof` system, `(I + c H + c^2 G_E^T G_E) dx = r` with `c = h lambda alpha`,
//! whatever the number of obstacles. With nothing held or engaged and the Gauss-Newton Hessian it
//! shrinks further, by Woodbury, to a solve of the task's size (3 x 3 for a position target,
//! 6 x 6 for a pose).
//!
//! A network with `alpha > 1` is integrated as the one with `alpha = 1` (the same equilibria; see
//! [`Integrator::max_alpha`](super::Integrator::max_alpha)), so results do not depend on `alpha`
//! above 1.
//!
//! Step control: a step is accepted when it lowers the network residual *or* the merit `f +
//! sum max(0, g)` (residual decrease alone stalls at joint limits); the step grows 3x
//! after an acceptance and is cut 0.3x after a rejection. The step size an accepted run ends with
//! carries over to the next waypoint of a track; a cold solve starts from the error's size.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use super::statistics::{Statistics, StopReason};
use super::{Integrator, IntegratorSettings, StopTest};
use crate::Real;
use crate::network::{Equations, Linearization};
use crate::problem::Evaluation;

/// Step growth after an accepted step, and cut after a rejected one.
const GROW: Real = 3.0;
const CUT: Real = 0.3;
/// First step of a cold run, in units of `1 / (lambda alpha)`: `INITIAL_STEP_SCALE / |e|^2`, clamped
/// to [`MIN_INITIAL_SCALED_STEP`, `MAX_SCALED_STEP`]. Near the target (a warm start) that is a
/// Gauss-Newton step at once; far from it a damped one, which keeps cold solves from overshooting
/// into a joint limit.
const INITIAL_STEP_SCALE: Real = 10.0;
const MIN_INITIAL_SCALED_STEP: Real = 10.0;
/// Once this many steps were rejected while the flange is farther than [`CURVATURE_ERROR`] (m) from
/// the target, the Hessian model adds the curvature term `-e . d2p` to Gauss-Newton's `J^T J`.
/// Gauss-Newton alone overshoots and crawls where the error cannot vanish (an unreachable target,
/// a joint on its limit); where it can, Gauss-Newton converges fast and takes the smallest joint
/// motion, which is what path tracking wants, so the term is left out there.
const CURVATURE_AFTER_REJECTIONS: usize = 3;
const CURVATURE_ERROR: Real = 1e-3;
/// A run whose best residual has not improved for this many steps (accepted or rejected) is
/// cycling between the residual and merit tests: stop it as stalled rather than at the step cap.
const STALL_STEPS: usize = 200;
/// Largest `c = h lambda alpha`: beyond this the elimination loses accuracy to conditioning.
const MAX_SCALED_STEP: Real = 1e7;

/// The linearly implicit integrator; see the module docs.
#[derive(Debug, Clone)]
pub struct Rosenbrock {
    lin: Linearization,
    /// The active sets at the trial state, swapped in when it is accepted.
    trial_lin: Linearization,
    /// Normal matrix, `dof x dof`; moved into the factorisation and back, never reallocated.
    normal: DMatrix<Real>,
    /// Hessian model of the cost at the current state, `dof x dof`.
    hessian: DMatrix<Real>,
    rhs: DVector<Real>,
    delta: DVector<Real>,
    trial: DVector<Real>,
    trial_dz: DVector<Real>,
    /// Indices of the engaged constraints at the current linearisation.
    engaged: Vec<usize>,
    /// Which Hessian model `hessian` holds for the current state (`Some(curvature)`), if any:
    /// a rejected step reuses it.
    hessian_model: Option<bool>,
    /// The step size (scaled, `c`) the last run ended with, reused by the next (warm start).
    last_scaled_step: Option<Real>,
    /// `lambda alpha` of the run `last_scaled_step` is from: its step is `c / (lambda alpha)`.
    last_scale: Real,
    /// A first step set by [`Integrator::carry_step`] (network time), taken before `last_scaled_step`.
    pending_step: Option<Real>,
    /// The run's [`IntegratorSettings::curvature`].
    curvature_allowed: bool,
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
            trial_lin: Linearization::new(dof, constraints),
            normal: DMatrix::zeros(dof, dof),
            hessian: DMatrix::zeros(dof, dof),
            rhs: DVector::zeros(dof),
            delta: DVector::zeros(dof + constraints),
            trial: DVector::zeros(dof + constraints),
            trial_dz: DVector::zeros(dof + constraints),
            engaged: Vec::with_capacity(constraints),
            hessian_model: None,
            curvature_allowed: true,
            last_scaled_step: None,
            last_scale: 1.0,
            pending_step: None,
        }
    }

    /// Fills `self.hessian` with `J^T J` of the stacked tasks, plus the position task's curvature
    /// when `curvature`.
    fn build_hessian<E: Equations + ?Sized>(&mut self, equations: &E, eval: &Evaluation, curvature: bool) {
        // One loop for every height: unrolling it for 3 and 6 rows saved under 1 % of a track's
        // instructions (the reduced step below is where those heights pay).
        self.gauss_newton(equations.dof(), eval, eval.rows());
        if curvature {
            equations.add_curvature(eval, &mut self.hessian);
        }
    }

    /// `self.hessian = J^T J` for a task Jacobian of `rows` rows.
    fn gauss_newton(&mut self, n: usize, eval: &Evaluation, rows: usize) {
        let (jac, stride) = eval.task_jacobian_columns();
        let hs = self.hessian.as_mut_slice();
        for col in 0..n {
            let a = &jac[stride * col..stride * col + rows];
            for row in col..n {
                let b = &jac[stride * row..stride * row + rows];
                let value = a.iter().zip(b).map(|(x, y)| x * y).sum();
                hs[col * n + row] = value;
                hs[row * n + col] = value;
            }
        }
    }

    /// The step when no constraint is engaged and the Hessian is `J^T J` with `J` of `K` rows (3
    /// for a position, 6 for a pose), the held joints' rows already decoupled in `ds`. Over the
    /// free joints F, with the held ones B moving by `dx_B`: the right-hand side is
    /// `r = h F_F - c J_F^T (J_B dx_B)` and `dx_F = (I + c J_F^T J_F)^-1 r =
    /// r - c J_F^T (I + c J_F J_F^T)^-1 J_F r` (Woodbury), a `K x K` solve instead of a
    /// `|F| x |F|` one. Disengaged multipliers decay as in the general case.
    fn solve_step_reduced<const K: usize, const HELD: bool>(
        eval: &Evaluation,
        free: &[bool],
        dzs: &[Real],
        ds: &mut [Real],
        n: usize,
        (h, c, damped): (Real, Real, Real),
    ) -> bool {
        let (jac, stride) = eval.task_jacobian_columns(); // column i: the first K of `stride` values
        // What the held joints' decay moves the task by (nothing when every joint is free).
        let mut held = SVector::<Real, K>::zeros();
        let is_free = |i: usize| !HELD || free[i];
        if HELD {
            for i in (0..n).filter(|&i| !free[i]) {
                held += SVector::<Real, K>::from_column_slice(&jac[stride * i..stride * i + K]) * ds[i];
            }
        }
        let mut jjt = SMatrix::<Real, K, K>::identity();
        let mut t = SVector::<Real, K>::zeros();
        for i in 0..n {
            if !is_free(i) {
                continue;
            }
            let column = &jac[stride * i..stride * i + K];
            let r = if !HELD {
                h * dzs[i]
            } else {
                let moved: Real = (0..K).map(|a| column[a] * held[a]).sum();
                h * dzs[i] - c * moved
            };
            ds[i] = r;
            // The upper triangle only (the matrix is symmetric; the solve reads no more).
            for a in 0..K {
                let ca = c * column[a];
                for b in a..K {
                    jjt[(a, b)] += ca * column[b];
                }
                t[a] += column[a] * r;
            }
        }
        // Column-major with the upper triangle filled: row-major with the lower one, as read.
        if !ldlt_solve_in_place(jjt.as_mut_slice(), t.as_mut_slice(), K) {
            return false;
        }
        let jac = &eval.task_jacobian;
        for (i, d) in ds[..n].iter_mut().enumerate() {
            if is_free(i) {
                *d -= c * jac.fixed_view::<K, 1>(0, i).dot(&t);
            }
        }
        for j in n..ds.len() {
            ds[j] = damped * dzs[j];
        }
        ds.iter().all(|v| v.is_finite())
    }

    /// Solves `(I - h A) delta = h F` for the linearisation in `self.lin` at the evaluation
    /// `eval`, with `F = dz`. Returns `false` when the normal matrix is not positive definite
    /// (only with non-finite numbers, or an indefinite curvature model).
    ///
    /// Held joints and disengaged constraints decouple (their rows are a damped decay); the free
    /// joints solve the normal system over them; engaged multipliers follow from the joint step.
    fn solve_step<E: Equations + ?Sized>(
        &mut self,
        equations: &E,
        eval: &Evaluation,
        dz: &DVector<Real>,
        h: Real,
        curvature: bool,
    ) -> bool {
        let n = equations.dof();
        let gain = equations.gain();
        let c = h * gain * equations.alpha();
        let damped = h / (1.0 + h * gain);
        let g = eval.constraint_gradients.as_slice(); // column j = grad g_j, length n
        let Self { lin, normal, hessian, rhs, delta, engaged, .. } = self;
        let dzs = dz.as_slice();
        let ds = delta.as_mut_slice();

        decouple(lin, n, dzs, ds, damped, engaged);
        let all_free = lin.free.iter().all(|&f| f);
        if engaged.is_empty() && !curvature {
            // Nothing engaged, Gauss-Newton Hessian: a solve of the task's size does.
            let (free, scales) = (&lin.free, (h, c, damped));
            match (eval.rows(), all_free) {
                (3, true) => return Self::solve_step_reduced::<3, false>(eval, free, dzs, ds, n, scales),
                (3, false) => return Self::solve_step_reduced::<3, true>(eval, free, dzs, ds, n, scales),
                (6, true) => return Self::solve_step_reduced::<6, false>(eval, free, dzs, ds, n, scales),
                (6, false) => return Self::solve_step_reduced::<6, true>(eval, free, dzs, ds, n, scales),
                _ => {} // other heights: the general solve below, with `hessian` built for it
            }
        }
        let system = NormalSystem { free: &lin.free, engaged: &lin.engaged, n, h, c, g };
        let (ns, rs) = (normal.as_mut_slice(), rhs.as_mut_slice());
        system.assemble(hessian.as_slice(), dzs, ds, engaged, all_free, ns, rs);
        if !ldlt_solve_in_place(ns, rs, n) {
            return false;
        }
        ds[..n].copy_from_slice(rs);
        system.engaged_multipliers(dzs, ds, engaged);
        ds.iter().all(|v| v.is_finite())
    }

    /// One trial step of size `h` from `z` (whose right-hand side is in `dz`): solves it, projects
    /// the trial state into the box and evaluates it into `self.trial`, `self.trial_dz`,
    /// `self.trial_lin` and `eval`. Returns the trial's residual and merit, both infinite when the
    /// step could not be solved (`eval` then still describes `z`).
    fn attempt<E: Equations + ?Sized>(
        &mut self,
        equations: &E,
        eval: &mut Evaluation,
        z: &DVector<Real>,
        dz: &DVector<Real>,
        h: Real,
        stats: &mut Statistics,
    ) -> (Real, Real) {
        stats.jacobian_evals += 1;
        let curvature = self.curvature_allowed
            && stats.rejected >= CURVATURE_AFTER_REJECTIONS
            && eval.position_error() > CURVATURE_ERROR;
        let reduced = !curvature && has_reduced_step(eval.rows()) && !self.lin.engaged.iter().any(|&e| e);
        // The Hessian model depends on the state only: a rejected step reuses it.
        if !reduced && self.hessian_model != Some(curvature) {
            self.build_hessian(equations, eval, curvature);
            self.hessian_model = Some(curvature);
        }
        let mut solved = self.solve_step(equations, eval, dz, h, curvature);
        if !solved && curvature {
            // The curvature made the model indefinite at this step size: fall back to Gauss-Newton.
            self.build_hessian(equations, eval, false);
            self.hessian_model = Some(false);
            solved = self.solve_step(equations, eval, dz, h, false);
        }
        if !solved {
            return (Real::INFINITY, Real::INFINITY);
        }
        self.trial.copy_from(z);
        self.trial += &self.delta;
        equations.project(&mut self.trial);
        // Evaluate at the trial point: `eval` now describes it, not `z`.
        equations.evaluate(eval, &self.trial);
        equations.rhs_from(eval, &self.trial, &mut self.trial_dz, Some(&mut self.trial_lin));
        stats.rhs_evals += 1;
        (equations.residual(&self.trial_dz), equations.merit(eval))
    }
}

impl Integrator for Rosenbrock {
    fn reset(&mut self) {
        self.last_scaled_step = None;
        self.pending_step = None;
    }

    fn carried_step(&self) -> Option<Real> {
        self.pending_step.or(self.last_scaled_step.map(|c| c / self.last_scale))
    }

    fn carry_step(&mut self, step: Option<Real>) {
        self.reset();
        self.pending_step = step;
    }

    fn resize(&mut self, dof: usize, constraints: usize) {
        if self.delta.len() != dof + constraints || self.rhs.len() != dof {
            *self = Self::new(dof, constraints);
        }
    }

    /// Every alpha gives the same equilibria; above 1 the projection `P(x - alpha w)` clips
    /// nearly every joint that is not at rest, so the linearisation holds them at their bounds
    /// and the steps jump between corners of the box (measured: 62 of 200 reachable targets at
    /// alpha = 1e3 against 200 at 1). The step is therefore built for the network with alpha
    /// capped at 1: the same equilibria, reached as at alpha = 1.
    fn max_alpha(&self) -> Real {
        1.0
    }

    fn integrate<E: Equations + ?Sized, S: StopTest + ?Sized>(
        &mut self,
        equations: &E,
        eval: &mut Evaluation,
        z: &mut DVector<Real>,
        dz: &mut DVector<Real>,
        settings: &IntegratorSettings,
        stop: &S,
        stats: &mut Statistics,
    ) -> StopReason {
        let scale = equations.gain() * equations.alpha();
        equations.evaluate(eval, z);
        equations.rhs_from(eval, z, dz, Some(&mut self.lin));
        stats.rhs_evals += 1;
        if let Some(reason) = stop.accepted(equations, eval, z, dz, stats) {
            return reason;
        }
        let mut residual = equations.residual(dz);
        let mut merit = equations.merit(eval);
        let mut scaled = match self.pending_step.take() {
            Some(step) => (step * scale).min(MAX_SCALED_STEP),
            None => self.last_scaled_step.unwrap_or_else(|| initial_scaled_step(eval)),
        };
        self.last_scale = scale;
        self.hessian_model = None;
        self.curvature_allowed = settings.curvature;
        let mut best_residual = residual;
        let mut since_best = 0;
        loop {
            if since_best >= STALL_STEPS {
                return StopReason::Stalled { step: scaled / scale };
            }
            since_best += 1;
            let h = scaled / scale;
            if h.is_nan() || h < settings.min_step {
                equations.evaluate(eval, z);
                equations.rhs_from(eval, z, dz, None);
                stats.rhs_evals += 1;
                return StopReason::Stalled { step: h };
            }
            let (trial_residual, trial_merit) = self.attempt(equations, eval, z, dz, h, stats);
            if trial_residual < residual || trial_merit < merit {
                stats.steps += 1;
                std::mem::swap(z, &mut self.trial);
                dz.copy_from(&self.trial_dz);
                // The active sets at the accepted state, for the next linearisation.
                std::mem::swap(&mut self.lin, &mut self.trial_lin);
                self.hessian_model = None;
                residual = trial_residual;
                merit = trial_merit;
                if residual < best_residual {
                    best_residual = residual;
                    since_best = 0;
                }
                self.last_scaled_step = Some(scaled);
                scaled = (scaled * GROW).min(MAX_SCALED_STEP);
                if let Some(reason) = stop.accepted(equations, eval, z, dz, stats) {
                    return reason;
                }
            } else {
                stats.rejected += 1;
                scaled *= CUT;
                // `eval` describes the rejected trial; restore it to `z` before the next solve.
                equations.evaluate(eval, z);
                stats.rhs_evals += 1;
                if let Some(reason) = stop.rejected(stats) {
                    equations.rhs_from(eval, z, dz, None);
                    return reason;
                }
            }
        }
    }
}

/// The first step of a cold run (scaled, `c`): [`INITIAL_STEP_SCALE`] `/ |e|^2`, clamped.
fn initial_scaled_step(eval: &Evaluation) -> Real {
    let e2 = 2.0 * eval.cost();
    if e2 > 0.0 { (INITIAL_STEP_SCALE / e2).clamp(MIN_INITIAL_SCALED_STEP, MAX_SCALED_STEP) } else { MAX_SCALED_STEP }
}

/// The decoupled rows of a step: a held joint's and a disengaged multiplier's `delta` is the
/// damped decay `damped F`. Lists the engaged constraints in `engaged`.
fn decouple(lin: &Linearization, n: usize, dzs: &[Real], ds: &mut [Real], damped: Real, engaged: &mut Vec<usize>) {
    engaged.clear();
    for i in 0..n {
        if !lin.free[i] {
            ds[i] = damped * dzs[i];
        }
    }
    for (j, &on) in lin.engaged.iter().enumerate() {
        if on {
            engaged.push(j);
        } else {
            ds[n + j] = damped * dzs[n + j];
        }
    }
}

/// The normal system of a step over the free joints: the active sets, the sizes and the scales.
struct NormalSystem<'a> {
    free: &'a [bool],
    engaged: &'a [bool],
    n: usize,
    h: Real,
    c: Real,
    /// Constraint gradients, column `j` = `grad g_j` (length `n`).
    g: &'a [Real],
}

impl NormalSystem<'_> {
    /// Fills the normal matrix over the free joints, `I + c H + c^2 G_E^T G_E` (identity rows and
    /// columns for held joints), into `ns`, and its right-hand side
    /// `h F_F - c H_FB dx_B - c G_NF^T dy_N - c G_EF^T (h F_E + c G_EB dx_B)` into `rs`, given the
    /// decoupled rows already in `ds`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn assemble(
        &self,
        hs: &[Real],
        dzs: &[Real],
        ds: &[Real],
        engaged: &[usize],
        all_free: bool,
        ns: &mut [Real],
        rs: &mut [Real],
    ) {
        let Self { free, n, h, c, g, .. } = *self;
        if all_free {
            for (out, &value) in ns.iter_mut().zip(hs) {
                *out = c * value;
            }
        } else {
            for col in 0..n {
                for row in 0..n {
                    ns[col * n + row] = if free[row] && free[col] { c * hs[col * n + row] } else { 0.0 };
                }
            }
        }
        for i in 0..n {
            ns[i * n + i] += 1.0;
        }
        for row in 0..n {
            rs[row] = if free[row] { h * dzs[row] } else { ds[row] };
        }
        if !all_free {
            for col in (0..n).filter(|&col| !free[col]) {
                for row in (0..n).filter(|&row| free[row]) {
                    rs[row] -= c * hs[col * n + row] * ds[col];
                }
            }
        }
        for j in 0..self.engaged.len() {
            let gj = &g[j * n..(j + 1) * n];
            if self.engaged[j] {
                let mut held = h * dzs[n + j];
                for col in (0..n).filter(|&col| !free[col]) {
                    held += c * gj[col] * ds[col];
                }
                for row in (0..n).filter(|&row| free[row]) {
                    rs[row] -= c * gj[row] * held;
                }
            } else if ds[n + j] != 0.0 {
                for row in (0..n).filter(|&row| free[row]) {
                    rs[row] -= c * gj[row] * ds[n + j];
                }
            }
        }
        for &j in engaged.iter() {
            let gj = &g[j * n..(j + 1) * n];
            let c2 = c * c;
            for col in (0..n).filter(|&col| free[col]) {
                for row in (0..n).filter(|&row| free[row]) {
                    ns[col * n + row] += c2 * gj[row] * gj[col];
                }
            }
        }
    }

    /// The engaged multipliers' step from the joint step in `ds`: `dy_E = h F_E + c G_E dx`.
    #[inline]
    fn engaged_multipliers(&self, dzs: &[Real], ds: &mut [Real], engaged: &[usize]) {
        let (n, h, c) = (self.n, self.h, self.c);
        for &j in engaged {
            let gj = &self.g[j * n..(j + 1) * n];
            let mut value = h * dzs[n + j];
            for i in 0..n {
                value += c * gj[i] * ds[i];
            }
            ds[n + j] = value;
        }
    }
}

/// Whether a task stack of `rows` rows has a step of its own size
/// ([`Rosenbrock::solve_step_reduced`]): the position and pose targets' heights. Others take
/// the general `dof x dof` solve.
#[inline]
fn has_reduced_step(rows: usize) -> bool {
    matches!(rows, 3 | 6)
}

/// Solves `A x = b` for symmetric positive definite `A` (`n x n` in `a`, row-major; only the
/// lower triangle, `a[i * n + j]` with `j <= i`, is read, so a column-major matrix with its upper
/// triangle filled serves as well) by an in-place `L D L^T` factorisation: `a` is overwritten by
/// the unit lower factor `L` below its diagonal and by `1 / D` on it, `b` by `x`. Returns
/// `false`, with both clobbered, when `A` is not positive definite.
///
/// `L D L^T` rather than Cholesky: one division per pivot and no square root, and every other
/// step a multiplication. The solve's critical path is a chain of pivots; with Cholesky's
/// square roots and a division for each entry of `L` and each substitution, a 6 x 6 pose step
/// spent most of its time waiting on them. Rows as contiguous slices keep the inner products
/// free of bounds checks; nalgebra's `Cholesky` consumes the matrix and drops it on failure,
/// which would cost an allocation on exactly the steps that fail.
#[inline(always)]
fn ldlt_solve_in_place(a: &mut [Real], b: &mut [Real], n: usize) -> bool {
    let (a, b) = (&mut a[..n * n], &mut b[..n]);
    for i in 0..n {
        let (done, rest) = a.split_at_mut(i * n);
        let row_i = &mut rest[..n];
        // u_ij = a_ij - sum_k<j u_ik L_jk: the entries of L D, row i, left to right.
        for j in 0..i {
            let row_j = &done[j * n..j * n + n];
            let dot: Real = row_i[..j].iter().zip(&row_j[..j]).map(|(u, l)| u * l).sum();
            row_i[j] -= dot;
        }
        // d_i = a_ii - sum_k u_ik L_ik, then L_ik = u_ik / d_k.
        let mut pivot = row_i[i];
        for (k, u) in row_i[..i].iter_mut().enumerate() {
            let l = *u * done[k * n + k];
            pivot -= *u * l;
            *u = l;
        }
        if pivot.is_nan() || pivot <= 0.0 || pivot.is_infinite() {
            return false;
        }
        row_i[i] = 1.0 / pivot;
    }
    // L y = b, y / D, then L^T x = y / D.
    for i in 0..n {
        let row = &a[i * n..i * n + n];
        let dot: Real = row[..i].iter().zip(&b[..i]).map(|(l, y)| l * y).sum();
        b[i] -= dot;
    }
    for i in 0..n {
        b[i] *= a[i * n + i];
    }
    for i in (0..n).rev() {
        let value = b[i];
        for (k, bk) in b.iter_mut().enumerate().take(i) {
            *bk -= a[i * n + k] * value;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};

    use super::ldlt_solve_in_place;
    use crate::Real;
    use crate::math::{splitmix64, unit};

    /// `B^T B + scale I` for a pseudo-random `B`, and a right-hand side.
    fn system(n: usize, seed: u64, scale: Real) -> (DMatrix<Real>, DVector<Real>) {
        let mut state = seed;
        let mut next = || {
            state = splitmix64(state);
            2.0 * unit(state) - 1.0
        };
        let b = DMatrix::from_fn(n + 2, n, |_, _| next());
        let rhs = DVector::from_fn(n, |_, _| next());
        (b.transpose() * &b + DMatrix::identity(n, n) * scale, rhs)
    }

    #[test]
    fn ldlt_matches_a_reference_solve_on_well_and_badly_scaled_systems() {
        for n in 1..=10 {
            for (seed, scale) in [(1, 1.0), (2, 1e-6), (3, 1e7)] {
                let (a, rhs) = system(n, seed + 17 * n as u64, scale);
                let reference = a.clone().lu().solve(&rhs).unwrap();
                let (mut factor, mut x) = (a.clone(), rhs.clone());
                assert!(ldlt_solve_in_place(factor.as_mut_slice(), x.as_mut_slice(), n));
                let tolerance = 1e-12 * a.norm() * reference.norm() / scale.min(1.0);
                assert!((&a * &x - &rhs).norm() <= tolerance, "n {n} scale {scale}");
                assert!((&x - &reference).norm() <= 1e-8 * reference.norm(), "n {n} scale {scale}");
            }
        }
    }

    #[test]
    fn ldlt_reads_the_lower_triangle_only() {
        let (a, rhs) = system(6, 5, 1.0);
        let mut lower = a.clone();
        for row in 0..6 {
            for col in row + 1..6 {
                // Row-major a[row * 6 + col] with col > row: the upper triangle, never read.
                lower.as_mut_slice()[row * 6 + col] = Real::NAN;
            }
        }
        let mut x = rhs.clone();
        assert!(ldlt_solve_in_place(lower.as_mut_slice(), x.as_mut_slice(), 6));
        assert!((&a * &x - &rhs).norm() < 1e-12);
    }

    #[test]
    fn ldlt_refuses_indefinite_and_non_finite_matrices() {
        let mut indefinite = [1.0, 2.0, 2.0, 1.0];
        assert!(!ldlt_solve_in_place(&mut indefinite, &mut [1.0, 1.0], 2));
        let mut singular = [1.0, 1.0, 1.0, 1.0];
        assert!(!ldlt_solve_in_place(&mut singular, &mut [1.0, 1.0], 2));
        let mut nan = [1.0, 0.0, 0.0, Real::NAN];
        assert!(!ldlt_solve_in_place(&mut nan, &mut [1.0, 1.0], 2));
        let mut infinite = [Real::INFINITY, 0.0, 0.0, 1.0];
        assert!(!ldlt_solve_in_place(&mut infinite, &mut [1.0, 1.0], 2));
    }
}
