//! One closed-loop run of a controller on a plant (what `cdpr simulate`,
//! the experiments and `cdpr tune` all do), and its summary as JSON.

use crate::controllers::ControllerKind;
use cdpr_reference::robot::Robot;
use cdpr_simulator::closed_loop::{run, Sample};
use cdpr_simulator::scenarios::{summarize, Summary};
use cdpr_simulator::{Plant, PlantParams, Trajectory};
use serde_json::json;

/// One closed-loop run, set up.
pub struct Run<'a> {
    pub robot: &'a Robot,
    pub plant_robot: &'a Robot,
    pub plant_params: &'a PlantParams,
    pub trajectory: &'a Trajectory,
    pub tension_max: Option<f64>,
    pub controller: ControllerKind,
}

/// What a run gave: its samples, its summary and the controller's robot (its limits).
pub struct Outcome {
    pub samples: Vec<Sample>,
    pub summary: Summary,
    pub controller_robot: Robot,
}

/// The largest `tension.max` a description may give (`cdpr_description::limits`).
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
    let mut controller = r.controller.build(robot, &controller_robot)?;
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

/// A run's summary as JSON: every field of [`Summary`] under its own name,
/// with the run's robot, scenario, controller and limits.
pub fn to_json(s: &Summary, name: &str, controller: &str, robot: &Robot) -> serde_json::Value {
    let mut v = summary_json(s);
    v["robot"] = json!(robot.name);
    v["scenario"] = json!(name);
    v["controller"] = json!(controller);
    v["tension_limits_n"] = json!([robot.tension_min, robot.tension_max]);
    v
}

/// `s` as a JSON object (a non-finite number becomes null).
pub fn summary_json(s: &Summary) -> serde_json::Value {
    serde_json::to_value(s).unwrap_or_else(|e| json!({ "error": e.to_string() }))
}
