//! `cdpr`: the command line of cdpr-mpc. Every subcommand is a thin front end
//! over `cdpr-description` (parse → validate → model), `cdpr-codegen` (emit)
//! and `cdpr-reference`.

/// `println!` that cannot panic (see [`out`]).
macro_rules! outln {
    () => { $crate::out::stdout(format_args!(""), true) };
    ($($arg:tt)*) => { $crate::out::stdout(format_args!($($arg)*), true) };
}
/// `print!` that cannot panic.
macro_rules! out {
    ($($arg:tt)*) => { $crate::out::stdout(format_args!($($arg)*), false) };
}
/// `eprintln!` that cannot panic.
macro_rules! errln {
    () => { $crate::out::stderr(format_args!("")) };
    ($($arg:tt)*) => { $crate::out::stderr(format_args!($($arg)*)) };
}

mod bench;
mod check;
mod controllers;
mod experiments;
mod faults;
mod generate;
mod inspect;
mod out;
mod plants;
mod plot;
mod resources;
mod run;
mod simulate;
mod tune;
mod workspace;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "cdpr",
    version,
    about = "Model predictive controllers for cable-driven parallel robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate robot descriptions; print a summary of each valid one.
    Check {
        /// Robot description files (YAML).
        #[arg(required = true)]
        robots: Vec<PathBuf>,
        /// Skip the closed-loop analysis (by default the loop is linearised
        /// at home and across the workspace, a few seconds per robot, and an
        /// unstable one is an error).
        #[arg(long)]
        no_stability: bool,
        /// The analysis is the default; kept so that older scripts still run.
        #[arg(long, hide = true)]
        stability: bool,
    },
    /// Emit the robot's no_std controller module, sized for it (to stdout by default).
    Generate {
        /// Robot description file (YAML).
        robot: PathBuf,
        /// Write the module to this file (only if its contents change).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Rewrite generated/ from every description in robots/.
    Regen {
        /// The repository root holding robots/ and generated/.
        #[arg(long, default_value = ".")]
        root: PathBuf,
        /// Write nothing; exit 1 if generated/ is out of date.
        #[arg(long)]
        check: bool,
    },
    /// Run the controller in closed loop on the simulated plant and summarise the run.
    Simulate {
        /// Robot description file (YAML): the controller's model.
        robot: PathBuf,
        /// A built-in scenario: pick-and-place, pick-and-place-reduced, payload, payload-step.
        /// Without a scenario or trajectory: all of them, the MPC beside the baseline.
        #[arg(long)]
        scenario: Option<String>,
        /// A trajectory file instead of a scenario (start, segments, payload).
        #[arg(long)]
        trajectory: Option<PathBuf>,
        /// The plant's own description (default: the controller's), e.g. with another mass.
        #[arg(long)]
        plant: Option<PathBuf>,
        /// The controller: the reference MPC, the paper's baseline or the generated module.
        #[arg(long, value_enum, default_value_t = controllers::ControllerKind::Reference)]
        controller: controllers::ControllerKind,
        /// The controller's maximum tension, N (the plant is unchanged).
        #[arg(long)]
        tension_max: Option<f64>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Write pose.svg, errors.svg and tensions.svg into this directory.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// The plant: exact (the description itself), realistic (delay,
        /// drives, creep, pulleys, load-pin bias and filter, model error:
        /// FIDELITY.md) or both. Default: both for the experiments, exact
        /// for a --scenario or --trajectory.
        #[arg(long, value_enum)]
        fidelity: Option<plants::Fidelity>,
    },
    /// Run the closed-loop fault campaign (sensor failures, model errors, leaving the workspace).
    Faults {
        /// Robot description file (YAML).
        robot: PathBuf,
        /// Run this case only.
        #[arg(long)]
        only: Option<String>,
        /// The controller: the generated DriveLoop (as on the robot) or the reference MPC.
        #[arg(long, value_enum, default_value_t = controllers::FaultController::Generated)]
        controller: controllers::FaultController,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Time the generated step and QP against the reference, Clarabel and OSQP on a recorded run.
    Bench {
        /// Robot description file (YAML).
        #[arg(default_value = "robots/hrpcable.yaml")]
        robot: PathBuf,
        /// Seconds of pick-and-place to record.
        #[arg(long, default_value_t = 33.0)]
        seconds: f64,
        /// Replays of the recording per contender (the slow reference ones replay a fifth as often).
        #[arg(long, default_value_t = 5)]
        passes: usize,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
        /// Count the generated step's instructions with valgrind's callgrind instead.
        #[arg(long)]
        instructions: bool,
        /// With --instructions: count only the generated QP solver's, per recorded QP (each from its recorded warm start).
        #[arg(long, requires = "instructions")]
        qp: bool,
    },
    /// What the generated controller costs on a microcontroller: .text, stack, state, instructions per period.
    Report {
        /// Robot description file (YAML).
        robot: PathBuf,
        /// Cut each recorded run to this long, s (by default whole runs).
        #[arg(long, value_parser = positive_seconds)]
        seconds: Option<f64>,
        /// Skip the instruction counts (they need valgrind and a host build).
        #[arg(long)]
        no_instructions: bool,
        /// The core the embedded build is for (`-C target-cpu`): cortex-m7 has f64 in hardware, cortex-m4 emulates it.
        #[arg(long, default_value = "cortex-m7", value_parser = ["cortex-m7", "cortex-m4"])]
        cpu: String,
        /// The embedded build's opt-level.
        #[arg(long, default_value = "3", value_parser = ["0", "1", "2", "3", "s", "z"])]
        opt_level: String,
        /// Where the probe crate is built (default target/cdpr-report).
        #[arg(long)]
        scratch: Option<PathBuf>,
        /// One JSON object instead of the text.
        #[arg(long)]
        json: bool,
    },
    /// The replay `cdpr bench --instructions` runs under callgrind.
    #[command(hide = true)]
    BenchReplay {
        robot: PathBuf,
        #[arg(long, default_value_t = 33.0)]
        seconds: f64,
        /// Solve the recorded QPs instead of replaying the steps.
        #[arg(long)]
        qp: bool,
        /// Replay (or solve) the recording this many times (for `perf stat`/`perf record`, which count cycles).
        #[arg(long, default_value_t = 1)]
        repeat: usize,
    },
    /// Search the derived tuning's constants against the loop's margin and the robot's own experiments; print the YAML found.
    Tune {
        /// Robot description file (YAML).
        robot: PathBuf,
        /// Most tunings to try (each is two simulated runs).
        #[arg(long, default_value_t = 24)]
        evaluations: usize,
    },
    /// The wrench-feasible workspace: reach from home, how the experiments are sized, SVG slices.
    Workspace {
        /// Robot description file (YAML).
        robot: PathBuf,
        /// Write workspace_xy.svg (and xz, yz for spatial robots) into this directory.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Show the kinematics, the tension distribution and the MPC's QP at one pose.
    Inspect {
        /// Robot description file (YAML).
        robot: PathBuf,
        /// Pose: x,y,z,roll,pitch,yaw (m, rad), or x,y,angle for planar robots. Default: home.
        #[arg(long, allow_hyphen_values = true)]
        pose: Option<String>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// A path as messages show it (control characters escaped).
pub fn shown(path: &std::path::Path) -> String {
    cdpr_description::diagnostics::shown_file_name(&path.display().to_string())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout, usage errors to stderr; neither may panic.
            let code = if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
            let text = e.render();
            if e.use_stderr() {
                errln!("{}", text.to_string().trim_end());
            } else {
                outln!("{}", text.to_string().trim_end());
            }
            return out::finish(code);
        }
    };
    let code = match cli.command {
        Command::Check {
            robots,
            no_stability,
            stability: _,
        } => check::run(&robots, !no_stability),
        Command::Tune { robot, evaluations } => tune::run(&robot, evaluations.min(1000)),
        Command::Workspace { robot, plot } => workspace::run(&robot, plot.as_deref()),
        Command::Generate { robot, output } => generate::generate(&robot, output.as_deref()),
        Command::Regen { root, check } => generate::regen(&root, check),
        Command::Bench {
            robot,
            seconds,
            passes,
            json,
            instructions,
            qp,
        } => bench::run(&bench::Options {
            robot: &robot,
            seconds,
            passes,
            json,
            instructions,
            qp,
        }),
        Command::BenchReplay {
            robot,
            seconds,
            qp,
            repeat,
        } => bench::replay(&robot, seconds, qp, repeat),
        Command::Report {
            robot,
            seconds,
            no_instructions,
            cpu,
            opt_level,
            scratch,
            json,
        } => resources::run(&resources::Options {
            robot: &robot,
            seconds,
            instructions: !no_instructions,
            cpu: &cpu,
            opt_level: &opt_level,
            scratch: scratch.as_deref(),
            json,
        }),
        Command::Faults {
            robot,
            only,
            controller,
            json,
        } => faults::run(&robot, only.as_deref(), controller, json),
        Command::Inspect { robot, pose, json } => inspect::run(&robot, pose.as_deref(), json),
        Command::Simulate {
            robot,
            scenario,
            trajectory,
            plant,
            controller,
            tension_max,
            json,
            plot,
            fidelity,
        } => simulate::run_simulation(&simulate::Options {
            robot: &robot,
            scenario: scenario.as_deref(),
            trajectory: trajectory.as_deref(),
            plant: plant.as_deref(),
            controller,
            tension_max,
            json,
            plot: plot.as_deref(),
            fidelity,
        }),
    };
    out::finish(code)
}

/// Load a description or print its problems; None means "exit with failure".
pub fn load(path: &std::path::Path) -> Option<cdpr_codegen::Checked> {
    report(path, cdpr_codegen::check_file(path))
}

/// The plant description at `path` laid over the controller's at `base`, or None with the problems printed.
pub fn load_plant(path: &std::path::Path, base: &std::path::Path) -> Option<cdpr_codegen::Checked> {
    let read = |p: &std::path::Path| {
        let shown = p.display().to_string();
        cdpr_codegen::read_description(p, &shown).map(|bytes| (shown, bytes))
    };
    let checked = read(path).and_then(|(shown, bytes)| {
        let (base_shown, base_bytes) = read(base)?;
        cdpr_description::check_plant_source(&shown, &bytes, &base_shown, &base_bytes)
    });
    if let Err(diagnostics) = &checked {
        // The problems may be in the plant file or in the description under it.
        errln!("{diagnostics}");
        errln!(
            "error: the plant {} laid over {} has {} problem{}",
            shown(path),
            shown(base),
            diagnostics.len(),
            if diagnostics.len() == 1 { "" } else { "s" }
        );
        return None;
    }
    report(path, checked)
}

fn report(
    path: &std::path::Path,
    checked: Result<cdpr_codegen::Checked, cdpr_codegen::Diagnostics>,
) -> Option<cdpr_codegen::Checked> {
    match checked {
        Ok(checked) => Some(checked),
        Err(diagnostics) => {
            errln!("{diagnostics}");
            let count = diagnostics.len();
            errln!(
                "error: {} has {count} problem{}",
                shown(path),
                if count == 1 { "" } else { "s" }
            );
            None
        }
    }
}

/// A duration in seconds: finite and above zero.
fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "`{text}` is not a duration; expected seconds, a number > 0"
        )),
    }
}
