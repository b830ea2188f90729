//! Runs the scenarios (the paper's circle and rectangle, the circle with the tool held at one
//! orientation, and the workcell) and prints their metrics.
//!
//! `cargo run --release --example paper_scenarios -- --json` prints one JSON object per scenario,
//! one per line; without `--json` a table. `--integrator dopri5|rosenbrock` picks the integrator,
//! `--scenario NAME` (repeatable) the scenarios.

use rnnik_core::nalgebra::DVector;
use rnnik_core::scenarios::{Scenario, paper_scenarios};
use rnnik_core::{IntegratorKind, Solver, SolverSettings, Trajectory};
use serde_json::{Value, json};

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let mid = values.len() / 2;
    if values.len() % 2 == 1 { values[mid] } else { 0.5 * (values[mid - 1] + values[mid]) }
}

/// Largest distance outside the joint limits over the path (rad).
fn max_limit_violation(scenario: &Scenario, trajectory: &Trajectory) -> f64 {
    let joints = scenario.robot.joints();
    let mut worst: f64 = 0.0;
    for row in trajectory.q.row_iter() {
        for (joint, &q) in joints.iter().zip(row.iter()) {
            worst = worst.max(joint.lower - q).max(q - joint.upper);
        }
    }
    worst
}

/// Largest |dq_i| / (v_max_i dt), the step from q0 to the first waypoint included.
fn max_speed_ratio(scenario: &Scenario, trajectory: &Trajectory) -> f64 {
    let joints = scenario.robot.joints();
    let mut previous: Vec<f64> = scenario.q0.clone();
    let mut worst: f64 = 0.0;
    for row in trajectory.q.row_iter() {
        for (i, joint) in joints.iter().enumerate() {
            worst = worst.max((row[i] - previous[i]).abs() / (joint.velocity * scenario.dt));
            previous[i] = row[i];
        }
    }
    worst
}

fn finite(value: f64) -> Value {
    if value.is_finite() { json!(value) } else { Value::Null }
}

fn metrics(scenario: &Scenario, kind: IntegratorKind) -> Result<Value, rnnik_core::Error> {
    let settings = SolverSettings {
        swept_check: true,
        integrator: rnnik_core::IntegratorSettings { kind, ..Default::default() },
        ..scenario.settings()?
    };
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings)?;
    let targets = scenario.targets();
    let trajectory = solver.track(&targets, &scenario.q0, Some(scenario.dt))?;

    // The same path planned without the obstacle, measured against the scene's sphere.
    let free = Solver::new(
        scenario.robot.clone(),
        Vec::new(),
        SolverSettings { self_collision: false, swept_check: false, ..settings },
    )?;
    let unconstrained = free.track(&targets, &scenario.q0, Some(scenario.dt))?;
    let mut kinematics = rnnik_core::kinematics::KinematicsData::new(&scenario.robot);
    let mut clearances = DVector::zeros(solver.problem().constraint_count());
    let mut unconstrained_min = f64::INFINITY;
    for row in unconstrained.q.row_iter() {
        let q: Vec<f64> = row.iter().copied().collect();
        solver.problem().clearances(&mut kinematics, &q, &mut clearances);
        unconstrained_min = unconstrained_min.min(clearances.min());
    }

    // Smallest clearance of the planned path to each kind of shape, measured exactly.
    let mut by_kind = serde_json::Map::new();
    let pairs = solver.problem().pairs();
    for row in trajectory.q.row_iter() {
        let q: Vec<f64> = row.iter().copied().collect();
        solver.problem().clearances(&mut kinematics, &q, &mut clearances);
        for (j, pair) in pairs.iter().enumerate() {
            if let rnnik_core::Pair::LinkObstacle { obstacle, .. } = pair {
                let kind = scenario.obstacles[*obstacle].kind();
                let entry = by_kind.entry(kind).or_insert(json!(f64::INFINITY));
                let value = entry.as_f64().unwrap_or(f64::INFINITY).min(clearances[j]);
                *entry = json!(value);
            }
        }
    }
    let (swept_unclear, swept_min) = trajectory.swept_summary();
    let mut rhs: Vec<f64> = trajectory.waypoints.iter().map(|w| w.stats.rhs_evals as f64).collect();
    let rhs_max = rhs.iter().copied().fold(0.0, f64::max);
    let mut times: Vec<f64> = trajectory.waypoints.iter().map(|w| w.solve_time * 1e6).collect();
    Ok(json!({
        "scenario": scenario.name,
        "waypoints": trajectory.len(),
        "converged": trajectory.converged_count(),
        "max_position_error": finite(trajectory.max_position_error()),
        "max_orientation_error": finite(trajectory.max_orientation_error()),
        "min_clearance": finite(trajectory.min_clearance()),
        "min_clearance_by_kind": Value::Object(by_kind),
        "min_self_clearance": finite(trajectory.min_self_clearance()),
        "swept_unclear": swept_unclear,
        "min_swept_clearance": finite(swept_min),
        "safety_margin": scenario.safety_margin,
        "max_limit_violation": finite(max_limit_violation(scenario, &trajectory)),
        "max_speed_ratio": finite(max_speed_ratio(scenario, &trajectory)),
        "unconstrained_min_clearance": finite(unconstrained_min),
        "unconstrained_max_position_error": finite(unconstrained.max_position_error()),
        "integrator": kind.as_str(),
        "rhs_evals_median": finite(median(&mut rhs)),
        "rhs_evals_max": rhs_max,
        "median_solve_us": finite(median(&mut times)),
    }))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let as_json = args.iter().any(|a| a == "--json");
    let kind = match args.iter().position(|a| a == "--integrator") {
        Some(i) => match args.get(i + 1).map(|name| IntegratorKind::from_name(name)) {
            Some(Ok(kind)) => kind,
            Some(Err(e)) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
            None => {
                eprintln!("error: --integrator needs a name ({})", IntegratorKind::NAMES);
                std::process::exit(2);
            }
        },
        None => IntegratorKind::default(),
    };
    // `--scenario NAME` (repeatable) picks scenarios; without it every one runs.
    let picked: Vec<&str> = args.windows(2).filter(|w| w[0] == "--scenario").map(|w| w[1].as_str()).collect();
    for scenario in paper_scenarios().into_iter().filter(|s| picked.is_empty() || picked.contains(&s.name)) {
        match metrics(&scenario, kind) {
            Ok(row) if as_json => println!("{row}"),
            Ok(row) => {
                println!("{}", scenario.name);
                if let Value::Object(map) = row {
                    for (key, value) in map {
                        println!("  {key:<34} {value}");
                    }
                }
            }
            Err(e) => {
                eprintln!("error in scenario {}: {e}", scenario.name);
                std::process::exit(1);
            }
        }
    }
}
