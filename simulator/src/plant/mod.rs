//! The simulated robot: what the controller drives, never what it models.
//!
//! **Platform.** A rigid body with full nonlinear Newton-Euler dynamics
//! about its centre of mass, orientation kept as a rotation matrix:
//!
//! ```text
//! m v̇_c = m g + Σ t_i u_i                      ṗ_c = v_c
//! I_w ω̇ = Σ r_i × t_i u_i − ω × I_w ω           Ṙ = [ω]× R,   I_w = R I Rᵀ
//! ```
//!
//! with u_i the unit vector from attachment point B_i = p + R b_i to drawing
//! point A_i and r_i = B_i − p_c. Planar robots move in their plane: the
//! out-of-plane components of v̇_c and ω̇ are zero.
//!
//! **Cables.** Elastic and unilateral: with l_i = ‖A_i − B_i‖ the geometric
//! length and L_i the unstretched length paid out by the winch,
//!
//! ```text
//! t_i = max(0, EA (l_i − L_i) / L_i + c (l̇_i − L̇_i))   if l_i > L_i,   else 0
//! ```
//!
//! so a cable pulls, damped, and never pushes.
//!
//! **Winches.** Motor i turns at ω_m,i, which follows its velocity command
//! through a first-order lag (time constant `winch_time_constant`) within
//! ±`max_motor_acceleration`, the command clamped to ±`max_motor_velocity`;
//! L_i = L_i(0) + (r/G) θ_i.
//!
//! **Sensors.** Encoders are quantised to `encoder_counts_per_revolution`;
//! motor velocities are the encoder difference over the control period;
//! load pins add Gaussian noise of `load_pin_noise` N. Nothing else leaves
//! the plant for the controller.
//!
//! Everything is integrated with classical RK4 at `integration_step`, the
//! rotation re-orthonormalised after each step.
//!
//! **Hardware effects** ([`hardware`], all off in [`Hardware::IDEAL`], the
//! default): a measurement-to-actuation delay (a command takes effect
//! `delay_periods · dt + delay_extra` after the sensors it was computed
//! from were read), drives with inertia, friction and a torque limit behind
//! their velocity loop ([`DriveDynamics`]), swivelling pulleys whose exit
//! point is the drawing point ([`pulley`]), viscoelastic cables (Maxwell
//! branches, [`RelaxationBranch`]: creep and hysteresis), load pins with a
//! constant bias and a first-order filter. [`Plant::state_vector`] holds
//! their states too, so that [`crate::stability`] linearises the whole
//! plant. The drives' model replaces the ideal winch's lag and its
//! acceleration limit (`max_motor_acceleration` does not apply to it: the
//! torque limit does).

mod dynamics;
pub mod hardware;
mod linearisation;
mod numerics;
pub mod pulley;

use dynamics::drive_gains;
use numerics::{orthonormalised, Noise};

pub use hardware::{DriveDynamics, Hardware, RelaxationBranch, MAX_BRANCHES};
use pulley::Pulley;
use std::collections::VecDeque;

use cdpr_reference::distribution::centred_tensions;
use cdpr_reference::kinematics::{cable_lengths, spatial_pose};
use cdpr_reference::length_model::LengthModel;
use cdpr_reference::robot::{Motion, Robot};
use cdpr_reference::rotation::{angles_from_matrix, rotation_matrix, skew};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Physical parameters the controller's description does not hold.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantParams {
    /// Cable axial stiffness EA, N (default 1e5: a 4 mm synthetic cable).
    pub cable_stiffness: f64,
    /// Cable damping c, N s/m (default 200).
    pub cable_damping: f64,
    /// Winch velocity lag, s (default 0.01).
    pub winch_time_constant: f64,
    /// Motor acceleration limit, rad/s² (default 5000).
    pub max_motor_acceleration: f64,
    /// Encoder resolution, counts per motor revolution (default 16384).
    pub encoder_counts_per_revolution: f64,
    /// Load-pin noise, standard deviation, N (default 0.5).
    pub load_pin_noise: f64,
    /// RK4 step, s (default 2e-4: 170 to 390 steps per period of the
    /// stiffest mode of the bundled robots; [`crate::integration`] shortens
    /// it for stiffer cables and refuses a given one too long for them).
    pub integration_step: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// The tensions the plant rests under at start (default: centred, not
    /// the controller's optimum, so that start-up shows the MPC moving them).
    pub pretension: Pretension,
    /// The hardware effects (default: none, [`Hardware::IDEAL`]).
    pub hardware: Hardware,
}

