//! The simulated plant's parameters as a description gives them (`plant:`),
//! and in particular the realistic plant's (`plant.realistic`, the hardware
//! effects, and `plant.model_error`, a calibrated robot's error), so that a
//! user runs the controller against a plant of their own choosing with
//! `cdpr simulate --plant their.yaml --fidelity realistic`.
//!
//! Only the simulator reads these; the generated controller never sees them.
//! Each value is decoded and range-checked where it stands (same messages,
//! `file:LINE:COL: what is wrong; expected what is allowed`), and a field not
//! given keeps the simulator's typical value (FIDELITY.md gives its source).
//!
//! For example (every key optional, the defaults in FIDELITY.md):
//!
//! ```yaml
//! plant:
//!   realistic:
//!     actuation_delay: 0.015          # s, measurement to actuation
//!     rotor_inertia: 2.0e-3           # kg m² at the motor (0: ideal velocity source)
//!     torque_limit: 30                # N m at the motor
//!     creep:                          # Maxwell branches (at most 3; [] for none)
//!       - { fraction: 0.3, time_constant: 2.0 }
//!   model_error:
//!     frame_points: 0.005             # m, each drawing point's offset
//!     seed: 11                        # the directions and signs drawn
//! ```

use crate::limits::{self, Limit};
use crate::schema::{Decoder, Field, Section, Spanned};
use crate::yaml::Node;

/// The most Maxwell branches `plant.realistic.creep` takes (the simulator's
/// fixed-size cable state).
pub const MAX_CREEP_BRANCHES: usize = 3;

/// The simulated plant's parameters as the description gives them (`plant:`;
/// `None` where it does not).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlantSection {
    /// EA, N.
    pub cable_stiffness: Option<f64>,
    /// N s/m.
    pub cable_damping: Option<f64>,
    /// s.
    pub integration_step: Option<f64>,
    /// s.
    pub winch_time_constant: Option<f64>,
    /// rad/s².
    pub max_motor_acceleration: Option<f64>,
    /// Counts per motor revolution.
    pub encoder_counts_per_revolution: Option<f64>,
    /// N.
    pub load_pin_noise: Option<f64>,
    /// Noise seed.
    pub seed: Option<u64>,
    /// `plant.realistic`: the hardware effects of the realistic plant.
    pub realistic: Option<RealisticSection>,
    /// `plant.model_error`: the realistic plant's calibration error.
    pub model_error: Option<ModelErrorSection>,
}

/// `plant.realistic` (each `None` keeps the typical value).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RealisticSection {
    /// Measurement-to-actuation delay, s.
    pub actuation_delay: Option<f64>,
    /// Rotor, gearbox and drum inertia at the motor, kg m² (0: no drive dynamics).
    pub rotor_inertia: Option<f64>,
    /// The drive's peak torque at the motor, N m.
    pub torque_limit: Option<f64>,
    /// Viscous friction at the motor, N m s/rad.
    pub viscous_friction: Option<f64>,
    /// Coulomb friction at the motor, N m.
    pub coulomb_friction: Option<f64>,
    /// The cables' Maxwell branches (an empty list: linearly elastic).
    pub creep: Option<Vec<CreepBranch>>,
    /// Radius of the swivelling pulleys, m (0: fixed drawing points).
    pub pulley_radius: Option<f64>,
    /// Standard deviation of each load pin's bias, N.
    pub load_pin_bias: Option<f64>,
    /// Time constant of the load pins' first-order filter, s.
    pub load_pin_filter: Option<f64>,
}

/// One Maxwell branch: a spring of `fraction`·EA behind a damper relaxing in
/// `time_constant` s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreepBranch {
    /// f_k, a fraction of EA.
    pub fraction: f64,
    /// T_k, s.
    pub time_constant: f64,
}

