//! Time-optimal parametrisation of a joint path under velocity and acceleration limits
//! (TOPP-RA: reachability analysis on a grid, Pham and Pham 2018; the `toppra` package).

use super::path::JointSpline;
use crate::Real;
use crate::error::TimingError;

/// Most grid points a parametrisation may use.
pub const MAX_GRID_POINTS: usize = 200_000;

/// Per-joint limits of a retimed path (rad/s, rad/s^2, or m/s, m/s^2 for prismatic joints).
#[derive(Debug, Clone, PartialEq)]
pub struct TimingLimits {
    /// `|qdot_i| <= velocity[i]`, each > 0 (`inf`: none).
    pub velocity: Vec<Real>,
    /// `|qddot_i| <= acceleration[i]`, each > 0 (`inf`: none).
    pub acceleration: Vec<Real>,
}

impl TimingLimits {
    /// Checks the limits for a path of `dof` joints.
    ///
    /// # Errors
    /// [`TimingError::WrongLength`] for a wrong count, [`TimingError::InvalidLimit`] for a limit
    /// that is not > 0 (NaN included: a zero limit admits no motion),
    /// [`TimingError::Unbounded`] when every limit is `inf` (the motion would take no time).
    pub fn check(&self, dof: usize) -> Result<(), TimingError> {
        for (name, values) in [("velocity_limits", &self.velocity), ("acceleration_limits", &self.acceleration)] {
            if values.len() != dof {
                return Err(TimingError::WrongLength { name, got: values.len(), expected: dof });
            }
            if let Some((joint, &value)) = values.iter().enumerate().find(|(_, v)| v.is_nan() || **v <= 0.0) {
                return Err(TimingError::InvalidLimit { name, joint, value });
            }
        }
        if self.velocity.iter().chain(&self.acceleration).all(|v| v.is_infinite()) {
            return Err(TimingError::Unbounded);
        }
        Ok(())
    }
}

/// The default number of grid points for a path of `waypoints` waypoints:
/// `max(1000, 4 waypoints)`, at most [`MAX_GRID_POINTS`]. Between grid points the limits hold
/// to the discretisation error, about 1e-3 relative at this density on smooth paths (0.1 with
/// 100 points).
pub fn default_grid_points(waypoints: usize) -> usize {
    waypoints.saturating_mul(4).clamp(1000, MAX_GRID_POINTS)
}

/// The time-optimal parametrisation of a [`JointSpline`]: on a grid `s_0 = 0 < ... < s_N = L`
/// (every knot a grid point, the intervals between knots cut into equal pieces), the squared
/// path speed `x_k = sdot^2` at every grid point and the path acceleration `u_k = sddot`,
/// constant over `[s_k, s_(k+1)]` (so `x_(k+1) = x_k + 2 u_k (s_(k+1) - s_k)`), with `x_0 =
/// x_N = 0` (at rest at both ends), and the times `t_k` at the grid points.
///
/// The constraints hold at every grid point: `|q'(s_k)| sqrt(x_k) <= v` and, with the
/// interval's `u` at both of its ends (toppra's `Interpolation` discretisation, its default for
/// joint accelerations), `|q'(s) u_k + q''(s) x(s)| <= a` per joint at `s = s_k` and
/// `s_(k+1)`; between grid points they hold to the grid's discretisation error.
#[derive(Debug, Clone, PartialEq)]
pub struct Parametrization {
    /// Grid points (`s`, rad or m of joint-space arc).
    pub grid: Vec<Real>,
    /// `sdot^2` at every grid point (1/s^2 in units of `s`).
    pub x: Vec<Real>,
    /// `sddot` on every interval, and at the last point the value chosen there (see
    /// [`Parametrization::compute`]); one per grid point.
    pub u: Vec<Real>,
    /// Time at every grid point (s), from 0.
    pub times: Vec<Real>,
}

/// One grid point's constraints, `a u + b x <= c` for every row, plus `0 <= x <= x_max`.
struct Rows<'a> {
    a: &'a [Real],
    b: &'a [Real],
    c: &'a [Real],
    x_max: Real,
}

