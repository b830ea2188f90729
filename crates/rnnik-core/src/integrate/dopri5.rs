//! Explicit Dormand-Prince 5(4) with FSAL and Hairer-style error control.

use nalgebra::DVector;

use super::statistics::{Statistics, StopReason};
use super::{Integrator, IntegratorSettings, StopTest};
use crate::Real;
use crate::network::Equations;
use crate::problem::Evaluation;

// Butcher tableau (Dormand & Prince 1980). The system is autonomous, so the nodes
// c = (0, 1/5, 3/10, 4/5, 8/9, 1, 1) never enter a stage.
const A21: Real = 1.0 / 5.0;
const A31: Real = 3.0 / 40.0;
const A32: Real = 9.0 / 40.0;
const A41: Real = 44.0 / 45.0;
const A42: Real = -56.0 / 15.0;
const A43: Real = 32.0 / 9.0;
const A51: Real = 19372.0 / 6561.0;
const A52: Real = -25360.0 / 2187.0;
const A53: Real = 64448.0 / 6561.0;
const A54: Real = -212.0 / 729.0;
const A61: Real = 9017.0 / 3168.0;
const A62: Real = -355.0 / 33.0;
const A63: Real = 46732.0 / 5247.0;
const A64: Real = 49.0 / 176.0;
const A65: Real = -5103.0 / 18656.0;
const A71: Real = 35.0 / 384.0;
const A73: Real = 500.0 / 1113.0;
const A74: Real = 125.0 / 192.0;
const A75: Real = -2187.0 / 6784.0;
const A76: Real = 11.0 / 84.0;
// Fifth minus fourth order weights: the local error estimate.
const E1: Real = 71.0 / 57600.0;
const E3: Real = -71.0 / 16695.0;
const E4: Real = 71.0 / 1920.0;
const E5: Real = -17253.0 / 339200.0;
const E6: Real = 22.0 / 525.0;
const E7: Real = -1.0 / 40.0;

/// Step-size controller constants (Hairer, Norsett & Wanner, II.4).
const SAFETY: Real = 0.9;
const FACTOR_MIN: Real = 0.2;
const FACTOR_MAX: Real = 10.0;

/// Dormand-Prince 5(4): seven stages, the last one reused as the next step's first (FSAL).
/// `x` is clipped into the box and `y` to `>= 0` after every step, since stages with negative
/// weights can leave them.
#[derive(Debug, Clone, Default)]
pub struct Dopri5 {
    k: [DVector<Real>; 7],
    stage: DVector<Real>,
    next: DVector<Real>,
    /// The last accepted step size, reused as the first of the next run (warm start).
    last_step: Option<Real>,
}

impl Dopri5 {
    /// Buffers for a state of dimension `dof + constraints`.
    pub fn new(dof: usize, constraints: usize) -> Self {
        let mut integrator = Self::default();
        integrator.resize(dof, constraints);
        integrator
    }
}

/// `out = z + h * sum(w_i k_i)`.
fn combine(out: &mut DVector<Real>, z: &DVector<Real>, h: Real, terms: &[(Real, &DVector<Real>)]) {
    out.copy_from(z);
    for &(w, k) in terms {
        if w != 0.0 {
            out.axpy(h * w, k, 1.0);
        }
    }
}
/// The six new stages of a step of size `h` from `z` (`k[0]` holds its right-hand side): the
/// 5th-order solution into `next` and its right-hand side into `k[6]` (so `eval` describes
/// `next`), and the local error estimate `h sum(E_i k_i)` into `stage`. Returns that estimate's
/// norm; costs 6 right-hand sides.
#[allow(clippy::too_many_arguments)]
#[inline]
fn stages<E: Equations + ?Sized>(
    equations: &E,
    eval: &mut Evaluation,
    z: &DVector<Real>,
    k: &mut [DVector<Real>; 7],
    stage: &mut DVector<Real>,
    next: &mut DVector<Real>,
    h: Real,
    settings: &IntegratorSettings,
) -> Real {
    let [k1, k2, k3, k4, k5, k6, k7] = k;
    combine(stage, z, h, &[(A21, k1)]);
    equations.rhs(eval, stage, k2);
    combine(stage, z, h, &[(A31, k1), (A32, k2)]);
    equations.rhs(eval, stage, k3);
    combine(stage, z, h, &[(A41, k1), (A42, k2), (A43, k3)]);
    equations.rhs(eval, stage, k4);
    combine(stage, z, h, &[(A51, k1), (A52, k2), (A53, k3), (A54, k4)]);
    equations.rhs(eval, stage, k5);
    combine(stage, z, h, &[(A61, k1), (A62, k2), (A63, k3), (A64, k4), (A65, k5)]);
    equations.rhs(eval, stage, k6);
    combine(next, z, h, &[(A71, k1), (A73, k3), (A74, k4), (A75, k5), (A76, k6)]);
    equations.rhs(eval, next, k7);

    // stage <- h * sum(E_i k_i): the local error estimate (5th minus 4th order).
    stage.copy_from(k1);
    stage.scale_mut(h * E1);
    for (w, kk) in [(E3, &*k3), (E4, &*k4), (E5, &*k5), (E6, &*k6), (E7, &*k7)] {
        stage.axpy(h * w, kk, 1.0);
    }
    error_norm(stage, z, next, settings)
}

