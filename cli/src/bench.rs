//! `cdpr bench`: the generated controller against the reference, and its QP
//! solver against the reference active-set solver, Clarabel and OSQP, on
//! inputs recorded from a closed-loop pick-and-place run (`cdpr-bench`).
//! `--instructions` counts the generated step's instructions under
//! valgrind's callgrind instead: deterministic, so that a change shows on a
//! noisy machine; `--instructions --qp` counts only the generated QP
//! solver's, per recorded QP.

use serde_json::{json, Map, Value};
use std::path::Path;
use std::process::{Command, ExitCode};

pub struct Options<'a> {
    pub robot: &'a Path,
    pub seconds: f64,
    pub passes: usize,
    pub json: bool,
    pub instructions: bool,
    pub qp: bool,
}

pub fn run(o: &Options) -> ExitCode {
    let Some(checked) = crate::load(o.robot) else {
        return ExitCode::FAILURE;
    };
    let robot = checked.robot;
    if let Err(e) = check_recording_length(o.seconds) {
        errln!("error: {e}");
        return ExitCode::FAILURE;
    }
    if let Err(e) = check_recording_memory(&robot, o.seconds) {
        errln!("error: {e}");
        return ExitCode::FAILURE;
    }
    if !(1..=MAX_PASSES).contains(&o.passes) {
        errln!("error: --passes {} is outside 1 to {MAX_PASSES}", o.passes);
        return ExitCode::FAILURE;
    }
    if o.instructions {
        return instructions(o, &robot.name);
    }
    let recording = cdpr_bench::record(&robot, o.seconds);
    let contenders = match cdpr_bench::run(&recording, o.passes.max(1)) {
        Ok(c) => c,
        Err(e) => {
            errln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let timed = Timed {
        robot: &robot,
        steps: recording.steps.len(),
        qps: recording.steps.iter().filter(|s| s.qp.is_some()).count(),
        step: median_of(&contenders, "generated_step"),
        qp: median_of(&contenders, "generated_qp"),
        contenders: &contenders,
    };
    if o.json {
        print_json(&timed);
    } else {
        print_table(o, &timed);
    }
    ExitCode::SUCCESS
}

/// What one `cdpr bench` measured.
struct Timed<'a> {
    robot: &'a cdpr_reference::robot::Robot,
    /// Recorded control periods.
    steps: usize,
    /// Of them, periods that solved a QP.
    qps: usize,
    /// The generated step's and QP's medians, ns: the baselines of the ratios.
    step: Option<f64>,
    qp: Option<f64>,
    contenders: &'a [cdpr_bench::Contender],
}

impl Timed<'_> {
    /// The generated contender a key's ratio is taken against.
    fn base(&self, key: &str) -> Option<f64> {
        if key.ends_with("_step") {
            self.step
        } else {
            self.qp
        }
    }
}

/// The median time of the contender `key`, ns.
fn median_of(contenders: &[cdpr_bench::Contender], key: &str) -> Option<f64> {
    contenders
        .iter()
        .find(|c| c.key == key)
        .map(|c| c.timings.median())
}

fn print_json(t: &Timed) {
    let (robot, contenders) = (t.robot, t.contenders);
    let mut map = Map::new();
    map.insert("robot".into(), json!(robot.name));
    map.insert("steps".into(), json!(t.steps));
    map.insert("qps".into(), json!(t.qps));
    map.insert("qp_size".into(), json!(robot.qp_size()));
    map.insert("osqp".into(), json!(cdpr_bench::WITH_OSQP));
    map.insert("daqp".into(), json!(cdpr_bench::WITH_DAQP));
    map.insert("timer_ns_median".into(), json!(cdpr_bench::timer_cost_ns()));
    let mut iterations_max = 0;
    for c in contenders {
        let k = c.key;
        map.insert(format!("{k}_ns_median"), json!(c.timings.median()));
        map.insert(format!("{k}_ns_p99"), json!(c.timings.p99()));
        map.insert(format!("{k}_ns_max"), json!(c.timings.max()));
        let base = t.base(k);
        if let Some(b) = base {
            map.insert(
                format!("{k}_ratio_to_generated"),
                json!(c.timings.median() / b),
            );
        }
        if let Some(a) = c.accuracy_n {
            map.insert(format!("{k}_max_error_n"), json!(a));
        }
        if let Some(r) = c.paired_ratio {
            map.insert(format!("{k}_paired_ratio_to_generated"), json!(r));
        }
        if let Some(r) = c.paired_min_ratio {
            map.insert(format!("{k}_paired_min_ratio_to_generated"), json!(r));
        }
        if let Some(i) = c.iterations_max {
            map.insert(format!("{k}_iterations_max"), json!(i));
            if k == "generated_qp" {
                iterations_max = i;
            }
        }
    }
    map.insert("qp_iterations_max".into(), json!(iterations_max));
    if !cdpr_bench::WITH_OSQP {
        for s in ["median", "p99", "max"] {
            map.insert(format!("osqp_qp_ns_{s}"), Value::Null);
        }
        map.insert("osqp_note".into(), json!("built without the `osqp` feature: cargo run --release --features osqp --bin cdpr -- bench"));
    }
    if !cdpr_bench::WITH_DAQP {
        for k in cdpr_bench::DAQP_KEYS {
            for s in ["median", "p99", "max"] {
                map.insert(format!("{k}_ns_{s}"), Value::Null);
            }
            map.insert(format!("{k}_paired_ratio_to_generated"), Value::Null);
            map.insert(format!("{k}_paired_min_ratio_to_generated"), Value::Null);
        }
        map.insert("daqp_note".into(), json!("built without the `daqp` feature: DAQP_SRC=<a DAQP checkout> cargo run --release --features daqp --bin cdpr -- bench"));
    }
    outln!("{}", Value::Object(map));
}

