//! No heap allocation per waypoint: `solve_with` and `track_with` run on a reused workspace
//! without touching the allocator (counted by a wrapping global allocator).
#![allow(unsafe_code, clippy::unwrap_used)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rnnik::nalgebra::Point3;
use rnnik::scenarios::{paper_circle, paper_rectangle};
use rnnik::{IntegratorKind, IntegratorSettings, Solver, SolverSettings, Sphere, Trajectory};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

// SAFETY: forwards every call to the system allocator unchanged; only counts them.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn counting_allocator_sees_allocations() {
    // The counter itself works, so a zero below means something.
    let n = allocations_during(|| {
        let v: Vec<u64> = std::hint::black_box(vec![1, 2, 3]);
        drop(v);
    });
    assert_eq!(n, 1);
}

#[test]
fn solve_and_track_do_not_allocate_on_a_reused_workspace() {
    for kind in [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5] {
        for scenario in [paper_circle(), paper_rectangle()] {
            let mut obstacles = scenario.obstacles.clone();
            obstacles.push(Sphere::new([-0.4, 0.3, 0.7], 0.05).into());
            let settings =
                SolverSettings { integrator: IntegratorSettings { kind, ..Default::default() }, ..Default::default() };
            let solver = Solver::new(scenario.robot.clone(), obstacles, settings).unwrap();
            let mut workspace = solver.workspace();
            let mut solution = solver.empty_solution();
            let mut trajectory =
                Trajectory::with_capacity(scenario.positions.len(), 7, solver.problem().constraint_count());
            // Size everything once.
            solver.solve_with(&mut workspace, scenario.positions[0], &scenario.q0, &mut solution).unwrap();
            solver
                .track_with(&mut workspace, &scenario.positions, &scenario.q0, Some(scenario.dt), &mut trajectory)
                .unwrap();

            let solves = allocations_during(|| {
                for target in scenario.positions.iter().step_by(10) {
                    solver.solve_with(&mut workspace, target, &scenario.q0, &mut solution).unwrap();
                }
                solver.solve_with(&mut workspace, Point3::new(3.0, 0.0, 0.0), &scenario.q0, &mut solution).unwrap();
            });
            assert_eq!(solves, 0, "{kind:?}/{}: solve_with allocated {solves} times", scenario.name);
            let tracks = allocations_during(|| {
                solver
                    .track_with(&mut workspace, &scenario.positions, &scenario.q0, Some(scenario.dt), &mut trajectory)
                    .unwrap();
            });
            assert_eq!(tracks, 0, "{kind:?}/{}: track_with allocated {tracks} times for 100 waypoints", scenario.name);
            assert!(trajectory.all_converged());
        }
    }
}

#[test]
fn pose_tracking_and_restarted_solves_do_not_allocate() {
    let scenario = rnnik::scenarios::paper_circle_pose();
    // The first 20 poses: DOPRI5 ends them at its step cap (its residual floor on pose paths),
    // which exercises the capped path too.
    let targets = scenario.targets()[..20].to_vec();
    for kind in [IntegratorKind::Rosenbrock, IntegratorKind::Dopri5] {
        let settings = SolverSettings {
            restarts: 4,
            integrator: IntegratorSettings { kind, ..Default::default() },
            ..Default::default()
        };
        let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings).unwrap();
        let mut workspace = solver.workspace();
        let mut solution = solver.empty_solution();
        let mut trajectory = Trajectory::with_capacity(targets.len(), 7, solver.problem().constraint_count());
        solver.track_with(&mut workspace, &targets, &scenario.q0, Some(scenario.dt), &mut trajectory).unwrap();
        // An unreachable pose uses every restart.
        let far = rnnik::Target::Pose(rnnik::nalgebra::Isometry3::translation(3.0, 0.0, 0.0));
        solver.solve_with(&mut workspace, far, &scenario.q0, &mut solution).unwrap();
        let tracks = allocations_during(|| {
            solver.track_with(&mut workspace, &targets, &scenario.q0, Some(scenario.dt), &mut trajectory).unwrap();
        });
        assert_eq!(tracks, 0, "{kind:?}: pose track_with allocated {tracks} times");
        assert!(kind == IntegratorKind::Dopri5 || trajectory.all_converged());
        let solves = allocations_during(|| {
            solver.solve_with(&mut workspace, far, &scenario.q0, &mut solution).unwrap();
            solver.solve_with(&mut workspace, targets[10], &scenario.q0, &mut solution).unwrap();
        });
        assert_eq!(solves, 0, "{kind:?}: restarted solve_with allocated {solves} times");
    }
}

#[test]
fn the_swept_check_does_not_allocate_per_waypoint() {
    let scenario = rnnik::scenarios::workcell();
    let settings = SolverSettings { swept_check: true, ..scenario.settings().unwrap() };
    let solver = Solver::new(scenario.robot.clone(), scenario.obstacles.clone(), settings).unwrap();
    let targets = scenario.targets();
    let mut workspace = solver.workspace();
    let mut trajectory = Trajectory::with_capacity(targets.len(), 7, solver.problem().constraint_count());
    solver.track_with(&mut workspace, &targets, &scenario.q0, Some(scenario.dt), &mut trajectory).unwrap();
    let tracks = allocations_during(|| {
        solver.track_with(&mut workspace, &targets, &scenario.q0, Some(scenario.dt), &mut trajectory).unwrap();
    });
    assert_eq!(tracks, 0, "a certified workcell track allocated {tracks} times");
    assert_eq!(trajectory.swept_summary().0, 0);
}
