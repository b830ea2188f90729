//! Path-wide planning: a path greedy tracking cannot follow from its start, planned whole; the
//! plan checked independently of rnnik's own diagnostics.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::Point3;
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::{PlanSettings, Robot, Solver, SolverSettings, Status};

/// A horizontal arc around the base, from 10 to 340 degrees of azimuth: the PA-10's base joint
/// turns +-177 degrees, so the arm facing the start (joint 1 at 10 degrees) runs out of range
/// half-way, while the arm leaning back over its shoulder (joint 1 at azimuth - 180) covers it.
fn arc(n: usize) -> Vec<Point3<f64>> {
    (0..n)
        .map(|k| {
            let phi = (10.0 + 330.0 * k as f64 / (n - 1) as f64).to_radians();
            Point3::new(0.5 * phi.cos(), 0.5 * phi.sin(), 0.6)
        })
        .collect()
}

fn flange(robot: &Robot, q: &[f64]) -> Point3<f64> {
    let mut data = KinematicsData::new(robot);
    forward_kinematics(robot, &mut data, q);
    Point3::from(data.tip.translation.vector)
}

#[test]
fn greedy_tracking_fails_the_arc_and_the_planner_plans_it_whole() {
    let robot = Robot::pa10();
    let targets = arc(120);
    let step = vec![0.1; 7];
    let solver = Solver::new(robot.clone(), Vec::new(), SolverSettings { restarts: 16, ..Default::default() }).unwrap();
    // Greedy: the arm facing waypoint 0, tracked with the same step limit (speeds of 0.1 rad/s
    // at dt = 1 s).
    let start = solver.solve(targets[0], &[0.17, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0]).unwrap();
    assert_eq!(start.status, Status::Converged);
    let stepped =
        robot.clone().with_limits(&rnnik::JointLimits { velocity: Some(step.clone()), ..Default::default() }).unwrap();
    let greedy = Solver::new(stepped, Vec::new(), SolverSettings::default()).unwrap();
    let track = greedy.track(&targets, start.q.as_slice(), Some(1.0)).unwrap();
    let failed = track.statuses().position(|s| s != Status::Converged);
    println!("greedy: first failure at waypoint {failed:?} of {}", targets.len());
    assert!(failed.is_some(), "greedy tracking must fail on this arc");

    let settings = PlanSettings { max_joint_step: Some(step.clone()), ..Default::default() };
    let plan = solver.plan(&targets, None, &settings, None).unwrap();
    println!("{:#?}", plan.report);
    assert!(plan.valid, "{:?}", plan.report.reason);
    // Independent check: forward kinematics of every row, and every step.
    let q = &plan.trajectory.q;
    assert_eq!(q.nrows(), targets.len());
    for k in 0..q.nrows() {
        let row: Vec<f64> = q.row(k).iter().copied().collect();
        let error = (flange(&robot, &row) - targets[k]).norm();
        assert!(error <= 1e-7, "waypoint {k}: {error} m");
        for (j, joint) in robot.joints().iter().enumerate() {
            assert!(row[j] >= joint.lower && row[j] <= joint.upper, "waypoint {k} joint {j}");
        }
        if k > 0 {
            let worst = (0..7).map(|j| (q[(k, j)] - q[(k - 1, j)]).abs()).fold(0.0, f64::max);
            assert!(worst <= 0.1 * (1.0 + 1e-12), "waypoint {k}: step {worst}");
        }
    }
    // Deterministic for a seed.
    let again = solver.plan(&targets, None, &settings, None).unwrap();
    assert_eq!(again.trajectory.q, plan.trajectory.q);
}

#[test]
fn a_branch_that_dies_is_rescued_by_reseeding_where_it_died() {
    let robot = Robot::pa10();
    let targets = arc(120);
    let solver = Solver::new(robot, Vec::new(), SolverSettings::default()).unwrap();
    // One start only: whichever it is, the search must find the whole arc (by re-seeding at the
    // furthest waypoint reached when that start dies).
    for seed in 0..4 {
        let settings = PlanSettings { max_joint_step: Some(vec![0.1; 7]), branches: 1, seed, ..Default::default() };
        let plan = solver.plan(&targets, None, &settings, None).unwrap();
        let report = &plan.report;
        println!(
            "seed {seed}: {} branches, {} recoveries, first died at {:?}",
            report.branches.len(),
            report.recoveries,
            report.branches[0].died_at
        );
        assert!(plan.valid, "seed {seed}: {:?}", report.reason);
        if report.branches[0].died_at.is_some() {
            assert!(report.recoveries >= 1);
            assert!(matches!(report.branches[report.chosen.unwrap()].origin, rnnik::tracking::BranchOrigin::Reseed(_)));
        }
    }
}

#[test]
fn a_start_that_no_path_leaves_from_gets_an_honest_answer() {
    let robot = Robot::pa10();
    let targets = arc(120);
    let solver = Solver::new(robot, Vec::new(), SolverSettings { restarts: 16, ..Default::default() }).unwrap();
    let facing = solver.solve(targets[0], &[0.17, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0]).unwrap();
    let settings = PlanSettings { max_joint_step: Some(vec![0.1; 7]), max_recoveries: 3, ..Default::default() };
    let plan = solver.plan(&targets, Some(facing.q.as_slice()), &settings, None).unwrap();
    assert!(!plan.valid);
    let reason = plan.report.reason.clone().unwrap();
    println!("{reason}");
    assert!(reason.contains("every branch died by waypoint"), "{reason}");
    assert_eq!(plan.report.recoveries, 3);
    // What is returned is the branch that got furthest, its diagnostics saying where it fails.
    assert!(plan.trajectory.q.nrows() >= 100, "{}", plan.trajectory.q.nrows());
}

#[test]
fn bad_plans_are_errors_that_name_the_input() {
    let solver = Solver::new(Robot::pa10(), Vec::new(), SolverSettings::default()).unwrap();
    let targets = arc(10);
    let step = |v: Vec<f64>| PlanSettings { max_joint_step: Some(v), ..Default::default() };
    let message = |r: Result<rnnik::Plan, rnnik::Error>| r.map(|_| ()).unwrap_err().to_string();
    assert!(message(solver.plan(&targets[..1], None, &step(vec![0.1; 7]), None)).contains("at least 2 waypoints"));
    assert!(message(solver.plan(&targets, None, &step(vec![0.0; 7]), None)).contains("max_joint_step"));
    assert!(message(solver.plan(&targets, None, &step(vec![-0.1; 7]), None)).contains("max_joint_step"));
    assert!(message(solver.plan(&targets, None, &step(vec![f64::NAN; 7]), None)).contains("max_joint_step"));
    assert!(message(solver.plan(&targets, None, &step(vec![0.1; 6]), None)).contains("max_joint_step"));
    assert!(message(solver.plan(&targets, None, &PlanSettings::default(), None)).contains("dt"));
    let mut nan = targets.clone();
    nan[3].x = f64::NAN;
    assert!(message(solver.plan(&nan, None, &step(vec![0.1; 7]), None)).contains("targets"));
    assert!(message(solver.plan(&targets, Some(&[9.0; 7]), &step(vec![0.1; 7]), None)).contains("q0"));
}
