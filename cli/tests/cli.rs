//! The `cdpr` binary as a user runs it.

use serde_json::Value;
use std::process::Command;

fn cdpr(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cdpr"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("cdpr runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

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

/// `cdpr simulate --json` on a short trajectory file: the documented keys, and
/// the generated controller in the same loop as the reference.
#[test]
fn simulate_reports_its_metrics_as_json() {
    let dir = std::env::temp_dir().join(format!("cdpr-simulate-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trajectory = dir.join("short.yaml");
    std::fs::write(
        &trajectory,
        "start: [0, 0, 1.2, 0, 0, 0]\nsegments:\n  - to: [0.2, 0.1, 1.1, 0, 0, 0.05]\n    duration: 1.5\n    dwell: 0.5\npayload:\n  - { at: 1.0, mass: 2.0 }\n",
    )
    .unwrap();
    let traj = trajectory.to_str().unwrap();
    let mut results = Vec::new();
    for controller in ["reference", "generated", "baseline"] {
        let (code, out, err) = cdpr(&[
            "simulate",
            "robots/hrpcable.yaml",
            "--trajectory",
            traj,
            "--controller",
            controller,
            "--json",
        ]);
        assert_eq!(code, 0, "{controller}: {err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        for key in [
            "max_translation_error_m",
            "rms_translation_error_m",
            "max_estimated_translation_error_m",
            "max_orientation_error_deg",
            "rms_orientation_error_deg",
            "commanded_tension_min_n",
            "commanded_tension_max_n",
            "tension_limit_violations",
            "plant_tension_min_n",
            "plant_tension_max_n",
            "steps",
            "qp_iterations_max",
            "qp_not_converged",
        ] {
            assert!(v.get(key).is_some(), "{controller}: no `{key}` in {out}");
        }
        assert_eq!(v["steps"], 200);
        assert_eq!(v["tension_limit_violations"], 0, "{controller}");
        assert!(
            v["max_translation_error_m"].as_f64().unwrap() < 0.02,
            "{controller}: {out}"
        );
        results.push(v);
    }
    let gap = (results[0]["max_translation_error_m"].as_f64().unwrap()
        - results[1]["max_translation_error_m"].as_f64().unwrap())
    .abs();
    // Step by step they agree to rounding (tests/tests/generated.rs); 200
    // closed-loop steps through the disturbance estimate (a twist difference
    // over Δt) amplify that to micrometres, 1/100 of the error itself.
    assert!(
        gap < 1e-5,
        "reference and generated differ in closed loop by {gap}"
    );

    // Plots, and the errors a user meets.
    let plots = dir.join("plots");
    let (code, _, err) = cdpr(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--trajectory",
        traj,
        "--plot",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for file in ["pose.svg", "errors.svg", "tensions.svg"] {
        assert!(
            std::fs::metadata(plots.join(file)).unwrap().len() > 1000,
            "{file}"
        );
    }
    let (code, _, err) = cdpr(&["simulate", "robots/hrpcable.yaml", "--scenario", "nope"]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown scenario `nope`; expected one of pick-and-place, pick-and-place-reduced, payload, payload-step"), "{err}");
    let (code, _, err) = cdpr(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--scenario",
        "pick-and-place",
        "--controller",
        "generated",
        "--tension-max",
        "101",
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains(
            "the generated controller refused the tension limits [100, 101] N: CannotHold"
        ),
        "{err}"
    );
    std::fs::write(&trajectory, "start: [0, 0, 1.2]\nsegments: []\n").unwrap();
    let (code, _, err) = cdpr(&["simulate", "robots/hrpcable.yaml", "--trajectory", traj]);
    assert_eq!(code, 1);
    assert!(
        err.contains("short.yaml:1:8: error: `start` has 3 values, the robot has n = 6"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The reduced-limit experiment runs on the generated controller, its
/// limits lowered at run time, exactly as on the reference.
#[test]
fn generated_controller_runs_the_reduced_limit_experiment() {
    let run = |controller: &str| {
        let (code, out, err) = cdpr(&[
            "simulate",
            "robots/planar4.yaml",
            "--scenario",
            "pick-and-place-reduced",
            "--controller",
            controller,
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()
    };
    let (generated, reference) = (run("generated"), run("reference"));
    let limit = generated["tension_limits_n"][1].as_f64().unwrap();
    assert!(limit < 200.0, "the limit was not lowered: {limit}");
    assert!(generated["commanded_tension_max_n"].as_f64().unwrap() <= limit);
    assert_eq!(generated["tension_limit_violations"], 0);
    for key in [
        "max_translation_error_m",
        "rms_translation_error_m",
        "commanded_tension_max_n",
    ] {
        let (a, b) = (
            generated[key].as_f64().unwrap(),
            reference[key].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() <= 1e-6 * b.abs().max(1e-3),
            "{key}: generated {a}, reference {b}"
        );
    }
}

/// The README's main job: the paper's experiments side by side, with plots.
#[test]
fn simulate_without_a_scenario_runs_the_papers_experiments() {
    let dir = std::env::temp_dir().join(format!("cdpr-experiments-{}", std::process::id()));
    let plots = dir.to_str().unwrap();
    let (code, out, err) = cdpr(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--json",
        "--plot",
        plots,
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let runs = v["experiments"].as_array().unwrap();
    assert_eq!(
        runs.len(),
        16,
        "four experiments, MPC and baseline, exact and realistic plants: {out}"
    );
    fn on<'a>(runs: &'a [Value], plant: &str, scenario: &str, role: &str) -> &'a Value {
        runs.iter()
            .find(|r| r["scenario"] == scenario && r["role"] == role && r["plant"] == plant)
            .unwrap_or_else(|| panic!("no {plant} {scenario}/{role}"))
    }
    let find = |scenario: &str, role: &str| on(runs, "exact", scenario, role);
    // Whatever the plant, the commands keep the controller's limits.
    for r in runs {
        assert_eq!(r["tension_limit_violations"], 0, "{r}");
    }
    // The realistic plant is stated beside the results, with its model error.
    let plants = v["plants"].as_array().unwrap();
    assert_eq!(plants.len(), 2);
    let realistic = plants[1]["description"].as_str().unwrap();
    assert!(
        realistic.contains("delay") && realistic.contains("EA") && realistic.contains("mass"),
        "{realistic}"
    );
    for s in ["pick-and-place", "payload"] {
        let r = on(runs, "realistic", s, "MPC");
        assert!(r["steps"].as_u64().unwrap() > 0, "{r}");
    }
    let te = |r: &Value| r["max_translation_error_m"].as_f64().unwrap();
    let oe = |r: &Value| r["max_orientation_error_deg"].as_f64().unwrap();
    // The paper's figures on the plant the description declares (its 12 ms
    // delay and 10.6 ms load-pin filter included, and compensated):
    // pick-and-place within them, the payload within 0.14° but at 7.2 mm,
    // not 6 (FIDELITY.md: the prediction over the delay, from the set-points
    // already given, answers the unmodelled load a period late).
    assert!(te(find("pick-and-place", "MPC")) < 0.0045 && oe(find("pick-and-place", "MPC")) < 0.3);
    assert!(te(find("payload", "MPC")) < 0.008 && oe(find("payload", "MPC")) < 0.14);
    // On the realistic plant: the error the controller's own estimate sees
    // (what the paper measured, without an external sensor) within the
    // paper's figure, the true one a few millimetres more (the calibration
    // error no encoder sees), and the baseline clearly behind.
    let est = |r: &Value| r["max_estimated_translation_error_m"].as_f64().unwrap();
    let real = |s: &str, role: &str| on(runs, "realistic", s, role);
    assert!(est(real("pick-and-place", "MPC")) < 0.0045 && oe(real("pick-and-place", "MPC")) < 0.3);
    assert!(te(real("pick-and-place", "MPC")) < 0.008);
    assert!(te(real("payload", "MPC")) < 0.007 && oe(real("payload", "MPC")) < 0.14);
    for s in ["pick-and-place", "payload"] {
        assert!(te(real(s, "MPC")) * 3.0 < te(real(s, "baseline")), "{s}");
        assert_eq!(real(s, "MPC")["fault_steps"], 0, "{s}");
    }
    assert!(
        find("pick-and-place-reduced", "MPC")["commanded_tension_max_n"]
            .as_f64()
            .unwrap()
            <= 266.0
    );
    assert!(
        find("pick-and-place-reduced", "MPC")["path_margin_min_n"]
            .as_f64()
            .unwrap()
            < 0.0
    );
    assert!(
        find("pick-and-place-reduced", "baseline")["clipped_steps"]
            .as_u64()
            .unwrap()
            > 0
    );
    for s in [
        "pick-and-place",
        "pick-and-place-reduced",
        "payload",
        "payload-step",
    ] {
        if s == "pick-and-place-reduced" {
            // The baseline clips its tensions and the platform turns over:
            // the MPC stays upright (its translation error may be the larger,
            // as it keeps the limits instead of the path).
            assert!(oe(find(s, "MPC")) < oe(find(s, "baseline")), "{s}");
        } else {
            assert!(te(find(s, "MPC")) < te(find(s, "baseline")), "{s}");
        }
        assert!(find(s, "MPC")["paper"].is_string());
        for role in ["mpc", "baseline"] {
            for f in ["pose.svg", "errors.svg", "tensions.svg"] {
                let path = dir.join(s).join(role).join("exact").join(f);
                let text = std::fs::read_to_string(&path)
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert!(text.starts_with("<svg"), "{}", path.display());
            }
        }
    }
    // The readable form names the paper's figures.
    let (code, out, _) = cdpr(&["simulate", "robots/hrpcable.yaml", "--fidelity", "exact"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("TE < 4.5 mm, OE < 0.3°")
            && out.contains("payload-step")
            && out.contains("exact plant")
            && !out.contains("realistic plant"),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// One scenario on both plants: the exact one by default, the realistic
/// one (FIDELITY.md) when asked, each named in the JSON.
#[test]
fn a_scenario_runs_on_the_realistic_plant_when_asked() {
    let args = [
        "simulate",
        "robots/planar4.yaml",
        "--scenario",
        "payload",
        "--json",
    ];
    let (code, out, err) = cdpr(&[&args[..], &["--fidelity", "both"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(
        (runs[0]["plant"].as_str(), runs[1]["plant"].as_str()),
        (Some("exact"), Some("realistic"))
    );
    let described = runs[1]["plant_description"].as_str().unwrap();
    assert!(
        described.contains("model error") && described.contains("pulleys"),
        "{described}"
    );
    for r in runs {
        assert_eq!(r["tension_limit_violations"], 0, "{r}");
    }
    // The realistic plant is another robot: the runs differ.
    assert_ne!(
        runs[0]["max_translation_error_m"],
        runs[1]["max_translation_error_m"]
    );
    let (code, out, err) = cdpr(&args);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["plant"], "exact");
    assert_eq!(
        v["max_translation_error_m"],
        runs[0]["max_translation_error_m"]
    );
}

/// A plant file holds what differs from the controller's description.
#[test]
fn simulate_with_a_plant_file_and_its_errors() {
    let dir = std::env::temp_dir().join(format!("cdpr-plant-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let heavy = dir.join("heavy.yaml");
    std::fs::write(
        &heavy,
        "platform:\n  mass: 25.5\nplant:\n  load_pin_noise: 2.0\n  seed: 3\n",
    )
    .unwrap();
    let (code, out, err) = cdpr(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--scenario",
        "pick-and-place",
        "--plant",
        heavy.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["tension_limit_violations"], 0);
    assert!(
        v["max_translation_error_m"].as_f64().unwrap() < 0.0045,
        "{out}"
    );
    let bad = dir.join("bad.yaml");
    std::fs::write(
        &bad,
        "platform:\n  mass: -3\nplant: { integration_step: 1 }\n",
    )
    .unwrap();
    let (code, _, err) = cdpr(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--plant",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    let shown = bad.display().to_string();
    assert!(
        err.contains(&format!("{shown}:2:9: error: `platform.mass` is -3")),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "{shown}:3:28: error: `plant.integration_step` is 1, longer than `mpc.dt`"
        )),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `plant.realistic` and `plant.model_error` in a plant file: the realistic
/// plant the user asked for, said so beside the results, and another run.
#[test]
fn a_realistic_plant_of_ones_own() {
    let dir = std::env::temp_dir().join(format!("cdpr-realistic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let own = dir.join("own.yaml");
    std::fs::write(
        &own,
        "plant:\n  realistic:\n    actuation_delay: 0.004\n    rotor_inertia: 0\n    creep: []\n    pulley_radius: 0\n  model_error:\n    frame_points: 0.002\n    seed: 3\n",
    )
    .unwrap();
    let run = |plant: Option<&str>| {
        let mut args = vec![
            "simulate",
            "robots/planar4.yaml",
            "--scenario",
            "pick-and-place",
            "--fidelity",
            "realistic",
            "--json",
        ];
        if let Some(p) = plant {
            args.extend(["--plant", p]);
        }
        let (code, out, err) = cdpr(&args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<Value>(&out).unwrap()
    };
    let own_run = run(Some(own.to_str().unwrap()));
    let described = own_run["plant_description"].as_str().unwrap();
    for part in [
        "4 ms measurement-to-actuation delay",
        "ideal velocity-source winches",
        "linearly elastic cables",
        "fixed drawing points",
        "drawing points 2.0 mm",
        "(seed 3)",
    ] {
        assert!(described.contains(part), "{part} not in {described}");
    }
    assert_eq!(own_run["tension_limit_violations"], 0, "{own_run}");
    assert_eq!(own_run["fault_steps"], 0, "{own_run}");
    let typical = run(None);
    let described = typical["plant_description"].as_str().unwrap();
    assert!(
        described.contains("cable creep and hysteresis (0.35 EA in 1.6 s, 0.4 EA in 640 s)")
            && described.contains("(seed 7)"),
        "{described}"
    );
    assert_ne!(
        own_run["max_translation_error_m"],
        typical["max_translation_error_m"]
    );
    let _ = std::fs::remove_dir_all(&dir);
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
    let embedded_target = Command::new("rustc")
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
        });
    if embedded_target {
        let m = &v["machine_code"];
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
        // The kept bytes are what the linker keeps: link the probe with
        // rust-lld --gc-sections from the same entries and compare.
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

/// A steel cable (EA 2e6 N): a plant step too long for its stiffest mode is
/// refused with the bound, and without a step one is chosen that integrates it.
#[test]
fn the_plant_step_follows_the_stiffest_mode() {
    let dir = std::env::temp_dir().join(format!("cdpr-cli-steel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/planar4.yaml"
    ))
    .unwrap()
    .replacen("drives:\n", "drives:\n  cable_stiffness: 2.0e6\n", 1);
    let chosen = dir.join("steel.yaml");
    std::fs::write(&chosen, &text).unwrap();
    let given = dir.join("steel_step.yaml");
    std::fs::write(&given, format!("{text}plant:\n  integration_step: 0.01\n")).unwrap();
    let given = given.to_str().unwrap();
    for command in [
        vec!["simulate", given, "--scenario", "pick-and-place"],
        vec!["check", given],
        vec!["faults", given, "--only", "nominal"],
    ] {
        let (code, _, err) = cdpr(&command);
        assert_ne!(code, 0, "{command:?}: {err}");
        assert!(
            err.contains("plant.integration_step 0.01 s is too long for the plant's stiffest mode")
                && err.contains("at most"),
            "{command:?}: {err}"
        );
    }
    let (code, out, err) = cdpr(&[
        "simulate",
        chosen.to_str().unwrap(),
        "--scenario",
        "pick-and-place",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["diverged_at_s"].is_null(), "{v}");
    assert!(
        v["max_translation_error_m"].as_f64().unwrap() < 0.005,
        "{v}"
    );
}
