//! The robot description format: its fields, their help texts and defaults,
//! and the decoding of a YAML tree into a [`RawDescription`].
//!
//! ```yaml
//! name: hrpcable
//! motion: spatial              # spatial: n = 6; planar: n = 3, points as [x, y]
//! gravity: [0, 0, -9.81]       # m/s^2, base frame
//! platform:
//!   mass: 23.0305              # kg
//!   center_of_mass: [0, 0, 0]  # m, platform frame (optional, default origin)
//!   inertia: [2.2, 2.2, 2.2]   # kg m^2: [ixx, iyy, izz] or a full 3x3 (planar: also izz alone)
//! cables:
//!   - frame: [-4.1948, -1.7756, 3.0136]    # A_i, base frame, m
//!     platform: [-0.2492, 0.2021, 0.1291]  # B_i, platform frame, m
//! tension: { min: 100.0, max: 400.0 }      # N
//! home: [0, 0, 1.2, 0, 0, 0]
//! mpc:
//!   dt: 0.01
//!   prediction_horizon: 6
//!   control_horizon: 3
//!   move_blocking: 1               # optional: periods each control move is held (default: moves 10 ms long)
//!   weights: { state: [...2n values...], tension: 3.3e-3, tension_rate: 0.3 }
//!   qp_max_iterations: 82          # optional, default 3·m·h_c + 10
//!   previous_tension: commanded    # optional: commanded (default) | measured
//!   disturbance_gain: 0.03         # optional, 0 (off) to 1: offset-free estimate (default 1 − exp(−dt/0.1 s))
//! drives:                          # optional
//!   drum_radius: 0.05              # m
//!   gear_ratio: 10
//!   max_motor_velocity: 400        # rad/s
//!   counts_per_revolution: 4096    # default: none (the drives report radians)
//!   direction: [1, -1, ...]        # per cable, default all 1
//!   tension_sensor_range: [-40, 800]  # N, default [-max/10, 2·max]
//!   fault_hold_time: 0.5           # s
//!   cable_stiffness: 1e5           # EA, N; default none (inextensible)
//!   cable_damping: 200             # c, N s/m; default none (no stretch-rate estimate)
//!   relaxation_fraction: 0.25      # f: (1 + f)·EA against changes faster than relaxation_time; default none
//!   relaxation_time: 1.6           # T, s, at most 10; given with relaxation_fraction
//!   stuck_tension_time: 0.25       # s a load pin may repeat its reading bit for bit (0: never)
//!   actuation_delay: 0.012         # s from reading the sensors to the command acting (default 0)
//!   velocity_time_constant: 0.01   # s, the drives' velocity loop as a first-order lag (default 0)
//!   load_pin_filter: 0.0106        # s, the load-pin amplifiers' first-order filter (default 0)
//! tension_loop:                    # optional
//!   kp: 1.0e-3                     # (m/s)/N
//!   ki: 1.0e-2                     # (m/s)/(N s)
//!   integral_limit: 50             # N s
//! forward_kinematics:              # optional
//!   max_iterations: 30
//!   tolerance: 1.0e-10             # m, rad: the step, or the error its contraction estimates
//!   residual_limit: 0.01           # m
//! plant:                           # optional: the simulator's plant only, never the controller
//!   cable_stiffness: 1e5           # EA, N (default: drives.cable_stiffness, else 1e5)
//!   cable_damping: 200             # N s/m (default 200)
//!   integration_step: 2.0e-4       # s, RK4
//!   winch_time_constant: 0.01      # s, first-order lag of the motor velocity
//!   max_motor_acceleration: 5000   # rad/s^2
//!   encoder_counts_per_revolution: 16384
//!   load_pin_noise: 0.5            # N, standard deviation
//!   seed: 1                        # of the sensor noise
//! generator:                       # optional
//!   kernels: auto                  # auto | unrolled | loops: the QP's Cholesky factor and solves
//! ```
//!
//! `drives.cable_stiffness` and `drives.cable_damping` are what the
//! controller assumes; the plant's own cables are `plant.cable_stiffness`
//! (by default the same EA, else 1e5 N) and `plant.cable_damping` (200 N s/m). A plant description (`cdpr simulate --plant`) is
//! laid over the controller's description key by key ([`crate::check_plant_source`]),
//! so it only needs the values that differ.

