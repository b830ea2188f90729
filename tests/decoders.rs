//! The decoders of rnnik's format (robots, obstacles, solvers, solutions, trajectories) and the
//! scene JSON reader on hostile input: crafted headers, broken invariants, random bytes and
//! mutated valid encodings. Each either decodes to a valid value or returns an error; none
//! panics or crashes.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use nalgebra::{DMatrix, DVector, Isometry3, IsometryMatrix3, Point3, Translation3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rnnik::collision::Obstacle;
use rnnik::format::{VERSION, from_bytes, to_bytes};
use rnnik::kinematics::{KinematicsData, forward_kinematics};
use rnnik::{
    ConvexHull, Cylinder, Diagnostics, InputError, Robot, Scene, Solution, Solver, SolverSettings, Sphere, Trajectory,
    TriMesh,
};

/// Unsigned LEB128, as postcard writes lengths and `usize` values.
fn varint(mut v: u64, out: &mut Vec<u8>) {
    loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

fn header(kind: &str) -> Vec<u8> {
    let mut out = b"rnnik".to_vec();
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.push(kind.len() as u8);
    out.extend_from_slice(kind.as_bytes());
    out
}

/// A trajectory's bytes with `q` of `rows x cols` over `values` values and no waypoint.
fn crafted_trajectory(rows: u64, cols: u64, values: usize) -> Vec<u8> {
    let mut out = header("trajectory");
    varint(values as u64, &mut out);
    for k in 0..values {
        out.extend_from_slice(&(k as f64).to_le_bytes());
    }
    varint(rows, &mut out);
    varint(cols, &mut out);
    for _ in 0..2 {
        out.extend_from_slice(&[0, 0, 0]); // multipliers, clearances: 0 x 0
    }
    out.push(0); // no waypoint
    out.push(0); // dt: None
    out
}

#[test]
fn a_crafted_matrix_header_is_refused_not_read() {
    // 2^32 x 2^32 wraps to 0 in a 64-bit product: nalgebra's own reader took it over no values,
    // and the first read of q was out of bounds.
    let bytes = crafted_trajectory(1 << 32, 1 << 32, 0);
    let err = Trajectory::from_bytes(&bytes).unwrap_err();
    assert!(matches!(&err, InputError::Format { what: "trajectory", reason } if reason.contains("matrix")), "{err:?}");
    // Other products that wrap: 2^63 x 2, and u64::MAX x u64::MAX (= 1 mod 2^64, over one value).
    assert!(Trajectory::from_bytes(&crafted_trajectory(1 << 63, 2, 0)).is_err());
    assert!(Trajectory::from_bytes(&crafted_trajectory(u64::MAX, u64::MAX, 1)).is_err());
    // The same path through a file.
    let path = std::env::temp_dir().join(format!("rnnik-crafted-{}.traj", std::process::id()));
    std::fs::write(&path, &bytes).unwrap();
    let loaded = Trajectory::load(&path);
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(loaded, Err(InputError::Format { .. })), "{loaded:?}");
    // A well-formed 0 x 0 matrix over no values decodes.
    assert!(Trajectory::from_bytes(&crafted_trajectory(0, 0, 0)).is_ok());
}

fn diagnostics() -> Diagnostics {
    Diagnostics::default()
}

#[test]
fn decoded_trajectories_and_solutions_keep_their_shapes() {
    let mut t = Trajectory::with_capacity(3, 7, 2);
    t.waypoints = vec![diagnostics(); 3];
    assert!(Trajectory::from_bytes(&t.to_bytes()).is_ok());
    let refused = |t: &Trajectory| match Trajectory::from_bytes(&t.to_bytes()) {
        Err(InputError::Format { reason, .. }) => reason,
        other => panic!("{other:?}"),
    };
    let mut rows = t.clone();
    rows.waypoints.pop();
    assert!(refused(&rows).contains("3 rows for 2 waypoints"), "{}", refused(&rows));
    let mut widths = t.clone();
    widths.clearances = DMatrix::zeros(3, 5);
    assert!(refused(&widths).contains("columns"), "{}", refused(&widths));
    let mut dt = t.clone();
    dt.dt = Some(-0.1);
    assert!(refused(&dt).contains("dt"), "{}", refused(&dt));

    let mut s = Solution::new(7, 2);
    assert!(Solution::from_bytes(&s.to_bytes()).is_ok());
    s.clearances = DVector::zeros(3);
    assert!(matches!(Solution::from_bytes(&s.to_bytes()), Err(InputError::Format { what: "solution", .. })));
}

