//! The proc-macro and the build.rs API on the corpus of invalid descriptions
//! (`tests/invalid/`), as a user meets them: in a crate of their own, built
//! by cargo. Each must fail the build with exactly the messages of
//! `<case>.expected` (the ones `cdpr check` prints, see
//! `cli/tests/invalid_corpus.rs`), the macro as `compile_error!`s at its
//! argument, the build script by returning the error from `main`: no panic,
//! no backtrace.
//!
//! The scratch crate lives in `target/front-ends/` with its own target
//! directory, which later runs reuse.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap()
}

fn cargo(dir: &Path) -> Command {
    let mut c = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    c.current_dir(dir)
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CDPR_CASE")
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env("RUST_BACKTRACE", "1");
    c
}

/// A crate with one binary per case (`controller!` on its description) and a
/// build script that runs `cdpr_codegen::compile` on the case in `CDPR_CASE`.
fn scratch_crate(cases: &[String]) -> PathBuf {
    let repo = repo();
    let dir = repo.join("target/front-ends/crate");
    std::fs::create_dir_all(dir.join("src/bin")).unwrap();
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    let path = |p: &str| repo.join(p).display().to_string().replace('\\', "/");
    let manifest = format!(
        "[package]\nname = \"front_ends\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
         [dependencies]\ncdpr-macros = {{ path = \"{}\" }}\nlibm = \"=0.2.16\"\n\n\
         [build-dependencies]\ncdpr-codegen = {{ path = \"{}\" }}\n\n[workspace]\n",
        path("macros"),
        path("codegen")
    );
    write_if_changed(&dir.join("Cargo.toml"), &manifest);
    write_if_changed(
        &dir.join("build.rs"),
        "fn main() -> Result<(), cdpr_codegen::BuildError> {\n\
         \x20   println!(\"cargo:rerun-if-env-changed=CDPR_CASE\");\n\
         \x20   match std::env::var(\"CDPR_CASE\") {\n\
         \x20       Ok(case) => cdpr_codegen::compile(format!(\"robots/{case}.yaml\")).map(|_| ()),\n\
         \x20       Err(_) => Ok(()),\n\
         \x20   }\n\
         }\n",
    );
    write_if_changed(&dir.join("src/lib.rs"), "#![no_std]\n");
    for case in cases {
        let bytes = std::fs::read(repo.join(format!("tests/invalid/{case}.yaml"))).unwrap();
        let target = dir.join(format!("robots/{case}.yaml"));
        if std::fs::read(&target).ok().as_deref() != Some(&bytes[..]) {
            std::fs::write(&target, bytes).unwrap();
        }
        write_if_changed(
            &dir.join(format!("src/bin/{case}.rs")),
            &format!("mod robot {{\n    cdpr_macros::controller!(\"robots/{case}.yaml\");\n}}\n\nfn main() {{}}\n"),
        );
    }
    dir
}

fn write_if_changed(path: &Path, contents: &str) {
    if std::fs::read_to_string(path).ok().as_deref() != Some(contents) {
        std::fs::write(path, contents).unwrap();
    }
}

/// Each `robots/<case>.yaml:…` message in `output`, from wherever it starts on its line.
fn messages(output: &str, case: &str) -> String {
    let needle = format!("robots/{case}.yaml:");
    output
        .lines()
        .filter_map(|l| l.find(&needle).map(|i| format!("{}\n", l[i..].trim_end())))
        .collect()
}

/// The tests share the scratch crate: one at a time.
static SCRATCH: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn macro_and_build_script_report_the_corpus_messages() {
    let _guard = SCRATCH.lock().unwrap_or_else(|e| e.into_inner());
    let corpus = repo().join("tests/invalid");
    let mut cases: Vec<String> = std::fs::read_dir(&corpus)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "yaml")
                .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    cases.sort();
    assert!(cases.len() >= 25);
    let dir = scratch_crate(&cases);
    let mut failures = Vec::new();
    for case in &cases {
        let expected = std::fs::read_to_string(corpus.join(format!("{case}.expected"))).unwrap();

        let out = cargo(&dir)
            .args([
                "build",
                "--offline",
                "--message-format",
                "short",
                "--bin",
                case,
            ])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success(),
            "{case}: the macro accepted an invalid description"
        );
        assert!(
            !stderr.contains("panicked"),
            "{case}: the macro panicked\n{stderr}"
        );
        // Every message is a compile_error! at the macro's argument.
        let at_argument = format!("src/bin/{case}.rs:2:30: error: robots/{case}.yaml:");
        for line in stderr
            .lines()
            .filter(|l| l.contains("yaml:") && l.contains("error: robots/"))
        {
            assert!(line.starts_with(&at_argument), "{case}: {line}");
        }
        // The macro's messages carry no `error:` of their own (rustc adds one
        // before the path): the corpus line with it taken out.
        let got = messages(&stderr, case);
        let expected_macro: String = expected
            .lines()
            .map(|l| format!("{}\n", l.replacen(": error: ", ": ", 1)))
            .collect();
        if got != expected_macro {
            failures.push(format!("{case} (controller!):\n--- got\n{got}--- expected\n{expected_macro}\n--- cargo said\n{stderr}"));
        }

        let out = cargo(&dir)
            .args(["build", "--offline", "--lib"])
            .env("CDPR_CASE", case)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success(),
            "{case}: the build script accepted an invalid description"
        );
        assert!(
            !stderr.contains("panicked") && !stderr.contains("stack backtrace"),
            "{case}: the build script panicked\n{stderr}"
        );
        let got = messages(&stderr, case);
        if got != expected {
            failures.push(format!("{case} (build.rs):\n--- got\n{got}--- expected\n{expected}\n--- cargo said\n{stderr}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// An edit of the description rebuilds the crate that expands it, with no
/// other change: the macro tracks the file.
#[test]
fn an_edited_description_rebuilds_the_controller() {
    let _guard = SCRATCH.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch_crate(&[]);
    let planar = std::fs::read_to_string(repo().join("robots/planar4.yaml")).unwrap();
    let description = dir.join("robots/tracked.yaml");
    write_if_changed(&description, &planar);
    write_if_changed(
        &dir.join("src/bin/tracked.rs"),
        "mod robot {\n    cdpr_macros::controller!(\"robots/tracked.yaml\");\n}\n\n\
         fn main() {\n    println!(\"{} cables, home lengths {:?}\", robot::CABLES, robot::HOME_LENGTHS);\n}\n",
    );
    let run = || {
        let out = cargo(&dir)
            .args(["run", "--offline", "--quiet", "--bin", "tracked"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let before = run();
    assert!(before.starts_with("4 cables"), "{before}");
    // A fifth cable, from the top of the frame to the top of the platform.
    let edited = planar.replace(
        "cables:\n",
        "cables:\n  - { frame: [0.0, 1.5], platform: [0.0, 0.15] }\n",
    );
    std::fs::write(&description, &edited).unwrap();
    let after = run();
    assert!(after.starts_with("5 cables"), "{after}");
    std::fs::write(&description, &planar).unwrap();
    assert_eq!(run(), before);
}
