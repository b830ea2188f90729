//! A joint path with times: the retimed samples, and their export as ROS
//! `trajectory_msgs/JointTrajectory` (JSON) and CSV.

use nalgebra::DMatrix;

use super::path::JointSpline;
use super::topp::{Parametrization, TimingLimits, default_grid_points};
use crate::Real;
use crate::error::TimingError;

/// Positions, velocities and accelerations at given times: `N x dof` each (rad, rad/s, rad/s^2,
/// or m, m/s, m/s^2 for prismatic joints), row `k` at `times[k]` (s, from 0).
#[derive(Debug, Clone, PartialEq)]
pub struct TimedTrajectory {
    /// The joints' names, one per column.
    pub joint_names: Vec<String>,
    /// Time of every row (s), non-decreasing from 0.
    pub times: Vec<Real>,
    /// Joint positions, `N x dof`.
    pub positions: DMatrix<Real>,
    /// Joint velocities, `N x dof`.
    pub velocities: DMatrix<Real>,
    /// Joint accelerations, `N x dof`.
    pub accelerations: DMatrix<Real>,
}

/// A retiming: the path, its time-optimal parametrisation and the samples at the waypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct Retimed {
    /// The spline through the waypoints.
    pub path: JointSpline,
    /// Its parametrisation.
    pub parametrization: Parametrization,
    /// The samples at the waypoints (positions are the waypoints' own).
    pub trajectory: TimedTrajectory,
}

/// `joint_1`, ..., `joint_<dof>`: the names of a path whose robot is not known.
pub fn default_joint_names(dof: usize) -> Vec<String> {
    (1..=dof).map(|i| format!("joint_{i}")).collect()
}

impl Retimed {
    /// Retimes the joint path `positions` (`rows x dof`, row-major, rad or m) time-optimally
    /// under `limits` (see [`Parametrization::compute`]) and samples it at the waypoints: the
    /// time at each waypoint's `s`, the velocity `q'(s) sdot` and the acceleration
    /// `q'(s) sddot + q''(s) sdot^2`. The path parameter is the cumulative joint-space chord
    /// length and the grid has `grid_points` points (`None`: [`default_grid_points`]), every
    /// waypoint among them, so each sample is at a grid point, where the limits hold. The
    /// motion starts and ends at rest.
    ///
    /// # Errors
    /// [`JointSpline::new`]'s and [`Parametrization::compute`]'s errors;
    /// [`TimingError::WrongLength`] when `joint_names` has not `dof` names.
    pub fn new(
        positions: &[Real],
        dof: usize,
        joint_names: Vec<String>,
        limits: &TimingLimits,
        grid_points: Option<usize>,
    ) -> Result<Self, TimingError> {
        if joint_names.len() != dof {
            return Err(TimingError::WrongLength { name: "joint_names", got: joint_names.len(), expected: dof });
        }
        limits.check(dof)?;
        let path = JointSpline::new(positions, dof)?;
        let rows = positions.len() / dof;
        let parametrization =
            Parametrization::compute(&path, limits, grid_points.unwrap_or_else(|| default_grid_points(rows)))?;
        let p = &parametrization;
        let mut trajectory = TimedTrajectory {
            joint_names,
            times: Vec::with_capacity(rows),
            positions: DMatrix::from_row_slice(rows, dof, positions),
            velocities: DMatrix::zeros(rows, dof),
            accelerations: DMatrix::zeros(rows, dof),
        };
        let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        for (k, &s) in path.waypoint_s().iter().enumerate() {
            // Every waypoint is a grid point; the nearest one is it, to rounding.
            let i = nearest(&p.grid, s);
            let (x, u) = (p.x[i], p.u[i]);
            path.evaluate(p.grid[i], &mut q, &mut dq, &mut ddq);
            trajectory.times.push(p.times[i]);
            for j in 0..dof {
                trajectory.velocities[(k, j)] = dq[j] * x.sqrt();
                trajectory.accelerations[(k, j)] = dq[j] * u + ddq[j] * x;
            }
        }
        Ok(Self { path, parametrization, trajectory })
    }

    /// Positions, velocities and accelerations at time `t` (s, clamped into the motion), each
    /// `dof` values: the dense motion the parametrisation describes.
    pub fn sample(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        let (s, sd, u) = self.parametrization.state_at(t);
        let n = self.path.dof();
        let (mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n]);
        self.path.evaluate(s, q, &mut dq, &mut ddq);
        for j in 0..n {
            qd[j] = dq[j] * sd;
            qdd[j] = dq[j] * u + ddq[j] * sd * sd;
        }
    }
}

