//! `cdpr simulate` as a user runs it: its metrics, the paper's experiments,
//! the realistic plant and plant files, the plant's integration step.

mod common;

use common::cdpr;
use serde_json::Value;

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

    plots_and_user_errors(&dir, &trajectory);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `simulate`'s plots, and the errors a user meets: an unknown scenario,
/// limits the generated controller refuses, a trajectory of the wrong size.
fn plots_and_user_errors(dir: &std::path::Path, trajectory: &std::path::Path) {
    let traj = trajectory.to_str().unwrap();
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
            "the generated controller refused the tension limits [100, 101] N: no tensions inside these limits hold the platform at its last pose"
        ),
        "{err}"
    );
    std::fs::write(trajectory, "start: [0, 0, 1.2]\nsegments: []\n").unwrap();
    let (code, _, err) = cdpr(&["simulate", "robots/hrpcable.yaml", "--trajectory", traj]);
    assert_eq!(code, 1);
    assert!(
        err.contains("short.yaml:1:8: error: `start` has 3 values, the robot has n = 6"),
        "{err}"
    );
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
    let find = |scenario: &str, role: &str| on(runs, "exact", scenario, role);
    // Whatever the plant, the commands keep the controller's limits.
    for r in runs {
        assert_eq!(r["tension_limit_violations"], 0, "{r}");
    }
    check_realistic_plant(&v, runs);
    let te = |r: &Value| r["max_translation_error_m"].as_f64().unwrap();
    let oe = |r: &Value| r["max_orientation_error_deg"].as_f64().unwrap();
    // The paper's figures on the plant the description declares (its 12 ms
    // delay and 10.6 ms load-pin filter compensated, its relaxation
    // modelled): pick-and-place and the payload within them (5.86 mm since
    // the velocity weights damp the 4.5 Hz mode and the disturbance estimate
    // takes its derived gain; 6.37 before: FIDELITY.md). Deliberately the
    // paper's bound, 0.14 mm above the run: a change that loses it says so.
    assert!(te(find("pick-and-place", "MPC")) < 0.0045 && oe(find("pick-and-place", "MPC")) < 0.3);
    assert!(te(find("payload", "MPC")) < 0.006 && oe(find("payload", "MPC")) < 0.14);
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

/// The run of experiments `runs` on `plant` for `scenario` and `role`.
fn on<'a>(runs: &'a [Value], plant: &str, scenario: &str, role: &str) -> &'a Value {
    runs.iter()
        .find(|r| r["scenario"] == scenario && r["role"] == role && r["plant"] == plant)
        .unwrap_or_else(|| panic!("no {plant} {scenario}/{role}"))
}

/// The realistic plant's experiments: the plant stated beside the results,
/// and the MPC within the paper's figures by its own estimate.
fn check_realistic_plant(v: &Value, runs: &[Value]) {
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
    // On the realistic plant: the error the controller's own estimate sees
    // (what the paper measured, without an external sensor) within the
    // paper's figure, the true one a few millimetres more (the calibration
    // error no encoder sees), and the baseline clearly behind.
    let est = |r: &Value| r["max_estimated_translation_error_m"].as_f64().unwrap();
    let real = |s: &str, role: &str| on(runs, "realistic", s, role);
    assert!(est(real("pick-and-place", "MPC")) < 0.0045 && oe(real("pick-and-place", "MPC")) < 0.3);
    assert!(te(real("pick-and-place", "MPC")) < 0.008);
    // The payload on this draw (seed 7, EA −25 %): 7.0 mm true, 6.2 mm
    // estimated (7.6 and 6.8 before the velocity weights of 2026-12-25);
    // over seeds 1-16 its worst is 8.5 mm true, 6.3 mm estimated (FIDELITY.md).
    assert!(te(real("payload", "MPC")) < 0.008 && oe(real("payload", "MPC")) < 0.14);
    assert!(est(real("payload", "MPC")) < 0.007);
    for s in ["pick-and-place", "payload"] {
        assert!(te(real(s, "MPC")) * 3.0 < te(real(s, "baseline")), "{s}");
        assert_eq!(real(s, "MPC")["fault_steps"], 0, "{s}");
    }
}
