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
//! violation or divergence. Below 1 every figure is met. An inadmissible
//! tuning is ranked by how far its loop is from sound ([`Figures::unsound`]:
//! an unstable one by its growth rate, a lightly damped one by its damping
//! deficit) and not simulated: without that ranking a search that starts
//! from an unstable tuning (every published layout from its core fields at
//! a sampling of 2 ms, whose derivation is per period) had no better move
//! to take, and ended where it began.
//!
//! **Search.** Coordinate descent in log space over β_p, β_v, α, T_i and
//! T_d: each constant in turn is multiplied and divided by the current
//! factor, a better tuning is kept, and the factor shrinks from 4 to 2 to
//! √2 when a sweep finds nothing. An admissible evaluation is two simulated
//! runs (about 2-5 s in release), so the search is bounded by
//! `--evaluations`. A tuning is judged holding home; the one a search ends
//! with is then analysed at every pose `cdpr check` holds, and where its
//! loop is not well damped that pose is judged too and the search goes on
//! from there (at most [`MAX_JUDGED`] poses judged: each costs every
//! evaluation a linearisation; each round but the last gets half the
//! evaluations left): cogiro_loaded at 5 ms met every figure with
//! a tuning judged at home alone, and drifted at the top of its workspace.

use crate::run::{simulate, Run};
use cdpr_codegen::Checked;
use cdpr_description::Tuning;
use cdpr_reference::tuning::Knobs;
use cdpr_simulator::scenarios::{scenario_sized, sizing};
use cdpr_simulator::stability;
use cdpr_simulator::PlantParams;
use nalgebra::DVector;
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
    /// How far the loop holding home is from well damped: 0 when it is,
    /// in [0, 0.05) when stable but lightly damped (the damping deficit),
    /// 1 + its growth rate per second when unstable, ∞ when it could not
    /// be linearised.
    unsound: f64,
}

impl Figures {
    /// Whether this tuning is better than `other`: a sound loop before an
    /// unsound one, then the lower score, or among unsound ones the nearer
    /// to sound.
    fn better_than(&self, other: &Figures) -> bool {
        match (self.damped, other.damped) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => self.score < other.score,
            (false, false) => self.unsound < other.unsound,
        }
    }
}

/// [`Figures::unsound`] of a margin.
fn unsoundness(margin: Option<&stability::Margin>) -> f64 {
    let Some(m) = margin else {
        return f64::INFINITY;
    };
    if m.well_damped() {
        0.0
    } else if m.stable() {
        stability::LIGHT_DAMPING - m.min_damping
    } else if m.spectral_radius.is_finite() {
        1.0 + m.spectral_radius.ln() / m.period
    } else {
        f64::INFINITY
    }
}

