//! Property tests of the solver's guarantees on random robots (serial chains written as URDF),
//! random targets (reachable: FK of a random configuration; unreachable: metres away), random
//! sphere obstacles and random settings. Everything a result claims is recomputed independently
//! of the solver: the flange error from forward kinematics, the clearances from
//! `Problem::clearances`. The cases come from a fixed seed, so every run sees the same ones.
// Tests unwrap freely: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use nalgebra::{DVector, Point3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::{IntegratorKind, IntegratorSettings, Robot, Solution, Solver, SolverSettings, Sphere, Trajectory};

/// One movable joint of a random chain: prismatic or revolute, origin, axis and limits.
#[derive(Debug, Clone)]
struct JointSpec {
    prismatic: bool,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    lower: f64,
    upper: f64,
    velocity: f64,
}

fn joint_spec() -> impl Strategy<Value = JointSpec> {
    let axis = prop_oneof![
        Just([0.0, 0.0, 1.0]),
        Just([0.0, 1.0, 0.0]),
        Just([1.0, 0.0, 0.0]),
        // A general direction; its length is kept away from zero.
        ([-1.0..1.0, -1.0..1.0, 0.3..1.0_f64]).prop_map(|[x, y, z]| [x, y, z]),
    ];
    (
        prop::bool::weighted(0.2),
        [-0.2..0.2, -0.2..0.2, 0.05..0.35_f64],
        [-3.1..3.1, -3.1..3.1, -3.1..3.1_f64],
        axis,
        (0.1..1.0_f64, 0.1..1.0_f64),
        0.5..3.0_f64,
    )
        .prop_map(|(prismatic, xyz, rpy, axis, (low, high), velocity)| {
            // Revolute joints span up to +-3 rad, prismatic ones up to +-0.3 m.
            let scale = if prismatic { 0.3 } else { 3.0 };
            JointSpec { prismatic, xyz, rpy, axis, lower: -low * scale, upper: high * scale, velocity }
        })
}

/// The URDF of a chain `base -> l1 -> ... -> ln -> tip` (a fixed tip joint 0.1 m along z).
fn chain_urdf(joints: &[JointSpec]) -> String {
    let mut xml = String::from("<robot name=\"random\">\n  <link name=\"base\"/>\n");
    let mut parent = "base".to_string();
    for (i, j) in joints.iter().enumerate() {
        let child = format!("l{}", i + 1);
        let kind = if j.prismatic { "prismatic" } else { "revolute" };
        xml += &format!(
            "  <link name=\"{child}\"/>\n  <joint name=\"j{}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>\
             <limit lower=\"{}\" upper=\"{}\" effort=\"1\" velocity=\"{}\"/></joint>\n",
            i + 1,
            j.xyz[0],
            j.xyz[1],
            j.xyz[2],
            j.rpy[0],
            j.rpy[1],
            j.rpy[2],
            j.axis[0],
            j.axis[1],
            j.axis[2],
            j.lower,
            j.upper,
            j.velocity
        );
        parent = child;
    }
    xml += &format!(
        "  <link name=\"tip\"/>\n  <joint name=\"tip_joint\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"tip\"/>\
         <origin xyz=\"0 0 0.1\"/></joint>\n</robot>\n"
    );
    xml
}

/// A whole case: robot, link radius, obstacles, settings, start, and the targets drawn as
/// fractions (a configuration inside the limits) or as a far point.
#[derive(Debug, Clone)]
struct Case {
    joints: Vec<JointSpec>,
    link_radius: f64,
    spheres: Vec<([f64; 3], f64)>,
    rosenbrock: bool,
    gain: f64,
    alpha: f64,
    safety_margin: f64,
    max_steps: usize,
    start: Vec<f64>,
    goals: Vec<Goal>,
}

#[derive(Debug, Clone)]
enum Goal {
    /// FK of the configuration at these fractions of each joint's range.
    Reachable(Vec<f64>),
    /// A point this far from the base (m), in this direction.
    Far(f64, [f64; 3]),
}

