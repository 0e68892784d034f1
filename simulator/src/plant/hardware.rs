//! What the real robot has that the ideal plant does not: the delay between
//! measuring and acting, drives with inertia, friction and a torque limit
//! behind their velocity loop, pulleys whose exit point moves, cables that
//! creep and show hysteresis, load pins with bias and a filter.
//!
//! [`Hardware::IDEAL`] turns every effect off (the plant the controller's
//! model describes exactly, up to noise and quantisation);
//! [`Hardware::typical`] is an industrial winch robot of HRPCable's class,
//! each number from published data (FIDELITY.md gives the sources).

/// The drives behind their velocity loop: J ω̇ = T + (r/G) τ − b ω − T_c tanh(ω/ω_s),
/// T = sat(k_p e + k_i ∫e), e = ω_cmd − ω, with k_p = J/τ_v and k_i = k_p/(4 τ_v)
/// (τ_v the plant's `winch_time_constant`: a first-order response of that
/// time constant when unloaded, the integral rejecting the load).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveDynamics {
    /// J: rotor, gearbox and drum inertia at the motor shaft, kg m².
    pub rotor_inertia: f64,
    /// |T| ≤ this, N m at the motor (the drive's peak torque).
    pub torque_limit: f64,
    /// b: viscous friction at the motor, N m s/rad.
    pub viscous_friction: f64,
    /// T_c: Coulomb friction at the motor, N m.
    pub coulomb_friction: f64,
    /// ω_s: the speed over which Coulomb friction changes sign, rad/s
    /// (a smooth stand-in for the discontinuity, which RK4 cannot step over).
    pub friction_speed: f64,
}

/// One Maxwell branch of the cable's generalised Maxwell (Wiechert) model:
/// a spring of stiffness `fraction`·EA in series with a damper of time
/// constant `time_constant`, in parallel with the long-term spring EA:
///
/// ```text
/// τ = EA ε + Σ_k σ_k + c (l̇ − L̇),     σ̇_k = f_k EA ε̇ − σ_k / T_k
/// ```
///
/// A fast load change meets EA (1 + Σ f_k), a held load creeps to EA's
/// strain with the time constants T_k, and a cycle traces a hysteresis loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelaxationBranch {
    /// f_k: the branch's stiffness as a fraction of EA.
    pub fraction: f64,
    /// T_k, s.
    pub time_constant: f64,
}

/// The most Maxwell branches a cable model takes (a fixed-size state).
pub const MAX_BRANCHES: usize = 3;

/// The plant's departures from the ideal model.
#[derive(Clone, Debug, PartialEq)]
pub struct Hardware {
    /// The measurement-to-actuation delay: whole control periods …
    pub delay_periods: u32,
    /// … plus this, s (bus cycles and the drive's set-point latch).
    pub delay_extra: f64,
    /// None: the winch is the ideal velocity source with lag of [`super::PlantParams`].
    pub drive: Option<DriveDynamics>,
    /// The cables' Maxwell branches (none: linearly elastic).
    pub relaxation: [Option<RelaxationBranch>; MAX_BRANCHES],
    /// Radius of the swivelling pulleys, m (0: a fixed drawing point).
    pub pulley_radius: f64,
    /// Standard deviation of each load pin's constant bias, N.
    pub load_pin_bias: f64,
    /// Time constant of the load-pin amplifiers' first-order filter, s (0: none).
    pub load_pin_filter: f64,
}

impl Hardware {
    /// Every effect off.
    pub const IDEAL: Hardware = Hardware {
        delay_periods: 0,
        delay_extra: 0.0,
        drive: None,
        relaxation: [None; MAX_BRANCHES],
        pulley_radius: 0.0,
        load_pin_bias: 0.0,
        load_pin_filter: 0.0,
    };

