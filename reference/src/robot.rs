//! The validated robot model every computation starts from.
//!
//! A [`Robot`] is what a robot description becomes once it has been parsed
//! and validated (see the `cdpr-description` crate): plain numbers in SI units,
//! no optional fields. Planar robots are stored in the same spatial form with
//! every point in the plane z = 0; [`Motion`] says which degrees of freedom
//! exist.

use nalgebra::{DVector, Matrix3, Vector3};

/// Which motions the platform has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Motion {
    /// n = 3: pose `[x, y, θ]`, θ about the base z axis; twist `[vx, vy, ωz]`.
    Planar,
    /// n = 6: pose `[x, y, z, φ, θ, ψ]` (roll-pitch-yaw, see [`crate::rotation`]);
    /// twist `[vx, vy, vz, ωx, ωy, ωz]` (angular velocity in the base frame).
    Spatial,
}

impl Motion {
    /// Degrees of freedom n.
    pub fn dof(self) -> usize {
        match self {
            Motion::Planar => 3,
            Motion::Spatial => 6,
        }
    }

    /// Rows of the 6-D spatial wrench/twist that this motion keeps:
    /// the n-D quantities are `P · (6-D quantity)` with P selecting these rows.
    pub fn spatial_rows(self) -> &'static [usize] {
        match self {
            Motion::Planar => &[0, 1, 5],
            Motion::Spatial => &[0, 1, 2, 3, 4, 5],
        }
    }

    /// Number of coordinates of a point in the description (2 or 3).
    pub fn point_dim(self) -> usize {
        match self {
            Motion::Planar => 2,
            Motion::Spatial => 3,
        }
    }

    /// The pose coordinates' names, in order (for messages).
    pub fn pose_names(self) -> &'static [&'static str] {
        match self {
            Motion::Planar => &["x", "y", "angle"],
            Motion::Spatial => &["x", "y", "z", "roll", "pitch", "yaw"],
        }
    }

    /// Name used in descriptions.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Planar => "planar",
            Motion::Spatial => "spatial",
        }
    }
}

/// One cable: drawing point on the frame (A_i) and attachment point on the platform (B_i).
#[derive(Clone, Debug, PartialEq)]
pub struct Cable {
    /// A_i in the base frame, m (z = 0 for planar robots).
    pub frame: Vector3<f64>,
    /// B_i in the platform frame, m (z = 0 for planar robots).
    pub platform: Vector3<f64>,
}

/// Which tension vector the rate term J_D (eq. 7) compares the first input with (z of eq. 9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PreviousTension {
    /// The set-point the controller commanded at the previous step (noise-free; the default).
    Commanded,
    /// The tensions the load pins measure now.
    Measured,
}

/// Parameters of the model predictive controller (section III-A).
#[derive(Clone, Debug, PartialEq)]
pub struct MpcParams {
    /// Sampling time Δt of the discrete model (eq. 3), s.
    pub dt: f64,
    /// Prediction horizon h_p.
    pub prediction_horizon: usize,
    /// Control horizon h_c ≤ h_p.
    pub control_horizon: usize,
    /// Periods each of the first h_c − 1 control moves is held for (move
    /// blocking, b ≥ 1; the last move is held to the end of the horizon):
    /// the moves span (h_c − 1) b periods, so (h_c − 1) b < h_p. 1 is the
    /// paper's one move per period ([`crate::prediction`]).
    pub move_blocking: usize,
    /// Diagonal of K_Y for one predicted state (2n values: pose, then twist);
    /// repeated over the prediction horizon.
    pub state_weights: Vec<f64>,
    /// K_U = `tension_weight` · I.
    pub tension_weight: f64,
    /// k_Δu of eq. 7.
    pub tension_rate_weight: f64,
    /// Cap on the active-set iterations (EQP solves) of one QP.
    pub qp_max_iterations: usize,
    /// What z (eq. 9) is built from.
    pub previous_tension: PreviousTension,
    /// Gain L ∈ [0, 1] of the disturbance estimate (0: off; see [`crate::estimation`]).
    pub disturbance_gain: f64,
}

