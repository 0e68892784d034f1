//! Tension limits set at run time, inside the described ones.
//!
//! A firmware may lower the limits of the QP (eq. 11) while running: a worn
//! cable, a gentle mode, the paper's reduced-limit experiment. The new
//! [τ_min', τ_max'] must lie inside the description's [τ_min, τ_max] (what
//! the generated code and the validation assume) and must still hold the
//! platform where it is: some τ in the box with W τ = −g at the last pose.
//! That is checked as a least-squares problem over the box,
//!
//! ```text
//! min ½ ‖A τ + f‖² + ½ ε ‖τ‖²   s.t.  τ_min' ≤ τ ≤ τ_max',   A = M⁻¹W, f = M⁻¹g  (at rest)
//! ```
//!
//! (ε = 10⁻¹⁰ max diag AᵀA keeps the Hessian positive definite), solved by the
//! active-set method of [`crate::qp::active_set`]; the limits hold the pose
//! when the residual ‖A τ* + f‖∞ is at most [`HOLD_TOLERANCE`] of ‖f‖∞ + ‖A‖∞ τ_max'
//! (a thousandth of the largest acceleration in play: the distinction is between
//! holding and being short by a sizeable fraction of the weight, not rounding).
//! The generated controller solves the same problem with its own QP solver.

use crate::dynamics::model_accelerations;
use crate::qp::{active_set, BoxQp, QpStatus};
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// The residual allowed, as a fraction of ‖f‖∞ + ‖A‖∞ τ_max'.
pub const HOLD_TOLERANCE: f64 = 1e-3;

/// The regularisation ε, relative to the largest diagonal entry of AᵀA.
pub const REGULARISATION: f64 = 1e-10;

// One definition for the reference and the generated modules.
pub use cdpr_types::TensionLimitsError;

/// Checks `[lower, upper]` for `robot` at `pose`, with `in_force` the limits
/// used now; Ok when the controller may use it. A range that contains the
/// limits in force is not tested for holding: widening never makes holding
/// harder, and a firmware must always be able to restore its limits.
pub fn check_tension_limits(
    robot: &Robot,
    pose: &DVector<f64>,
    in_force: (f64, f64),
    lower: f64,
    upper: f64,
) -> Result<(), TensionLimitsError> {
    if !(lower.is_finite() && upper.is_finite()) {
        return Err(TensionLimitsError::NotFinite);
    }
    if !(lower < upper) {
        return Err(TensionLimitsError::Empty);
    }
    if lower < robot.tension_min || upper > robot.tension_max {
        return Err(TensionLimitsError::OutsideDescription);
    }
    if lower <= in_force.0 && upper >= in_force.1 {
        return Ok(());
    }
    let n = robot.dof();
    let Some((a, f)) = model_accelerations(robot, pose, &DVector::zeros(n)) else {
        return Err(TensionLimitsError::CannotHold);
    };
    if holds(&a, &f, lower, upper, robot.mpc.qp_max_iterations) {
        Ok(())
    } else {
        Err(TensionLimitsError::CannotHold)
    }
}

/// The least-squares test of the module docs.
pub fn holds(
    a: &DMatrix<f64>,
    f: &DVector<f64>,
    lower: f64,
    upper: f64,
    max_iterations: usize,
) -> bool {
    let m = a.ncols();
    let normal = a.transpose() * a;
    let epsilon = REGULARISATION * normal.diagonal().amax();
    let qp = BoxQp {
        hessian: normal + DMatrix::identity(m, m) * epsilon,
        gradient: a.transpose() * f,
        lower: DVector::from_element(m, lower),
        upper: DVector::from_element(m, upper),
    };
    let solution = active_set::solve(&qp, None, max_iterations);
    if solution.status != QpStatus::Optimal {
        return false;
    }
    let a_norm = a
        .row_iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let residual = (a * &solution.x + f).amax();
    residual <= HOLD_TOLERANCE * (f.amax() + a_norm * upper)
}
