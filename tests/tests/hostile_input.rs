//! Regression tests of the hostile-input classes found by the adversarial
//! pass (issue 13), each at its root: the readers, the number rules, the
//! limits, the names and the emitter. The CLI's own (closed and full
//! stdout, odd files, file names, simulated runs) are in `cli/tests/hostile.rs`.

use cdpr_codegen::{check_source, generate_source};
use cdpr_description::validate::RUST_KEYWORDS;
use std::time::{Duration, Instant};

fn planar4() -> String {
    std::fs::read_to_string(cdpr_tests::root().join("robots/planar4.yaml")).unwrap()
}

fn errors(text: &str) -> String {
    match check_source("r.yaml", text.as_bytes()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(d) => d.to_string(),
    }
}

/// The line (from 1) of `robots/planar4.yaml` that starts with `prefix`.
fn line_of(prefix: &str) -> usize {
    planar4()
        .lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap()
        + 1
}

#[test]
fn a_nul_byte_is_located_and_never_cuts_the_file_short() {
    // Before: the parser stopped at the NUL and `check` accepted what came before.
    let text = planar4().replace("drives:", "\0drives:\n  drum_radius: -1");
    let err = errors(&text);
    let line = line_of("drives:");
    assert!(
        err.contains(&format!(
            "r.yaml:{line}:1: error: the file holds the control character U+0000"
        )),
        "{err}"
    );
    for c in ['\u{1}', '\u{7}', '\u{1b}', '\u{7f}', '\u{9b}', '\u{feff}'] {
        if c == '\u{feff}' {
            // A byte-order mark is allowed at the start only.
            assert!(check_source("r.yaml", format!("{c}{}", planar4()).as_bytes()).is_ok());
            continue;
        }
        let err = errors(&format!("{}# {c}\n", planar4()));
        assert!(err.contains(&format!("U+{:04X}", c as u32)), "{err}");
    }
}

#[test]
fn every_line_ending_counts_lines_as_an_editor_does() {
    let bad = planar4().replace("mass: 5.0", "mass: -5.0");
    let line = line_of("mass:");
    for ending in ["\n", "\r\n", "\r"] {
        let text = bad.replace('\n', ending);
        let err = errors(&text);
        assert!(
            err.contains(&format!("r.yaml:{line}:9: error: `platform.mass` is -5")),
            "{ending:?}: {err}"
        );
    }
}

#[test]
fn parse_time_is_linear_in_the_file() {
    // 100,000 list items (about 900 KB): quadratic positions took minutes at
    // 40,000. The bound is a hang guard, far above the ~0.1 s it takes.
    let text = format!(
        "name: big\nlist:\n{}",
        (0..100_000)
            .map(|i| format!("  - {i}\n"))
            .collect::<String>()
    );
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let started = Instant::now();
        let result = check_source("big.yaml", text.as_bytes());
        tx.send((started.elapsed(), result.is_err())).unwrap();
    });
    let (elapsed, rejected) = rx
        .recv_timeout(Duration::from_secs(60))
        .expect("parsing a 100,000-line list did not finish in 60 s");
    assert!(rejected);
    eprintln!("100,000-line list checked in {elapsed:?}");
}

#[test]
fn numbers_that_cannot_be_represented_are_refused_in_the_users_digits() {
    for (field, value) in [
        ("mass: 5.0", "mass: 4.9e-324"),
        ("mass: 5.0", "mass: 1e-400"),
        ("mass: 5.0", "mass: 1e400"),
        ("drum_radius: 0.03", "drum_radius: 4.9e-324"),
    ] {
        let err = errors(&planar4().replace(field, value));
        let shown = value.split(": ").nth(1).unwrap();
        assert!(err.contains(&format!("is `{shown}`")), "{err}");
        assert!(!err.contains("is 0;"), "{err}");
    }
    let err = errors(&planar4().replace(
        "prediction_horizon: 6",
        "prediction_horizon: 99999999999999999999",
    ));
    assert!(
        err.contains("is `99999999999999999999`, larger than any count"),
        "{err}"
    );
    assert!(!err.contains("18446744073709551615"), "{err}");
}

#[test]
fn physical_values_outside_the_documented_limits_are_refused_where_they_stand() {
    for (from, to, expected) in [
        (
            "max: 200.0",
            "max: 1e21",
            "`tension.max` is 1e21 N, above 1e7 N",
        ),
        (
            "mass: 5.0",
            "mass: 1e-9",
            "`platform.mass` is 1e-9 kg, below 1e-3 kg",
        ),
        (
            "mass: 5.0",
            "mass: 1e9",
            "`platform.mass` is 1e9 kg, above 1e5 kg",
        ),
        ("dt: 0.01", "dt: 1e-12", "`mpc.dt` is 1e-12 s, below 1e-5 s"),
        (
            "drum_radius: 0.03",
            "drum_radius: 1e-30",
            "`drives.drum_radius` is 1e-30 m",
        ),
        (
            "inertia: 0.075",
            "inertia: 1e-300",
            "`platform.inertia` has a principal moment that is 1e-300",
        ),
        (
            "[-2.0, -1.5], platform",
            "[-2e9, -1.5], platform",
            "`cables[0].frame[0]` is -2e9 m, below -1e4 m",
        ),
        (
            "gravity: [0, -9.81]",
            "gravity: [0, -1e5]",
            "`gravity[1]` is -1e5 m/s²",
        ),
    ] {
        let text = planar4().replace(from, to);
        assert_ne!(text, planar4(), "{from}");
        let err = errors(&text);
        assert!(err.contains(expected), "{to}: {err}");
        assert!(!err.contains("wrench-feasible"), "{to}: {err}");
    }
}

