//! Instructions per control period, counted by callgrind on recorded runs.
//!
//! The runs are recorded in closed loop with the reference controller (the
//! generated one computes the same steps to 1e-9, the equivalence tests),
//! each period's sensor readings (after any injected fault) and Y_d kept:
//! the paper's scenarios for the bare `step`, the fault campaign for the
//! firmware's `cycle`. The probe's replay feeds them to the generated code
//! one period per call; callgrind collects only inside the measured call
//! (`--toggle-collect`) and dumps at its return (`--dump-after`), so each
//! dump is one period's count. Deterministic: the same binary and recording
//! give the same counts whatever else the machine does.

use cdpr_reference::controller::Controller;
use cdpr_simulator::closed_loop::{run_with_failures, LoopController, StepRecord};
use cdpr_simulator::faults::{fault_case, FAULT_CASES};
use cdpr_simulator::nalgebra::DVector;
use cdpr_simulator::scenarios::{scenario, SCENARIOS};
use cdpr_simulator::{Plant, SensorReadings};
use std::path::Path;
use std::process::Command;

/// One control period as the controller was given it.
struct Period {
    readings: Vec<f64>,
    reference: Vec<f64>,
}

/// A recorded run.
struct Run {
    name: String,
    /// Replayed through `cycle` (the fault campaign) rather than `step`.
    cycle: bool,
    limits: Option<(f64, f64)>,
    periods: Vec<Period>,
}

struct Recorder {
    controller: Controller,
    periods: Vec<Period>,
}

impl LoopController for Recorder {
    fn set_tension_limits(&mut self, lower: f64, upper: f64) -> Result<(), String> {
        LoopController::set_tension_limits(&mut self.controller, lower, upper)
    }

    fn step(&mut self, sensors: &SensorReadings, reference: &DVector<f64>) -> StepRecord {
        let readings = [
            &sensors.motor_positions,
            &sensors.motor_velocities,
            &sensors.tensions,
        ]
        .iter()
        .flat_map(|v| v.iter().copied())
        .collect();
        self.periods.push(Period {
            readings,
            reference: reference.iter().copied().collect(),
        });
        LoopController::step(&mut self.controller, sensors, reference)
    }
}

/// One run recorded: `max` lowers the controller's τ_max (the reduced-limit scenario).
fn record_one(
    robot: &cdpr_reference::robot::Robot,
    plant: &mut Plant,
    trajectory: &cdpr_simulator::Trajectory,
    failures: &[cdpr_simulator::closed_loop::SensorFailure],
    max: Option<f64>,
    seconds: Option<f64>,
) -> (Option<(f64, f64)>, Vec<Period>) {
    let mut recorder = Recorder {
        controller: Controller::new(robot.clone()),
        periods: Vec::new(),
    };
    let limits = max
        .map(|max| (robot.tension_min, max))
        .filter(|&(lower, upper)| recorder.set_tension_limits(lower, upper).is_ok());
    let duration = seconds.map_or(trajectory.duration(), |s| s.min(trajectory.duration()));
    run_with_failures(&mut recorder, robot, plant, trajectory, duration, failures);
    (limits, recorder.periods)
}

fn record(checked: &cdpr_codegen::Checked, seconds: Option<f64>) -> Result<Vec<Run>, String> {
    let robot = &checked.robot;
    let params = crate::plants::plant_params(checked)?;
    let mut runs = Vec::new();
    for name in SCENARIOS {
        if let Some(s) = scenario(robot, name) {
            let mut plant = Plant::at_home(robot, params.clone());
            let (limits, periods) = record_one(
                robot,
                &mut plant,
                &s.trajectory,
                &[],
                s.tension_max,
                seconds,
            );
            runs.push(Run {
                name: name.to_string(),
                cycle: false,
                limits,
                periods,
            });
        }
    }
    for name in FAULT_CASES {
        if let Some(case) = fault_case(robot, &params, name) {
            let mut plant = Plant::at_home(&case.plant_robot, case.plant_params.clone());
            let (limits, periods) = record_one(
                robot,
                &mut plant,
                &case.trajectory,
                &case.failures,
                None,
                seconds,
            );
            runs.push(Run {
                name: name.to_string(),
                cycle: true,
                limits,
                periods,
            });
        }
    }
    Ok(runs)
}

/// The recording in the replay's format (see `probe/replay.rs`).
fn encode(runs: &[Run], cables: usize, reference_len: usize) -> Vec<u8> {
    let mut out = b"CDPRRUNS".to_vec();
    let u32 = |out: &mut Vec<u8>, v: usize| out.extend((v as u32).to_le_bytes());
    u32(&mut out, cables);
    u32(&mut out, reference_len);
    u32(&mut out, runs.len());
    for run in runs {
        u32(&mut out, run.name.len());
        out.extend(run.name.as_bytes());
        out.push(u8::from(run.cycle));
        out.push(u8::from(run.limits.is_some()));
        let (lower, upper) = run.limits.unwrap_or_default();
        out.extend(lower.to_le_bytes());
        out.extend(upper.to_le_bytes());
        u32(&mut out, run.periods.len());
        for p in &run.periods {
            for x in p.readings.iter().chain(&p.reference) {
                out.extend(x.to_le_bytes());
            }
        }
    }
    out
}

/// Per-period counts of one kind of call.
#[derive(Clone, Debug, Default)]
pub struct Counted {
    pub periods: usize,
    pub runs: usize,
    pub median: u64,
    pub worst: u64,
    pub worst_run: String,
    pub worst_period: usize,
}

pub struct Counts {
    pub step: Counted,
    pub cycle: Counted,
}

