//! The closed-loop fault campaign: the robot's pick-and-place (or payload)
//! run with one thing wrong each time, the plant or the sensors, never the
//! controller's description. Each case says what it changes; the summary
//! says whether the platform stayed under control.
//!
//! *Under control* means: no commanded tension outside the limits, every
//! plant cable kept taut (above 1 N, so never slack), the orientation error
//! below 10° and the translation error below 0.5 m. A run in which the drive
//! glue detects a failed sensor and stops the motors is judged up to the
//! stop, and after it by the platform staying where it stopped (within 1 cm
//! and 0.5°, cables taut): stopping with the winches holding is the safe
//! reaction, the reference then runs on without it.

use crate::closed_loop::{FailureKind, Sample, SensorFailure};
use crate::plant::PlantParams;
use crate::scenarios::{scenario, summarize, Summary, PAYLOAD_PICKUP_TIME};
use crate::trajectory::{PayloadEvent, Segment, Trajectory};
use cdpr_reference::robot::{Motion, Robot};

/// One case of the campaign.
#[derive(Clone, Debug)]
pub struct FaultCase {
    /// Name, as `cdpr faults --only` takes it.
    pub name: &'static str,
    /// What is wrong.
    pub description: &'static str,
    /// The plant's robot (the controller keeps its own description).
    pub plant_robot: Robot,
    /// The plant's parameters.
    pub plant_params: PlantParams,
    /// The reference.
    pub trajectory: Trajectory,
    /// Load pins failing.
    pub failures: Vec<SensorFailure>,
}

/// The names of the cases, in order.
pub const FAULT_CASES: &[&str] = &[
    "nominal",
    "noise-x10",
    "load-pin-fails",
    "load-pin-sticks",
    "mass+30%",
    "mass-30%",
    "anchors-1cm",
    "stiffness+50%",
    "stiffness-50%",
    "payload-on-off",
    "leaves-workspace",
];

/// The case `name` for `robot` and the plant's nominal parameters `params`.
pub fn fault_case(robot: &Robot, params: &PlantParams, name: &str) -> Option<FaultCase> {
    let pick = scenario(robot, "pick-and-place")?.trajectory;
    let mut case = FaultCase {
        name: FAULT_CASES.iter().copied().find(|&n| n == name)?,
        description: "",
        plant_robot: robot.clone(),
        plant_params: params.clone(),
        trajectory: pick,
        failures: vec![],
    };
    let stiffness = params.cable_stiffness;
    match name {
        "nominal" => case.description = "pick-and-place, nothing wrong",
        "noise-x10" => {
            case.description = "load-pin noise x10, encoders 10x coarser";
            case.plant_params.load_pin_noise *= 10.0;
            case.plant_params.encoder_counts_per_revolution /= 10.0;
        }
        "load-pin-fails" => {
            case.description = "cable 1's load pin reads NaN from 8 s (mid-motion)";
            case.failures.push(SensorFailure {
                at: 8.0,
                cable: 0,
                kind: FailureKind::NonFinite,
            });
        }
        "load-pin-sticks" => {
            case.description = "cable 1's load pin freezes at its reading from 8 s";
            case.failures.push(SensorFailure {
                at: 8.0,
                cable: 0,
                kind: FailureKind::Stuck,
            });
        }
        "mass+30%" | "mass-30%" => {
            let k = if name == "mass+30%" { 1.3 } else { 0.7 };
            case.description = if k > 1.0 {
                "the platform 30 % heavier than described (mass and inertia)"
            } else {
                "the platform 30 % lighter than described (mass and inertia)"
            };
            case.plant_robot.mass *= k;
            case.plant_robot.inertia *= k;
        }
        "anchors-1cm" => {
            case.description = "every drawing point 1 cm off in each axis (alternating signs)";
            shift_anchors(&mut case.plant_robot, 0.01);
        }
        "stiffness+50%" | "stiffness-50%" => {
            let k = if name == "stiffness+50%" { 1.5 } else { 0.5 };
            case.description = if k > 1.0 {
                "cables 50 % stiffer than described"
            } else {
                "cables 50 % softer than described"
            };
            case.plant_params.cable_stiffness = stiffness * k;
        }
        "payload-on-off" => {
            case.description = "the payload run: 50 % of the mass lifted at 6 s, set down at 14 s";
            let mut t = scenario(robot, "payload")?.trajectory;
            t.payload.push(PayloadEvent {
                at: 14.0,
                mass: -0.5 * robot.mass,
                ramp: PAYLOAD_PICKUP_TIME,
            });
            case.trajectory = t;
        }
        "leaves-workspace" => {
            case.description = "out to 3/4 of the frame's half-width along x each way (beyond the wrench-feasible region) and back";
            case.trajectory = out_and_back(robot);
        }
        _ => return None,
    }
    Some(case)
}

/// Every drawing point of `robot` moved by `by` m in each axis of its
/// motion, the signs alternating over cables and axes.
fn shift_anchors(robot: &mut Robot, by: f64) {
    let dim = if robot.motion == Motion::Planar { 2 } else { 3 };
    for (i, cable) in robot.cables.iter_mut().enumerate() {
        for a in 0..dim {
            cable.frame[a] += if (i + a) % 2 == 0 { by } else { -by };
        }
    }
}