/// Every grid point's rows, `width` slots a point of which `used[k]` are set.
struct PointRows<'a> {
    a: &'a [Real],
    b: &'a [Real],
    c: &'a [Real],
    used: &'a [usize],
    x_max: &'a [Real],
    width: usize,
    grid: &'a [Real],
}

impl PointRows<'_> {
    /// Interval k's rows (toppra's `Interpolation` discretisation): point k's at `(u, x)` and,
    /// unless `last`, point k+1's at `(u, x + 2 delta u)`, so that `u_k` keeps the limits at
    /// both ends; written into `scratch` (`6 width` values).
    fn step<'s>(&self, k: usize, last: bool, scratch: &'s mut [Real]) -> Rows<'s> {
        let (sa, rest) = scratch.split_at_mut(2 * self.width);
        let (sb, sc) = rest.split_at_mut(2 * self.width);
        let mut m = 0;
        for i in k * self.width..k * self.width + self.used[k] {
            (sa[m], sb[m], sc[m]) = (self.a[i], self.b[i], self.c[i]);
            m += 1;
        }
        if !last {
            let delta = self.grid[k + 1] - self.grid[k];
            for i in (k + 1) * self.width..(k + 1) * self.width + self.used[k + 1] {
                (sa[m], sb[m], sc[m]) = (self.a[i] + 2.0 * delta * self.b[i], self.b[i], self.c[i]);
                m += 1;
            }
        }
        Rows { a: &sa[..m], b: &sb[..m], c: &sc[..m], x_max: self.x_max[k] }
    }
}

/// Slack for rounding in the interval arithmetic (relative).
const SLACK: Real = 1e-12;

impl Rows<'_> {
    /// The interval of `u` that the rows admit at `x` (`lo > hi` when none).
    fn u_range(&self, x: Real) -> (Real, Real) {
        let (mut lo, mut hi) = (Real::NEG_INFINITY, Real::INFINITY);
        for ((&a, &b), &c) in self.a.iter().zip(self.b).zip(self.c) {
            let rest = c - b * x;
            if a > 0.0 {
                hi = hi.min(rest / a);
            } else if a < 0.0 {
                lo = lo.max(rest / a);
            }
        }
        (lo, hi)
    }

    /// The interval of `x` in `[0, x_max]` for which some `u` meets the rows and lands
    /// `x + 2 delta u` in `[next_lo, next_hi]`: Fourier-Motzkin elimination of `u`, exact for
    /// two variables. `None` when empty.
    fn reachable_from(&self, delta: Real, next_lo: Real, next_hi: Real) -> Option<(Real, Real)> {
        let (mut lo, mut hi): (Real, Real) = (0.0, self.x_max);
        // The landing rows: x + 2 delta u <= next_hi and -x - 2 delta u <= -next_lo.
        let land = [(2.0 * delta, 1.0, next_hi), (-2.0 * delta, -1.0, -next_lo)];
        let rows = || self.a.iter().zip(self.b).zip(self.c).map(|((&a, &b), &c)| (a, b, c)).chain(land);
        let mut bound = |coef: Real, rhs: Real, scale: Real| -> bool {
            // coef x <= rhs, with `scale` the size of the terms for the rounding slack.
            let slack = SLACK * scale;
            if coef.abs() <= 1e-14 * scale.max(Real::MIN_POSITIVE) {
                return rhs >= -slack;
            }
            if coef > 0.0 {
                hi = hi.min((rhs + slack) / coef);
            } else {
                lo = lo.max((rhs + slack) / coef);
            }
            true
        };
        for (a, b, c) in rows() {
            if a == 0.0 && !bound(b, c, b.abs() + c.abs()) {
                return None;
            }
        }
        for (au, bu, cu) in rows().filter(|r| r.0 > 0.0) {
            for (al, bl, cl) in rows().filter(|r| r.0 < 0.0) {
                // (-al) (au u + bu x) + au (al u + bl x) <= (-al) cu + au cl: u cancels.
                let coef = -al * bu + au * bl;
                let rhs = -al * cu + au * cl;
                let scale = (al * bu).abs() + (au * bl).abs() + (al * cu).abs() + (au * cl).abs();
                if !bound(coef, rhs, scale) {
                    return None;
                }
            }
        }
        (lo <= hi).then_some((lo, hi.max(lo)))
    }
}

