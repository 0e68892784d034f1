//! First-stage rules on values that do not depend on the motion: each value
//! on its own and against its neighbours (order kept: messages at one place
//! keep the order they are found in).

use super::*;

/// The name: a Rust identifier, not a keyword.
pub(super) fn name_rules(r: &mut Rules, raw: &RawDescription) {
    if let Some(name) = &raw.name {
        let v = &name.value;
        let ok = !v.is_empty()
            && v.len() <= 64
            && v.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_')
            && !v.as_bytes()[0].is_ascii_digit();
        if !ok {
            let shown: String = v.chars().take(40).collect();
            r.wrong(name.mark, "name", format!("is `{shown}`"));
        } else if RUST_KEYWORDS.contains(&v.as_str()) {
            r.wrong(
                name.mark,
                "name",
                format!("is `{v}`, a Rust keyword (the name becomes the generated module's)"),
            );
        }
    }
}

/// The mass and the tension limits.
pub(super) fn tension_rules(r: &mut Rules, raw: &RawDescription) {
    r.positive(&raw.mass, "platform.mass");
    r.non_negative(&raw.tension_min, "tension.min");
    if let (Some(lo), Some(hi)) = (&raw.tension_min, &raw.tension_max) {
        if hi.value <= lo.value {
            r.report.error(
                hi.mark,
                format!(
                    "`tension.max` ({}) is not above `tension.min` ({})",
                    fmt_num(hi.value),
                    fmt_num(lo.value)
                ),
                format!("expected {}", help("tension.max")),
            );
        }
    }
    if let Some(t) = raw.tension_max.as_ref().filter(|t| t.value > 0.0) {
        r.in_limits(t, "tension.max");
    }
}

/// Durations counted in control periods, and every list element inside its field's range.
pub(super) fn range_rules(r: &mut Rules, raw: &RawDescription, dt: &Option<Spanned<f64>>) {
    r.periods(&raw.fault_hold_time, dt, "drives.fault_hold_time");
    r.periods(&raw.stuck_tension_time, dt, "drives.stuck_tension_time");
    r.all_in_limits(&raw.gravity, "gravity");
    r.all_in_limits(&raw.home, "home");
    r.all_in_limits(&raw.center_of_mass, "platform.center_of_mass");
    r.all_in_limits(&raw.state_weights, "mpc.weights.state");
    r.all_in_limits(&raw.tension_sensor_range, "drives.tension_sensor_range");
    if let Some(cables) = &raw.cables {
        for (i, c) in cables.value.iter().enumerate() {
            r.all_in_limits(&c.frame, &format!("cables[{i}].frame"));
            r.all_in_limits(&c.platform, &format!("cables[{i}].platform"));
        }
    }
}

