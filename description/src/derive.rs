//! The values a description leaves out, derived from the robot itself
//! (formulas and reasoning: `cdpr_reference::tuning`).
//!
//! A description needs only `name`, `motion`, `gravity`, `platform`,
//! `cables`, `tension` and `home`. Every MPC weight, horizon and sampling
//! time, the tension loop's gains and the cable model it leaves out is
//! computed here, in dependency order (Δt before the weights, EA before k_p,
//! k_p before k_i, k_Δu before the state weights), from the values it does
//! give: an explicit field always wins, and a derived value builds on the
//! explicit ones. Each derived value is rounded to four significant digits
//! and listed ([`Derived`]), so that `cdpr check` can print a fragment a
//! user may paste into the description and get the very same controller.

use crate::decode::RawDescription;
use cdpr_reference::robot::Robot;
use cdpr_reference::tuning::{self, Knobs};

/// One value the description did not give.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Its section, e.g. `mpc.weights`.
    pub section: &'static str,
    /// Its key in that section.
    pub key: &'static str,
    /// The value as YAML.
    pub value: String,
}

/// `v` to four significant digits.
pub fn round4(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    format!("{v:.3e}").parse().unwrap_or(v)
}

/// A number as YAML: plain between 1e-3 and 1e5, else with an exponent.
pub fn yaml_number(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| yaml_number(x)).collect();
    format!("[{}]", items.join(", "))
}

/// Fill every field `raw` leaves out of `robot` with its derived value
/// (`robot` holds the given ones, and Δt, h_p and h_c already), with the
/// dimensionless constants `knobs`; returns what was derived, in order.
pub fn fill(raw: &RawDescription, robot: &mut Robot, knobs: &Knobs) -> Vec<Derived> {
    let mut out = Vec::new();
    let mut note = |section, key, value: String| {
        out.push(Derived {
            section,
            key,
            value,
        })
    };
    if raw.dt.is_none() {
        note("mpc", "dt", yaml_number(robot.mpc.dt));
    }
    if raw.prediction_horizon.is_none() {
        note(
            "mpc",
            "prediction_horizon",
            robot.mpc.prediction_horizon.to_string(),
        );
    }
    if raw.control_horizon.is_none() {
        note(
            "mpc",
            "control_horizon",
            robot.mpc.control_horizon.to_string(),
        );
    }
    // Listed when it blocks: pasted with the listed h_p, a missing one is 1 (see `validate::horizons`).
    if raw.move_blocking.is_none() && robot.mpc.move_blocking > 1 {
        note("mpc", "move_blocking", robot.mpc.move_blocking.to_string());
    }
    if raw.disturbance_gain.is_none() {
        robot.mpc.disturbance_gain = round4(tuning::disturbance_gain(robot, knobs));
        note(
            "mpc",
            "disturbance_gain",
            yaml_number(robot.mpc.disturbance_gain),
        );
    }
    if raw.tension_rate_weight.is_none() {
        robot.mpc.tension_rate_weight = round4(tuning::tension_rate_weight(
            robot.tension_min,
            robot.tension_max,
        ));
        note(
            "mpc.weights",
            "tension_rate",
            yaml_number(robot.mpc.tension_rate_weight),
        );
    }
    if raw.tension_weight.is_none() {
        robot.mpc.tension_weight = round4(tuning::tension_weight(robot, knobs));
        note(
            "mpc.weights",
            "tension",
            yaml_number(robot.mpc.tension_weight),
        );
    }
    if raw.state_weights.is_none() {
        // Without authority on some DOF (W rank-deficient at home, which the
        // model check reports) any positive placeholder will do.
        let w = tuning::state_weights(robot, knobs)
            .unwrap_or_else(|| vec![1.0; robot.state_dim()])
            .into_iter()
            .map(round4)
            .collect::<Vec<_>>();
        note("mpc.weights", "state", list(&w));
        robot.mpc.state_weights = w;
    }
    if raw.cable_stiffness.is_none() {
        let ea = round4(tuning::cable_stiffness(robot.tension_max));
        robot.drives.cable_stiffness = Some(ea);
        note("drives", "cable_stiffness", yaml_number(ea));
    }
    let ea = robot
        .drives
        .cable_stiffness
        .unwrap_or_else(|| tuning::cable_stiffness(robot.tension_max));
    if raw.cable_damping.is_none() {
        let c = round4(tuning::cable_damping(ea));
        robot.drives.cable_damping = Some(c);
        note("drives", "cable_damping", yaml_number(c));
    }
    if raw.kp.is_none() {
        robot.tension_loop.kp = round4(tuning::tension_loop_kp(robot, ea, knobs));
        note("tension_loop", "kp", yaml_number(robot.tension_loop.kp));
    }
    if raw.ki.is_none() {
        robot.tension_loop.ki =
            round4(tuning::tension_loop_ki(robot, robot.tension_loop.kp, knobs));
        note("tension_loop", "ki", yaml_number(robot.tension_loop.ki));
    }
    if raw.integral_limit.is_none() {
        robot.tension_loop.integral_limit = round4(tuning::integral_limit(robot));
        note(
            "tension_loop",
            "integral_limit",
            yaml_number(robot.tension_loop.integral_limit),
        );
    }
    out
}

/// The derived values as a YAML fragment, grouped by section.
pub fn fragment(derived: &[Derived]) -> String {
    let mut text = String::new();
    let mut current: Option<&str> = None;
    let mut weights_open = false;
    for d in derived {
        let top = d.section.split('.').next().unwrap_or(d.section);
        if current != Some(top) {
            text.push_str(&format!("{top}:\n"));
            current = Some(top);
            weights_open = false;
        }
        if d.section == "mpc.weights" {
            if !weights_open {
                text.push_str("  weights:\n");
                weights_open = true;
            }
            text.push_str(&format!("    {}: {}\n", d.key, d.value));
        } else {
            text.push_str(&format!("  {}: {}\n", d.key, d.value));
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_and_print_as_yaml() {
        assert_eq!(round4(20_123_456.0), 2.012e7);
        assert_eq!(yaml_number(2.012e7), "2.012e7");
        assert_eq!(yaml_number(0.0488), "0.0488");
        assert_eq!(yaml_number(3.0e-4), "3e-4");
        assert_eq!(round4(0.0), 0.0);
    }
}
