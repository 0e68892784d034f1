//! The plant's RK4 step, from its stiffest mode.
//!
//! Classical RK4 is stable for a linear mode ẏ = λy when hλ lies in its
//! stability region, which holds the half-disc |hλ| ≤ 2.5 of the left
//! half-plane (it reaches −2.785 on the real axis and ±2.828 on the
//! imaginary one). The plant's λ are the eigenvalues of its linearised
//! dynamics at home ([`Plant::rate_jacobian`]): the cables' springs on the
//! platform (ω ≈ √(EA/(L m)), fastest for stiff, short cables and a light
//! platform), their damping, and the winches' lag 1/τ. So:
//!
//! - a **given** step is refused when h·max|λ| > [`GIVEN_STEP_MARGIN`] ·
//!   [`RK4_RADIUS`]: the run would diverge (a steel cable, EA 2e6 N, with a
//!   0.01 s step does) rather than merely be inaccurate, at home or in the
//!   fault campaign's stiffer and lighter plants;
//! - **without** one, the step is the default 2e-4 s (what every figure of
//!   this repository was computed with) unless the stiffest oscillation
//!   needs a shorter one: at most 1/[`STEPS_PER_PERIOD`] of its period
//!   2π/max|Im λ| and half the stability bound, for accuracy and a margin
//!   for the poses away from home, where cables shorten.
//!
//! The step a control period is integrated with is Δt / round(Δt / h)
//! ([`Plant::advance`]); the checks use that effective step.

use crate::plant::{Plant, PlantParams};
use cdpr_reference::robot::Robot;

/// |hλ| below which RK4 is stable for every λ of the left half-plane.
pub const RK4_RADIUS: f64 = 2.5;

/// RK4 steps per period of the stiffest oscillation, at least (accuracy).
pub const STEPS_PER_PERIOD: f64 = 35.0;

/// The fastest rates of the plant at home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffestMode {
    /// max |λ|, 1/s.
    pub rate: f64,
    /// max |Im λ|, rad/s (0: no oscillation).
    pub angular_frequency: f64,
}

/// Winch time constants below this, s, are an ideal velocity loop: the lag's
/// rate 1/τ is left out of the bound, since the acceleration limit, not the
/// lag, then sets how fast the motors move (an RK4 step longer than the lag
/// cannot grow beyond that limit).
pub const IDEAL_WINCH_TIME_CONSTANT: f64 = 1e-4;

/// Most QR iterations of the eigenvalue computation (it converges in a few
/// per eigenvalue; the cap only stops a matrix it cannot split).
const SCHUR_ITERATIONS: usize = 10_000;

/// The eigenvalues' extremes of the plant of `robot` with `params` at home.
///
/// The linearisation is block-triangular: the motor angles drive the
/// platform through the cables, the motor velocities follow their commands
/// alone (λ = −1/τ, one per winch), so the platform and cable block (12
/// states, the motor angles held) is analysed on its own and the winches'
/// rate added. Where the eigenvalues cannot be computed (a non-finite
/// Jacobian, or no convergence within the cap), ‖J‖∞, which bounds every
/// |λ| from above, stands in for max |λ| and for the frequency.
///
/// With hardware effects ([`crate::plant::Hardware`]) the platform block is
/// analysed with the cables' stiffness against a fast change, EA (1 + Σ f_k)
/// (the Maxwell branches' springs in parallel), and the drives' rates are
/// added: their velocity loop's 1/τ, the friction's slope (b + T_c/ω_s)/J,
/// the rotor's mode on the cable's spring through the drum,
/// √(k (r/G)² / J) with k = EA (1 + Σ f_k)/l of the shortest cable at home,
/// and each Maxwell branch's relaxation rate 1/T_k.
pub fn stiffest_mode(robot: &Robot, params: &PlantParams) -> StiffestMode {
    let hardware = &params.hardware;
    let analysed = PlantParams {
        cable_stiffness: params.cable_stiffness * hardware.instantaneous_stiffness_factor(),
        hardware: crate::plant::Hardware::IDEAL,
        ..params.clone()
    };
    let fast_stiffness = analysed.cable_stiffness;
    let plant = Plant::at_home(robot, analysed);
    let rigid = plant.rate_jacobian().view((0, 0), (12, 12)).into_owned();
    let bound = rigid
        .row_iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    let schur = rigid
        .iter()
        .all(|v| v.is_finite())
        .then(|| nalgebra::linalg::Schur::try_new(rigid, 1e-12, SCHUR_ITERATIONS))
        .flatten();
    let (mut rate, mut angular_frequency) = match schur {
        Some(schur) => schur
            .complex_eigenvalues()
            .iter()
            .fold((0.0f64, 0.0f64), |(r, w), l| {
                (r.max(l.norm()), w.max(l.im.abs()))
            }),
        None => (bound, bound),
    };
    if !(rate.is_finite() && angular_frequency.is_finite()) {
        (rate, angular_frequency) = (f64::INFINITY, f64::INFINITY);
    }
    if params.winch_time_constant >= IDEAL_WINCH_TIME_CONSTANT {
        rate = rate.max(1.0 / params.winch_time_constant);
    }
    if let Some(d) = &hardware.drive {
        let friction = (d.viscous_friction + d.coulomb_friction / d.friction_speed.max(1e-9))
            / d.rotor_inertia.max(1e-12);
        // The rotor on the cable's spring through the drum: k (r/G)² / J,
        // with k = EA (1 + Σ f_k) / l of the shortest cable at home.
        let shortest = cdpr_reference::kinematics::cable_lengths(robot, &robot.home)
            .iter()
            .fold(f64::INFINITY, |a, &l| a.min(l))
            .max(1e-6);
        let per_radian = robot.drives.length_per_motor_radian();
        let rotor = (fast_stiffness / shortest * per_radian * per_radian
            / d.rotor_inertia.max(1e-12))
        .sqrt();
        rate = rate
            .max(friction)
            .max(rotor)
            .max(1.0 / params.winch_time_constant.max(1e-4));
        angular_frequency = angular_frequency.max(rotor);
    }
    // Each Maxwell branch relaxes at its own rate 1/T_k.
    for branch in hardware.relaxation.iter().flatten() {
        rate = rate.max(1.0 / branch.time_constant.max(1e-12));
    }
    StiffestMode {
        rate,
        angular_frequency,
    }
}