/// The horizons, the iteration cap and the tension weights.
pub(super) fn mpc_rules(r: &mut Rules, raw: &RawDescription) {
    r.count_in(
        &raw.prediction_horizon,
        "mpc.prediction_horizon",
        1,
        MAX_PREDICTION_HORIZON,
    );
    r.count_in(
        &raw.control_horizon,
        "mpc.control_horizon",
        1,
        MAX_PREDICTION_HORIZON,
    );
    if let (Some(hp), Some(hc)) = (&raw.prediction_horizon, &raw.control_horizon) {
        if hc.value > hp.value && hc.value >= 1 {
            r.report.error(
                hc.mark,
                format!(
                    "`mpc.control_horizon` ({}) exceeds `mpc.prediction_horizon` ({})",
                    hc.value, hp.value
                ),
                format!("expected {}", help("mpc.control_horizon")),
            );
        }
    }
    r.count_in(
        &raw.move_blocking,
        "mpc.move_blocking",
        1,
        cdpr_reference::tuning::MAX_MOVE_BLOCKING,
    );
    // The first h_c − 1 moves must end inside the horizon, or the last one
    // has no period of its own; a move longer than the horizon is none; and
    // the h_p it makes, when derived, within MAX_PREDICTION_HORIZON.
    if let Some(b) = raw
        .move_blocking
        .as_ref()
        .filter(|b| (1..=cdpr_reference::tuning::MAX_MOVE_BLOCKING).contains(&b.value))
    {
        let (hp, hc, _) = super::horizons(raw);
        let span = hc.saturating_sub(1) * b.value;
        let problem = if raw.prediction_horizon.is_none() && hp > MAX_PREDICTION_HORIZON {
            Some(format!(
                "`mpc.move_blocking` ({}) with h_c = {hc} makes a prediction horizon of {hp} periods, above {MAX_PREDICTION_HORIZON}",
                b.value
            ))
        } else if b.value > hp {
            Some(format!(
                "`mpc.move_blocking` ({}) is longer than the {hp} periods of the prediction horizon",
                b.value
            ))
        } else if hc <= hp && span >= hp {
            Some(format!(
                "`mpc.move_blocking` ({}) holds the first h_c − 1 = {} moves for {span} periods, not fewer than the {hp} of the prediction horizon: the last move would never act",
                b.value,
                hc - 1
            ))
        } else {
            None
        };
        if let Some(problem) = problem {
            r.report.error(
                b.mark,
                problem,
                format!("expected {}", help("mpc.move_blocking")),
            );
        }
    }
    r.count_in(&raw.qp_max_iterations, "mpc.qp_max_iterations", 1, 10_000);
    r.non_negative(&raw.tension_weight, "mpc.weights.tension");
    r.non_negative(&raw.tension_rate_weight, "mpc.weights.tension_rate");
}

/// The drives: sizes, timing (in control periods), damping, the disturbance gain and the load-pin range.
pub(super) fn drive_rules(r: &mut Rules, raw: &RawDescription, dt: &Option<Spanned<f64>>) {
    r.positive(&raw.drum_radius, "drives.drum_radius");
    r.positive(&raw.gear_ratio, "drives.gear_ratio");
    r.positive(&raw.max_motor_velocity, "drives.max_motor_velocity");
    r.positive(&raw.counts_per_revolution, "drives.counts_per_revolution");
    r.non_negative(&raw.fault_hold_time, "drives.fault_hold_time");
    r.positive(&raw.cable_stiffness, "drives.cable_stiffness");
    r.positive(&raw.cable_damping, "drives.cable_damping");
    r.non_negative(&raw.stuck_tension_time, "drives.stuck_tension_time");
    for (v, path) in [
        (&raw.actuation_delay, "drives.actuation_delay"),
        (&raw.velocity_time_constant, "drives.velocity_time_constant"),
        (&raw.load_pin_filter, "drives.load_pin_filter"),
    ] {
        let accepted = r.non_negative(v, path);
        if let (true, Some(t), Some(dt)) = (accepted, v, dt) {
            let periods = t.value / dt.value;
            if dt.value > 0.0 && periods > MAX_TIMING_PERIODS {
                r.wrong(
                    t.mark,
                    path,
                    format!(
                        "is {} s, {periods:.3} control periods of `mpc.dt`, more than the {MAX_TIMING_PERIODS} the controller compensates",
                        fmt_num(t.value)
                    ),
                );
            }
        }
    }
    r.positive(&raw.relaxation_fraction, "drives.relaxation_fraction");
    r.positive(&raw.relaxation_time, "drives.relaxation_time");
    match (&raw.relaxation_fraction, &raw.relaxation_time) {
        (Some(f), None) => r.wrong(
            f.mark,
            "drives.relaxation_fraction",
            "is given without `drives.relaxation_time`",
        ),
        (None, Some(t)) => r.wrong(
            t.mark,
            "drives.relaxation_time",
            "is given without `drives.relaxation_fraction`",
        ),
        (Some(f), Some(_)) if raw.cable_stiffness.is_none() => r.wrong(
            f.mark,
            "drives.relaxation_fraction",
            "is given without `drives.cable_stiffness`",
        ),
        _ => {}
    }
    if let (Some(c), None) = (&raw.cable_damping, &raw.cable_stiffness) {
        r.wrong(
            c.mark,
            "drives.cable_damping",
            "is given without `drives.cable_stiffness`",
        );
    }
    if let Some(l) = &raw.disturbance_gain {
        if !(0.0..=1.0).contains(&l.value) {
            r.wrong(
                l.mark,
                "mpc.disturbance_gain",
                format!("is {}", fmt_num(l.value)),
            );
        }
    }
    if let Some(range) = &raw.tension_sensor_range {
        let path = "drives.tension_sensor_range";
        match range.value[..] {
            [lo, hi] => {
                if let (Some(min), Some(max)) = (&raw.tension_min, &raw.tension_max) {
                    if lo > min.value || hi < max.value {
                        r.wrong(
                            range.mark,
                            path,
                            format!(
                                "is [{}, {}], which does not contain the tension limits [{}, {}]",
                                fmt_num(lo),
                                fmt_num(hi),
                                fmt_num(min.value),
                                fmt_num(max.value)
                            ),
                        );
                    }
                }
            }
            _ => {
                let k = range.value.len();
                r.wrong(
                    range.mark,
                    path,
                    format!("has {k} value{}", if k == 1 { "" } else { "s" }),
                )
            }
        }
    }
}

