//! The paper's three experiments (section IV) as simulation scenarios, and
//! the metrics a run is judged by.

use crate::closed_loop::{LoopController, Sample, StepRecord};
use crate::plant::{Plant, PlantParams};
use crate::trajectory::{PayloadEvent, Segment, Trajectory};
use crate::workspace::{
    axes, frame_size, largest_fraction, reach, required_tension_max, working_margin, Axes,
};
use cdpr_reference::controller::StepStatus;
use cdpr_reference::distribution::holding_margin;
use cdpr_reference::robot::{Motion, Robot};
use cdpr_reference::tuning;
use nalgebra::DVector;

/// A named run: a trajectory, and the controller's tension limit if it differs.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name, as `--scenario` takes it.
    pub name: &'static str,
    /// What it shows, with the sizes computed for this robot.
    pub description: String,
    /// The reference (and plant-only payload events).
    pub trajectory: Trajectory,
    /// The controller's τ_max for this run (the plant is unchanged).
    pub tension_max: Option<f64>,
}

/// The names `--scenario` accepts.
pub const SCENARIOS: &[&str] = &[
    "pick-and-place",
    "pick-and-place-reduced",
    "payload",
    "payload-step",
];

/// How long a picked-up payload takes to come on: the sling stretching as
/// the platform lifts it off its support (the set-up of the paper's Fig. 7).
pub const PAYLOAD_PICKUP_TIME: f64 = 0.2;

/// Peak acceleration of a sized motion, m/s² (HRPCable's 3.6 m in 8 s).
const PEAK_ACCELERATION: f64 = 0.33;

/// How a robot's experiments are sized from its own workspace.
#[derive(Clone, Debug, PartialEq)]
pub struct Sizing {
    /// The coordinates moved along.
    pub axes: Axes,
    /// Reach from home (the shorter side) along the first and second
    /// horizontal axes, the vertical one and the rotation, with the working margin.
    pub reach: [f64; 4],
    /// The pick-and-place waypoints, relative to home, as (u, v, w, rotation).
    pub waypoints: Vec<[f64; 4]>,
    /// The fraction of the template kept so that the whole path has the margin.
    pub fraction: f64,
    /// Largest acceleration of the motions, m/s².
    pub peak_acceleration: f64,
    /// The payload run's vertical travel, m.
    pub payload_drop: f64,
}

/// A pose relative to home: (u, v, w, rotation) along `axes`.
fn offset(robot: &Robot, axes: &Axes, d: [f64; 4]) -> DVector<f64> {
    let mut p = robot.home.clone();
    for (axis, delta) in [axes.horizontal[0], axes.horizontal[1]]
        .into_iter()
        .zip([d[0], d[1]])
    {
        if let Some(k) = axis {
            p[k] += delta;
        }
    }
    p[axes.vertical] += d[2];
    p[axes.rotation] += d[3];
    p
}

/// Poses along the straight lines between `waypoints` (what a quintic path visits).
fn along(robot: &Robot, axes: &Axes, waypoints: &[[f64; 4]]) -> Vec<DVector<f64>> {
    let mut poses = vec![robot.home.clone()];
    let mut from = [0.0; 4];
    for to in waypoints {
        for i in 1..=8 {
            let t = i as f64 / 8.0;
            let mut d = [0.0; 4];
            for k in 0..4 {
                d[k] = from[k] + t * (to[k] - from[k]);
            }
            poses.push(offset(robot, axes, d));
        }
        from = *to;
    }
    poses
}

/// The shape of the paper's Fig. 4, in fractions of each axis's reach:
/// out to ±60 % horizontally (±30 % on the second axis), up and down by
/// 40 % with ±0.1 rad of rotation (at most half the rotational reach), a
/// low pose, home.
fn template(reach: [f64; 4]) -> Vec<[f64; 4]> {
    let [u, v, w, r] = reach;
    let rot = (0.5 * r).min(0.1);
    vec![
        [0.6 * u, 0.3 * v, -0.4 * w, rot],
        [0.6 * u, 0.3 * v, 0.4 * w, rot],
        [-0.6 * u, -0.3 * v, 0.4 * w, -rot],
        [-0.6 * u, -0.3 * v, -0.4 * w, -rot],
        [0.2 * u, 0.0, -0.6 * w, 0.0],
        [0.0; 4],
    ]
}

