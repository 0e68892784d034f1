//! The `cdpr` binary as a user runs it: check, inspect, regen, faults,
//! bench and report (simulate: `simulate.rs`).

mod common;

use common::cdpr;
use serde_json::Value;
use std::process::Command;

#[test]
fn check_summarises_every_bundled_robot() {
    let (code, out, err) = cdpr(&[
        "check",
        "robots/hrpcable.yaml",
        "robots/planar4.yaml",
        "robots/spatial7.yaml",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("robots/hrpcable.yaml: ok"), "{out}");
    assert!(
        out.contains("hrpcable (spatial, n = 6 DOF, m = 8 cables, redundancy 2)"),
        "{out}"
    );
    assert!(out.contains("h_p = 6, h_c = 3, dt = 0.01 s"), "{out}");
    assert!(
        out.contains("24 variables (m·h_c), 48 bounds, tensions in [100, 400] N"),
        "{out}"
    );
    assert!(
        out.contains("planar4 (planar, n = 3 DOF, m = 4 cables, redundancy 1)"),
        "{out}"
    );
    assert!(
        out.contains("spatial7 (spatial, n = 6 DOF, m = 7 cables, redundancy 1)"),
        "{out}"
    );
    assert!(out.contains("tension margin"), "{out}");
    // The closed loop is analysed by default, and all three are stable:
    // planar4 and spatial7 well damped; HRPCable, whose description declares
    // 12 ms of actuation delay and a 10.6 ms load-pin filter, stable but
    // lightly damped at some pose (FIDELITY.md), which is a warning.
    assert_eq!(out.matches("  stability ρ = ").count(), 3, "{out}");
    assert!(!err.contains("error"), "{err}");
    for line in err.lines().filter(|l| l.contains("warning")) {
        assert!(
            line.starts_with("robots/hrpcable.yaml: warning: the closed loop linearised without bounds is lightly damped"),
            "{err}"
        );
    }
}

/// A layout whose cables barely see the platform's yaw: `cdpr check` says
/// which DOF, its gain and what the derived weights do about it; a robot
/// whose cables see every DOF gets no such line.
#[test]
fn check_names_a_weakly_seen_dof() {
    let (code, out, err) = cdpr(&[
        "check",
        "--no-stability",
        "tests/layouts/radial_box.yaml",
        "robots/hrpcable.yaml",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.matches("  weakly seen ").count(), 1, "{out}");
    assert!(
        out.contains("  weakly seen yaw: G = 426 N of command per newton of misread tension (limit 64), so its weights are 2.26 % of the authority's"),
        "{out}"
    );
}

/// kntu_planar from its core fields sampled every `dt` s, written into
/// `dir` as `name`; its path.
fn kntu_planar_at(dir: &std::path::Path, name: &str, dt: &str) -> String {
    kntu_planar_with(dir, name, &format!("  dt: {dt}\n"))
}

/// kntu_planar from its core fields with the `mpc` section `mpc` (its lines).
fn kntu_planar_with(dir: &std::path::Path, name: &str, mpc: &str) -> String {
    std::fs::create_dir_all(dir).unwrap();
    let layout = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/layouts/kntu_planar.yaml"
    ))
    .unwrap();
    let file = dir.join(name);
    std::fs::write(&file, layout + "\nmpc:\n" + mpc).unwrap();
    file.to_string_lossy().into_owned()
}