/// The tension loop, forward kinematics, the plant and the state weights' signs.
pub(super) fn loop_and_plant_rules(r: &mut Rules, raw: &RawDescription, dt: &Option<Spanned<f64>>) {
    r.non_negative(&raw.kp, "tension_loop.kp");
    r.non_negative(&raw.ki, "tension_loop.ki");
    r.non_negative(&raw.integral_limit, "tension_loop.integral_limit");
    r.count_in(
        &raw.fk_max_iterations,
        "forward_kinematics.max_iterations",
        1,
        1000,
    );
    r.positive(&raw.fk_tolerance, "forward_kinematics.tolerance");
    r.positive(&raw.fk_residual_limit, "forward_kinematics.residual_limit");
    r.positive(&raw.plant_cable_stiffness, "plant.cable_stiffness");
    r.non_negative(&raw.plant_cable_damping, "plant.cable_damping");
    let step_accepted = r.positive(&raw.plant_integration_step, "plant.integration_step");
    if let (true, Some(h), Some(dt)) = (step_accepted, &raw.plant_integration_step, dt) {
        if h.value > dt.value && dt.value > 0.0 {
            r.wrong(
                h.mark,
                "plant.integration_step",
                format!(
                    "is {}, longer than `mpc.dt` ({})",
                    fmt_num(h.value),
                    fmt_num(dt.value)
                ),
            );
        } else if h.value > 0.0 && dt.value / h.value > MAX_SUBSTEPS_PER_PERIOD {
            r.wrong(
                h.mark,
                "plant.integration_step",
                format!(
                    "is {}, {:.3e} steps per control period of {} s, more than {MAX_SUBSTEPS_PER_PERIOD:e}",
                    fmt_num(h.value),
                    dt.value / h.value,
                    fmt_num(dt.value)
                ),
            );
        }
    }
    r.non_negative(&raw.plant_winch_time_constant, "plant.winch_time_constant");
    r.positive(
        &raw.plant_max_motor_acceleration,
        "plant.max_motor_acceleration",
    );
    r.positive(
        &raw.plant_encoder_counts,
        "plant.encoder_counts_per_revolution",
    );
    r.non_negative(&raw.plant_load_pin_noise, "plant.load_pin_noise");
    if let Some(w) = &raw.state_weights {
        for (i, &v) in w.value.iter().enumerate() {
            if v < 0.0 {
                r.report.error(
                    w.mark,
                    format!("`mpc.weights.state[{i}]` is {}", fmt_num(v)),
                    format!("expected {}", help("mpc.weights.state")),
                );
            }
        }
    }
}