use crate::diagnostics::Reporter;
use crate::generator::KernelForm;
use crate::schema::{Decoder, Field, Section, Spanned};
use crate::yaml::{Mark, Node, NodeKind};
use cdpr_reference::robot::{Motion, PreviousTension};

mod help;

pub use help::{generic_path, help};

/// Defaults of the optional fields that do not depend on the robot (those
/// that do, the MPC weights, horizons, tension-loop gains and cable model,
/// are derived by [`crate::derive`] from `cdpr_reference::tuning`).
pub mod defaults {
    /// m.
    pub const DRUM_RADIUS: f64 = 0.05;
    /// Motor turns per drum turn.
    pub const GEAR_RATIO: f64 = 10.0;
    /// rad/s.
    pub const MAX_MOTOR_VELOCITY: f64 = 400.0;
    /// s.
    pub const STUCK_TENSION_TIME: f64 = 0.25;
    /// s.
    pub const FAULT_HOLD_TIME: f64 = 0.5;
    /// The default load-pin range, [−tension.max/10, 2·tension.max] N.
    pub fn tension_sensor_range(tension_max: f64) -> [f64; 2] {
        [-0.1 * tension_max, 2.0 * tension_max]
    }
    /// Gauss-Newton iterations.
    pub const FK_MAX_ITERATIONS: usize = 30;
    /// m, rad.
    pub const FK_TOLERANCE: f64 = 1.0e-10;
    /// m.
    pub const FK_RESIDUAL_LIMIT: f64 = 0.01;

    /// Default QP iteration cap: 3·m·h_c + 10.
    pub fn qp_max_iterations(qp_size: usize) -> usize {
        3 * qp_size + 10
    }
}

const fn required(name: &'static str) -> Field {
    Field {
        name,
        required: true,
    }
}
const fn optional(name: &'static str) -> Field {
    Field {
        name,
        required: false,
    }
}

const TOP: &[Field] = &[
    required("name"),
    required("motion"),
    required("gravity"),
    required("platform"),
    required("cables"),
    required("tension"),
    required("home"),
    optional("mpc"),
    optional("drives"),
    optional("tension_loop"),
    optional("forward_kinematics"),
    optional("plant"),
    optional("generator"),
];
const GENERATOR: &[Field] = &[optional("kernels")];
const PLANT: &[Field] = &[
    optional("cable_stiffness"),
    optional("cable_damping"),
    optional("integration_step"),
    optional("winch_time_constant"),
    optional("max_motor_acceleration"),
    optional("encoder_counts_per_revolution"),
    optional("load_pin_noise"),
    optional("seed"),
    optional("realistic"),
    optional("model_error"),
];
const PLATFORM: &[Field] = &[
    required("mass"),
    optional("center_of_mass"),
    required("inertia"),
];
const CABLE: &[Field] = &[required("frame"), required("platform")];
const TENSION: &[Field] = &[required("min"), required("max")];
const MPC: &[Field] = &[
    optional("dt"),
    optional("prediction_horizon"),
    optional("control_horizon"),
    optional("move_blocking"),
    optional("weights"),
    optional("qp_max_iterations"),
    optional("previous_tension"),
    optional("disturbance_gain"),
];
const WEIGHTS: &[Field] = &[
    optional("state"),
    optional("tension"),
    optional("tension_rate"),
];
const DRIVES: &[Field] = &[
    optional("drum_radius"),
    optional("gear_ratio"),
    optional("max_motor_velocity"),
    optional("counts_per_revolution"),
    optional("direction"),
    optional("tension_sensor_range"),
    optional("fault_hold_time"),
    optional("cable_stiffness"),
    optional("cable_damping"),
    optional("relaxation_fraction"),
    optional("relaxation_time"),
    optional("stuck_tension_time"),
    optional("actuation_delay"),
    optional("velocity_time_constant"),
    optional("load_pin_filter"),
];
const TENSION_LOOP: &[Field] = &[optional("kp"), optional("ki"), optional("integral_limit")];
const FORWARD_KINEMATICS: &[Field] = &[
    optional("max_iterations"),
    optional("tolerance"),
    optional("residual_limit"),
];

/// The inertia as written.
#[derive(Clone, Debug, PartialEq)]
pub enum RawInertia {
    /// izz alone (planar robots).
    Scalar(f64),
    /// [ixx, iyy, izz].
    Diagonal([f64; 3]),
    /// A full 3x3, rows as written.
    Full([[f64; 3]; 3]),
}

