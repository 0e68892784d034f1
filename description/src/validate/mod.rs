//! Validation: the rules a description must satisfy, and the [`Robot`] it becomes.
//!
//! Rules run in two stages. The first checks each value on its own and
//! against its neighbours (signs, sizes, dimensions, coincident points). If
//! it finds nothing, the robot is built and the second stage checks what only
//! the model can tell: every cable has a length at home, W has full rank n
//! there, some tensions inside the limits hold the platform against gravity,
//! and the QP Hessian is positive definite. Every problem of a stage is
//! reported, each at the value it concerns.

use crate::decode::{defaults, help, RawDescription, RawInertia};
use crate::derive::Derived;
use crate::diagnostics::Reporter;
use crate::limits;
use crate::schema::Spanned;
use crate::yaml::Mark;
use cdpr_reference::discrete::discrete_model;
use cdpr_reference::distribution::holding_margin;
use cdpr_reference::kinematics::{cable_lengths, wrench_matrix};
use cdpr_reference::prediction::{condensed_prediction, hold_reference, mpc_qp};
use cdpr_reference::qp::cholesky::cholesky;
use cdpr_reference::robot::*;
use cdpr_reference::tuning::{self, Knobs};

/// The most control periods a drive timing (delay, lags) may span: the MPC
/// predicts its state over at most this many (`delay_compensation`).
const MAX_TIMING_PERIODS: f64 = cdpr_reference::delay_compensation::MAX_PREDICTION_PERIODS as f64;
use nalgebra::{DVector, Matrix3, Vector3};

mod geometry;
mod rules;
mod values;

use rules::Rules;

/// Most cables a description may have.
pub const MAX_CABLES: usize = 32;
/// Longest prediction horizon.
pub const MAX_PREDICTION_HORIZON: usize = 100;
/// Most QP variables m·h_c.
pub const MAX_QP_SIZE: usize = 128;
/// Largest |pitch| at home, rad (80°): the Euler-angle rate map is singular at 90°.
pub const MAX_HOME_PITCH: f64 = 1.396_263_401_595_463_6;
/// Most plant integration steps per control period (`mpc.dt / plant.integration_step`),
/// so that a simulated period costs at most this many RK4 steps.
pub const MAX_SUBSTEPS_PER_PERIOD: f64 = 1e4;
/// Points closer than this are coincident, m.
pub const MIN_POINT_DISTANCE: f64 = 1e-6;
/// W is rank deficient when σ_min / σ_max is below this.
pub const MIN_RELATIVE_SINGULAR_VALUE: f64 = 1e-9;

/// Rust's keywords (strict, reserved, and those of later editions) and `_`:
/// a robot's name becomes a module name (`pub mod NAME;`), which none of
/// these can be.
pub const RUST_KEYWORDS: &[&str] = &[
    "_", "abstract", "as", "async", "await", "become", "box", "break", "const", "continue",
    "crate", "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "try", "type",
    "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

fn fmt_num(v: f64) -> String {
    limits::number_text(v)
}

fn point(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0))
}

fn inertia_matrix(raw: &RawInertia) -> Matrix3<f64> {
    match raw {
        RawInertia::Scalar(izz) => Matrix3::from_diagonal(&Vector3::new(*izz, *izz, *izz)),
        RawInertia::Diagonal(d) => Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])),
        RawInertia::Full(rows) => Matrix3::from_fn(|i, j| rows[i][j]),
    }
}

/// First-stage rules, then the robot if they all pass.
pub fn build(
    raw: &RawDescription,
    report: &mut Reporter,
    knobs: &Knobs,
) -> Option<(Robot, Vec<Derived>)> {
    let before = report.count();
    let mut r = Rules { report };
    values::name_rules(&mut r, raw);
    values::tension_rules(&mut r, raw);
    r.positive(&raw.dt, "mpc.dt");
    // Rules that compare with Δt use the derived one when none is given.
    let dt = raw.dt.clone().or(Some(Spanned {
        value: tuning::DEFAULT_DT,
        mark: raw.root,
    }));
    values::range_rules(&mut r, raw, &dt);
    values::mpc_rules(&mut r, raw);
    values::drive_rules(&mut r, raw, &dt);
    values::loop_and_plant_rules(&mut r, raw, &dt);
    let inertia = raw
        .inertia
        .as_ref()
        .and_then(|s| geometry::check_inertia(&mut r, s));
    let cable_count = geometry::motion_rules(&mut r, raw);
    geometry::qp_size_rule(&mut r, raw, cable_count);
    if report.count() > before {
        return None;
    }
    assemble(raw, inertia?, knobs)
}

