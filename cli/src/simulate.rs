//! `cdpr simulate`: a closed-loop run on the simulated plant, summarised.

use cdpr_reference::controller::Controller;
use cdpr_reference::robot::Robot;
use cdpr_simulator::baseline::Baseline;
use cdpr_simulator::closed_loop::{run, LoopController, Sample};
use cdpr_simulator::generated::generated_controller;
use cdpr_simulator::scenarios::{scenario, summarize, Summary, SCENARIOS};
use cdpr_simulator::{PayloadEvent, Plant, PlantParams, Segment, Trajectory};
use nalgebra::DVector;
use serde_json::json;
use std::path::Path;
use std::process::ExitCode;

/// What `cdpr simulate` was asked.
pub struct Options<'a> {
    pub robot: &'a Path,
    pub scenario: Option<&'a str>,
    pub trajectory: Option<&'a Path>,
    pub plant: Option<&'a Path>,
    pub controller: &'a str,
    pub tension_max: Option<f64>,
    pub json: bool,
    pub plot: Option<&'a Path>,
    pub fidelity: Option<Fidelity>,
}

/// Which plant a run is tried on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Fidelity {
    /// The description itself (up to noise, quantisation and the winch lag).
    Exact,
    /// The hardware effects and a calibrated robot's model error (FIDELITY.md).
    Realistic,
    /// Both, side by side.
    Both,
}

impl Fidelity {
    /// The plants it names, in the order they are shown.
    pub fn plants(self) -> &'static [Fidelity] {
        match self {
            Fidelity::Exact => &[Fidelity::Exact],
            Fidelity::Realistic => &[Fidelity::Realistic],
            Fidelity::Both => &[Fidelity::Exact, Fidelity::Realistic],
        }
    }

    /// As the summaries name it.
    pub fn label(self) -> &'static str {
        match self {
            Fidelity::Exact => "exact",
            Fidelity::Realistic => "realistic",
            Fidelity::Both => "both",
        }
    }
}

/// A plant to run on: its robot, its parameters and what it is, in words.
pub struct PlantChoice {
    pub fidelity: Fidelity,
    pub robot: Robot,
    pub params: PlantParams,
    pub described: String,
}

/// The realistic plant's hardware: [`Hardware::typical`], never less delay
/// or filtering than the description `declared` for its own drives, and
/// whatever `plant.realistic` gives instead.
pub fn realistic_hardware(
    section: &cdpr_codegen::validate::PlantSection,
    declared: &cdpr_simulator::plant::Hardware,
    dt: f64,
) -> cdpr_simulator::plant::Hardware {
    use cdpr_simulator::plant::{Hardware, RelaxationBranch, MAX_BRANCHES};
    let mut h = Hardware::typical();
    let given = section.realistic.clone().unwrap_or_default();
    match given.actuation_delay {
        Some(d) => h.set_delay(d, dt),
        None if declared.delay(dt) > h.delay(dt) => {
            h.delay_periods = declared.delay_periods;
            h.delay_extra = declared.delay_extra;
        }
        None => {}
    }
    h.load_pin_filter = given
        .load_pin_filter
        .unwrap_or(h.load_pin_filter.max(declared.load_pin_filter));
    if given.rotor_inertia == Some(0.0) {
        h.drive = None;
    } else if let Some(drive) = h.drive.as_mut() {
        drive.rotor_inertia = given.rotor_inertia.unwrap_or(drive.rotor_inertia);
        drive.torque_limit = given.torque_limit.unwrap_or(drive.torque_limit);
        drive.viscous_friction = given.viscous_friction.unwrap_or(drive.viscous_friction);
        drive.coulomb_friction = given.coulomb_friction.unwrap_or(drive.coulomb_friction);
    }
    if let Some(creep) = &given.creep {
        h.relaxation = [None; MAX_BRANCHES];
        for (slot, b) in h.relaxation.iter_mut().zip(creep) {
            *slot = Some(RelaxationBranch {
                fraction: b.fraction,
                time_constant: b.time_constant,
            });
        }
    }
    h.pulley_radius = given.pulley_radius.unwrap_or(h.pulley_radius);
    h.load_pin_bias = given.load_pin_bias.unwrap_or(h.load_pin_bias);
    h
}