impl Parametrization {
    /// The time-optimal parametrisation of `path` under `limits` on a grid of about
    /// `grid_points` points (at least every knot; see [`default_grid_points`]).
    ///
    /// The backward pass makes the controllable sets `K_k` (the `x_k` from which the path can
    /// still come to rest at its end), `K_N = {0}`; the forward pass starts at rest and takes
    /// the largest `u_k` that keeps `x_(k+1)` in `K_(k+1)`. Times: `t_(k+1) = t_k + 2 (s_(k+1) -
    /// s_k) / (sdot_k + sdot_(k+1))`, exact for a constant `u` over the interval and finite
    /// wherever the two ends are not both at rest. At the last point, where no interval
    /// follows, `u` is the last interval's (which the limits admit there).
    ///
    /// # Errors
    /// [`TimingLimits::check`]'s errors; [`TimingError::GridPoints`] for fewer than 2 or more
    /// than [`MAX_GRID_POINTS`] points; [`TimingError::NoMotion`] when the limits admit no
    /// motion along the path (a controllable set empty, or the path cannot leave its start).
    pub fn compute(path: &JointSpline, limits: &TimingLimits, grid_points: usize) -> Result<Self, TimingError> {
        let n = path.dof();
        limits.check(n)?;
        if !(2..=MAX_GRID_POINTS).contains(&grid_points) {
            return Err(TimingError::GridPoints { got: grid_points, max: MAX_GRID_POINTS });
        }
        let grid = make_grid(path.knots(), grid_points);
        let points = grid.len();
        if points > MAX_GRID_POINTS {
            return Err(TimingError::GridPoints { got: points, max: MAX_GRID_POINTS });
        }
        // Every grid point's rows: 2 per joint with a finite acceleration limit.
        let rows_per_point = 2 * n;
        let (mut a, mut b, mut c) = (
            vec![0.0; points * rows_per_point],
            vec![0.0; points * rows_per_point],
            vec![0.0; points * rows_per_point],
        );
        let mut x_max = vec![Real::INFINITY; points];
        let mut used = vec![0usize; points];
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (k, &s) in grid.iter().enumerate() {
            path.evaluate(s, &mut q, &mut dq, &mut ddq);
            let mut m = 0;
            for j in 0..n {
                let v = limits.velocity[j];
                if v.is_finite() && dq[j] != 0.0 {
                    x_max[k] = x_max[k].min((v / dq[j]) * (v / dq[j]));
                }
                let limit = limits.acceleration[j];
                if limit.is_finite() {
                    let at = k * rows_per_point + m;
                    (a[at], b[at], c[at]) = (dq[j], ddq[j], limit);
                    (a[at + 1], b[at + 1], c[at + 1]) = (-dq[j], -ddq[j], limit);
                    m += 2;
                }
            }
            used[k] = m;
        }
        // Interval k's rows (toppra's `Interpolation` discretisation): point k's at (u, x) and
        // point k+1's at (u, x + 2 delta u), so that u_k keeps the limits at both ends.
        let table = PointRows { a: &a, b: &b, c: &c, used: &used, x_max: &x_max, width: rows_per_point, grid: &grid };
        let mut scratch = vec![0.0; 3 * 2 * rows_per_point];
        // Backward pass: the controllable sets.
        let mut controllable = vec![(0.0, 0.0); points];
        for k in (0..points - 1).rev() {
            let delta = grid[k + 1] - grid[k];
            let (lo, hi) = controllable[k + 1];
            controllable[k] = table
                .step(k, false, &mut scratch)
                .reachable_from(delta, lo, hi)
                .ok_or(TimingError::NoMotion { s: grid[k] })?;
        }
        if controllable[0].0 > 0.0 {
            return Err(TimingError::NoMotion { s: 0.0 });
        }
        // Forward pass: greedy, from rest.
        let mut x = vec![0.0; points];
        let mut u = vec![0.0; points];
        for k in 0..points - 1 {
            let delta = grid[k + 1] - grid[k];
            let (lo, hi) = table.step(k, false, &mut scratch).u_range(x[k]);
            let (next_lo, next_hi) = controllable[k + 1];
            // Largest u that lands in K_(k+1) and meets the rows; rounding may leave the two
            // intervals a hair apart, where the landing wins (it keeps the path controllable).
            let land_hi = (next_hi - x[k]) / (2.0 * delta);
            let land_lo = (next_lo - x[k]) / (2.0 * delta);
            let mut step = hi.min(land_hi);
            if step < lo.max(land_lo) {
                step = land_lo.max(step);
            }
            let next = (x[k] + 2.0 * delta * step).clamp(next_lo, next_hi).max(0.0);
            u[k] = (next - x[k]) / (2.0 * delta);
            x[k + 1] = next;
        }
        let last = points - 1;
        x[last] = 0.0;
        u[last - 1] = -x[last - 1] / (2.0 * (grid[last] - grid[last - 1]));
        // The last interval's u already keeps the limits at the last point.
        let (lo, hi) = table.step(last, true, &mut scratch).u_range(0.0);
        u[last] = u[last - 1].clamp(lo.min(0.0), hi.max(0.0));
        let mut times = vec![0.0; points];
        for k in 0..last {
            let speeds = x[k].sqrt() + x[k + 1].sqrt();
            if speeds <= 0.0 {
                return Err(TimingError::NoMotion { s: grid[k] });
            }
            times[k + 1] = times[k] + 2.0 * (grid[k + 1] - grid[k]) / speeds;
        }
        if !times[last].is_finite() {
            return Err(TimingError::NoMotion { s: grid[last] });
        }
        Ok(Self { grid, x, u, times })
    }

