//! The whole accepted range, end to end: random descriptions built from the
//! bundled layouts, scaled and perturbed, with every physical value drawn
//! across the range [`cdpr_description::limits`] accepts and pushed to its ends
//! (tiny and huge masses, stiffness, sampling times, tension limits,
//! weights). Each one is either
//!
//! - rejected, every problem located inside the file (`FILE:LINE:COL`), or
//! - accepted: its controller is generated, a batch of the generated
//!   modules compiles in one scratch `no_std` crate, and a closed-loop run of
//!   the reference controller on the simulated plant ends, converged or
//!   reported as diverged, within its step bound, every commanded tension
//!   finite and inside the limits.

use cdpr_description::limits;
use cdpr_reference::controller::Controller;
use cdpr_reference::robot::{Motion, Robot};
use cdpr_simulator::closed_loop::{run_for, steps_of};
use cdpr_simulator::{Plant, PlantParams, Segment, Trajectory};
use cdpr_tests::{bundled_robots, cargo, rng, root};
use rand::rngs::StdRng;
use rand::Rng;
use std::fmt::Write;

/// Descriptions tried per run.
const CASES: usize = 48;
/// Accepted ones whose modules are compiled (compiling is what costs).
const COMPILED: usize = 6;
/// Control periods simulated per accepted description.
const SIMULATED_STEPS: usize = 30;

/// log-uniform in [lo, hi].
fn log_uniform(rng: &mut StdRng, lo: f64, hi: f64) -> f64 {
    (rng.random_range(lo.ln()..=hi.ln())).exp().clamp(lo, hi)
}

/// A value of the field at `path`: one of its two ends, or log-uniform inside.
fn across(rng: &mut StdRng, path: &str, lo: f64, hi: f64) -> f64 {
    let limit = limits::of(path).expect("a field with limits");
    let (lo, hi) = (lo.max(limit.min).max(1e-300), hi.min(limit.max));
    match rng.random_range(0..8) {
        0 => lo,
        1 => hi,
        _ => log_uniform(rng, lo, hi),
    }
}

fn list(values: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = values.into_iter().map(|v| format!("{v:e}")).collect();
    format!("[{}]", items.join(", "))
}

fn point(robot: &Robot, p: &nalgebra::Vector3<f64>, scale: f64) -> String {
    let dim = robot.motion.point_dim();
    list((0..dim).map(|i| p[i] * scale))
}

/// `INDENT NAME: value` with the value drawn [`across`] the field at `path`.
fn field(y: &mut String, rng: &mut StdRng, name: &str, path: &str, lo: f64, hi: f64) {
    writeln!(y, "{name}: {:e}", across(rng, path, lo, hi)).unwrap();
}

/// One random description from a bundled layout, as YAML text.
fn description(rng: &mut StdRng, case: usize, base: &Robot) -> String {
    let n = base.dof();
    let scale = log_uniform(rng, 0.02, 200.0);
    let mass = across(rng, "platform.mass", 1e-3, 1e5);
    let g = 9.81;
    // Limits around what holding the mass takes, sometimes too tight (rejected).
    let weight_share = mass * g / base.cable_count() as f64;
    let tension_max = (weight_share * log_uniform(rng, 0.5, 200.0)).clamp(1e-3, 1e7);
    let tension_min = match rng.random_range(0..4) {
        0 => 0.0,
        _ => tension_max * rng.random_range(0.0..0.4),
    };
    let dt = across(rng, "mpc.dt", 1e-5, 10.0);
    let hp = rng.random_range(1..=8);
    let hc = rng.random_range(1..=hp).min(128 / base.cable_count());
    let mut y = String::new();
    write_platform(&mut y, rng, case, base, scale, mass);
    writeln!(
        y,
        "tension: {{ min: {tension_min:e}, max: {tension_max:e} }}"
    )
    .unwrap();
    let home: Vec<f64> = (0..n)
        .map(|i| {
            if i < base.motion.point_dim() {
                base.home[i] * scale
            } else {
                base.home[i]
            }
        })
        .collect();
    writeln!(y, "home: {}", list(home)).unwrap();
    write_mpc(&mut y, rng, n, dt, (hp, hc));
    write_drives(&mut y, rng);
    write_loop_and_plant(&mut y, rng, dt);
    y
}