/// `v` to three significant digits, without trailing zeros (`12`,
/// `0.00164`, `10.6`).
fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (2.0 - v.abs().log10().floor()).clamp(0.0, 12.0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The realistic plant's model error: [`ModelError::typical`] with
/// whatever `plant.model_error` gives instead.
pub fn realistic_model_error(
    section: &cdpr_codegen::validate::PlantSection,
) -> cdpr_simulator::model_error::ModelError {
    let mut e = cdpr_simulator::model_error::ModelError::typical();
    if let Some(g) = &section.model_error {
        let set = |v: &mut f64, given: Option<f64>| *v = given.unwrap_or(*v);
        set(&mut e.mass, g.mass);
        set(&mut e.inertia, g.inertia);
        set(&mut e.center_of_mass, g.center_of_mass);
        set(&mut e.frame_points, g.frame_points);
        set(&mut e.platform_points, g.platform_points);
        set(&mut e.drum_radius, g.drum_radius);
        set(&mut e.cable_stiffness, g.cable_stiffness);
        set(&mut e.home, g.homing);
        e.seed = g.seed.unwrap_or(e.seed);
    }
    e
}

/// The realistic plant of `robot` with `params` (the description's plant):
/// [`Hardware::typical`] (with the declared delay and filter where they are
/// longer) and [`ModelError::typical`], each overridden where the plant
/// description's `plant.realistic` and `plant.model_error` say otherwise;
/// the integration step checked again (the cables are stiffer against fast
/// changes).
pub fn realistic_choice(
    robot: &Robot,
    params: &PlantParams,
    section: &cdpr_codegen::validate::PlantSection,
    given_step: Option<f64>,
) -> Result<PlantChoice, String> {
    use cdpr_simulator::model_error::realistic_plant;
    let hardware = realistic_hardware(section, &params.hardware, robot.mpc.dt);
    let error = realistic_model_error(section);
    let setup = realistic_plant(robot, params, hardware.clone(), &error);
    let min_step = robot.mpc.dt / cdpr_codegen::validate::MAX_SUBSTEPS_PER_PERIOD;
    let params = cdpr_simulator::integration::with_integration_step(
        &setup.robot,
        setup.params,
        given_step,
        min_step,
    )
    .map_err(|e| format!("error: the realistic plant: {e}"))?;
    let delay = hardware.delay(robot.mpc.dt);
    Ok(PlantChoice {
        fidelity: Fidelity::Realistic,
        robot: setup.robot,
        described: format!(
            "realistic plant: {}, {}, {}, {}, {}; model error: {}",
            if delay > 0.0 {
                format!("{} ms measurement-to-actuation delay", number(1e3 * delay))
            } else {
                "no measurement-to-actuation delay".into()
            },
            match &hardware.drive {
                Some(d) => format!(
                    "drives with inertia ({} kg m²), friction and a {} N m torque limit",
                    number(d.rotor_inertia),
                    number(d.torque_limit)
                ),
                None => "ideal velocity-source winches".into(),
            },
            {
                let branches: Vec<String> = hardware
                    .relaxation
                    .iter()
                    .flatten()
                    .map(|b| format!("{} EA in {} s", b.fraction, b.time_constant))
                    .collect();
                if branches.is_empty() {
                    "linearly elastic cables".to_string()
                } else {
                    format!("cable creep and hysteresis ({})", branches.join(", "))
                }
            },
            if hardware.pulley_radius > 0.0 {
                format!("{} mm pulleys", number(1e3 * hardware.pulley_radius))
            } else {
                "fixed drawing points".into()
            },
            match (hardware.load_pin_bias > 0.0, hardware.load_pin_filter > 0.0) {
                (false, false) => "ideal load pins".to_string(),
                (bias, filter) => format!(
                    "load pins with {} and {}",
                    if bias {
                        format!("a {} N bias", number(hardware.load_pin_bias))
                    } else {
                        "no bias".into()
                    },
                    if filter {
                        format!("a {} ms filter", number(1e3 * hardware.load_pin_filter))
                    } else {
                        "no filter".into()
                    }
                ),
            },
            setup.drawn
        ),
        params,
    })
}

fn load_trajectory(path: &Path, robot: &Robot) -> Option<Trajectory> {
    let shown = path.display().to_string();
    let parsed = cdpr_codegen::read_description(path, &shown).and_then(|bytes| {
        let limits = cdpr_codegen::trajectory::TrajectoryLimits {
            dof: robot.dof(),
            dt: robot.mpc.dt,
            max_steps: cdpr_simulator::closed_loop::MAX_STEPS,
        };
        cdpr_codegen::trajectory::parse_trajectory(&shown, &bytes, limits)
    });
    match parsed {
        Ok(t) => Some(Trajectory {
            start: DVector::from_vec(t.start),
            segments: t
                .segments
                .into_iter()
                .map(|s| Segment {
                    to: DVector::from_vec(s.to),
                    duration: s.duration,
                    dwell: s.dwell,
                })
                .collect(),
            payload: t
                .payload
                .into_iter()
                .map(|p| PayloadEvent {
                    at: p.at,
                    mass: p.mass,
                    ramp: p.ramp,
                })
                .collect(),
        }),
        Err(d) => {
            errln!("{d}");
            None
        }
    }
}

/// The plant's parameters: the description's `plant:` section (its cable
/// stiffness and damping defaulting to the controller's, given or derived;
/// the delay, load-pin filter and velocity lag its `drives:` declare),
/// the simulator's defaults for the rest, and the RK4 step checked against
/// the plant's stiffest mode or, when not given, chosen from it
/// (`cdpr_simulator::integration`); an error names the step and its bound.
pub fn plant_params(checked: &cdpr_codegen::Checked) -> Result<PlantParams, String> {
    let d = PlantParams::default();
    let p = &checked.plant;
    let params = PlantParams {
        cable_stiffness: p
            .cable_stiffness
            .or(checked.robot.drives.cable_stiffness)
            .unwrap_or(d.cable_stiffness),
        cable_damping: p
            .cable_damping
            .or(checked.robot.drives.cable_damping)
            .unwrap_or(d.cable_damping),
        winch_time_constant: p.winch_time_constant.unwrap_or(
            if checked.robot.drives.timing.velocity_time_constant > 0.0 {
                checked.robot.drives.timing.velocity_time_constant
            } else {
                d.winch_time_constant
            },
        ),
        max_motor_acceleration: p.max_motor_acceleration.unwrap_or(d.max_motor_acceleration),
        encoder_counts_per_revolution: p
            .encoder_counts_per_revolution
            .unwrap_or(d.encoder_counts_per_revolution),
        load_pin_noise: p.load_pin_noise.unwrap_or(d.load_pin_noise),
        integration_step: d.integration_step,
        seed: p.seed.unwrap_or(d.seed),
        pretension: d.pretension,
        hardware: cdpr_simulator::plant::Hardware::declared(
            &checked.robot.drives.timing,
            checked.robot.mpc.dt,
        ),
    };
    // Never more than MAX_SUBSTEPS_PER_PERIOD steps per control period.
    let min_step = checked.robot.mpc.dt / cdpr_codegen::validate::MAX_SUBSTEPS_PER_PERIOD;
    cdpr_simulator::integration::with_integration_step(
        &checked.robot,
        params,
        p.integration_step,
        min_step,
    )
    .map_err(|e| e.to_string())
}

/// [`plant_params`], or None with the error printed against `path`.
pub fn plant_params_or_report(
    path: &std::path::Path,
    checked: &cdpr_codegen::Checked,
) -> Option<PlantParams> {
    match plant_params(checked) {
        Ok(params) => Some(params),
        Err(why) => {
            errln!("error: {}: {why}", crate::shown(path));
            None
        }
    }
}

/// One closed-loop run, set up.
pub struct Run<'a> {
    pub robot: &'a Robot,
    pub plant_robot: &'a Robot,
    pub plant_params: &'a PlantParams,
    pub trajectory: &'a Trajectory,
    pub tension_max: Option<f64>,
    pub controller: &'a str,
}

