//! # cdpr-bench
//!
//! Timing of the generated controller against the reference, and of its QP
//! solver against the reference active-set solver, Clarabel and (feature
//! `osqp`) OSQP, in one process on the same inputs: the measurements,
//! references and QPs of a closed-loop pick-and-place run recorded once
//! ([`record`]), then replayed through each ([`run`]).
//!
//! Each call is timed on its own (`Instant` around it; the clock's own cost,
//! [`timer_cost_ns`], ~30 ns here, is in every figure), over `passes` replays of the whole
//! recording, each through a fresh controller so that warm starts evolve as
//! in the run. Statistics are over all timed calls: median, 99th percentile
//! and maximum. Accuracy is against the exact optimum of each QP (the
//! reference active-set solution, whose KKT residual is checked to 1e-9):
//! the largest |U − U*| over the recording, in newtons.

use cdpr_reference::controller::{Controller, Measurements};
use cdpr_reference::qp::active_set::solve as reference_solve;
use cdpr_reference::qp::clarabel::ClarabelSolver;
use cdpr_reference::qp::{Bound, BoxQp, BoxQpSolver};
use cdpr_reference::robot::Robot;
use cdpr_simulator::closed_loop::{run_for, LoopController, StepRecord};
use cdpr_simulator::scenarios::scenario;
use cdpr_simulator::{Plant, PlantParams, SensorReadings};
use nalgebra::DVector;
use std::time::Instant;

#[cfg(feature = "daqp")]
pub mod daqp_solver;
#[cfg(feature = "osqp")]
pub mod osqp_solver;

/// max_i |x_i − exact_i|, N: a contender's distance from the exact optimum.
pub(crate) fn max_deviation<'a>(x: impl IntoIterator<Item = &'a f64>, exact: &DVector<f64>) -> f64 {
    x.into_iter()
        .zip(exact.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// One recorded control period.
#[derive(Clone, Debug)]
pub struct RecordedStep {
    /// What the controller was given.
    pub measurements: Measurements,
    /// Y_d.
    pub reference: DVector<f64>,
    /// The QP it solved and the active set it started from (None on a fault).
    pub qp: Option<(BoxQp, Vec<Bound>)>,
}

/// A closed-loop run, recorded.
#[derive(Clone, Debug)]
pub struct Recording {
    /// The controller's robot.
    pub robot: Robot,
    /// Every control period, in order.
    pub steps: Vec<RecordedStep>,
}

struct Recorder {
    controller: Controller,
    steps: Vec<RecordedStep>,
}

impl LoopController for Recorder {
    fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
        let record = LoopController::step(&mut self.controller, sensors, reference);
        self.steps.push(RecordedStep {
            measurements: Measurements {
                motor_positions: sensors.motor_positions.clone(),
                motor_velocities: sensors.motor_velocities.clone(),
                tensions: sensors.tensions.clone(),
            },
            reference: reference.clone(),
            qp: self.controller.take_recorded_qp(),
        });
        record
    }
}

/// Record `seconds` of the robot's pick-and-place (the whole run if longer)
/// with the reference controller, on the robot's nominal plant
/// ([`PlantParams::nominal`]: the cable stiffness and drive timing its
/// description declares, as the scenarios run on). The generic defaults
/// would give a robot with other cables a plant its length model does not
/// fit: gantry8 (EA 2e5 N against the default 1e5) lost forward kinematics
/// on 27 % of the recorded periods, and the QPs of those periods with it.
pub fn record(robot: &Robot, seconds: f64) -> Recording {
    let trajectory = scenario(robot, "pick-and-place")
        .map(|s| s.trajectory)
        .unwrap_or_else(|| cdpr_simulator::Trajectory {
            start: robot.home.clone(),
            segments: vec![],
            payload: vec![],
        });
    let mut controller = Controller::new(robot.clone());
    controller.record_qps(true);
    let mut recorder = Recorder {
        controller,
        steps: Vec::new(),
    };
    let mut plant = Plant::at_home(robot, PlantParams::nominal(robot));
    run_for(&mut recorder, robot, &mut plant, &trajectory, seconds);
    Recording {
        robot: robot.clone(),
        steps: recorder.steps,
    }
}

/// Per-call times of one contender, ns.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    /// Every timed call.
    pub ns: Vec<u64>,
}

