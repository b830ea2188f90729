//! The limits whose intersection is a waypoint's box Omega: each gives an interval per joint
//! from the path so far (mink's limits).

mod acceleration_box;
mod joint_box;
mod limit;
mod speed_box;

use std::sync::Arc;

use super::Bounds;
use super::bounds::meet;
use crate::Real;

pub use acceleration_box::AccelerationBox;
pub use joint_box::JointBox;
pub use limit::{Limit, PathSoFar};
pub use speed_box::SpeedBox;

/// A problem's limits, intersected in this order: the one place a limit is registered.
pub(crate) fn standard() -> Limits {
    Limits::new(vec![Arc::new(JointBox), Arc::new(SpeedBox), Arc::new(AccelerationBox)])
}

/// Makes `bounds` the intersection of the intervals of `limits`, in order, for the next
/// configuration of `path`. Does not allocate.
pub(crate) fn intersect_all(limits: &[Arc<dyn Limit>], path: &PathSoFar<'_>, bounds: &mut Bounds) {
    bounds.unbounded();
    for limit in limits {
        limit.intersect(path, bounds);
    }
}

/// A problem's limits. Two lists are equal when they name the same limits in the same order
/// (the built-in ones carry no parameters of their own).
#[derive(Debug, Clone)]
pub(crate) struct Limits {
    list: Vec<Arc<dyn Limit>>,
    /// Whether `list` is the built-in one, joint box, speed box, acceleration box, recognised
    /// once: its box is made in one pass over the joints (every waypoint's box), any other list
    /// limit by limit.
    standard: bool,
}

impl Limits {
    /// The limits of `list`, in this order.
    pub(crate) fn new(list: Vec<Arc<dyn Limit>>) -> Self {
        let standard = matches!(list.as_slice(), [joint, speed, acceleration]
            if is::<JointBox>(joint) && is::<SpeedBox>(speed) && is::<AccelerationBox>(acceleration));
        Self { list, standard }
    }

    /// The limits, in order.
    pub(crate) fn list(&self) -> &[Arc<dyn Limit>] {
        &self.list
    }

    /// Makes `bounds` the intersection of the limits' intervals for the next configuration of
    /// `path`, as [`intersect_all`] does (the same values, bit for bit). Does not allocate.
    pub(crate) fn fill(&self, path: &PathSoFar<'_>, bounds: &mut Bounds) {
        if !self.standard {
            return intersect_all(&self.list, path, bounds);
        }
        let speed = path.previous.zip(path.dt);
        let acceleration = match (path.previous, path.before_previous, path.dt, path.acceleration) {
            (Some(p), Some(pp), Some(dt), Some(a)) => Some((p, pp, dt * dt, a)),
            _ => None,
        };
        let mut missed = None;
        let slots = bounds.lower.as_mut_slice().iter_mut().zip(bounds.upper.as_mut_slice());
        for (i, ((lo, hi), joint)) in slots.zip(path.robot.joints()).enumerate() {
            (*lo, *hi) = (Real::NEG_INFINITY, Real::INFINITY);
            let mut met = meet(lo, hi, joint.lower, joint.upper);
            if let Some((previous, dt)) = speed
                && let Some(&p) = previous.get(i)
            {
                let reach = joint.velocity * dt;
                met &= meet(lo, hi, p - reach, p + reach);
            }
            if let Some((p, pp, dt2, a)) = acceleration
                && let (Some(&p), Some(&pp), Some(&a)) = (p.get(i), pp.get(i), a.get(i))
            {
                // The same operations as `AccelerationBox`, so the one pass gives its values.
                let (coast, reach) = (2.0 * p - pp, a * dt2);
                met &= meet(lo, hi, coast - reach, coast + reach);
            }
            if !met && missed.is_none() {
                missed = Some(i);
            }
        }
        bounds.missed = missed;
    }
}

/// Whether `limit` is a `T`.
fn is<T: Limit>(limit: &Arc<dyn Limit>) -> bool {
    let any: &dyn std::any::Any = &**limit;
    any.is::<T>()
}

