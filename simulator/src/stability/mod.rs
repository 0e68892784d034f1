//! Closed-loop stability, before anything runs: the loop linearised about
//! a held pose, and its eigenvalues.
//!
//! Without active bounds the MPC's law is affine in its inputs, and so is
//! everything else of one control period near an equilibrium: the
//! platform on its elastic cables, the winches' lag, the encoders' velocity
//! estimate, forward kinematics, the stretch and disturbance estimates, the
//! QP, the tension loop. With x the state of the plant
//! ([`Plant::state_vector`]) and of the controller
//! ([`Controller::state_vector`]), one period is a map x_{k+1} = Φ(x_k),
//! and about its equilibrium x* (the pose held, the tensions settled)
//!
//! ```text
//! δx_{k+1} ≈ J δx_k,     J = ∂Φ/∂x (x*),     J_{:,j} = (Φ(x* + h_j e_j) − Φ(x* − h_j e_j)) / (2 h_j)
//! ```
//!
//! J is computed by central differences of the very loop the simulator
//! runs (the reference controller, the nominal plant without noise or
//! encoder quantisation, Y_d holding the pose), so the analysis and the
//! simulator cannot disagree about the model. Bounds active at x* stay
//! active for perturbations this small, so J is the loop's Jacobian with
//! those tensions at their limits.
//!
//! The loop is locally stable when the spectral radius ρ(J) < 1. Each
//! eigenvalue λ of a mode maps to s = ln(λ)/Δt, its damping ratio
//! ζ = −Re(s)/|s| and frequency |Im(s)|/2π. The redundant cables' internal
//! force mode decays through K_U alone (λ = 1/(1 + K_U/k_Δu), close to 1),
//! which is why ρ close to 1 is not in itself a warning: a lightly damped
//! *oscillation* (ζ < [`LIGHT_DAMPING`]) is.
//!
//! **Stable** means ρ < 2^(Δt / [`DRIFT_DOUBLING_S`]): a real mode that grows
//! slower than doubling in a minute (ρ = 1.00003 on CoGiRo's geometry at
//! 728 kg, doubling in 4 min) is a drift that the disturbance estimate and
//! an operator see long before it matters, and within what the finite
//! differences resolve near 1; anything faster is unstable.

use crate::plant::{Plant, PlantParams, Pretension};
use crate::workspace;
use cdpr_reference::controller::{Controller, Measurements, StepStatus};
use cdpr_reference::length_model::LengthModel;
use cdpr_reference::prediction::hold_reference;
use cdpr_reference::robot::Robot;
use nalgebra::{Complex, DMatrix, DVector, Schur};

mod remedies;

pub use remedies::{remedies, Remedy};

/// Damping ratio below which an oscillatory mode counts as near-unstable.
pub const LIGHT_DAMPING: f64 = 0.05;
/// A mode growing slower than doubling in this many seconds counts as a drift.
pub const DRIFT_DOUBLING_S: f64 = 60.0;
/// Control periods the loop holds a pose before it is linearised.
const SETTLE_PERIODS: usize = 300;
/// Control periods of the unconstrained law before it is linearised.
const UNCONSTRAINED_PERIODS: usize = 50;

/// Periods at the end of the unconstrained ones in which a motor at its
/// velocity limit makes the loop nonlinear (see [`margin_at`]).
const SATURATION_PERIODS: usize = 10;

/// The loop's eigenvalues about one held pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Margin {
    /// The pose held.
    pub pose: DVector<f64>,
    /// ρ(J): below 1 is stable.
    pub spectral_radius: f64,
    /// The least damping ratio of an oscillatory mode (1 with none).
    pub min_damping: f64,
    /// That mode's frequency, Hz.
    pub min_damping_hz: f64,
    /// What dominates the mode of largest |λ| ([`describe_state`]).
    pub dominant: String,
    /// The state's size.
    pub states: usize,
    /// The control period, s (what ρ is per).
    pub period: f64,
}