/// `bytes` with every occurrence of `from`'s bits replaced by `to`'s (there must be one).
fn replace_f64(bytes: &[u8], from: f64, to: f64) -> Vec<u8> {
    let (from, to) = (from.to_le_bytes(), to.to_le_bytes());
    let mut out = bytes.to_vec();
    let mut found = 0;
    for i in 0..out.len().saturating_sub(7) {
        if out[i..i + 8] == from {
            out[i..i + 8].copy_from_slice(&to);
            found += 1;
        }
    }
    assert!(found > 0, "the value is in the encoding");
    out
}

#[test]
fn decoded_values_are_validated_as_constructed_ones() {
    let mut robot = Robot::pa10();
    robot.set_segment_radius("forearm", 0.0437).unwrap();
    let bytes = robot.to_bytes();
    for bad in [f64::NAN, -0.01, f64::INFINITY] {
        let err = Robot::from_bytes(&replace_f64(&bytes, 0.0437, bad)).unwrap_err();
        assert!(matches!(&err, InputError::Format { what: "robot", reason } if reason.contains("radius")), "{err:?}");
    }
    // A base beyond the coordinate bound, written by hand into the bytes.
    let placed = Robot::pa10()
        .with_base(IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, 0.5125), Default::default()))
        .unwrap();
    let err = Robot::from_bytes(&replace_f64(&placed.to_bytes(), 0.5125, 1e12)).unwrap_err();
    assert!(matches!(&err, InputError::Format { reason, .. } if reason.contains("translation")), "{err:?}");
    // A joint axis of length 2 (serde takes a unit vector as stored).
    let axis = Robot::pa10().to_bytes();
    let bent = replace_f64(&axis, 1.0, 2.0);
    assert!(Robot::from_bytes(&bent).is_err());

    let sphere: Obstacle = Sphere::new([0.1, 0.2, 0.3], 0.0625).into();
    let bytes = to_bytes("obstacle", &sphere);
    for bad in [f64::NAN, -1.0, 1e300] {
        let err = from_bytes::<Obstacle>("obstacle", &replace_f64(&bytes, 0.0625, bad)).unwrap_err();
        assert!(
            matches!(&err, InputError::Format { what: "obstacle", reason } if reason.contains("radius")),
            "{err:?}"
        );
    }

    let settings = SolverSettings { safety_margin: 0.0173, ..Default::default() };
    let solver = Solver::new(Robot::pa10(), vec![sphere], settings).unwrap();
    let bytes = solver.to_bytes();
    for bad in [f64::NAN, -0.5] {
        let err = Solver::from_bytes(&replace_f64(&bytes, 0.0173, bad)).unwrap_err();
        assert!(err.to_string().contains("safety_margin"), "{err}");
    }
}

/// The encodings the fuzzers start from, one list per kind.
struct Seeds {
    robots: Vec<Vec<u8>>,
    obstacles: Vec<Vec<u8>>,
    solvers: Vec<Vec<u8>>,
    solutions: Vec<Vec<u8>>,
    trajectories: Vec<Vec<u8>>,
}