impl Timings {
    fn quantile(&self, q: f64) -> f64 {
        let mut v = self.ns.clone();
        v.sort_unstable();
        if v.is_empty() {
            return f64::NAN;
        }
        let k = ((v.len() - 1) as f64 * q).round() as usize;
        v[k] as f64
    }
    /// Median, ns.
    pub fn median(&self) -> f64 {
        self.quantile(0.5)
    }
    /// 99th percentile, ns.
    pub fn p99(&self) -> f64 {
        self.quantile(0.99)
    }
    /// Maximum, ns.
    pub fn max(&self) -> f64 {
        self.ns.iter().copied().max().map_or(f64::NAN, |v| v as f64)
    }
}

/// One contender's result.
#[derive(Clone, Debug)]
pub struct Contender {
    /// Name, as in the JSON keys (`generated_step`, `clarabel_qp`, ...).
    pub key: &'static str,
    /// What it is.
    pub label: &'static str,
    /// Its timings.
    pub timings: Timings,
    /// Largest |U − U*| over the recording, N (QP solvers only).
    pub accuracy_n: Option<f64>,
    /// Largest iteration count (active-set iterations, interior-point or ADMM iterations).
    pub iterations_max: Option<usize>,
    /// Settings or notes.
    pub note: String,
    /// The median over QPs of this contender's time over the generated
    /// solver's on the same QP, timed back to back (order alternating), for
    /// contenders paired that way: steadier on a busy machine than the ratio
    /// of separate medians.
    pub paired_ratio: Option<f64>,
    /// The same pairing, robust to a machine that steals time: per QP the
    /// fastest of its paired solves over the passes for each contender, the
    /// ratio of the two minima, its median over QPs (interference only ever
    /// adds time, so a minimum over passes is the QP's own cost).
    pub paired_min_ratio: Option<f64>,
}

/// What timing itself costs: the median over 100,000 timings of nothing
/// (`Instant::now()` and `elapsed()`, as every timed call above is taken),
/// ns. Every time the bench reports includes it once, which pulls the
/// ratio of two sub-microsecond solves toward 1.
pub fn timer_cost_ns() -> f64 {
    let mut t = Timings {
        ns: Vec::with_capacity(100_000),
    };
    for _ in 0..100_000 {
        let start = Instant::now();
        std::hint::black_box(());
        t.ns.push(start.elapsed().as_nanos() as u64);
    }
    t.median()
}

/// A generated controller, replayable on a recording.
pub trait GeneratedBench {
    /// Replay every step through a fresh controller `passes` times, timing each call.
    fn time_steps(&self, recording: &Recording, passes: usize) -> Timings;
    /// Solve every recorded QP `passes` times with the generated solver; also
    /// the largest deviation from `exact` and the largest iteration count.
    fn time_qps(
        &self,
        recording: &Recording,
        exact: &[DVector<f64>],
        passes: usize,
    ) -> (Timings, f64, usize);
    /// Prepare the recording in the generated code's types, for [`Replay::replay`].
    fn prepare(&self, recording: &Recording) -> Box<dyn Replay>;
}

/// A recording converted for one generated controller: replay it untimed
/// (for criterion and callgrind, which measure the whole replay).
pub trait Replay {
    /// Every step once, through a fresh controller.
    fn replay(&self);
    /// Every recorded QP once, with the generated solver.
    fn solve_all(&self);
    /// Copy recorded QP `k` (H, d and its warm start) into the generated
    /// solver's input buffer, untimed, as DAQP's harness copies it into
    /// DAQP's workspace: either solver then starts with its input in cache,
    /// as in a control step, where the prediction has just written H and d.
    fn stage(&self, k: usize);
    /// The QP [`Replay::stage`] copied, once, with the generated solver from its warm start.
    fn solve_staged(&self);
    /// Steps in the recording.
    fn steps(&self) -> usize;
    /// QPs in the recording.
    fn qps(&self) -> usize;
}

