//! Closed-form link-obstacle distances against parry3d-f64, and constraint gradients against
//! central differences.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::Rng;
use nalgebra::{DVector, Point3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule};
use rnnik::collision::{Obstacle, Sphere, closest_point_on_segment, segment_sphere};
use rnnik::problem::Problem;
use rnnik::{Real, Robot};

fn to_glam(p: &Point3<Real>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// Signed surface distance from parry: `contact` with a generous prediction reports the signed
/// gap for separated and penetrating pairs alike (`distance` is 0 for any overlap).
fn parry_clearance(a: &Point3<Real>, b: &Point3<Real>, link_radius: Real, center: &Point3<Real>, radius: Real) -> Real {
    let capsule = Capsule::new(to_glam(a), to_glam(b), link_radius);
    let ball = Ball::new(radius);
    let contact =
        query::contact(&Pose::identity(), &capsule, &Pose::translation(center.x, center.y, center.z), &ball, 1e3)
            .expect("capsule-ball is supported")
            .expect("within the prediction distance");
    let gap = query::distance(&Pose::identity(), &capsule, &Pose::translation(center.x, center.y, center.z), &ball)
        .expect("capsule-ball is supported")
        .distance;
    if contact.dist > 0.0 {
        assert!((gap - contact.dist).abs() < 1e-9, "parry's distance and contact disagree: {gap} vs {}", contact.dist);
    } else {
        assert_eq!(gap, 0.0);
    }
    contact.dist
}

fn random_point(rng: &mut Rng, half: Real) -> Point3<Real> {
    Point3::new(rng.range(-half, half), rng.range(-half, half), rng.range(-half, half))
}

#[test]
fn segment_sphere_matches_parry_on_ten_thousand_pairs() {
    let mut rng = Rng::new(7);
    let (mut penetrating, mut degenerate, mut worst) = (0, 0, 0.0_f64);
    for case in 0..12_000 {
        let a = random_point(&mut rng, 0.6);
        let b = match case % 6 {
            0 => a,                                           // zero-length link
            1 => a + nalgebra::Vector3::new(1e-13, 0.0, 0.0), // nearly zero-length
            _ => random_point(&mut rng, 0.6),
        };
        let link_radius = if case % 3 == 0 { 0.0 } else { rng.range(0.0, 0.08) };
        let radius = rng.range(0.01, 0.3);
        // A third of the spheres sit near the segment so that many pairs overlap.
        let center = if case % 3 == 1 {
            let (_, p) = closest_point_on_segment(&a, &b, &random_point(&mut rng, 0.6));
            p + random_point(&mut rng, 0.1).coords
        } else {
            random_point(&mut rng, 0.8)
        };
        let ours = segment_sphere(&a, &b, link_radius, &center, radius);
        let theirs = parry_clearance(&a, &b, link_radius, &center, radius);
        worst = worst.max((ours.clearance - theirs).abs());
        assert!(
            (ours.clearance - theirs).abs() <= 1e-9,
            "case {case}: closed form {} vs parry {theirs} (a {a:?}, b {b:?}, rl {link_radius}, c {center:?}, r {radius})",
            ours.clearance
        );
        penetrating += usize::from(theirs < 0.0);
        degenerate += usize::from((b - a).norm() < 1e-9);
        assert!((ours.normal.norm() - 1.0).abs() < 1e-12);
        assert!((0.0..=1.0).contains(&ours.t));
    }
    assert!(penetrating > 2_000, "only {penetrating} penetrating pairs were tested");
    assert!(degenerate > 3_000, "only {degenerate} degenerate segments were tested");
    assert!(worst <= 1e-9);
}

#[test]
fn closest_point_is_clipped_to_the_segment() {
    let (a, b) = (Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0));
    assert_eq!(closest_point_on_segment(&a, &b, &Point3::new(-2.0, 1.0, 0.0)), (0.0, a));
    assert_eq!(closest_point_on_segment(&a, &b, &Point3::new(3.0, 1.0, 0.0)), (1.0, b));
    let (t, p) = closest_point_on_segment(&a, &b, &Point3::new(0.25, 2.0, 0.0));
    assert!((t - 0.25).abs() < 1e-15 && (p - Point3::new(0.25, 0.0, 0.0)).norm() < 1e-15);
    // A centre on the segment: clearance is minus both radii, and the direction stays a unit vector.
    let on = segment_sphere(&a, &b, 0.02, &Point3::new(0.5, 0.0, 0.0), 0.1);
    assert!((on.clearance + 0.12).abs() < 1e-15);
    assert!((on.normal.norm() - 1.0).abs() < 1e-15 && on.normal.x.abs() < 1e-15);
}

