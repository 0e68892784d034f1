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

use cdpr_reference::distribution::centred_tensions;
use cdpr_reference::kinematics::{cable_lengths, spatial_pose};
use cdpr_reference::length_model::LengthModel;
use cdpr_reference::robot::{Motion, Robot};
use cdpr_reference::rotation::{angles_from_matrix, rotation_matrix, skew};
use nalgebra::{DVector, Matrix3, Vector3};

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
        }
    }
}

impl PlantParams {
    /// The defaults with the cable model the controller of `robot` assumes
    /// (its EA and damping, derived or given): the plant of the tests that
    /// check a tuning rather than its robustness to model error.
    /// The step is the default unless the cables are so stiff that the plant
    /// needs a shorter one ([`crate::integration::automatic_step`]).
    pub fn nominal(robot: &cdpr_reference::robot::Robot) -> PlantParams {
        let d = PlantParams::default();
        let mut params = PlantParams {
            cable_stiffness: robot.drives.cable_stiffness.unwrap_or(d.cable_stiffness),
            cable_damping: robot.drives.cable_damping.unwrap_or(d.cable_damping),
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
}

#[derive(Clone, Debug)]
struct Derivative {
    com: Vector3<f64>,
    rotation: Matrix3<f64>,
    velocity: Vector3<f64>,
    omega: Vector3<f64>,
    motor_angle: DVector<f64>,
    motor_velocity: DVector<f64>,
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
        // t = EA (l − L) / L  ⇒  L = l / (1 + t / EA).
        let unstretched = DVector::from_fn(m, |i, _| {
            lengths[i] / (1.0 + tensions[i] / params.cable_stiffness)
        });
        let home_com = p + rotation * robot.center_of_mass;
        let reach = lengths.iter().fold(0.0_f64, |a, &l| a.max(l));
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
            },
            unstretched_at_zero: unstretched,
            commands: DVector::zeros(m),
            time: 0.0,
            last_encoder: DVector::zeros(m),
            encoder_velocity: DVector::zeros(m),
            rng: Noise::new(params.seed),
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

    /// Set the motor velocity commands, rad/s (held until the next call).
    pub fn command_motor_velocities(&mut self, commands: &DVector<f64>) {
        let vmax = self.robot.drives.max_motor_velocity;
        self.commands = commands.map(|c| {
            if c.is_finite() {
                c.clamp(-vmax, vmax)
            } else {
                0.0
            }
        });
    }

    /// Integrate for `duration` s, then update the velocity estimate of the
    /// encoders. Once the plant has [`diverged`](Self::diverged) it no
    /// longer moves: time goes on, the state stays where it failed.
    pub fn advance(&mut self, duration: f64) {
        let h = self.params.integration_step;
        let steps = (duration / h).round().clamp(1.0, MAX_SUBSTEPS as f64) as usize;
        let h = duration / steps as f64;
        for i in 0..steps {
            if self.diverged_at.is_some() {
                break;
            }
            self.payload_now = self.payload_mass_at(self.time + i as f64 * h);
            self.rk4(h);
            if let Some(why) = self.divergence() {
                self.diverged_at = Some((self.time + (i + 1) as f64 * h, why));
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

    /// The plant's dynamic state as one vector, for linearisation
    /// ([`crate::stability`]): the centre of mass, the roll-pitch-yaw angles,
    /// the velocity and the angular velocity (planar robots: the in-plane
    /// components only), then per cable the motor angle, the motor velocity
    /// and the encoders' velocity estimate of the last period.
    pub fn state_vector(&self) -> DVector<f64> {
        let s = &self.state;
        let angles = angles_from_matrix(&s.rotation);
        let mut v: Vec<f64> = match self.robot.motion {
            Motion::Spatial => [s.com, angles, s.velocity, s.omega]
                .iter()
                .flat_map(|x| x.iter().copied())
                .collect(),
            Motion::Planar => vec![
                s.com[0],
                s.com[1],
                angles[2],
                s.velocity[0],
                s.velocity[1],
                s.omega[2],
            ],
        };
        v.extend(s.motor_angle.iter());
        v.extend(s.motor_velocity.iter());
        v.extend(self.encoder_velocity.iter());
        DVector::from_vec(v)
    }

    /// Set the state [`Plant::state_vector`] returns (a vector of another
    /// length is ignored); the encoders then read the new motor angles.
    pub fn set_state_vector(&mut self, v: &DVector<f64>) {
        let m = self.robot.cable_count();
        let rigid = 2 * self.robot.dof();
        if v.len() != rigid + 3 * m {
            return;
        }
        let s = &mut self.state;
        match self.robot.motion {
            Motion::Spatial => {
                s.com = Vector3::new(v[0], v[1], v[2]);
                s.rotation = rotation_matrix(&Vector3::new(v[3], v[4], v[5]));
                s.velocity = Vector3::new(v[6], v[7], v[8]);
                s.omega = Vector3::new(v[9], v[10], v[11]);
            }
            Motion::Planar => {
                s.com = Vector3::new(v[0], v[1], s.com[2]);
                s.rotation = rotation_matrix(&Vector3::new(0.0, 0.0, v[2]));
                s.velocity = Vector3::new(v[3], v[4], 0.0);
                s.omega = Vector3::new(0.0, 0.0, v[5]);
            }
        }
        s.motor_angle.copy_from(&v.rows(rigid, m));
        s.motor_velocity.copy_from(&v.rows(rigid + m, m));
        self.encoder_velocity.copy_from(&v.rows(rigid + 2 * m, m));
        self.last_encoder = self.encoder();
    }

    /// What the sensors report now.
    pub fn sensors(&mut self) -> SensorReadings {
        let tensions = self.tensions();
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
            self.robot.cables.iter().map(|cable| {
                let attachment = p + s.rotation * cable.platform;
                let unit = (cable.frame - attachment).normalize();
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

    /// Tensions and the unit vectors and lever arms (about the centre of mass).
    fn cable_forces(&self, s: &State) -> (DVector<f64>, Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let robot = &self.robot;
        let m = robot.cable_count();
        let per_radian = robot.drives.length_per_motor_radian();
        let p = s.com - s.rotation * robot.center_of_mass;
        let mut tensions = DVector::zeros(m);
        let mut units = Vec::with_capacity(m);
        let mut arms = Vec::with_capacity(m);
        for (i, cable) in robot.cables.iter().enumerate() {
            let attachment = p + s.rotation * cable.platform;
            let vector = cable.frame - attachment;
            let length = vector.norm().max(1e-12);
            let unit = vector / length;
            let arm = attachment - s.com;
            let point_velocity = s.velocity + s.omega.cross(&arm);
            let length_rate = -unit.dot(&point_velocity);
            let unstretched =
                (self.unstretched_at_zero[i] + per_radian * s.motor_angle[i]).max(1e-6);
            let unstretched_rate = per_radian * s.motor_velocity[i];
            if length > unstretched {
                let elastic = self.params.cable_stiffness * (length - unstretched) / unstretched;
                let damping = self.params.cable_damping * (length_rate - unstretched_rate);
                tensions[i] = (elastic + damping).max(0.0);
            }
            units.push(unit);
            arms.push(arm);
        }
        (tensions, units, arms)
    }

    fn derivative(&self, s: &State) -> Derivative {
        let robot = &self.robot;
        let mass = robot.mass + self.payload_now;
        let (tensions, units, arms) = self.cable_forces(s);
        let mut force = robot.gravity * mass;
        let mut moment = Vector3::zeros();
        for i in 0..robot.cable_count() {
            let f = units[i] * tensions[i];
            force += f;
            moment += arms[i].cross(&f);
        }
        let inertia_world = s.rotation * robot.inertia * s.rotation.transpose();
        let gyroscopic = s.omega.cross(&(inertia_world * s.omega));
        let mut accel = force / mass;
        let mut alpha = match robot.motion {
            Motion::Spatial => inertia_world
                .try_inverse()
                .map_or_else(Vector3::zeros, |inv| inv * (moment - gyroscopic)),
            Motion::Planar => Vector3::new(0.0, 0.0, moment[2] / robot.inertia[(2, 2)]),
        };
        if robot.motion == Motion::Planar {
            accel[2] = 0.0;
            alpha[0] = 0.0;
            alpha[1] = 0.0;
        }
        let vmax = robot.drives.max_motor_velocity;
        let amax = self.params.max_motor_acceleration;
        let tau = self.params.winch_time_constant.max(1e-6);
        let motor_accel = DVector::from_fn(robot.cable_count(), |i, _| {
            let target = self.commands[i].clamp(-vmax, vmax);
            ((target - s.motor_velocity[i]) / tau).clamp(-amax, amax)
        });
        Derivative {
            com: s.velocity,
            rotation: skew(&s.omega) * s.rotation,
            velocity: accel,
            omega: alpha,
            motor_angle: s.motor_velocity.clone(),
            motor_velocity: motor_accel,
        }
    }

    /// ∂ẏ/∂y of the continuous dynamics at the current state and commands,
    /// by central differences, in local coordinates y = [centre of mass,
    /// rotation increment δθ (R = exp([δθ]×) R₀), velocity, angular velocity,
    /// motor angles, motor velocities]: the eigenvalues of this matrix are
    /// the rates RK4 has to follow ([`crate::integration`]).
    pub fn rate_jacobian(&self) -> nalgebra::DMatrix<f64> {
        let m = self.robot.cable_count();
        let size = 12 + 2 * m;
        let rates = |s: &State| -> DVector<f64> {
            let d = self.derivative(s);
            let mut v = Vec::with_capacity(size);
            v.extend(d.com.iter());
            // δθ̇ = ω at the linearisation point (R' = [ω]× R).
            v.extend(s.omega.iter());
            v.extend(d.velocity.iter());
            v.extend(d.omega.iter());
            v.extend(d.motor_angle.iter());
            v.extend(d.motor_velocity.iter());
            DVector::from_vec(v)
        };
        let perturbed = |k: usize, e: f64| -> State {
            let mut s = self.state.clone();
            match k {
                0..=2 => s.com[k] += e,
                3..=5 => {
                    let mut axis = Vector3::zeros();
                    axis[k - 3] = e;
                    s.rotation = nalgebra::Rotation3::new(axis).matrix() * s.rotation;
                }
                6..=8 => s.velocity[k - 6] += e,
                9..=11 => s.omega[k - 9] += e,
                _ if k < 12 + m => s.motor_angle[k - 12] += e,
                _ => s.motor_velocity[k - 12 - m] += e,
            }
            s
        };
        let mut jacobian = nalgebra::DMatrix::zeros(size, size);
        for k in 0..size {
            let e = 1e-7;
            let column = (rates(&perturbed(k, e)) - rates(&perturbed(k, -e))) / (2.0 * e);
            jacobian.set_column(k, &column);
        }
        jacobian
    }

    fn rk4(&mut self, h: f64) {
        let s0 = self.state.clone();
        let k1 = self.derivative(&s0);
        let s1 = offset(&s0, &k1, h / 2.0);
        let k2 = self.derivative(&s1);
        let s2 = offset(&s0, &k2, h / 2.0);
        let k3 = self.derivative(&s2);
        let s3 = offset(&s0, &k3, h);
        let k4 = self.derivative(&s3);
        let combine = |a: &Derivative, b: &Derivative, c: &Derivative, d: &Derivative| Derivative {
            com: (a.com + 2.0 * b.com + 2.0 * c.com + d.com) / 6.0,
            rotation: (a.rotation + 2.0 * b.rotation + 2.0 * c.rotation + d.rotation) / 6.0,
            velocity: (a.velocity + 2.0 * b.velocity + 2.0 * c.velocity + d.velocity) / 6.0,
            omega: (a.omega + 2.0 * b.omega + 2.0 * c.omega + d.omega) / 6.0,
            motor_angle: (&a.motor_angle
                + 2.0 * &b.motor_angle
                + 2.0 * &c.motor_angle
                + &d.motor_angle)
                / 6.0,
            motor_velocity: (&a.motor_velocity
                + 2.0 * &b.motor_velocity
                + 2.0 * &c.motor_velocity
                + &d.motor_velocity)
                / 6.0,
        };
        let mut next = offset(&s0, &combine(&k1, &k2, &k3, &k4), h);
        if !next.is_finite() {
            // Kept as it is: `diverged` reports it and `advance` stops.
            self.state = next;
            return;
        }
        next.rotation = orthonormalised(&next.rotation);
        self.state = next;
    }
}

/// Most Newton iterations of the re-orthonormalisation: one RK4 step moves
/// R off SO(3) by rounding-level amounts, which one iteration removes (the
/// iteration converges quadratically); the bound only matters for a matrix
/// far from a rotation.
const ORTHONORMALISATION_ITERATIONS: usize = 8;

/// The rotation nearest `r` (the orthogonal factor of its polar
/// decomposition), by Newton's iteration X ← (X + X⁻ᵀ)/2, bounded.
///
/// Not nalgebra's `Rotation3::renormalize`: it calls `from_matrix_eps` with
/// `max_iter = 0`, which nalgebra reads as "until converged", and that
/// function's inner perturbation loop has no bound either, so a matrix with
/// non-finite or huge entries spun forever. A matrix that is not invertible
/// with a positive determinant is returned as NaN, which the plant then
/// reports as diverged.
fn orthonormalised(r: &Matrix3<f64>) -> Matrix3<f64> {
    let mut x = *r;
    for _ in 0..ORTHONORMALISATION_ITERATIONS {
        let det = x.determinant();
        let inverse = match x.try_inverse() {
            Some(inv) if det > 0.0 && det.is_finite() => inv,
            _ => return Matrix3::from_element(f64::NAN),
        };
        let next = (x + inverse.transpose()) * 0.5;
        let change = (next - x).amax();
        x = next;
        if change <= 4.0 * f64::EPSILON {
            break;
        }
    }
    x
}

impl State {
    fn is_finite(&self) -> bool {
        self.com.iter().all(|v| v.is_finite())
            && self.rotation.iter().all(|v| v.is_finite())
            && self.velocity.iter().all(|v| v.is_finite())
            && self.omega.iter().all(|v| v.is_finite())
            && self.motor_angle.iter().all(|v| v.is_finite())
            && self.motor_velocity.iter().all(|v| v.is_finite())
    }
}

fn offset(s: &State, d: &Derivative, h: f64) -> State {
    State {
        com: s.com + d.com * h,
        rotation: s.rotation + d.rotation * h,
        velocity: s.velocity + d.velocity * h,
        omega: s.omega + d.omega * h,
        motor_angle: &s.motor_angle + &d.motor_angle * h,
        motor_velocity: &s.motor_velocity + &d.motor_velocity * h,
    }
}

/// A small deterministic Gaussian source (xorshift64* and Box-Muller), so the
/// plant needs no random-number crate and every run reproduces.
#[derive(Clone, Debug)]
struct Noise {
    state: u64,
}

impl Noise {
    fn new(seed: u64) -> Self {
        Noise {
            state: seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        let bits = self.state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        (bits as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn gaussian(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cdpr_reference::examples::planar_robot;

    #[test]
    fn rests_at_home_without_commands() {
        let robot = planar_robot();
        let mut plant = Plant::at_home(&robot, PlantParams::default());
        let start = plant.tensions();
        plant.advance(1.0);
        let drift = (plant.pose() - &robot.home).amax();
        assert!(drift < 1e-6, "drifted {drift:e}");
        assert!((plant.tensions() - start).amax() < 1e-3);
    }

    #[test]
    fn orthonormalisation_is_bounded_and_exact() {
        let r = rotation_matrix(&Vector3::new(0.3, -0.2, 1.1));
        let drifted = r + Matrix3::from_fn(|i, j| 1e-9 * (i as f64 - j as f64 + 0.5));
        let q = orthonormalised(&drifted);
        assert!((q.transpose() * q - Matrix3::identity()).amax() < 1e-15);
        assert!((q - r).amax() < 1e-8);
        assert!((orthonormalised(&r) - r).amax() < 1e-15);
        // Matrices that are no rotation at all end at once, as NaN.
        for bad in [
            Matrix3::from_element(f64::NAN),
            Matrix3::from_element(f64::INFINITY),
            Matrix3::from_element(1e300),
            Matrix3::zeros(),
            -Matrix3::identity(),
        ] {
            assert!(orthonormalised(&bad).iter().all(|v| v.is_nan()), "{bad}");
        }
    }

    #[test]
    fn a_state_that_blows_up_stops_the_plant_and_says_when() {
        let robot = planar_robot();
        // A steel-like cable the 10 ms step cannot follow: RK4 is unstable.
        let params = PlantParams {
            cable_stiffness: 1e10,
            integration_step: 0.01,
            ..PlantParams::default()
        };
        let mut plant = Plant::at_home(&robot, params);
        let mut commands = DVector::zeros(robot.cable_count());
        commands[0] = 1.0;
        plant.command_motor_velocities(&commands);
        for _ in 0..200 {
            plant.advance(0.01);
        }
        // It flies off (or overflows) within a few steps; whichever is seen first.
        let (at, why) = plant.diverged().expect("diverged");
        assert!(matches!(why, Divergence::NonFinite | Divergence::Escaped));
        assert!(at > 0.0 && at <= 2.0, "{at}");
        // Time goes on, the state stays where it failed.
        assert!((plant.time() - 2.0).abs() < 1e-9);
    }

    #[test]
    fn a_slack_cable_does_not_push() {
        let robot = planar_robot();
        let mut plant = Plant::at_home(&robot, PlantParams::default());
        // Pay out cable 0 by 30 cm: it goes slack, the others hold the platform.
        let mut commands = DVector::zeros(robot.cable_count());
        commands[0] = 0.3 / robot.drives.length_per_motor_radian() / 0.1;
        plant.command_motor_velocities(&commands);
        plant.advance(0.1);
        plant.command_motor_velocities(&DVector::zeros(robot.cable_count()));
        plant.advance(0.5);
        assert_eq!(plant.tensions()[0], 0.0);
        assert!(plant.tensions().iter().all(|t| *t >= 0.0));
    }
}
