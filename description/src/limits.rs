//! The ranges of the physical values a description may hold.
//!
//! Every number is read as an `f64`, and the generated code bakes each of
//! them, and values derived from them (1/m, M⁻¹, Δt²/m, 1/EA, …), into
//! literals. A value that is legal as a number can still break that: a
//! subnormal mass has an infinite inverse, a tension limit of 1e21 N makes the
//! QP's scales meet rounding, a 1e-12 s sampling time asks the simulator for
//! 10¹³ steps a second. So each field has a range, wide enough for any real
//! cable robot (from a 1 g desk toy to a 100 t stadium camera rig) and narrow
//! enough that every derived literal is finite and every count fits its
//! integer. A value outside is rejected where it stands, in the user's units:
//!
//! | field | smallest | largest | unit |
//! |---|---|---|---|
//! | `platform.mass` | 1e-3 | 1e5 | kg |
//! | eigenvalues of `platform.inertia` | 1e-9 | 1e7 | kg m² |
//! | `gravity` (each component) | -1e3 | 1e3 | m/s² |
//! | points: `cables[].frame`, `cables[].platform`, `platform.center_of_mass`, `home` | -1e4 | 1e4 | m (rad) |
//! | `tension.min` | 0 | 1e7 | N |
//! | `tension.max` | 1e-3 | 1e7 | N |
//! | `mpc.dt` | 1e-5 | 10 | s |
//! | `mpc.weights.*` | 0 | 1e12 | — |
//! | `drives.drum_radius` | 1e-4 | 10 | m |
//! | `drives.gear_ratio` | 1e-3 | 1e4 | — |
//! | `drives.max_motor_velocity` | 1e-3 | 1e5 | rad/s |
//! | `drives.counts_per_revolution`, `plant.encoder_counts_per_revolution` | 1 | 1e9 | counts |
//! | `drives.tension_sensor_range` | -1e8 | 1e8 | N |
//! | `drives.fault_hold_time`, `drives.stuck_tension_time` | 0 | 3600 | s |
//! | `drives.cable_stiffness`, `plant.cable_stiffness` | 1 | 1e10 | N |
//! | `drives.cable_damping` | 1e-6 | 1e8 | N s/m |
//! | `drives.relaxation_fraction` | 1e-6 | 10 | |
//! | `drives.relaxation_time` | 1e-4 | 10 | s (the fast branch: slower creep is in the EA identified over seconds) |
//! | `drives.actuation_delay`, `drives.velocity_time_constant`, `drives.load_pin_filter` | 0 | 10 `mpc.dt` (and 10 s) | s |
//! | `plant.cable_damping` | 0 | 1e8 | N s/m |
//! | `tension_loop.kp` | 0 | 1e3 | (m/s)/N |
//! | `tension_loop.ki` | 0 | 1e4 | (m/s)/(N s) |
//! | `tension_loop.integral_limit` | 0 | 1e9 | N s |
//! | `forward_kinematics.tolerance` | 1e-15 | 1 | m, rad |
//! | `forward_kinematics.residual_limit` | 1e-12 | 100 | m |
//! | `plant.integration_step` | 1e-7 | `mpc.dt` | s |
//! | `plant.winch_time_constant` | 0 | 10 | s |
//! | `plant.max_motor_acceleration` | 1e-3 | 1e8 | rad/s² |
//! | `plant.load_pin_noise` | 0 | 1e6 | N |
//! | `mpc.disturbance_gain` | 0 | 1 | — |
//! | `mpc.dt / plant.integration_step` | 1 | 1e4 | — |
//! | `plant.realistic.*`, `plant.model_error.*` | as [`crate::plant_section::limit`] says | | |
//!
//! Besides: whole numbers (horizons, iteration caps, the seed) at most
//! [`MAX_COUNT`]; a number whose magnitude is below the smallest normal
//! `f64` (2.2e-308, e.g. `4.9e-324` or `1e-400`) is refused as not
//! representable rather than read as a subnormal or as 0. The simulator
//! bounds a run at 200,000 control periods (`cdpr_simulator::closed_loop::MAX_STEPS`).

/// Largest whole number a count field takes (above it the text is refused,
/// never saturated).
pub const MAX_COUNT: u64 = 1_000_000_000;

/// The range of one field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// Smallest value accepted.
    pub min: f64,
    /// Largest value accepted.
    pub max: f64,
    /// The unit, as messages write it ("" for none).
    pub unit: &'static str,
}

const fn limit(min: f64, max: f64, unit: &'static str) -> Limit {
    Limit { min, max, unit }
}

