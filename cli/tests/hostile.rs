//! The `cdpr` binary against hostile inputs and outputs: every command with a
//! closed and a full standard output, files that are not files, names and
//! bytes that try to escape into the output, runs that diverge or would never
//! end. The promise: no panic, no hang, a located error and exit 1 for a bad
//! input, never more memory than the documented bounds.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cdpr-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cdpr"));
    c.args(args).current_dir(repo()).stdin(Stdio::null());
    c
}

/// Wait for `child`, killing it after `limit` (a hang is a failure, not a
/// stuck suite); its pipes are drained on threads meanwhile, so a child that
/// writes a lot cannot block on them. Returns the exit code and stderr.
fn wait_bounded(child: std::process::Child, limit: Duration, what: &str) -> (i32, String) {
    let (code, _, err) = wait_bounded_with_output(child, limit, what);
    (code, err)
}

fn wait_bounded_with_output(
    mut child: std::process::Child,
    limit: Duration,
    what: &str,
) -> (i32, String, String) {
    fn drain(pipe: Option<impl Read + Send + 'static>) -> std::thread::JoinHandle<String> {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut p) = pipe {
                let _ = p.read_to_end(&mut bytes);
            }
            String::from_utf8_lossy(&bytes).into_owned()
        })
    }
    let out = drain(child.stdout.take());
    let err = drain(child.stderr.take());
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("`cdpr {what}` still running after {limit:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    (
        status.code().unwrap_or(-1),
        out.join().unwrap(),
        err.join().unwrap(),
    )
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = command(args).output().expect("cdpr runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A trajectory of one short move, so the simulating commands finish fast.
fn short_trajectory(dir: &Path) -> String {
    let path = dir.join("short.yaml");
    std::fs::write(
        &path,
        "start: [0, 0, 1.2, 0, 0, 0]\nsegments:\n  - { to: [0.01, 0, 1.2, 0, 0, 0], duration: 0.3 }\n",
    )
    .unwrap();
    path.display().to_string()
}

/// Every command, each with arguments that make it print on standard output.
fn every_command(dir: &Path) -> Vec<Vec<String>> {
    let trajectory = short_trajectory(dir);
    let s = |v: &[&str]| v.iter().map(|a| a.to_string()).collect::<Vec<_>>();
    vec![
        s(&["--help"]),
        s(&["--version"]),
        s(&[
            "check",
            "--no-stability",
            "robots/hrpcable.yaml",
            "robots/planar4.yaml",
        ]),
        s(&["inspect", "robots/hrpcable.yaml"]),
        s(&["inspect", "robots/hrpcable.yaml", "--json"]),
        s(&["generate", "robots/hrpcable.yaml"]),
        s(&["regen", "--check"]),
        s(&[
            "simulate",
            "robots/hrpcable.yaml",
            "--trajectory",
            &trajectory,
        ]),
        s(&[
            "simulate",
            "robots/hrpcable.yaml",
            "--trajectory",
            &trajectory,
            "--json",
        ]),
        s(&[
            "faults",
            "robots/planar4.yaml",
            "--only",
            "nominal",
            "--controller",
            "reference",
        ]),
        s(&[
            "bench",
            "robots/planar4.yaml",
            "--seconds",
            "0.2",
            "--passes",
            "1",
        ]),
        s(&["report", "robots/planar4.yaml", "--no-instructions"]),
    ]
}

#[test]
fn every_command_survives_a_closed_stdout() {
    let dir = scratch("closed");
    for args in every_command(&dir) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let what = args.join(" ");
        let mut child = command(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader goes away before the first line: every write is EPIPE.
        drop(child.stdout.take());
        let (code, err) = wait_bounded(child, Duration::from_secs(300), &what);
        assert!(
            !err.contains("panicked"),
            "`cdpr {what}` panicked on a closed stdout:\n{err}"
        );
        assert_eq!(
            code, 0,
            "`cdpr {what}`: a reader that stops is not a failure:\n{err}"
        );
        assert!(!err.contains("cannot write"), "`cdpr {what}`: {err}");
    }
}

#[test]
fn every_command_reports_a_full_stdout() {
    let dir = scratch("full");
    if !Path::new("/dev/full").exists() {
        eprintln!("no /dev/full on this machine");
        return;
    }
    for args in every_command(&dir) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let what = args.join(" ");
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let child = command(&args)
            .stdout(Stdio::from(full))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let (code, err) = wait_bounded(child, Duration::from_secs(300), &what);
        assert!(
            !err.contains("panicked"),
            "`cdpr {what}` panicked on a full stdout:\n{err}"
        );
        assert_eq!(
            code, 1,
            "`cdpr {what}` lost its output but succeeded:\n{err}"
        );
        assert!(
            err.contains("error: cannot write to standard output: No space left on device"),
            "`cdpr {what}`:\n{err}"
        );
    }
}

