//! Shared helpers for the integration tests: a seeded generator and random configurations.
#![allow(dead_code)]

use rnnik::Robot;

/// SplitMix64: a tiny deterministic generator so every test run sees the same samples.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A configuration uniform inside the joint limits (infinite limits clamped to +-pi).
    pub fn configuration(&mut self, robot: &Robot) -> Vec<f64> {
        robot
            .joints()
            .iter()
            .map(|j| self.range(j.lower.max(-std::f64::consts::PI), j.upper.min(std::f64::consts::PI)))
            .collect()
    }
}

/// KKT measures of a point, computed independently of the solver: cost and constraint gradients
/// by central differences of forward kinematics, clearances by parry3d-f64.
pub mod kkt {
    use nalgebra::Point3;
    use parry3d_f64::math::{Pose, Vector};
    use parry3d_f64::query;
    use parry3d_f64::shape::{Ball, Capsule};
    use rnnik::collision::{Obstacle, Shape};
    use rnnik::kinematics::{KinematicsData, forward_kinematics, point_position};
    use rnnik::{Robot, Sphere};

    /// Worst violations of the KKT conditions at one point.
    #[derive(Debug, Clone, Copy)]
    pub struct Report {
        /// Largest |component| of grad L not balanced by the box's normal cone.
        pub stationarity: f64,
        /// Largest g_j (violation when > 0), m.
        pub primal: f64,
        /// Most negative multiplier (violation when < 0).
        pub dual: f64,
        /// Largest |y_j g_j|.
        pub complementarity: f64,
    }

    fn glam(p: &Point3<f64>) -> Vector {
        Vector::new(p.x, p.y, p.z)
    }

    /// Signed clearances (m) of every segment-obstacle pair at `q`, from parry.
    pub fn clearances(robot: &Robot, obstacles: &[Obstacle], q: &[f64]) -> Vec<f64> {
        let mut data = KinematicsData::new(robot);
        forward_kinematics(robot, &mut data, q);
        let mut out = Vec::new();
        for segment in robot.segments() {
            let a = point_position(&data, &segment.start);
            let b = point_position(&data, &segment.end);
            for obstacle in obstacles {
                let Shape::Sphere(Sphere { center, radius }) = obstacle.shape() else { panic!("spheres only") };
                let capsule = Capsule::new(glam(&a), glam(&b), segment.radius);
                let ball = Ball::new(*radius);
                let contact = query::contact(
                    &Pose::identity(),
                    &capsule,
                    &Pose::translation(center.x, center.y, center.z),
                    &ball,
                    1e3,
                )
                .unwrap()
                .unwrap();
                out.push(contact.dist);
            }
        }
        out
    }

    fn cost(robot: &Robot, target: &Point3<f64>, q: &[f64]) -> f64 {
        let mut data = KinematicsData::new(robot);
        forward_kinematics(robot, &mut data, q);
        0.5 * (target - Point3::from(data.tip.translation.vector)).norm_squared()
    }

    /// KKT report at joint values `q` with multipliers `y` for the box `[lower, upper]`.
    #[allow(clippy::too_many_arguments)]
    pub fn check(
        robot: &Robot,
        obstacles: &[Obstacle],
        margin: f64,
        target: &Point3<f64>,
        q: &[f64],
        y: &[f64],
        lower: &[f64],
        upper: &[f64],
    ) -> Report {
        let h = 1e-6;
        let g = |q: &[f64]| clearances(robot, obstacles, q).iter().map(|c| margin - c).collect::<Vec<_>>();
        let g0 = g(q);
        let mut stationarity: f64 = 0.0;
        for i in 0..q.len() {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[i] += h;
            qm[i] -= h;
            let mut grad = (cost(robot, target, &qp) - cost(robot, target, &qm)) / (2.0 * h);
            let (gp, gm) = (g(&qp), g(&qm));
            for j in 0..y.len() {
                grad += y[j] * (gp[j] - gm[j]) / (2.0 * h);
            }
            // The box's normal cone: at the lower bound grad L >= 0 is allowed, at the upper <= 0.
            let at_lower = q[i] <= lower[i] + 1e-12;
            let at_upper = q[i] >= upper[i] - 1e-12;
            let violation = if at_lower && at_upper {
                0.0
            } else if at_lower {
                (-grad).max(0.0)
            } else if at_upper {
                grad.max(0.0)
            } else {
                grad.abs()
            };
            stationarity = stationarity.max(violation);
        }
        Report {
            stationarity,
            primal: g0.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            dual: y.iter().copied().fold(0.0, f64::min),
            complementarity: y.iter().zip(&g0).map(|(a, b)| (a * b).abs()).fold(0.0, f64::max),
        }
    }
}