fn seeds() -> &'static Seeds {
    static SEEDS: std::sync::OnceLock<Seeds> = std::sync::OnceLock::new();
    SEEDS.get_or_init(|| {
        let scenario = rnnik::scenarios::workcell();
        let tool = IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, 0.1), Default::default());
        let robots = [Robot::pa10(), scenario.robot.clone(), scenario.robot.clone().with_tool(tool).unwrap()];
        let cube: Vec<Point3<f64>> = (0..8)
            .map(|k| Point3::new((k & 1) as f64 * 0.1, (k >> 1 & 1) as f64 * 0.1, (k >> 2 & 1) as f64 * 0.1))
            .collect();
        let tetrahedron = TriMesh::new(
            vec![[0.0, 0.0, 0.0].into(), [0.1, 0.0, 0.0].into(), [0.0, 0.1, 0.0].into(), [0.0, 0.0, 0.1].into()],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            Isometry3::translation(0.5, 0.0, 0.5),
            true,
        );
        let mut obstacles = scenario.obstacles.clone();
        obstacles.push(Cylinder::new(0.05, 0.2, Isometry3::translation(-0.5, 0.3, 0.4)).into());
        obstacles.push(ConvexHull::new(cube, Isometry3::translation(-0.4, -0.4, 0.2)).into());
        obstacles.push(Obstacle::from(tetrahedron).with_name("tetra"));
        let settings = SolverSettings { swept_check: true, ..scenario.settings().unwrap() };
        let solver = Solver::with_ignored_pairs(
            scenario.robot.clone(),
            scenario.obstacles.clone(),
            settings,
            vec![("upper_arm".into(), "base".into())],
        )
        .unwrap();
        let plain = Solver::new(Robot::pa10(), obstacles[..2].to_vec(), SolverSettings::default()).unwrap();
        let targets = scenario.targets();
        let solution = solver.solve(targets[0], &scenario.q0).unwrap();
        let trajectory = solver.track(&targets[..4], &scenario.q0, Some(scenario.dt)).unwrap();
        let empty = Trajectory::with_capacity(0, 7, 0);
        Seeds {
            robots: robots.iter().map(Robot::to_bytes).collect(),
            obstacles: obstacles.iter().map(|o| to_bytes("obstacle", o)).collect(),
            solvers: vec![solver.to_bytes(), plain.to_bytes()],
            solutions: vec![solution.to_bytes(), Solution::new(7, 0).to_bytes()],
            trajectories: vec![trajectory.to_bytes(), empty.to_bytes()],
        }
    })
}

/// One edit of a byte string: overwrite, flip bits, insert, delete, or cut at a position.
#[derive(Debug, Clone)]
enum Edit {
    Set(usize, u8),
    Xor(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Set(i, b)),
        4 => (any::<usize>(), 1..=255u8).prop_map(|(i, b)| Edit::Xor(i, b)),
        2 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..9)).prop_map(|(i, b)| Edit::Insert(i, b)),
        2 => (any::<usize>(), 1..9usize).prop_map(|(i, n)| Edit::Delete(i, n)),
        1 => any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for e in edits {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % len };
        match e {
            Edit::Set(i, b) if !out.is_empty() => {
                let i = at(*i, out.len());
                out[i] = *b;
            }
            Edit::Xor(i, b) if !out.is_empty() => {
                let i = at(*i, out.len());
                out[i] ^= *b;
            }
            Edit::Insert(i, b) => {
                let i = at(*i, out.len() + 1);
                out.splice(i..i, b.iter().copied());
            }
            Edit::Delete(i, n) if !out.is_empty() => {
                let i = at(*i, out.len());
                out.drain(i..(i + n).min(out.len()));
            }
            Edit::Truncate(i) => out.truncate(at(*i, out.len() + 1)),
            _ => {}
        }
    }
    out
}

/// Random bytes, or random bytes behind a valid header of `kind` (past the header check).
fn random_input(kind: &'static str) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 0..64),
        prop::collection::vec(any::<u8>(), 0..512).prop_map(move |body| [header(kind), body].concat()),
    ]
}

