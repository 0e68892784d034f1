//! The corpus of invalid descriptions in `tests/invalid/`: `cdpr check` and
//! `cdpr generate` print exactly the messages of `<case>.expected`, exit 1,
//! and never panic. The build.rs API and the proc-macro are held to the same
//! files by `macros/tests/front_ends.rs`. `CDPR_BLESS=1` rewrites the files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/invalid")
}

/// The `robots/<case>.yaml:LINE:COL: error: …` lines of an output.
fn diagnostics(stderr: &str, case: &str) -> String {
    let prefix = format!("robots/{case}.yaml:");
    stderr
        .lines()
        .filter(|l| l.starts_with(&prefix))
        .map(|l| format!("{l}\n"))
        .collect()
}

#[test]
fn every_invalid_description_reports_its_exact_messages() {
    let scratch = std::env::temp_dir().join(format!("cdpr-corpus-{}", std::process::id()));
    std::fs::create_dir_all(scratch.join("robots")).unwrap();
    let bless = std::env::var_os("CDPR_BLESS").is_some_and(|v| v == "1");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(corpus())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 25, "the corpus has {} cases", cases.len());
    let mut failures = Vec::new();
    for path in &cases {
        let case = path.file_stem().unwrap().to_string_lossy().into_owned();
        std::fs::copy(path, scratch.join(format!("robots/{case}.yaml"))).unwrap();
        let expected_path = path.with_extension("expected");
        let mut seen = None;
        for command in ["check", "generate"] {
            let out = Command::new(env!("CARGO_BIN_EXE_cdpr"))
                .args([command, &format!("robots/{case}.yaml")])
                .current_dir(&scratch)
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
            assert_eq!(
                out.status.code(),
                Some(1),
                "{case}: `cdpr {command}` exit status\n{stderr}"
            );
            assert!(
                !stderr.contains("panicked"),
                "{case}: `cdpr {command}` panicked\n{stderr}"
            );
            assert!(
                out.stdout.is_empty() || command == "check",
                "{case}: code was generated"
            );
            let got = diagnostics(&stderr, &case);
            assert!(!got.is_empty(), "{case}: no located message in\n{stderr}");
            if let Some(first) = &seen {
                assert_eq!(first, &got, "{case}: check and generate disagree");
            }
            seen = Some(got);
        }
        let got = seen.unwrap();
        if bless {
            std::fs::write(&expected_path, &got).unwrap();
            continue;
        }
        let expected = std::fs::read_to_string(&expected_path).unwrap_or_default();
        if got != expected {
            failures.push(format!("{case}:\n--- got\n{got}--- expected\n{expected}"));
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(
        failures.is_empty(),
        "{}\nrun `CDPR_BLESS=1 cargo test -p cdpr --test invalid_corpus` to accept new messages",
        failures.join("\n")
    );
}
