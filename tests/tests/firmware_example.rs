//! The example firmware crate (`examples/firmware`), built, tested and run
//! the way its user would: its own closed-loop tests, its main as checked in,
//! then with its robot's cable layout edited in `robot.yaml` and nothing
//! else, which must change the controller.
//!
//! Both builds share the workspace's target directory (the example uses the
//! same profiles), so only the example itself is compiled here.

use cdpr_tests::{cargo, root};
use std::path::Path;

/// `cargo SUBCOMMAND --manifest-path MANIFEST [-- TAIL]` in the workspace's
/// target directory: whether it succeeded, and what it printed.
fn cargo_on(manifest: &Path, subcommand: &str, tail: &[&str]) -> (bool, String) {
    let mut command = cargo();
    command
        .args([
            subcommand,
            "--offline",
            "--locked",
            "--quiet",
            "--manifest-path",
        ])
        .arg(manifest);
    if !tail.is_empty() {
        command.arg("--").args(tail);
    }
    let out = command
        .env("CARGO_TARGET_DIR", root().join("target"))
        .output()
        .expect("cargo runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

fn run_example(manifest: &Path, seconds: &str) -> (bool, String) {
    cargo_on(manifest, "run", &["--seconds", seconds])
}

#[test]
fn example_firmware_runs_and_follows_its_description() {
    let example = root().join("examples/firmware");
    // Its own tests first: the generated controller in closed loop on the
    // simulated plant (tests/closed_loop.rs), as a firmware crate tests its robot.
    let (ok, text) = cargo_on(&example.join("Cargo.toml"), "test", &[]);
    assert!(ok, "the example firmware's tests failed:\n{text}");
    assert!(text.contains("2 passed"), "{text}");
    let (ok, text) = run_example(&example.join("Cargo.toml"), "3");
    assert!(ok, "the example firmware failed:\n{text}");
    assert!(text.contains("hrpcable: 8 cables, 6 DOF"), "{text}");
    assert!(text.contains("0 faulty cycles"), "{text}");

    // A copy with a ninth cable, from the top of the frame to the top of the
    // platform: only robot.yaml changes (its path dependencies made absolute
    // because the copy lives elsewhere).
    let copy = root().join("target/firmware-example-edited");
    std::fs::create_dir_all(copy.join("src")).unwrap();
    std::fs::create_dir_all(copy.join("tests")).unwrap();
    for file in [
        "build.rs",
        "Cargo.lock",
        "src/lib.rs",
        "src/main.rs",
        "tests/closed_loop.rs",
    ] {
        std::fs::copy(example.join(file), copy.join(file)).unwrap();
    }
    let manifest = std::fs::read_to_string(example.join("Cargo.toml"))
        .unwrap()
        .replace(
            "path = \"../../",
            &format!("path = \"{}/", root().display()),
        );
    std::fs::write(copy.join("Cargo.toml"), manifest).unwrap();
    let description = std::fs::read_to_string(example.join("robot.yaml")).unwrap();
    let nine = description
        .replacen(
            "cables:\n",
            "cables:\n  - { frame: [0.0, 0.0, 3.2], platform: [0.0, 0.0, 0.25] }\n",
            1,
        )
        .replace(
            "direction: [1, -1, -1, 1, 1, -1, -1, 1]",
            "direction: [1, 1, -1, -1, 1, 1, -1, -1, 1]",
        );
    assert_ne!(nine, description);
    std::fs::write(copy.join("robot.yaml"), &nine).unwrap();
    let (ok, text) = run_example(&copy.join("Cargo.toml"), "3");
    assert!(ok, "the edited example failed:\n{text}");
    assert!(text.contains("hrpcable: 9 cables, 6 DOF"), "{text}");

    // A broken description fails the build with its located message, no panic.
    std::fs::write(
        copy.join("robot.yaml"),
        description.replace("mass: 23.0305", "mass: -1"),
    )
    .unwrap();
    let (ok, text) = run_example(&copy.join("Cargo.toml"), "1");
    assert!(!ok);
    assert!(
        text.contains("robot.yaml:12:9: error: `platform.mass` is -1"),
        "{text}"
    );
    assert!(!text.contains("panicked"), "{text}");
}
