//! The secondary objectives' settings: posture and least motion, each with its weight.
//!
//! An objective chooses among the configurations that meet the waypoint's tasks (a 7-joint arm
//! on a pose or a point has a self-motion to spare); it never trades the tasks' accuracy for
//! itself. How the solver keeps it second is in `tracking::objectives`.

use crate::Real;
use crate::error::SettingsError;
use crate::model::Robot;

/// The secondary objectives, off (every weight 0) by default.
///
/// Weights are in m^2 per rad^2 (m^2 per m^2 for a prismatic joint): an objective's cost is
/// weighed against the task residual's `1/2 |r|^2` (m^2) while the solver chooses among the
/// redundant solutions, and it is the ratio of the weights that sets how far the choice goes
/// towards each objective (see `docs/extending.md`, "Objectives").
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Objectives {
    /// Weight of the posture objective `1/2 w |q - q_ref|^2` (>= 0; 0 is off).
    pub posture_weight: Real,
    /// The posture reference `q_ref` (rad or m, one value per joint, inside the joint limits);
    /// `None` is mid-range of every joint (0 for a joint without two finite limits, clamped
    /// into its one limit).
    pub posture: Option<Vec<Real>>,
    /// Weight of the least-motion objective `1/2 w |q - q_prev|^2` (>= 0; 0 is off), `q_prev`
    /// the configuration the path is at: the previous waypoint's solution when tracking, the
    /// start of a cold solve.
    pub least_motion_weight: Real,
}

impl Objectives {
    /// Whether any objective is on (a weight > 0).
    pub fn any(&self) -> bool {
        self.posture_weight > 0.0 || self.least_motion_weight > 0.0
    }

    /// Checks the weights and, against `robot`, the posture reference; the error names the field.
    ///
    /// # Errors
    /// [`SettingsError::Invalid`] for a negative or non-finite weight,
    /// [`SettingsError::WrongLength`] for a reference of the wrong length,
    /// [`SettingsError::OutsideLimits`] for a reference value that is NaN or outside its joint's limits.
    pub fn validate(&self, robot: &Robot) -> Result<(), SettingsError> {
        self.validate_weights()?;
        self.validate_reference(robot)
    }

    /// Checks the weights alone (what needs no robot).
    ///
    /// # Errors
    /// [`SettingsError::Invalid`] for a negative or non-finite weight.
    pub fn validate_weights(&self) -> Result<(), SettingsError> {
        for (field, value) in
            [("posture_weight", self.posture_weight), ("least_motion_weight", self.least_motion_weight)]
        {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SettingsError::Invalid { field, value, requirement: "must be finite and >= 0" });
            }
        }
        Ok(())
    }

    /// Checks the posture reference against `robot`.
    fn validate_reference(&self, robot: &Robot) -> Result<(), SettingsError> {
        let Some(reference) = &self.posture else { return Ok(()) };
        if reference.len() != robot.dof() {
            return Err(SettingsError::WrongLength { field: "posture", got: reference.len(), expected: robot.dof() });
        }
        for (index, (joint, &value)) in robot.joints().iter().zip(reference).enumerate() {
            // `!(inside)` so that NaN is refused too.
            if !(value >= joint.lower && value <= joint.upper && value.is_finite()) {
                return Err(SettingsError::OutsideLimits {
                    field: "posture",
                    index,
                    joint: joint.name.clone(),
                    value,
                    lower: joint.lower,
                    upper: joint.upper,
                });
            }
        }
        Ok(())
    }

    /// The posture reference for `robot`: the one given, or mid-range of every joint.
    pub fn posture_reference(&self, robot: &Robot) -> Vec<Real> {
        match &self.posture {
            Some(reference) => reference.clone(),
            None => robot.joints().iter().map(|j| mid_range(j.lower, j.upper)).collect(),
        }
    }
}

/// The middle of `[lower, upper]`, or 0 clamped into it when a limit is infinite.
fn mid_range(lower: Real, upper: Real) -> Real {
    if lower.is_finite() && upper.is_finite() { 0.5 * (lower + upper) } else { 0.0_f64.clamp(lower, upper) }
}

#[cfg(test)]
mod tests {
    use super::Objectives;
    use crate::error::SettingsError;
    use crate::model::Robot;

    #[test]
    fn the_reference_defaults_to_mid_range() {
        let robot = Robot::pa10();
        let reference = Objectives::default().posture_reference(&robot);
        for (joint, value) in robot.joints().iter().zip(&reference) {
            assert_eq!(*value, 0.5 * (joint.lower + joint.upper));
        }
        assert_eq!(super::mid_range(Real::NEG_INFINITY, Real::INFINITY), 0.0);
        assert_eq!(super::mid_range(0.5, Real::INFINITY), 0.5);
    }

    use crate::Real;

    #[test]
    fn bad_weights_and_references_name_their_field() {
        let robot = Robot::pa10();
        let field = |objectives: Objectives| match objectives.validate(&robot) {
            Err(SettingsError::Invalid { field, .. } | SettingsError::WrongLength { field, .. }) => field,
            Err(SettingsError::OutsideLimits { field, index, .. }) => {
                assert_eq!(index, 3);
                field
            }
            other => panic!("{other:?}"),
        };
        assert_eq!(field(Objectives { posture_weight: -1.0, ..Default::default() }), "posture_weight");
        assert_eq!(field(Objectives { posture_weight: Real::NAN, ..Default::default() }), "posture_weight");
        assert_eq!(
            field(Objectives { least_motion_weight: Real::INFINITY, ..Default::default() }),
            "least_motion_weight"
        );
        assert_eq!(field(Objectives { posture: Some(vec![0.0; 6]), ..Default::default() }), "posture");
        let mut reference = vec![0.0; 7];
        reference[3] = Real::NAN;
        assert_eq!(field(Objectives { posture: Some(reference.clone()), ..Default::default() }), "posture");
        reference[3] = 10.0;
        assert_eq!(field(Objectives { posture: Some(reference), ..Default::default() }), "posture");
        assert!(
            Objectives { posture_weight: 0.5, posture: Some(vec![0.1; 7]), least_motion_weight: 0.1 }
                .validate(&robot)
                .is_ok()
        );
    }
}