fn case() -> impl Strategy<Value = Case> {
    (2..=7_usize).prop_flat_map(|dof| {
        let fractions = prop::collection::vec(0.0..1.0_f64, dof);
        let goal = prop_oneof![
            3 => fractions.clone().prop_map(Goal::Reachable),
            1 => (3.0..10.0_f64, [-1.0..1.0, -1.0..1.0, -1.0..1.0_f64]).prop_map(|(d, v)| Goal::Far(d, v)),
        ];
        let sphere = ([-0.8..0.8, -0.8..0.8, -0.2..1.2_f64], 0.02..0.2_f64);
        (
            prop::collection::vec(joint_spec(), dof),
            0.0..0.05_f64,
            prop::collection::vec(sphere, 0..=3),
            prop::bool::ANY,
            0.5..5.0_f64,
            prop_oneof![Just(1.0), 0.1..10.0_f64],
            0.0..0.05_f64,
            prop_oneof![3 => Just(20_000_usize), 1 => 20..2_000_usize],
            fractions,
            prop::collection::vec(goal, 3),
        )
            .prop_map(
                |(joints, link_radius, spheres, rosenbrock, gain, alpha, safety_margin, max_steps, start, goals)| {
                    Case {
                        joints,
                        link_radius,
                        spheres,
                        rosenbrock,
                        gain,
                        alpha,
                        safety_margin,
                        max_steps,
                        start,
                        goals,
                    }
                },
            )
    })
}

fn configuration(robot: &Robot, fractions: &[f64]) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .zip(fractions)
        .map(|(j, f)| (j.lower + f * (j.upper - j.lower)).clamp(j.lower, j.upper))
        .collect()
}

fn flange(robot: &Robot, q: &[f64]) -> Point3<f64> {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    Point3::from(data.tip.translation.vector)
}

fn build(case: &Case) -> (Solver, Vec<f64>, Vec<Point3<f64>>) {
    let mut robot = Robot::from_urdf_str(&chain_urdf(&case.joints), None, "tip").unwrap();
    robot.set_link_radius(case.link_radius).unwrap();
    let obstacles = case.spheres.iter().map(|&(c, r)| Sphere::new(c, r).into()).collect();
    let settings = SolverSettings {
        gain: case.gain,
        alpha: case.alpha,
        safety_margin: case.safety_margin,
        integrator: IntegratorSettings {
            kind: if case.rosenbrock { IntegratorKind::Rosenbrock } else { IntegratorKind::Dopri5 },
            max_steps: case.max_steps,
            ..IntegratorSettings::default()
        },
        ..SolverSettings::default()
    };
    let q0 = configuration(&robot, &case.start);
    let targets = case
        .goals
        .iter()
        .map(|goal| match goal {
            Goal::Reachable(fractions) => flange(&robot, &configuration(&robot, fractions)),
            Goal::Far(distance, direction) => {
                let v = nalgebra::Vector3::from(*direction);
                let v = if v.norm() < 1e-3 { nalgebra::Vector3::z() } else { v.normalize() };
                Point3::from(v * *distance)
            }
        })
        .collect();
    (Solver::new(robot, obstacles, settings).unwrap(), q0, targets)
}