#[test]
fn the_limits_themselves_generate_finite_code() {
    // Every end of the accepted ranges that a robot can take at once.
    let text = planar4()
        .replace("dt: 0.01", "dt: 1e-5")
        .replace("gear_ratio: 10", "gear_ratio: 1e4")
        .replace("drum_radius: 0.03", "drum_radius: 1e-4\n  fault_hold_time: 3600\n  stuck_tension_time: 3600\n  cable_stiffness: 1\n  cable_damping: 1e-6");
    let code = generate_source("r.yaml", text.as_bytes()).unwrap_or_else(|d| panic!("{d}"));
    // 3600 s at 10 µs: counted, never saturated.
    let cycles: u64 = code
        .split("pub const FAULT_HOLD_CYCLES: u32 = ")
        .nth(1)
        .and_then(|rest| rest.split(";").next())
        .and_then(|n| n.parse().ok())
        .expect("FAULT_HOLD_CYCLES");
    assert!(cycles.abs_diff(360_000_000) <= 1, "{cycles}");
}

#[test]
fn the_emitter_refuses_a_non_finite_literal_instead_of_panicking() {
    let checked = check_source("r.yaml", planar4().as_bytes()).unwrap();
    let mut broken = checked.clone();
    broken.robot.mass = 1e-310; // 1/m is infinite
    let err = cdpr_codegen::generate(&broken, "r.yaml").unwrap_err();
    assert!(err.to_string().contains("not a finite number"), "{err}");
    // And the next emission is not poisoned by it.
    cdpr_codegen::generate(&checked, "r.yaml").unwrap();
}

#[test]
fn rust_keywords_are_not_robot_names() {
    for keyword in RUST_KEYWORDS {
        let text = planar4().replace("name: planar4", &format!("name: {keyword}"));
        let err = match check_source("r.yaml", text.as_bytes()) {
            Ok(_) => panic!("`{keyword}` accepted as a name"),
            Err(d) => d.to_string(),
        };
        assert!(err.contains("`name` is"), "{keyword}: {err}");
    }
    // Names that only look like keywords are fine.
    for ok in ["fn_robot", "self_", "r#fn_not", "union", "_robot"] {
        let text = planar4().replace("name: planar4", &format!("name: {ok}"));
        let accepted = check_source("r.yaml", text.as_bytes()).is_ok();
        assert_eq!(accepted, ok != "r#fn_not", "{ok}");
    }
}

#[test]
fn text_from_the_file_never_reaches_a_message_as_a_control_character() {
    // A double-quoted YAML string may hold escapes that decode to controls.
    let text = planar4().replace("name: planar4", "name: \"\\e[31mred\\nline\"");
    let err = errors(&text);
    assert!(!err.chars().any(|c| c.is_control() && c != '\n'), "{err:?}");
    assert!(err.contains("\\u{1b}[31mred\\nline"), "{err}");
}

#[test]
fn long_text_from_the_file_is_clipped_in_messages() {
    // A 500 KB unknown key: no "did you mean" search over it, a short message.
    let key = "k".repeat(500_000);
    // An explicit key (`? …`): YAML limits implicit keys to 1024 characters.
    let err = errors(&format!("{}? {key}\n: 1\n", planar4()));
    let line = err.lines().find(|l| l.contains("unknown field")).unwrap();
    assert!(line.len() < 400, "{} bytes", line.len());
    assert!(line.contains(&format!("`{}…`", "k".repeat(40))), "{line}");
}

#[test]
fn a_long_zero_is_zero_and_a_long_tiny_number_is_refused() {
    let tiny = format!("0.{}1", "0".repeat(330));
    let with_tension = |v: &str| planar4().replace("tension: 9e-5", &format!("tension: {v}"));
    let err = errors(&with_tension(&tiny));
    assert!(err.contains("cannot be represented"), "{err}");
    let zero = format!("0.{}", "0".repeat(330));
    let text = with_tension(&zero);
    assert!(check_source("r.yaml", text.as_bytes()).is_ok());
}

#[test]
fn a_plant_step_far_below_the_period_is_refused() {
    let text = format!("{}plant:\n  integration_step: 1e-7\n", planar4());
    let err = errors(&text);
    assert!(
        err.contains("`plant.integration_step` is 1e-7, 1.000e5 steps per control period"),
        "{err}"
    );
}