/// What a run gave: its samples, its summary and the controller's robot (its limits).
pub struct Outcome {
    pub samples: Vec<Sample>,
    pub summary: Summary,
    pub controller_robot: Robot,
}

/// The largest `tension.max` a description may give (`cdpr_codegen::limits`).
const TENSION_MAX_LIMIT: f64 = 1e7;

/// Most RK4 steps of the plant one `cdpr simulate` run may take (about a
/// minute or two of computing on one core).
const MAX_RUN_RK4_STEPS: f64 = 1e8;

/// Run one simulation; Err is the message to print.
pub fn simulate(r: &Run) -> Result<Outcome, String> {
    let robot = r.robot;
    let controller_robot = match r.tension_max {
        Some(max) if max.is_nan() || max <= robot.tension_min => {
            return Err(format!(
                "error: --tension-max {max} is not above tension.min ({})",
                robot.tension_min
            ))
        }
        Some(max) if max > TENSION_MAX_LIMIT => {
            return Err(format!(
                "error: --tension-max {max} is above {TENSION_MAX_LIMIT} N, the largest tension this tool handles"
            ))
        }
        Some(max) => robot.with_tension_limits(robot.tension_min, max),
        None => robot.clone(),
    };
    let mut controller: Box<dyn LoopController> = match r.controller {
        "reference" => Box::new(Controller::new(controller_robot.clone())),
        "baseline" => Box::new(Baseline::new(controller_robot.clone())),
        "generated" => {
            let mut controller = generated_controller(&robot.name).ok_or_else(|| format!("error: no generated controller named `{}` in generated/; add the description to robots/ and run `cdpr regen`", robot.name))?;
            // A changed limit is set at run time, as a firmware would.
            if &controller_robot != robot {
                controller
                    .set_tension_limits(controller_robot.tension_min, controller_robot.tension_max)
                    .map_err(|e| {
                        format!(
                            "error: the generated controller refused the tension limits [{}, {}] N: {e}",
                            controller_robot.tension_min, controller_robot.tension_max
                        )
                    })?;
            }
            controller
        }
        other => {
            return Err(format!(
                "error: unknown controller `{other}`; expected reference, baseline or generated"
            ))
        }
    };
    // What the run will cost, bounded before it starts.
    let periods = cdpr_simulator::closed_loop::steps_of(r.trajectory.duration(), robot.mpc.dt);
    let per_period = (robot.mpc.dt / r.plant_params.integration_step)
        .round()
        .max(1.0);
    let rk4_steps = periods as f64 * per_period;
    if rk4_steps > MAX_RUN_RK4_STEPS {
        return Err(format!(
            "error: this run would take {rk4_steps:.3e} RK4 steps of the plant ({periods} control periods of {per_period} steps); at most {MAX_RUN_RK4_STEPS:e}: simulate fewer seconds or a longer plant.integration_step"
        ));
    }
    let mut plant = Plant::at_home(r.plant_robot, r.plant_params.clone());
    let samples = run(
        controller.as_mut(),
        &controller_robot,
        &mut plant,
        r.trajectory,
    );
    let mut summary = summarize(&samples, &controller_robot);
    summary.diverged_at_s = plant.diverged().map(|(t, _)| t);
    summary.divergence = plant.diverged().map(|(_, why)| why.describe());
    Ok(Outcome {
        samples,
        summary,
        controller_robot,
    })
}

