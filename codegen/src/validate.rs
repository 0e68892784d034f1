//! Validation: the rules a description must satisfy, and the [`Robot`] it becomes.
//!
//! Rules run in two stages. The first checks each value on its own and
//! against its neighbours (signs, sizes, dimensions, coincident points). If
//! it finds nothing, the robot is built and the second stage checks what only
//! the model can tell: every cable has a length at home, W has full rank n
//! there, some tensions inside the limits hold the platform against gravity,
//! and the QP Hessian is positive definite. Every problem of a stage is
//! reported, each at the value it concerns.

use crate::derive::Derived;
use crate::description::{defaults, help, RawDescription, RawInertia};
use crate::diagnostics::Reporter;
use crate::limits;
use crate::schema::Spanned;
use crate::yaml::Mark;
use cdpr_reference::discrete::discrete_model;
use cdpr_reference::distribution::holding_margin;
use cdpr_reference::kinematics::{cable_lengths, wrench_matrix};
use cdpr_reference::prediction::{condensed_prediction, hold_reference, mpc_qp};
use cdpr_reference::qp::cholesky::cholesky;
use cdpr_reference::robot::*;
use cdpr_reference::tuning::{self, Knobs};

/// The most control periods a drive timing (delay, lags) may span: the MPC
/// predicts its state over at most this many (`delay_compensation`).
const MAX_TIMING_PERIODS: f64 = cdpr_reference::delay_compensation::MAX_PREDICTION_PERIODS as f64;
use nalgebra::{DVector, Matrix3, Vector3};

/// Most cables a description may have.
pub const MAX_CABLES: usize = 32;
/// Longest prediction horizon.
pub const MAX_PREDICTION_HORIZON: usize = 100;
/// Most QP variables m·h_c.
pub const MAX_QP_SIZE: usize = 128;
/// Largest |pitch| at home, rad (80°): the Euler-angle rate map is singular at 90°.
pub const MAX_HOME_PITCH: f64 = 1.396_263_401_595_463_6;
/// Most plant integration steps per control period (`mpc.dt / plant.integration_step`),
/// so that a simulated period costs at most this many RK4 steps.
pub const MAX_SUBSTEPS_PER_PERIOD: f64 = 1e4;
/// Points closer than this are coincident, m.
pub const MIN_POINT_DISTANCE: f64 = 1e-6;
/// W is rank deficient when σ_min / σ_max is below this.
pub const MIN_RELATIVE_SINGULAR_VALUE: f64 = 1e-9;

/// Rust's keywords (strict, reserved, and those of later editions) and `_`:
/// a robot's name becomes a module name (`pub mod NAME;`), which none of
/// these can be.
pub const RUST_KEYWORDS: &[&str] = &[
    "_", "abstract", "as", "async", "await", "become", "box", "break", "const", "continue",
    "crate", "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "try", "type",
    "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

fn fmt_num(v: f64) -> String {
    limits::number_text(v)
}

struct Rules<'r> {
    report: &'r mut Reporter,
}