fn or<T: Copy>(v: &Option<Spanned<T>>, default: T) -> T {
    v.as_ref().map(|s| s.value).unwrap_or(default)
}

/// h_p, h_c and the move blocking b as given, or derived: b from Δt
/// (`tuning::move_blocking`: moves as long as the default period) unless
/// h_p is given (then 1: the horizon the description counts in periods),
/// h_c the default at most h_p, h_p the default's 6 moves of b periods,
/// and at least long enough for h_c's moves ((h_c − 1) b < h_p) and h_c.
pub(crate) fn horizons(raw: &RawDescription) -> (usize, usize, usize) {
    let given = |v: &Option<Spanned<usize>>| v.as_ref().map(|s| s.value);
    let (hp, hc) = (given(&raw.prediction_horizon), given(&raw.control_horizon));
    let hc = hc.unwrap_or_else(|| tuning::DEFAULT_CONTROL_HORIZON.min(hp.unwrap_or(usize::MAX)));
    // A derived b keeps the derived h_p within MAX_PREDICTION_HORIZON, whatever h_c is given.
    let fits = (MAX_PREDICTION_HORIZON - 1) / hc.saturating_sub(1).max(1);
    let blocking = given(&raw.move_blocking).unwrap_or_else(|| match hp {
        Some(_) => 1,
        None => tuning::move_blocking(or(&raw.dt, tuning::DEFAULT_DT))
            .min(fits)
            .max(1),
    });
    let hp = hp.unwrap_or_else(|| {
        (tuning::DEFAULT_PREDICTION_HORIZON * blocking)
            .max(hc.saturating_sub(1) * blocking + 1)
            .max(hc)
    });
    (hp, hc, blocking)
}

/// The robot, once the first stage found nothing (every required value is
/// present), with the values it leaves out derived ([`crate::derive`]).
pub fn assemble(
    raw: &RawDescription,
    inertia: Matrix3<f64>,
    knobs: &Knobs,
) -> Option<(Robot, Vec<Derived>)> {
    let mut robot = assemble_given(raw, inertia)?;
    let derived = crate::derive::fill(raw, &mut robot, knobs);
    Some((robot, derived))
}