pub fn run_simulation(o: &Options) -> ExitCode {
    let Some(checked) = crate::load(o.robot) else {
        return ExitCode::FAILURE;
    };
    let robot = checked.robot.clone();
    let plant_checked = match o.plant {
        Some(p) => match crate::load_plant(p, o.robot) {
            Some(c) => c,
            None => return ExitCode::FAILURE,
        },
        None => checked,
    };
    let Some(plant_params) = plant_params_or_report(o.plant.unwrap_or(o.robot), &plant_checked)
    else {
        return ExitCode::FAILURE;
    };
    let given_step = plant_checked.plant.integration_step;
    let plant_section = plant_checked.plant.clone();
    let plant_robot = plant_checked.robot;
    if plant_robot.cable_count() != robot.cable_count() || plant_robot.motion != robot.motion {
        errln!("error: the plant has {} cables ({:?}), the controller {} ({:?}); expected the same robot with other parameters", plant_robot.cable_count(), plant_robot.motion, robot.cable_count(), robot.motion);
        return ExitCode::FAILURE;
    }
    let experiments = o.scenario.is_none() && o.trajectory.is_none();
    let fidelity = o.fidelity.unwrap_or(if experiments {
        Fidelity::Both
    } else {
        Fidelity::Exact
    });
    let realistic_given = plant_section.realistic.is_some() || plant_section.model_error.is_some();
    if realistic_given && !fidelity.plants().contains(&Fidelity::Realistic) {
        errln!("warning: `plant.realistic` and `plant.model_error` set the realistic plant only, and this run is on the exact one; add `--fidelity realistic` (or `both`)");
    }
    let mut plants = Vec::new();
    for &f in fidelity.plants() {
        plants.push(match f {
            Fidelity::Realistic => match realistic_choice(&plant_robot, &plant_params, &plant_section, given_step) {
                Ok(c) => c,
                Err(e) => {
                    errln!("{e}");
                    return ExitCode::FAILURE;
                }
            },
            _ => PlantChoice {
                fidelity: Fidelity::Exact,
                robot: plant_robot.clone(),
                params: plant_params.clone(),
                described: "exact plant: the description itself (with the delay and load-pin filter its drives declare; noise, quantisation and the winch lag)".into(),
            },
        });
    }
    let (name, trajectory, scenario_max) = match (o.scenario, o.trajectory) {
        (Some(_), Some(_)) => {
            errln!("error: give --scenario or --trajectory, not both");
            return ExitCode::FAILURE;
        }
        (None, None) if o.tension_max.is_some() => {
            errln!("error: --tension-max needs --scenario or --trajectory (the experiments set their own limits)");
            return ExitCode::FAILURE;
        }
        (None, None) => {
            return crate::experiments::run(&crate::experiments::Setup {
                robot: &robot,
                plants: &plants,
                controller: o.controller,
                json: o.json,
                plot: o.plot,
            })
        }
        (_, Some(path)) => match load_trajectory(path, &robot) {
            Some(t) => (crate::shown(path), t, None),
            None => return ExitCode::FAILURE,
        },
        (Some(s), None) => {
            let Some(sc) = scenario(&robot, s) else {
                errln!(
                    "error: unknown scenario `{s}`; expected one of {}",
                    SCENARIOS.join(", ")
                );
                return ExitCode::FAILURE;
            };
            (sc.name.to_string(), sc.trajectory, sc.tension_max)
        }
    };
    let mut runs = Vec::new();
    for plant in &plants {
        let outcome = match simulate(&Run {
            robot: &robot,
            plant_robot: &plant.robot,
            plant_params: &plant.params,
            trajectory: &trajectory,
            tension_max: o.tension_max.or(scenario_max),
            controller: o.controller,
        }) {
            Ok(o) => o,
            Err(e) => {
                errln!("{e}");
                return ExitCode::FAILURE;
            }
        };
        if let Some(dir) = o.plot {
            let dir = if plants.len() > 1 {
                dir.join(plant.fidelity.label())
            } else {
                dir.to_path_buf()
            };
            if let Err(e) =
                crate::plot::write_plots(&dir, &outcome.samples, &outcome.controller_robot, &name)
            {
                errln!("error: cannot write plots to {}: {e}", crate::shown(&dir));
                return ExitCode::FAILURE;
            }
        }
        let mut v = to_json(
            &outcome.summary,
            &name,
            o.controller,
            &outcome.controller_robot,
        );
        v["plant"] = json!(plant.fidelity.label());
        v["plant_description"] = json!(plant.described);
        if !o.json {
            // The exact plant alone needs no introduction; any realistic one does.
            if plants.len() > 1 || plant.fidelity == Fidelity::Realistic {
                outln!("{}", plant.described);
            }
            print_summary(
                &outcome.summary,
                &name,
                o.controller,
                &outcome.controller_robot,
                &outcome.samples,
            );
        }
        runs.push(v);
    }
    if o.json {
        if runs.len() == 1 {
            outln!("{}", runs[0]);
        } else {
            outln!("{}", json!({ "runs": runs }));
        }
    }
    ExitCode::SUCCESS
}