impl Rules<'_> {
    fn wrong(&mut self, mark: Mark, path: &str, what: impl AsRef<str>) {
        self.report.error(
            mark,
            format!("`{path}` {}", what.as_ref()),
            format!("expected {}", help(path)),
        );
    }

    fn positive(&mut self, v: &Option<Spanned<f64>>, path: &str) {
        if let Some(s) = v {
            if s.value <= 0.0 {
                self.wrong(s.mark, path, format!("is {}", fmt_num(s.value)));
            } else {
                self.in_limits(s, path);
            }
        }
    }

    /// Whether `v` is absent or passed (so that a rule built on it runs
    /// only on a value already accepted: one message per wrong value).
    fn non_negative(&mut self, v: &Option<Spanned<f64>>, path: &str) -> bool {
        match v {
            Some(s) if s.value < 0.0 => {
                self.wrong(s.mark, path, format!("is {}", fmt_num(s.value)));
                false
            }
            Some(s) => self.in_limits(s, path),
            None => true,
        }
    }

    /// The value inside the range [`limits::of`] gives its field (whether it is).
    fn in_limits(&mut self, s: &Spanned<f64>, path: &str) -> bool {
        match limits::of(path).and_then(|l| limits::violation(s.value, l)) {
            Some(why) => {
                self.wrong(s.mark, path, why);
                false
            }
            None => true,
        }
    }

    /// Every element of a list inside its field's range (the first one outside is reported).
    fn all_in_limits(&mut self, v: &Option<Spanned<Vec<f64>>>, path: &str) {
        let (Some(s), Some(limit)) = (v, limits::of(path)) else {
            return;
        };
        // A negative value where the least is 0 is the sign rule's to report.
        let signed = |x: f64| !(limit.min == 0.0 && x < 0.0);
        if let Some((i, why)) = s
            .value
            .iter()
            .enumerate()
            .filter(|(_, &x)| signed(x))
            .find_map(|(i, &x)| limits::violation(x, limit).map(|w| (i, w)))
        {
            self.report.error(
                s.mark,
                format!("`{path}[{i}]` {why}"),
                format!("expected {}", help(path)),
            );
        }
    }

    /// A duration in whole control periods (the drive loop counts them in a u32).
    fn periods(&mut self, v: &Option<Spanned<f64>>, dt: &Option<Spanned<f64>>, path: &str) {
        if let (Some(t), Some(dt)) = (v, dt) {
            let periods = t.value / dt.value;
            if dt.value > 0.0 && periods > limits::MAX_COUNT as f64 {
                self.wrong(
                    t.mark,
                    path,
                    format!(
                        "is {} s, {periods:.3e} control periods of `mpc.dt`, more than the {} the drive loop counts",
                        fmt_num(t.value),
                        limits::MAX_COUNT
                    ),
                );
            }
        }
    }

    fn count_in(&mut self, v: &Option<Spanned<usize>>, path: &str, lo: usize, hi: usize) {
        if let Some(s) = v {
            if s.value < lo || s.value > hi {
                self.wrong(s.mark, path, format!("is {}", s.value));
            }
        }
    }

    fn length(
        &mut self,
        v: &Option<Spanned<Vec<f64>>>,
        path: &str,
        len: usize,
        motion: Motion,
    ) -> bool {
        match v {
            Some(s) if s.value.len() != len => {
                self.wrong(
                    s.mark,
                    path,
                    format!(
                        "has {} value{}, a {} robot needs {len}",
                        s.value.len(),
                        if s.value.len() == 1 { "" } else { "s" },
                        motion.name()
                    ),
                );
                false
            }
            Some(_) => true,
            None => false,
        }
    }
}

fn point(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0))
}

fn inertia_matrix(raw: &RawInertia) -> Matrix3<f64> {
    match raw {
        RawInertia::Scalar(izz) => Matrix3::from_diagonal(&Vector3::new(*izz, *izz, *izz)),
        RawInertia::Diagonal(d) => Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])),
        RawInertia::Full(rows) => Matrix3::from_fn(|i, j| rows[i][j]),
    }
}