/// The figures of `checked` on the plant of `params` (the description's
/// plant, checked once by `run`: a tuning does not change the plant), its
/// loop judged holding each of `judged` (home, and the poses a tuning found
/// before failed at); an unsound loop's runs only when `always_run` (the
/// search skips them).
fn evaluate(
    checked: &Checked,
    params: &PlantParams,
    judged: &[DVector<f64>],
    always_run: bool,
) -> Figures {
    let robot = &checked.robot;
    let margins: Option<Vec<stability::Margin>> =
        stability::margins_at(robot, robot, params, judged)
            .into_iter()
            .collect();
    let margin = margins.as_deref().and_then(stability::worst);
    let (radius, damped) = margin.map_or((f64::NAN, false), |m| {
        (
            m.spectral_radius,
            margins.iter().flatten().all(stability::Margin::well_damped),
        )
    });
    let s = sizing(robot);
    let mut figures = Figures {
        pick_te_mm: f64::INFINITY,
        pick_oe_deg: f64::INFINITY,
        payload_te_mm: f64::INFINITY,
        bad_steps: 0,
        radius,
        damped,
        score: f64::INFINITY,
        unsound: unsoundness(margin),
    };
    if !damped && !always_run {
        return figures;
    }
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
    let mut judged = vec![as_written.robot.home.clone()];
    let before = evaluate(&as_written, &params, &judged, true);
    outln!("{}", line("before", &before));
    let Some(best_checked) = check(Knobs::default()) else {
        return ExitCode::FAILURE;
    };
    let best = evaluate(&best_checked, &params, &judged, true);
    outln!("{}", line("derived", &best));
    let mut previous: Option<Found> = None;
    let mut found = Found {
        knobs: Knobs::default(),
        checked: best_checked,
        figures: best,
        used: 1,
    };
    // Home is judged every time; a pose where the tuning found then fails
    // is judged too from then on, at most MAX_JUDGED of them.
    let everywhere = loop {
        // Half of what is left for each round but the last, so that a pose
        // found failing still has evaluations to be searched for.
        let budget = if judged.len() < MAX_JUDGED {
            found.used + (evaluations.saturating_sub(found.used) / 2).max(1)
        } else {
            evaluations
        };
        found = search(&check, &params, &judged, budget, found);
        let failing = if found.figures.damped {
            failing_pose(&found.checked, &params)
        } else {
            None
        };
        match failing {
            Some(pose) if judged.len() < MAX_JUDGED && found.used < evaluations => {
                outln!(
                    "  also judged from now on: the loop holding {}",
                    pose_text(&pose)
                );
                judged.push(pose);
                let figures = evaluate(&found.checked, &params, &judged, false);
                previous.get_or_insert_with(|| found.clone());
                found.figures = figures;
            }
            Some(_) => break false,
            None => break found.figures.damped,
        }
    };
    // A round that found nothing sound at the poses added is no better than
    // the tuning it started from, sound at home and meeting its figures.
    if !found.figures.damped {
        if let Some(mut kept) = previous {
            outln!("  no tuning tried is well damped at every pose judged: the first one sound holding home is kept");
            kept.used = found.used;
            found = kept;
        }
    }
    outln!("{}", line("after", &found.figures));
    print_tuned(&found);
    if found.figures.score < 1.0 && everywhere {
        ExitCode::SUCCESS
    } else if found.figures.score < 1.0 {
        errln!("{shown}: warning: the tuning found meets every figure but its loop is not well damped at every pose (above): `cdpr check` will say so; more `--evaluations` may find one");
        ExitCode::FAILURE
    } else {
        errln!(
            "{shown}: warning: no tuning tried meets every figure (score {:.3} ≥ 1)",
            found.figures.score
        );
        ExitCode::FAILURE
    }
}

/// Most poses the search judges a tuning at (home and those found failing).
const MAX_JUDGED: usize = 4;

fn pose_text(p: &DVector<f64>) -> String {
    let items: Vec<String> = p.iter().map(|x| format!("{x:.3}")).collect();
    format!("[{}]", items.join(", "))
}

/// The tuning, analysed at every pose `cdpr check` holds: the least margin
/// printed, and the pose where the loop is not well damped, if any (the
/// least damped of them).
fn failing_pose(checked: &Checked, params: &PlantParams) -> Option<DVector<f64>> {
    let robot = &checked.robot;
    let margins = stability::analyse(robot, robot, params);
    let Some(least) = stability::worst(&margins) else {
        return Some(robot.home.clone());
    };
    outln!(
        "  checked at {} poses: the least, holding {}: ρ = {:.5}, least damping ζ = {:.3} at {:.2} Hz",
        margins.len(),
        pose_text(&least.pose),
        least.spectral_radius,
        least.min_damping,
        least.min_damping_hz,
    );
    (!least.well_damped()).then(|| least.pose.clone())
}

/// The best tuning a search has found, and how many it evaluated.
#[derive(Clone)]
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
    judged: &[DVector<f64>],
    evaluations: usize,
    mut found: Found,
) -> Found {
    let mut factor: f64 = 4.0;
    type Axis = fn(&mut Knobs) -> &mut f64;
    let axes: [(&str, Axis); 5] = [
        ("pose weight β_p", |k| &mut k.pose),
        ("velocity weight β_v", |k| &mut k.velocity),
        ("tension loop α", |k| &mut k.loop_gain),
        ("tension loop T_i / Δt", |k| &mut k.integral_periods),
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
                let f = evaluate(&c, params, judged, false);
                if f.better_than(&found.figures) {
                    if f.damped {
                        outln!("  {name} ×{step:.3}: score {:.3}", f.score);
                    } else {
                        outln!(
                            "  {name} ×{step:.3}: ρ {:.5}, not yet well damped",
                            f.radius
                        );
                    }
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
        "  {} tunings tried (β_p {:.3e}, β_v {:.3e}, α {:.3}, T_i {:.0} Δt, T_d {:.3} s); paste into the description:",
        found.used,
        found.knobs.pose,
        found.knobs.velocity,
        found.knobs.loop_gain,
        found.knobs.integral_periods,
        found.knobs.disturbance_time
    );
    for l in cdpr_description::derive::fragment(&tuned).lines() {
        outln!("    {l}");
    }
}