macro_rules! generated_bench {
    ($module:ident, $file:literal) => {
        generated_bench!(@ $module, cdpr_generated::$module);
    };
    (@ $module:ident, $($path:ident)::+) => {
        pub(crate) mod $module {
            use super::*;
            use $($path)::+ as g;
            pub(crate) struct Bench;
            pub(super) struct Prepared {
                pub(super) steps: Vec<(
                    g::Measurements,
                    [[f64; g::STATE_DIM]; g::PREDICTION_HORIZON],
                )>,
                pub(super) qps: Vec<(
                    [[f64; g::QP_SIZE]; g::QP_SIZE],
                    [f64; g::QP_SIZE],
                    [Bound; g::QP_SIZE],
                )>,
                /// One workspace for every solve, as DAQP's is set up once.
                pub(super) workspace: std::cell::RefCell<g::QpWorkspace>,
                /// The QP `stage` copied, as the solver's input.
                pub(super) staged: std::cell::RefCell<StagedQp>,
            }
            pub(super) type StagedQp = (
                [[f64; g::QP_SIZE]; g::QP_SIZE],
                [f64; g::QP_SIZE],
                [Bound; g::QP_SIZE],
            );
            /// The recording in this controller's types.
            fn convert(recording: &Recording) -> Prepared {
                let copy = |v: &DVector<f64>| -> [f64; g::CABLES] { std::array::from_fn(|i| v[i]) };
                Prepared {
                    steps: recording
                        .steps
                        .iter()
                        .map(|s| {
                            (
                                g::Measurements {
                                    motor_positions: copy(&s.measurements.motor_positions),
                                    motor_velocities: copy(&s.measurements.motor_velocities),
                                    tensions: copy(&s.measurements.tensions),
                                },
                                std::array::from_fn(|k| {
                                    std::array::from_fn(|i| s.reference[k * g::STATE_DIM + i])
                                }),
                            )
                        })
                        .collect(),
                    qps: recording
                        .steps
                        .iter()
                        .filter_map(|s| s.qp.as_ref())
                        .map(|(qp, warm)| {
                            (
                                std::array::from_fn(|i| {
                                    std::array::from_fn(|j| qp.hessian[(i, j)])
                                }),
                                std::array::from_fn(|i| qp.gradient[i]),
                                std::array::from_fn(|i| warm[i]),
                            )
                        })
                        .collect(),
                    workspace: std::cell::RefCell::new(g::QpWorkspace::new()),
                    staged: std::cell::RefCell::new((
                        [[0.0; g::QP_SIZE]; g::QP_SIZE],
                        [0.0; g::QP_SIZE],
                        [Bound::Free; g::QP_SIZE],
                    )),
                }
            }
            impl Replay for Prepared {
                fn replay(&self) {
                    let mut c = g::Controller::new();
                    for (m, y) in &self.steps {
                        std::hint::black_box(
                            c.step(std::hint::black_box(m), std::hint::black_box(y)),
                        );
                    }
                }
                fn solve_all(&self) {
                    let mut workspace = self.workspace.borrow_mut();
                    for (h, d, w) in &self.qps {
                        std::hint::black_box(workspace.solve_box_qp(
                            std::hint::black_box(h),
                            std::hint::black_box(d),
                            std::hint::black_box(w),
                        ));
                    }
                }
                fn stage(&self, k: usize) {
                    if let Some(qp) = self.qps.get(k) {
                        *self.staged.borrow_mut() = *qp;
                    }
                }
                fn solve_staged(&self) {
                    let (h, d, w) = &*self.staged.borrow();
                    std::hint::black_box(self.workspace.borrow_mut().solve_box_qp(
                        std::hint::black_box(h),
                        std::hint::black_box(d),
                        std::hint::black_box(w),
                    ));
                }
                fn steps(&self) -> usize {
                    self.steps.len()
                }
                fn qps(&self) -> usize {
                    self.qps.len()
                }
            }
            impl GeneratedBench for Bench {
                fn prepare(&self, recording: &Recording) -> Box<dyn Replay> {
                    Box::new(convert(recording))
                }
                fn time_steps(&self, recording: &Recording, passes: usize) -> Timings {
                    let prepared = convert(recording);
                    let mut t = Timings {
                        ns: Vec::with_capacity(prepared.steps.len() * passes),
                    };
                    for _ in 0..passes {
                        let mut c = g::Controller::new();
                        for (m, y) in &prepared.steps {
                            let start = Instant::now();
                            let out = c.step(std::hint::black_box(m), std::hint::black_box(y));
                            t.ns.push(start.elapsed().as_nanos() as u64);
                            std::hint::black_box(out);
                        }
                    }
                    t
                }
                fn time_qps(
                    &self,
                    recording: &Recording,
                    exact: &[DVector<f64>],
                    passes: usize,
                ) -> (Timings, f64, usize) {
                    let prepared = convert(recording);
                    let (mut worst, mut iterations) = (0.0f64, 0usize);
                    let mut t = Timings {
                        ns: Vec::with_capacity(prepared.qps.len() * passes),
                    };
                    let mut workspace = g::QpWorkspace::new();
                    for pass in 0..passes {
                        for (k, qp) in prepared.qps.iter().enumerate() {
                            // Copied before the clock starts, as DAQP's input is (`Replay::stage`).
                            let (h, d, w) = &std::hint::black_box(*qp);
                            let start = Instant::now();
                            let s = workspace.solve_box_qp(
                                std::hint::black_box(h),
                                std::hint::black_box(d),
                                std::hint::black_box(w),
                            );
                            t.ns.push(start.elapsed().as_nanos() as u64);
                            if pass == 0 {
                                worst = worst.max(max_deviation(&s.x, &exact[k]));
                                iterations = iterations.max(s.iterations as usize);
                            }
                        }
                    }
                    (t, worst, iterations)
                }
            }
        }
    };
}
cdpr_generated::for_each_robot!(generated_bench);