/// Winch drives: motor angle q to cable length l, and how the firmware's
/// drives report it.
///
/// `L_i = L_i(0) + (drum_radius / gear_ratio) · q_i` is the cable paid out
/// (its unstretched length), motor angle zero being the calibration at the
/// home pose, a positive q_i paying cable i out. With a cable stiffness EA
/// the cable under tension τ_i is `l_i = L_i (1 + τ_i / EA)` long, and the
/// calibration is taken under the holding tensions τ_h at home, so
/// `L_i(0) = l_i(home) / (1 + τ_h,i / EA)`; without one, l = L.
/// The controller works in these units (rad, rad/s); the generated drive
/// glue converts from the drives' own: `q_i = direction_i · (raw_i − offset_i)
/// · 2π / counts_per_revolution` (or `· 1` when positions are in radians).
#[derive(Clone, Debug, PartialEq)]
pub struct DriveParams {
    /// Drum radius, m.
    pub drum_radius: f64,
    /// Gear reduction between motor and drum.
    pub gear_ratio: f64,
    /// Largest motor speed a command may ask for, rad/s.
    pub max_motor_velocity: f64,
    /// Encoder counts per motor revolution; None when the drives report radians.
    pub counts_per_revolution: Option<f64>,
    /// Per cable, +1 when a positive drive reading pays the cable out, −1 when it reels it in.
    pub direction: Vec<f64>,
    /// Load-pin readings outside [lo, hi] N are sensor faults.
    pub tension_sensor_range: [f64; 2],
    /// How long the drive glue holds on a persisting fault before it stops the motors, s.
    pub fault_hold_time: f64,
    /// Axial stiffness EA of the cables, N; None for inextensible cables.
    ///
    /// Measured effect in simulation (HRPCable, EA = 1e5 N): the pose
    /// estimate becomes exact, and with a tension loop fast enough to track
    /// τ_d (kp 3e-3) and K_U = 1e-4 pick-and-place tracks within 0.7 mm
    /// instead of 6.7 mm. With the default tension-loop gains and the paper's
    /// K_U it can make tracking worse (the MPC then reacts to the true error
    /// through the tension loop's lag): tune them together.
    pub cable_stiffness: Option<f64>,
    /// Cable damping c, N s/m (Kelvin-Voigt, with `cable_stiffness`): the
    /// twist then accounts for the cables' stretch rate ([`crate::estimation`]).
    pub cable_damping: Option<f64>,
    /// The cables' fast relaxation (a standard linear solid with
    /// `cable_stiffness` as its static stiffness): the length model's
    /// stretch follows the tensions through it ([`crate::estimation`]).
    pub cable_relaxation: Option<CableRelaxation>,
    /// How long a load pin may repeat its reading bit for bit before the drive
    /// glue takes it as stuck, s (0: never).
    pub stuck_tension_time: f64,
    /// The hardware's timing the controller compensates
    /// ([`crate::delay_compensation`]); all zero: none.
    pub timing: DriveTiming,
}

/// A cable's viscoelasticity as one Maxwell branch beside its spring EA:
/// τ = EA ε + σ, σ̇ = f EA ε̇ − σ/T. Against a change much faster than T the
/// cable is (1 + f) EA stiff, against a slow one EA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableRelaxation {
    /// f: the branch's stiffness as a fraction of EA.
    pub fraction: f64,
    /// T: the branch's relaxation time, s.
    pub time_constant: f64,
}

/// What happens between the controller and the cables, in time: the
/// delay from reading the sensors to the new command acting, the drives'
/// velocity response and the load pins' filter (all s, 0: none).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveTiming {
    /// Measurement to actuation, s (a whole control period or more on a bus).
    pub actuation_delay: f64,
    /// The drives' velocity loop as a first-order lag, s.
    pub velocity_time_constant: f64,
    /// The load pins' amplifier as a first-order filter, s.
    pub load_pin_filter: f64,
}