impl Margin {
    /// ρ < 2^(Δt / [`DRIFT_DOUBLING_S`]) (module docs).
    pub fn stable(&self) -> bool {
        self.spectral_radius < 2f64.powf(self.period / DRIFT_DOUBLING_S)
    }
    /// Stable and every oscillation damped at least [`LIGHT_DAMPING`].
    pub fn well_damped(&self) -> bool {
        self.stable() && self.min_damping >= LIGHT_DAMPING
    }
}

/// The nominal plant of the analysis: `params` without noise or quantisation.
fn noiseless(params: &PlantParams) -> PlantParams {
    PlantParams {
        load_pin_noise: 0.0,
        encoder_counts_per_revolution: 1e15,
        pretension: Pretension::LeastTension,
        ..params.clone()
    }
}

/// The closed loop holding one pose: a plant, a controller, the calibration.
struct Loop {
    robot: Robot,
    plant: Plant,
    controller: Controller,
    calibration: DVector<f64>,
    reference: DVector<f64>,
    /// The last period commanded a motor at its velocity limit.
    saturated: bool,
    /// The last period's step held instead of controlling (a fault status).
    faulted: Option<StepStatus>,
}

impl Loop {
    /// `controller_robot` holding `pose` on the plant of `plant_robot`:
    /// both built at that pose as if it were home (the encoders calibrated there).
    fn at(
        controller_robot: &Robot,
        plant_robot: &Robot,
        params: &PlantParams,
        pose: &DVector<f64>,
    ) -> Loop {
        let mut robot = controller_robot.clone();
        robot.home = pose.clone();
        let mut plant_model = plant_robot.clone();
        plant_model.home = pose.clone();
        let mut plant = Plant::at_home(&plant_model, noiseless(params));
        let sensors = plant.sensors();
        let expected =
            LengthModel::new(&robot).motor_positions_under(&robot, pose, &sensors.tensions);
        let calibration = &sensors.motor_positions - expected;
        let reference = hold_reference(&robot, pose);
        Loop {
            controller: Controller::new(robot.clone()),
            robot,
            plant,
            calibration,
            reference,
            saturated: false,
            faulted: None,
        }
    }

    fn period(&mut self) {
        let sensors = self.plant.sensors();
        let out = self.controller.step(
            &Measurements {
                motor_positions: &sensors.motor_positions - &self.calibration,
                motor_velocities: sensors.motor_velocities,
                tensions: sensors.tensions,
            },
            &self.reference,
        );
        let limit = self.robot.drives.max_motor_velocity;
        self.faulted = match out.diagnostics.status {
            StepStatus::Ok | StepStatus::QpIterationLimit => None,
            fault => Some(fault),
        };
        self.saturated = out
            .motor_velocity_commands
            .iter()
            .any(|v| v.abs() >= (1.0 - 1e-9) * limit);
        self.plant
            .command_motor_velocities(&out.motor_velocity_commands);
        self.plant.advance(self.robot.mpc.dt);
    }

    fn state(&self) -> DVector<f64> {
        let p = self.plant.state_vector();
        let c = self.controller.state_vector();
        DVector::from_iterator(p.len() + c.len(), p.iter().chain(c.iter()).copied())
    }

    fn set_state(&mut self, x: &DVector<f64>) {
        let np = self.plant.state_vector().len();
        self.plant.set_state_vector(&x.rows(0, np).into_owned());
        self.controller
            .set_state_vector(&x.rows(np, x.len() - np).into_owned());
    }
}

/// The finite-difference step of each state: 1e-6 of its scale (m, rad,
/// m/s; motor radians of 1 m of cable; the tension range for tensions).
fn steps(robot: &Robot, plant_states: usize, total: usize) -> DVector<f64> {
    let m = robot.cable_count();
    let rigid = 2 * robot.dof();
    let motor = 1.0 / robot.drives.length_per_motor_radian();
    let tension = robot.tension_max - robot.tension_min;
    // The controller's states in `describe_state`'s order: the integral
    // (N s), the corrections in flight (m/s), the previous set-point and
    // the stretch filter (N), then m/s and m/s², and last the relaxation's
    // σ and tensions (N).
    let in_flight = m * cdpr_reference::delay_compensation::tension_loop_weights(robot).len();
    let relaxation_from = match robot.drives.cable_relaxation {
        Some(_) => total.saturating_sub(2 * m),
        None => total,
    };
    DVector::from_fn(total, |j, _| {
        let scale = if j >= relaxation_from {
            tension
        } else if j < rigid {
            1.0
        } else if j < plant_states {
            motor
        } else if j < plant_states + m {
            tension
        } else if j < plant_states + m + in_flight {
            1.0
        } else if j < plant_states + 3 * m + in_flight {
            tension
        } else {
            1.0
        };
        1e-6 * scale
    })
}