/// The held-out layouts of tests/layouts/, generated by `build.rs` (feature
/// `layouts`) through `cdpr_codegen::Builder` with `cdpr_generated`'s shared
/// types; `for_each_layout!` calls back once per layout.
#[cfg(feature = "layouts")]
#[allow(dead_code)]
#[macro_use]
pub mod layouts {
    include!(concat!(env!("OUT_DIR"), "/layouts.rs"));
}

/// The benches of the held-out layouts, apart from the bundled robots' (a
/// layout may have a bundled robot's name).
#[cfg(feature = "layouts")]
mod layout_benches {
    use super::*;
    macro_rules! layout_bench {
        ($module:ident, $file:literal) => {
            generated_bench!(@ $module, crate::layouts::$module);
        };
    }
    for_each_layout!(layout_bench);
}

/// The generated controller of the robot named `name`: a bundled robot's,
/// else (feature `layouts`) a held-out layout's.
pub fn generated(name: &str) -> Option<Box<dyn GeneratedBench>> {
    macro_rules! pick {
        ($module:ident, $file:literal) => {
            if name == cdpr_generated::$module::NAME {
                return Some(Box::new($module::Bench));
            }
        };
    }
    cdpr_generated::for_each_robot!(pick);
    #[cfg(feature = "layouts")]
    {
        macro_rules! pick_layout {
            ($module:ident, $file:literal) => {
                if name == layouts::$module::NAME {
                    return Some(Box::new(layout_benches::$module::Bench));
                }
            };
        }
        for_each_layout!(pick_layout);
    }
    None
}

/// Every contender on `recording`: the generated and reference steps, and
/// the QP solved by the generated, reference active-set, Clarabel and (with
/// the feature) OSQP solvers.
pub fn run(recording: &Recording, passes: usize) -> Result<Vec<Contender>, String> {
    let robot = &recording.robot;
    let generated = generated(&robot.name).ok_or_else(|| {
        format!("no generated controller named `{}` in generated/; add the description to robots/ and run `cdpr regen` (a held-out layout of tests/layouts/ needs the `layouts` feature: `cargo run --release --features layouts --bin cdpr -- bench tests/layouts/NAME.yaml`)", robot.name)
    })?;
    let qps: Vec<(BoxQp, Vec<Bound>)> = recording
        .steps
        .iter()
        .filter_map(|s| s.qp.clone())
        .collect();
    let cap = robot.mpc.qp_max_iterations;
    // The exact optimum of each QP: the reference active-set method from a cold
    // start with a generous cap, its KKT residual checked.
    let exact: Vec<DVector<f64>> = qps
        .iter()
        .map(|(qp, _)| {
            let s = reference_solve(qp, None, 100 * qp.size() + 100);
            debug_assert!(qp.kkt_residual(&s.x) < 1e-9);
            s.x
        })
        .collect();
    let mut out = Vec::new();

    out.push(Contender {
        key: "generated_step",
        label: "generated step",
        timings: generated.time_steps(recording, passes),
        accuracy_n: None,
        iterations_max: None,
        paired_ratio: None,
        paired_min_ratio: None,
        note: "Controller::step, everything from the measurements to the motor commands".into(),
    });
    out.push(reference_steps(robot, recording, passes));
    let (t, acc, it) = generated.time_qps(recording, &exact, passes);
    out.push(Contender {
        key: "generated_qp",
        label: "generated active set",
        timings: t,
        accuracy_n: Some(acc),
        iterations_max: Some(it),
        paired_ratio: None,
        paired_min_ratio: None,
        note: format!(
            "QpWorkspace::solve_box_qp (one workspace), warm-started as in the run, cap {cap}"
        ),
    });
    out.push(reference_qps(&qps, &exact, passes, cap));
    out.push(clarabel_qps(&qps, &exact));
    #[cfg(feature = "osqp")]
    out.push(osqp_solver::time(&qps, &exact)?);
    #[cfg(feature = "daqp")]
    {
        let replay = generated.prepare(recording);
        for (start, tol) in [
            (daqp_solver::Start::Warm, 0.0),
            (daqp_solver::Start::Cold, 0.0),
            (daqp_solver::Start::Warm, 1e-10),
            (daqp_solver::Start::Cold, 1e-10),
        ] {
            out.push(daqp_solver::time(
                &qps,
                &exact,
                passes,
                start,
                tol,
                replay.as_ref(),
            )?);
        }
    }
    Ok(out)
}

