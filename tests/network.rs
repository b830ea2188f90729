//! The network's right-hand side: zero exactly at KKT points, its Jacobian (`docs/method.md` §3) against
//! central differences, and the projection that keeps a trajectory in Omega x R+^m.
#![allow(clippy::unwrap_used)]

mod common;

use nalgebra::{DMatrix, DVector, Point3};
use rnnik::network::{Equations, Linearization, Network};
use rnnik::problem::{Bounds, Problem};
use rnnik::{Robot, Solver, SolverSettings, Sphere};

fn problem() -> Problem {
    let obstacles = vec![Sphere::new([0.6, 0.0, 0.5], 0.10).into(), Sphere::new([0.2, -0.3, 0.9], 0.08).into()];
    Problem::new(Robot::pa10(), obstacles, 0.01).unwrap()
}

#[test]
fn rhs_jacobian_matches_central_differences_where_the_active_sets_are_fixed() {
    let problem = problem();
    let bounds = Bounds::joint_limits(problem.robot());
    let (n, m) = (problem.dof(), problem.constraint_count());
    let mut rng = common::Rng::new(21);
    let mut eval = problem.evaluation();
    let mut checked = 0;
    for _ in 0..200 {
        // A small alpha keeps the clip inactive at random configurations.
        let q = rng.configuration(problem.robot());
        let mut data = rnnik::kinematics::KinematicsData::new(problem.robot());
        rnnik::kinematics::forward_kinematics(problem.robot(), &mut data, &q);
        let at_flange = Point3::from(data.tip.translation.vector);
        let network = Network { problem: &problem, bounds: &bounds, goal: at_flange.into(), gain: 2.0, alpha: 0.05 };
        let mut z = DVector::zeros(n + m);
        z.as_mut_slice()[..n].copy_from_slice(&q);
        // With y = 0 and the target at the flange, the x-block of the Jacobian in docs/method.md §3 is exact (no
        // constraint curvature times y, no cost curvature times e); otherwise only the y rows and
        // columns are.
        let exact_x_block = checked % 2 == 0;
        for j in 0..m {
            z[n + j] = if exact_x_block { 0.0 } else { rng.range(0.0, 0.5) };
        }
        let mut dz = DVector::zeros(n + m);
        let mut lin = Linearization::new(n, m);
        problem.evaluate(&mut eval, &q, &at_flange.into(), true);
        network.rhs_from(&eval, &z, &mut dz, Some(&mut lin));
        let mut jac = DMatrix::zeros(n + m, n + m);
        network.jacobian(&eval, &lin, &mut jac);
        let h = 1e-7;
        let mut fd = DMatrix::zeros(n + m, n + m);
        let (mut plus, mut minus) = (DVector::zeros(n + m), DVector::zeros(n + m));
        let mut stable = true;
        for c in 0..n + m {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[c] += h;
            zm[c] -= h;
            let (mut lp, mut lm) = (Linearization::new(n, m), Linearization::new(n, m));
            network.rhs(&mut eval, &zp, &mut plus);
            network.rhs_from(&eval, &zp, &mut plus, Some(&mut lp));
            network.rhs(&mut eval, &zm, &mut minus);
            network.rhs_from(&eval, &zm, &mut minus, Some(&mut lm));
            stable &=
                lp.free == lin.free && lp.engaged == lin.engaged && lm.free == lin.free && lm.engaged == lin.engaged;
            fd.set_column(c, &((&plus - &minus) / (2.0 * h)));
        }
        if !stable {
            continue;
        }
        if exact_x_block {
            let diff = (&fd - &jac).abs().max();
            assert!(diff < 1e-6, "Jacobian off by {diff}");
        }
        let y_rows = (fd.rows(n, m) - jac.rows(n, m)).abs().max();
        assert!(y_rows < 1e-6, "constraint rows off by {y_rows}");
        let y_cols = (fd.columns(n, m) - jac.columns(n, m)).abs().max();
        assert!(y_cols < 1e-6, "multiplier columns off by {y_cols}");
        checked += 1;
    }
    assert!(checked > 150, "only {checked} configurations had fixed active sets");
}

#[test]
fn rhs_vanishes_at_a_solved_equilibrium_and_not_elsewhere() {
    let problem = problem();
    let solver = Solver::new(problem.robot().clone(), problem.obstacles().to_vec(), SolverSettings::default()).unwrap();
    let target = Point3::new(0.6, 0.15, 0.45);
    let q0: Vec<f64> = [10.96, 22.43, 9.04, 87.85, 1.06, 60.47, 0.0].iter().map(|v: &f64| v.to_radians()).collect();
    let solution = solver.solve(target, &q0).unwrap();
    assert!(solution.converged());
    let bounds = Bounds::joint_limits(problem.robot());
    let mut eval = problem.evaluation();
    let (n, m) = (problem.dof(), problem.constraint_count());
    for alpha in [0.1, 1.0, 20.0] {
        let network = Network { problem: &problem, bounds: &bounds, goal: target.into(), gain: 3.0, alpha };
        let mut z = DVector::zeros(n + m);
        z.as_mut_slice()[..n].copy_from_slice(solution.q.as_slice());
        z.as_mut_slice()[n..].copy_from_slice(solution.multipliers.as_slice());
        let mut dz = DVector::zeros(n + m);
        network.rhs(&mut eval, &z, &mut dz);
        assert!(network.residual(&dz) < 1e-11, "alpha {alpha}: residual {}", network.residual(&dz));
        z[2] += 1e-3;
        network.rhs(&mut eval, &z, &mut dz);
        assert!(network.residual(&dz) > 1e-5, "alpha {alpha}: a perturbed point looks like an equilibrium");
    }
}

#[test]
fn projection_keeps_the_state_in_the_box_and_multipliers_non_negative() {
    let problem = problem();
    let bounds = Bounds::joint_limits(problem.robot());
    let network =
        Network { problem: &problem, bounds: &bounds, goal: Point3::new(0.5, 0.0, 0.5).into(), gain: 1.0, alpha: 1.0 };
    let (n, m) = (problem.dof(), problem.constraint_count());
    let mut z = DVector::from_element(n + m, -10.0);
    assert!(network.project(&mut z));
    for i in 0..n {
        assert_eq!(z[i], bounds.lower[i]);
    }
    assert!(z.rows(n, m).iter().all(|&y| y == 0.0));
    assert!(!network.project(&mut z), "a second projection must change nothing");
}
