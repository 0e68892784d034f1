//! The paper's three experiments (section IV) as simulation scenarios, and
//! the metrics a run is judged by.

use crate::closed_loop::Sample;
use crate::trajectory::{PayloadEvent, Segment, Trajectory};
use cdpr_reference::controller::StepStatus;
use cdpr_reference::distribution::holding_margin;
use cdpr_reference::robot::{Motion, Robot};
use nalgebra::DVector;

/// A named run: a trajectory, and the controller's tension limit if it differs.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name, as `--scenario` takes it.
    pub name: &'static str,
    /// What it shows.
    pub description: &'static str,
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

fn pose(robot: &Robot, v: [f64; 6]) -> DVector<f64> {
    match robot.motion {
        Motion::Spatial => DVector::from_row_slice(&v),
        Motion::Planar => DVector::from_vec(vec![v[0], v[1], v[5]]),
    }
}

/// Six poses in the spirit of the paper's Fig. 4, relative to home: out to
/// ±1.8 m in x and up to +0.2 m / −0.2 m in z with ±0.1 rad of yaw, inside
/// HRPCable's 100-400 N region and outside its 100-260 N one.
fn pick_and_place(robot: &Robot) -> Trajectory {
    let h = robot.home.as_slice();
    let (x0, y0, z0) = (h[0], h[1], if h.len() == 6 { h[2] } else { 0.0 });
    let at = |dx: f64, dy: f64, dz: f64, yaw: f64| {
        pose(robot, [x0 + dx, y0 + dy, z0 + dz, 0.0, 0.0, yaw])
    };
    let seg = |to: DVector<f64>, duration: f64| Segment {
        to,
        duration,
        dwell: 1.0,
    };
    Trajectory {
        start: robot.home.clone(),
        segments: vec![
            seg(at(1.8, 0.3, -0.2, 0.1), 5.0),
            seg(at(1.8, 0.3, 0.2, 0.1), 3.0),
            seg(at(-1.8, -0.3, 0.2, -0.1), 8.0),
            seg(at(-1.8, -0.3, -0.2, -0.1), 3.0),
            seg(at(0.6, 0.0, -0.3, 0.0), 5.0),
            seg(robot.home.clone(), 3.0),
        ],
        payload: vec![],
    }
}

/// A vertical motion: down 0.3 m, back up lifting 50 % of the platform's
/// mass on the way (at 6 s, coming on over `ramp` s), then down again with it.
fn payload(robot: &Robot, ramp: f64) -> Trajectory {
    let h = robot.home.as_slice();
    let vertical = |dz: f64| {
        let mut p = robot.home.clone();
        let axis = if h.len() == 6 { 2 } else { 1 };
        p[axis] += dz;
        p
    };
    Trajectory {
        start: robot.home.clone(),
        segments: vec![
            Segment {
                to: vertical(-0.3),
                duration: 4.0,
                dwell: 1.0,
            },
            Segment {
                to: robot.home.clone(),
                duration: 4.0,
                dwell: 2.0,
            },
            Segment {
                to: vertical(-0.3),
                duration: 4.0,
                dwell: 2.0,
            },
        ],
        payload: vec![PayloadEvent {
            at: 6.0,
            mass: 0.5 * robot.mass,
            ramp,
        }],
    }
}

/// The scenario `name` for `robot` (built relative to its home pose).
pub fn scenario(robot: &Robot, name: &str) -> Option<Scenario> {
    match name {
        "pick-and-place" => Some(Scenario {
            name: "pick-and-place",
            description: "six poses across the workspace with nominal limits",
            trajectory: pick_and_place(robot),
            tension_max: None,
        }),
        "pick-and-place-reduced" => Some(Scenario {
            name: "pick-and-place-reduced",
            description: "the same motion with the controller's maximum tension at 65 % (260 N on HRPCable)",
            trajectory: pick_and_place(robot),
            tension_max: Some(robot.tension_min + 0.533_333_333_333_333_3 * (robot.tension_max - robot.tension_min)),
        }),
        "payload" => Some(Scenario {
            name: "payload",
            description: "a vertical motion lifting 50 % of the platform's mass at 6 s (picked up over 0.2 s), unknown to the controller",
            trajectory: payload(robot, PAYLOAD_PICKUP_TIME),
            tension_max: None,
        }),
        "payload-step" => Some(Scenario {
            name: "payload-step",
            description: "the payload run with the mass on at once (a harder test than the paper's)",
            trajectory: payload(robot, 0.0),
            tension_max: None,
        }),
        _ => None,
    }
}

/// What a run is judged by.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Control steps.
    pub steps: usize,
    /// Largest ‖p − p_d‖, m.
    pub max_translation_error_m: f64,
    /// RMS of ‖p − p_d‖, m.
    pub rms_translation_error_m: f64,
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

/// The metrics of `samples` against the controller's robot (its limits).
pub fn summarize(samples: &[Sample], controller_robot: &Robot) -> Summary {
    let translation = if controller_robot.motion == Motion::Spatial {
        3
    } else {
        2
    };
    let n = controller_robot.dof();
    let dt = controller_robot.mpc.dt;
    let (lo, hi) = (controller_robot.tension_min, controller_robot.tension_max);
    let mut s = Summary {
        steps: samples.len(),
        max_translation_error_m: 0.0,
        rms_translation_error_m: 0.0,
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
    };
    let (mut sum_t, mut sum_o) = (0.0, 0.0);
    for (k, sample) in samples.iter().enumerate() {
        let e = &sample.actual - &sample.desired;
        let et = e.rows(0, translation).norm();
        let eo = e.rows(translation, n - translation).amax().to_degrees();
        s.max_translation_error_m = s.max_translation_error_m.max(et);
        s.max_orientation_error_deg = s.max_orientation_error_deg.max(eo);
        sum_t += et * et;
        sum_o += eo * eo;
        let step = &sample.step;
        for &t in step.tension_setpoints.iter() {
            s.commanded_tension_min_n = s.commanded_tension_min_n.min(t);
            s.commanded_tension_max_n = s.commanded_tension_max_n.max(t);
        }
        if step
            .tension_setpoints
            .iter()
            .any(|&t| t < lo - 1e-6 || t > hi + 1e-6)
        {
            s.tension_limit_violations += 1;
        }
        for &t in sample.plant_tensions.iter() {
            s.plant_tension_min_n = s.plant_tension_min_n.min(t);
            s.plant_tension_max_n = s.plant_tension_max_n.max(t);
        }
        s.qp_iterations_max = s.qp_iterations_max.max(step.qp_iterations);
        s.qp_not_converged += usize::from(step.status == StepStatus::QpIterationLimit);
        s.fault_steps += usize::from(step.status.is_fault());
        s.clipped_steps += usize::from(step.clipped);
        s.sensor_fault_steps += usize::from(step.sensor_fault.is_some());
        s.stopped_steps += usize::from(step.stopped);
        s.step_time_max_ns = s.step_time_max_ns.max(step.step_time_ns);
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
