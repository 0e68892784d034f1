//! `cdpr simulate ROBOT` without a scenario: the paper's experiments
//! (section IV) side by side, the MPC against the baseline, with the
//! paper's hardware figures next to them, and the plots of every run.

use crate::controllers::ControllerKind;
use crate::plants::PlantChoice;
use crate::run::{simulate, to_json, Run};
use cdpr_reference::robot::Robot;
use cdpr_simulator::scenarios::{scenario_sized, sizing, SCENARIOS};
use serde_json::json;
use std::path::Path;
use std::process::ExitCode;

/// What the experiments run on.
pub struct Setup<'a> {
    pub robot: &'a Robot,
    /// The plants, each experiment run on every one.
    pub plants: &'a [PlantChoice],
    /// The MPC: reference or generated.
    pub controller: ControllerKind,
    pub json: bool,
    pub plot: Option<&'a Path>,
}

/// The paper's figures on HRPCable for each scenario.
fn paper(scenario: &str) -> &'static str {
    match scenario {
        "pick-and-place" => "TE < 4.5 mm, OE < 0.3°",
        "pick-and-place-reduced" => "TE > 250 mm, OE ~8°, limits kept",
        "payload" => "TE < 6 mm, OE < 0.14°",
        _ => "(not in the paper: the mass on at once)",
    }
}

/// One run of the experiments: which experiment, MPC or baseline, the
/// controller that ran, the plant, and what came of it.
struct Row {
    name: &'static str,
    label: &'static str,
    controller: String,
    plant: &'static str,
    outcome: crate::run::Outcome,
}

pub fn run(s: &Setup) -> ExitCode {
    if s.controller == ControllerKind::Baseline {
        errln!("error: the experiments run the MPC and the baseline side by side; give --controller reference or generated (or a --scenario)");
        return ExitCode::FAILURE;
    }
    let Some((rows, notes)) = run_all(s) else {
        return ExitCode::FAILURE;
    };
    if s.json {
        print_json(s, &rows);
    } else {
        print_table(s, &rows, &notes);
    }
    ExitCode::SUCCESS
}

/// Every experiment on every plant, MPC and baseline, plotted when asked;
/// the rows and the notes on them (None: an error, printed).
fn run_all(s: &Setup) -> Option<(Vec<Row>, Vec<String>)> {
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    // One sizing (a few hundred LPs) for all four experiments.
    let sized = sizing(s.robot);
    for &name in SCENARIOS {
        let sc = scenario_sized(s.robot, name, &sized);
        // The generated code has its limits baked in: a changed limit runs the reference.
        let mpc = if s.controller == ControllerKind::Generated && sc.tension_max.is_some() {
            notes.push(format!(
                "{name}: the reference MPC (the generated one has τ_max = {} baked in)",
                s.robot.tension_max
            ));
            ControllerKind::Reference
        } else {
            s.controller
        };
        for plant in s.plants {
            for (label, controller) in [("MPC", mpc), ("baseline", ControllerKind::Baseline)] {
                let outcome = match simulate(&Run {
                    robot: s.robot,
                    plant_robot: &plant.robot,
                    plant_params: &plant.params,
                    trajectory: &sc.trajectory,
                    tension_max: sc.tension_max,
                    controller,
                }) {
                    Ok(o) => o,
                    Err(e) => {
                        errln!("{e}");
                        return None;
                    }
                };
                if let Some(dir) = s.plot {
                    let mut dir = dir.join(name).join(label.to_lowercase());
                    if s.plants.len() > 1 {
                        dir = dir.join(plant.fidelity.label());
                    }
                    let title = format!("{name}, {label}");
                    if let Err(e) = crate::plot::write_plots(
                        &dir,
                        &outcome.samples,
                        &outcome.controller_robot,
                        &title,
                    ) {
                        errln!("error: cannot write plots to {}: {e}", crate::shown(&dir));
                        return None;
                    }
                }
                rows.push(Row {
                    name,
                    label,
                    controller: controller.name().to_string(),
                    plant: plant.fidelity.label(),
                    outcome,
                });
            }
        }
    }
    Some((rows, notes))
}