fn print_table(o: &Options, t: &Timed) {
    let (robot, contenders) = (t.robot, t.contenders);
    outln!(
        "{}: {} recorded control periods of pick-and-place ({} QPs of {} variables), {} pass(es)",
        robot.name,
        t.steps,
        t.qps,
        robot.qp_size(),
        o.passes
    );
    outln!();
    outln!(
        "{:<22} {:>10} {:>10} {:>10} {:>9} {:>12} {:>6}  notes",
        "",
        "median",
        "p99",
        "max",
        "× gen.",
        "|U − U*|",
        "iter."
    );
    for c in contenders {
        let base = t.base(c.key);
        outln!(
            "{:<22} {:>7.2} µs {:>7.2} µs {:>7.2} µs {:>8.1}x {:>12} {:>6}  {}",
            c.label,
            c.timings.median() / 1e3,
            c.timings.p99() / 1e3,
            c.timings.max() / 1e3,
            base.map_or(f64::NAN, |b| c.timings.median() / b),
            c.accuracy_n.map_or("".into(), |a| format!("{a:.1e} N")),
            c.iterations_max.map_or("".into(), |i| i.to_string()),
            c.note
        );
    }
    if !cdpr_bench::WITH_OSQP {
        outln!("(OSQP: build with `--features osqp`, which needs cmake)");
    }
    let paired: Vec<String> = contenders
        .iter()
        .filter_map(|c| c.paired_ratio.map(|r| format!("{} {r:.2}x", c.label)))
        .collect();
    if !paired.is_empty() {
        outln!();
        outln!("paired per QP with the generated solver (median of time / generated time, back to back): {}", paired.join(", "));
    }
    let fastest: Vec<String> = contenders
        .iter()
        .filter_map(|c| c.paired_min_ratio.map(|r| format!("{} {r:.2}x", c.label)))
        .collect();
    if !fastest.is_empty() && o.passes > 1 {
        outln!("the same from each QP's fastest paired solve over the {} passes (median of min time / min generated time): {}", o.passes, fastest.join(", "));
    }
    outln!(
        "every time above includes the timer's own cost once: {:.0} ns (the median of 100,000 timings of nothing)",
        cdpr_bench::timer_cost_ns()
    );
    if !cdpr_bench::WITH_DAQP {
        outln!("(DAQP: build with `--features daqp` and DAQP_SRC set to a checkout of https://github.com/darnstrom/daqp)");
    }
}

