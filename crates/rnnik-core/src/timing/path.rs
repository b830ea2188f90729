//! The joint path retimed: a C2 cubic spline through the waypoints over their joint-space arc.

use crate::Real;
use crate::error::TimingError;

/// Most waypoints a path may have (a cap, so that no input makes retiming unbounded).
pub const MAX_WAYPOINTS: usize = 1_000_000;

/// `q(s)`: per joint a cubic spline (not-a-knot ends, SciPy's `CubicSpline` default, which
/// toppra's `SplineInterpolator` uses) through the distinct waypoints, over the path parameter
/// `s`, the cumulative joint-space chord length (Euclidean norm over the joints, rad or m), so
/// `|q'(s)|` is close to 1. Two distinct points give a line, three a parabola per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpline {
    dof: usize,
    /// Knots: `s` of every distinct waypoint, strictly increasing from 0.
    knots: Vec<Real>,
    /// Positions at the knots, `knots.len() x dof`, row-major.
    values: Vec<Real>,
    /// Second derivatives at the knots, the same layout.
    moments: Vec<Real>,
    /// For every waypoint given (duplicates included), its `s`.
    waypoint_s: Vec<Real>,
}

impl JointSpline {
    /// The spline through `positions` (`rows x dof`, row-major, rad or m). Consecutive equal
    /// rows are one knot (they share their `s`).
    ///
    /// # Errors
    /// [`TimingError::NotFinite`] for a NaN or infinite position, [`TimingError::TooFewPoints`]
    /// for fewer than 2 distinct rows, [`TimingError::TooLong`] beyond [`MAX_WAYPOINTS`],
    /// [`TimingError::WrongLength`] when `positions` is not a whole number of rows.
    pub fn new(positions: &[Real], dof: usize) -> Result<Self, TimingError> {
        if dof == 0 || positions.len() % dof != 0 {
            return Err(TimingError::WrongLength { name: "positions", got: positions.len(), expected: dof });
        }
        let rows = positions.len() / dof;
        if rows > MAX_WAYPOINTS {
            return Err(TimingError::TooLong { what: "waypoints", got: rows, max: MAX_WAYPOINTS });
        }
        if let Some(index) = positions.iter().position(|v| !v.is_finite()) {
            return Err(TimingError::NotFinite { name: "positions", row: index / dof, joint: index % dof });
        }
        let mut knots = vec![0.0];
        let mut values = positions[..dof.min(positions.len())].to_vec();
        let mut waypoint_s = Vec::with_capacity(rows);
        if rows > 0 {
            waypoint_s.push(0.0);
        }
        for k in 1..rows {
            let (before, row) = (&positions[(k - 1) * dof..k * dof], &positions[k * dof..(k + 1) * dof]);
            let chord = before.iter().zip(row).map(|(a, b)| (b - a) * (b - a)).sum::<Real>().sqrt();
            let last = knots[knots.len() - 1];
            if chord > 0.0 && last + chord > last {
                knots.push(last + chord);
                values.extend_from_slice(row);
            }
            waypoint_s.push(knots[knots.len() - 1]);
        }
        if knots.len() < 2 {
            return Err(TimingError::TooFewPoints { distinct: knots.len().min(rows) });
        }
        let mut spline = Self::with_parameter(&knots, &values, dof)?;
        spline.waypoint_s = waypoint_s;
        Ok(spline)
    }

    /// The spline through `positions` (`knots.len() x dof`, row-major) at the given path
    /// parameters `knots` (strictly increasing from 0), as toppra's `SplineInterpolator(ss, ...)`.
    ///
    /// # Errors
    /// [`TimingError::WrongLength`], [`TimingError::NotFinite`], [`TimingError::TooFewPoints`]
    /// for fewer than 2 knots, [`TimingError::NotIncreasing`] for knots that do not increase
    /// from 0.
    pub fn with_parameter(knots: &[Real], positions: &[Real], dof: usize) -> Result<Self, TimingError> {
        if dof == 0 || positions.len() != knots.len() * dof {
            return Err(TimingError::WrongLength {
                name: "positions",
                got: positions.len(),
                expected: knots.len() * dof,
            });
        }
        if knots.len() > MAX_WAYPOINTS {
            return Err(TimingError::TooLong { what: "waypoints", got: knots.len(), max: MAX_WAYPOINTS });
        }
        if let Some(index) = positions.iter().position(|v| !v.is_finite()) {
            return Err(TimingError::NotFinite { name: "positions", row: index / dof, joint: index % dof });
        }
        if knots.len() < 2 {
            return Err(TimingError::TooFewPoints { distinct: knots.len() });
        }
        if let Some(index) = (0..knots.len()).find(|&i| {
            let ok = if i == 0 { knots[0] == 0.0 } else { knots[i] > knots[i - 1] && knots[i].is_finite() };
            !ok
        }) {
            return Err(TimingError::NotIncreasing { index, value: knots[index] });
        }
        let moments = not_a_knot_moments(knots, positions, dof);
        Ok(Self { dof, knots: knots.to_vec(), values: positions.to_vec(), moments, waypoint_s: knots.to_vec() })
    }