/// One cable as written.
#[derive(Clone, Debug, PartialEq)]
pub struct RawCable {
    /// Where its mapping starts.
    pub mark: Mark,
    /// A_i.
    pub frame: Option<Spanned<Vec<f64>>>,
    /// B_i.
    pub platform: Option<Spanned<Vec<f64>>>,
}

type Num = Option<Spanned<f64>>;
type Count = Option<Spanned<usize>>;
type List = Option<Spanned<Vec<f64>>>;

/// A description as written: every field that could be read, with its place.
#[derive(Clone, Debug, Default, PartialEq)]
#[allow(missing_docs)]
pub struct RawDescription {
    pub root: Mark,
    pub name: Option<Spanned<String>>,
    pub motion: Option<Spanned<Motion>>,
    pub gravity: List,
    pub platform: Option<Mark>,
    pub mass: Num,
    pub center_of_mass: List,
    pub inertia: Option<Spanned<RawInertia>>,
    pub cables: Option<Spanned<Vec<RawCable>>>,
    pub tension: Option<Mark>,
    pub tension_min: Num,
    pub tension_max: Num,
    pub home: List,
    pub mpc: Option<Mark>,
    pub dt: Num,
    pub prediction_horizon: Count,
    pub control_horizon: Count,
    pub move_blocking: Count,
    pub weights: Option<Mark>,
    pub state_weights: List,
    pub tension_weight: Num,
    pub tension_rate_weight: Num,
    pub qp_max_iterations: Count,
    pub previous_tension: Option<Spanned<PreviousTension>>,
    pub drum_radius: Num,
    pub gear_ratio: Num,
    pub max_motor_velocity: Num,
    pub counts_per_revolution: Num,
    pub direction: List,
    pub tension_sensor_range: List,
    pub fault_hold_time: Num,
    pub cable_stiffness: Num,
    pub cable_damping: Num,
    pub relaxation_fraction: Num,
    pub relaxation_time: Num,
    pub stuck_tension_time: Num,
    pub actuation_delay: Num,
    pub velocity_time_constant: Num,
    pub load_pin_filter: Num,
    pub disturbance_gain: Num,
    pub kp: Num,
    pub ki: Num,
    pub integral_limit: Num,
    pub fk_max_iterations: Count,
    pub fk_tolerance: Num,
    pub fk_residual_limit: Num,
    pub plant_cable_stiffness: Num,
    pub plant_cable_damping: Num,
    pub plant_integration_step: Num,
    pub plant_winch_time_constant: Num,
    pub plant_max_motor_acceleration: Num,
    pub plant_encoder_counts: Num,
    pub plant_load_pin_noise: Num,
    pub plant_seed: Count,
    pub plant_realistic: Option<crate::plant_section::RealisticSection>,
    pub plant_model_error: Option<crate::plant_section::ModelErrorSection>,
    pub kernels: Option<Spanned<KernelForm>>,
}

fn field_number(dec: &mut Decoder, s: &Section, key: &str) -> Num {
    s.get(key).and_then(|n| dec.number(n, &s.path_of(key)))
}
fn field_count(dec: &mut Decoder, s: &Section, key: &str) -> Count {
    s.get(key).and_then(|n| dec.count(n, &s.path_of(key)))
}
fn field_list(dec: &mut Decoder, s: &Section, key: &str) -> List {
    s.get(key).and_then(|n| dec.numbers(n, &s.path_of(key)))
}

/// Decode a whole description; problems go to `report`.
pub fn decode(root: &Node, report: &mut Reporter) -> RawDescription {
    let mut dec = Decoder { report, help };
    let mut raw = RawDescription {
        root: root.mark,
        ..RawDescription::default()
    };
    let Some(top) = dec.section(root, "", TOP) else {
        return raw;
    };
    raw.name = top.get("name").and_then(|n| dec.string(n, "name"));
    raw.motion = top.get("motion").and_then(|n| {
        dec.choice(
            n,
            "motion",
            &[("spatial", Motion::Spatial), ("planar", Motion::Planar)],
        )
    });
    raw.gravity = field_list(&mut dec, &top, "gravity");
    raw.home = field_list(&mut dec, &top, "home");
    platform_and_cables(&mut dec, &top, &mut raw);
    mpc_section(&mut dec, &top, &mut raw);
    drives_section(&mut dec, &top, &mut raw);
    loop_sections(&mut dec, &top, &mut raw);
    plant_section(&mut dec, &top, &mut raw);
    generator_section(&mut dec, &top, &mut raw);
    raw
}