impl DriveParams {
    /// Cable length paid out per radian of motor rotation, m/rad.
    pub fn length_per_motor_radian(&self) -> f64 {
        self.drum_radius / self.gear_ratio
    }

    /// The cables' stiffness against a change within the loop's periods, N:
    /// EA, or (1 + f) EA with a declared relaxation (None without a stiffness).
    pub fn fast_stiffness(&self) -> Option<f64> {
        let ea = self.cable_stiffness?;
        Some(match self.cable_relaxation {
            Some(r) => ea * (1.0 + r.fraction),
            None => ea,
        })
    }

    /// 1 + τ/EA: how much longer a cable is under tension τ (1 without a stiffness).
    pub fn stretch(&self, tension: f64) -> f64 {
        self.cable_stiffness
            .map_or(1.0, |ea| 1.0 + tension.max(0.0) / ea)
    }

    /// Motor radians per drive unit (count or radian).
    pub fn radians_per_unit(&self) -> f64 {
        self.counts_per_revolution
            .map_or(1.0, |c| 2.0 * std::f64::consts::PI / c)
    }
}

/// Gains of the cable-tension loop (section III-B), in cable-length units.
#[derive(Clone, Debug, PartialEq)]
pub struct TensionLoopParams {
    /// Proportional gain, (m/s)/N: cable is reeled in at `kp` m/s per newton missing.
    pub kp: f64,
    /// Integral gain, (m/s)/(N s).
    pub ki: f64,
    /// Bound on |∫ e dt| per cable, N s (anti-windup).
    pub integral_limit: f64,
}

/// Forward kinematics (Gauss-Newton on the cable lengths) settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardKinematicsParams {
    /// Iteration cap.
    pub max_iterations: usize,
    /// Converged when the largest step component, or the error left after
    /// it as the last two steps' contraction estimates it, is below this (m
    /// and rad; [`crate::forward_kinematics`]).
    pub tolerance: f64,
    /// Measured lengths are inconsistent when the fitted pose leaves a length
    /// residual larger than this, m.
    pub residual_limit: f64,
}

/// A validated robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// Name (an identifier).
    pub name: String,
    /// Planar (n = 3) or spatial (n = 6).
    pub motion: Motion,
    /// Gravity in the base frame, m/s² (z = 0 for planar robots).
    pub gravity: Vector3<f64>,
    /// Platform mass m_p, kg.
    pub mass: f64,
    /// Centre of mass in the platform frame, m.
    pub center_of_mass: Vector3<f64>,
    /// Inertia about the centre of mass, platform frame, kg m².
    /// Planar robots use only `[2][2]` (izz).
    pub inertia: Matrix3<f64>,
    /// The m cables, in order.
    pub cables: Vec<Cable>,
    /// τ_min, N.
    pub tension_min: f64,
    /// τ_max, N.
    pub tension_max: f64,
    /// Home pose (n values).
    pub home: DVector<f64>,
    /// MPC parameters.
    pub mpc: MpcParams,
    /// Drive parameters.
    pub drives: DriveParams,
    /// Tension-loop gains.
    pub tension_loop: TensionLoopParams,
    /// Forward-kinematics settings.
    pub forward_kinematics: ForwardKinematicsParams,
}

impl Robot {
    /// Degrees of freedom n.
    pub fn dof(&self) -> usize {
        self.motion.dof()
    }

    /// Number of cables m.
    pub fn cable_count(&self) -> usize {
        self.cables.len()
    }

    /// Size 2n of one state y = [x; ẋ].
    pub fn state_dim(&self) -> usize {
        2 * self.dof()
    }

    /// Number of QP variables m·h_c.
    pub fn qp_size(&self) -> usize {
        self.cable_count() * self.mpc.control_horizon
    }

    /// A copy of this robot with other tension limits (the paper's reduced-τ_max experiment).
    pub fn with_tension_limits(&self, min: f64, max: f64) -> Robot {
        Robot {
            tension_min: min,
            tension_max: max,
            ..self.clone()
        }
    }
}
