//! `cdpr faults ROBOT`: the closed-loop fault campaign (`cdpr_simulator::faults`)
//! through the generated firmware loop (`DriveLoop`: sensor checks, the step,
//! the fault hold), or the reference controller, summarised in a table.

use crate::controllers::FaultController;
use cdpr_simulator::closed_loop::run_with_failures;
use cdpr_simulator::faults::{
    case_outcome, fault_case, first_failure, CaseOutcome, FaultCase, FAULT_CASES,
};
use cdpr_simulator::Plant;
use serde_json::json;
use std::path::Path;
use std::process::ExitCode;

pub fn run(
    robot_path: &Path,
    only: Option<&str>,
    controller: FaultController,
    json_out: bool,
) -> ExitCode {
    let Some(checked) = crate::load(robot_path) else {
        return ExitCode::FAILURE;
    };
    let Some(params) = crate::plants::plant_params_or_report(robot_path, &checked) else {
        return ExitCode::FAILURE;
    };
    let robot = checked.robot;
    let names: Vec<&str> = match only {
        Some(n) if FAULT_CASES.contains(&n) => vec![n],
        Some(n) => {
            errln!(
                "error: unknown fault case `{n}`; expected one of {}",
                FAULT_CASES.join(", ")
            );
            return ExitCode::FAILURE;
        }
        None => FAULT_CASES.to_vec(),
    };
    let mut rows = Vec::new();
    for name in names {
        let Some(case) = fault_case(&robot, &params, name) else {
            continue;
        };
        let mut loop_controller = match controller.build(&robot) {
            Ok(c) => c,
            Err(e) => {
                errln!("{e}");
                return ExitCode::FAILURE;
            }
        };
        let mut plant = Plant::at_home(&case.plant_robot, case.plant_params.clone());
        let samples = run_with_failures(
            loop_controller.as_mut(),
            &robot,
            &mut plant,
            &case.trajectory,
            case.trajectory.duration(),
            &case.failures,
        );
        let outcome = case_outcome(&robot, &samples, &plant);
        rows.push((case, outcome));
    }
    if json_out {
        print_json(&robot, controller, &rows);
    } else {
        print_table(&robot, controller, &rows);
    }
    ExitCode::SUCCESS
}

/// The worst QP iteration count and step time over the cases.
fn worst(rows: &[(FaultCase, CaseOutcome)]) -> (usize, u64) {
    let iterations = rows
        .iter()
        .map(|r| r.1.summary.qp_iterations_max)
        .max()
        .unwrap_or(0);
    let time = rows
        .iter()
        .map(|r| r.1.summary.step_time_max_ns)
        .max()
        .unwrap_or(0);
    (iterations, time)
}

fn print_json(
    robot: &cdpr_reference::robot::Robot,
    controller: FaultController,
    rows: &[(FaultCase, CaseOutcome)],
) {
    let (worst_iterations, worst_time) = worst(rows);
    let cases: Vec<_> = rows
        .iter()
        .map(|(case, o)| {
            let mut v = crate::run::summary_json(&o.summary);
            v["case"] = json!(case.name);
            v["description"] = json!(case.description);
            v["stopped_at_s"] = json!(o.stopped_at);
            v["drift_after_stop_m"] = json!(o.drift.map(|d| d.0));
            v["drift_after_stop_deg"] = json!(o.drift.map(|d| d.1));
            v["failure_at_s"] = json!(first_failure(case));
            v["under_control"] = json!(o.under_control());
            v
        })
        .collect();
    outln!(
        "{}",
        json!({
            "robot": robot.name,
            "controller": controller.name(),
            "qp_max_iterations": robot.mpc.qp_max_iterations,
            "worst_qp_iterations": worst_iterations,
            "worst_step_time_ns": worst_time,
            "cases": cases,
        })
    );
}

fn print_table(
    robot: &cdpr_reference::robot::Robot,
    controller: FaultController,
    rows: &[(FaultCase, CaseOutcome)],
) {
    let (worst_iterations, worst_time) = worst(rows);
    outln!(
        "{}: fault campaign, {} controller{}, limits [{}, {}] N",
        robot.name,
        controller.name(),
        if controller == FaultController::Generated {
            " inside its DriveLoop"
        } else {
            ""
        },
        robot.tension_min,
        robot.tension_max
    );
    outln!();
    outln!("| case | what is wrong | max TE | max OE | commanded τ, N | plant τ, N | violations | QP iter. max | held / stopped | step median / max | under control |");
    outln!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (case, o) in rows {
        let s = &o.summary;
        let drifted = o.drift.map_or(String::new(), |(t, r)| {
            format!(", then moved {:.2} mm / {:.3}°", t * 1e3, r)
        });
        let held = match (first_failure(case), o.stopped_at) {
            (Some(at), Some(stop)) => format!(
                "{} cycles; stopped {:.2} s after the failure{drifted}",
                s.fault_steps,
                stop - at
            ),
            (_, Some(stop)) => format!("{} cycles; stopped at {stop:.2} s{drifted}", s.fault_steps),
            _ => format!("{} cycles", s.fault_steps),
        };
        outln!(
            "| {} | {} | {:.2} mm | {:.3}° | {:.1} - {:.1} | {:.1} - {:.1} | {} | {} | {} | {:.1} / {:.1} µs | {} |",
            case.name,
            case.description,
            s.max_translation_error_m * 1e3,
            s.max_orientation_error_deg,
            s.commanded_tension_min_n,
            s.commanded_tension_max_n,
            s.plant_tension_min_n,
            s.plant_tension_max_n,
            s.tension_limit_violations,
            s.qp_iterations_max,
            held,
            s.step_time_median_ns as f64 / 1e3,
            s.step_time_max_ns as f64 / 1e3,
            if o.under_control() { "yes" } else { "**no**" }
        );
    }
    outln!();
    outln!(
        "worst QP iterations over all cases: {worst_iterations} (cap {}); worst step time: {:.1} µs (dt = {} ms)",
        robot.mpc.qp_max_iterations,
        worst_time as f64 / 1e3,
        robot.mpc.dt * 1e3
    );
    if !rows.iter().all(|(_, o)| o.under_control()) {
        outln!("some cases were not under control (see the last column)");
    }
}