/// `platform`, `cables` and `tension`.
fn platform_and_cables(dec: &mut Decoder, top: &Section, raw: &mut RawDescription) {
    if let Some(p) = top
        .get("platform")
        .and_then(|n| dec.section(n, "platform", PLATFORM))
    {
        raw.platform = Some(p.mark);
        raw.mass = field_number(dec, &p, "mass");
        raw.center_of_mass = field_list(dec, &p, "center_of_mass");
        raw.inertia = p.get("inertia").and_then(|n| inertia(dec, n));
    }
    if let Some(list) = top.get("cables").and_then(|n| dec.list(n, "cables")) {
        let mut cables = Vec::with_capacity(list.len());
        for (i, node) in list.iter().enumerate() {
            let path = format!("cables[{i}]");
            let mut cable = RawCable {
                mark: node.mark,
                frame: None,
                platform: None,
            };
            if let Some(c) = dec.section(node, &path, CABLE) {
                cable.frame = field_list(dec, &c, "frame");
                cable.platform = field_list(dec, &c, "platform");
            }
            cables.push(cable);
        }
        raw.cables = Some(Spanned {
            value: cables,
            mark: top.get("cables").map(|n| n.mark).unwrap_or_default(),
        });
    }
    if let Some(t) = top
        .get("tension")
        .and_then(|n| dec.section(n, "tension", TENSION))
    {
        raw.tension = Some(t.mark);
        raw.tension_min = field_number(dec, &t, "min");
        raw.tension_max = field_number(dec, &t, "max");
    }
}

/// `mpc` and its `weights`.
fn mpc_section(dec: &mut Decoder, top: &Section, raw: &mut RawDescription) {
    if let Some(m) = top.get("mpc").and_then(|n| dec.section(n, "mpc", MPC)) {
        raw.mpc = Some(m.mark);
        raw.dt = field_number(dec, &m, "dt");
        raw.prediction_horizon = field_count(dec, &m, "prediction_horizon");
        raw.control_horizon = field_count(dec, &m, "control_horizon");
        raw.move_blocking = field_count(dec, &m, "move_blocking");
        raw.qp_max_iterations = field_count(dec, &m, "qp_max_iterations");
        raw.disturbance_gain = field_number(dec, &m, "disturbance_gain");
        raw.previous_tension = m.get("previous_tension").and_then(|n| {
            dec.choice(
                n,
                "mpc.previous_tension",
                &[
                    ("commanded", PreviousTension::Commanded),
                    ("measured", PreviousTension::Measured),
                ],
            )
        });
        if let Some(w) = m
            .get("weights")
            .and_then(|n| dec.section(n, "mpc.weights", WEIGHTS))
        {
            raw.weights = Some(w.mark);
            raw.state_weights = field_list(dec, &w, "state");
            raw.tension_weight = field_number(dec, &w, "tension");
            raw.tension_rate_weight = field_number(dec, &w, "tension_rate");
        }
    }
}

/// `drives`.
fn drives_section(dec: &mut Decoder, top: &Section, raw: &mut RawDescription) {
    if let Some(d) = top
        .get("drives")
        .and_then(|n| dec.section(n, "drives", DRIVES))
    {
        raw.drum_radius = field_number(dec, &d, "drum_radius");
        raw.gear_ratio = field_number(dec, &d, "gear_ratio");
        raw.max_motor_velocity = field_number(dec, &d, "max_motor_velocity");
        raw.counts_per_revolution = field_number(dec, &d, "counts_per_revolution");
        raw.direction = field_list(dec, &d, "direction");
        raw.tension_sensor_range = field_list(dec, &d, "tension_sensor_range");
        raw.fault_hold_time = field_number(dec, &d, "fault_hold_time");
        raw.cable_stiffness = field_number(dec, &d, "cable_stiffness");
        raw.cable_damping = field_number(dec, &d, "cable_damping");
        raw.relaxation_fraction = field_number(dec, &d, "relaxation_fraction");
        raw.relaxation_time = field_number(dec, &d, "relaxation_time");
        raw.stuck_tension_time = field_number(dec, &d, "stuck_tension_time");
        raw.actuation_delay = field_number(dec, &d, "actuation_delay");
        raw.velocity_time_constant = field_number(dec, &d, "velocity_time_constant");
        raw.load_pin_filter = field_number(dec, &d, "load_pin_filter");
    }
}