/// Each dump's instruction total, in order: callgrind starts each dump with
/// `part: N` and gives its `summary:` and `totals:` (the same count); one of
/// them is read per part.
pub fn dump_totals(callgrind_out: &str) -> Vec<u64> {
    let mut totals = Vec::new();
    let mut in_part = false;
    for line in callgrind_out.lines() {
        if line.starts_with("part:") {
            in_part = true;
        } else if let Some(v) = line
            .strip_prefix("totals:")
            .or_else(|| line.strip_prefix("summary:"))
        {
            if in_part {
                if let Some(n) = v.split_whitespace().next().and_then(|n| n.parse().ok()) {
                    totals.push(n);
                    in_part = false;
                }
            }
        }
    }
    totals
}

/// The per-period counts of the replay's stdout (`run NAME PERIODS` lines) and dumps.
pub fn tally(replay_stdout: &str, totals: &[u64]) -> Result<Counted, String> {
    let mut owners = Vec::new();
    let mut runs = 0;
    for line in replay_stdout.lines() {
        let mut words = line.split_whitespace();
        if let (Some("run"), Some(name), Some(periods)) = (words.next(), words.next(), words.next())
        {
            let periods: usize = periods
                .parse()
                .map_err(|_| format!("bad replay line `{line}`"))?;
            owners.extend((0..periods).map(|k| (name.to_string(), k)));
            runs += 1;
        }
    }
    if owners.len() != totals.len() {
        return Err(format!(
            "callgrind dumped {} periods, the replay ran {}",
            totals.len(),
            owners.len()
        ));
    }
    if totals.is_empty() {
        return Err("no period was replayed".to_string());
    }
    let mut sorted = totals.to_vec();
    sorted.sort_unstable();
    let (k, &worst) = totals
        .iter()
        .enumerate()
        .max_by_key(|&(k, &v)| (v, std::cmp::Reverse(k)))
        .ok_or("no period")?;
    Ok(Counted {
        periods: totals.len(),
        runs,
        median: sorted[sorted.len() / 2],
        worst,
        worst_run: owners[k].0.clone(),
        worst_period: owners[k].1,
    })
}

fn callgrind(replay: &Path, mode: &str, recording: &Path, out: &Path) -> Result<Counted, String> {
    let entry = format!("cdpr_report_{mode}");
    let output = Command::new("valgrind")
        .arg("--tool=callgrind")
        .arg(format!("--callgrind-out-file={}", out.display()))
        .arg(format!("--toggle-collect={entry}"))
        .arg(format!("--dump-after={entry}"))
        .args([
            "--combine-dumps=yes",
            "--dump-instr=no",
            "--compress-strings=yes",
        ])
        .arg(replay)
        .arg(mode)
        .arg(recording)
        .output()
        .map_err(|e| {
            format!("need valgrind ({e}); install it (Debian: apt-get install valgrind)")
        })?;
    if !output.status.success() {
        return Err(format!(
            "valgrind failed:\n{}",
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    let text = std::fs::read_to_string(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let _ = std::fs::remove_file(out);
    // One dump per measured call, then callgrind's own at exit, outside
    // any period (zero): anything else means the counts are not per period.
    let mut totals = dump_totals(&text);
    let expected = String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2)?.parse::<usize>().ok())
        .sum::<usize>();
    if totals.len() != expected + 1 || totals.last() != Some(&0) {
        return Err(format!(
            "callgrind dumped {} parts for {expected} periods (expected one per period and a last empty one)",
            totals.len()
        ));
    }
    totals.truncate(expected);
    tally(&String::from_utf8_lossy(&output.stdout), &totals)
}

/// Record, build the replay for the host and count both kinds of call.
pub fn count(
    checked: &cdpr_codegen::Checked,
    probe: &Path,
    seconds: Option<f64>,
) -> Result<Counts, String> {
    let robot = &checked.robot;
    let mut command = super::cargo();
    command
        .args([
            "build",
            "--release",
            "--quiet",
            "--bin",
            "replay",
            "--manifest-path",
        ])
        .arg(probe.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(probe.join("target"))
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    super::build(&mut command).map_err(|e| format!("the host replay did not build:\n{e}"))?;
    let replay = probe.join("target/release/replay");
    let runs = record(checked, seconds)?;
    let recording = probe.join("runs.bin");
    let reference_len = 2 * robot.dof() * robot.mpc.prediction_horizon;
    std::fs::write(
        &recording,
        encode(&runs, robot.cable_count(), reference_len),
    )
    .map_err(|e| format!("{}: {e}", recording.display()))?;
    let step = callgrind(&replay, "step", &recording, &probe.join("callgrind.step"))?;
    let cycle = callgrind(&replay, "cycle", &recording, &probe.join("callgrind.cycle"))?;
    Ok(Counts { step, cycle })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periods_are_attributed_to_their_runs() {
        let out = "run a 2\nrun b 3\n";
        let counted = tally(out, &[10, 12, 11, 40, 9]).unwrap();
        assert_eq!((counted.median, counted.worst), (11, 40));
        assert_eq!((counted.worst_run.as_str(), counted.worst_period), ("b", 1));
        assert_eq!((counted.periods, counted.runs), (5, 2));
        assert!(tally(out, &[1, 2]).is_err());
    }

    #[test]
    fn every_dump_total_is_read() {
        let text =
            "version: 1\ncmd: x\npart: 1\nevents: Ir\nsummary: 120\nfn=f\n0 5\ntotals: 120\n\
                    part: 2\nsummary: 98\ntotals: 98\npart: 3\ntotals: 0\n";
        assert_eq!(dump_totals(text), vec![120, 98, 0]);
    }
}