pub fn to_json(s: &Summary, name: &str, controller: &str, robot: &Robot) -> serde_json::Value {
    json!({
        "robot": robot.name,
        "scenario": name,
        "controller": controller,
        "tension_limits_n": [robot.tension_min, robot.tension_max],
        "steps": s.steps,
        "max_translation_error_m": s.max_translation_error_m,
        "rms_translation_error_m": s.rms_translation_error_m,
        "max_estimated_translation_error_m": s.max_estimated_translation_error_m,
        "max_orientation_error_deg": s.max_orientation_error_deg,
        "rms_orientation_error_deg": s.rms_orientation_error_deg,
        "commanded_tension_min_n": s.commanded_tension_min_n,
        "commanded_tension_max_n": s.commanded_tension_max_n,
        "tension_limit_violations": s.tension_limit_violations,
        "plant_tension_min_n": s.plant_tension_min_n,
        "plant_tension_max_n": s.plant_tension_max_n,
        "qp_iterations_max": s.qp_iterations_max,
        "qp_not_converged": s.qp_not_converged,
        "fault_steps": s.fault_steps,
        "clipped_steps": s.clipped_steps,
        "path_margin_min_n": s.path_margin_min_n,
        "infeasible_time_s": s.infeasible_time_s,
        "diverged_at_s": s.diverged_at_s,
        "divergence": s.divergence,
    })
}

