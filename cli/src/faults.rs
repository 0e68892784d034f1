//! `cdpr faults ROBOT`: the closed-loop fault campaign (`cdpr_simulator::faults`)
//! through the generated firmware loop (`DriveLoop`: sensor checks, the step,
//! the fault hold), or the reference controller, summarised in a table.

use cdpr_reference::controller::Controller;
use cdpr_simulator::closed_loop::{run_with_failures, LoopController};
use cdpr_simulator::faults::{drift_after, fault_case, first_failure, under_control, FAULT_CASES};
use cdpr_simulator::generated::generated_drive_loop;
use cdpr_simulator::scenarios::summarize;
use cdpr_simulator::Plant;
use serde_json::json;
use std::path::Path;
use std::process::ExitCode;

pub fn run(robot_path: &Path, only: Option<&str>, controller: &str, json_out: bool) -> ExitCode {
    let Some(checked) = crate::load(robot_path) else {
        return ExitCode::FAILURE;
    };
    let Some(params) = crate::simulate::plant_params_or_report(robot_path, &checked) else {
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
        let mut loop_controller: Box<dyn LoopController> = match controller {
            "generated" => match generated_drive_loop(&robot.name) {
                Some(c) => c,
                None => {
                    errln!("error: no generated controller named `{}` in generated/; run `cdpr regen` (or give --controller reference)", robot.name);
                    return ExitCode::FAILURE;
                }
            },
            "reference" => Box::new(Controller::new(robot.clone())),
            other => {
                errln!("error: unknown controller `{other}`; expected generated or reference");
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
        // Stopped by the drive glue, or (the bare controller) holding from
        // some step to the end for longer than the glue's hold time.
        let hold_steps = (robot.drives.fault_hold_time / robot.mpc.dt).ceil() as usize;
        let held_from = samples
            .iter()
            .rposition(|s| !s.step.status.is_fault())
            .map_or(0, |k| k + 1);
        let stop = samples
            .iter()
            .position(|s| s.step.stopped)
            .or((samples.len() - held_from > hold_steps).then_some(held_from));
        let translation_axes = if robot.motion == cdpr_reference::robot::Motion::Planar {
            2
        } else {
            3
        };
        let (summary, drift) = match stop {
            Some(k) => {
                let mut s = summarize(&samples[..k], &robot);
                let after = summarize(&samples[k..], &robot);
                s.plant_tension_min_n = s.plant_tension_min_n.min(after.plant_tension_min_n);
                s.plant_tension_max_n = s.plant_tension_max_n.max(after.plant_tension_max_n);
                s.tension_limit_violations += after.tension_limit_violations;
                s.fault_steps += after.fault_steps;
                (s, Some(drift_after(&samples, k, translation_axes)))
            }
            None => (summarize(&samples, &robot), None),
        };
        let mut summary = summary;
        summary.diverged_at_s = plant.diverged().map(|(t, _)| t);
        summary.divergence = plant.diverged().map(|(_, why)| why.describe());
        let stopped_at = stop.map(|k| samples[k].time);
        rows.push((case, summary, stopped_at, drift));
    }
    let cap = robot.mpc.qp_max_iterations;
    let worst_iterations = rows
        .iter()
        .map(|r| r.1.qp_iterations_max)
        .max()
        .unwrap_or(0);
    let worst_time = rows.iter().map(|r| r.1.step_time_max_ns).max().unwrap_or(0);
    let all_under_control = rows.iter().all(|r| under_control(&r.1, r.3));
    if json_out {
        let cases: Vec<_> = rows
            .iter()
            .map(|(case, s, stopped_at, drift)| {
                json!({
                    "case": case.name,
                    "description": case.description,
                    "max_translation_error_m": s.max_translation_error_m,
                    "max_orientation_error_deg": s.max_orientation_error_deg,
                    "commanded_tension_min_n": s.commanded_tension_min_n,
                    "commanded_tension_max_n": s.commanded_tension_max_n,
                    "plant_tension_min_n": s.plant_tension_min_n,
                    "plant_tension_max_n": s.plant_tension_max_n,
                    "tension_limit_violations": s.tension_limit_violations,
                    "qp_iterations_max": s.qp_iterations_max,
                    "qp_not_converged": s.qp_not_converged,
                    "fault_steps": s.fault_steps,
                    "sensor_fault_steps": s.sensor_fault_steps,
                    "stopped_at_s": stopped_at,
                    "diverged_at_s": s.diverged_at_s,
                    "drift_after_stop_m": drift.map(|d| d.0),
                    "drift_after_stop_deg": drift.map(|d| d.1),
                    "failure_at_s": first_failure(case),
                    "step_time_median_ns": s.step_time_median_ns,
                    "step_time_max_ns": s.step_time_max_ns,
                    "under_control": under_control(s, *drift),
                })
            })
            .collect();
        outln!(
            "{}",
            json!({
                "robot": robot.name,
                "controller": controller,
                "qp_max_iterations": cap,
                "worst_qp_iterations": worst_iterations,
                "worst_step_time_ns": worst_time,
                "cases": cases,
            })
        );
        return ExitCode::SUCCESS;
    }
    outln!(
        "{}: fault campaign, {} controller{}, limits [{}, {}] N",
        robot.name,
        controller,
        if controller == "generated" {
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
    for (case, s, stopped_at, drift) in &rows {
        let drifted = drift.map_or(String::new(), |(t, r)| {
            format!(", then moved {:.2} mm / {:.3}°", t * 1e3, r)
        });
        let held = match (first_failure(case), stopped_at) {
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
            if under_control(s, *drift) { "yes" } else { "**no**" }
        );
    }
    outln!();
    outln!(
        "worst QP iterations over all cases: {worst_iterations} (cap {cap}); worst step time: {:.1} µs (dt = {} ms)",
        worst_time as f64 / 1e3,
        robot.mpc.dt * 1e3
    );
    if !all_under_control {
        outln!("some cases were not under control (see the last column)");
    }
    ExitCode::SUCCESS
}