/// The robot with the given values, Δt and the horizons; the derived ones
/// are placeholders that [`crate::derive::fill`] replaces.
fn assemble_given(raw: &RawDescription, inertia: Matrix3<f64>) -> Option<Robot> {
    let motion = raw.motion.as_ref()?.value;
    let cables: Vec<Cable> = raw
        .cables
        .as_ref()?
        .value
        .iter()
        .map(|c| {
            Some(Cable {
                frame: point(&c.frame.as_ref()?.value),
                platform: point(&c.platform.as_ref()?.value),
            })
        })
        .collect::<Option<_>>()?;
    let (prediction_horizon, control_horizon, move_blocking) = horizons(raw);
    let qp_size = cables.len() * control_horizon;
    let cable_count = cables.len();
    Some(Robot {
        name: raw.name.as_ref()?.value.clone(),
        motion,
        gravity: point(&raw.gravity.as_ref()?.value),
        mass: raw.mass.as_ref()?.value,
        center_of_mass: raw
            .center_of_mass
            .as_ref()
            .map(|c| point(&c.value))
            .unwrap_or_else(Vector3::zeros),
        inertia,
        cables,
        tension_min: raw.tension_min.as_ref()?.value,
        tension_max: raw.tension_max.as_ref()?.value,
        home: DVector::from_vec(raw.home.as_ref()?.value.clone()),
        mpc: MpcParams {
            dt: or(&raw.dt, tuning::DEFAULT_DT),
            prediction_horizon,
            control_horizon,
            move_blocking,
            state_weights: raw
                .state_weights
                .as_ref()
                .map_or_else(Vec::new, |w| w.value.clone()),
            tension_weight: or(&raw.tension_weight, 0.0),
            tension_rate_weight: or(&raw.tension_rate_weight, 0.0),
            qp_max_iterations: or(&raw.qp_max_iterations, defaults::qp_max_iterations(qp_size)),
            disturbance_gain: or(&raw.disturbance_gain, 0.0),
            previous_tension: or(&raw.previous_tension, PreviousTension::Commanded),
        },
        drives: DriveParams {
            drum_radius: or(&raw.drum_radius, defaults::DRUM_RADIUS),
            gear_ratio: or(&raw.gear_ratio, defaults::GEAR_RATIO),
            max_motor_velocity: or(&raw.max_motor_velocity, defaults::MAX_MOTOR_VELOCITY),
            counts_per_revolution: raw.counts_per_revolution.as_ref().map(|c| c.value),
            direction: raw
                .direction
                .as_ref()
                .map_or_else(|| vec![1.0; cable_count], |d| d.value.clone()),
            tension_sensor_range: match raw.tension_sensor_range.as_ref().map(|r| &r.value[..]) {
                Some(&[lo, hi]) => [lo, hi],
                _ => defaults::tension_sensor_range(raw.tension_max.as_ref()?.value),
            },
            fault_hold_time: or(&raw.fault_hold_time, defaults::FAULT_HOLD_TIME),
            cable_stiffness: raw.cable_stiffness.as_ref().map(|c| c.value),
            cable_damping: raw.cable_damping.as_ref().map(|c| c.value),
            cable_relaxation: match (&raw.relaxation_fraction, &raw.relaxation_time) {
                (Some(f), Some(t)) => Some(CableRelaxation {
                    fraction: f.value,
                    time_constant: t.value,
                }),
                _ => None,
            },
            stuck_tension_time: or(&raw.stuck_tension_time, defaults::STUCK_TENSION_TIME),
            timing: DriveTiming {
                actuation_delay: or(&raw.actuation_delay, 0.0),
                velocity_time_constant: or(&raw.velocity_time_constant, 0.0),
                load_pin_filter: or(&raw.load_pin_filter, 0.0),
            },
        },
        tension_loop: TensionLoopParams {
            kp: or(&raw.kp, 0.0),
            ki: or(&raw.ki, 0.0),
            integral_limit: or(&raw.integral_limit, 0.0),
        },
        forward_kinematics: ForwardKinematicsParams {
            max_iterations: or(&raw.fk_max_iterations, defaults::FK_MAX_ITERATIONS),
            tolerance: or(&raw.fk_tolerance, defaults::FK_TOLERANCE),
            residual_limit: or(&raw.fk_residual_limit, defaults::FK_RESIDUAL_LIMIT),
        },
    })
}

