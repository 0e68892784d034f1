//! Which plant a run is tried on: the exact one (the description, with the
//! drive timing and cable relaxation it declares) or the realistic one (`Hardware::typical`,
//! `ModelError::typical`, and whatever a plant file's `plant.realistic` and
//! `plant.model_error` give instead), with its parameters checked.

use cdpr_reference::robot::Robot;
use cdpr_simulator::PlantParams;

/// Which plant a run is tried on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Fidelity {
    /// The description itself (up to noise, quantisation and the winch lag).
    Exact,
    /// The hardware effects and a calibrated robot's model error (FIDELITY.md).
    Realistic,
    /// Both, side by side.
    Both,
}

impl Fidelity {
    /// The plants it names, in the order they are shown.
    pub fn plants(self) -> &'static [Fidelity] {
        match self {
            Fidelity::Exact => &[Fidelity::Exact],
            Fidelity::Realistic => &[Fidelity::Realistic],
            Fidelity::Both => &[Fidelity::Exact, Fidelity::Realistic],
        }
    }

    /// As the summaries name it.
    pub fn label(self) -> &'static str {
        match self {
            Fidelity::Exact => "exact",
            Fidelity::Realistic => "realistic",
            Fidelity::Both => "both",
        }
    }
}

/// A plant to run on: its robot, its parameters and what it is, in words.
pub struct PlantChoice {
    pub fidelity: Fidelity,
    pub robot: Robot,
    pub params: PlantParams,
    pub described: String,
}

/// The realistic plant's hardware: [`Hardware::typical_for`] the robot's
/// maximum tension, never less delay
/// or filtering than the description `declared` for its own drives, and
/// whatever `plant.realistic` gives instead. Its creep is the typical
/// cable's (or `plant.realistic.creep`), not the relaxation a description
/// declares: the controller's model of the cable is what the realistic
/// plant tries, not what it copies.
pub fn realistic_hardware(
    section: &cdpr_description::validate::PlantSection,
    declared: &cdpr_simulator::plant::Hardware,
    dt: f64,
    tension_max: f64,
) -> cdpr_simulator::plant::Hardware {
    use cdpr_simulator::plant::{Hardware, RelaxationBranch, MAX_BRANCHES};
    let mut h = Hardware::typical_for(tension_max);
    let given = section.realistic.clone().unwrap_or_default();
    match given.actuation_delay {
        Some(d) => h.set_delay(d, dt),
        None if declared.delay(dt) > h.delay(dt) => {
            h.delay_periods = declared.delay_periods;
            h.delay_extra = declared.delay_extra;
        }
        None => {}
    }
    h.load_pin_filter = given
        .load_pin_filter
        .unwrap_or(h.load_pin_filter.max(declared.load_pin_filter));
    if given.rotor_inertia == Some(0.0) {
        h.drive = None;
    } else if let Some(drive) = h.drive.as_mut() {
        drive.rotor_inertia = given.rotor_inertia.unwrap_or(drive.rotor_inertia);
        drive.torque_limit = given.torque_limit.unwrap_or(drive.torque_limit);
        drive.viscous_friction = given.viscous_friction.unwrap_or(drive.viscous_friction);
        drive.coulomb_friction = given.coulomb_friction.unwrap_or(drive.coulomb_friction);
    }
    if let Some(creep) = &given.creep {
        h.relaxation = [None; MAX_BRANCHES];
        for (slot, b) in h.relaxation.iter_mut().zip(creep) {
            *slot = Some(RelaxationBranch {
                fraction: b.fraction,
                time_constant: b.time_constant,
            });
        }
    }
    h.pulley_radius = given.pulley_radius.unwrap_or(h.pulley_radius);
    h.load_pin_bias = given.load_pin_bias.unwrap_or(h.load_pin_bias);
    h
}