fn scaled(waypoints: &[[f64; 4]], k: f64) -> Vec<[f64; 4]> {
    waypoints.iter().map(|w| w.map(|x| k * x)).collect()
}

/// The robot's experiments, sized from its wrench-feasible workspace
/// ([`crate::workspace`]): the reaches from home with the working margin,
/// the Fig. 4 template at those reaches, shrunk until its whole path keeps
/// the margin; the accelerations within what the margin can give; the
/// payload's travel within the reach of the platform carrying it.
pub fn sizing(robot: &Robot) -> Sizing {
    let axes = axes(robot);
    let margin = working_margin(robot);
    let size = frame_size(robot);
    let both = |k: usize, limit: f64| {
        reach(robot, &robot.home, k, 1.0, margin, limit).min(reach(
            robot,
            &robot.home,
            k,
            -1.0,
            margin,
            limit,
        ))
    };
    let reach_of = [
        axes.horizontal[0].map_or(0.0, |k| both(k, size)),
        axes.horizontal[1].map_or(0.0, |k| both(k, size)),
        both(axes.vertical, size),
        both(axes.rotation, 1.0),
    ];
    let shape = template(reach_of);
    let fraction = largest_fraction(robot, margin, |k| along(robot, &axes, &scaled(&shape, k)));
    let waypoints = scaled(&shape, fraction);
    // What the margin can accelerate: every cable's tension moving by half
    // the margin, along the weakest translational direction.
    let dims = robot.motion.point_dim();
    let weakest = tuning::authorities(robot)
        .map(|a| a[..dims].iter().copied().fold(f64::INFINITY, f64::min))
        .unwrap_or(0.0);
    let by_margin = 0.5 * margin * weakest * (robot.cable_count() as f64).sqrt();
    let peak_acceleration = PEAK_ACCELERATION.min(by_margin).max(1e-3);
    // The payload: the paper's 0.3 m down where the heavier platform still
    // has half the margin over it.
    let mut heavy = robot.clone();
    heavy.mass *= 1.5;
    let payload_drop = 0.6
        * reach(&heavy, &robot.home, axes.vertical, -1.0, 0.5 * margin, 0.5).min(reach(
            robot,
            &robot.home,
            axes.vertical,
            -1.0,
            margin,
            0.5,
        ));
    Sizing {
        axes,
        reach: reach_of,
        waypoints,
        fraction,
        peak_acceleration,
        payload_drop: payload_drop.min(0.3),
    }
}

/// A quintic's duration for a move of `distance` m at peak acceleration
/// `a` (5.77 D / T²) and at most half the drives' cable speed (1.875 D / T).
fn duration(robot: &Robot, distance: f64, a: f64) -> f64 {
    let cable_speed = robot.drives.max_motor_velocity * robot.drives.length_per_motor_radian();
    let by_acceleration = (5.774 * distance / a).sqrt();
    let by_speed = 1.875 * distance / (0.5 * cable_speed);
    (by_acceleration.max(by_speed).max(2.0) * 10.0).ceil() / 10.0
}

