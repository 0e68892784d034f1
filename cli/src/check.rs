//! `cdpr check`: validate descriptions and summarise the valid ones.

use cdpr_codegen::Checked;
use cdpr_simulator::stability::{self, Margin};
use nalgebra::DVector;
use std::path::PathBuf;
use std::process::ExitCode;

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", items.join(", "))
}

fn summary(path: &std::path::Path, checked: &Checked) -> String {
    let r = &checked.robot;
    let (n, m) = (r.dof(), r.cable_count());
    format!(
        "{}: ok\n  robot     {} ({}, n = {n} DOF, m = {m} cables, redundancy {})\n  horizons  h_p = {}, h_c = {}, dt = {} s{}\n  qp        {} variables (m·h_c), {} bounds, tensions in [{}, {}] N, at most {} iterations\n  home      {}, tension margin {:.3} N",
        crate::shown(path),
        r.name,
        r.motion.name(),
        m - n,
        r.mpc.prediction_horizon,
        r.mpc.control_horizon,
        r.mpc.dt,
        if r.mpc.move_blocking > 1 {
            format!(
                ", each of the first h_c − 1 moves held {} periods",
                r.mpc.move_blocking
            )
        } else {
            String::new()
        },
        r.qp_size(),
        2 * r.qp_size(),
        r.tension_min,
        r.tension_max,
        r.mpc.qp_max_iterations,
        list(r.home.as_slice()),
        checked.home_margin,
    ) + &weakly_seen(checked)
        + &sampling_note(checked)
        + &derived(checked)
}

/// A sampling or a move length other than the one the derivation's
/// constants were measured at (10 ms moves), with values derived from them
/// (reference/src/tuning.rs, "sampling time"): with the moves blocked to
/// the design period b·Δt the weights and gains apply there, and the line
/// says whether that is the measured period; one move per period below
/// 10 ms, the per-period formulas give a loop faster in seconds, unstable
/// on most published layouts at 2 ms.
fn sampling_note(checked: &Checked) -> String {
    use cdpr_reference::tuning::{design_period, move_blocking, DEFAULT_DT};
    let r = &checked.robot;
    let per_period = [
        ("mpc.weights", "state"),
        ("tension_loop", "kp"),
        ("tension_loop", "ki"),
    ];
    let derived: Vec<String> = checked
        .derived
        .iter()
        .filter(|d| per_period.contains(&(d.section, d.key)))
        .map(|d| format!("{}.{}", d.section, d.key))
        .collect();
    let design = design_period(r);
    let at_measured_period = at_default_dt(r);
    if derived.is_empty() || (r.mpc.move_blocking == 1 && at_measured_period) {
        return String::new();
    }
    // Δt_d to the microsecond: b·Δt in floating point is not the decimal a user wrote.
    let design_text = format!("{}", (design * 1e6).round() / 1e6);
    let derived = derived.join(", ");
    let measured = if r.mpc.move_blocking > 1 && at_measured_period {
        format!(
            "each control move is held {} periods, so {derived} are derived at the design period {design_text} s, where the constants were measured (with moves 10 ms long every layout of tests/layouts/ is stable at 1, 2, 3 and 5 ms)",
            r.mpc.move_blocking
        )
    } else if r.mpc.move_blocking > 1 {
        format!(
            "each control move is held {} periods, so {derived} are derived at the design period {design_text} s, not the {DEFAULT_DT} s the constants were measured at",
            r.mpc.move_blocking
        )
    } else if r.mpc.dt < DEFAULT_DT {
        let derivable = move_blocking(r.mpc.dt);
        let hint = if derivable > 1 {
            format!(
                " (without mpc.move_blocking and mpc.prediction_horizon the moves would be {derivable} periods, 10 ms long)"
            )
        } else {
            String::new()
        };
        format!(
            "one control move per period, so {derived} derived per period of {} s give a loop faster in seconds: at 2 ms 7 of the 8 layouts of tests/layouts/ are unstable with them{hint}",
            r.mpc.dt
        )
    } else {
        format!(
            "{derived} derived per period of {} s: at 20 ms 7 of the 8 layouts of tests/layouts/ are stable with them",
            r.mpc.dt
        )
    };
    format!(
        "\n  sampling  dt = {} s, the derivation's constants measured with moves of {DEFAULT_DT} s: {measured} (reference/src/tuning.rs, \"sampling time\"); the stability analysis (without --no-stability) decides",
        r.mpc.dt
    )
}

