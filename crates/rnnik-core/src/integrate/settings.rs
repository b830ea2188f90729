//! Integration settings: stop criteria, caps and step-control tolerances.

use crate::Real;
use crate::error::SettingsError;

/// Declares [`IntegratorKind`] from one table: per row the variant, its name and the type that
/// runs it (with `new(dof, constraints)`), in the order of [`IntegratorKind::ALL`].
macro_rules! integrator_kinds {
    ($($(#[$attr:meta])* $variant:ident = $name:literal => $integrator:ty,)+) => {
        /// Which integrator runs the network.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
        pub enum IntegratorKind {
            $($(#[$attr])* #[serde(rename = $name)] $variant,)+
        }

        integrator_kinds!(@any $($variant => $integrator,)+);

        impl IntegratorKind {
            /// Every integrator, in the table's order.
            pub const ALL: [IntegratorKind; [$($name),+].len()] = [$(IntegratorKind::$variant),+];

            /// The names accepted by [`IntegratorKind::from_name`], comma-separated.
            pub const NAMES: &'static str = integrator_kinds!(@join $($name),+);

            /// A fresh integrator of this kind for `dof` joints and `constraints` constraints.
            pub fn build(&self, dof: usize, constraints: usize) -> AnyIntegrator {
                match self {
                    $(IntegratorKind::$variant => AnyIntegrator::$variant(<$integrator>::new(dof, constraints)),)+
                }
            }

            /// The integrator's name.
            pub fn as_str(&self) -> &'static str {
                match self {
                    $(IntegratorKind::$variant => $name,)+
                }
            }
        }
    };
    (@any $($variant:ident => $integrator:ty,)+) => {
        /// An integrator of any kind of the table, by value: [`super::Integrator::integrate`] is
        /// generic (monomorphised for the solver's equations and stop test, their calls inlined),
        /// so the solver holds this rather than a trait object.
        #[derive(Debug)]
        pub enum AnyIntegrator {
            $(#[allow(missing_docs)] $variant($integrator),)+
        }

        impl super::Integrator for AnyIntegrator {
            fn resize(&mut self, dof: usize, constraints: usize) {
                match self {
                    $(AnyIntegrator::$variant(integrator) => integrator.resize(dof, constraints),)+
                }
            }

            fn reset(&mut self) {
                match self {
                    $(AnyIntegrator::$variant(integrator) => integrator.reset(),)+
                }
            }

            fn carried_step(&self) -> Option<Real> {
                match self {
                    $(AnyIntegrator::$variant(integrator) => integrator.carried_step(),)+
                }
            }

            fn carry_step(&mut self, step: Option<Real>) {
                match self {
                    $(AnyIntegrator::$variant(integrator) => integrator.carry_step(step),)+
                }
            }

            fn max_alpha(&self) -> Real {
                match self {
                    $(AnyIntegrator::$variant(integrator) => integrator.max_alpha(),)+
                }
            }

            #[inline]
            fn integrate<E: super::Equations + ?Sized, S: super::StopTest + ?Sized>(
                &mut self,
                equations: &E,
                eval: &mut super::Evaluation,
                z: &mut nalgebra::DVector<Real>,
                dz: &mut nalgebra::DVector<Real>,
                settings: &IntegratorSettings,
                stop: &S,
                stats: &mut super::Statistics,
            ) -> super::StopReason {
                match self {
                    $(AnyIntegrator::$variant(integrator) => {
                        integrator.integrate(equations, eval, z, dz, settings, stop, stats)
                    })+
                }
            }
        }
    };
    (@join $first:literal $(, $rest:literal)*) => { concat!($first $(, ", ", $rest)*) };
}

// The one list of integrators: a new one is a file in this module and a row here.
integrator_kinds! {
    /// Explicit Dormand-Prince 5(4) with error control: the faithful baseline.
    Dopri5 = "dopri5" => super::Dopri5,
    /// Linearly implicit (one-stage Rosenbrock) steps with merit-based step control.
    #[default]
    Rosenbrock = "rosenbrock" => super::Rosenbrock,
}

impl IntegratorKind {
    /// Parses a name of [`IntegratorKind::as_str`] (`"dopri5"`, `"rosenbrock"`).
    ///
    /// # Errors
    /// [`SettingsError::UnknownIntegrator`] naming the known ones.
    pub fn from_name(name: &str) -> Result<Self, SettingsError> {
        Self::ALL
            .iter()
            .copied()
            .find(|kind| kind.as_str() == name)
            .ok_or_else(|| SettingsError::UnknownIntegrator { name: name.to_string(), known: Self::NAMES })
    }
}

/// Stop criteria and step control shared by every integrator.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorSettings {
    /// The integrator.
    pub kind: IntegratorKind,
    /// Stop when the network residual is at most this (m^2 scale: it bounds `|J^T r|`, not the error itself).
    pub tol: Real,
    /// ... and the tool is within this of the target position (m) ...
    pub position_tol: Real,
    /// ... and, for a pose target, within this of the target orientation (rad).
    pub orientation_tol: Real,
    /// Cap on steps, accepted plus rejected.
    pub max_steps: usize,
    /// Cap on right-hand-side evaluations.
    pub max_rhs_evals: usize,
    /// Relative tolerance of the local error estimate (Dormand-Prince). It must sit well below
    /// `tol`: an explicit step held at its stability limit leaves noise of about this size in the
    /// state, which would keep the residual above `tol` (at 1e-6 the residual stalls near 1e-7).
    pub rtol: Real,
    /// Absolute tolerance of the local error estimate (Dormand-Prince); see `rtol`.
    pub atol: Real,
    /// Smallest step size before the run counts as stalled (network time, s).
    pub min_step: Real,
    /// Whether Rosenbrock's Hessian model may add the position task's curvature after repeated
    /// rejections far from the target (see `integrate/rosenbrock.rs`): it is what lets a run
    /// settle where the error cannot vanish, at the price of a full solve per step. A cold
    /// solve's attempts that a restart follows go without it.
    #[serde(default = "curvature_default")]
    pub curvature: bool,
}

fn curvature_default() -> bool {
    true
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        Self {
            kind: IntegratorKind::default(),
            tol: 1e-12,
            position_tol: 1e-9,
            orientation_tol: 1e-9,
            max_steps: 20_000,
            max_rhs_evals: 200_000,
            rtol: 1e-12,
            atol: 1e-13,
            min_step: 1e-14,
            curvature: true,
        }
    }
}

fn positive(field: &'static str, value: Real) -> Result<(), SettingsError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SettingsError::Invalid { field, value, requirement: "must be finite and > 0" })
    }
}

impl IntegratorSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SettingsError> {
        positive("tol", self.tol)?;
        positive("position_tol", self.position_tol)?;
        positive("orientation_tol", self.orientation_tol)?;
        positive("rtol", self.rtol)?;
        positive("atol", self.atol)?;
        positive("min_step", self.min_step)?;
        if self.max_steps == 0 {
            return Err(SettingsError::Invalid { field: "max_steps", value: 0.0, requirement: "must be >= 1" });
        }
        if self.max_rhs_evals == 0 {
            return Err(SettingsError::Invalid { field: "max_rhs_evals", value: 0.0, requirement: "must be >= 1" });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::IntegratorKind;

    #[test]
    fn every_kind_parses_from_its_name_and_serialises_as_it() {
        let names: Vec<&str> = IntegratorKind::ALL.iter().map(|kind| kind.as_str()).collect();
        assert_eq!(IntegratorKind::NAMES, names.join(", "));
        for kind in IntegratorKind::ALL {
            assert_eq!(IntegratorKind::from_name(kind.as_str()).ok(), Some(kind));
            let json = serde_json::to_string(&kind).ok();
            assert_eq!(json, Some(format!("\"{}\"", kind.as_str())));
        }
        assert!(IntegratorKind::from_name("rk4").is_err());
        assert_eq!(IntegratorKind::default(), IntegratorKind::Rosenbrock);
    }
}
