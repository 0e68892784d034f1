//! The discrete model, eq. (3): y(t+Δt) = A y(t) + B τ(t) + v(t).
//!
//! The paper leaves the discretisation to its reference [7]. We use the
//! **semi-implicit (symplectic) Euler** scheme on the state y = [x; ẋ]
//! (pose coordinates, then twist), with the dynamics (1) frozen at the
//! current state:
//!
//! ```text
//! a        = M⁻¹ (W τ + g − C ẋ)                 (twist derivative, from (1))
//! ẋ(t+Δt)  = ẋ(t) + Δt a
//! x(t+Δt)  = x(t) + Δt T(ψ) ẋ(t+Δt)              T = S_x⁻¹ maps the twist to pose rates
//! ```
//!
//! so that
//!
//! ```text
//!     ⎡ I   Δt T ⎤        ⎡ Δt² T M⁻¹ W ⎤        ⎡ Δt² T M⁻¹ (g − Cẋ) ⎤
//! A = ⎣ 0    I   ⎦ ,  B = ⎣ Δt  M⁻¹ W   ⎦ ,  v = ⎣ Δt  M⁻¹ (g − Cẋ)   ⎦
//! ```
//!
//! Why semi-implicit rather than explicit Euler: with explicit Euler the
//! pose at t+Δt does not depend on τ(t) at all (B's pose block is zero), so
//! the heavily weighted pose error of the first predicted step could not be
//! influenced by the first input; the semi-implicit scheme keeps the same
//! cost and structure, is exact for constant acceleration in the twist and
//! second-order accurate in the pose, and does not add energy to
//! oscillatory motion. As in the paper, A, B and v are evaluated once per
//! control period and held over the horizon (the LTI approximation of
//! section III-A).

use crate::dynamics::model_accelerations;
use crate::kinematics::pose_rate_map;
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// A, B, v of eq. (3) at one state.
#[derive(Clone, Debug)]
pub struct DiscreteModel {
    /// A (2n × 2n).
    pub a: DMatrix<f64>,
    /// B (2n × m).
    pub b: DMatrix<f64>,
    /// v (2n).
    pub v: DVector<f64>,
}

impl DiscreteModel {
    /// One step of eq. (3).
    pub fn step(&self, state: &DVector<f64>, tension: &DVector<f64>) -> DVector<f64> {
        &self.a * state + &self.b * tension + &self.v
    }
}

/// Failure to build the model: the mass matrix or S_x is singular at this state.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// M(x) could not be inverted.
    #[error("the mass matrix is singular at this pose")]
    SingularMassMatrix,
    /// S_x(ψ) could not be inverted (pitch at ±90°).
    #[error("the Euler-angle rate map is singular at this pose (pitch at ±90°)")]
    SingularAngleRates,
}

/// A, B, v at state `state` = [pose; twist] (2n values).
pub fn discrete_model(robot: &Robot, state: &DVector<f64>) -> Result<DiscreteModel, ModelError> {
    let n = robot.dof();
    let pose = state.rows(0, n).into_owned();
    let twist = state.rows(n, n).into_owned();
    let (per_tension, free) =
        model_accelerations(robot, &pose, &twist).ok_or(ModelError::SingularMassMatrix)?;
    discrete_model_from(robot, &pose, &per_tension, &free)
}

/// A, B, v at `pose` from the accelerations of eq. (1), a = `per_tension` τ +
/// `free` ([`model_accelerations`]; `free` may carry the disturbance of
/// [`crate::estimation`], which so enters v only).
pub fn discrete_model_from(
    robot: &Robot,
    pose: &DVector<f64>,
    per_tension: &DMatrix<f64>,
    free: &DVector<f64>,
) -> Result<DiscreteModel, ModelError> {
    let n = robot.dof();
    let dt = robot.mpc.dt;
    let t = pose_rate_map(robot, pose)
        .try_inverse()
        .ok_or(ModelError::SingularAngleRates)?;
    let mut a = DMatrix::identity(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).copy_from(&(&t * dt));
    let mut b = DMatrix::zeros(2 * n, robot.cable_count());
    b.rows_mut(0, n).copy_from(&(&t * per_tension * (dt * dt)));
    b.rows_mut(n, n).copy_from(&(per_tension * dt));
    let mut v = DVector::zeros(2 * n);
    v.rows_mut(0, n).copy_from(&(&t * free * (dt * dt)));
    v.rows_mut(n, n).copy_from(&(free * dt));
    Ok(DiscreteModel { a, b, v })
}