/// Which state a vector index names, for messages.
pub fn describe_state(robot: &Robot, plant_states: usize, index: usize) -> String {
    let n = robot.dof();
    let m = robot.cable_count();
    let rigid = 2 * n;
    let pose_names = robot.motion.pose_names();
    if index < n {
        format!("platform {}", pose_names[index])
    } else if index < rigid {
        format!("platform {} rate", pose_names[index - n])
    } else if index < plant_states {
        let k = index - rigid;
        match ["motor angle", "motor velocity", "encoder velocity"].get(k / m.max(1)) {
            Some(what) => format!("cable {} {what}", k % m.max(1)),
            // The hardware effects' states (commands in flight, filters, drives, creep).
            None => format!("plant hardware state {}", k - 3 * m),
        }
    } else {
        let k = index - plant_states;
        let has_elastic =
            robot.drives.cable_stiffness.is_some() && robot.drives.cable_damping.is_some();
        let in_flight = cdpr_reference::delay_compensation::tension_loop_weights(robot).len();
        let mut parts: Vec<(&str, usize)> = vec![
            ("tension-loop integral", m),
            ("tension-loop correction in flight", m * in_flight),
            ("previous set-point", m),
        ];
        if has_elastic {
            parts.push(("stretch filter", m));
        }
        parts.push(("disturbance estimate", n));
        parts.push(("last twist", n));
        parts.push(("last acceleration", n));
        if robot.drives.cable_relaxation.is_some() {
            parts.push(("relaxation σ", m));
            parts.push(("relaxation's last tension", m));
        }
        let mut at = 0;
        for (name, len) in parts {
            if k < at + len {
                return format!("{name} [{}]", k - at);
            }
            at += len;
        }
        format!("controller state {k}")
    }
}

/// The loop's margin holding `pose`, for the controller of `robot` on the
/// plant of `plant_robot` with `params`; None when the loop cannot even be
/// linearised there (a perturbed period faulted, so the loop is not smooth).
pub fn margin_at(
    robot: &Robot,
    plant_robot: &Robot,
    params: &PlantParams,
    pose: &DVector<f64>,
) -> Option<Margin> {
    let mut lp = Loop::at(robot, plant_robot, params, pose);
    for _ in 0..SETTLE_PERIODS {
        lp.period();
        if lp.plant.diverged().is_some() {
            return Some(unstable(robot, pose, "the loop diverged while settling"));
        }
    }
    // The law without bounds (see the module docs), and the transient of
    // its first set-points let pass.
    lp.controller.unconstrained_law(true);
    // Only the last periods count: the transient of the first unconstrained
    // set-points may touch the limit once and settle.
    let mut saturated = false;
    let (mut faults, mut fault) = (0, None);
    for k in 0..UNCONSTRAINED_PERIODS {
        lp.period();
        let last = k + SATURATION_PERIODS >= UNCONSTRAINED_PERIODS;
        saturated |= lp.saturated && last;
        if let (Some(status), true) = (lp.faulted, last) {
            faults += 1;
            fault = Some(status);
        }
    }
    // At the motors' velocity limit the loop is not linear: its finite
    // differences see the clamp's zero slope and call a limit cycle stable
    // (a tension loop at 80 times its derived gain did exactly that).
    if saturated {
        return Some(unstable(
            robot,
            pose,
            "the motors at their velocity limit (a limit cycle)",
        ));
    }
    // A step that fails holds its set-point: what the finite differences
    // would see is the open loop, not the controller (kntu_planar at 2 ms
    // with 1 % of its velocity weights was called well damped at a pose
    // where its forward kinematics failed every period).
    if let Some(status) = fault {
        return Some(unstable(
            robot,
            pose,
            &format!("the controller's step fails there ({status:?} in {faults} of the last {SATURATION_PERIODS} periods): it holds, it does not control"),
        ));
    }
    let centre = lp.state();
    if !centre.iter().all(|v| v.is_finite()) {
        return Some(unstable(robot, pose, "the loop diverged while settling"));
    }
    let plant_states = lp.plant.state_vector().len();
    let h = steps(robot, plant_states, centre.len());
    let size = centre.len();
    let mut jacobian = DMatrix::zeros(size, size);
    // A perturbed period that faults (the controller holds and its state
    // changes shape) cannot be linearised: no verdict at this pose.
    let probe = |x: &DVector<f64>| {
        let mut l = Loop {
            robot: lp.robot.clone(),
            plant: lp.plant.clone(),
            controller: lp.controller.clone(),
            calibration: lp.calibration.clone(),
            reference: lp.reference.clone(),
            saturated: false,
            faulted: None,
        };
        l.set_state(x);
        l.period();
        l.state()
    };
    for j in 0..size {
        let mut up = centre.clone();
        up[j] += h[j];
        let mut down = centre.clone();
        down[j] -= h[j];
        let (a, b) = (probe(&up), probe(&down));
        if a.len() != size || b.len() != size {
            return None;
        }
        let column = (a - b) / (2.0 * h[j]);
        jacobian.set_column(j, &column);
    }
    if !jacobian.iter().all(|v| v.is_finite()) {
        return Some(unstable(robot, pose, "the loop's Jacobian is not finite"));
    }
    Some(from_jacobian(robot, pose, &jacobian, plant_states))
}

