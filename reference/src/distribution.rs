//! Static tension distribution and wrench feasibility.
//!
//! At rest, eq. (1) reduces to W(x) τ = −g(x). The tensions that hold a pose
//! are the solutions inside the box τ_min ≤ τ ≤ τ_max; among them the
//! *tension distribution* is the one of least Σ τ_i²:
//!
//! ```text
//! min ½ τᵀ τ   s.t.   W τ = w,   τ_min ≤ τ ≤ τ_max                (w = −g at rest)
//! ```
//!
//! The *tension margin* says how far inside the limits the pose can be held:
//!
//! ```text
//! margin = max s   s.t.   W τ = w,   τ_min + s ≤ τ_i ≤ τ_max − s
//! ```
//!
//! A negative margin means no tension vector inside the limits produces w:
//! every solution of W τ = w leaves the box by at least |margin| newtons.

use crate::dynamics::platform_dynamics;
use crate::kinematics::wrench_matrix;
use crate::qp::clarabel::solve_conic;
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// The wrench the cables must produce to hold `pose` at rest: −g(x).
pub fn holding_wrench(robot: &Robot, pose: &DVector<f64>) -> DVector<f64> {
    let n = robot.dof();
    -platform_dynamics(robot, pose, &DVector::zeros(n)).gravity
}

/// Least-Σ τ² tensions inside `[lower, upper]` with W τ = `wrench`, or None when none exists.
pub fn tension_distribution(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> Option<DVector<f64>> {
    let m = w.ncols();
    let mut g = DMatrix::zeros(2 * m, m);
    let mut h = DVector::zeros(2 * m);
    for i in 0..m {
        g[(i, i)] = 1.0;
        h[i] = upper;
        g[(m + i, i)] = -1.0;
        h[m + i] = -lower;
    }
    let sol = solve_conic(
        &DMatrix::identity(m, m),
        &DVector::zeros(m),
        w,
        wrench,
        &g,
        &h,
    )
    .ok()?;
    let tau = sol.x.map(|t| t.clamp(lower, upper));
    // Clarabel may report "almost solved" on a barely infeasible problem: check the balance.
    let residual = (w * &tau - wrench).amax();
    (residual <= 1e-6 * upper.max(1.0)).then_some(tau)
}

/// The tension margin (N) of `wrench`; None when W τ = wrench has no solution at all.
pub fn tension_margin(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> Option<f64> {
    let (n, m) = w.shape();
    // variables [τ; s]
    let mut q = DVector::zeros(m + 1);
    q[m] = -1.0;
    let mut a_eq = DMatrix::zeros(n, m + 1);
    a_eq.view_mut((0, 0), (n, m)).copy_from(w);
    let mut g = DMatrix::zeros(2 * m + 1, m + 1);
    let mut h = DVector::zeros(2 * m + 1);
    for i in 0..m {
        g[(i, i)] = 1.0;
        g[(i, m)] = 1.0;
        h[i] = upper;
        g[(m + i, i)] = -1.0;
        g[(m + i, m)] = 1.0;
        h[m + i] = -lower;
    }
    g[(2 * m, m)] = 1.0;
    h[2 * m] = 0.5 * (upper - lower);
    let sol = solve_conic(&DMatrix::zeros(m + 1, m + 1), &q, &a_eq, wrench, &g, &h).ok()?;
    Some(sol.x[m])
}

/// Tension distribution holding `pose` at rest within the robot's limits.
pub fn holding_tensions(robot: &Robot, pose: &DVector<f64>) -> Option<DVector<f64>> {
    tension_distribution(
        &wrench_matrix(robot, pose),
        &holding_wrench(robot, pose),
        robot.tension_min,
        robot.tension_max,
    )
}

/// Tension margin of holding `pose` at rest within the robot's limits.
pub fn holding_margin(robot: &Robot, pose: &DVector<f64>) -> Option<f64> {
    tension_margin(
        &wrench_matrix(robot, pose),
        &holding_wrench(robot, pose),
        robot.tension_min,
        robot.tension_max,
    )
}

/// The tensions inside `[lower, upper]` whose wrench is nearest to `wrench`
/// (least squares, ties broken towards small tensions): min ½‖Wτ − w‖² + ½ε‖τ‖².
/// Equals [`tension_distribution`]'s answer only approximately; use it when that has none.
pub fn nearest_tensions(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> DVector<f64> {
    let m = w.ncols();
    let epsilon = 1e-9 * (w.transpose() * w).diagonal().amax().max(1e-12);
    let qp = crate::qp::BoxQp {
        hessian: w.transpose() * w + DMatrix::identity(m, m) * epsilon,
        gradient: -(w.transpose() * wrench),
        lower: DVector::from_element(m, lower),
        upper: DVector::from_element(m, upper),
    };
    crate::qp::active_set::solve(&qp, None, 10 * m + 10).x
}

/// The tensions that hold `pose` nearest to the limits' midpoint (least
/// Σ (τ_i − τ_mid)², inside the limits): a common pretension, and not the
/// least-tension distribution an MPC with K_U > 0 moves to. None when the
/// pose cannot be held.
pub fn centred_tensions(robot: &Robot, pose: &DVector<f64>) -> Option<DVector<f64>> {
    let w = wrench_matrix(robot, pose);
    let mid = 0.5 * (robot.tension_min + robot.tension_max);
    let centre = DVector::from_element(robot.cable_count(), mid);
    let wrench = holding_wrench(robot, pose) - &w * &centre;
    let delta = tension_distribution(
        &w,
        &wrench,
        robot.tension_min - mid,
        robot.tension_max - mid,
    )?;
    Some(delta + centre)
}
