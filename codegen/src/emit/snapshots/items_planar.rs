// Snapshot of what `items` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// The robot's name in its description.
pub const NAME: &str = "snapshot_planar";

/// m, the number of cables.
pub const CABLES: usize = 4;

/// n, the degrees of freedom.
pub const DOF: usize = 3;

/// 2n, the size of one state y = [pose; twist].
pub const STATE_DIM: usize = 6;

/// h_p.
pub const PREDICTION_HORIZON: usize = 2;

/// h_c.
pub const CONTROL_HORIZON: usize = 1;

/// b, the periods each of the first h_c − 1 control moves is held for (the last to the end of the horizon; 1: one move per period).
pub const MOVE_BLOCKING: usize = 1;

/// m·h_c, the number of QP variables.
pub const QP_SIZE: usize = 4;

/// Δt, the MPC sampling time, s.
pub const DT: f64 = 0.01;

/// τ_min, N.
pub const TENSION_MIN: f64 = 10.0;

/// τ_max, N.
pub const TENSION_MAX: f64 = 200.0;

/// Cap on active-set iterations (EQP solves) per control period.
pub const QP_MAX_ITERATIONS: u32 = 22;

/// Cap on Gauss-Newton iterations per control period.
pub const FK_MAX_ITERATIONS: u32 = 30;

/// Gauss-Newton converges when the largest step component is below this.
pub const FK_TOLERANCE: f64 = 1e-10;

/// Length residual above which the measured lengths are inconsistent, m.
pub const FK_RESIDUAL_LIMIT: f64 = 0.01;

/// The home pose.
pub const HOME: [f64; DOF] = [0.0, 0.0, 0.0];

/// Cable lengths at home (motor angle zero), m.
pub const HOME_LENGTHS: [f64; CABLES] = [
    2.478911051248108,
    2.478911051248108,
    2.478911051248108,
    2.478911051248108,
];

/// Tensions held on a fault before the first good step: the tension distribution at home, N.
pub const HOLD_TENSIONS: [f64; CABLES] = [
    10.0,
    10.0,
    46.84563244355144,
    46.84563244355142,
];

/// Cable paid out at motor angle zero (unstretched under HOLD_TENSIONS), m.
pub const UNSTRETCHED_HOME_LENGTHS: [f64; CABLES] = [
    2.478415368174473,
    2.478415368174473,
    2.4765907020932407,
    2.4765907020932407,
];

/// 1/EA of the cables, 1/N (0: inextensible): a cable under τ is (1 + τ/EA) times its paid-out length.
pub const CABLE_COMPLIANCE: f64 = 2e-5;

/// Cable length per motor radian, drum_radius / gear_ratio, m/rad.
pub const LENGTH_PER_MOTOR_RADIAN: f64 = 0.003;

const MOTOR_RADIANS_PER_LENGTH: f64 = 333.3333333333333;

/// Largest motor velocity command, rad/s.
pub const MAX_MOTOR_VELOCITY: f64 = 400.0;

const TENSION_KP: f64 = 0.0006197;

const TENSION_KI: f64 = 0.0006197;

const TENSION_INTEGRAL_LIMIT: f64 = 47.5;

/// z of eq. (9) from the measured tensions (true) or the last set-point (false).
pub const PREVIOUS_TENSION_MEASURED: bool = false;

/// Cable damping c, N s/m (Kelvin-Voigt: τ = τ_e + c · stretch rate).
pub const CABLE_DAMPING: f64 = 100.0;

/// Δt EA / c, m: Δt over the elastic-tension lag L c / EA is this over L.
const STRETCH_FILTER_RATE: f64 = 5.0;

/// Gain L of the disturbance estimate.
pub const DISTURBANCE_GAIN: f64 = 0.09516;

/// Shorter cables are treated as degenerate (the unit vector is undefined), m.
const MIN_CABLE_LENGTH: f64 = 1e-9;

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
        f.write_str(
            match self {
                TensionLimitsError::NotFinite => "a tension limit is not a finite number",
                TensionLimitsError::Empty => {
                    "the lower tension limit is not below the upper one"
                }
                TensionLimitsError::OutsideDescription => {
                    "the tension limits leave the described ones"
                }
                TensionLimitsError::CannotHold => {
                    "no tensions inside these limits hold the platform at its last pose"
                }
            },
        )
    }
}

impl core::error::Error for TensionLimitsError {}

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