    /// An industrial winch robot of HRPCable's class (FIDELITY.md gives
    /// the sources): one control period of delay plus 2 ms (EtherCAT at
    /// 1 ms under the control task), a Beckhoff AM8061 servomotor with a
    /// two-stage gearbox (J 16.4 kg cm², peak torque 37 N m, friction
    /// 0.4 N m Coulomb and 2e-3 N m s/rad viscous at the motor), Dyneema
    /// creep and hysteresis (a fast branch of 0.35 EA relaxing in 1.6 s,
    /// a slow one of 0.4 EA in 640 s), 40 mm pulleys, load pins with a
    /// 10 N bias and a 15 Hz first-order filter.
    pub fn typical() -> Hardware {
        Hardware {
            delay_periods: 1,
            delay_extra: 2e-3,
            drive: Some(DriveDynamics {
                rotor_inertia: 1.64e-3,
                torque_limit: 37.0,
                viscous_friction: 2e-3,
                coulomb_friction: 0.4,
                friction_speed: 1.0,
            }),
            relaxation: [
                Some(RelaxationBranch {
                    fraction: 0.35,
                    time_constant: 1.6,
                }),
                Some(RelaxationBranch {
                    fraction: 0.4,
                    time_constant: 640.0,
                }),
                None,
            ],
            pulley_radius: 0.04,
            load_pin_bias: 10.0,
            load_pin_filter: 1.0 / (2.0 * std::f64::consts::PI * 15.0),
        }
    }

    /// [`Hardware::typical`] for a robot whose cables carry at most
    /// `tension_max`: a small robot has small load cells, so the pins' bias
    /// is at most 2.5 % of `tension_max` (HRPCable's 10 N for 400 N; 1.5 N
    /// on a 60 N desk robot), and never more than HRPCable's 10 N.
    pub fn typical_for(tension_max: f64) -> Hardware {
        let typical = Hardware::typical();
        Hardware {
            load_pin_bias: (Self::LOAD_PIN_BIAS_PER_TENSION * tension_max.max(0.0))
                .min(typical.load_pin_bias),
            ..typical
        }
    }

    /// The load pins' bias per newton of the robot's maximum tension.
    pub const LOAD_PIN_BIAS_PER_TENSION: f64 = 0.025;

    /// The time scale a description's EA is identified at, s: the
    /// stiffness of a cable moved over seconds, with the branches slower
    /// than this acting as springs ([`Hardware::identified_stiffness_factor`]).
    pub const IDENTIFICATION_TIME: f64 = 10.0;

    /// EA_identified / EA: 1 + Σ f_k over the branches slower than
    /// [`Hardware::IDENTIFICATION_TIME`] (a cable identified on the robot
    /// in motion shows those springs, not its long-term stiffness).
    pub fn identified_stiffness_factor(&self) -> f64 {
        1.0 + self
            .relaxation
            .iter()
            .flatten()
            .filter(|b| b.time_constant > Self::IDENTIFICATION_TIME)
            .map(|b| b.fraction)
            .sum::<f64>()
    }

    /// The effects a description declares (`drives.actuation_delay`,
    /// `drives.load_pin_filter` and the cables' relaxation, what its
    /// controller compensates): the exact plant of that description has them
    /// and nothing else. The declared relaxation (at most 10 s) is one
    /// branch no slower than [`Hardware::IDENTIFICATION_TIME`], so the plant's EA
    /// is the description's, as the controller's model has it.
    pub fn declared(drives: &cdpr_reference::robot::DriveParams, dt: f64) -> Hardware {
        let timing = &drives.timing;
        let mut h = Hardware {
            load_pin_filter: timing.load_pin_filter.max(0.0),
            ..Hardware::IDEAL
        };
        h.set_delay(timing.actuation_delay, dt);
        if let Some(r) = drives.cable_relaxation {
            h.relaxation[0] = Some(RelaxationBranch {
                fraction: r.fraction,
                time_constant: r.time_constant,
            });
        }
        h
    }

    /// The delay set to `seconds` for a control period of `dt`: whole
    /// periods plus the rest (at most 10⁶ periods).
    pub fn set_delay(&mut self, seconds: f64, dt: f64) {
        let d = seconds.max(0.0);
        let periods = if dt > 0.0 {
            (d / dt + 1e-9).floor().clamp(0.0, 1e6)
        } else {
            0.0
        };
        self.delay_periods = periods as u32;
        self.delay_extra = (d - periods * dt).max(0.0);
    }

    /// Whether every effect is off.
    pub fn is_ideal(&self) -> bool {
        *self == Hardware::IDEAL
    }

    /// The delay for a control period of `dt`, s.
    pub fn delay(&self, dt: f64) -> f64 {
        self.delay_periods as f64 * dt + self.delay_extra
    }

    /// 1 + Σ f_k: the cables' stiffness against a fast change, in units of EA.
    pub fn instantaneous_stiffness_factor(&self) -> f64 {
        1.0 + self
            .relaxation
            .iter()
            .flatten()
            .map(|b| b.fraction)
            .sum::<f64>()
    }
}