/// First-stage rules, then the robot if they all pass.
pub fn build(
    raw: &RawDescription,
    report: &mut Reporter,
    knobs: &Knobs,
) -> Option<(Robot, Vec<Derived>)> {
    let before = report.count();
    let mut r = Rules { report };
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
    r.positive(&raw.dt, "mpc.dt");
    // Rules that compare with Δt use the derived one when none is given.
    let dt = raw.dt.clone().or(Some(Spanned {
        value: tuning::DEFAULT_DT,
        mark: raw.root,
    }));
    r.periods(&raw.fault_hold_time, &dt, "drives.fault_hold_time");
    r.periods(&raw.stuck_tension_time, &dt, "drives.stuck_tension_time");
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
    r.count_in(&raw.qp_max_iterations, "mpc.qp_max_iterations", 1, 10_000);
    r.non_negative(&raw.tension_weight, "mpc.weights.tension");
    r.non_negative(&raw.tension_rate_weight, "mpc.weights.tension_rate");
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
        if let (true, Some(t), Some(dt)) = (accepted, v, &dt) {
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
    r.positive(&raw.plant_integration_step, "plant.integration_step");
    if let (Some(h), Some(dt)) = (&raw.plant_integration_step, &dt) {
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
    let inertia = raw.inertia.as_ref().and_then(|s| check_inertia(&mut r, s));

    // Everything below depends on the motion.
    let motion = raw.motion.as_ref().map(|m| m.value);
    let mut cable_count = None;
    if let Some(motion) = motion {
        let n = motion.dof();
        let dim = motion.point_dim();
        r.length(&raw.gravity, "gravity", dim, motion);
        if raw.center_of_mass.is_some() {
            r.length(&raw.center_of_mass, "platform.center_of_mass", dim, motion);
        }
        if r.length(&raw.home, "home", n, motion) && motion == Motion::Spatial {
            let home = raw.home.as_ref().map(|h| h.value[4]).unwrap_or(0.0);
            if home.abs() > MAX_HOME_PITCH {
                let mark = raw.home.as_ref().map(|h| h.mark).unwrap_or_default();
                r.report.error(
                    mark,
                    format!(
                        "`home` has pitch {} rad, at or near the Euler-angle singularity (±90°)",
                        fmt_num(home)
                    ),
                    "expected |pitch| <= 1.396 rad (80°) at home",
                );
            }
        }
        r.length(&raw.state_weights, "mpc.weights.state", 2 * n, motion);
        if let Some(cables) = &raw.cables {
            let m = cables.value.len();
            if m < n + 1 {
                r.report.error(
                    cables.mark,
                    format!("`cables` has {m} cables, a {} robot needs at least n + 1 = {}", motion.name(), n + 1),
                    "expected redundant actuation: more cables than degrees of freedom, so that every cable can stay taut",
                );
            } else if m > MAX_CABLES {
                r.report.error(
                    cables.mark,
                    format!("`cables` has {m} cables"),
                    format!("expected at most {MAX_CABLES} cables"),
                );
            } else {
                cable_count = Some(m);
            }
            if let Some(direction) = &raw.direction {
                let path = "drives.direction";
                if direction.value.len() != m {
                    r.wrong(
                        direction.mark,
                        path,
                        format!("has {} values for {m} cables", direction.value.len()),
                    );
                }
                for (i, &v) in direction.value.iter().enumerate() {
                    if v != 1.0 && v != -1.0 {
                        r.wrong(direction.mark, path, format!("has {} at [{i}]", fmt_num(v)));
                    }
                }
            }
            for (i, c) in cables.value.iter().enumerate() {
                r.length(&c.frame, &format!("cables[{i}].frame"), dim, motion);
                r.length(&c.platform, &format!("cables[{i}].platform"), dim, motion);
            }
            coincident(
                &mut r,
                cables.value.iter().map(|c| &c.frame),
                "frame",
                "drawing points",
                dim,
            );
            coincident(
                &mut r,
                cables.value.iter().map(|c| &c.platform),
                "platform",
                "attachment points",
                dim,
            );
        }
        if let Some(RawInertia::Scalar(_)) = raw.inertia.as_ref().map(|s| &s.value) {
            if motion == Motion::Spatial {
                let mark = raw.inertia.as_ref().map(|s| s.mark).unwrap_or_default();
                r.wrong(
                    mark,
                    "platform.inertia",
                    "is a single number, a spatial robot needs three axes",
                );
            }
        }
    }
    if let (Some(m), Some(hc)) = (cable_count, &raw.control_horizon) {
        let size = m.saturating_mul(hc.value);
        if size > MAX_QP_SIZE {
            r.report.error(
                hc.mark,
                format!("`mpc.control_horizon` ({}) with {m} cables makes a QP of m·h_c = {size} variables", hc.value),
                format!(
                    "expected m·h_c <= {MAX_QP_SIZE}: the dense Hessian and the unrolled solver grow with (m·h_c)², \
                     beyond that neither the control period nor the compile time stays reasonable"
                ),
            );
        }
    }
    if report.count() > before {
        return None;
    }
    assemble(raw, inertia?, knobs)
}

fn check_inertia(r: &mut Rules, s: &Spanned<RawInertia>) -> Option<Matrix3<f64>> {
    let m = inertia_matrix(&s.value);
    let path = "platform.inertia";
    for i in 0..3 {
        for j in (i + 1)..3 {
            if (m[(i, j)] - m[(j, i)]).abs() > 1e-12 * m.amax().max(1.0) {
                r.wrong(
                    s.mark,
                    path,
                    format!(
                        "is not symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}",
                        fmt_num(m[(i, j)]),
                        fmt_num(m[(j, i)])
                    ),
                );
                return None;
            }
        }
    }
    let eigenvalues = m.symmetric_eigenvalues();
    let smallest = eigenvalues.min();
    if !(smallest > 0.0) {
        r.wrong(
            s.mark,
            path,
            format!("is not positive definite: smallest eigenvalue {smallest:.6e}"),
        );
        return None;
    }
    if let Some(limit) = limits::of(path) {
        for principal in [smallest, eigenvalues.max()] {
            if let Some(why) = limits::violation(principal, limit) {
                r.wrong(s.mark, path, format!("has a principal moment that {why}"));
                return None;
            }
        }
    }
    Some(m)
}

fn coincident<'a>(
    r: &mut Rules,
    points: impl Iterator<Item = &'a Option<Spanned<Vec<f64>>>>,
    field: &str,
    what: &str,
    dim: usize,
) {
    let pts: Vec<(usize, &Spanned<Vec<f64>>)> = points
        .enumerate()
        .filter_map(|(i, p)| p.as_ref().filter(|p| p.value.len() == dim).map(|p| (i, p)))
        .collect();
    for (k, (i, p)) in pts.iter().enumerate() {
        if let Some((j, _)) = pts[..k]
            .iter()
            .find(|(_, q)| (point(&p.value) - point(&q.value)).norm() < MIN_POINT_DISTANCE)
        {
            r.report.error(
                p.mark,
                format!("`cables[{i}].{field}` coincides with `cables[{j}].{field}`"),
                format!("expected distinct {what} (at least {MIN_POINT_DISTANCE:e} m apart)"),
            );
        }
    }
}

fn or<T: Copy>(v: &Option<Spanned<T>>, default: T) -> T {
    v.as_ref().map(|s| s.value).unwrap_or(default)
}

/// h_p and h_c as given, or derived: the defaults, with h_c at most h_p
/// and h_p at least h_c when only one is given.
fn horizons(raw: &RawDescription) -> (usize, usize) {
    let given = |v: &Option<Spanned<usize>>| v.as_ref().map(|s| s.value);
    match (given(&raw.prediction_horizon), given(&raw.control_horizon)) {
        (Some(hp), Some(hc)) => (hp, hc),
        (Some(hp), None) => (hp, tuning::DEFAULT_CONTROL_HORIZON.min(hp)),
        (None, Some(hc)) => (tuning::DEFAULT_PREDICTION_HORIZON.max(hc), hc),
        (None, None) => (
            tuning::DEFAULT_PREDICTION_HORIZON,
            tuning::DEFAULT_CONTROL_HORIZON,
        ),
    }
}

/// The robot, once the first stage found nothing (every required value is
/// present), with the values it leaves out derived ([`crate::derive`]).
pub fn assemble(
    raw: &RawDescription,
    inertia: Matrix3<f64>,
    knobs: &Knobs,
) -> Option<(Robot, Vec<Derived>)> {
    let mut robot = assemble_given(raw, inertia)?;
    let derived = crate::derive::fill(raw, &mut robot, knobs);
    Some((robot, derived))
}

/// The robot with the given values, Δt and the horizons; the derived ones
/// are placeholders that [`crate::derive::fill`] replaces.
fn assemble_given(raw: &RawDescription, inertia: Matrix3<f64>) -> Option<Robot> {
    let motion = raw.motion.as_ref()?.value;
    let cables: Vec<Cable> = raw
        .cables
        .as_ref()?
        .value
        .iter()
        .map(|c| {
            Some(Cable {
                frame: point(&c.frame.as_ref()?.value),
                platform: point(&c.platform.as_ref()?.value),
            })
        })
        .collect::<Option<_>>()?;
    let (prediction_horizon, control_horizon) = horizons(raw);
    let qp_size = cables.len() * control_horizon;
    let cable_count = cables.len();
    Some(Robot {
        name: raw.name.as_ref()?.value.clone(),
        motion,
        gravity: point(&raw.gravity.as_ref()?.value),
        mass: raw.mass.as_ref()?.value,
        center_of_mass: raw
            .center_of_mass
            .as_ref()
            .map(|c| point(&c.value))
            .unwrap_or_else(Vector3::zeros),
        inertia,
        cables,
        tension_min: raw.tension_min.as_ref()?.value,
        tension_max: raw.tension_max.as_ref()?.value,
        home: DVector::from_vec(raw.home.as_ref()?.value.clone()),
        mpc: MpcParams {
            dt: or(&raw.dt, tuning::DEFAULT_DT),
            prediction_horizon,
            control_horizon,
            state_weights: raw
                .state_weights
                .as_ref()
                .map_or_else(Vec::new, |w| w.value.clone()),
            tension_weight: or(&raw.tension_weight, 0.0),
            tension_rate_weight: or(&raw.tension_rate_weight, 0.0),
            qp_max_iterations: or(&raw.qp_max_iterations, defaults::qp_max_iterations(qp_size)),
            disturbance_gain: or(&raw.disturbance_gain, 0.0),
            previous_tension: or(&raw.previous_tension, PreviousTension::Commanded),
        },
        drives: DriveParams {
            drum_radius: or(&raw.drum_radius, defaults::DRUM_RADIUS),
            gear_ratio: or(&raw.gear_ratio, defaults::GEAR_RATIO),
            max_motor_velocity: or(&raw.max_motor_velocity, defaults::MAX_MOTOR_VELOCITY),
            counts_per_revolution: raw.counts_per_revolution.as_ref().map(|c| c.value),
            direction: raw
                .direction
                .as_ref()
                .map_or_else(|| vec![1.0; cable_count], |d| d.value.clone()),
            tension_sensor_range: match raw.tension_sensor_range.as_ref().map(|r| &r.value[..]) {
                Some(&[lo, hi]) => [lo, hi],
                _ => defaults::tension_sensor_range(raw.tension_max.as_ref()?.value),
            },
            fault_hold_time: or(&raw.fault_hold_time, defaults::FAULT_HOLD_TIME),
            cable_stiffness: raw.cable_stiffness.as_ref().map(|c| c.value),
            cable_damping: raw.cable_damping.as_ref().map(|c| c.value),
            stuck_tension_time: or(&raw.stuck_tension_time, defaults::STUCK_TENSION_TIME),
            timing: DriveTiming {
                actuation_delay: or(&raw.actuation_delay, 0.0),
                velocity_time_constant: or(&raw.velocity_time_constant, 0.0),
                load_pin_filter: or(&raw.load_pin_filter, 0.0),
            },
        },
        tension_loop: TensionLoopParams {
            kp: or(&raw.kp, 0.0),
            ki: or(&raw.ki, 0.0),
            integral_limit: or(&raw.integral_limit, 0.0),
        },
        kernels: or(&raw.kernels, KernelForm::Auto),
        forward_kinematics: ForwardKinematicsParams {
            max_iterations: or(&raw.fk_max_iterations, defaults::FK_MAX_ITERATIONS),
            tolerance: or(&raw.fk_tolerance, defaults::FK_TOLERANCE),
            residual_limit: or(&raw.fk_residual_limit, defaults::FK_RESIDUAL_LIMIT),
        },
    })
}

/// Second-stage rules: what only the model can tell. Returns the tension margin at home (N).
pub fn check_model(robot: &Robot, raw: &RawDescription, report: &mut Reporter) -> Option<f64> {
    let home_mark = raw.home.as_ref().map(|h| h.mark).unwrap_or(raw.root);
    let lengths = cable_lengths(robot, &robot.home);
    let mut ok = true;
    let cable_marks: Vec<Mark> = raw
        .cables
        .as_ref()
        .map(|c| c.value.iter().map(|c| c.mark).collect())
        .unwrap_or_default();
    for (i, &l) in lengths.iter().enumerate() {
        if !(l > MIN_POINT_DISTANCE) {
            report.error(
                cable_marks.get(i).copied().unwrap_or(home_mark),
                format!("`cables[{i}]` has zero length at `home`: its attachment point lies on its drawing point"),
                "expected every cable to have a length at home",
            );
            ok = false;
        }
    }
    if !ok {
        return None;
    }
    let w = wrench_matrix(robot, &robot.home);
    let sv = w.singular_values();
    let (smax, smin) = (sv.max(), sv.min());
    let rank = sv
        .iter()
        .filter(|&&s| s > MIN_RELATIVE_SINGULAR_VALUE * smax)
        .count();
    if rank < robot.dof() {
        report.error(
            home_mark,
            format!(
                "the wrench matrix W has rank {rank} < n = {} at `home` (smallest singular value {smin:.3e})",
                robot.dof()
            ),
            "expected cables whose forces and moments span every direction of motion at home",
        );
        return None;
    }
    let margin = holding_margin(robot, &robot.home);
    match margin {
        Some(m) if m >= 0.0 => {}
        Some(m) => report.error(
            home_mark,
            format!(
                "`home` is not wrench-feasible: holding the platform against gravity needs tensions at least {:.3} N outside [{}, {}] N",
                -m,
                fmt_num(robot.tension_min),
                fmt_num(robot.tension_max)
            ),
            "expected a home pose that tensions inside the limits can hold",
        ),
        None => report.error(
            home_mark,
            "`home` is not wrench-feasible: no tensions balance gravity there",
            "expected a home pose that tensions inside the limits can hold",
        ),
    }
    let n = robot.dof();
    let mut state = DVector::zeros(2 * n);
    state.rows_mut(0, n).copy_from(&robot.home);
    if let Ok(model) = discrete_model(robot, &state) {
        let pred = condensed_prediction(
            &model,
            robot.mpc.prediction_horizon,
            robot.mpc.control_horizon,
        );
        let z = DVector::from_element(robot.cable_count(), robot.tension_min);
        let qp = mpc_qp(
            robot,
            &pred,
            &state,
            &hold_reference(robot, &robot.home),
            &z,
        );
        if let Err(e) = cholesky(&qp.hessian) {
            let mark = raw.weights.unwrap_or(raw.root);
            report.error(
                mark,
                format!(
                    "the QP Hessian H_c is not positive definite at home (Cholesky pivot {} of {} is {:.3e})",
                    e.pivot,
                    robot.qp_size(),
                    e.value
                ),
                "expected `mpc.weights.tension` > 0 or `mpc.weights.tension_rate` > 0",
            );
        }
    }
    margin.filter(|m| *m >= 0.0)
}

pub use crate::plant_section::PlantSection;

/// The `plant:` section of a validated description.
pub fn plant_section(raw: &RawDescription) -> PlantSection {
    let v = |n: &Option<Spanned<f64>>| n.as_ref().map(|s| s.value);
    PlantSection {
        cable_stiffness: v(&raw.plant_cable_stiffness),
        cable_damping: v(&raw.plant_cable_damping),
        integration_step: v(&raw.plant_integration_step),
        winch_time_constant: v(&raw.plant_winch_time_constant),
        max_motor_acceleration: v(&raw.plant_max_motor_acceleration),
        encoder_counts_per_revolution: v(&raw.plant_encoder_counts),
        load_pin_noise: v(&raw.plant_load_pin_noise),
        seed: raw.plant_seed.as_ref().map(|s| s.value as u64),
        realistic: raw.plant_realistic.clone(),
        model_error: raw.plant_model_error.clone(),
    }
}
