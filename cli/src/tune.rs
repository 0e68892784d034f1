//! `cdpr tune ROBOT.yaml`: search the dimensionless constants of the
//! derived tuning ([`cdpr_reference::tuning::Knobs`]) against the closed
//! loop's linearised margin and the robot's own experiments, and print the
//! YAML fragment of the MPC weights, tension-loop gains and disturbance gain
//! it found, with the figures before (the description as written) and after.
//!
//! **Score.** A tuning is admissible when the loop holding home is stable
//! and well damped ([`stability::margin_at`]); its score is the largest of
//! the pick-and-place translation error over 5 mm, its orientation error
//! over 0.3° and the payload run's translation error over 10 mm (the
//! acceptance figures of a new robot), plus 10 for any fault step, limit
//! violation or divergence. Below 1 every figure is met.
//!
//! **Search.** Coordinate descent in log space over β_p, β_v, α and T_d:
//! each constant in turn is multiplied and divided by the current factor,
//! a better score is kept, and the factor shrinks from 4 to 2 to √2 when a
//! sweep finds nothing. Each evaluation is two simulated runs (about 2-5 s
//! in release), so the search is bounded by `--evaluations`.

use crate::run::{simulate, Run};
use cdpr_codegen::Checked;
use cdpr_description::Tuning;
use cdpr_reference::tuning::Knobs;
use cdpr_simulator::scenarios::{scenario_sized, sizing};
use cdpr_simulator::stability;
use cdpr_simulator::PlantParams;
use std::path::Path;
use std::process::ExitCode;

/// The figures of one tuning.
#[derive(Clone, Debug)]
struct Figures {
    pick_te_mm: f64,
    pick_oe_deg: f64,
    payload_te_mm: f64,
    bad_steps: usize,
    radius: f64,
    damped: bool,
    score: f64,
}

/// The figures of `checked` on the plant of `params` (the description's
/// plant, checked once by `run`: a tuning does not change the plant).
fn evaluate(checked: &Checked, params: &PlantParams) -> Figures {
    let robot = &checked.robot;
    let margin = stability::margin_at(robot, robot, params, &robot.home);
    let (radius, damped) = margin
        .as_ref()
        .map_or((f64::NAN, false), |m| (m.spectral_radius, m.well_damped()));
    let s = sizing(robot);
    let mut figures = Figures {
        pick_te_mm: f64::INFINITY,
        pick_oe_deg: f64::INFINITY,
        payload_te_mm: f64::INFINITY,
        bad_steps: 0,
        radius,
        damped,
        score: f64::INFINITY,
    };
    for name in ["pick-and-place", "payload"] {
        let sc = scenario_sized(robot, name, &s);
        let Ok(outcome) = simulate(&Run {
            robot,
            plant_robot: robot,
            plant_params: params,
            trajectory: &sc.trajectory,
            tension_max: None,
            controller: crate::controllers::ControllerKind::Reference,
        }) else {
            return figures;
        };
        let summary = &outcome.summary;
        figures.bad_steps += summary.fault_steps
            + summary.tension_limit_violations
            + usize::from(summary.diverged_at_s.is_some());
        if name == "pick-and-place" {
            figures.pick_te_mm = 1e3 * summary.max_translation_error_m;
            figures.pick_oe_deg = summary.max_orientation_error_deg;
        } else {
            figures.payload_te_mm = 1e3 * summary.max_translation_error_m;
        }
    }
    let figures_score = (figures.pick_te_mm / 5.0)
        .max(figures.pick_oe_deg / 0.3)
        .max(figures.payload_te_mm / 10.0);
    let penalty = if figures.bad_steps > 0 { 10.0 } else { 0.0 };
    figures.score = if damped && figures_score.is_finite() {
        figures_score + penalty
    } else {
        f64::INFINITY
    };
    figures
}

fn line(label: &str, f: &Figures) -> String {
    format!(
        "  {label:<7} pick-and-place {:8.2} mm {:7.3}°   payload {:8.2} mm   faults+violations {:>4}   ρ {:.5}{}   score {:.3}",
        f.pick_te_mm,
        f.pick_oe_deg,
        f.payload_te_mm,
        f.bad_steps,
        f.radius,
        if f.damped { "" } else { " (not well damped)" },
        f.score
    )
}