/// Weighted RMS norm of `v` with scale `atol + rtol max(|a|, |b|)`.
fn error_norm(v: &DVector<Real>, a: &DVector<Real>, b: &DVector<Real>, settings: &IntegratorSettings) -> Real {
    let mut sum = 0.0;
    for i in 0..v.len() {
        let scale = settings.atol + settings.rtol * a[i].abs().max(b[i].abs());
        let ratio = v[i] / scale;
        sum += ratio * ratio;
    }
    (sum / v.len().max(1) as Real).sqrt()
}

impl Integrator for Dopri5 {
    fn reset(&mut self) {
        self.last_step = None;
    }

    fn carried_step(&self) -> Option<Real> {
        self.last_step
    }

    fn carry_step(&mut self, step: Option<Real>) {
        self.last_step = step;
    }

    fn resize(&mut self, dof: usize, constraints: usize) {
        let dim = dof + constraints;
        if self.stage.len() != dim {
            for k in &mut self.k {
                *k = DVector::zeros(dim);
            }
            self.stage = DVector::zeros(dim);
            self.next = DVector::zeros(dim);
            self.last_step = None;
        }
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
        let Self { k, stage, next, last_step } = self;
        equations.rhs(eval, z, &mut k[0]);
        stats.rhs_evals += 1;
        dz.copy_from(&k[0]);
        if let Some(reason) = stop.accepted(equations, eval, z, dz, stats) {
            return reason;
        }
        let mut h = match *last_step {
            Some(h) => h,
            None => {
                let h = initial_step(equations, eval, z, k, stage, settings);
                stats.rhs_evals += 1;
                h
            }
        };
        let mut rejected_last = false;
        loop {
            if h.is_nan() || h < settings.min_step {
                equations.rhs(eval, z, dz);
                stats.rhs_evals += 1;
                return StopReason::Stalled { step: h };
            }
            let err = stages(equations, eval, z, k, stage, next, h, settings);
            stats.rhs_evals += 6;
            let [k1, .., k7] = k;
            if !err.is_finite() {
                h *= FACTOR_MIN;
                stats.rejected += 1;
                rejected_last = true;
                if let Some(reason) = stop.rejected(stats) {
                    equations.rhs(eval, z, dz);
                    stats.rhs_evals += 1;
                    return reason;
                }
                continue;
            }
            let mut factor = if err > 0.0 { SAFETY * err.powf(-0.2) } else { FACTOR_MAX };
            factor = factor.clamp(FACTOR_MIN, if rejected_last { 1.0 } else { FACTOR_MAX });
            if err <= 1.0 {
                stats.steps += 1;
                z.copy_from(next);
                if equations.project(z) {
                    equations.rhs(eval, z, k1);
                    stats.rhs_evals += 1;
                } else {
                    // FSAL: the last stage was evaluated at the new state, and `eval` holds it.
                    std::mem::swap(k1, k7);
                }
                *last_step = Some(h);
                h *= factor;
                rejected_last = false;
                dz.copy_from(k1);
                if let Some(reason) = stop.accepted(equations, eval, z, dz, stats) {
                    return reason;
                }
            } else {
                stats.rejected += 1;
                h *= factor.min(1.0);
                rejected_last = true;
                if let Some(reason) = stop.rejected(stats) {
                    equations.rhs(eval, z, dz);
                    stats.rhs_evals += 1;
                    return reason;
                }
            }
        }
    }
}

/// Hairer's starting step (II.4): from the sizes of `z`, `f(z)` and a trial Euler step's change
/// in `f`. Uses one right-hand-side evaluation; `k[0]` holds `f(z)` and is kept.
fn initial_step<E: Equations + ?Sized>(
    equations: &E,
    eval: &mut Evaluation,
    z: &DVector<Real>,
    k: &mut [DVector<Real>; 7],
    stage: &mut DVector<Real>,
    settings: &IntegratorSettings,
) -> Real {
    let d0 = error_norm(z, z, z, settings);
    let d1 = error_norm(&k[0], z, z, settings);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    stage.copy_from(z);
    stage.axpy(h0, &k[0], 1.0);
    equations.project(stage);
    let [k1, k2, ..] = k;
    equations.rhs(eval, stage, k2);
    k2.axpy(-1.0, k1, 1.0);
    let d2 = error_norm(k2, z, z, settings) / h0;
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
    (100.0 * h0).min(h1)
}