/// Name, motion, gravity (sometimes far off), the platform scaled by
/// `scale` with its principal moments spread, and the jittered cables.
fn write_platform(
    y: &mut String,
    rng: &mut StdRng,
    case: usize,
    base: &Robot,
    scale: f64,
    mass: f64,
) {
    writeln!(y, "name: extreme_{case}").unwrap();
    writeln!(y, "motion: {}", base.motion.name()).unwrap();
    let gravity = if rng.random_range(0..6) == 0 {
        (0..3)
            .map(|_| rng.random_range(-1e3..1e3))
            .collect::<Vec<_>>()
    } else {
        base.gravity.iter().copied().collect()
    };
    writeln!(
        y,
        "gravity: {}",
        list(gravity.into_iter().take(base.motion.point_dim()))
    )
    .unwrap();
    // Inertia of the scaled platform, its principal moments spread by up to 10x.
    let size = scale * 0.2;
    let moment =
        |rng: &mut StdRng| (mass * size * size / 6.0 * log_uniform(rng, 0.3, 3.0)).clamp(1e-9, 1e7);
    writeln!(y, "platform:").unwrap();
    writeln!(y, "  mass: {mass:e}").unwrap();
    match base.motion {
        Motion::Planar => writeln!(y, "  inertia: {:e}", moment(rng)).unwrap(),
        Motion::Spatial => writeln!(
            y,
            "  inertia: {}",
            list([moment(rng), moment(rng), moment(rng)])
        )
        .unwrap(),
    }
    writeln!(y, "cables:").unwrap();
    for c in &base.cables {
        let jitter = |rng: &mut StdRng| 1.0 + rng.random_range(-0.03..0.03);
        let frame = c.frame.map(|v| v * jitter(rng));
        let platform = c.platform.map(|v| v * jitter(rng));
        writeln!(
            y,
            "  - {{ frame: {}, platform: {} }}",
            point(base, &frame, scale),
            point(base, &platform, scale)
        )
        .unwrap();
    }
}

/// The MPC section: Δt, the horizons and weights drawn across their ranges.
fn write_mpc(y: &mut String, rng: &mut StdRng, n: usize, dt: f64, (hp, hc): (usize, usize)) {
    writeln!(y, "mpc:").unwrap();
    writeln!(y, "  dt: {dt:e}").unwrap();
    writeln!(y, "  prediction_horizon: {hp}").unwrap();
    writeln!(y, "  control_horizon: {hc}").unwrap();
    let state: Vec<f64> = (0..2 * n)
        .map(|_| match rng.random_range(0..5) {
            0 => 0.0,
            _ => across(rng, "mpc.weights.state", 1e-6, 1e12),
        })
        .collect();
    writeln!(y, "  weights:").unwrap();
    writeln!(y, "    state: {}", list(state)).unwrap();
    field(y, rng, "    tension", "mpc.weights.tension", 1e-9, 1e3);
    field(
        y,
        rng,
        "    tension_rate",
        "mpc.weights.tension_rate",
        1e-6,
        1e3,
    );
    if rng.random_range(0..2) == 0 {
        writeln!(y, "  disturbance_gain: {}", rng.random_range(0.0..=1.0)).unwrap();
    }
}

/// The drives section, the cable model half of the time.
fn write_drives(y: &mut String, rng: &mut StdRng) {
    writeln!(y, "drives:").unwrap();
    field(y, rng, "  drum_radius", "drives.drum_radius", 1e-4, 10.0);
    field(y, rng, "  gear_ratio", "drives.gear_ratio", 1e-3, 1e4);
    field(
        y,
        rng,
        "  max_motor_velocity",
        "drives.max_motor_velocity",
        1e-3,
        1e5,
    );
    field(
        y,
        rng,
        "  fault_hold_time",
        "drives.fault_hold_time",
        1e-3,
        3600.0,
    );
    if rng.random_range(0..2) == 0 {
        field(
            y,
            rng,
            "  cable_stiffness",
            "drives.cable_stiffness",
            1.0,
            1e10,
        );
        if rng.random_range(0..2) == 0 {
            field(y, rng, "  cable_damping", "drives.cable_damping", 1e-6, 1e8);
        }
    }
}