/// `plant.model_error`: magnitudes of the realistic plant's departures from
/// the description (each `None` keeps the typical value; all 0: no error).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelErrorSection {
    /// Relative error of the mass.
    pub mass: Option<f64>,
    /// Relative error of the inertia.
    pub inertia: Option<f64>,
    /// Offset of the centre of mass, m.
    pub center_of_mass: Option<f64>,
    /// Offset of each drawing point, m.
    pub frame_points: Option<f64>,
    /// Offset of each attachment point, m.
    pub platform_points: Option<f64>,
    /// Relative error of the drums' radius.
    pub drum_radius: Option<f64>,
    /// Relative error of EA.
    pub cable_stiffness: Option<f64>,
    /// The homing error (the true pose at calibration), m.
    pub homing: Option<f64>,
    /// The seed the directions and signs are drawn from.
    pub seed: Option<u64>,
}

const fn optional(name: &'static str) -> Field {
    Field {
        name,
        required: false,
    }
}

const REALISTIC: &[Field] = &[
    optional("actuation_delay"),
    optional("rotor_inertia"),
    optional("torque_limit"),
    optional("viscous_friction"),
    optional("coulomb_friction"),
    optional("creep"),
    optional("pulley_radius"),
    optional("load_pin_bias"),
    optional("load_pin_filter"),
];
const CREEP_BRANCH: &[Field] = &[
    Field {
        name: "fraction",
        required: true,
    },
    Field {
        name: "time_constant",
        required: true,
    },
];
const MODEL_ERROR: &[Field] = &[
    optional("mass"),
    optional("inertia"),
    optional("center_of_mass"),
    optional("frame_points"),
    optional("platform_points"),
    optional("drum_radius"),
    optional("cable_stiffness"),
    optional("homing"),
    optional("seed"),
];

/// The keys of `plant.realistic` and `plant.model_error` (for the `plant` help).
pub const SUBSECTIONS: [&str; 2] = ["realistic", "model_error"];

/// What the field at the generic `path` accepts, for the `plant.realistic`
/// and `plant.model_error` fields.
pub fn help(path: &str) -> Option<&'static str> {
    Some(match path {
        "plant.realistic" => "a mapping of the realistic plant's hardware (`cdpr simulate --fidelity realistic`) with optional actuation_delay, rotor_inertia, torque_limit, viscous_friction, coulomb_friction, creep, pulley_radius, load_pin_bias and load_pin_filter (each defaulting to the typical industrial winch robot of FIDELITY.md)",
        "plant.realistic.actuation_delay" => "the realistic plant's measurement-to-actuation delay in s, a number from 0 to 1 (default: one control period + 2 ms, or the description's drives.actuation_delay if longer)",
        "plant.realistic.rotor_inertia" => "the rotor, gearbox and drum inertia at the motor in kg m², 0 (ideal velocity-source winches, then without torque_limit, viscous_friction and coulomb_friction) or a number from 1e-6 to 10 (default 1.64e-3)",
        "plant.realistic.torque_limit" => "the drive's peak torque at the motor in N m, a number from 1e-3 to 1e5 (default 37)",
        "plant.realistic.viscous_friction" => "the viscous friction at the motor in N m s/rad, a number from 0 to 1e3 (default 2e-3)",
        "plant.realistic.coulomb_friction" => "the Coulomb friction at the motor in N m, a number from 0 to 1e4 (default 0.4)",
        "plant.realistic.creep" => "a list of at most 3 Maxwell branches `{ fraction: f, time_constant: T }` (f · EA relaxing in T s), or [] for linearly elastic cables (default: 0.35 in 1.6 s and 0.4 in 640 s)",
        "plant.realistic.creep[]" => "a Maxwell branch `{ fraction: f, time_constant: T }`",
        "plant.realistic.creep[].fraction" => "the branch's stiffness as a fraction of EA, a number from 0 to 10",
        "plant.realistic.creep[].time_constant" => "the branch's relaxation time in s, a number from 1e-3 to 1e7",
        "plant.realistic.pulley_radius" => "the swivelling pulleys' radius in m, a number from 0 (fixed drawing points) to 1 (default 0.04)",
        "plant.realistic.load_pin_bias" => "the standard deviation of each load pin's constant bias in N, a number from 0 to 1e6 (default 10)",
        "plant.realistic.load_pin_filter" => "the load pins' first-order filter time constant in s, a number from 0 to 10 (default 1/(2π·15 Hz), or the description's drives.load_pin_filter if longer)",
        "plant.model_error" => "a mapping of the realistic plant's departures from the description with optional mass, inertia, center_of_mass, frame_points, platform_points, drum_radius, cable_stiffness, homing and seed (each defaulting to a calibrated robot's: FIDELITY.md)",
        "plant.model_error.mass" => "the mass's relative error, a number from 0 to 0.9 (default 0.03)",
        "plant.model_error.inertia" => "the inertia's relative error, a number from 0 to 0.9 (default 0.1)",
        "plant.model_error.center_of_mass" => "the centre of mass's offset in m, a number from 0 to 0.1 (default 0.005)",
        "plant.model_error.frame_points" => "each drawing point's offset in m, a number from 0 to 0.1 (default 0.003)",
        "plant.model_error.platform_points" => "each attachment point's offset in m, a number from 0 to 0.1 (default 0.001)",
        "plant.model_error.drum_radius" => "the drums' relative radius error, a number from 0 to 0.5 (default 0.003)",
        "plant.model_error.cable_stiffness" => "EA's relative error, a number from 0 to 0.9 (default 0.25)",
        "plant.model_error.homing" => "the homing error (the true pose at calibration) in m, a number from 0 to 0.1 (default 0.001)",
        "plant.model_error.seed" => "the seed the error's directions and signs are drawn from, a whole number (default 7)",
        _ => return None,
    })
}

