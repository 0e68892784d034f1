//! `cdpr tune ROBOT.yaml`: search the dimensionless constants of the
//! derived tuning ([`cdpr_reference::tuning::Knobs`]) against the closed
//! loop's linearised margin and the robot's own experiments, and print the
//! YAML fragment of the MPC weights, tension-loop gains and disturbance gain
//! it found, with the figures before (the description as written) and after.
//!
//! **Score.** A tuning is admissible when the loop holding each judged pose
//! (home, and those below) is stable and well damped
//! ([`stability::margins_at`]); its score is the largest of
//! the pick-and-place translation error over 5 mm, its orientation error
//! over 0.3° and the payload run's translation error over 10 mm (the
//! acceptance figures of a new robot), plus 10 for any fault step, limit
//! violation or divergence. Below 1 every figure is met. An inadmissible
//! tuning is ranked by how far its loop is from sound ([`Figures::unsound`]:
//! an unstable one by its growth rate, a lightly damped one by its damping
//! deficit) and not simulated: without that ranking a search that starts
//! from an unstable tuning (seven of the eight layouts of `tests/layouts/`
//! from their core fields at a sampling of 2 ms with one control move per
//! period, whose derivation is then per period) had no better move to take,
//! and ended where it began. A loop
//! that cannot be linearised (it diverges or saturates while settling)
//! ranks last, and ties with any other such.
//!
//! **Search.** Coordinate descent in log space over β_p, β_v, α, T_i and
//! T_d: each constant in turn is multiplied and divided by the current
//! factor, a better tuning is kept, and the factor shrinks from 4 to 2 to
//! √2 when a sweep finds nothing. An admissible evaluation is two simulated
//! runs (about 2-5 s in release), so the search is bounded by
//! `--evaluations`. A tuning is judged holding home; the one a round of
//! the search ends with is analysed at every pose `cdpr check` holds, and
//! where its loop is not well damped (or not linearised) that pose is
//! judged too and the search goes on from there (at most [`MAX_JUDGED`]
//! poses judged: each costs every evaluation a linearisation; while a pose
//! may still be added a round gets half the evaluations left, and a round
//! that used its budget without converging is followed by another).
//! Judged at home alone, cogiro_loaded at 5 ms met every figure with a
//! tuning unstable at its yawed pose (ρ 1.00010). Reported is the
//! best tuning sound at every pose, else the last one sound at the poses
//! judged, else the nearest to sound; the exit code is 0 only for one that
//! meets every figure and is well damped at every pose.

use crate::check::pose_text;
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
    /// How far the loop at the judged poses (the worst of them) is from
    /// well damped: 0 when it is, the damping deficit 0.05 − ζ when stable
    /// but lightly damped (below 0.06: a stable oscillatory mode has
    /// ζ > −0.66 Δt/s), 1 + its growth rate per second when unstable, ∞
    /// when it could not be linearised.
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