/// How the plant's cables are pre-tensioned at home.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pretension {
    /// Nearest to the limits' midpoint ([`centred_tensions`]).
    Centred,
    /// The least-tension distribution (what the controller's calibration assumes).
    LeastTension,
}

impl Default for PlantParams {
    fn default() -> Self {
        PlantParams {
            cable_stiffness: 1e5,
            cable_damping: 200.0,
            winch_time_constant: 0.01,
            max_motor_acceleration: 5000.0,
            encoder_counts_per_revolution: 16384.0,
            load_pin_noise: 0.5,
            integration_step: 2e-4,
            seed: 1,
            pretension: Pretension::Centred,
            hardware: Hardware::IDEAL,
        }
    }
}

impl PlantParams {
    /// The defaults with the cable model the controller of `robot` assumes
    /// (its EA and damping, derived or given) and the timing its description
    /// declares (delay, load-pin filter, velocity lag): the plant of the
    /// tests that check a tuning rather than its robustness to model error.
    /// The step is the default unless the cables are so stiff that the plant
    /// needs a shorter one ([`crate::integration::automatic_step`]).
    pub fn nominal(robot: &cdpr_reference::robot::Robot) -> PlantParams {
        let d = PlantParams::default();
        let timing = &robot.drives.timing;
        let mut params = PlantParams {
            cable_stiffness: robot.drives.cable_stiffness.unwrap_or(d.cable_stiffness),
            cable_damping: robot.drives.cable_damping.unwrap_or(d.cable_damping),
            winch_time_constant: if timing.velocity_time_constant > 0.0 {
                timing.velocity_time_constant
            } else {
                d.winch_time_constant
            },
            hardware: Hardware::declared(&robot.drives, robot.mpc.dt),
            ..d
        };
        let mode = crate::integration::stiffest_mode(robot, &params);
        let dt = robot.mpc.dt;
        params.integration_step = crate::integration::automatic_step(&mode, dt, dt / 1e4);
        params
    }
}

/// Most RK4 sub-steps in one call of [`Plant::advance`]: a description
/// keeps `mpc.dt / plant.integration_step` at most 1e4, so a control period
/// never reaches this; a caller's longer `duration` is integrated with a
/// proportionally longer step rather than without bound.
pub const MAX_SUBSTEPS: usize = 1_000_000;

/// How a simulation stopped being meaningful.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Divergence {
    /// A state variable became NaN or infinite (e.g. a step too long for stiff cables).
    NonFinite,
    /// The platform left the region any cable could hold it in.
    Escaped,
}

impl Divergence {
    /// As a summary writes it.
    pub fn describe(self) -> &'static str {
        match self {
            Divergence::NonFinite => "the plant's state became non-finite",
            Divergence::Escaped => "the platform left the reach of its cables",
        }
    }
}

/// What the plant's sensors report, in controller units.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorReadings {
    /// Motor angles, rad (quantised; zero at the start-up calibration).
    pub motor_positions: DVector<f64>,
    /// Motor velocities, rad/s (encoder difference over the last period).
    pub motor_velocities: DVector<f64>,
    /// Load-pin tensions, N (with noise).
    pub tensions: DVector<f64>,
}

#[derive(Clone, Debug)]
struct State {
    /// Centre of mass, base frame.
    com: Vector3<f64>,
    rotation: Matrix3<f64>,
    velocity: Vector3<f64>,
    omega: Vector3<f64>,
    motor_angle: DVector<f64>,
    motor_velocity: DVector<f64>,
    /// ∫(ω_cmd − ω) of the drives' velocity loops (zero without [`DriveDynamics`]).
    drive_integral: DVector<f64>,
    /// σ_k of each cable's Maxwell branches, N (m × [`MAX_BRANCHES`]).
    branch_stress: DMatrix<f64>,
}