fn pick_and_place(robot: &Robot, s: &Sizing) -> Trajectory {
    let mut from = [0.0; 4];
    let segments = s
        .waypoints
        .iter()
        .map(|to| {
            let d: f64 = (0..3)
                .map(|k| (to[k] - from[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            from = *to;
            Segment {
                to: offset(robot, &s.axes, *to),
                duration: duration(robot, d, s.peak_acceleration),
                dwell: 1.0,
            }
        })
        .collect();
    Trajectory {
        start: robot.home.clone(),
        segments,
        payload: vec![],
    }
}

/// A vertical motion: down, back up lifting 50 % of the platform's mass on
/// the way (at 6 s, coming on over `ramp` s), then down again with it.
fn payload(robot: &Robot, s: &Sizing, ramp: f64) -> Trajectory {
    let down = offset(robot, &s.axes, [0.0, 0.0, -s.payload_drop, 0.0]);
    let t = duration(robot, s.payload_drop, s.peak_acceleration).max(4.0);
    Trajectory {
        start: robot.home.clone(),
        segments: vec![
            Segment {
                to: down.clone(),
                duration: t,
                dwell: 1.0,
            },
            Segment {
                to: robot.home.clone(),
                duration: t,
                dwell: 2.0,
            },
            Segment {
                to: down,
                duration: t,
                dwell: 2.0,
            },
        ],
        payload: vec![PayloadEvent {
            at: t + 1.0 + 1.0,
            mass: 0.5 * robot.mass,
            ramp,
        }],
    }
}

/// The reduced limit of the paper's second experiment (260 N of HRPCable's
/// 400): halfway between what home needs and what the path needs, so that
/// the start is held and the path leaves the reduced region.
pub fn reduced_tension_max(robot: &Robot, s: &Sizing) -> f64 {
    let path = along(robot, &s.axes, &s.waypoints);
    let home =
        required_tension_max(robot, std::slice::from_ref(&robot.home)).unwrap_or(robot.tension_min);
    let needed = required_tension_max(robot, &path).unwrap_or(robot.tension_max);
    home + 0.5 * (needed - home)
}

/// The scenario `name` for `robot`, sized from its workspace ([`sizing`]).
pub fn scenario(robot: &Robot, name: &str) -> Option<Scenario> {
    if !SCENARIOS.contains(&name) {
        return None;
    }
    Some(scenario_sized(robot, name, &sizing(robot)))
}

/// The scenario `name` with `sizing` computed already (unknown names: the payload run).
pub fn scenario_sized(robot: &Robot, name: &str, s: &Sizing) -> Scenario {
    let path = |s: &Sizing| {
        format!(
            "{} poses across the workspace (reach {:.3} m × {:.3} m × {:.3} m from home, {:.0} % of the template kept)",
            s.waypoints.len(),
            s.reach[0],
            s.reach[1],
            s.reach[2],
            100.0 * s.fraction
        )
    };
    match name {
        "pick-and-place" => Scenario {
            name: "pick-and-place",
            description: format!("{} with nominal limits", path(s)),
            trajectory: pick_and_place(robot, s),
            tension_max: None,
        },
        "pick-and-place-reduced" => {
            let max = reduced_tension_max(robot, s);
            Scenario {
                name: "pick-and-place-reduced",
                description: format!(
                    "the same motion with the controller's maximum tension at {max:.1} N, halfway between what home and the path need"
                ),
                trajectory: pick_and_place(robot, s),
                tension_max: Some(max),
            }
        }
        "payload-step" => Scenario {
            name: "payload-step",
            description: "the payload run with the mass on at once (a harder test than the paper's)"
                .into(),
            trajectory: payload(robot, s, 0.0),
            tension_max: None,
        },
        _ => Scenario {
            name: "payload",
            description: format!(
                "{:.3} m down and up, lifting 50 % of the platform's mass (picked up over 0.2 s), unknown to the controller",
                s.payload_drop
            ),
            trajectory: payload(robot, s, PAYLOAD_PICKUP_TIME),
            tension_max: None,
        },
    }
}

/// What a run is judged by (serialised with these field names: the CLI's
/// JSON keys).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Control steps.
    pub steps: usize,
    /// Largest ‖p − p_d‖, m.
    pub max_translation_error_m: f64,
    /// RMS of ‖p − p_d‖, m.
    pub rms_translation_error_m: f64,
    /// Largest ‖p̂ − p_d‖ with p̂ the controller's own estimate (forward
    /// kinematics of the encoders and load pins): what a robot without an
    /// external measurement, as the paper's, reports as its error, m.
    pub max_estimated_translation_error_m: f64,
    /// Largest |angle − angle_d| over the axes, degrees.
    pub max_orientation_error_deg: f64,
    /// RMS of the largest angle error per step, degrees.
    pub rms_orientation_error_deg: f64,
    /// Smallest commanded τ_d, N.
    pub commanded_tension_min_n: f64,
    /// Largest commanded τ_d, N.
    pub commanded_tension_max_n: f64,
    /// Steps with a τ_d outside the controller's limits by more than 1e-6 N.
    pub tension_limit_violations: usize,
    /// Smallest tension in the plant, N.
    pub plant_tension_min_n: f64,
    /// Largest tension in the plant, N.
    pub plant_tension_max_n: f64,
    /// Largest QP iteration count.
    pub qp_iterations_max: usize,
    /// Steps at the QP's iteration cap.
    pub qp_not_converged: usize,
    /// Steps with a fault status (the controller held).
    pub fault_steps: usize,
    /// Baseline steps whose wrench was infeasible (tensions clipped).
    pub clipped_steps: usize,
    /// The smallest static tension margin along the desired path, with the controller's limits, N
    /// (negative: the path leaves the wrench-feasible region).
    pub path_margin_min_n: f64,
    /// Time the desired path spends outside the controller's feasible region, s.
    pub infeasible_time_s: f64,
    /// Cycles the drive glue rejected a reading (the controller was not stepped).
    pub sensor_fault_steps: usize,
    /// Cycles with the motors stopped by the drive glue.
    pub stopped_steps: usize,
    /// Slowest controller call, ns.
    pub step_time_max_ns: u64,
    /// Median controller call, ns.
    pub step_time_median_ns: u64,
    /// When the plant diverged (the run stopped there), s; None for a sound run.
    pub diverged_at_s: Option<f64>,
    /// Why it diverged.
    pub divergence: Option<&'static str>,
}

/// A closed-loop run of a built-in scenario ([`run_scenario`]).
#[derive(Clone, Debug)]
pub struct ScenarioRun {
    /// The scenario as sized for the robot.
    pub scenario: Scenario,
    /// Every control period.
    pub samples: Vec<Sample>,
    /// The metrics, judged against the limits the controller ran with.
    pub summary: Summary,
}

/// Runs `controller` (any [`LoopController`]: the reference, a baseline, a
/// generated module through [`crate::impl_loop_controller!`]) through the
/// scenario `name` on the nominal plant of `robot` ([`PlantParams::nominal`]:
/// the description's cable stiffness and damping, the default winches and
/// sensors). A scenario with a lowered tension limit sets it at run time
/// (`set_tension_limits`); Err when the name is unknown or the controller
/// refuses the limits.
pub fn run_scenario(
    robot: &Robot,
    controller: &mut dyn LoopController,
    name: &str,
) -> Result<ScenarioRun, String> {
    let scenario = scenario(robot, name).ok_or_else(|| {
        format!(
            "unknown scenario `{name}`; expected one of {}",
            SCENARIOS.join(", ")
        )
    })?;
    let limits_robot = match scenario.tension_max {
        Some(max) => {
            controller.set_tension_limits(robot.tension_min, max)?;
            robot.with_tension_limits(robot.tension_min, max)
        }
        None => robot.clone(),
    };
    let mut plant = Plant::at_home(robot, PlantParams::nominal(robot));
    let samples = crate::closed_loop::run(controller, robot, &mut plant, &scenario.trajectory);
    let mut summary = summarize(&samples, &limits_robot);
    summary.diverged_at_s = plant.diverged().map(|(t, _)| t);
    summary.divergence = plant.diverged().map(|(_, why)| why.describe());
    Ok(ScenarioRun {
        scenario,
        samples,
        summary,
    })
}

/// The metrics of `samples` against the controller's robot (its limits).
pub fn summarize(samples: &[Sample], controller_robot: &Robot) -> Summary {
    let translation = if controller_robot.motion == Motion::Spatial {
        3
    } else {
        2
    };
    let n = controller_robot.dof();
    let dt = controller_robot.mpc.dt;
    let limits = (controller_robot.tension_min, controller_robot.tension_max);
    let mut s = Summary::of_steps(samples.len());
    let (mut sum_t, mut sum_o) = (0.0, 0.0);
    for (k, sample) in samples.iter().enumerate() {
        let (et, eo) = s.add_tracking(sample, translation, n);
        sum_t += et * et;
        sum_o += eo * eo;
        s.add_tensions(sample, limits);
        s.add_status(&sample.step);
        // The static margin along the path, every 10th step (an LP each).
        if k % 10 == 0 {
            if let Some(margin) = holding_margin(controller_robot, &sample.desired) {
                s.path_margin_min_n = s.path_margin_min_n.min(margin);
                if margin < 0.0 {
                    s.infeasible_time_s += 10.0 * dt;
                }
            }
        }
    }
    let mut times: Vec<u64> = samples.iter().map(|x| x.step.step_time_ns).collect();
    times.sort_unstable();
    s.step_time_median_ns = times.get(times.len() / 2).copied().unwrap_or(0);
    if !samples.is_empty() {
        s.rms_translation_error_m = (sum_t / samples.len() as f64).sqrt();
        s.rms_orientation_error_deg = (sum_o / samples.len() as f64).sqrt();
    }
    // Extremes of nothing are not numbers (JSON writes null), never ±∞.
    for extreme in [
        &mut s.commanded_tension_min_n,
        &mut s.commanded_tension_max_n,
        &mut s.plant_tension_min_n,
        &mut s.plant_tension_max_n,
        &mut s.path_margin_min_n,
    ] {
        if extreme.is_infinite() {
            *extreme = f64::NAN;
        }
    }
    s
}

impl Summary {
    /// Nothing yet seen of a run of `steps` control periods: extremes at ±∞.
    fn of_steps(steps: usize) -> Summary {
        Summary {
            steps,
            max_translation_error_m: 0.0,
            rms_translation_error_m: 0.0,
            max_estimated_translation_error_m: 0.0,
            max_orientation_error_deg: 0.0,
            rms_orientation_error_deg: 0.0,
            commanded_tension_min_n: f64::INFINITY,
            commanded_tension_max_n: f64::NEG_INFINITY,
            tension_limit_violations: 0,
            plant_tension_min_n: f64::INFINITY,
            plant_tension_max_n: f64::NEG_INFINITY,
            qp_iterations_max: 0,
            qp_not_converged: 0,
            fault_steps: 0,
            clipped_steps: 0,
            path_margin_min_n: f64::INFINITY,
            infeasible_time_s: 0.0,
            sensor_fault_steps: 0,
            stopped_steps: 0,
            step_time_max_ns: 0,
            step_time_median_ns: 0,
            diverged_at_s: None,
            divergence: None,
        }
    }

    /// The sample's translation error (m) and largest angle error
    /// (degrees), and its estimated translation error, into the maxima.
    fn add_tracking(&mut self, sample: &Sample, translation: usize, n: usize) -> (f64, f64) {
        let e = &sample.actual - &sample.desired;
        let et = e.rows(0, translation).norm();
        let eo = e.rows(translation, n - translation).amax().to_degrees();
        self.max_translation_error_m = self.max_translation_error_m.max(et);
        if sample.step.estimated_pose.len() == sample.desired.len() {
            let estimated = (sample.step.estimated_pose.rows(0, translation)
                - sample.desired.rows(0, translation))
            .norm();
            self.max_estimated_translation_error_m =
                self.max_estimated_translation_error_m.max(estimated);
        }
        self.max_orientation_error_deg = self.max_orientation_error_deg.max(eo);
        (et, eo)
    }

    /// The commanded and the plant's tensions into their extremes; a
    /// command outside `limits` (by more than 1e-6 N) counts as a violation.
    fn add_tensions(&mut self, sample: &Sample, (lo, hi): (f64, f64)) {
        let step = &sample.step;
        for &t in step.tension_setpoints.iter() {
            self.commanded_tension_min_n = self.commanded_tension_min_n.min(t);
            self.commanded_tension_max_n = self.commanded_tension_max_n.max(t);
        }
        if step
            .tension_setpoints
            .iter()
            .any(|&t| t < lo - 1e-6 || t > hi + 1e-6)
        {
            self.tension_limit_violations += 1;
        }
        for &t in sample.plant_tensions.iter() {
            self.plant_tension_min_n = self.plant_tension_min_n.min(t);
            self.plant_tension_max_n = self.plant_tension_max_n.max(t);
        }
    }

    /// The step's QP iterations, statuses, glue reactions and time.
    fn add_status(&mut self, step: &StepRecord) {
        self.qp_iterations_max = self.qp_iterations_max.max(step.qp_iterations);
        self.qp_not_converged += usize::from(step.status == StepStatus::QpIterationLimit);
        self.fault_steps += usize::from(step.status.is_fault());
        self.clipped_steps += usize::from(step.clipped);
        self.sensor_fault_steps += usize::from(step.sensor_fault.is_some());
        self.stopped_steps += usize::from(step.stopped);
        self.step_time_max_ns = self.step_time_max_ns.max(step.step_time_ns);
    }
}