/// The range of the field at the generic `path`, for these fields.
pub fn limit(path: &str) -> Option<Limit> {
    let l = |min, max, unit| Limit { min, max, unit };
    Some(match path {
        "plant.realistic.actuation_delay" => l(0.0, 1.0, "s"),
        "plant.realistic.rotor_inertia" => l(0.0, 10.0, "kg m²"),
        "plant.realistic.torque_limit" => l(1e-3, 1e5, "N m"),
        "plant.realistic.viscous_friction" => l(0.0, 1e3, "N m s/rad"),
        "plant.realistic.coulomb_friction" => l(0.0, 1e4, "N m"),
        "plant.realistic.creep[].fraction" => l(0.0, 10.0, ""),
        "plant.realistic.creep[].time_constant" => l(1e-3, 1e7, "s"),
        "plant.realistic.pulley_radius" => l(0.0, 1.0, "m"),
        "plant.realistic.load_pin_bias" => l(0.0, 1e6, "N"),
        "plant.realistic.load_pin_filter" => l(0.0, 10.0, "s"),
        "plant.model_error.mass"
        | "plant.model_error.inertia"
        | "plant.model_error.cable_stiffness" => l(0.0, 0.9, ""),
        "plant.model_error.drum_radius" => l(0.0, 0.5, ""),
        "plant.model_error.center_of_mass"
        | "plant.model_error.frame_points"
        | "plant.model_error.platform_points"
        | "plant.model_error.homing" => l(0.0, 0.1, "m"),
        _ => return None,
    })
}

/// The number at `key` of `s`, inside its range (reported and `None` otherwise).
fn ranged(dec: &mut Decoder, s: &Section, key: &str) -> Option<f64> {
    let path = s.path_of(key);
    ranged_at(dec, s.get(key)?, &path)
}

fn ranged_at(dec: &mut Decoder, node: &Node, path: &str) -> Option<f64> {
    let Spanned { value, mark } = dec.number(node, path)?;
    match limits::of(path).and_then(|range| limits::violation(value, range)) {
        Some(why) => {
            dec.wrong(mark, path, why);
            None
        }
        None => Some(value),
    }
}