#[derive(Clone, Debug)]
struct Derivative {
    com: Vector3<f64>,
    rotation: Matrix3<f64>,
    velocity: Vector3<f64>,
    omega: Vector3<f64>,
    motor_angle: DVector<f64>,
    motor_velocity: DVector<f64>,
    /// ∫(ω_cmd − ω) of the drives' velocity loops (zero without [`DriveDynamics`]).
    drive_integral: DVector<f64>,
    /// σ_k of each cable's Maxwell branches, N (m × [`MAX_BRANCHES`]).
    branch_stress: DMatrix<f64>,
}

/// The simulated robot.
#[derive(Clone, Debug)]
pub struct Plant {
    robot: Robot,
    params: PlantParams,
    state: State,
    unstretched_at_zero: DVector<f64>,
    commands: DVector<f64>,
    time: f64,
    last_encoder: DVector<f64>,
    encoder_velocity: DVector<f64>,
    rng: Noise,
    added_mass: f64,
    /// (start, ramp, mass) of the payloads coming on.
    ramps: Vec<(f64, f64, f64)>,
    /// The payload during the current RK4 step, kg.
    payload_now: f64,
    /// Where the centre of mass rests at home.
    home_com: Vector3<f64>,
    /// How far from home the platform may get before the run counts as diverged, m.
    escape_distance: f64,
    /// When and why the state diverged.
    diverged_at: Option<(f64, Divergence)>,
    /// The swivelling pulleys (empty for fixed drawing points).
    pulleys: Vec<Pulley>,
    /// Commands waiting out the actuation delay: (when they act, commands).
    pending: VecDeque<(f64, DVector<f64>)>,
    /// The load pins' filtered tensions, N.
    filtered_tensions: DVector<f64>,
    /// The load pins' constant biases, N.
    pin_bias: DVector<f64>,
}

impl Plant {
    /// The plant at rest at `robot.home`, its cables pre-tensioned to
    /// [`PlantParams::pretension`] (an exact equilibrium), the encoders at zero.
    pub fn at_home(robot: &Robot, params: PlantParams) -> Plant {
        let tensions = match params.pretension {
            Pretension::Centred => centred_tensions(robot, &robot.home),
            Pretension::LeastTension => None,
        }
        .unwrap_or_else(|| LengthModel::new(robot).hold_tensions);
        Self::at_home_under(robot, params, &tensions)
    }

    /// The plant at rest at `robot.home` under `tensions` (which should hold it
    /// there: W τ = −g), the encoders at zero.
    pub fn at_home_under(robot: &Robot, params: PlantParams, tensions: &DVector<f64>) -> Plant {
        let m = robot.cable_count();
        let home = robot.home.clone();
        let (p, angles) = spatial_pose(robot.motion, &home);
        let rotation = rotation_matrix(&angles);
        let lengths = cable_lengths(robot, &home);
        let pulleys = pulleys_of(robot, &params.hardware, p, &rotation);
        // The length from the pulley's entry: the wrap and the span.
        let wrapped = DVector::from_fn(m, |i, _| {
            pulleys.get(i).map_or(0.0, |pulley| {
                pulley.exit(p + rotation * robot.cables[i].platform).wrapped
            })
        });
        // t = EA (l − L) / L  ⇒  L = l / (1 + t / EA).
        let unstretched = DVector::from_fn(m, |i, _| {
            (lengths[i] + wrapped[i]) / (1.0 + tensions[i] / params.cable_stiffness)
        });
        let home_com = p + rotation * robot.center_of_mass;
        let reach = lengths.iter().fold(0.0_f64, |a, &l| a.max(l));
        // The biases from a stream of their own: the noise's stays as it was.
        let mut biases = Noise::new(params.seed ^ 0x5EED_B1A5);
        let pin_bias =
            DVector::from_fn(m, |_, _| params.hardware.load_pin_bias * biases.gaussian());
        // The drives' integrators hold the load at rest: k_i ∫e = −(r/G) τ.
        let per_radian = robot.drives.length_per_motor_radian();
        let drive_integral = match params.hardware.drive {
            Some(d) => tensions.map(|t| -per_radian * t / drive_gains(&d, &params).1),
            None => DVector::zeros(m),
        };
        let frame = robot
            .cables
            .iter()
            .flat_map(|a| robot.cables.iter().map(move |b| (a.frame - b.frame).norm()))
            .fold(0.0_f64, f64::max);
        Plant {
            home_com,
            escape_distance: frame + 10.0 * reach + 1.0,
            diverged_at: None,
            state: State {
                com: home_com,
                rotation,
                velocity: Vector3::zeros(),
                omega: Vector3::zeros(),
                motor_angle: DVector::zeros(m),
                motor_velocity: DVector::zeros(m),
                drive_integral,
                branch_stress: DMatrix::zeros(m, MAX_BRANCHES),
            },
            unstretched_at_zero: unstretched,
            commands: DVector::zeros(m),
            time: 0.0,
            last_encoder: DVector::zeros(m),
            encoder_velocity: DVector::zeros(m),
            rng: Noise::new(params.seed),
            pulleys,
            pending: VecDeque::new(),
            filtered_tensions: tensions.clone(),
            pin_bias,
            robot: robot.clone(),
            params,
            added_mass: 0.0,
            ramps: Vec::new(),
            payload_now: 0.0,
        }
    }

