//! Cancellation: a long track, a long batch and an endless DOPRI5 solve stop soon after their
//! token is cancelled from another thread, with `Error::Cancelled` and no result.
#![allow(clippy::unwrap_used)]

use std::time::{Duration, Instant};

use rnnik::scenarios::paper_circle;
use rnnik::{CancelToken, Error, IntegratorKind, IntegratorSettings, Solver, SolverSettings, Target};

/// Runs `work` with a token cancelled after `after`, once the work has done something (so a
/// loaded machine that starts it late still cancels it partway; at most 10 s more); returns its
/// outcome and how long it ran on past the cancellation.
fn cancelled_after<T: Send>(after: Duration, work: impl FnOnce(&CancelToken) -> T + Send) -> (T, Duration) {
    let token = CancelToken::new();
    std::thread::scope(|scope| {
        let watcher = token.clone();
        let canceller = scope.spawn(move || {
            std::thread::sleep(after);
            for _ in 0..10_000 {
                if watcher.done() > 0 {
                    break;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            watcher.cancel();
            Instant::now()
        });
        let outcome = work(&token);
        let finished = Instant::now();
        let cancelled_at = canceller.join().unwrap();
        (outcome, finished.saturating_duration_since(cancelled_at))
    })
}

#[test]
fn a_long_track_stops_within_milliseconds() {
    let scenario = paper_circle();
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), SolverSettings::default()).unwrap();
    // 400,000 waypoints: about a second of work, cancelled after 50 ms.
    let waypoints: Vec<_> = scenario.positions.iter().cycle().take(400_000).copied().collect();
    // Sized beforehand: allocating 100 MB of results is not what is timed.
    let mut out = rnnik::Trajectory::with_capacity(waypoints.len(), 7, solver.problem().constraint_count());
    out.waypoints.reserve(waypoints.len());
    let mut workspace = solver.workspace();
    let (outcome, delay) = cancelled_after(Duration::from_millis(50), |token| {
        workspace.set_cancel(Some(token.clone()));
        let result = solver.track_with(&mut workspace, &waypoints, &scenario.q0, Some(scenario.dt), &mut out);
        (result, token.done())
    });
    let (result, done) = outcome;
    assert_eq!(result, Err(Error::Cancelled));
    assert!(done > 0 && done < waypoints.len(), "{done} waypoints done");
    assert!(delay < Duration::from_secs(1), "stopped {delay:?} after the cancellation");
}

#[test]
fn a_long_batch_stops_within_milliseconds() {
    let scenario = paper_circle();
    let solver = Solver::new(scenario.robot.clone(), vec![], SolverSettings::default()).unwrap();
    let targets: Vec<Target> = scenario.positions.iter().cycle().take(400_000).map(|p| Target::Position(*p)).collect();
    let (outcome, delay) = cancelled_after(Duration::from_millis(50), |token| {
        (solver.solve_many_with(&targets, &scenario.q0, Some(2), Some(token)).map(|v| v.len()), token.done())
    });
    let (result, done) = outcome;
    assert_eq!(result, Err(Error::Cancelled));
    assert!(done > 0 && done < targets.len(), "{done} targets done");
    assert!(delay < Duration::from_secs(1), "stopped {delay:?} after the cancellation");
}

#[test]
fn a_batch_cancelled_before_it_starts_solves_nothing() {
    let scenario = paper_circle();
    let solver = Solver::new(scenario.robot.clone(), vec![], SolverSettings::default()).unwrap();
    let targets: Vec<Target> = scenario.positions.iter().cycle().take(5_000).map(|p| Target::Position(*p)).collect();
    for threads in [1, 2] {
        let token = CancelToken::new();
        token.cancel();
        let result = solver.solve_many_with(&targets, &scenario.q0, Some(threads), Some(&token));
        assert_eq!(result.map(|v| v.len()), Err(Error::Cancelled), "threads {threads}");
        assert_eq!(token.done(), 0, "threads {threads}");
    }
}

#[test]
fn an_endless_dopri5_solve_stops_too() {
    let scenario = paper_circle();
    // A residual tolerance no run can reach and caps far away: without cancellation this runs for
    // hours.
    let settings = SolverSettings {
        integrator: IntegratorSettings {
            kind: IntegratorKind::Dopri5,
            tol: 1e-300,
            max_steps: usize::MAX,
            max_rhs_evals: usize::MAX,
            ..Default::default()
        },
        ..Default::default()
    };
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings).unwrap();
    let (outcome, delay) = cancelled_after(Duration::from_millis(100), |token| {
        let mut workspace = solver.workspace();
        workspace.set_cancel(Some(token.clone()));
        let mut solution = solver.empty_solution();
        solver.solve_with(&mut workspace, scenario.positions[70], &scenario.q0, &mut solution)
    });
    assert_eq!(outcome, Err(Error::Cancelled));
    assert!(delay < Duration::from_secs(1), "stopped {delay:?} after the cancellation");
    // An uncancelled token changes nothing: the same result as without one.
    let plain = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), SolverSettings::default()).unwrap();
    let mut workspace = plain.workspace();
    workspace.set_cancel(Some(CancelToken::new()));
    let mut with_token = plain.empty_solution();
    plain.solve_with(&mut workspace, scenario.positions[70], &scenario.q0, &mut with_token).unwrap();
    let mut without = plain.solve(scenario.positions[70], &scenario.q0).unwrap();
    without.diagnostics.solve_time = with_token.solve_time;
    // NaN (the swept bound without the check) is not equal to itself: compare the printed forms.
    assert_eq!(format!("{with_token:?}"), format!("{without:?}"));
}
