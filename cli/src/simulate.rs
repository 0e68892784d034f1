//! `cdpr simulate`: a closed-loop run on the simulated plant, summarised.

use crate::controllers::ControllerKind;
use cdpr_reference::robot::Robot;
use cdpr_simulator::closed_loop::Sample;
use cdpr_simulator::scenarios::{scenario, Summary, SCENARIOS};
use cdpr_simulator::Trajectory;
use serde_json::json;
use std::path::Path;
use std::process::ExitCode;

use crate::plants::{plant_params_or_report, realistic_choice, Fidelity, PlantChoice};
use crate::run::{simulate, to_json, Run};

/// What `cdpr simulate` was asked.
pub struct Options<'a> {
    pub robot: &'a Path,
    pub scenario: Option<&'a str>,
    pub trajectory: Option<&'a Path>,
    pub plant: Option<&'a Path>,
    pub controller: ControllerKind,
    pub tension_max: Option<f64>,
    pub json: bool,
    pub plot: Option<&'a Path>,
    pub fidelity: Option<Fidelity>,
}

fn load_trajectory(path: &Path, robot: &Robot) -> Option<Trajectory> {
    let shown = path.display().to_string();
    let parsed = cdpr_description::read_description(path, &shown).and_then(|bytes| {
        let limits = cdpr_description::trajectory::TrajectoryLimits {
            dof: robot.dof(),
            dt: robot.mpc.dt,
            max_steps: cdpr_simulator::closed_loop::MAX_STEPS,
        };
        cdpr_description::trajectory::parse_trajectory(&shown, &bytes, limits)
    });
    match parsed {
        Ok(t) => Some(t),
        Err(d) => {
            errln!("{d}");
            None
        }
    }
}

pub fn run_simulation(o: &Options) -> ExitCode {
    let Some((robot, plants)) = load_plants(o) else {
        return ExitCode::FAILURE;
    };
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
        let shown = RunShown {
            name: &name,
            introduce: plants.len() > 1 || plant.fidelity == Fidelity::Realistic,
            plot: o.plot.map(|dir| {
                if plants.len() > 1 {
                    dir.join(plant.fidelity.label())
                } else {
                    dir.to_path_buf()
                }
            }),
        };
        let run = Run {
            robot: &robot,
            plant_robot: &plant.robot,
            plant_params: &plant.params,
            trajectory: &trajectory,
            tension_max: o.tension_max.or(scenario_max),
            controller: o.controller,
        };
        match run_and_show(o, &run, plant, &shown) {
            Some(v) => runs.push(v),
            None => return ExitCode::FAILURE,
        }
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

/// The controller's robot and the plants `o` asks for (the plant file laid
/// over the description; errors printed, None).
fn load_plants(o: &Options) -> Option<(Robot, Vec<PlantChoice>)> {
    let checked = crate::load(o.robot)?;
    let robot = checked.robot.clone();
    let plant_checked = match o.plant {
        Some(p) => crate::load_plant(p, o.robot)?,
        None => checked,
    };
    let plant_params = plant_params_or_report(o.plant.unwrap_or(o.robot), &plant_checked)?;
    let given_step = plant_checked.plant.integration_step;
    let plant_section = plant_checked.plant.clone();
    let plant_robot = plant_checked.robot;
    if plant_robot.cable_count() != robot.cable_count() || plant_robot.motion != robot.motion {
        errln!("error: the plant has {} cables ({:?}), the controller {} ({:?}); expected the same robot with other parameters", plant_robot.cable_count(), plant_robot.motion, robot.cable_count(), robot.motion);
        return None;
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
            Fidelity::Realistic => {
                match realistic_choice(&plant_robot, &plant_params, &plant_section, given_step) {
                    Ok(c) => c,
                    Err(e) => {
                        errln!("{e}");
                        return None;
                    }
                }
            }
            _ => PlantChoice {
                fidelity: Fidelity::Exact,
                robot: plant_robot.clone(),
                params: plant_params.clone(),
                described: "exact plant: the description itself (with the delay and load-pin filter its drives declare; noise, quantisation and the winch lag)".into(),
            },
        });
    }
    Some((robot, plants))
}

/// How one run is shown: its name, whether its plant is introduced, where its plots go.
struct RunShown<'a> {
    name: &'a str,
    introduce: bool,
    plot: Option<std::path::PathBuf>,
}

/// One run on `plant`: simulated, plotted, printed unless JSON was asked;
/// its JSON (None: an error, printed).
fn run_and_show(
    o: &Options,
    run: &Run,
    plant: &PlantChoice,
    shown: &RunShown,
) -> Option<serde_json::Value> {
    let outcome = match simulate(run) {
        Ok(o) => o,
        Err(e) => {
            errln!("{e}");
            return None;
        }
    };
    if let Some(dir) = &shown.plot {
        if let Err(e) =
            crate::plot::write_plots(dir, &outcome.samples, &outcome.controller_robot, shown.name)
        {
            errln!("error: cannot write plots to {}: {e}", crate::shown(dir));
            return None;
        }
    }
    let mut v = to_json(
        &outcome.summary,
        shown.name,
        o.controller.name(),
        &outcome.controller_robot,
    );
    v["plant"] = json!(plant.fidelity.label());
    v["plant_description"] = json!(plant.described);
    if !o.json {
        // The exact plant alone needs no introduction; any realistic one does.
        if shown.introduce {
            outln!("{}", plant.described);
        }
        print_summary(
            &outcome.summary,
            shown.name,
            o.controller.name(),
            &outcome.controller_robot,
            &outcome.samples,
        );
    }
    Some(v)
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