    /// Joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The path's length `s` at its end (rad or m of joint-space arc).
    pub fn length(&self) -> Real {
        self.knots[self.knots.len() - 1]
    }

    /// The knots: `s` of every distinct waypoint.
    pub fn knots(&self) -> &[Real] {
        &self.knots
    }

    /// `s` of every waypoint given, in order.
    pub fn waypoint_s(&self) -> &[Real] {
        &self.waypoint_s
    }

    /// Writes `q(s)`, `q'(s)` and `q''(s)` (each `dof` values) at `s`, clamped into the path.
    pub fn evaluate(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let s = s.clamp(0.0, self.length());
        // The interval [knots[i], knots[i + 1]] holding s.
        let i = self.knots.partition_point(|&k| k <= s).saturating_sub(1).min(self.knots.len() - 2);
        let (a, b) = (self.knots[i], self.knots[i + 1]);
        let h = b - a;
        let (l, r) = (b - s, s - a);
        let n = self.dof;
        for j in 0..n {
            let (y0, y1) = (self.values[i * n + j], self.values[(i + 1) * n + j]);
            let (m0, m1) = (self.moments[i * n + j], self.moments[(i + 1) * n + j]);
            let (c0, c1) = (y0 / h - m0 * h / 6.0, y1 / h - m1 * h / 6.0);
            q[j] = m0 * l * l * l / (6.0 * h) + m1 * r * r * r / (6.0 * h) + c0 * l + c1 * r;
            dq[j] = -m0 * l * l / (2.0 * h) + m1 * r * r / (2.0 * h) - c0 + c1;
            ddq[j] = (m0 * l + m1 * r) / h;
        }
    }
}