    /// When and why the simulation stopped being meaningful: the state went
    /// non-finite, or the platform left every cable's reach (see
    /// [`Divergence`]). None while it is sound.
    pub fn diverged(&self) -> Option<(f64, Divergence)> {
        self.diverged_at
    }

    fn divergence(&self) -> Option<Divergence> {
        if !self.state.is_finite() {
            return Some(Divergence::NonFinite);
        }
        // A platform farther from home than the frame is wide plus ten times
        // the longest cable has broken away: no tension pulls it back.
        let away = (self.state.com - self.home_com).norm();
        (away > self.escape_distance).then_some(Divergence::Escaped)
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The robot the plant is built from (its own description).
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Add `mass` kg at the centre of mass (negative removes); the controller is not told.
    pub fn add_payload(&mut self, mass: f64) {
        self.add_payload_over(mass, 0.0);
    }

    /// Add `mass` kg linearly over the next `ramp` s, as a payload does when a
    /// sling takes up its weight (0: at once). The mass comes on at rest
    /// relative to the platform; the controller is not told.
    pub fn add_payload_over(&mut self, mass: f64, ramp: f64) {
        if ramp > 0.0 {
            self.ramps.push((self.time, ramp, mass));
        } else {
            self.added_mass = (self.added_mass + mass).max(-0.9 * self.robot.mass);
        }
    }

    /// The payload mass on the platform now, kg.
    pub fn payload_mass(&self) -> f64 {
        self.payload_mass_at(self.time)
    }

    fn payload_mass_at(&self, t: f64) -> f64 {
        let ramping: f64 = self
            .ramps
            .iter()
            .map(|&(start, ramp, mass)| mass * ((t - start) / ramp).clamp(0.0, 1.0))
            .sum();
        (self.added_mass + ramping).max(-0.9 * self.robot.mass)
    }

    /// Set the motor velocity commands, rad/s (held until the next call):
    /// they act after the hardware's delay ([`Hardware::delay`]).
    pub fn command_motor_velocities(&mut self, commands: &DVector<f64>) {
        let vmax = self.robot.drives.max_motor_velocity;
        let commands = commands.map(|c| {
            if c.is_finite() {
                c.clamp(-vmax, vmax)
            } else {
                0.0
            }
        });
        let delay = self.params.hardware.delay(self.robot.mpc.dt);
        if delay > 0.0 {
            self.pending.push_back((self.time + delay, commands));
        } else {
            self.commands = commands;
        }
    }

    /// The commands whose delay is over by `t` take effect (rounded to the
    /// nearest integration step: `advance` calls this at each step's start).
    fn apply_pending(&mut self, t: f64, h: f64) {
        while let Some((at, _)) = self.pending.front() {
            if *at > t + 0.5 * h {
                break;
            }
            if let Some((_, c)) = self.pending.pop_front() {
                self.commands = c;
            }
        }
    }

    /// Integrate for `duration` s, then update the velocity estimate of the
    /// encoders. Once the plant has [`diverged`](Self::diverged) it no
    /// longer moves: time goes on, the state stays where it failed.
    pub fn advance(&mut self, duration: f64) {
        let h = self.params.integration_step;
        let steps = (duration / h).round().clamp(1.0, MAX_SUBSTEPS as f64) as usize;
        let h = duration / steps as f64;
        let filter = self.params.hardware.load_pin_filter;
        // The amplifiers' first-order filter, discretised exactly per step.
        let blend = if filter > 0.0 {
            1.0 - (-h / filter).exp()
        } else {
            1.0
        };
        for i in 0..steps {
            if self.diverged_at.is_some() {
                break;
            }
            let t = self.time + i as f64 * h;
            self.apply_pending(t, h);
            self.payload_now = self.payload_mass_at(t);
            self.rk4(h);
            if let Some(why) = self.divergence() {
                self.diverged_at = Some((self.time + (i + 1) as f64 * h, why));
            }
            if blend < 1.0 {
                let now = self.tensions();
                self.filtered_tensions += (now - &self.filtered_tensions) * blend;
            }
        }
        self.time += duration;
        let encoder = self.encoder();
        self.encoder_velocity = (&encoder - &self.last_encoder) / duration;
        self.last_encoder = encoder;
    }

    fn encoder(&self) -> DVector<f64> {
        let resolution = 2.0 * std::f64::consts::PI / self.params.encoder_counts_per_revolution;
        self.state
            .motor_angle
            .map(|a| (a / resolution).round() * resolution)
    }

    /// What the sensors report now: the load pins through their filter,
    /// with their bias and noise.
    pub fn sensors(&mut self) -> SensorReadings {
        let tensions = if self.params.hardware.load_pin_filter > 0.0 {
            &self.filtered_tensions + &self.pin_bias
        } else {
            self.tensions() + &self.pin_bias
        };
        let noise = self.params.load_pin_noise;
        SensorReadings {
            motor_positions: self.encoder(),
            motor_velocities: self.encoder_velocity.clone(),
            tensions: tensions.map(|t| t + noise * self.rng.gaussian()),
        }
    }

    /// The true pose (n values, the description's convention).
    pub fn pose(&self) -> DVector<f64> {
        let r = &self.state.rotation;
        let p = self.state.com - r * self.robot.center_of_mass;
        let angles = angles_from_matrix(r);
        match self.robot.motion {
            Motion::Planar => DVector::from_vec(vec![p[0], p[1], angles[2]]),
            Motion::Spatial => {
                DVector::from_vec(vec![p[0], p[1], p[2], angles[0], angles[1], angles[2]])
            }
        }
    }

    /// The true cable tensions, N.
    pub fn tensions(&self) -> DVector<f64> {
        self.cable_forces(&self.state).0
    }

    /// The true geometric cable length rates l̇ = −u·(v + ω × r), m/s.
    pub fn length_rates(&self) -> DVector<f64> {
        let s = &self.state;
        let p = s.com - s.rotation * self.robot.center_of_mass;
        DVector::from_iterator(
            self.robot.cable_count(),
            self.robot.cables.iter().enumerate().map(|(i, cable)| {
                let attachment = p + s.rotation * cable.platform;
                let (_, unit) = self.drawing(i, attachment);
                -unit.dot(&(s.velocity + s.omega.cross(&(attachment - s.com))))
            }),
        )
    }

    /// The true motor velocities, rad/s.
    pub fn motor_velocities(&self) -> &DVector<f64> {
        &self.state.motor_velocity
    }

    /// The true motor angles, rad.
    pub fn motor_angles(&self) -> &DVector<f64> {
        &self.state.motor_angle
    }
}

/// The pulleys of `robot` at the pose (p, R) (none when the radius is 0).
fn pulleys_of(
    robot: &Robot,
    hardware: &Hardware,
    p: Vector3<f64>,
    r: &Matrix3<f64>,
) -> Vec<Pulley> {
    if hardware.pulley_radius <= 0.0 {
        return Vec::new();
    }
    let m = robot.cable_count().max(1) as f64;
    let centre = robot.cables.iter().map(|c| c.frame).sum::<Vector3<f64>>() / m;
    robot
        .cables
        .iter()
        .map(|c| {
            let b = p + r * c.platform;
            let axis = pulley::default_axis(c.frame, b, centre);
            Pulley::through(c.frame, b, axis, hardware.pulley_radius)
        })
        .collect()
}

#[cfg(test)]
mod tests;