fn print_summary(s: &Summary, name: &str, controller: &str, robot: &Robot, samples: &[Sample]) {
    let seconds = samples.len() as f64 * robot.mpc.dt;
    outln!(
        "{}: {name}, {controller} controller, {seconds:.1} s ({} steps)",
        robot.name,
        s.steps
    );
    outln!(
        "  tracking      max {:.2} mm, rms {:.2} mm (as the controller estimates it: max {:.2} mm); orientation max {:.3}°, rms {:.3}°",
        s.max_translation_error_m * 1e3,
        s.rms_translation_error_m * 1e3,
        s.max_estimated_translation_error_m * 1e3,
        s.max_orientation_error_deg,
        s.rms_orientation_error_deg
    );
    outln!(
        "  commanded τ   [{:.1}, {:.1}] N within limits [{}, {}] N: {} violation(s)",
        s.commanded_tension_min_n,
        s.commanded_tension_max_n,
        robot.tension_min,
        robot.tension_max,
        s.tension_limit_violations
    );
    outln!(
        "  plant τ       [{:.1}, {:.1}] N",
        s.plant_tension_min_n,
        s.plant_tension_max_n
    );
    outln!(
        "  solver        ≤ {} QP iterations, {} at the cap, {} faulty step(s), {} clipped step(s)",
        s.qp_iterations_max,
        s.qp_not_converged,
        s.fault_steps,
        s.clipped_steps
    );
    if let (Some(t), Some(why)) = (s.diverged_at_s, s.divergence) {
        outln!("  DIVERGED      at {t:.3} s: {why}; the run stopped there");
    }
    if s.path_margin_min_n < 0.0 {
        outln!(
            "  feasibility   the path leaves the wrench-feasible region for {:.1} s (by up to {:.1} N)",
            s.infeasible_time_s, -s.path_margin_min_n
        );
    } else {
        outln!(
            "  feasibility   the path stays {:.1} N inside the limits",
            s.path_margin_min_n
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant file's creep branches fill the simulator's fixed-size cable
    /// state: the description takes no more than the simulator holds.
    #[test]
    fn the_creep_branches_a_plant_file_takes_fit_the_simulator() {
        assert_eq!(
            cdpr_codegen::plant_section::MAX_CREEP_BRANCHES,
            cdpr_simulator::plant::MAX_BRANCHES
        );
    }

    #[test]
    fn numbers_in_the_plant_description() {
        assert_eq!(number(12.0), "12");
        assert_eq!(number(1.64e-3), "0.00164");
        assert_eq!(number(10.610_33), "10.6");
        assert_eq!(number(0.35), "0.35");
        assert_eq!(number(37.1), "37.1");
        assert_eq!(number(0.0), "0");
    }
}