/// Decodes `bytes` as every kind and checks what decodes: the value is valid, reads in full,
/// and encodes to bytes that decode to the same bytes again.
fn check_every_decoder(bytes: &[u8]) -> Result<(), TestCaseError> {
    if let Ok(robot) = Robot::from_bytes(bytes) {
        prop_assert!(robot.dof() > 0);
        for s in robot.segments().iter().chain(robot.base_column()) {
            prop_assert!(s.radius.is_finite() && s.radius >= 0.0, "radius {}", s.radius);
        }
        for j in robot.joints() {
            prop_assert!(j.lower <= j.upper && j.velocity > 0.0, "{j:?}");
        }
        let q: Vec<f64> = robot.joints().iter().map(|j| 0.0f64.clamp(j.lower, j.upper)).collect();
        robot.check_configuration("q", &q).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let mut data = KinematicsData::new(&robot);
        forward_kinematics(&robot, &mut data, &q);
        let again = robot.to_bytes();
        prop_assert_eq!(Robot::from_bytes(&again).map(|r| r.to_bytes()).ok(), Some(again));
    }
    if let Ok(obstacle) = from_bytes::<Obstacle>("obstacle", bytes) {
        prop_assert!(obstacle.validate(0).is_ok());
        let again = to_bytes("obstacle", &obstacle);
        prop_assert!(from_bytes::<Obstacle>("obstacle", &again).is_ok());
    }
    if let Ok(solver) = Solver::from_bytes(bytes) {
        prop_assert!(solver.settings().validate().is_ok());
        for (i, o) in solver.problem().obstacles().iter().enumerate() {
            prop_assert!(o.validate(i).is_ok());
        }
        let robot = solver.robot();
        let q: Vec<f64> = robot.joints().iter().map(|j| 0.0f64.clamp(j.lower, j.upper)).collect();
        let mut data = KinematicsData::new(robot);
        let mut out = DVector::zeros(solver.problem().constraint_count());
        solver.problem().clearances(&mut data, &q, &mut out);
        let again = solver.to_bytes();
        prop_assert_eq!(Solver::from_bytes(&again).map(|s| s.to_bytes()).ok(), Some(again));
    }
    if let Ok(solution) = Solution::from_bytes(bytes) {
        prop_assert_eq!(solution.multipliers.len(), solution.clearances.len());
        let read: f64 = solution.q.iter().chain(solution.multipliers.iter()).chain(solution.clearances.iter()).sum();
        let _ = read;
        let again = solution.to_bytes();
        prop_assert_eq!(Solution::from_bytes(&again).map(|s| s.to_bytes()).ok(), Some(again));
    }
    if let Ok(trajectory) = Trajectory::from_bytes(bytes) {
        prop_assert!(trajectory.check().is_ok());
        let n = trajectory.len();
        prop_assert!(trajectory.q.nrows() == n && trajectory.clearances.nrows() == n);
        // Read every value (a matrix that lied about its size would fault here).
        let read: f64 =
            trajectory.q.iter().chain(trajectory.multipliers.iter()).chain(trajectory.clearances.iter()).sum();
        let _ = read;
        let again = trajectory.to_bytes();
        prop_assert_eq!(Trajectory::from_bytes(&again).map(|t| t.to_bytes()).ok(), Some(again));
    }
    Ok(())
}

fn config(cases: u32) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(0xdec0_de55), failure_persistence: None, ..Config::default() }
}