/// Whether `r`'s design period (one control move, b·Δt) is the period the
/// derivation's constants were measured at.
fn at_default_dt(r: &cdpr_reference::robot::Robot) -> bool {
    let default = cdpr_reference::tuning::DEFAULT_DT;
    (cdpr_reference::tuning::design_period(r) - default).abs() <= 1e-12 * default
}

/// The DOFs whose estimate moves more under a misread tension than the
/// derived weights may answer ([`cdpr_reference::tuning::ESTIMATE_GAIN_LIMIT`]),
/// with their names and gains G_i.
fn weak_dofs(r: &cdpr_reference::robot::Robot) -> Vec<(&'static str, f64)> {
    use cdpr_reference::tuning::{estimate_gains, ESTIMATE_GAIN_LIMIT};
    estimate_gains(r)
        .unwrap_or_default()
        .into_iter()
        .zip(r.motion.pose_names())
        .filter(|(g, _)| *g > ESTIMATE_GAIN_LIMIT)
        .map(|(g, name)| (*name, g))
        .collect()
}

/// The weakly seen DOFs ([`weak_dofs`]) and what that does to their
/// weights: a layout property the user should know.
fn weakly_seen(checked: &Checked) -> String {
    use cdpr_reference::tuning::ESTIMATE_GAIN_LIMIT;
    let derived = checked.derived.iter().any(|d| d.key == "state");
    let weak: Vec<String> = weak_dofs(&checked.robot)
        .into_iter()
        .map(|(name, g)| {
            format!(
                "{name}: G = {g:.0} N of command per newton of misread tension (limit {ESTIMATE_GAIN_LIMIT}), so {} {:.2} % of the authority's",
                if derived { "its weights are" } else { "the derived weights would be" },
                100.0 * (ESTIMATE_GAIN_LIMIT / g).powi(2)
            )
        })
        .collect();
    if weak.is_empty() {
        return String::new();
    }
    format!(
        "\n  weakly seen {} (the cables barely see it: reference/src/tuning.rs, \"what the estimate can see\")",
        weak.join("; ")
    )
}

/// The values the description left out, as a fragment to paste and adjust.
fn derived(checked: &Checked) -> String {
    if checked.derived.is_empty() {
        return String::new();
    }
    let fragment = cdpr_description::derive::fragment(&checked.derived);
    let indented: Vec<String> = fragment.lines().map(|l| format!("    {l}")).collect();
    format!(
        "\n  derived   {} value{} the description leaves out (from the robot's own scales; paste to adjust):\n{}",
        checked.derived.len(),
        if checked.derived.len() == 1 { "" } else { "s" },
        indented.join("\n")
    )
}

pub(crate) fn pose_text(p: &nalgebra::DVector<f64>) -> String {
    let items: Vec<String> = p.iter().map(|x| format!("{x:.3}")).collect();
    format!("[{}]", items.join(", "))
}

fn margin_text(m: &Margin) -> String {
    let damping = if m.min_damping < 1.0 {
        format!(
            ", least damping ζ = {:.3} at {:.2} Hz",
            m.min_damping, m.min_damping_hz
        )
    } else {
        String::new()
    };
    format!("ρ = {:.5}{damping}", m.spectral_radius)
}