#[test]
fn constraint_gradients_match_central_differences() {
    let robot = Robot::pa10();
    let obstacles: Vec<Obstacle> = vec![
        Sphere::new([0.6, 0.0, 0.5], 0.10).into(),
        Sphere::new([0.3, 0.2, 0.9], 0.05).into(),
        Sphere::new([-0.2, -0.3, 0.6], 0.15).into(),
    ];
    let problem = Problem::new(robot.clone(), obstacles, 0.01).expect("valid problem");
    let mut eval = problem.evaluation();
    let mut plus = problem.evaluation();
    let mut minus = problem.evaluation();
    let target = Point3::new(0.5, 0.1, 0.6);
    let mut rng = Rng::new(11);
    let h = 1e-6;
    let mut worst: Real = 0.0;
    for _ in 0..1_000 {
        let q = rng.configuration(&robot);
        problem.evaluate(&mut eval, &q, &target.into(), true);
        for i in 0..robot.dof() {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[i] += h;
            qm[i] -= h;
            problem.evaluate(&mut plus, &qp, &target.into(), false);
            problem.evaluate(&mut minus, &qm, &target.into(), false);
            let df = (plus.cost() - minus.cost()) / (2.0 * h);
            worst = worst.max((df - eval.gradient()[i]).abs());
            assert!((df - eval.gradient()[i]).abs() < 1e-7, "cost gradient {i}: {df} vs {}", eval.gradient()[i]);
            for j in 0..problem.constraint_count() {
                // The gradient is exact where the closest point moves smoothly; skip the rare
                // configurations where it jumps between an end and the interior within +-h.
                let dg = (plus.constraints()[j] - minus.constraints()[j]) / (2.0 * h);
                let analytic = eval.constraint_gradients()[(i, j)];
                worst = worst.max((dg - analytic).abs());
                assert!((dg - analytic).abs() < 1e-7, "constraint {j}, joint {i}: {dg} vs {analytic}");
            }
        }
    }
    assert!(worst < 1e-7);
}

#[test]
fn link_radius_moves_the_clearance_by_exactly_that_radius() {
    let obstacles: Vec<Obstacle> = vec![Sphere::new([0.6, 0.0, 0.5], 0.10).into()];
    let bare = Problem::new(Robot::pa10(), obstacles.clone(), 0.01).expect("valid");
    let mut thick_robot = Robot::pa10();
    thick_robot.set_link_radius(0.035).expect("valid radius");
    let thick = Problem::new(thick_robot, obstacles, 0.01).expect("valid");
    let mut kin = rnnik::kinematics::KinematicsData::new(bare.robot());
    let (mut c0, mut c1) = (DVector::zeros(3), DVector::zeros(3));
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let q = rng.configuration(bare.robot());
        bare.clearances(&mut kin, &q, &mut c0);
        thick.clearances(&mut kin, &q, &mut c1);
        for j in 0..3 {
            assert!((c0[j] - c1[j] - 0.035).abs() < 1e-15, "{} vs {}", c0[j], c1[j]);
        }
    }
    let mut one = Robot::pa10();
    one.set_segment_radius("forearm", 0.02).expect("known segment");
    assert_eq!(one.segments().iter().map(|s| s.radius).collect::<Vec<_>>(), vec![0.0, 0.02, 0.0]);
    assert!(matches!(one.set_segment_radius("tail", 0.1), Err(rnnik::ModelError::UnknownSegment { .. })));
    assert!(matches!(one.set_link_radius(-0.1), Err(rnnik::ModelError::InvalidLinkRadius { .. })));
    assert!(matches!(one.set_link_radius(f64::NAN), Err(rnnik::ModelError::InvalidLinkRadius { .. })));
}