/// The loop of `checked` judged holding each of `judged`: the worst
/// margin's ρ, whether every pose is well damped, and
/// [`Figures::unsound`].
fn judgement(checked: &Checked, params: &PlantParams, judged: &[DVector<f64>]) -> (f64, bool, f64) {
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
    (radius, damped, unsoundness(margin))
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
    let (radius, damped, unsound) = judgement(checked, params, judged);
    let s = sizing(robot);
    let mut figures = Figures {
        pick_te_mm: f64::INFINITY,
        pick_oe_deg: f64::INFINITY,
        payload_te_mm: f64::INFINITY,
        bad_steps: 0,
        radius,
        damped,
        score: f64::INFINITY,
        unsound,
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
    outln!("{shown}: tuning against the loop's margin at home (and where a tuning found fails) and the robot's own pick-and-place and payload runs");
    let mut judged = vec![as_written.robot.home.clone()];
    let before = evaluate(&as_written, &params, &judged, true);
    outln!("{}", line("before", &before));
    let Some(best_checked) = check(Knobs::default()) else {
        return ExitCode::FAILURE;
    };
    let best = evaluate(&best_checked, &params, &judged, true);
    outln!("{}", line("derived", &best));
    let mut found = Found {
        knobs: Knobs::default(),
        checked: best_checked,
        figures: best,
        used: 1,
    };
    // The last tuning sound at every judged pose before a pose was added,
    // and the best one sound at every pose `cdpr check` holds.
    let mut previous: Option<Found> = None;
    let mut everywhere: Option<(Found, Verdict)> = None;
    loop {
        // Half of what is left while poses may still be added, so that a
        // pose found failing still has evaluations to be searched for.
        let budget = if judged.len() < MAX_JUDGED {
            found.used + (evaluations.saturating_sub(found.used) / 2).max(1)
        } else {
            evaluations
        };
        let (next, converged) = search(
            &check,
            &params,
            &judged,
            budget.min(evaluations.max(found.used)),
            found,
        );
        found = next;
        if found.figures.damped {
            let v = verdict(&found.checked, &params);
            outln!("  {}", v.describe("this round's tuning"));
            match &v.failing {
                None => {
                    if everywhere
                        .as_ref()
                        .is_none_or(|(e, _)| found.figures.better_than(&e.figures))
                    {
                        everywhere = Some((found.clone(), v));
                    }
                }
                Some(pose) if judged.len() < MAX_JUDGED && !judged.contains(pose) => {
                    outln!(
                        "  also judged from now on: the loop holding {}",
                        pose_text(pose)
                    );
                    judged.push(pose.clone());
                    previous = Some(found.clone());
                    found.figures = rejudged(&found, &params, &judged);
                    continue;
                }
                Some(_) => {}
            }
        }
        // A search that ran out of steps would only repeat itself; one that
        // ran out of its budget goes on while evaluations are left.
        if converged || found.used >= evaluations {
            break;
        }
    }
    let used = found.used;
    // What is reported: the best tuning sound everywhere, else the last one
    // sound at the poses judged, else the nearest to sound.
    if !found.figures.damped {
        if let Some(kept) = previous.take() {
            outln!("  no tuning tried is well damped at every pose judged: the last one that was is kept");
            found = kept;
        }
    }
    let final_verdict = match everywhere {
        Some((e, v)) if !(found.figures.damped && v.failing.is_none()) => {
            found = e;
            v
        }
        _ => verdict(&found.checked, &params),
    };
    found.used = used;
    outln!("{}", line("after", &found.figures));
    outln!("  {}", final_verdict.describe("the tuning found"));
    print_tuned(&found);
    let sound = found.figures.damped && final_verdict.failing.is_none();
    if found.figures.score < 1.0 && sound {
        ExitCode::SUCCESS
    } else if !found.figures.damped {
        errln!("{shown}: warning: no tuning tried is well damped holding the poses judged: the one printed is the nearest to sound (an `inf` above: its runs were not simulated)");
        ExitCode::FAILURE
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

/// A tuning's loop at every pose `cdpr check` holds.
#[derive(Clone, Debug)]
struct Verdict {
    poses: usize,
    /// The margins of the poses it could be linearised at.
    margins: Vec<stability::Margin>,
    /// A pose without a verdict, else the worst pose if it is not well damped.
    failing: Option<DVector<f64>>,
}

impl Verdict {
    fn describe(&self, what: &str) -> String {
        let linearised = if self.margins.len() == self.poses {
            String::new()
        } else {
            format!(" ({} linearised)", self.margins.len())
        };
        let largest = self
            .margins
            .iter()
            .map(|m| m.spectral_radius)
            .fold(0.0, f64::max);
        let least = self
            .margins
            .iter()
            .min_by(|a, b| a.min_damping.total_cmp(&b.min_damping));
        match least {
            Some(l) => format!(
                "{what}, checked at {} poses{linearised}: largest ρ {largest:.5}, least damping ζ = {:.3} at {:.2} Hz holding {}{}",
                self.poses,
                l.min_damping,
                l.min_damping_hz,
                pose_text(&l.pose),
                if self.failing.is_some() { ": not well damped everywhere" } else { "" }
            ),
            None => format!("{what}: the loop could not be linearised at any of {} poses", self.poses),
        }
    }
}

/// The tuning's [`Verdict`] at every analysis pose.
fn verdict(checked: &Checked, params: &PlantParams) -> Verdict {
    let robot = &checked.robot;
    let poses = stability::analysis_poses(robot);
    let all = stability::margins_at(robot, robot, params, &poses);
    let margins: Vec<stability::Margin> = all.iter().flatten().cloned().collect();
    let unlinearised = poses
        .iter()
        .zip(&all)
        .find(|(_, m)| m.is_none())
        .map(|(p, _)| p.clone());
    let failing = unlinearised.or_else(|| {
        stability::worst(&margins)
            .filter(|m| !m.well_damped())
            .map(|m| m.pose.clone())
    });
    Verdict {
        poses: poses.len(),
        margins,
        failing,
    }
}

/// `found`'s figures with its loop judged again at `judged` (its runs, which
/// the poses do not change, kept).
fn rejudged(found: &Found, params: &PlantParams, judged: &[DVector<f64>]) -> Figures {
    let mut f = found.figures.clone();
    (f.radius, f.damped, f.unsound) = judgement(&found.checked, params, judged);
    if !f.damped {
        f.score = f64::INFINITY;
    }
    f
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
/// no move gives a better tuning, until `evaluations` tunings were tried in
/// all (a running total, `found.used`) or the factor falls to 1.2; the
/// tuning found, and whether it was the factor (converged).
fn search(
    check: &dyn Fn(Knobs) -> Option<Checked>,
    params: &PlantParams,
    judged: &[DVector<f64>],
    evaluations: usize,
    mut found: Found,
) -> (Found, bool) {
    let mut factor: f64 = 4.0;
    type Axis = fn(&mut Knobs) -> &mut f64;
    let axes: [(&str, Axis); 5] = [
        ("pose weight β_p", |k| &mut k.pose),
        ("velocity weight β_v", |k| &mut k.velocity),
        ("tension loop α", |k| &mut k.loop_gain),
        ("tension loop T_i / Δt_d", |k| &mut k.integral_periods),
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
                            "  {name} ×{step:.3}: not yet well damped (ρ {:.5}, {:.4} from sound)",
                            f.radius,
                            f.unsound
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
    // Converged: the factor shrank below its floor without a better move.
    let converged = factor <= 1.2;
    (found, converged)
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
        "  {} tunings tried (β_p {:.3e}, β_v {:.3e}, α {:.3}, T_i {:.1} Δt_d, T_d {:.3} s); paste into the description:",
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

#[cfg(test)]
mod tests {
    use super::*;

    fn margin(rho: f64, zeta: f64) -> stability::Margin {
        stability::Margin {
            pose: DVector::zeros(3),
            spectral_radius: rho,
            min_damping: zeta,
            min_damping_hz: 5.0,
            dominant: String::new(),
            states: 10,
            period: 0.01,
        }
    }

    fn figures(damped: bool, score: f64, unsound: f64) -> Figures {
        Figures {
            pick_te_mm: 1.0,
            pick_oe_deg: 0.1,
            payload_te_mm: 1.0,
            bad_steps: 0,
            radius: 1.0,
            damped,
            score,
            unsound,
        }
    }

    /// Sound, then lightly damped by its deficit, then unstable by its
    /// growth, then not linearised: the order the climb needs.
    #[test]
    fn an_unsound_loop_ranks_by_how_far_it_is_from_sound() {
        let ranks = [
            unsoundness(Some(&margin(0.999, 0.2))),
            unsoundness(Some(&margin(0.999, 0.01))),
            unsoundness(Some(&margin(0.999, 0.001))),
            unsoundness(Some(&margin(1.001, -0.01))),
            unsoundness(Some(&margin(1.01, -0.05))),
            unsoundness(Some(&margin(f64::INFINITY, f64::NEG_INFINITY))),
            unsoundness(None),
        ];
        assert_eq!(ranks[0], 0.0);
        for pair in ranks[..5].windows(2) {
            assert!(pair[0] < pair[1], "{ranks:?}");
        }
        assert!(ranks[2] < 1.0 && ranks[3] > 1.0, "{ranks:?}");
        assert!(ranks[5].is_infinite() && ranks[6].is_infinite());
    }

    /// A sound tuning beats any unsound one whatever its score; sound ones
    /// by score, unsound ones by how near to sound.
    #[test]
    fn a_sound_tuning_is_better_than_any_unsound_one() {
        let sound_poor = figures(true, 50.0, 0.0);
        let sound_good = figures(true, 0.5, 0.0);
        let near = figures(false, f64::INFINITY, 0.01);
        let far = figures(false, f64::INFINITY, 2.0);
        assert!(sound_poor.better_than(&near));
        assert!(!near.better_than(&sound_poor));
        assert!(sound_good.better_than(&sound_poor));
        assert!(near.better_than(&far));
        assert!(!far.better_than(&far));
    }
}