    /// Total duration (s).
    pub fn duration(&self) -> Real {
        self.times[self.times.len() - 1]
    }

    /// `(s, sdot, sddot)` at time `t` (s), clamped into `[0, duration]`: within an interval `u`
    /// is constant, so `s` is a parabola in time.
    pub fn state_at(&self, t: Real) -> (Real, Real, Real) {
        let t = t.clamp(0.0, self.duration());
        let k = self.times.partition_point(|&tk| tk <= t).saturating_sub(1).min(self.times.len() - 2);
        let tau = t - self.times[k];
        let (sd, u) = (self.x[k].sqrt(), self.u[k]);
        let s = (self.grid[k] + sd * tau + 0.5 * u * tau * tau).min(self.grid[k + 1]);
        (s, (sd + u * tau).max(0.0), u)
    }
}

/// Every knot, and the intervals between them cut into equal pieces so that the grid has about
/// `points` points (each interval at least one piece).
fn make_grid(knots: &[Real], points: usize) -> Vec<Real> {
    let length = knots[knots.len() - 1];
    let pieces = (points - 1).max(knots.len() - 1) as Real;
    let mut grid = Vec::with_capacity(points + knots.len());
    grid.push(0.0);
    for w in knots.windows(2) {
        let cuts = (((w[1] - w[0]) / length * pieces).round() as usize).max(1);
        for i in 1..cuts {
            let s = w[0] + (w[1] - w[0]) * i as Real / cuts as Real;
            if s > grid[grid.len() - 1] {
                grid.push(s);
            }
        }
        grid.push(w[1]);
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::super::timed::{Retimed, default_joint_names};
    use super::*;

    fn limits(v: Real, a: Real, dof: usize) -> TimingLimits {
        TimingLimits { velocity: vec![v; dof], acceleration: vec![a; dof] }
    }

    /// A smooth 7-joint path of `rows` waypoints (sums of sines, seeded by `phase`).
    fn wavy(rows: usize, phase: Real) -> Vec<Real> {
        let mut q = Vec::with_capacity(rows * 7);
        for k in 0..rows {
            let t = k as Real / (rows - 1) as Real;
            for j in 0..7 {
                let f = 1.0 + j as Real * 0.37;
                q.push(0.6 * (f * 3.0 * t + phase * j as Real).sin() + 0.2 * (7.0 * t * f).cos());
            }
        }
        q
    }

    /// Largest ratio of |value| to its limit over the samples of a timed trajectory.
    fn worst_ratio(m: &nalgebra::DMatrix<Real>, limits: &[Real]) -> Real {
        let mut worst: Real = 0.0;
        for k in 0..m.nrows() {
            for (j, l) in limits.iter().enumerate() {
                worst = worst.max(m[(k, j)].abs() / l);
            }
        }
        worst
    }

    #[test]
    fn a_straight_line_takes_the_bang_bang_time() {
        // One joint over 1 rad, v = 1 rad/s, a = 2 rad/s^2: accelerate for 0.5 s over 0.25 rad,
        // coast 0.5 rad in 0.5 s, brake 0.5 s: 1.5 s. The grid's collocation error is O(1/N).
        let positions: Vec<Real> = (0..11).map(|k| k as Real / 10.0).collect();
        let lims = limits(1.0, 2.0, 1);
        for points in [200, 2000] {
            let r = Retimed::new(&positions, 1, default_joint_names(1), &lims, Some(points)).unwrap();
            let t = r.trajectory.duration();
            assert!((t - 1.5).abs() < 3.0 / points as Real, "{points}: {t}");
            assert!(t >= 1.5 - 1e-8, "collocation may not beat the true optimum by more than rounding: {t}");
        }
        // Short: never reaches v, a triangle of 2 sqrt(L / a).
        let short: Vec<Real> = vec![0.0, 0.05, 0.1];
        let r = Retimed::new(&short, 1, default_joint_names(1), &lims, Some(4000)).unwrap();
        assert!((r.trajectory.duration() - 2.0 * (0.1_f64 / 2.0).sqrt()).abs() < 1e-3);
    }

    #[test]
    fn every_sample_keeps_the_limits_starts_and_ends_at_rest() {
        let q = wavy(40, 0.3);
        let v = [1.0, 1.0, 2.0, 2.0, 6.3, 6.3, 6.3];
        let a = [2.0, 2.0, 4.0, 4.0, 10.0, 10.0, 10.0];
        let lims = TimingLimits { velocity: v.to_vec(), acceleration: a.to_vec() };
        let r = Retimed::new(&q, 7, default_joint_names(7), &lims, None).unwrap();
        let t = &r.trajectory;
        assert!(worst_ratio(&t.velocities, &v) <= 1.0 + 1e-6);
        assert!(worst_ratio(&t.accelerations, &a) <= 1.0 + 1e-6);
        // Some limit binds at a sample: time-optimal, not merely feasible.
        assert!(worst_ratio(&t.velocities, &v).max(worst_ratio(&t.accelerations, &a)) > 0.99);
        for j in 0..7 {
            assert_eq!(t.velocities[(0, j)], 0.0);
            assert_eq!(t.velocities[(39, j)], 0.0);
        }
        assert_eq!(t.times[0], 0.0);
        assert!(t.times.windows(2).all(|w| w[1] > w[0]));
        // The dense motion: velocities are the derivative of positions (central differences),
        // accelerations that of velocities, and the limits hold to the grid's discretisation
        // (between grid points the constraints are not imposed).
        let p = &r.parametrization;
        let (mut q0, mut q1, mut q2) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
        let (mut v0, mut v1, mut v2) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
        let (mut a0, mut a1, mut a2) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
        let (samples, h) = (3000, 1e-6);
        let (mut worst_v, mut worst_a, mut fd_v, mut fd_a): (Real, Real, Real, Real) = (0.0, 0.0, 0.0, 0.0);
        for i in 1..samples {
            let time = p.duration() * i as Real / samples as Real;
            // Skip the instants where u jumps (grid points): the difference straddles them.
            let k = p.times.partition_point(|&tk| tk <= time);
            if k < p.times.len() && (p.times[k] - time).abs() < 2.0 * h || (time - p.times[k - 1]).abs() < 2.0 * h {
                continue;
            }
            r.sample(time - h, &mut q0, &mut v0, &mut a0);
            r.sample(time, &mut q1, &mut v1, &mut a1);
            r.sample(time + h, &mut q2, &mut v2, &mut a2);
            for j in 0..7 {
                fd_v = fd_v.max(((q2[j] - q0[j]) / (2.0 * h) - v1[j]).abs());
                fd_a = fd_a.max(((v2[j] - v0[j]) / (2.0 * h) - a1[j]).abs());
                worst_v = worst_v.max(v1[j].abs() / v[j]);
                worst_a = worst_a.max(a1[j].abs() / a[j]);
            }
        }
        assert!(fd_v < 1e-6 && fd_a < 1e-4, "{fd_v} {fd_a}");
        eprintln!("dense worst ratios: velocity {worst_v}, acceleration {worst_a}");
        // Measured on this path with the default grid (1,000 points): 1.0000x and 1.0007; with
        // 100 points they were 1.005 and 1.128, which is why the default grid is not coarser.
        assert!(worst_v <= 1.001 && worst_a <= 1.002, "{worst_v} {worst_a}");
        assert!(worst_v > 0.99, "{worst_v}");
    }

    #[test]
    fn a_limit_that_is_ignored_would_show_in_the_duration() {
        let q = wavy(30, 1.1);
        let base = Retimed::new(&q, 7, default_joint_names(7), &limits(1.5, 3.0, 7), None).unwrap();
        let slower_a = Retimed::new(&q, 7, default_joint_names(7), &limits(1.5, 1.5, 7), None).unwrap();
        let slower_v = Retimed::new(&q, 7, default_joint_names(7), &limits(0.75, 3.0, 7), None).unwrap();
        let (t, ta, tv) = (base.trajectory.duration(), slower_a.trajectory.duration(), slower_v.trajectory.duration());
        assert!(ta > 1.05 * t && tv > 1.05 * t, "{t} {ta} {tv}");
        // Halving both limits' scale by 4 in a, 2 in v is time scaled by 2 exactly (to rounding).
        let scaled = Retimed::new(&q, 7, default_joint_names(7), &limits(0.75, 0.75, 7), None).unwrap();
        assert!((scaled.trajectory.duration() - 2.0 * t).abs() < 1e-9 * t, "{}", scaled.trajectory.duration());
    }

    #[test]
    fn bad_limits_and_paths_are_errors() {
        let q = wavy(5, 0.0);
        let names = || default_joint_names(7);
        let mut l = limits(1.0, 1.0, 7);
        l.velocity[2] = 0.0;
        assert_eq!(
            Retimed::new(&q, 7, names(), &l, None).unwrap_err(),
            TimingError::InvalidLimit { name: "velocity_limits", joint: 2, value: 0.0 }
        );
        l.velocity[2] = Real::NAN;
        assert!(matches!(Retimed::new(&q, 7, names(), &l, None), Err(TimingError::InvalidLimit { joint: 2, .. })));
        let inf = limits(Real::INFINITY, Real::INFINITY, 7);
        assert_eq!(Retimed::new(&q, 7, names(), &inf, None).unwrap_err(), TimingError::Unbounded);
        let still = vec![0.5; 14];
        assert_eq!(
            Retimed::new(&still, 7, names(), &limits(1.0, 1.0, 7), None).unwrap_err(),
            TimingError::TooFewPoints { distinct: 1 }
        );
        assert!(matches!(
            Retimed::new(&q, 7, names(), &limits(1.0, 1.0, 6), None),
            Err(TimingError::WrongLength { name: "velocity_limits", .. })
        ));
        assert!(matches!(
            Retimed::new(&q, 7, names(), &limits(1.0, 1.0, 7), Some(1)),
            Err(TimingError::GridPoints { .. })
        ));
        // Velocity limits alone (infinite accelerations): the time is the integral of ds / sdot_max.
        let line: Vec<Real> = vec![0.0, 0.5, 1.0];
        let only_v = TimingLimits { velocity: vec![2.0], acceleration: vec![Real::INFINITY] };
        let r = Retimed::new(&line, 1, default_joint_names(1), &only_v, Some(1000)).unwrap();
        assert!((r.trajectory.duration() - 0.5).abs() < 2e-3, "{}", r.trajectory.duration());
    }
}