/// Index of the point of the sorted `grid` nearest to `s`.
fn nearest(grid: &[Real], s: Real) -> usize {
    let i = grid.partition_point(|&g| g < s).min(grid.len() - 1);
    if i > 0 && (s - grid[i - 1]).abs() < (grid[i] - s).abs() { i - 1 } else { i }
}

/// `builtin_interfaces/Duration`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `0..1_000_000_000`.
    pub nanosec: u32,
}

impl Duration {
    /// `t` seconds (>= 0), rounded to the nanosecond.
    pub fn from_seconds(t: Real) -> Self {
        let total = (t.max(0.0) * 1e9).round();
        let sec = (total / 1e9).floor();
        let nanosec = (total - sec * 1e9).clamp(0.0, 999_999_999.0);
        Self { sec: sec.min(i32::MAX as Real) as i32, nanosec: nanosec as u32 }
    }
}

/// `std_msgs/Header` (stamp zero, no frame: a joint trajectory's points are relative to its
/// start).
#[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Header {
    /// `builtin_interfaces/Time`, zero.
    pub stamp: Duration,
    /// Empty.
    pub frame_id: String,
}

/// `trajectory_msgs/JointTrajectoryPoint`, plus `time_from_start_sec`, the same time as a float
/// (s).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointTrajectoryPoint {
    /// rad or m, one per joint.
    pub positions: Vec<Real>,
    /// rad/s or m/s.
    pub velocities: Vec<Real>,
    /// rad/s^2 or m/s^2.
    pub accelerations: Vec<Real>,
    /// Empty: no efforts are planned.
    pub effort: Vec<Real>,
    /// Time from the trajectory's start.
    pub time_from_start: Duration,
    /// `time_from_start` in seconds (s), unrounded.
    pub time_from_start_sec: Real,
}

/// The shape of ROS `trajectory_msgs/JointTrajectory` (ROS 2 field names), serialisable with
/// serde (JSON by [`TimedTrajectory::to_json`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointTrajectory {
    /// Zero stamp, empty frame.
    pub header: Header,
    /// One per joint, in the order of every point's values.
    pub joint_names: Vec<String>,
    /// One per sample.
    pub points: Vec<JointTrajectoryPoint>,
}