/// `plant.realistic`, or None when absent or not a mapping (reported).
pub fn decode_realistic(dec: &mut Decoder, node: &Node) -> Option<RealisticSection> {
    let s = dec.section(node, "plant.realistic", REALISTIC)?;
    let creep = s.get("creep").and_then(|n| decode_creep(dec, n));
    let section = RealisticSection {
        actuation_delay: ranged(dec, &s, "actuation_delay"),
        rotor_inertia: ranged(dec, &s, "rotor_inertia"),
        torque_limit: ranged(dec, &s, "torque_limit"),
        viscous_friction: ranged(dec, &s, "viscous_friction"),
        coulomb_friction: ranged(dec, &s, "coulomb_friction"),
        creep,
        pulley_radius: ranged(dec, &s, "pulley_radius"),
        load_pin_bias: ranged(dec, &s, "load_pin_bias"),
        load_pin_filter: ranged(dec, &s, "load_pin_filter"),
    };
    check_drive(dec, &s, &section);
    Some(section)
}

/// The least rotor inertia taken, kg m²: below it the rotor's mode on the
/// cable's spring needs steps far shorter than any plant here takes.
pub const MIN_ROTOR_INERTIA: f64 = 1e-6;

/// A rotor inertia of 0 (no drive dynamics) or at least
/// [`MIN_ROTOR_INERTIA`]; no torque or friction without a drive.
fn check_drive(dec: &mut Decoder, s: &Section, section: &RealisticSection) {
    let Some(j) = section.rotor_inertia else {
        return;
    };
    let mark = |key: &str| s.get(key).map(|n| n.mark).unwrap_or(s.mark);
    if j > 0.0 && j < MIN_ROTOR_INERTIA {
        dec.wrong(
            mark("rotor_inertia"),
            "plant.realistic.rotor_inertia",
            format!("is {}", limits::number_text(j)),
        );
    }
    if j == 0.0 {
        for key in ["torque_limit", "viscous_friction", "coulomb_friction"] {
            if s.get(key).is_some() {
                dec.wrong(
                    mark(key),
                    &s.path_of(key),
                    "is given with `plant.realistic.rotor_inertia: 0` (ideal velocity-source winches have no torque limit or friction)",
                );
            }
        }
    }
}

fn decode_creep(dec: &mut Decoder, node: &Node) -> Option<Vec<CreepBranch>> {
    let path = "plant.realistic.creep";
    let items = dec.list(node, path)?;
    if items.len() > MAX_CREEP_BRANCHES {
        dec.wrong(node.mark, path, format!("has {} branches", items.len()));
        return None;
    }
    let mut branches = Vec::with_capacity(items.len());
    let mut ok = true;
    for (i, item) in items.iter().enumerate() {
        let here = format!("{path}[{i}]");
        let Some(b) = dec.section(item, &here, CREEP_BRANCH) else {
            ok = false;
            continue;
        };
        match (
            ranged(dec, &b, "fraction"),
            ranged(dec, &b, "time_constant"),
        ) {
            (Some(fraction), Some(time_constant)) => branches.push(CreepBranch {
                fraction,
                time_constant,
            }),
            _ => ok = false,
        }
    }
    ok.then_some(branches)
}