/// Another sampling than the derivation's constants were measured at, with
/// values derived: `cdpr check` says how they apply. Faster, the moves are
/// blocked to 10 ms (and the loop is then well damped at every pose); with
/// one move per period, or slower, the formulas are per period; with its
/// weights and gains given (gantry8 at 20 ms) or at 10 ms it says nothing.
#[test]
fn check_says_when_the_derived_tuning_is_used_at_another_sampling_time() {
    let dir = std::env::temp_dir().join(format!("cdpr-cli-dt-{}", std::process::id()));
    let (fast, unblocked, slow, default) = (
        kntu_planar_at(&dir, "fast.yaml", "0.002"),
        kntu_planar_with(&dir, "unblocked.yaml", "  dt: 0.002\n  move_blocking: 1\n"),
        kntu_planar_at(&dir, "slow.yaml", "0.02"),
        kntu_planar_at(&dir, "default.yaml", "0.01"),
    );
    let (code, out, err) = cdpr(&[
        "check",
        "--no-stability",
        &fast,
        &unblocked,
        &slow,
        &default,
        "robots/hrpcable.yaml",
        "robots/gantry8.yaml",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.matches("  sampling  ").count(), 3, "{out}");
    assert!(
        out.contains("  horizons  h_p = 30, h_c = 3, dt = 0.002 s, each of the first h_c − 1 moves held 5 periods")
            && out.contains("      move_blocking: 5\n"),
        "{out}"
    );
    assert!(
        out.contains("  sampling  dt = 0.002 s, the derivation's constants measured with moves of 0.01 s: each control move is held 5 periods, so mpc.weights.state, tension_loop.kp, tension_loop.ki are derived at the design period 0.01 s, where the constants were measured"),
        "{out}"
    );
    assert!(
        out.contains("  sampling  dt = 0.002 s, the derivation's constants measured with moves of 0.01 s: one control move per period, so mpc.weights.state, tension_loop.kp, tension_loop.ki derived per period of 0.002 s give a loop faster in seconds: at 2 ms 7 of the 8 layouts of tests/layouts/ are unstable with them (without mpc.move_blocking and mpc.prediction_horizon the moves would be 5 periods, 10 ms long)"),
        "{out}"
    );
    assert!(
        out.contains("  sampling  dt = 0.02 s, the derivation's constants measured with moves of 0.01 s: mpc.weights.state, tension_loop.kp, tension_loop.ki derived per period of 0.02 s: at 20 ms 7 of the 8 layouts of tests/layouts/ are stable with them"),
        "{out}"
    );
    // Blocked, the derived tuning at 2 ms is stable at every pose (one move per period it is unstable: the tune test below).
    let (code, out, err) = cdpr(&["check", &fast]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(!err.contains("error"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `cdpr tune` climbs out of an unstable derived tuning: kntu_planar from
/// its core fields at 2 ms with one control move per period is unstable
/// (`cdpr check`: no single change makes it sound); the search, ranking
/// unsound tunings by how far they are from sound, finds one that meets
/// every figure (exit 0) and is well damped at every pose `cdpr check`
/// holds, and says so.
#[test]
fn tune_finds_a_sound_tuning_where_the_derived_one_is_unstable() {
    let dir = std::env::temp_dir().join(format!("cdpr-cli-tune-{}", std::process::id()));
    let path = kntu_planar_with(&dir, "fast.yaml", "  dt: 0.002\n  move_blocking: 1\n");
    // No search: the derived tuning judged and reported as it is.
    let (code, out, err) = cdpr(&["tune", &path, "--evaluations", "1"]);
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(out.contains("  1 tunings tried ("), "{out}");
    assert!(err.contains("no tuning tried is well damped"), "{err}");
    let (code, out, err) = cdpr(&["tune", &path, "--evaluations", "24"]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("(not well damped)   score inf"), "{out}");
    assert!(out.contains("not yet well damped"), "{out}");
    let found = out
        .lines()
        .find(|l| l.starts_with("  the tuning found, checked at 7 poses: "))
        .unwrap_or_else(|| panic!("{out}"));
    assert!(!found.contains("not well damped"), "{found}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A tension loop ten times a deadbeat step: `cdpr check` calls the loop
/// unstable, says at which pose and what would fix it, and fails; with
/// `--no-stability` the same file passes.
#[test]
fn check_fails_on_an_unstable_loop() {
    let dir = std::env::temp_dir().join(format!("cdpr-cli-unstable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("fast_loop.yaml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/planar4.yaml"
    ))
    .unwrap()
        + "tension_loop:\n  kp: 0.05\n";
    std::fs::write(&file, text).unwrap();
    let path = file.to_string_lossy().into_owned();
    let (code, out, err) = cdpr(&["check", &path]);
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(out.contains(&format!("{path}: ok")), "{out}");
    assert!(
        err.contains(&format!(
            "{path}: error: the closed loop linearised without bounds is unstable holding ["
        )),
        "{err}"
    );
    assert!(err.contains("would fix it: tension_loop.kp: "), "{err}");
    let (code, out, err) = cdpr(&["check", "--no-stability", &path]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("stability"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A residual limit no measured lengths meet (1e-9 m: the stretch alone
/// leaves more): the step fails forward kinematics every period and holds.
/// `cdpr check` says that, at home, instead of calling the open loop it
/// then sees a controller's mode, and fails.
#[test]
fn check_says_when_the_step_fails_every_period() {
    let dir = std::env::temp_dir().join(format!("cdpr-cli-holding-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("strict_residual.yaml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/planar4.yaml"
    ))
    .unwrap()
        + "forward_kinematics:\n  residual_limit: 1.0e-9\n";
    std::fs::write(&file, text).unwrap();
    let path = file.to_string_lossy().into_owned();
    let (code, out, err) = cdpr(&["check", &path]);
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(
        out.contains("at home; worst of 7 workspace poses: ρ = inf")
            && out.contains("the controller's step fails there (ForwardKinematicsFailed in 10 of the last 10 periods)"),
        "{out}"
    );
    assert!(err.contains(&format!("{path}: error: ")), "{err}");
    assert!(!err.contains("would fix it"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn check_reports_every_problem_and_fails() {
    let dir = std::env::temp_dir().join(format!("cdpr-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.yaml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/planar4.yaml"
    ))
    .unwrap()
    .replace("mass: 5.0", "mass: -5.0")
    .replace("dt: 0.01", "dt: zero");
    std::fs::write(&bad, text).unwrap();
    let path = bad.to_string_lossy().into_owned();
    let (code, out, err) = cdpr(&["check", &path]);
    assert_eq!(code, 1);
    assert_eq!(out, "");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(
        lines,
        [
            format!("{path}:8:9: error: `platform.mass` is -5; expected the platform mass in kg, a number > 0"),
            format!("{path}:19:7: error: `mpc.dt` is `zero`, not a number; expected the MPC sampling time in s, a number > 0 (default 0.01)"),
            format!("error: {path} has 2 problems"),
        ]
    );
    let (code, _, err) = cdpr(&["check", "does/not/exist.yaml"]);
    assert_eq!(code, 1);
    assert!(
        err.starts_with("does/not/exist.yaml:1:1: error: cannot read the file"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn inspect_json_is_self_consistent() {
    let (code, out, err) = cdpr(&[
        "inspect",
        "robots/hrpcable.yaml",
        "--pose",
        "0.5,-0.2,1.1,0.05,-0.03,0.1",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("one JSON object");
    let lengths = vector(&v["cable_lengths"]);
    assert_eq!(lengths.len(), 8);
    assert!(lengths.iter().all(|l| *l > 3.0 && *l < 6.0), "{lengths:?}");
    let w = matrix(&v["wrench_matrix"]);
    assert_eq!((w.len(), w[0].len()), (6, 8));
    // W τ balances gravity: W τ = −g = [0, 0, m g, 0, 0, 0] for c = 0.
    let tau = vector(&v["tension_distribution"]);
    for (i, row) in w.iter().enumerate() {
        let f: f64 = row.iter().zip(&tau).map(|(a, b)| a * b).sum();
        let expected = if i == 2 { 23.0305 * 9.81 } else { 0.0 };
        assert!((f - expected).abs() < 1e-5, "row {i}: {f} vs {expected}");
    }
    assert!(tau
        .iter()
        .all(|t| (100.0 - 1e-9..=400.0 + 1e-9).contains(t)));
    let qp = &v["qp"];
    let h = matrix(&qp["hessian"]);
    let d = vector(&qp["gradient"]);
    let (lo, hi, u) = (
        vector(&qp["lower"]),
        vector(&qp["upper"]),
        vector(&qp["solution"]),
    );
    assert_eq!(h.len(), 24);
    for i in 0..24 {
        for j in 0..24 {
            assert!((h[i][j] - h[j][i]).abs() <= 1e-12 * h[i][i].abs().max(1.0));
        }
        assert!(lo[i] <= u[i] && u[i] <= hi[i]);
        // KKT, recomputed from the printed numbers.
        let g: f64 = h[i].iter().zip(&u).map(|(a, b)| a * b).sum::<f64>() + d[i];
        let scale = d.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        if u[i] > lo[i] && u[i] < hi[i] {
            assert!(g.abs() < 1e-8 * scale, "free variable {i} has gradient {g}");
        }
    }
    assert_eq!(qp["status"], "Optimal");
}

#[test]
fn inspect_reports_infeasible_poses_and_bad_poses() {
    let (code, out, _) = cdpr(&[
        "inspect",
        "robots/hrpcable.yaml",
        "--pose",
        "0,0,2.5,0,0,0",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["tension_distribution"].is_null());
    assert!(v["tension_margin"].as_f64().unwrap() < 0.0);

    let (code, out, _) = cdpr(&["inspect", "robots/planar4.yaml"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("planar4 at pose [0.000000, 0.000000, 0.000000]"),
        "{out}"
    );
    assert!(out.contains("tension distribution (N)"), "{out}");

    let (code, _, err) = cdpr(&["inspect", "robots/planar4.yaml", "--pose", "1,2"]);
    assert_eq!(code, 1);
    assert_eq!(
        err.trim(),
        "error: --pose `1,2` is not a pose of this planar robot; expected 3 finite numbers within ±1e4: x,y,angle (m, rad)"
    );
}

/// Adding a robot the way a user does: a YAML file in robots/, then `cdpr regen`.
/// Removing one removes its module. `--check` names what is out of date.
#[test]
fn regen_follows_the_descriptions_in_robots() {
    let root = std::env::temp_dir().join(format!("cdpr-regen-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("robots")).unwrap();
    let repo = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let planar = std::fs::read_to_string(format!("{repo}/robots/planar4.yaml")).unwrap();
    std::fs::write(root.join("robots/planar4.yaml"), &planar).unwrap();
    // A new layout: the same robot with a fifth cable and another name.
    let fifth = planar.replace("name: planar4", "name: planar5").replace(
        "cables:\n",
        "cables:\n  - { frame: [0.0, 1.5], platform: [0.0, 0.15] }\n",
    );
    std::fs::write(root.join("robots/planar5.yaml"), &fifth).unwrap();
    let root_arg = root.to_str().unwrap();

    let (code, out, err) = cdpr(&["regen", "--root", root_arg]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("wrote generated/src/planar5.rs"), "{out}");
    let module = std::fs::read_to_string(root.join("generated/src/planar5.rs")).unwrap();
    assert!(module.starts_with("// @generated by cdpr-codegen from robots/planar5.yaml"));
    assert!(module.contains("pub const CABLES: usize = 5;"), "{module}");
    let lib = std::fs::read_to_string(root.join("generated/src/lib.rs")).unwrap();
    assert!(lib.contains("pub mod planar5;") && lib.contains("pub mod planar4;"));
    let (code, out, _) = cdpr(&["regen", "--root", root_arg, "--check"]);
    assert_eq!(code, 0, "{out}");
    // A second run writes nothing.
    let (_, out, _) = cdpr(&["regen", "--root", root_arg]);
    assert!(out.contains("0 rewritten"), "{out}");

    std::fs::remove_file(root.join("robots/planar5.yaml")).unwrap();
    let (code, _, err) = cdpr(&["regen", "--root", root_arg, "--check"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("generated/src/planar5.rs is out of date"),
        "{err}"
    );
    assert!(err.contains("run `cdpr regen`"), "{err}");
    let (code, out, err) = cdpr(&["regen", "--root", root_arg]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("removed generated/src/planar5.rs"), "{out}");
    assert!(!root.join("generated/src/planar5.rs").exists());
    let _ = std::fs::remove_dir_all(&root);
}

/// The fault campaign from the command line: every case, its reaction, and
/// the worst QP iteration count and step time against the cap.
#[test]
fn faults_runs_the_campaign() {
    let (code, out, err) = cdpr(&["faults", "robots/hrpcable.yaml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 11, "{out}");
    for c in cases {
        assert_eq!(c["tension_limit_violations"], 0, "{c}");
        assert_eq!(c["under_control"], true, "{c}");
    }
    let failed = cases
        .iter()
        .find(|c| c["case"] == "load-pin-fails")
        .unwrap();
    assert!(failed["stopped_at_s"].as_f64().unwrap() > 8.0);
    assert!(v["worst_qp_iterations"].as_u64().unwrap() <= v["qp_max_iterations"].as_u64().unwrap());
    assert!(v["worst_step_time_ns"].as_u64().unwrap() > 0);
    let (code, out, _) = cdpr(&["faults", "robots/hrpcable.yaml", "--only", "nominal"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("| nominal |") && out.contains("worst QP iterations"),
        "{out}"
    );
    let (code, _, err) = cdpr(&["faults", "robots/hrpcable.yaml", "--only", "nope"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("unknown fault case `nope`; expected one of nominal, noise-x10"),
        "{err}"
    );
}

/// `cdpr bench`: every contender timed on the same recorded inputs, with the
/// keys the benchmarks are read by.
#[test]
fn bench_reports_every_contender() {
    let (code, out, err) = cdpr(&[
        "bench",
        "robots/planar4.yaml",
        "--seconds",
        "1",
        "--passes",
        "1",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    for k in [
        "generated_step",
        "reference_step",
        "generated_qp",
        "reference_qp",
        "clarabel_qp",
        "osqp_qp",
        "daqp_warm_qp",
        "daqp_cold_qp",
    ] {
        for s in ["median", "p99", "max"] {
            assert!(
                v.get(format!("{k}_ns_{s}")).is_some(),
                "no {k}_ns_{s} in {out}"
            );
        }
    }
    assert_eq!(v["steps"], 100);
    assert!(v["generated_step_ns_median"].as_f64().unwrap() > 0.0);
    // What timing itself costs, which every figure includes once.
    assert!(
        v["timer_ns_median"].as_f64().unwrap() < v["generated_step_ns_median"].as_f64().unwrap()
    );
    assert!(v["qp_iterations_max"].as_u64().unwrap() >= 1);
    // Every solver reached the exact optimum to within what it promises.
    assert!(
        v["generated_qp_max_error_n"].as_f64().unwrap() < 1e-6,
        "{out}"
    );
    assert!(
        v["reference_qp_max_error_n"].as_f64().unwrap() < 1e-6,
        "{out}"
    );
    assert!(
        v["clarabel_qp_max_error_n"].as_f64().unwrap() < 1e-2,
        "{out}"
    );
}

/// `cdpr report` on a layout the repository does not ship: the embedded
/// build's sizes, stack bounds and state, and callgrind's counts per period.
#[test]
fn report_gives_the_microcontroller_costs_of_a_new_robot() {
    let scratch = concat!(env!("CARGO_MANIFEST_DIR"), "/../target/cdpr-report-test");
    let (code, out, err) = cdpr(&[
        "report",
        "tests/layouts/kntu_planar.yaml",
        "--seconds",
        "1",
        "--scratch",
        scratch,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("one JSON object");
    assert_eq!(v["robot"], "kntu_planar");
    if has_embedded_target() {
        let m = &v["machine_code"];
        check_machine_code(m);
        check_linked_sizes(scratch, m);
    } else {
        assert!(
            err.contains("rustup target add thumbv7em-none-eabihf"),
            "{err}"
        );
    }
    let counts = &v["instructions"];
    for which in ["step", "cycle"] {
        let c = &counts[which];
        let (typical, worst) = (c["typical"].as_u64().unwrap(), c["worst"].as_u64().unwrap());
        assert!(typical > 1_000 && worst >= typical, "{counts}");
        assert!(c["periods"].as_u64().unwrap() >= 100, "{counts}");
    }
    // Every scenario and every fault case is replayed.
    assert_eq!(counts["step"]["runs"], 4, "{counts}");
    assert_eq!(counts["cycle"]["runs"], 11, "{counts}");
}

/// Whether rustup has the Cortex-M standard library here.
fn has_embedded_target() -> bool {
    Command::new("rustc")
        .args([
            "--print",
            "target-libdir",
            "--target",
            "thumbv7em-none-eabihf",
        ])
        .output()
        .ok()
        .and_then(|o| std::fs::read_dir(String::from_utf8_lossy(&o.stdout).trim()).ok())
        .is_some_and(|mut d| {
            d.any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("libcore-")))
        })
}

/// The embedded build's sizes, stack bounds (their paths add up), state and
/// (no) panics, as `cdpr report --json` gives them.
fn check_machine_code(m: &Value) {
    let text = m["text_bytes"].as_u64().unwrap();
    let step_text = m["text_step_bytes"].as_u64().unwrap();
    assert!((8 * 1024..2 * 1024 * 1024).contains(&text), "{m}");
    assert!(step_text > 0 && step_text <= text, "{m}");
    for which in ["stack_step", "stack_cycle"] {
        let bytes = m[which]["bytes"]
            .as_u64()
            .unwrap_or_else(|| panic!("{which} not bounded: {m}"));
        assert!((256..256 * 1024).contains(&bytes), "{m}");
        // The deepest path starts at the entry and its frames add up.
        let path = m[which]["path"].as_array().unwrap();
        let sum: u64 = path.iter().map(|p| p[1].as_u64().unwrap()).sum();
        assert_eq!(sum, bytes, "{m}");
    }
    // The cycle runs the step, so it is at least as deep.
    assert!(
        m["stack_cycle"]["bytes"].as_u64() >= m["stack_step"]["bytes"].as_u64(),
        "{m}"
    );
    assert!(m["panicking"].as_array().unwrap().is_empty(), "{m}");
    assert!(
        m["drive_loop_bytes"].as_u64() > m["controller_bytes"].as_u64(),
        "{m}"
    );
}

/// The kept bytes are what the linker keeps: the probe linked with rust-lld
/// --gc-sections from the same entries has the sizes the report gives.
fn check_linked_sizes(scratch: &str, m: &Value) {
    let text = m["text_bytes"].as_u64().unwrap();
    let sysroot = Command::new("rustc")
        .args(["--print", "sysroot"])
        .output()
        .unwrap();
    let sysroot = String::from_utf8_lossy(&sysroot.stdout).trim().to_string();
    let host = Command::new("rustc")
        .args(["--print", "host-tuple"])
        .output()
        .unwrap();
    let lld = format!(
        "{sysroot}/lib/rustlib/{}/bin/rust-lld",
        String::from_utf8_lossy(&host.stdout).trim()
    );
    let archive = format!(
        "{scratch}/kntu_planar/target/thumbv7em-none-eabihf/release/libcdpr_report_probe.a"
    );
    let elf = format!("{scratch}/kntu_planar/linked.elf");
    let linked = Command::new(&lld)
        .args([
            "-flavor",
            "gnu",
            "--gc-sections",
            "--entry=cdpr_report_step",
        ])
        .args(["-u", "cdpr_report_cycle", "-u", "cdpr_report_calibrate"])
        .args(["-u", "cdpr_report_set_tension_limits", &archive, "-o", &elf])
        .output()
        .expect("rust-lld runs");
    assert!(
        linked.status.success(),
        "{}",
        String::from_utf8_lossy(&linked.stderr)
    );
    let bytes = std::fs::read(&elf).unwrap();
    let file = object::File::parse(&*bytes).unwrap();
    use object::{Object, ObjectSection};
    let size = |name: &str| file.section_by_name(name).map_or(0, |s| s.size());
    // The linker adds only alignment padding between sections.
    let linked = size(".text");
    assert!(
        linked >= text && linked - text <= text / 200,
        "linked {linked}: {m}"
    );
    let read_only = m["read_only_bytes"].as_u64().unwrap();
    assert!(
        (read_only..=read_only + 64).contains(&size(".rodata")),
        "{m}"
    );
}