impl TimedTrajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The duration (s): the last sample's time.
    pub fn duration(&self) -> Real {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The trajectory as a `trajectory_msgs/JointTrajectory`.
    pub fn to_joint_trajectory(&self) -> JointTrajectory {
        let row = |m: &DMatrix<Real>, k: usize| m.row(k).iter().copied().collect::<Vec<Real>>();
        JointTrajectory {
            header: Header::default(),
            joint_names: self.joint_names.clone(),
            points: (0..self.len())
                .map(|k| JointTrajectoryPoint {
                    positions: row(&self.positions, k),
                    velocities: row(&self.velocities, k),
                    accelerations: row(&self.accelerations, k),
                    effort: Vec::new(),
                    time_from_start: Duration::from_seconds(self.times[k]),
                    time_from_start_sec: self.times[k],
                })
                .collect(),
        }
    }

    /// [`TimedTrajectory::to_joint_trajectory`] as JSON text.
    pub fn to_json(&self) -> String {
        // Plain structs of numbers and strings: serialising them cannot fail.
        serde_json::to_string(&self.to_joint_trajectory()).unwrap_or_default()
    }

    /// The trajectory as CSV: a header `time,<name>...,v_<name>...,a_<name>...` (positions,
    /// velocities, accelerations, one column per joint each), then one line per sample, every
    /// number written so that it reads back exactly (Rust's shortest round-trip form).
    ///
    /// # Errors
    /// [`TimingError::BadName`] for a joint name that is empty or holds a comma, a quote or a
    /// line break.
    pub fn to_csv(&self) -> Result<String, TimingError> {
        if let Some(name) = self.joint_names.iter().find(|n| n.is_empty() || n.contains([',', '"', '\n', '\r'])) {
            return Err(TimingError::BadName { name: name.clone() });
        }
        let mut header = vec!["time".to_string()];
        for prefix in ["", "v_", "a_"] {
            header.extend(self.joint_names.iter().map(|n| format!("{prefix}{n}")));
        }
        let mut text = header.join(",");
        text.push('\n');
        for k in 0..self.len() {
            let mut fields = vec![format!("{:?}", self.times[k])];
            for m in [&self.positions, &self.velocities, &self.accelerations] {
                fields.extend(m.row(k).iter().map(|v| format!("{v:?}")));
            }
            text.push_str(&fields.join(","));
            text.push('\n');
        }
        Ok(text)
    }

    /// Reads what [`TimedTrajectory::to_csv`] writes.
    ///
    /// # Errors
    /// [`TimingError::Csv`] naming the line for a header not of that form, a line with the
    /// wrong number of fields or a field that is not a number.
    pub fn from_csv(text: &str) -> Result<Self, TimingError> {
        let mut lines = text.lines();
        let bad = |line: usize, reason: String| TimingError::Csv { line, reason };
        let header: Vec<&str> = lines.next().ok_or_else(|| bad(1, "no header".into()))?.split(',').collect();
        if header.first() != Some(&"time") || (header.len() - 1) % 3 != 0 || header.len() < 4 {
            return Err(bad(1, "the header must be `time`, then 3 columns per joint".into()));
        }
        let dof = (header.len() - 1) / 3;
        let joint_names: Vec<String> = header[1..=dof].iter().map(|s| s.to_string()).collect();
        for (j, name) in joint_names.iter().enumerate() {
            if header[1 + dof + j] != format!("v_{name}") || header[1 + 2 * dof + j] != format!("a_{name}") {
                return Err(bad(1, format!("the columns of joint `{name}` must be `{name}`, `v_{name}`, `a_{name}`")));
            }
        }
        let (mut times, mut values) = (Vec::new(), Vec::new());
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != header.len() {
                return Err(bad(i + 2, format!("{} fields, the header has {}", fields.len(), header.len())));
            }
            let mut numbers = fields.iter().map(|f| f.trim().parse::<Real>());
            let mut next =
                || numbers.next().and_then(Result::ok).ok_or_else(|| bad(i + 2, "a field is not a number".into()));
            times.push(next()?);
            for _ in 0..3 * dof {
                values.push(next()?);
            }
        }
        let rows = times.len();
        let block = |b: usize| DMatrix::from_fn(rows, dof, |k, j| values[k * 3 * dof + b * dof + j]);
        Ok(Self { joint_names, times, positions: block(0), velocities: block(1), accelerations: block(2) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timed() -> TimedTrajectory {
        let q = [0.0, 0.1, 0.3, 0.2, 0.7, 0.5, 1.0, 0.6];
        let limits = TimingLimits { velocity: vec![1.0, 2.0], acceleration: vec![3.0, 4.0] };
        let names = vec!["shoulder".to_string(), "elbow".to_string()];
        Retimed::new(&q, 2, names, &limits, None).unwrap().trajectory
    }

    #[test]
    fn csv_reads_back_exactly() {
        let t = timed();
        let text = t.to_csv().unwrap();
        assert!(text.starts_with("time,shoulder,elbow,v_shoulder,v_elbow,a_shoulder,a_elbow\n"));
        assert_eq!(TimedTrajectory::from_csv(&text).unwrap(), t);
        let mut bad = t.clone();
        bad.joint_names[0] = "a,b".into();
        assert_eq!(bad.to_csv().unwrap_err(), TimingError::BadName { name: "a,b".into() });
        assert!(matches!(TimedTrajectory::from_csv("time,x,v_x\n"), Err(TimingError::Csv { line: 1, .. })));
        assert!(matches!(TimedTrajectory::from_csv("time,x,v_x,a_x\n0,1,2\n"), Err(TimingError::Csv { line: 2, .. })));
    }

    #[test]
    fn json_has_the_joint_trajectory_fields() {
        let t = timed();
        let value: serde_json::Value = serde_json::from_str(&t.to_json()).unwrap();
        assert_eq!(value["joint_names"], serde_json::json!(["shoulder", "elbow"]));
        let points = value["points"].as_array().unwrap();
        assert_eq!(points.len(), 4);
        let last = &points[3];
        for key in ["positions", "velocities", "accelerations", "effort", "time_from_start", "time_from_start_sec"] {
            assert!(last.get(key).is_some(), "{key}");
        }
        let seconds = last["time_from_start_sec"].as_f64().unwrap();
        let (sec, nanosec) =
            (last["time_from_start"]["sec"].as_i64().unwrap(), last["time_from_start"]["nanosec"].as_u64().unwrap());
        assert!((sec as f64 + nanosec as f64 * 1e-9 - seconds).abs() <= 0.5e-9);
        assert_eq!(Duration::from_seconds(1.9999999999), Duration { sec: 2, nanosec: 0 });
        assert_eq!(Duration::from_seconds(0.25), Duration { sec: 0, nanosec: 250_000_000 });
    }
}