/// The closed loop linearised at home and across the workspace
/// ([`cdpr_simulator::stability`]), with the single-field changes that
/// would make it sound; false (an error) when it is unstable at some pose,
/// true (a warning) when it is only lightly damped.
fn stability(path: &std::path::Path, checked: &Checked) -> bool {
    let robot = &checked.robot;
    let Some(params) = crate::plants::plant_params_or_report(path, checked) else {
        return false;
    };
    let poses = stability::analysis_poses(robot);
    let found = stability::margins_at(robot, robot, &params, &poses);
    // A pose whose loop cannot be linearised (a perturbed period faulted) has no verdict, and that is a failure, not a pass: home above all.
    let unlinearised: Vec<&DVector<f64>> = poses
        .iter()
        .zip(found.iter())
        .filter(|(_, m)| m.is_none())
        .map(|(p, _)| p)
        .collect();
    let margins: Vec<Margin> = found.iter().flatten().cloned().collect();
    let home = match found.first() {
        Some(Some(home)) => home,
        _ => {
            errln!(
                "{}: error: the closed loop cannot be linearised holding home ({}): a perturbed control period faulted there, so the loop is not smooth; `cdpr simulate` shows the fault",
                crate::shown(path),
                pose_text(&robot.home),
            );
            return false;
        }
    };
    let worst = stability::worst(&margins).unwrap_or(home);
    // No linearisation (it diverged, saturated, or had no eigenvalues): the reason instead of a mode.
    let (mode, cause) = if worst.states == 0 {
        (
            format!("not linearised: {}", worst.dominant),
            worst.dominant.clone(),
        )
    } else {
        (
            format!("{} states, slowest mode: {}", worst.states, worst.dominant),
            format!("the slowest mode is mostly the {}", worst.dominant),
        )
    };
    outln!(
        "  stability {} at home; worst of {} workspace poses: {} at {} ({mode})",
        margin_text(home),
        poses.len(),
        margin_text(worst),
        pose_text(&worst.pose),
    );
    for pose in &unlinearised {
        errln!(
            "{}: error: the closed loop cannot be linearised holding {} (a perturbed control period faulted there): no verdict at that pose",
            crate::shown(path),
            pose_text(pose),
        );
    }
    if worst.well_damped() {
        return unlinearised.is_empty();
    }
    let (level, what) = if worst.stable() {
        (
            "warning",
            format!(
                "lightly damped (ζ = {:.3} < {})",
                worst.min_damping,
                stability::LIGHT_DAMPING
            ),
        )
    } else {
        ("error", "unstable".to_string())
    };
    errln!(
        "{}: {level}: the closed loop linearised without bounds is {what} holding {} ({}; {cause})",
        crate::shown(path),
        pose_text(&worst.pose),
        margin_text(worst),
    );
    let verdicts: Vec<_> = margins.iter().map(|m| m.pose.clone()).collect();
    let fixes = stability::remedies(robot, robot, &params, &worst.pose, &verdicts);
    if fixes.is_empty() {
        let weak: Vec<&str> = weak_dofs(robot).into_iter().map(|(name, _)| name).collect();
        // G's limit was measured at the default period (G ∝ 1/Δt²); at
        // another a weakly seen DOF says little, and `cdpr tune` searches
        // (kntu_planar at 2 ms has G = 70 on its angle and a sound tuning).
        if weak.is_empty() || !at_default_dt(robot) {
            errln!("  no single change of the MPC weights or tension-loop gains tried makes it sound: try `cdpr tune`");
        } else {
            errln!(
                "  no single change of the MPC weights or tension-loop gains tried makes it sound, and the cables barely see the platform's {}: no weight makes up for a motion the cable lengths hardly tell (every published layout the derived tuning was measured on has G ≤ 50 on every DOF; see `weakly seen` above)",
                weak.join(" and ")
            );
        }
    }
    for f in fixes {
        errln!(
            "  would fix it: {}: {} (checked at {} pose{}; the least, holding {}: {})",
            f.field,
            f.value,
            f.poses,
            if f.poses == 1 { "" } else { "s" },
            pose_text(&f.margin.pose),
            margin_text(&f.margin)
        );
    }
    worst.stable() && unlinearised.is_empty()
}

/// Check every file; exit non-zero if any has a problem.
pub fn run(robots: &[PathBuf], analyse: bool) -> ExitCode {
    let mut failed = false;
    for path in robots {
        match crate::load(path) {
            Some(checked) => {
                outln!("{}", summary(path, &checked));
                if analyse && !stability(path, &checked) {
                    failed = true;
                }
            }
            None => failed = true,
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