/// Tune `path` with at most `evaluations` tunings tried.
pub fn run(path: &Path, evaluations: usize) -> ExitCode {
    let shown = crate::shown(path);
    let bytes = match cdpr_codegen::read_description(path, &path.display().to_string()) {
        Ok(b) => b,
        Err(d) => {
            errln!("{d}");
            return ExitCode::FAILURE;
        }
    };
    let Some(as_written) = crate::load(path) else {
        return ExitCode::FAILURE;
    };
    let Some(params) = crate::plants::plant_params_or_report(path, &as_written) else {
        return ExitCode::FAILURE;
    };
    let check = |knobs: Knobs| {
        cdpr_description::check_source_tuned(
            &shown,
            &bytes,
            &Tuning {
                knobs,
                rederive: true,
            },
        )
        .ok()
    };
    outln!("{shown}: tuning against the loop's margin at home and the robot's own pick-and-place and payload runs");
    let before = evaluate(&as_written, &params);
    outln!("{}", line("before", &before));
    let Some(best_checked) = check(Knobs::default()) else {
        return ExitCode::FAILURE;
    };
    let best = evaluate(&best_checked, &params);
    outln!("{}", line("derived", &best));
    let found = search(
        &check,
        &params,
        evaluations,
        Found {
            knobs: Knobs::default(),
            checked: best_checked,
            figures: best,
            used: 1,
        },
    );
    outln!("{}", line("after", &found.figures));
    print_tuned(&found);
    if found.figures.score < 1.0 {
        ExitCode::SUCCESS
    } else {
        errln!(
            "{shown}: warning: no tuning tried meets every figure (score {:.3} ≥ 1)",
            found.figures.score
        );
        ExitCode::FAILURE
    }
}

/// The best tuning a search has found, and how many it evaluated.
struct Found {
    knobs: Knobs,
    checked: Checked,
    figures: Figures,
    used: usize,
}

/// A coordinate search over the derivation's constants from `found`: each
/// constant scaled up and down by a factor that shrinks (4, 2, √2, …) when
/// no move improves the score, until `evaluations` tunings were tried.
fn search(
    check: &dyn Fn(Knobs) -> Option<Checked>,
    params: &PlantParams,
    evaluations: usize,
    mut found: Found,
) -> Found {
    let mut factor: f64 = 4.0;
    type Axis = fn(&mut Knobs) -> &mut f64;
    let axes: [(&str, Axis); 4] = [
        ("pose weight β_p", |k| &mut k.pose),
        ("velocity weight β_v", |k| &mut k.velocity),
        ("tension loop α", |k| &mut k.loop_gain),
        ("disturbance T_d", |k| &mut k.disturbance_time),
    ];
    'search: while found.used < evaluations && factor > 1.2 {
        let mut improved = false;
        for (name, axis) in axes {
            for step in [factor, 1.0 / factor] {
                if found.used >= evaluations {
                    break 'search;
                }
                let mut k = found.knobs;
                *axis(&mut k) *= step;
                let Some(c) = check(k) else {
                    continue;
                };
                found.used += 1;
                let f = evaluate(&c, params);
                if f.score < found.figures.score {
                    outln!("  {name} ×{step:.3}: score {:.3}", f.score);
                    found.figures = f;
                    found.knobs = k;
                    found.checked = c;
                    improved = true;
                    break;
                }
            }
        }
        if !improved {
            factor = factor.sqrt();
        }
    }
    found
}

/// The tuning found, as a fragment to paste into the description.
fn print_tuned(found: &Found) {
    let tuned: Vec<_> = found
        .checked
        .derived
        .iter()
        .filter(|d| {
            matches!(
                (d.section, d.key),
                ("mpc.weights", _)
                    | ("mpc", "disturbance_gain")
                    | ("tension_loop", "kp")
                    | ("tension_loop", "ki")
            )
        })
        .cloned()
        .collect();
    outln!(
        "  {} tunings tried (β_p {:.3e}, β_v {:.3e}, α {:.3}, T_d {:.3} s); paste into the description:",
        found.used,
        found.knobs.pose,
        found.knobs.velocity,
        found.knobs.loop_gain,
        found.knobs.disturbance_time
    );
    for l in cdpr_description::derive::fragment(&tuned).lines() {
        outln!("    {l}");
    }
}