/// The experiments as one JSON object: the robot, the plants and every run.
fn print_json(s: &Setup, rows: &[Row]) {
    let runs: Vec<_> = rows
        .iter()
        .map(|r| {
            let o = &r.outcome;
            let mut v = to_json(&o.summary, r.name, &r.controller, &o.controller_robot);
            v["role"] = json!(r.label);
            v["plant"] = json!(r.plant);
            v["paper"] = json!(paper(r.name));
            v
        })
        .collect();
    let plants: Vec<_> = s
        .plants
        .iter()
        .map(|p| json!({ "plant": p.fidelity.label(), "description": p.described }))
        .collect();
    outln!(
        "{}",
        json!({ "robot": s.robot.name, "plants": plants, "experiments": runs })
    );
}

/// The experiments as a table beside the paper's figures, then the plants,
/// what went wrong in any run, and where the plots are.
fn print_table(s: &Setup, rows: &[Row], notes: &[String]) {
    outln!(
        "{}: the paper's experiments in simulation (Santos, Chemori, Gouttefarde, ICRA 2020, section IV)",
        s.robot.name
    );
    outln!(
        "TE: translation error, OE: orientation error (plant's true pose against the desired one); est. TE: the error as the controller's own pose estimate sees it (the paper's robot had no external measurement)"
    );
    outln!();
    outln!(
        "{:<24} {:<9} {:<10} {:>10} {:>10} {:>10} {:>9}  {:<16} {:>10} {:>7}  paper (HRPCable hardware)",
        "experiment",
        "",
        "plant",
        "max TE",
        "rms TE",
        "est. TE",
        "max OE",
        "commanded τ, N",
        "violations",
        "clipped"
    );
    let mut last = "";
    for r in rows {
        let m = &r.outcome.summary;
        let shown = if r.name != last { r.name } else { "" };
        last = r.name;
        outln!(
            "{:<24} {:<9} {:<10} {:>7.2} mm {:>7.2} mm {:>7.2} mm {:>8.3}°  [{:>5.1}, {:>5.1}]   {:>10} {:>7}  {}",
            shown,
            r.label,
            r.plant,
            m.max_translation_error_m * 1e3,
            m.rms_translation_error_m * 1e3,
            m.max_estimated_translation_error_m * 1e3,
            m.max_orientation_error_deg,
            m.commanded_tension_min_n,
            m.commanded_tension_max_n,
            m.tension_limit_violations,
            m.clipped_steps,
            if !shown.is_empty() { paper(r.name) } else { "" }
        );
    }
    outln!();
    for plant in s.plants {
        outln!("{}", plant.described);
    }
    for r in rows {
        let (name, label, plant) = (r.name, r.label, r.plant);
        let m = &r.outcome.summary;
        if label == "MPC" && plant == "exact" && m.path_margin_min_n < 0.0 {
            outln!(
                "{name}: with τ_max = {} N the desired path leaves the wrench-feasible region for {:.1} s, by up to {:.1} N",
                r.outcome.controller_robot.tension_max, m.infeasible_time_s, -m.path_margin_min_n
            );
        }
        if m.fault_steps > 0 {
            outln!(
                "{name} ({label}, {plant} plant): {} faulty step(s)",
                m.fault_steps
            );
        }
        if let (Some(t), Some(why)) = (m.diverged_at_s, m.divergence) {
            outln!("{name} ({label}, {plant} plant): DIVERGED at {t:.3} s ({why}); the run stopped there");
        }
    }
    for note in notes {
        outln!("{note}");
    }
    outln!("violations: control steps with a commanded tension outside the controller's limits; clipped: baseline steps whose demanded wrench no tension inside the limits could produce");
    if let Some(dir) = s.plot {
        let plants = if s.plants.len() > 1 {
            "/{exact,realistic}"
        } else {
            ""
        };
        outln!(
            "plots: {}/<experiment>/{{mpc,baseline}}{plants}/{{pose,errors,tensions}}.svg",
            crate::shown(dir)
        );
    }
}