fn unstable(robot: &Robot, pose: &DVector<f64>, why: &str) -> Margin {
    Margin {
        pose: pose.clone(),
        spectral_radius: f64::INFINITY,
        min_damping: f64::NEG_INFINITY,
        min_damping_hz: 0.0,
        dominant: why.into(),
        states: 0,
        period: robot.mpc.dt,
    }
}

fn from_jacobian(
    robot: &Robot,
    pose: &DVector<f64>,
    jacobian: &DMatrix<f64>,
    plant_states: usize,
) -> Margin {
    let dt = robot.mpc.dt;
    // nalgebra's complex_eigenvalues iterates without a cap: bound it. Its
    // test (relative to the neighbouring diagonal entries of the scaled
    // matrix) can stall at 1e-14 where eigenvalues are near zero, as on a
    // six-cable planar robot: loosen it in steps before giving up.
    let Some(schur) = [1e-14, 1e-12, 1e-10]
        .iter()
        .find_map(|&eps| Schur::try_new(jacobian.clone(), eps, 10_000))
    else {
        return unstable(robot, pose, "the eigenvalues did not converge");
    };
    let eigen = schur.complex_eigenvalues();
    let mut radius: f64 = 0.0;
    let mut min_damping = 1.0;
    let mut min_damping_hz = 0.0;
    for lambda in eigen.iter() {
        let modulus = lambda.norm();
        radius = radius.max(modulus);
        if modulus < 1e-12 {
            continue;
        }
        let s: Complex<f64> = lambda.ln() / dt;
        // Oscillatory: more than a degree of phase per period.
        if s.im.abs() * dt > 0.0175 {
            let zeta = -s.re / s.norm();
            if zeta < min_damping {
                min_damping = zeta;
                min_damping_hz = s.im.abs() / (2.0 * std::f64::consts::PI);
            }
        }
    }
    // The dominant mode's largest component, by inverse iteration on J − ρ̂ I
    // (ρ̂ the largest |λ| on the real axis or its modulus otherwise).
    let dominant = dominant_state(jacobian, &eigen)
        .map(|k| describe_state(robot, plant_states, k))
        .unwrap_or_default();
    Margin {
        pose: pose.clone(),
        spectral_radius: radius,
        min_damping,
        min_damping_hz,
        dominant,
        states: jacobian.nrows(),
        period: dt,
    }
}

