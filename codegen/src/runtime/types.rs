//! The types of a generated module that its sizes shape: what a step takes
//! and returns. Spliced into each module as it is (`super::splice`), sized by
//! the module's CABLES, DOF and QP_SIZE; the size-free ones (`Bound`,
//! `QpStatus`, `StepStatus`, `TensionLimitsError`) are `cdpr-types`'.

use super::*;

/// What the drives and load pins report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurements {
    /// Motor angles q, rad (zero at the home calibration).
    pub motor_positions: [f64; CABLES],
    /// Motor velocities q̇, rad/s.
    pub motor_velocities: [f64; CABLES],
    /// Measured cable tensions τ, N.
    pub tensions: [f64; CABLES],
}

/// Solver diagnostics of one control period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    /// Overall status.
    pub status: StepStatus,
    /// The QP's status (None when no QP was solved).
    pub qp_status: Option<QpStatus>,
    /// Active-set iterations.
    pub qp_iterations: u32,
    /// When the iteration cap stopped the QP (`qp_status` IterationLimit): an
    /// upper bound on how far the applied U's cost is above the optimum's,
    /// the Frank-Wolfe gap of the feasible iterate (see `optimality_gap`).
    /// 0 when the QP was solved to tolerance, and when none was solved
    /// (`qp_status` None: the set-points are a hold's, not a QP's).
    pub qp_gap: f64,
    /// The active set of U*.
    pub active_set: [Bound; QP_SIZE],
    /// Gauss-Newton iterations.
    pub fk_iterations: u32,
}

/// What one control period returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutput {
    /// τ_d, N, each in [TENSION_MIN, TENSION_MAX].
    pub tension_setpoints: [f64; CABLES],
    /// q̇_d, rad/s, each in ±MAX_MOTOR_VELOCITY.
    pub motor_velocity_commands: [f64; CABLES],
    /// ẋ_MPC, the twist the MPC predicts for t + Δt.
    pub mpc_twist: [f64; DOF],
    /// The pose from forward kinematics (the last good one on a fault).
    pub pose: [f64; DOF],
    /// The twist estimated from the motor velocities (zero on a fault).
    pub twist: [f64; DOF],
    /// Solver diagnostics.
    pub diagnostics: Diagnostics,
}