/// The tension loop, the plant's stiffness and integration step, and
/// sometimes the loop kernels.
fn write_loop_and_plant(y: &mut String, rng: &mut StdRng, dt: f64) {
    writeln!(y, "tension_loop:").unwrap();
    field(y, rng, "  kp", "tension_loop.kp", 1e-9, 1e3);
    field(y, rng, "  ki", "tension_loop.ki", 1e-9, 1e4);
    writeln!(y, "plant:").unwrap();
    field(
        y,
        rng,
        "  cable_stiffness",
        "plant.cable_stiffness",
        1.0,
        1e10,
    );
    // The plant's step: at most dt, and at least dt/200 so a run stays cheap.
    let step = (dt / rng.random_range(1.0..200.0)).clamp(1e-7, dt);
    writeln!(y, "  integration_step: {step:e}").unwrap();
    if rng.random_range(0..3) == 0 {
        writeln!(y, "generator:\n  kernels: loops").unwrap();
    }
}

#[test]
fn accepted_range_is_rejected_with_a_location_or_generates_compiles_and_simulates() {
    let bases = bundled_robots();
    let mut rng = rng(0x00E7_17E3);
    let mut accepted: Vec<(String, String)> = Vec::new();
    let mut rejected = 0;
    for case in 0..CASES {
        let base = &bases[case % bases.len()].1;
        let text = description(&mut rng, case, base);
        let file = format!("extreme_{case}.yaml");
        let checked = match cdpr_codegen::check_source(&file, text.as_bytes()) {
            Ok(checked) => checked,
            Err(d) => {
                cdpr_fuzz_harness::assert_located(&d, &[(file.as_str(), text.as_bytes())]);
                rejected += 1;
                continue;
            }
        };
        let code = cdpr_codegen::generate_source(&file, text.as_bytes())
            .unwrap_or_else(|d| panic!("{file} accepted but not generated:\n{d}\n{text}"));
        let robot = checked.robot;
        // The closed loop on the plant it describes: it must end, within its bound.
        let params = PlantParams {
            cable_stiffness: checked.plant.cable_stiffness.unwrap_or(1e5),
            integration_step: checked.plant.integration_step.unwrap_or(robot.mpc.dt),
            ..PlantParams::default()
        };
        let mut plant = Plant::at_home(&robot, params);
        let duration = SIMULATED_STEPS as f64 * robot.mpc.dt;
        let hold = Trajectory {
            start: robot.home.clone(),
            segments: vec![Segment {
                to: robot.home.clone(),
                duration,
                dwell: 0.0,
            }],
            payload: vec![],
        };
        let mut controller = Controller::new(robot.clone());
        let samples = run_for(&mut controller, &robot, &mut plant, &hold, duration);
        assert!(samples.len() <= steps_of(duration, robot.mpc.dt));
        assert!(
            samples.len() == steps_of(duration, robot.mpc.dt) || plant.diverged().is_some(),
            "{file}: the run stopped after {} steps without diverging",
            samples.len()
        );
        for s in &samples {
            for &t in s.step.tension_setpoints.iter() {
                assert!(
                    t.is_finite() && t >= robot.tension_min - 1e-9 && t <= robot.tension_max + 1e-9,
                    "{file}: τ_d {t} outside [{}, {}]\n{text}",
                    robot.tension_min,
                    robot.tension_max
                );
            }
            assert!(s.step.motor_velocity_commands.iter().all(|v| v.is_finite()));
        }
        if accepted.len() < COMPILED {
            accepted.push((format!("extreme_{case}"), code));
        }
    }
    eprintln!(
        "{CASES} descriptions: {} accepted, {rejected} rejected",
        CASES - rejected
    );
    assert!(
        CASES - rejected >= CASES / 4,
        "only {} of {CASES} accepted: the generator explores too little of the accepted range",
        CASES - rejected
    );
    compile_batch(&accepted);
}

/// Every module in one scratch `no_std` crate, built once.
fn compile_batch(modules: &[(String, String)]) {
    let dir = root().join("target/extremes-batch");
    let _ = std::fs::remove_dir_all(dir.join("src"));
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::write(
        dir.join("Cargo.toml"),
        "[package]\nname = \"extremes_batch\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
         [dependencies]\nlibm = \"=0.2.16\"\n\n[workspace]\n",
    )
    .unwrap();
    let mut lib = String::from("#![no_std]\n");
    for (name, code) in modules {
        std::fs::write(dir.join(format!("src/{name}.rs")), code).unwrap();
        lib.push_str(&format!("pub mod {name} {{ include!(\"{name}.rs\"); }}\n"));
    }
    std::fs::write(dir.join("src/lib.rs"), lib).unwrap();
    let out = cargo()
        .args(["build", "--offline", "--quiet", "--manifest-path"])
        .arg(dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(dir.join("target"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "the batch of {} generated modules does not compile:\n{}",
        modules.len(),
        String::from_utf8_lossy(&out.stderr)
    );
}