#[test]
fn seeds_decode() {
    let s = seeds();
    for bytes in s.robots.iter().chain(&s.obstacles).chain(&s.solvers).chain(&s.solutions).chain(&s.trajectories) {
        check_every_decoder(bytes).unwrap();
    }
    assert!(s.robots.iter().all(|b| Robot::from_bytes(b).is_ok()));
    assert!(s.obstacles.iter().all(|b| from_bytes::<Obstacle>("obstacle", b).is_ok()));
    assert!(s.solvers.iter().all(|b| Solver::from_bytes(b).is_ok()));
    assert!(s.solutions.iter().all(|b| Solution::from_bytes(b).is_ok()));
    assert!(s.trajectories.iter().all(|b| Trajectory::from_bytes(b).is_ok()));
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn random_bytes_never_crash_a_decoder(
        bytes in prop::sample::select(vec!["robot", "obstacle", "solver", "solution", "trajectory"])
            .prop_flat_map(random_input),
    ) {
        check_every_decoder(&bytes)?;
    }

    #[test]
    fn mutated_robots_decode_valid_or_fail(which in 0..3usize, edits in prop::collection::vec(edit(), 1..8)) {
        check_every_decoder(&apply(&seeds().robots[which], &edits))?;
    }

    #[test]
    fn mutated_obstacles_decode_valid_or_fail(which in 0..7usize, edits in prop::collection::vec(edit(), 1..8)) {
        check_every_decoder(&apply(&seeds().obstacles[which], &edits))?;
    }

    #[test]
    fn mutated_solvers_decode_valid_or_fail(which in 0..2usize, edits in prop::collection::vec(edit(), 1..8)) {
        check_every_decoder(&apply(&seeds().solvers[which], &edits))?;
    }

    #[test]
    fn mutated_solutions_decode_valid_or_fail(which in 0..2usize, edits in prop::collection::vec(edit(), 1..8)) {
        check_every_decoder(&apply(&seeds().solutions[which], &edits))?;
    }

    #[test]
    fn mutated_trajectories_decode_valid_or_fail(which in 0..2usize, edits in prop::collection::vec(edit(), 1..8)) {
        check_every_decoder(&apply(&seeds().trajectories[which], &edits))?;
    }
}

/// A valid scene document: the workcell and one shape of every other kind.
fn scene_text() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let s = seeds();
        let obstacles: Vec<Obstacle> = s.obstacles.iter().map(|b| from_bytes("obstacle", b).unwrap()).collect();
        Scene::new(obstacles).unwrap().to_json()
    })
}

/// One edit of a JSON text, in characters: replace, insert or delete, with characters that
/// JSON gives meaning to as well as any other.
fn text_edit() -> impl Strategy<Value = (usize, u8, String)> {
    let piece = prop_oneof![
        prop::sample::select(vec![
            "{",
            "}",
            "[",
            "]",
            ",",
            ":",
            "\"",
            "-",
            "0",
            "1e400",
            "-1e9",
            "NaN",
            "null",
            "true",
            "\"type\"",
            "\"x\"",
            "\"file\"",
            "\"faces\"",
            "[0, 1, 99]",
            "1e308",
            "\\u0000",
            " ",
        ])
        .prop_map(str::to_string),
        any::<char>().prop_map(|c| c.to_string()),
    ];
    (any::<usize>(), 0..3u8, piece)
}

fn apply_text(text: &str, edits: &[(usize, u8, String)]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for (at, op, piece) in edits {
        let i = at % (chars.len() + 1);
        match op {
            0 => {
                let end = (i + 1).min(chars.len());
                chars.splice(i..end, piece.chars());
            }
            1 => {
                chars.splice(i..i, piece.chars());
            }
            _ => {
                let end = (i + piece.chars().count()).min(chars.len());
                chars.drain(i..end);
            }
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn mutated_scene_json_reads_valid_or_fails(edits in prop::collection::vec(text_edit(), 1..6)) {
        let text = apply_text(scene_text(), &edits);
        // Relative mesh files would resolve against this directory: there is none to find.
        let base = Path::new("/nonexistent-rnnik-scene-dir");
        if let Ok(scene) = Scene::from_json(&text, base) {
            for (i, o) in scene.obstacles.iter().enumerate() {
                prop_assert!(o.validate(i).is_ok());
            }
            let again = scene.to_json();
            prop_assert!(Scene::from_json(&again, base).is_ok());
        }
    }
}