/// The step [`Plant::advance`] takes for a control period of `dt` with a step of `h`.
pub fn effective_step(h: f64, dt: f64) -> f64 {
    dt / (dt / h).round().max(1.0)
}

/// The fraction of the stability bound a given step may use: the fault
/// campaign's stiffer (+50 % EA) and lighter (−30 % mass) plants and the
/// poses away from home, where cables are shorter, raise max |λ| by up to
/// about a quarter.
pub const GIVEN_STEP_MARGIN: f64 = 0.75;

/// Why the plant cannot be integrated with the step given or chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTooLong {
    /// The step, s.
    pub step: f64,
    /// Whether the description gave it (otherwise the shortest allowed was too long).
    pub given: bool,
    /// The longest the stiffest mode allows, s (with [`GIVEN_STEP_MARGIN`] for a given one).
    pub longest: f64,
    /// That mode.
    pub mode: StiffestMode,
}

impl std::fmt::Display for StepTooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mode = format!(
            "the plant's stiffest mode (|λ| = {:.4e} 1/s at home, {:.1} Hz; RK4 needs h·|λ| ≤ {RK4_RADIUS})",
            self.mode.rate,
            self.mode.angular_frequency / (2.0 * std::f64::consts::PI),
        );
        if self.given {
            write!(
                f,
                "plant.integration_step {} s is too long for {mode}: at most {:.3e} s, a quarter inside \
                 the bound for the fault campaign's stiffer plants (or leave it out and the step is chosen from the mode)",
                self.step, self.longest
            )
        } else {
            write!(
                f,
                "{mode} needs a plant step below {:.3e} s, shorter than mpc.dt / 1e4 ({:.3e} s), the most \
                 steps per period the simulator takes: softer cables (plant.cable_stiffness) or a shorter mpc.dt",
                self.longest, self.step
            )
        }
    }
}

/// The step for `params` when none is given: [`PlantParams::default`]'s
/// unless the stiffest mode of `mode` needs a shorter one, and never below
/// `min_step` (the limit on steps per period) nor above the period `dt`.
pub fn automatic_step(mode: &StiffestMode, dt: f64, min_step: f64) -> f64 {
    let mut h = PlantParams::default().integration_step;
    if mode.rate > 0.0 {
        h = h.min(0.5 * RK4_RADIUS / mode.rate);
    }
    if mode.angular_frequency > 0.0 {
        h = h.min(2.0 * std::f64::consts::PI / (STEPS_PER_PERIOD * mode.angular_frequency));
    }
    h.max(min_step).min(dt)
}