impl PartialEq for Limits {
    fn eq(&self, other: &Self) -> bool {
        self.list.len() == other.list.len() && self.list.iter().zip(&other.list).all(|(a, b)| a.name() == b.name())
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::{AccelerationBox, JointBox, Limit, PathSoFar, SpeedBox, intersect_all, standard};
    use crate::Real;
    use crate::model::Robot;
    use crate::problem::Bounds;

    #[test]
    fn the_standard_limits_give_the_joint_box_cold_and_the_speed_box_along_a_track() {
        let robot = Robot::pa10();
        let mut bounds = Bounds::joint_limits(&robot);
        // The standard pair's one pass gives what the limits give one by one, bit for bit.
        let both = |path: &PathSoFar<'_>, bounds: &mut Bounds| {
            let limits = standard();
            assert!(limits.standard);
            let mut one_by_one = bounds.clone();
            intersect_all(limits.list(), path, &mut one_by_one);
            limits.fill(path, bounds);
            assert_eq!(*bounds, one_by_one);
        };
        both(&PathSoFar::start(&robot), &mut bounds);
        assert_eq!(bounds, Bounds::joint_limits(&robot));
        let previous: Vec<Real> = robot.joints().iter().map(|j| 0.9 * j.upper + 0.1 * j.lower).collect();
        let dt = 0.05;
        let path = PathSoFar {
            robot: &robot,
            previous: Some(&previous),
            before_previous: None,
            dt: Some(dt),
            acceleration: None,
        };
        both(&path, &mut bounds);
        for (i, (joint, &p)) in robot.joints().iter().zip(&previous).enumerate() {
            assert_eq!(bounds.lower[i], joint.lower.max(p - joint.velocity * dt));
            assert_eq!(bounds.upper[i], joint.upper.min(p + joint.velocity * dt));
        }
        // Without dt the speed box has nothing to say.
        let path = PathSoFar { dt: None, ..path };
        both(&path, &mut bounds);
        assert_eq!(bounds, Bounds::joint_limits(&robot));
        // With the configuration before the previous one and acceleration limits (one of them
        // inf), the one pass still gives what the limits give one by one.
        let before: Vec<Real> = previous.iter().map(|p| p - 0.01).collect();
        let mut acceleration = vec![3.0; 7];
        acceleration[4] = Real::INFINITY;
        let path =
            PathSoFar { dt: Some(dt), before_previous: Some(&before), acceleration: Some(&acceleration), ..path };
        both(&path, &mut bounds);
        assert_eq!(bounds.missed, None);
        let speed = Bounds { missed: None, ..bounds.clone() };
        for (i, (joint, &p)) in robot.joints().iter().zip(&previous).enumerate() {
            let coast = 2.0 * p - before[i];
            let reach = acceleration[i] * (dt * dt);
            let (lo, hi) = (joint.lower.max(p - joint.velocity * dt), joint.upper.min(p + joint.velocity * dt));
            assert_eq!(speed.lower[i], lo.max(coast - reach), "joint {i}");
            assert_eq!(speed.upper[i], hi.min(coast + reach), "joint {i}");
        }
        // Moving fast towards joint 0's upper limit: no acceleration within the limit stops it
        // in time, and the box says where.
        let mut fast = previous.clone();
        fast[0] = robot.joints()[0].upper - 1e-3;
        let mut before = fast.clone();
        before[0] -= 0.9 * robot.joints()[0].velocity * dt;
        let path = PathSoFar { previous: Some(&fast), before_previous: Some(&before), ..path };
        both(&path, &mut bounds);
        assert_eq!(bounds.missed, Some(0));
        assert_eq!((bounds.lower[0], bounds.upper[0]), (robot.joints()[0].upper, robot.joints()[0].upper));
        // Cold again: nothing missed.
        both(&PathSoFar::start(&robot), &mut bounds);
        assert_eq!(bounds.missed, None);
    }

    #[test]
    fn a_new_limit_is_one_type_and_one_entry_in_the_list() {
        let robot = Robot::pa10();
        let limits: Vec<Arc<dyn Limit>> = vec![Arc::new(JointBox), Arc::new(SpeedBox), Arc::new(AccelerationBox)];
        let before = vec![0.0; 7];
        let previous = vec![0.01; 7];
        let acceleration = vec![2.0; 7];
        let dt = 0.1;
        let path = PathSoFar {
            robot: &robot,
            previous: Some(&previous),
            before_previous: Some(&before),
            dt: Some(dt),
            acceleration: Some(&acceleration),
        };
        assert!(super::Limits::new(limits.clone()).standard);
        assert!(!super::Limits::new(limits[..2].to_vec()).standard);
        let mut bounds = Bounds::joint_limits(&robot);
        intersect_all(&limits, &path, &mut bounds);
        for i in 0..7 {
            // Coasting puts the joint at 0.02; the acceleration allows 0.02 either way, tighter
            // than the speed box (at least 1 rad/s * 0.1 s around 0.01 for every PA-10 joint).
            assert!((bounds.lower[i] - 0.0).abs() < 1e-15 && (bounds.upper[i] - 0.04).abs() < 1e-15, "joint {i}");
        }
        // Without the configuration before the previous one it leaves the box alone.
        let path = PathSoFar { before_previous: None, ..path };
        let mut speed_only = Bounds::joint_limits(&robot);
        intersect_all(&limits[..2], &path, &mut speed_only);
        intersect_all(&limits, &path, &mut bounds);
        assert_eq!(bounds, speed_only);
    }

    #[test]
    fn an_interval_that_misses_the_box_pins_the_joint_at_the_nearest_end() {
        let robot = Robot::pa10();
        let mut bounds = Bounds::joint_limits(&robot);
        let (lower, upper) = (bounds.lower[0], bounds.upper[0]);
        bounds.intersect(0, upper + 1.0, upper + 2.0);
        assert_eq!((bounds.lower[0], bounds.upper[0]), (upper, upper));
        assert_eq!(bounds.missed, Some(0));
        let mut bounds = Bounds::joint_limits(&robot);
        bounds.intersect(0, lower - 2.0, lower - 1.0);
        assert_eq!((bounds.lower[0], bounds.upper[0]), (lower, lower));
        // A NaN end is ignored; an overlapping interval intersects.
        bounds = Bounds::joint_limits(&robot);
        bounds.intersect(1, Real::NAN, 0.5);
        assert_eq!((bounds.lower[1], bounds.upper[1]), (Bounds::joint_limits(&robot).lower[1], 0.5));
    }
}