/// The reference controller's step on every recorded period.
fn reference_steps(robot: &Robot, recording: &Recording, passes: usize) -> Contender {
    let mut reference_steps = Timings::default();
    for _ in 0..passes.div_ceil(5).max(1) {
        let mut c = Controller::new(robot.clone());
        for s in &recording.steps {
            let start = Instant::now();
            let o = c.step(
                std::hint::black_box(&s.measurements),
                std::hint::black_box(&s.reference),
            );
            reference_steps.ns.push(start.elapsed().as_nanos() as u64);
            std::hint::black_box(o);
        }
    }
    Contender {
        key: "reference_step",
        label: "reference step",
        timings: reference_steps,
        accuracy_n: None,
        iterations_max: None,
        paired_ratio: None,
        paired_min_ratio: None,
        note: "cdpr_reference::controller::Controller::step (nalgebra, heap)".into(),
    }
}

/// The reference active-set solver on every recorded QP, warm-started as in the run.
fn reference_qps(
    qps: &[(BoxQp, Vec<Bound>)],
    exact: &[DVector<f64>],
    passes: usize,
    cap: usize,
) -> Contender {
    let mut t = Timings::default();
    let (mut acc, mut it) = (0.0f64, 0usize);
    for pass in 0..passes.div_ceil(5).max(1) {
        for (k, (qp, warm)) in qps.iter().enumerate() {
            let start = Instant::now();
            let s = reference_solve(std::hint::black_box(qp), Some(warm), cap);
            t.ns.push(start.elapsed().as_nanos() as u64);
            if pass == 0 {
                acc = acc.max((&s.x - &exact[k]).amax());
                it = it.max(s.iterations);
            }
        }
    }
    Contender {
        key: "reference_qp",
        label: "reference active set",
        timings: t,
        accuracy_n: Some(acc),
        iterations_max: Some(it),
        paired_ratio: None,
        paired_min_ratio: None,
        note: format!("cdpr_reference::qp::active_set, same warm start, cap {cap}"),
    }
}

/// Clarabel on every recorded QP, cold (an interior point has no warm start).
fn clarabel_qps(qps: &[(BoxQp, Vec<Bound>)], exact: &[DVector<f64>]) -> Contender {
    let mut t = Timings::default();
    let (mut acc, mut it) = (0.0f64, 0usize);
    let mut clarabel = ClarabelSolver;
    for (k, (qp, _)) in qps.iter().enumerate() {
        let start = Instant::now();
        let s = clarabel.solve_box_qp(std::hint::black_box(qp), None);
        t.ns.push(start.elapsed().as_nanos() as u64);
        match s {
            Ok(s) => {
                acc = acc.max((&s.x - &exact[k]).amax());
                it = it.max(s.iterations);
            }
            // No answer at all: the accuracy says so.
            Err(_) => acc = f64::INFINITY,
        }
    }
    Contender {
        key: "clarabel_qp",
        label: "Clarabel",
        timings: t,
        accuracy_n: Some(acc),
        iterations_max: Some(it),
        paired_ratio: None,
        paired_min_ratio: None,
        note: "interior point, default settings (tol 1e-8), box scaled to [-1, 1], no warm start"
            .into(),
    }
}

/// Whether OSQP is compiled in.
pub const WITH_OSQP: bool = cfg!(feature = "osqp");

/// Whether DAQP is compiled in.
pub const WITH_DAQP: bool = cfg!(feature = "daqp");

/// The DAQP contenders' keys: warm, cold, warm with tight tolerance, cold with tight tolerance.
pub const DAQP_KEYS: [&str; 4] = [
    "daqp_warm_qp",
    "daqp_cold_qp",
    "daqp_warm_tight_qp",
    "daqp_cold_tight_qp",
];
