//! The types every generated module shares: a QP variable's bound, how a
//! QP solve and a control period ended, what a step takes and returns.
//! Spliced into each module as it is (`super::splice`), sized by the
//! module's CABLES, DOF and QP_SIZE.

use super::*;

/// Where a QP variable stands with respect to its bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Bound {
    /// Strictly between its bounds.
    #[default]
    Free,
    /// Held at τ_min.
    Lower,
    /// Held at τ_max.
    Upper,
}

/// How the QP solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QpStatus {
    /// The exact optimum.
    Optimal,
    /// The iteration cap was reached; the iterate is feasible.
    IterationLimit,
    /// The free block of H was not numerically positive definite at this pivot (0-based, of all QP variables).
    NumericalFailure {
        /// Index of the failing pivot.
        pivot: u32,
    },
}

/// How a control period went.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StepStatus {
    /// The MPC optimum was applied.
    Ok,
    /// The QP hit its iteration cap; its feasible iterate was applied.
    QpIterationLimit,
    /// The QP could not be solved (factorisation failed, or non-finite data): hold.
    QpNumericalFailure,
    /// Forward kinematics failed (not converged, singular or inconsistent lengths): hold.
    ForwardKinematicsFailed,
    /// A measurement or the reference was NaN or infinite: hold.
    NonFiniteInput,
    /// The model could not be built (degenerate cable, pitch at ±90°): hold.
    ModelSingular,
    /// Finite inputs so large that the estimated or predicted twist overflowed: hold.
    InputOutOfRange,
}

impl StepStatus {
    /// True where the step held instead of applying the MPC.
    pub fn is_fault(self) -> bool {
        !matches!(self, StepStatus::Ok | StepStatus::QpIterationLimit)
    }
}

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