#[test]
fn files_that_are_not_regular_files_are_refused_without_reading() {
    let dir = scratch("odd");
    let fifo = dir.join("fifo.yaml");
    let made = Command::new("mkfifo").arg(&fifo).status();
    let mut odd: Vec<String> = vec!["/dev/zero".into(), dir.display().to_string()];
    if made.is_ok_and(|s| s.success()) {
        odd.push(fifo.display().to_string());
    }
    for path in &odd {
        for args in [
            vec!["check", path.as_str()],
            vec!["generate", path.as_str()],
        ] {
            let child = command(&args)
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let (code, err) = wait_bounded(child, Duration::from_secs(30), &args.join(" "));
            assert_eq!(code, 1, "{err}");
            assert!(
                err.contains(&format!("{path}:1:1: error: cannot read the file: it is")),
                "{err}"
            );
        }
    }
    // A file over 1 MiB is refused whole, not read into memory.
    let big = dir.join("big.yaml");
    std::fs::write(&big, vec![b'#'; (1 << 20) + 10]).unwrap();
    let (code, _, err) = run(&["check", big.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("longer than 1048576 bytes"), "{err}");
}

#[test]
fn the_output_path_is_never_the_description_nor_read_when_not_a_file() {
    let dir = scratch("output");
    let description = dir.join("planar4.yaml");
    std::fs::copy(repo().join("robots/planar4.yaml"), &description).unwrap();
    let before = std::fs::read(&description).unwrap();
    let d = description.to_str().unwrap();
    let (code, _, err) = run(&["generate", d, "-o", d]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("is the description itself"), "{err}");
    assert_eq!(std::fs::read(&description).unwrap(), before);
    // The same file through another name.
    let other = format!(
        "{}/../{}/planar4.yaml",
        dir.display(),
        dir.file_name().unwrap().to_str().unwrap()
    );
    let (code, _, err) = run(&["generate", d, "-o", &other]);
    assert_eq!(code, 1, "{err}");
    // A device as output is written, never read first.
    let child = command(&["generate", d, "-o", "/dev/zero"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (code, err) = wait_bounded(child, Duration::from_secs(60), "generate -o /dev/zero");
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_file_name_cannot_inject_code_or_terminal_escapes() {
    let dir = scratch("names");
    let hostile = dir.join("robot\npub fn injected() {}\n\u{1b}[31m.yaml");
    std::fs::copy(repo().join("robots/planar4.yaml"), &hostile).unwrap();
    let (code, out, err) = run(&["generate", hostile.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let header: Vec<&str> = out.lines().take(2).collect();
    assert!(
        header[0].starts_with("// @generated by cdpr-codegen from "),
        "{out}"
    );
    assert!(
        header[0].contains("robot\\npub fn injected() {}\\n\\u{1b}[31m.yaml"),
        "{}",
        header[0]
    );
    assert!(
        header[1].starts_with("// Controller for `planar4`"),
        "{}",
        header[1]
    );
    assert!(
        !out.contains("\npub fn injected"),
        "the file name became code"
    );
    // In a message too.
    std::fs::write(&hostile, "name: 3d\n").unwrap();
    let (code, _, err) = run(&["check", hostile.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(!err.contains('\u{1b}'), "{err:?}");
    assert!(
        err.contains("robot\\npub fn injected() {}\\n\\u{1b}[31m.yaml:1:7: error: `name` is `3d`"),
        "{err}"
    );
}

#[test]
fn simulated_runs_are_bounded_and_divergence_ends_them() {
    let dir = scratch("sim");
    // Shorter than one control period, and far too long: located errors, no run.
    for (text, expected) in [
        ("start: [0, 0, 1.2, 0, 0, 0]\nsegments:\n  - { to: [0, 0, 1.2, 0, 0, 0], duration: 0.001 }\n", ":3:3: error: the trajectory lasts 0.001 s, shorter than one control period"),
        ("start: [0, 0, 1.2, 0, 0, 0]\nsegments:\n  - { to: [0, 0, 1.2, 0, 0, 0], duration: 1e12 }\n", ":3:43: error: `segments[0].duration` is 1e12"),
        ("start: [0, 0, 1.2, 0, 0, 0]\nsegments:\n  - { to: [0, 0, 1.2, 0, 0, 0], duration: 9e4 }\n", "9000000 control periods"),
    ] {
        let path = dir.join("t.yaml");
        std::fs::write(&path, text).unwrap();
        let (code, _, err) = run(&["simulate", "robots/hrpcable.yaml", "--trajectory", path.to_str().unwrap()]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(expected), "{err}");
    }
    // A plant whose stiff cables the integration step cannot follow is
    // refused before the run, with the longest step that would do.
    // (A state that blows up mid-run still stops it and says when: the
    // plant's own test `a_state_that_blows_up_stops_the_plant_and_says_when`.)
    let trajectory = short_trajectory(&dir);
    // The second step is inside RK4's bound at home but not a quarter inside it.
    for (text, expected) in [
        (
            "plant:\n  cable_stiffness: 1e10\n  integration_step: 0.01\n",
            "plant.integration_step 0.01 s is too long for the plant's stiffest mode",
        ),
        (
            "plant:\n  cable_stiffness: 1e10\n  integration_step: 8.0e-5\n",
            "plant.integration_step 0.00008 s is too long",
        ),
    ] {
        let plant = dir.join("stiff.yaml");
        std::fs::write(&plant, text).unwrap();
        let child = command(&[
            "simulate",
            "robots/hrpcable.yaml",
            "--trajectory",
            &trajectory,
            "--plant",
            plant.to_str().unwrap(),
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
        let (code, out, err) =
            wait_bounded_with_output(child, Duration::from_secs(120), "simulate --plant stiff");
        assert_eq!(code, 1, "{out}{err}");
        assert!(
            err.contains(expected) && err.contains("stiff.yaml"),
            "{err}"
        );
        assert!(out.is_empty(), "{out}");
    }
    // A sound run says null.
    let (code, out, err) = run(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--trajectory",
        &trajectory,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["diverged_at_s"].is_null(), "{out}");
}

#[test]
fn plant_file_errors_name_the_file_that_holds_them() {
    let dir = scratch("plant");
    // The plant file's own error, and one of the base it is laid over (its
    // home no longer holdable with a much heavier platform).
    let plant = dir.join("heavy.yaml");
    std::fs::write(
        &plant,
        "# heavier\nplatform: { mass: 400 }\nplant:\n  winch_time_constant: -1\n",
    )
    .unwrap();
    let (code, _, err) = run(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--scenario",
        "payload",
        "--plant",
        plant.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    let p = plant.display().to_string();
    assert!(
        err.contains(&format!(
            "{p}:4:24: error: `plant.winch_time_constant` is -1"
        )),
        "{err}"
    );
    let (code, _, err) = run(&[
        "simulate",
        "robots/hrpcable.yaml",
        "--scenario",
        "payload",
        "--plant",
        {
            std::fs::write(&plant, "platform: { mass: 400 }\n").unwrap();
            plant.to_str().unwrap()
        },
    ]);
    assert_eq!(code, 1, "{err}");
    let home_line = std::fs::read_to_string(repo().join("robots/hrpcable.yaml"))
        .unwrap()
        .lines()
        .position(|l| l.starts_with("home:"))
        .unwrap()
        + 1;
    assert!(
        err.contains(&format!(
            "robots/hrpcable.yaml:{home_line}:7: error: `home` is not wrench-feasible"
        )),
        "the base's `home` is reported in the base:\n{err}"
    );
}