/// `v` to three significant digits, without trailing zeros (`12`,
/// `0.00164`, `10.6`).
fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (2.0 - v.abs().log10().floor()).clamp(0.0, 12.0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The realistic plant's model error: [`ModelError::typical`] with
/// whatever `plant.model_error` gives instead.
pub fn realistic_model_error(
    section: &cdpr_description::validate::PlantSection,
) -> cdpr_simulator::model_error::ModelError {
    let mut e = cdpr_simulator::model_error::ModelError::typical();
    if let Some(g) = &section.model_error {
        let set = |v: &mut f64, given: Option<f64>| *v = given.unwrap_or(*v);
        set(&mut e.mass, g.mass);
        set(&mut e.inertia, g.inertia);
        set(&mut e.center_of_mass, g.center_of_mass);
        set(&mut e.frame_points, g.frame_points);
        set(&mut e.platform_points, g.platform_points);
        set(&mut e.drum_radius, g.drum_radius);
        set(&mut e.cable_stiffness, g.cable_stiffness);
        set(&mut e.home, g.homing);
        e.seed = g.seed.unwrap_or(e.seed);
    }
    e
}

/// The realistic plant of `robot` with `params` (the description's plant):
/// [`Hardware::typical_for`] its tensions (with the declared delay and filter where they are
/// longer) and [`ModelError::typical`], each overridden where the plant
/// description's `plant.realistic` and `plant.model_error` say otherwise;
/// the integration step checked again (the cables are stiffer against fast
/// changes).
pub fn realistic_choice(
    robot: &Robot,
    params: &PlantParams,
    section: &cdpr_description::validate::PlantSection,
    given_step: Option<f64>,
) -> Result<PlantChoice, String> {
    use cdpr_simulator::model_error::realistic_plant;
    let hardware = realistic_hardware(section, &params.hardware, robot.mpc.dt, robot.tension_max);
    let error = realistic_model_error(section);
    let setup = realistic_plant(robot, params, hardware.clone(), &error);
    let min_step = robot.mpc.dt / cdpr_description::validate::MAX_SUBSTEPS_PER_PERIOD;
    let params = cdpr_simulator::integration::with_integration_step(
        &setup.robot,
        setup.params,
        given_step,
        min_step,
    )
    .map_err(|e| format!("error: the realistic plant: {e}"))?;
    let delay = hardware.delay(robot.mpc.dt);
    Ok(PlantChoice {
        fidelity: Fidelity::Realistic,
        robot: setup.robot,
        described: format!(
            "realistic plant: {}, {}, {}, {}, {}; model error: {}",
            if delay > 0.0 {
                format!("{} ms measurement-to-actuation delay", number(1e3 * delay))
            } else {
                "no measurement-to-actuation delay".into()
            },
            match &hardware.drive {
                Some(d) => format!(
                    "drives with inertia ({} kg m²), friction and a {} N m torque limit",
                    number(d.rotor_inertia),
                    number(d.torque_limit)
                ),
                None => "ideal velocity-source winches".into(),
            },
            {
                let branches: Vec<String> = hardware
                    .relaxation
                    .iter()
                    .flatten()
                    .map(|b| format!("{} EA in {} s", b.fraction, b.time_constant))
                    .collect();
                if branches.is_empty() {
                    "linearly elastic cables".to_string()
                } else {
                    format!("cable creep and hysteresis ({})", branches.join(", "))
                }
            },
            if hardware.pulley_radius > 0.0 {
                format!("{} mm pulleys", number(1e3 * hardware.pulley_radius))
            } else {
                "fixed drawing points".into()
            },
            match (hardware.load_pin_bias > 0.0, hardware.load_pin_filter > 0.0) {
                (false, false) => "ideal load pins".to_string(),
                (bias, filter) => format!(
                    "load pins with {} and {}",
                    if bias {
                        format!("a {} N bias", number(hardware.load_pin_bias))
                    } else {
                        "no bias".into()
                    },
                    if filter {
                        format!("a {} ms filter", number(1e3 * hardware.load_pin_filter))
                    } else {
                        "no filter".into()
                    }
                ),
            },
            setup.drawn
        ),
        params,
    })
}

/// The plant's parameters: the description's `plant:` section (its cable
/// stiffness and damping defaulting to the controller's, given or derived;
/// the delay, load-pin filter, velocity lag and cable relaxation its
/// `drives:` declare),
/// the simulator's defaults for the rest, and the RK4 step checked against
/// the plant's stiffest mode or, when not given, chosen from it
/// (`cdpr_simulator::integration`); an error names the step and its bound.
pub fn plant_params(checked: &cdpr_codegen::Checked) -> Result<PlantParams, String> {
    let d = PlantParams::default();
    let p = &checked.plant;
    let params = PlantParams {
        cable_stiffness: p
            .cable_stiffness
            .or(checked.robot.drives.cable_stiffness)
            .unwrap_or(d.cable_stiffness),
        cable_damping: p
            .cable_damping
            .or(checked.robot.drives.cable_damping)
            .unwrap_or(d.cable_damping),
        winch_time_constant: p.winch_time_constant.unwrap_or(
            if checked.robot.drives.timing.velocity_time_constant > 0.0 {
                checked.robot.drives.timing.velocity_time_constant
            } else {
                d.winch_time_constant
            },
        ),
        max_motor_acceleration: p.max_motor_acceleration.unwrap_or(d.max_motor_acceleration),
        encoder_counts_per_revolution: p
            .encoder_counts_per_revolution
            .unwrap_or(d.encoder_counts_per_revolution),
        load_pin_noise: p.load_pin_noise.unwrap_or(d.load_pin_noise),
        integration_step: d.integration_step,
        seed: p.seed.unwrap_or(d.seed),
        pretension: d.pretension,
        hardware: cdpr_simulator::plant::Hardware::declared(
            &checked.robot.drives,
            checked.robot.mpc.dt,
        ),
    };
    // Never more than MAX_SUBSTEPS_PER_PERIOD steps per control period.
    let min_step = checked.robot.mpc.dt / cdpr_description::validate::MAX_SUBSTEPS_PER_PERIOD;
    cdpr_simulator::integration::with_integration_step(
        &checked.robot,
        params,
        p.integration_step,
        min_step,
    )
    .map_err(|e| e.to_string())
}

/// [`plant_params`], or None with the error printed against `path`.
pub fn plant_params_or_report(
    path: &std::path::Path,
    checked: &cdpr_codegen::Checked,
) -> Option<PlantParams> {
    match plant_params(checked) {
        Ok(params) => Some(params),
        Err(why) => {
            errln!("error: {}: {why}", crate::shown(path));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant file's creep branches fill the simulator's fixed-size cable
    /// state: the description takes no more than the simulator holds.
    #[test]
    fn the_creep_branches_a_plant_file_takes_fit_the_simulator() {
        assert_eq!(
            cdpr_description::plant_section::MAX_CREEP_BRANCHES,
            cdpr_simulator::plant::MAX_BRANCHES
        );
    }

    #[test]
    fn numbers_in_the_plant_description() {
        assert_eq!(number(12.0), "12");
        assert_eq!(number(1.64e-3), "0.00164");
        assert_eq!(number(10.610_33), "10.6");
        assert_eq!(number(0.35), "0.35");
        assert_eq!(number(37.1), "37.1");
        assert_eq!(number(0.0), "0");
    }
}