/// The index of the largest component of the eigenvector of the eigenvalue
/// of largest modulus (its real part, by a few steps of inverse iteration).
fn dominant_state(jacobian: &DMatrix<f64>, eigen: &DVector<Complex<f64>>) -> Option<usize> {
    let top = eigen.iter().max_by(|a, b| a.norm().total_cmp(&b.norm()))?;
    let n = jacobian.nrows();
    // Work in the complex plane: (J − λ I) v = b.
    let shift = *top + Complex::new(1e-9 * top.norm().max(1e-9), 0.0);
    let a = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(jacobian[(i, j)], 0.0)
            - if i == j {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = a.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        v = lu.solve(&v)?;
        let norm = v.iter().map(|c| c.norm()).fold(0.0, f64::max);
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        v /= Complex::new(norm, 0.0);
    }
    (0..n).max_by(|&a, &b| v[a].norm().total_cmp(&v[b].norm()))
}

/// The poses the analysis holds: home, and home ± 60 % of the workspace's
/// reach along each horizontal axis, the vertical and the rotation
/// ([`crate::workspace`]), those feasible with the working margin.
pub fn analysis_poses(robot: &Robot) -> Vec<DVector<f64>> {
    let axes = workspace::axes(robot);
    let margin = workspace::working_margin(robot);
    let size = workspace::frame_size(robot);
    let mut poses = vec![robot.home.clone()];
    let coordinates = [
        axes.horizontal[0],
        axes.horizontal[1],
        Some(axes.vertical),
        Some(axes.rotation),
    ];
    for k in coordinates.into_iter().flatten() {
        let limit = if k == axes.rotation { 1.0 } else { size };
        for sign in [1.0, -1.0] {
            let r = workspace::reach(robot, &robot.home, k, sign, margin, limit);
            if r > 0.0 {
                let mut p = robot.home.clone();
                p[k] += sign * 0.6 * r;
                poses.push(p);
            }
        }
    }
    poses
}

/// The margins at home (first) and at the other [`analysis_poses`].
pub fn analyse(robot: &Robot, plant_robot: &Robot, params: &PlantParams) -> Vec<Margin> {
    margins_at(robot, plant_robot, params, &analysis_poses(robot))
        .into_iter()
        .flatten()
        .collect()
}

/// [`margin_at`] at each of `poses`, in their order. Each pose's loop is its
/// own (a fresh plant and controller settled there, nothing shared), so the
/// poses are shared among the machine's cores: the margins are the ones a
/// pose-by-pose loop gives, bit for bit, sooner (`cdpr check` on HRPCable's
/// nine poses: 7.9 → 6.7 s with the remedies' checks added).
pub fn margins_at(
    robot: &Robot,
    plant_robot: &Robot,
    params: &PlantParams,
    poses: &[DVector<f64>],
) -> Vec<Option<Margin>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(poses.len());
    if workers <= 1 {
        return poses
            .iter()
            .map(|p| margin_at(robot, plant_robot, params, p))
            .collect();
    }
    let next = AtomicUsize::new(0);
    let found: Vec<(usize, Option<Margin>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(pose) = poses.get(i) else {
                            break mine;
                        };
                        mine.push((i, margin_at(robot, plant_robot, params, pose)));
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            // A worker's panic is the caller's, as it would be in one
            // thread: a pose must not lose its verdict silently.
            .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    let mut margins = vec![None; poses.len()];
    for (i, m) in found {
        if let Some(slot) = margins.get_mut(i) {
            *slot = m;
        }
    }
    margins
}

/// The worst of `margins`: an unstable one (the largest ρ), else a lightly damped one, else the least damped.
pub fn worst(margins: &[Margin]) -> Option<&Margin> {
    // Unstable before lightly damped before sound; among the unstable the
    // fastest-growing, among the others the least damped.
    let class = |m: &Margin| {
        if !m.stable() {
            2
        } else if !m.well_damped() {
            1
        } else {
            0
        }
    };
    margins.iter().max_by(|a, b| {
        class(a).cmp(&class(b)).then_with(|| {
            if class(a) == 2 {
                a.spectral_radius.total_cmp(&b.spectral_radius)
            } else {
                b.min_damping.total_cmp(&a.min_damping)
            }
        })
    })
}