/// `params` with its step checked (`given`) or chosen from the stiffest mode
/// ([`automatic_step`]), for control periods of `robot.mpc.dt`. An error when
/// the step (given, or the shortest allowed) cannot integrate the plant.
pub fn with_integration_step(
    robot: &Robot,
    mut params: PlantParams,
    given: Option<f64>,
    min_step: f64,
) -> Result<PlantParams, StepTooLong> {
    let dt = robot.mpc.dt;
    let mode = stiffest_mode(robot, &params);
    let stable = if mode.rate > 0.0 {
        RK4_RADIUS / mode.rate
    } else {
        f64::INFINITY
    };
    let (step, longest) = match given {
        Some(h) => (h, GIVEN_STEP_MARGIN * stable),
        None => (automatic_step(&mode, dt, min_step), stable),
    };
    // A NaN step or bound is refused too.
    let fits = effective_step(step, dt)
        .partial_cmp(&longest)
        .is_some_and(|o| o.is_le());
    if !fits {
        return Err(StepTooLong {
            step,
            given: given.is_some(),
            longest,
            mode,
        });
    }
    params.integration_step = step;
    Ok(params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use cdpr_reference::robot::Robot;

    fn planar4() -> Robot {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar4.yaml");
        cdpr_description::check_file(path)
            .expect("robots/planar4.yaml")
            .robot
    }

    #[test]
    fn a_steel_cable_needs_a_shorter_step_and_gets_one() {
        let robot = planar4();
        let steel = PlantParams {
            cable_stiffness: 2e6,
            ..PlantParams::default()
        };
        let refused = with_integration_step(&robot, steel.clone(), Some(0.01), 1e-7).unwrap_err();
        assert!(refused.longest < 0.01, "{refused}");
        let chosen = with_integration_step(&robot, steel.clone(), None, 1e-7).unwrap();
        let stable = refused.longest / GIVEN_STEP_MARGIN;
        assert!(chosen.integration_step <= 0.5 * stable);
        // Knocked off its rest (1 mm/s), the plant integrated with the chosen
        // step stays bounded; with twice the bound it diverges.
        let knocked = |params: PlantParams| {
            let mut plant = Plant::at_home(&robot, params);
            let mut state = plant.state_vector();
            state[3] += 1e-3;
            plant.set_state_vector(&state);
            for _ in 0..100 {
                plant.advance(robot.mpc.dt);
            }
            plant
        };
        let plant = knocked(chosen);
        assert!(plant.diverged().is_none());
        assert!(
            (plant.pose() - &robot.home).amax() < 1e-3,
            "{}",
            plant.pose()
        );
        let plant = knocked(PlantParams {
            integration_step: 2.0 * stable,
            ..steel.clone()
        });
        assert!(
            plant.diverged().is_some(),
            "the refused step really diverges: {refused}"
        );
        // And the bound is the stability limit, not a guess: just inside it, bounded.
        let inside = 0.9 * stable;
        assert!(effective_step(inside, robot.mpc.dt) <= stable);
        let plant = knocked(PlantParams {
            integration_step: inside,
            ..steel
        });
        assert!(plant.diverged().is_none(), "{refused}");
    }

    #[test]
    fn a_mode_faster_than_the_least_step_is_an_error_that_says_so() {
        let robot = planar4();
        let stiff = PlantParams {
            cable_stiffness: 1e10,
            ..PlantParams::default()
        };
        // With at most 100 steps per period the least step is 1e-4 s.
        let refused = with_integration_step(&robot, stiff.clone(), None, 1e-4).unwrap_err();
        assert!(!refused.given);
        assert!(
            refused.to_string().contains("shorter than mpc.dt / 1e4"),
            "{refused}"
        );
        let chosen = with_integration_step(&robot, stiff, None, 1e-7).unwrap();
        assert!(chosen.integration_step < 1e-4);
    }

    #[test]
    fn the_default_step_stands_where_the_mode_allows_it() {
        let robot = planar4();
        let p = with_integration_step(&robot, PlantParams::default(), None, 1e-7).unwrap();
        assert_eq!(p.integration_step, PlantParams::default().integration_step);
        let mode = stiffest_mode(&robot, &PlantParams::default());
        assert!(mode.rate > 0.0 && mode.angular_frequency > 0.0, "{mode:?}");
    }

    /// A fast creep branch and a light rotor are modes of their own: a step
    /// too long for either is refused (both used to pass and then diverge).
    #[test]
    fn fast_creep_and_a_light_rotor_count_in_the_stiffest_mode() {
        use crate::plant::{DriveDynamics, Hardware, RelaxationBranch, MAX_BRANCHES};
        let robot = planar4();
        let base = PlantParams::default();
        let ideal = stiffest_mode(&robot, &base).rate;
        let mut relaxation = [None; MAX_BRANCHES];
        relaxation[0] = Some(RelaxationBranch {
            fraction: 0.3,
            time_constant: 1e-3,
        });
        let creeping = PlantParams {
            hardware: Hardware {
                relaxation,
                ..Hardware::IDEAL
            },
            ..base.clone()
        };
        assert!(stiffest_mode(&robot, &creeping).rate >= 1e3);
        assert!(with_integration_step(&robot, creeping, Some(5e-3), 1e-7).is_err());
        let light = PlantParams {
            hardware: Hardware {
                drive: Some(DriveDynamics {
                    rotor_inertia: 1e-12,
                    torque_limit: 37.0,
                    viscous_friction: 0.0,
                    coulomb_friction: 0.0,
                    friction_speed: 1.0,
                }),
                ..Hardware::IDEAL
            },
            ..base
        };
        let rotor = stiffest_mode(&robot, &light);
        assert!(rotor.rate > 100.0 * ideal, "{rotor:?} against {ideal}");
    }
}