/// Run `cdpr bench-replay` under callgrind, counting the generated replay
/// (or, with `qp`, the generated solver on the recorded QPs).
fn instructions(o: &Options, name: &str) -> ExitCode {
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            errln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let out = std::env::temp_dir().join(format!("cdpr-callgrind-{}.out", std::process::id()));
    let counted = if o.qp { &QPS } else { &STEPS };
    let mut command = Command::new("valgrind");
    command
        .arg("--tool=callgrind")
        .arg(format!("--callgrind-out-file={}", out.display()))
        .arg(format!("--toggle-collect=*Replay>::{}", counted.symbol))
        .arg(&exe)
        .arg("bench-replay")
        .arg(o.robot)
        .arg("--seconds")
        .arg(o.seconds.to_string());
    if o.qp {
        command.arg("--qp");
    }
    let status = command.output();
    let output = match status {
        Ok(s) if s.status.success() => s,
        Ok(s) => {
            errln!(
                "error: valgrind failed:\n{}",
                String::from_utf8_lossy(&s.stderr)
            );
            return ExitCode::FAILURE;
        }
        Err(e) => {
            errln!(
                "error: cannot run valgrind ({e}); install it (Debian: apt-get install valgrind)"
            );
            return ExitCode::FAILURE;
        }
    };
    let text = std::fs::read_to_string(&out).unwrap_or_default();
    let _ = std::fs::remove_file(&out);
    let total: Option<u64> = text
        .lines()
        .find_map(|l| {
            l.strip_prefix("summary:")
                .or_else(|| l.strip_prefix("totals:"))
        })
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok());
    let steps: Option<u64> = String::from_utf8_lossy(&output.stdout)
        .lines()
        .find_map(|l| l.strip_prefix(counted.count_line))
        .and_then(|v| v.trim().parse().ok());
    match (total, steps) {
        (Some(total), Some(steps)) if steps > 0 => {
            let per = total as f64 / steps as f64;
            let Counted {
                key, what, unit, ..
            } = counted;
            if o.json {
                let mut map = Map::new();
                map.insert("robot".into(), json!(name));
                map.insert((*key).into(), json!(steps));
                map.insert("instructions_total".into(), json!(total));
                map.insert(
                    format!("instructions_per_{}", unit.to_lowercase()),
                    json!(per),
                );
                outln!("{}", Value::Object(map));
            } else {
                outln!("{name}: {total} instructions in {steps} {what}: {per:.0} per {unit} (callgrind, deterministic)");
            }
            ExitCode::SUCCESS
        }
        _ => {
            errln!("error: no instruction count in callgrind's output");
            ExitCode::FAILURE
        }
    }
}

/// What an instruction count is of: the replay's function callgrind counts
/// inside, the line `cdpr bench-replay` prints the number of calls on, and
/// their names in the JSON and the text.
struct Counted {
    symbol: &'static str,
    count_line: &'static str,
    key: &'static str,
    what: &'static str,
    unit: &'static str,
}

/// The generated step over the replay.
const STEPS: Counted = Counted {
    symbol: "replay",
    count_line: "steps: ",
    key: "steps",
    what: "generated steps",
    unit: "step",
};

/// The generated QP solver on the recorded QPs.
const QPS: Counted = Counted {
    symbol: "solve_all",
    count_line: "qps: ",
    key: "qps",
    what: "recorded QPs",
    unit: "QP",
};

/// Most replays of a recording per contender.
const MAX_PASSES: usize = 1000;

/// The recording is of the pick-and-place (33 s); at least one control period of it.
fn check_recording_length(seconds: f64) -> Result<(), String> {
    if seconds.is_finite() && (0.05..=1e4).contains(&seconds) {
        Ok(())
    } else {
        Err(format!(
            "--seconds {seconds} is outside 0.05 to 10000 s (the pick-and-place lasts 33 s)"
        ))
    }
}

/// Most memory a recording may take: every step keeps its QP (H is
/// (m·h_c)² numbers), so a long recording of a large QP is refused up front.
const MAX_RECORDING_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;

fn check_recording_memory(
    robot: &cdpr_reference::robot::Robot,
    seconds: f64,
) -> Result<(), String> {
    let steps = cdpr_simulator::closed_loop::steps_of(seconds.min(33.0), robot.mpc.dt) as f64;
    let qp = robot.qp_size() as f64;
    let bytes = steps * (qp * qp + 8.0 * qp) * 8.0;
    if bytes > MAX_RECORDING_BYTES {
        Err(format!(
            "recording {steps} steps of a {qp}-variable QP would take {:.1} GiB; at most 2 GiB: record fewer --seconds",
            bytes / (1024.0 * 1024.0 * 1024.0)
        ))
    } else {
        Ok(())
    }
}

/// The replay callgrind counts: record (not counted), then replay every step once.
pub fn replay(robot_path: &Path, seconds: f64, qp: bool, repeat: usize) -> ExitCode {
    let Some(checked) = crate::load(robot_path) else {
        return ExitCode::FAILURE;
    };
    if let Err(e) = check_recording_length(seconds)
        .and_then(|()| check_recording_memory(&checked.robot, seconds))
    {
        errln!("error: {e}");
        return ExitCode::FAILURE;
    }
    let recording = cdpr_bench::record(&checked.robot, seconds);
    let Some(generated) = cdpr_bench::generated(&checked.robot.name) else {
        errln!(
            "error: no generated controller named `{}`",
            checked.robot.name
        );
        return ExitCode::FAILURE;
    };
    let prepared = generated.prepare(&recording);
    for _ in 0..repeat {
        if qp {
            prepared.solve_all();
        } else {
            prepared.replay();
        }
    }
    if qp {
        outln!("qps: {}", prepared.qps());
    } else {
        outln!("steps: {}", prepared.steps());
    }
    ExitCode::SUCCESS
}