/// Second-stage rules: what only the model can tell. Returns the tension margin at home (N).
pub fn check_model(robot: &Robot, raw: &RawDescription, report: &mut Reporter) -> Option<f64> {
    let home_mark = raw.home.as_ref().map(|h| h.mark).unwrap_or(raw.root);
    let lengths = cable_lengths(robot, &robot.home);
    let mut ok = true;
    let cable_marks: Vec<Mark> = raw
        .cables
        .as_ref()
        .map(|c| c.value.iter().map(|c| c.mark).collect())
        .unwrap_or_default();
    for (i, &l) in lengths.iter().enumerate() {
        if !(l > MIN_POINT_DISTANCE) {
            report.error(
                cable_marks.get(i).copied().unwrap_or(home_mark),
                format!("`cables[{i}]` has zero length at `home`: its attachment point lies on its drawing point"),
                "expected every cable to have a length at home",
            );
            ok = false;
        }
    }
    if !ok {
        return None;
    }
    let w = wrench_matrix(robot, &robot.home);
    let sv = w.singular_values();
    let (smax, smin) = (sv.max(), sv.min());
    let rank = sv
        .iter()
        .filter(|&&s| s > MIN_RELATIVE_SINGULAR_VALUE * smax)
        .count();
    if rank < robot.dof() {
        report.error(
            home_mark,
            format!(
                "the wrench matrix W has rank {rank} < n = {} at `home` (smallest singular value {smin:.3e})",
                robot.dof()
            ),
            "expected cables whose forces and moments span every direction of motion at home",
        );
        return None;
    }
    let margin = holding_margin(robot, &robot.home);
    match margin {
        Some(m) if m >= 0.0 => {}
        Some(m) => report.error(
            home_mark,
            format!(
                "`home` is not wrench-feasible: holding the platform against gravity needs tensions at least {:.3} N outside [{}, {}] N",
                -m,
                fmt_num(robot.tension_min),
                fmt_num(robot.tension_max)
            ),
            "expected a home pose that tensions inside the limits can hold",
        ),
        None => report.error(
            home_mark,
            "`home` is not wrench-feasible: no tensions balance gravity there",
            "expected a home pose that tensions inside the limits can hold",
        ),
    }
    let n = robot.dof();
    let mut state = DVector::zeros(2 * n);
    state.rows_mut(0, n).copy_from(&robot.home);
    if let Ok(model) = discrete_model(robot, &state) {
        let pred = condensed_prediction(
            &model,
            robot.mpc.prediction_horizon,
            robot.mpc.control_horizon,
            robot.mpc.move_blocking,
        );
        let z = DVector::from_element(robot.cable_count(), robot.tension_min);
        let qp = mpc_qp(
            robot,
            &pred,
            &state,
            &hold_reference(robot, &robot.home),
            &z,
        );
        if let Err(e) = cholesky(&qp.hessian) {
            let mark = raw.weights.unwrap_or(raw.root);
            let largest = (0..qp.hessian.nrows())
                .map(|k| qp.hessian[(k, k)])
                .fold(0.0, f64::max);
            // With K_U or k_Δu positive H_c is positive definite in exact
            // arithmetic: a failed pivot is then its scales spanning more
            // than double precision resolves, not a missing term.
            let expected = if robot.mpc.tension_weight > 0.0 || robot.mpc.tension_rate_weight > 0.0
            {
                format!(
                    "expected weights, mass and inertia of scales double precision can factor together (the pivot is below 1e-14 of H_c's largest diagonal entry, {largest:.3e}): the state weights span [{:.3e}, {:.3e}], K_U = {:.3e}, k_Δu = {:.3e}; check the platform's inertia and mass and their units",
                    robot.mpc.state_weights.iter().copied().fold(f64::INFINITY, f64::min),
                    robot.mpc.state_weights.iter().copied().fold(0.0, f64::max),
                    robot.mpc.tension_weight,
                    robot.mpc.tension_rate_weight,
                )
            } else {
                "expected `mpc.weights.tension` > 0 or `mpc.weights.tension_rate` > 0".to_string()
            };
            report.error(
                mark,
                format!(
                    "the QP Hessian H_c is not positive definite at home (Cholesky pivot {} of {} is {:.3e})",
                    e.pivot,
                    robot.qp_size(),
                    e.value
                ),
                expected,
            );
        }
    }
    margin.filter(|m| *m >= 0.0)
}

pub use crate::plant_section::PlantSection;

/// The `plant:` section of a validated description.
pub fn plant_section(raw: &RawDescription) -> PlantSection {
    let v = |n: &Option<Spanned<f64>>| n.as_ref().map(|s| s.value);
    PlantSection {
        cable_stiffness: v(&raw.plant_cable_stiffness),
        cable_damping: v(&raw.plant_cable_damping),
        integration_step: v(&raw.plant_integration_step),
        winch_time_constant: v(&raw.plant_winch_time_constant),
        max_motor_acceleration: v(&raw.plant_max_motor_acceleration),
        encoder_counts_per_revolution: v(&raw.plant_encoder_counts),
        load_pin_noise: v(&raw.plant_load_pin_noise),
        seed: raw.plant_seed.as_ref().map(|s| s.value as u64),
        realistic: raw.plant_realistic.clone(),
        model_error: raw.plant_model_error.clone(),
    }
}
