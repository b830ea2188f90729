//! Where the restarts of a cold solve start: a Halton sequence over the joint limits, shifted by
//! the seed (a Cranley-Patterson rotation), so the starts cover the joint space evenly, are the
//! same for every target and thread, and never depend on the clock.

use crate::Real;
use crate::math::{HALTON_PRIMES, shifted_halton, splitmix64, unit};
use crate::model::Robot;

/// Writes restart start `k` (k >= 1) for `robot` and `seed` into `out` (length `dof`): point `k`
/// of the shifted Halton sequence mapped into each joint's limits (a continuous joint's into
/// [-pi, pi]; a side without a limit is taken 2 pi from the other).
pub fn restart_start(robot: &Robot, seed: u64, k: usize, out: &mut [Real]) {
    for (j, (joint, slot)) in robot.joints().iter().zip(out.iter_mut()).enumerate() {
        // Every prime is a base; joints past them reuse one, their own shift keeps them apart.
        let shift = unit(seed ^ splitmix64(j as u64 + 1));
        let u = shifted_halton(k as u64, j, HALTON_PRIMES.len(), shift);
        let pi = std::f64::consts::PI;
        let (lo, hi) = match (joint.lower.is_finite(), joint.upper.is_finite()) {
            (true, true) => (joint.lower, joint.upper),
            (false, false) => (-pi, pi),
            (true, false) => (joint.lower, joint.lower + 2.0 * pi),
            (false, true) => (joint.upper - 2.0 * pi, joint.upper),
        };
        *slot = (lo + u * (hi - lo)).clamp(joint.lower, joint.upper);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_cover_the_limits_and_follow_the_seed() {
        let robot = Robot::pa10();
        let mut a = vec![0.0; 7];
        let mut b = vec![0.0; 7];
        let mut c = vec![0.0; 7];
        restart_start(&robot, 7, 3, &mut a);
        restart_start(&robot, 7, 3, &mut b);
        restart_start(&robot, 8, 3, &mut c);
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!((crate::math::radical_inverse(5, 2) - 0.625).abs() < 1e-15);
        assert!((crate::math::radical_inverse(7, 3) - (1.0 / 3.0 + 2.0 / 9.0)).abs() < 1e-15);
        // 64 starts fill every joint's range: each quarter of each range is visited.
        let mut visited = [[false; 4]; 7];
        for k in 1..=64 {
            restart_start(&robot, 0, k, &mut a);
            for (j, joint) in robot.joints().iter().enumerate() {
                assert!(a[j] >= joint.lower && a[j] <= joint.upper);
                let quarter = ((a[j] - joint.lower) / (joint.upper - joint.lower) * 4.0).floor() as usize;
                visited[j][quarter.min(3)] = true;
            }
        }
        assert!(visited.iter().all(|v| v.iter().all(|&x| x)), "{visited:?}");
    }
}