/// The range of the field at `path` (indices ignored: `cables[2].frame` is
/// `cables[].frame`), or None for a field without one.
pub fn of(path: &str) -> Option<Limit> {
    let generic = crate::decode::generic_path(path);
    Some(match generic.as_str() {
        "platform.mass" => limit(1e-3, 1e5, "kg"),
        "platform.inertia" => limit(1e-9, 1e7, "kg m²"),
        "gravity" => limit(-1e3, 1e3, "m/s²"),
        "cables[].frame" | "cables[].platform" | "platform.center_of_mass" | "home" => {
            limit(-1e4, 1e4, "m")
        }
        "tension.min" => limit(0.0, 1e7, "N"),
        "tension.max" => limit(1e-3, 1e7, "N"),
        "mpc.dt" => limit(1e-5, 10.0, "s"),
        "mpc.weights.state" | "mpc.weights.tension" | "mpc.weights.tension_rate" => {
            limit(0.0, 1e12, "")
        }
        "drives.drum_radius" => limit(1e-4, 10.0, "m"),
        "drives.gear_ratio" => limit(1e-3, 1e4, ""),
        "drives.max_motor_velocity" => limit(1e-3, 1e5, "rad/s"),
        "drives.counts_per_revolution" | "plant.encoder_counts_per_revolution" => {
            limit(1.0, 1e9, "counts")
        }
        "drives.tension_sensor_range" => limit(-1e8, 1e8, "N"),
        "drives.fault_hold_time" | "drives.stuck_tension_time" => limit(0.0, 3600.0, "s"),
        "drives.cable_stiffness" | "plant.cable_stiffness" => limit(1.0, 1e10, "N"),
        "drives.cable_damping" => limit(1e-6, 1e8, "N s/m"),
        "drives.relaxation_fraction" => limit(1e-6, 10.0, ""),
        "drives.relaxation_time" => limit(1e-4, 10.0, "s"),
        "drives.actuation_delay" | "drives.velocity_time_constant" | "drives.load_pin_filter" => {
            limit(0.0, 10.0, "s")
        }
        "plant.cable_damping" => limit(0.0, 1e8, "N s/m"),
        "tension_loop.kp" => limit(0.0, 1e3, "(m/s)/N"),
        "tension_loop.ki" => limit(0.0, 1e4, "(m/s)/(N s)"),
        "tension_loop.integral_limit" => limit(0.0, 1e9, "N s"),
        "forward_kinematics.tolerance" => limit(1e-15, 1.0, "m"),
        "forward_kinematics.residual_limit" => limit(1e-12, 100.0, "m"),
        "plant.integration_step" => limit(1e-7, 10.0, "s"),
        "plant.winch_time_constant" => limit(0.0, 10.0, "s"),
        "plant.max_motor_acceleration" => limit(1e-3, 1e8, "rad/s²"),
        "plant.load_pin_noise" => limit(0.0, 1e6, "N"),
        "mpc.disturbance_gain" => limit(0.0, 1.0, ""),
        other => return crate::plant_section::limit(other),
    })
}

/// `v` as a message writes it: the shorter of the plain and the exponent
/// forms (`0.05`, `1e-12`, `1e21`), read back to the same number.
pub fn number_text(v: f64) -> String {
    let plain = format!("{v}");
    let exponent = format!("{v:e}");
    if exponent.len() < plain.len() {
        exponent
    } else {
        plain
    }
}

/// `v` as messages write it, with its unit.
pub fn with_unit(v: f64, unit: &str) -> String {
    if unit.is_empty() {
        number_text(v)
    } else {
        format!("{} {unit}", number_text(v))
    }
}

/// Why `v` is outside `limit`, or None when it is inside.
pub fn violation(v: f64, limit: Limit) -> Option<String> {
    if v < limit.min {
        Some(format!(
            "is {}, below {}, the smallest this tool handles",
            with_unit(v, limit.unit),
            with_unit(limit.min, limit.unit)
        ))
    } else if v > limit.max {
        Some(format!(
            "is {}, above {}, the largest this tool handles",
            with_unit(v, limit.unit),
            with_unit(limit.max, limit.unit)
        ))
    } else {
        None
    }
}

/// Why the number written `text` and read as `v` cannot stand for what was
/// written: it overflowed to ±∞ or fell below the smallest normal `f64`
/// (a subnormal, or a non-zero number read as 0).
pub fn unrepresentable(text: &str, v: f64) -> Option<String> {
    let shown = crate::schema::clipped(text);
    let mantissa = text
        .trim()
        .split(['e', 'E'])
        .next()
        .unwrap_or("")
        .to_string();
    let nonzero_digits = mantissa.bytes().any(|b| (b'1'..=b'9').contains(&b));
    if v.is_infinite() {
        Some(format!(
            "is `{shown}`, beyond the largest number an f64 holds ({:e})",
            f64::MAX
        ))
    } else if (v == 0.0 && nonzero_digits) || (v != 0.0 && v.abs() < f64::MIN_POSITIVE) {
        Some(format!(
            "is `{shown}`, closer to 0 than the smallest normal f64 ({:e}), so it cannot be represented",
            f64::MIN_POSITIVE
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiny_and_huge_numbers_are_unrepresentable() {
        assert!(unrepresentable("4.9e-324", 4.9e-324).is_some());
        assert!(unrepresentable("1e-400", 0.0).is_some());
        assert!(unrepresentable("1e400", f64::INFINITY).is_some());
        assert!(unrepresentable("0.000", 0.0).is_none());
        assert!(unrepresentable("0e5", 0.0).is_none());
        assert!(unrepresentable("1e-300", 1e-300).is_none());
    }

    #[test]
    fn every_limit_is_ordered_and_indices_are_ignored() {
        let l = of("cables[12].frame").unwrap();
        assert_eq!(l, of("cables[].frame").unwrap());
        assert!(violation(2e4, l).unwrap().contains("above 1e4 m"));
        assert!(violation(0.0, l).is_none());
        assert!(of("name").is_none());
    }
}