/// `tension_loop` and `forward_kinematics`.
fn loop_sections(dec: &mut Decoder, top: &Section, raw: &mut RawDescription) {
    if let Some(t) = top
        .get("tension_loop")
        .and_then(|n| dec.section(n, "tension_loop", TENSION_LOOP))
    {
        raw.kp = field_number(dec, &t, "kp");
        raw.ki = field_number(dec, &t, "ki");
        raw.integral_limit = field_number(dec, &t, "integral_limit");
    }
    if let Some(f) = top
        .get("forward_kinematics")
        .and_then(|n| dec.section(n, "forward_kinematics", FORWARD_KINEMATICS))
    {
        raw.fk_max_iterations = field_count(dec, &f, "max_iterations");
        raw.fk_tolerance = field_number(dec, &f, "tolerance");
        raw.fk_residual_limit = field_number(dec, &f, "residual_limit");
    }
}

/// `plant` (the simulator's; `plant.realistic` and `plant.model_error` in [`crate::plant_section`]).
fn plant_section(dec: &mut Decoder, top: &Section, raw: &mut RawDescription) {
    if let Some(p) = top
        .get("plant")
        .and_then(|n| dec.section(n, "plant", PLANT))
    {
        raw.plant_cable_stiffness = field_number(dec, &p, "cable_stiffness");
        raw.plant_cable_damping = field_number(dec, &p, "cable_damping");
        raw.plant_integration_step = field_number(dec, &p, "integration_step");
        raw.plant_winch_time_constant = field_number(dec, &p, "winch_time_constant");
        raw.plant_max_motor_acceleration = field_number(dec, &p, "max_motor_acceleration");
        raw.plant_encoder_counts = field_number(dec, &p, "encoder_counts_per_revolution");
        raw.plant_load_pin_noise = field_number(dec, &p, "load_pin_noise");
        raw.plant_seed = field_count(dec, &p, "seed");
        raw.plant_realistic = p
            .get("realistic")
            .and_then(|n| crate::plant_section::decode_realistic(dec, n));
        raw.plant_model_error = p
            .get("model_error")
            .and_then(|n| crate::plant_section::decode_model_error(dec, n));
    }
}

/// `generator`.
fn generator_section(dec: &mut Decoder, top: &Section, raw: &mut RawDescription) {
    if let Some(g) = top
        .get("generator")
        .and_then(|n| dec.section(n, "generator", GENERATOR))
    {
        raw.kernels = g.get("kernels").and_then(|n| {
            dec.choice(
                n,
                "generator.kernels",
                &[
                    ("auto", KernelForm::Auto),
                    ("unrolled", KernelForm::Unrolled),
                    ("loops", KernelForm::Loops),
                ],
            )
        });
    }
}

/// `izz`, `[ixx, iyy, izz]` or `[[..], [..], [..]]`.
fn inertia(dec: &mut Decoder, node: &Node) -> Option<Spanned<RawInertia>> {
    let path = "platform.inertia";
    let value = match &node.kind {
        NodeKind::Scalar { .. } => RawInertia::Scalar(dec.number(node, path)?.value),
        NodeKind::Sequence(rows)
            if rows.iter().any(|r| matches!(r.kind, NodeKind::Sequence(_))) =>
        {
            if rows.len() != 3 {
                dec.wrong(node.mark, path, format!("has {} rows", rows.len()));
                return None;
            }
            let mut full = [[0.0; 3]; 3];
            let mut ok = true;
            for (i, row) in rows.iter().enumerate() {
                let row_path = format!("{path}[{i}]");
                match dec.numbers(row, &row_path) {
                    Some(r) if r.value.len() == 3 => full[i].copy_from_slice(&r.value),
                    Some(r) => {
                        dec.element_wrong(
                            row.mark,
                            &row_path,
                            path,
                            format!("has {} values", r.value.len()),
                        );
                        ok = false;
                    }
                    None => ok = false,
                }
            }
            if !ok {
                return None;
            }
            RawInertia::Full(full)
        }
        _ => {
            let d = dec.numbers(node, path)?;
            if d.value.len() != 3 {
                dec.wrong(node.mark, path, format!("has {} values", d.value.len()));
                return None;
            }
            RawInertia::Diagonal([d.value[0], d.value[1], d.value[2]])
        }
    };
    Some(Spanned {
        value,
        mark: node.mark,
    })
}