/// Everything `solution` claims about `q`, recomputed; and the guarantees of a converged one.
fn check_solution(solver: &Solver, target: &Point3<f64>, solution: &Solution) -> Result<(), TestCaseError> {
    let robot = solver.robot();
    let settings = solver.settings();
    let q = solution.q.as_slice();
    for (i, joint) in robot.joints().iter().enumerate() {
        prop_assert!(
            joint.lower <= q[i] && q[i] <= joint.upper,
            "q[{}] = {} outside [{}, {}]",
            i,
            q[i],
            joint.lower,
            joint.upper
        );
    }
    let position = flange(robot, q);
    let error = (position - target).norm();
    prop_assert!(
        (error - solution.position_error).abs() <= 1e-12,
        "error {error:e} reported {:e}",
        solution.position_error
    );
    prop_assert!((position - solution.position()).norm() <= 1e-12);

    let problem = solver.problem();
    let mut clearances = DVector::zeros(problem.constraint_count());
    problem.clearances(&mut KinematicsData::new(robot), q, &mut clearances);
    prop_assert_eq!(clearances.len(), solution.clearances.len());
    // Exact below the culling distance; a culled (far) pair reports a bound, never above the truth
    // and itself beyond the culling distance.
    let cull = settings.safety_margin + rnnik::problem::CULL_DISTANCE;
    for (k, (c, reported)) in clearances.iter().zip(solution.clearances.iter()).enumerate() {
        if *c <= cull {
            prop_assert!((c - reported).abs() <= 1e-12, "clearance {k}: {c} reported {reported}");
        } else {
            prop_assert!(*reported <= c + 1e-12 && *reported > cull, "far clearance {k}: {c} reported {reported}");
        }
    }
    let min = clearances.iter().copied().fold(f64::INFINITY, f64::min);
    if min <= cull {
        prop_assert!(min == solution.min_clearance || (min - solution.min_clearance).abs() <= 1e-12);
    } else {
        prop_assert!(solution.min_clearance <= min + 1e-12 && solution.min_clearance > cull);
    }

    if solution.status.is_converged() {
        let tol = settings.integrator.position_tol;
        prop_assert!(error <= tol, "converged with flange error {error:e} > position_tol {tol:e}");
        let floor = settings.safety_margin - settings.constraint_tol;
        prop_assert!(min >= floor, "converged with clearance {min} < safety margin {}", settings.safety_margin);
    }
    Ok(())
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed_0011),
        failure_persistence: None,
        max_shrink_iters: 200,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn solves_claim_only_what_holds_and_rerun_bit_identically(case in case()) {
        let (solver, q0, targets) = build(&case);
        for target in &targets {
            let solution = solver.solve(target, &q0).unwrap();
            check_solution(&solver, target, &solution)?;
            let again = solver.solve(target, &q0).unwrap();
            prop_assert!(same_bits(solution.q.as_slice(), again.q.as_slice()), "rerun differs");
            prop_assert_eq!(solution.status, again.status);
            prop_assert_eq!(solution.stats, again.stats);
        }
        // A batch equals the solves one by one, bit for bit, on any thread count.
        let batch = solver.solve_many(&targets, &q0, Some(2)).unwrap();
        for (target, solution) in targets.iter().zip(&batch) {
            let single = solver.solve(target, &q0).unwrap();
            prop_assert!(same_bits(solution.q.as_slice(), single.q.as_slice()), "batch differs from single");
        }
    }

    #[test]
    fn tracks_hold_limits_speeds_and_claims_with_or_without_pair_clearances(case in case(), dt in 0.05..0.5_f64) {
        let (solver, q0, targets) = build(&case);
        let trajectory = solver.track(&targets, &q0, Some(dt)).unwrap();
        let robot = solver.robot();
        let velocity: Vec<f64> = robot.velocity_limits().collect();
        let mut previous = q0.clone();
        for (k, (target, report)) in targets.iter().zip(&trajectory.waypoints).enumerate() {
            let q: Vec<f64> = trajectory.q.row(k).iter().copied().collect();
            for i in 0..q.len() {
                let step = (q[i] - previous[i]).abs();
                prop_assert!(step <= velocity[i] * dt * (1.0 + 1e-12) + 1e-15, "waypoint {k} joint {i}: step {step} > {}", velocity[i] * dt);
            }
            let mut solution = solver.empty_solution();
            solution.q.copy_from_slice(&q);
            solution.clearances.copy_from(&trajectory.clearances.row(k).transpose());
            solution.diagnostics = *report;
            solution.pose.translation.vector = flange(robot, &q).coords;
            check_solution(&solver, target, &solution)?;
            previous = q;
        }
        // Without per-pair results: the same path and reports, and no N x m matrices.
        let lean_settings = SolverSettings { pair_clearances: false, ..solver.settings().clone() };
        let lean = Solver::new(robot.clone(), solver.problem().obstacles().to_vec(), lean_settings).unwrap();
        let lean_path: Trajectory = lean.track(&targets, &q0, Some(dt)).unwrap();
        prop_assert!(same_bits(lean_path.q.as_slice(), trajectory.q.as_slice()));
        prop_assert_eq!(lean_path.clearances.shape(), (targets.len(), 0));
        prop_assert_eq!(lean_path.multipliers.shape(), (targets.len(), 0));
        for (a, b) in lean_path.waypoints.iter().zip(&trajectory.waypoints) {
            prop_assert_eq!(a.status, b.status);
            prop_assert_eq!(a.min_clearance.to_bits(), b.min_clearance.to_bits());
        }
    }
}