/// From home out along x to 3/4 of the distance to the nearest drawing
/// point, to the same distance on the other side, and home.
fn out_and_back(robot: &Robot) -> Trajectory {
    let reach = 0.75
        * robot
            .cables
            .iter()
            .map(|c| (c.frame[0] - robot.home[0]).abs())
            .fold(f64::INFINITY, f64::min);
    let mut far = robot.home.clone();
    far[0] += reach;
    let mut far_side = robot.home.clone();
    far_side[0] -= reach;
    Trajectory {
        start: robot.home.clone(),
        segments: vec![
            Segment {
                to: far,
                duration: 6.0,
                dwell: 1.0,
            },
            Segment {
                to: far_side,
                duration: 8.0,
                dwell: 1.0,
            },
            Segment {
                to: robot.home.clone(),
                duration: 5.0,
                dwell: 2.0,
            },
        ],
        payload: vec![],
    }
}

/// Whether a run stayed under control (see the module docs): `s` summarises
/// the run up to the stop if the drive glue stopped it, `drift` is how far
/// the platform moved after the stop (translation m, rotation degrees).
pub fn under_control(s: &Summary, drift: Option<(f64, f64)>) -> bool {
    s.tension_limit_violations == 0
        && s.diverged_at_s.is_none()
        && s.plant_tension_min_n > 1.0
        && s.max_orientation_error_deg < 10.0
        && s.max_translation_error_m < 0.5
        && drift.is_none_or(|(t, r)| t < 0.01 && r < 0.5)
}

/// How far the platform moved after the drive glue stopped it at sample
/// `stop`: the largest translation (m) and rotation (degrees) from its pose then.
pub fn drift_after(samples: &[Sample], stop: usize, translation_axes: usize) -> (f64, f64) {
    let Some(at_stop) = samples.get(stop).map(|s| s.actual.clone()) else {
        return (0.0, 0.0);
    };
    samples[stop..].iter().fold((0.0f64, 0.0f64), |(t, r), s| {
        let d = &s.actual - &at_stop;
        let n = d.len();
        (
            t.max(d.rows(0, translation_axes).norm()),
            r.max(
                d.rows(translation_axes, n - translation_axes)
                    .amax()
                    .to_degrees(),
            ),
        )
    })
}

/// The time of the first failure, if any (for reports).
pub fn first_failure(case: &FaultCase) -> Option<f64> {
    case.failures.iter().map(|f| f.at).reduce(f64::min)
}

/// What a fault case's run came to: its summary (up to the stop, with the
/// tensions, violations and faults after it folded in), when it stopped,
/// and how far the platform moved after the stop.
#[derive(Clone, Debug)]
pub struct CaseOutcome {
    pub summary: Summary,
    /// s, when the drive glue (or a hold longer than its hold time) stopped the run.
    pub stopped_at: Option<f64>,
    /// After the stop: the largest translation (m) and rotation (degrees).
    pub drift: Option<(f64, f64)>,
}

impl CaseOutcome {
    /// Whether the run stayed under control ([`under_control`]).
    pub fn under_control(&self) -> bool {
        under_control(&self.summary, self.drift)
    }
}

/// The outcome of `samples`, a run of `robot`'s controller on `plant`.
///
/// The run counts as stopped where the drive glue stopped it or, for the
/// bare controller, where it started to hold to the end for longer than
/// the glue's hold time (`drives.fault_hold_time`).
pub fn case_outcome(robot: &Robot, samples: &[Sample], plant: &crate::Plant) -> CaseOutcome {
    let hold_steps = (robot.drives.fault_hold_time / robot.mpc.dt).ceil() as usize;
    let held_from = samples
        .iter()
        .rposition(|s| !s.step.status.is_fault())
        .map_or(0, |k| k + 1);
    let stop = samples
        .iter()
        .position(|s| s.step.stopped)
        .or((samples.len() - held_from > hold_steps).then_some(held_from));
    let translation_axes = if robot.motion == Motion::Planar { 2 } else { 3 };
    let (mut summary, drift) = match stop {
        Some(k) => {
            let mut s = summarize(&samples[..k], robot);
            let after = summarize(&samples[k..], robot);
            s.plant_tension_min_n = s.plant_tension_min_n.min(after.plant_tension_min_n);
            s.plant_tension_max_n = s.plant_tension_max_n.max(after.plant_tension_max_n);
            s.tension_limit_violations += after.tension_limit_violations;
            s.fault_steps += after.fault_steps;
            (s, Some(drift_after(samples, k, translation_axes)))
        }
        None => (summarize(samples, robot), None),
    };
    summary.diverged_at_s = plant.diverged().map(|(t, _)| t);
    summary.divergence = plant.diverged().map(|(_, why)| why.describe());
    CaseOutcome {
        summary,
        stopped_at: stop.map(|k| samples[k].time),
        drift,
    }
}
