//! The definitions, spliced as they are into every self-contained generated
//! module (`cdpr_codegen`'s runtime splice; these lines are not): this file
//! uses nothing but `core`, names no size and refers to nothing around it.

/// Where a QP variable stands with respect to its bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Bound {
    /// Strictly between its bounds (or not held on one).
    #[default]
    Free,
    /// Held at its lower bound (τ_min for a tension).
    Lower,
    /// Held at its upper bound (τ_max for a tension).
    Upper,
}

/// How a QP solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QpStatus {
    /// The exact optimum: the KKT conditions hold to the solver's tolerance.
    Optimal,
    /// The iteration cap was reached; the iterate returned is feasible but not optimal.
    IterationLimit,
    /// The free block of H was not numerically positive definite: its
    /// Cholesky factorisation failed at this pivot.
    NumericalFailure {
        /// The QP variable (0-based, of all m·h_c) whose pivot failed.
        pivot: u32,
    },
}

/// How a control period went. Each status has a stable one-byte
/// [`code`](StepStatus::code), for logs and for telemetry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum StepStatus {
    /// The MPC optimum was applied.
    Ok = 0,
    /// The QP hit its iteration cap; its feasible iterate was applied.
    QpIterationLimit = 1,
    /// The QP could not be solved (its factorisation failed, or its data were not finite): hold.
    QpNumericalFailure = 2,
    /// Forward kinematics failed (not converged, singular or inconsistent lengths): hold.
    ForwardKinematicsFailed = 3,
    /// A measurement or the reference was NaN or infinite: hold.
    NonFiniteInput = 4,
    /// The model could not be built (a degenerate cable, a singular mass
    /// matrix or angle-rate map, pitch at ±90°): hold.
    ModelSingular = 5,
    /// Finite inputs so large that the estimated or predicted twist overflowed: hold.
    InputOutOfRange = 6,
}

impl StepStatus {
    /// Every status, in the order of their codes.
    pub const ALL: [StepStatus; 7] = [
        StepStatus::Ok,
        StepStatus::QpIterationLimit,
        StepStatus::QpNumericalFailure,
        StepStatus::ForwardKinematicsFailed,
        StepStatus::NonFiniteInput,
        StepStatus::ModelSingular,
        StepStatus::InputOutOfRange,
    ];

    /// True where the step held instead of applying the MPC.
    pub const fn is_fault(self) -> bool {
        !matches!(self, StepStatus::Ok | StepStatus::QpIterationLimit)
    }

    /// The status's code: 0 for `Ok` up to 6 for `InputOutOfRange`, in the
    /// order of the variants; a code never changes meaning.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The status of `code`, `None` for a byte that is no status's code.
    pub const fn from_code(code: u8) -> Option<StepStatus> {
        if (code as usize) < StepStatus::ALL.len() {
            Some(StepStatus::ALL[code as usize])
        } else {
            None
        }
    }
}

/// Why a set of run-time tension limits was refused (the limits in force stay).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TensionLimitsError {
    /// A limit is NaN or infinite.
    NotFinite,
    /// The lower limit is not below the upper one.
    Empty,
    /// Outside the described [τ_min, τ_max].
    OutsideDescription,
    /// No tensions inside the limits hold the platform at its last pose.
    CannotHold,
}

impl core::fmt::Display for TensionLimitsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            TensionLimitsError::NotFinite => "a tension limit is not a finite number",
            TensionLimitsError::Empty => "the lower tension limit is not below the upper one",
            TensionLimitsError::OutsideDescription => "the tension limits leave the described ones",
            TensionLimitsError::CannotHold => {
                "no tensions inside these limits hold the platform at its last pose"
            }
        })
    }
}

impl core::error::Error for TensionLimitsError {}