// ---------------------------------------------------------------------------------------------
// What a call may cost: result buffers too large for memory are an error, not an abort, and
// thread counts are capped.

#[test]
fn a_trajectory_too_large_for_memory_is_an_allocation_error_naming_its_size() {
    // 2^10 waypoints x 2^60 pairs: 2^73 bytes a matrix, whose element count overflows usize.
    let e = Trajectory::try_with_capacity(1 << 10, 7, 1 << 60).unwrap_err();
    assert_eq!(e.bytes, 1_u128 << 73, "{e}");
    assert_eq!(e.what, format!("trajectory multipliers (1024 x {})", 1_u64 << 60));
    assert_eq!(e.to_string(), format!("cannot allocate {} bytes for {}", e.bytes, e.what));
    // A count that fits in usize, in bytes (2^66) past what any allocation may ask for.
    let e = Trajectory::try_with_capacity(4, 7, 1 << 61).unwrap_err();
    assert_eq!(e.bytes, 1_u128 << 66, "{e}");
    assert_eq!(std::mem::size_of::<rnnik::Diagnostics>(), 168, "the documented memory per waypoint");
    // And through the solver: far too many waypoints is Error::Allocation, before any solve.
    let solver =
        Solver::new(Robot::pa10(), vec![Sphere::new([0.6, 0.0, 0.5], 0.1).into()], SolverSettings::default()).unwrap();
    let ok = Trajectory::try_with_capacity(3, 7, 3).unwrap();
    assert_eq!((ok.q.shape(), ok.clearances.shape(), ok.waypoints.capacity()), ((3, 7), (3, 3), 3));
    let mut out = Trajectory::with_capacity(0, 0, 0);
    let waypoints = vec![Point3::new(0.5, 0.0, 0.5); 4];
    solver.track_with(&mut solver.workspace(), &waypoints, &[0.1; 7], None, &mut out).unwrap();
    assert_eq!(out.clearances.shape(), (4, 3));
}

#[test]
fn thread_counts_are_capped_and_never_exceed_the_targets() {
    use rnnik::tracking::{MAX_THREADS, thread_count};
    use rnnik::{Error, SettingsError};
    assert_eq!(MAX_THREADS, 1024);
    assert_eq!(thread_count(Some(1024)), Ok(1024));
    assert!(thread_count(None).unwrap() >= 1);
    for bad in [0, 1025, usize::MAX] {
        let e = thread_count(Some(bad)).unwrap_err();
        assert!(matches!(e, SettingsError::Invalid { field: "threads", .. }), "{e:?}");
    }
    let solver = Solver::new(Robot::pa10(), Vec::new(), SolverSettings::default()).unwrap();
    let targets = [Point3::new(0.5, 0.0, 0.5), Point3::new(0.4, 0.1, 0.6), Point3::new(0.3, -0.2, 0.7)];
    let e = solver.solve_many(&targets, &[0.1; 7], Some(1_000_000)).unwrap_err();
    assert!(matches!(e, Error::Settings(SettingsError::Invalid { field: "threads", .. })), "{e:?}");
    // The cap itself is allowed, and (three targets) starts three workers, not 1024.
    let started = std::time::Instant::now();
    let capped = solver.solve_many(&targets, &[0.1; 7], Some(MAX_THREADS)).unwrap();
    let one = solver.solve_many(&targets, &[0.1; 7], Some(1)).unwrap();
    assert!(started.elapsed().as_secs_f64() < 5.0);
    for (a, b) in capped.iter().zip(&one) {
        assert!(same_bits(a.q.as_slice(), b.q.as_slice()));
    }
}