/// `plant.model_error`, or None when absent or not a mapping (reported).
pub fn decode_model_error(dec: &mut Decoder, node: &Node) -> Option<ModelErrorSection> {
    let s = dec.section(node, "plant.model_error", MODEL_ERROR)?;
    let seed = s
        .get("seed")
        .and_then(|n| dec.count(n, &s.path_of("seed")))
        .map(|c| c.value as u64);
    Some(ModelErrorSection {
        mass: ranged(dec, &s, "mass"),
        inertia: ranged(dec, &s, "inertia"),
        center_of_mass: ranged(dec, &s, "center_of_mass"),
        frame_points: ranged(dec, &s, "frame_points"),
        platform_points: ranged(dec, &s, "platform_points"),
        drum_radius: ranged(dec, &s, "drum_radius"),
        cable_stiffness: ranged(dec, &s, "cable_stiffness"),
        homing: ranged(dec, &s, "homing"),
        seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// planar4 with `plant` appended: its plant section, or the messages.
    fn check(plant: &str) -> Result<PlantSection, Vec<String>> {
        let text = format!("{}\n{plant}", include_str!("../../robots/planar4.yaml"));
        crate::check_source("plant.yaml", text.as_bytes())
            .map(|c| c.plant)
            .map_err(|d| d.iter().map(|d| d.without_severity()).collect())
    }

    /// The lines before `plant` (planar4.yaml's and the blank one).
    fn base_lines() -> usize {
        include_str!("../../robots/planar4.yaml").lines().count() + 1
    }

    #[test]
    fn a_realistic_plant_of_ones_own() {
        let section = check("plant:\n  realistic:\n    actuation_delay: 0.02\n    rotor_inertia: 0\n    creep:\n      - { fraction: 0.3, time_constant: 2 }\n  model_error:\n    frame_points: 0.005\n    seed: 11\n").unwrap();
        let realistic = section.realistic.unwrap();
        assert_eq!(realistic.actuation_delay, Some(0.02));
        assert_eq!(realistic.rotor_inertia, Some(0.0));
        assert_eq!(
            realistic.creep,
            Some(vec![CreepBranch {
                fraction: 0.3,
                time_constant: 2.0
            }])
        );
        assert_eq!(realistic.torque_limit, None);
        let error = section.model_error.unwrap();
        assert_eq!((error.frame_points, error.seed), (Some(0.005), Some(11)));
        assert_eq!(error.mass, None);
        let none = check("plant:\n  realistic:\n    creep: []\n").unwrap();
        assert_eq!(none.realistic.unwrap().creep, Some(vec![]));
        assert_eq!(none.model_error, None);
    }

    #[test]
    fn each_wrong_value_is_reported_where_it_stands() {
        let errors = check("plant:\n  realistic:\n    actuation_delay: 5\n    creep:\n      - { fraction: -1, time_constant: 2 }\n      - { fraction: 0.1 }\n    pulleys: 0.04\n  model_error:\n    mass: 2\n    seed: -3\n").unwrap_err();
        let expect = [
            (3, 22, "`plant.realistic.actuation_delay` is 5 s, above 1 s"),
            (5, 21, "`plant.realistic.creep[0].fraction` is -1, below 0"),
            (
                6,
                9,
                "missing field `time_constant` in `plant.realistic.creep[1]`",
            ),
            (7, 5, "unknown field `pulleys` in `plant.realistic`"),
            (9, 11, "`plant.model_error.mass` is 2, above 0.9"),
            (
                10,
                11,
                "`plant.model_error.seed` is `-3`, not a whole number",
            ),
        ];
        for (line, col, what) in expect {
            let at = format!("plant.yaml:{}:{col}: {what}", base_lines() + line);
            assert!(
                errors.iter().any(|m| m.starts_with(&at)),
                "{at}\nin {errors:#?}"
            );
        }
        assert_eq!(errors.len(), expect.len(), "{errors:#?}");
        let many = "plant:\n  realistic:\n    creep: [{fraction: 1, time_constant: 1}, {fraction: 1, time_constant: 1}, {fraction: 1, time_constant: 1}, {fraction: 1, time_constant: 1}]\n";
        let light = check("plant:\n  realistic:\n    rotor_inertia: 1e-9\n").unwrap_err();
        assert!(
            light[0].contains("`plant.realistic.rotor_inertia` is 1e-9"),
            "{light:?}"
        );
        let errors = check(many).unwrap_err();
        assert!(
            errors[0]
                .contains("`plant.realistic.creep` has 4 branches; expected a list of at most 3"),
            "{errors:?}"
        );
    }
}