/// Second derivatives at the knots of the not-a-knot cubic spline through `values` (row-major,
/// `dof` a row): the third derivative is continuous at the second and the second-to-last knot.
/// Two knots: a line (zero moments); three: one parabola (equal moments); more: the tridiagonal
/// system of the inner moments with the two end conditions folded in (diagonally dominant, so
/// Thomas's elimination needs no pivoting).
fn not_a_knot_moments(knots: &[Real], values: &[Real], dof: usize) -> Vec<Real> {
    let n = knots.len();
    let mut moments = vec![0.0; n * dof];
    if n == 2 {
        return moments;
    }
    let h: Vec<Real> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    let rhs = |i: usize, j: usize| {
        6.0 * ((values[(i + 1) * dof + j] - values[i * dof + j]) / h[i]
            - (values[i * dof + j] - values[(i - 1) * dof + j]) / h[i - 1])
    };
    if n == 3 {
        for j in 0..dof {
            let m = rhs(1, j) / (3.0 * (h[0] + h[1]));
            for i in 0..3 {
                moments[i * dof + j] = m;
            }
        }
        return moments;
    }
    // Unknowns M_1 .. M_(n-2): row r is knot i = r + 1.
    let inner = n - 2;
    let (mut sub, mut diag, mut sup) = (vec![0.0; inner], vec![0.0; inner], vec![0.0; inner]);
    for r in 0..inner {
        let i = r + 1;
        sub[r] = h[i - 1];
        diag[r] = 2.0 * (h[i - 1] + h[i]);
        sup[r] = h[i];
    }
    // M_0 = (1 + h0/h1) M_1 - (h0/h1) M_2, folded into the first row.
    let (h0, h1) = (h[0], h[1]);
    diag[0] += h0 * (1.0 + h0 / h1);
    sup[0] -= h0 * h0 / h1;
    // M_(n-1) = (1 + hl/hp) M_(n-2) - (hl/hp) M_(n-3), folded into the last row.
    let (hp, hl) = (h[n - 3], h[n - 2]);
    diag[inner - 1] += hl * (1.0 + hl / hp);
    sub[inner - 1] -= hl * hl / hp;
    let mut c = vec![0.0; inner];
    let mut d = vec![0.0; inner];
    for j in 0..dof {
        // Thomas's algorithm.
        c[0] = sup[0] / diag[0];
        d[0] = rhs(1, j) / diag[0];
        for r in 1..inner {
            let m = diag[r] - sub[r] * c[r - 1];
            c[r] = sup[r] / m;
            d[r] = (rhs(r + 1, j) - sub[r] * d[r - 1]) / m;
        }
        for r in (0..inner).rev() {
            let next = if r + 1 < inner { moments[(r + 2) * dof + j] } else { 0.0 };
            moments[(r + 1) * dof + j] = d[r] - c[r] * next;
        }
        let (m1, m2) = (moments[dof + j], moments[2 * dof + j]);
        moments[j] = (1.0 + h0 / h1) * m1 - (h0 / h1) * m2;
        let (ma, mb) = (moments[(n - 2) * dof + j], moments[(n - 3) * dof + j]);
        moments[(n - 1) * dof + j] = (1.0 + hl / hp) * ma - (hl / hp) * mb;
    }
    moments
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(spline: &JointSpline, s: Real) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
        let n = spline.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        spline.evaluate(s, &mut q, &mut dq, &mut ddq);
        (q, dq, ddq)
    }

    #[test]
    fn the_spline_interpolates_is_c2_and_reproduces_a_cubic() {
        // A cubic in s is its own not-a-knot spline: values and derivatives exact everywhere.
        let f = |x: Real| 0.2 + x + 0.1 * x * x - 0.05 * x * x * x;
        let df = |x: Real| 1.0 + 0.2 * x - 0.15 * x * x;
        let xs: Vec<Real> = [0.0, 0.3, 0.5, 1.1, 1.6, 2.0, 2.2].to_vec();
        let positions: Vec<Real> = xs.iter().map(|&x| f(x)).collect();
        let spline = JointSpline::with_parameter(&xs, &positions, 1).unwrap();
        for s in [0.0, 0.1, 0.45, 0.8, 1.3, 2.1, 2.2] {
            let (q, dq, ddq) = eval(&spline, s);
            assert!((q[0] - f(s)).abs() < 1e-13 && (dq[0] - df(s)).abs() < 1e-12, "{s}");
            assert!((ddq[0] - (0.2 - 0.3 * s)).abs() < 1e-11, "{s}");
        }
        // Three knots: the parabola; through a 2-joint path by chord length, interpolating.
        let parabola = JointSpline::with_parameter(&[0.0, 1.0, 3.0], &[0.0, 1.0, 9.0], 1).unwrap();
        assert!((eval(&parabola, 2.0).0[0] - 4.0).abs() < 1e-14);
        let positions = [0.0, 0.0, 0.3, 0.1, 0.5, 0.5, 0.4, 0.9, 0.1, 1.2];
        let spline = JointSpline::new(&positions, 2).unwrap();
        for (k, &s) in spline.waypoint_s().iter().enumerate() {
            let q = eval(&spline, s).0;
            assert!((q[0] - positions[2 * k]).abs() < 1e-14 && (q[1] - positions[2 * k + 1]).abs() < 1e-14);
        }
        // Second derivative continuous at every inner knot.
        for &s in &spline.knots()[1..spline.knots().len() - 1] {
            let (a, b) = (eval(&spline, s - 1e-9).2[0], eval(&spline, s + 1e-9).2[0]);
            assert!((a - b).abs() < 1e-6, "{a} {b}");
        }
        // First derivative against central differences.
        for s in [0.05, 0.4, 0.9, 1.5] {
            let e = 1e-6;
            let fd = (eval(&spline, s + e).0[0] - eval(&spline, s - e).0[0]) / (2.0 * e);
            assert!((fd - eval(&spline, s).1[0]).abs() < 1e-7);
            let fd2 = (eval(&spline, s + e).1[0] - eval(&spline, s - e).1[0]) / (2.0 * e);
            assert!((fd2 - eval(&spline, s).2[0]).abs() < 1e-6);
        }
    }

    #[test]
    fn bad_paths_are_refused_with_their_cause() {
        assert_eq!(JointSpline::new(&[0.0, 0.0, 0.0, 0.0], 2).unwrap_err(), TimingError::TooFewPoints { distinct: 1 });
        assert_eq!(
            JointSpline::new(&[0.0, 0.0, Real::NAN, 1.0], 2).unwrap_err(),
            TimingError::NotFinite { name: "positions", row: 1, joint: 0 }
        );
        assert!(matches!(JointSpline::new(&[0.0, 0.0, 1.0], 2), Err(TimingError::WrongLength { .. })));
        // Repeated rows share their s: three rows, two distinct, a line.
        let spline = JointSpline::new(&[0.0, 0.0, 0.0, 0.0, 3.0, 4.0], 2).unwrap();
        assert_eq!(spline.waypoint_s(), &[0.0, 0.0, 5.0]);
        assert_eq!(eval(&spline, 2.5).0, vec![1.5, 2.0]);
    }
}
