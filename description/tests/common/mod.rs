//! What the description tests share: the bundled descriptions, edited,
//! and the exact messages `cdpr check` must print for them.

// Each test file compiles this module and uses a part of it.
#![allow(dead_code)]

use cdpr_description::check_source;
use std::path::PathBuf;

/// The repository's root.
pub fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

pub fn bundled(name: &str) -> String {
    std::fs::read_to_string(root().join("robots").join(name)).unwrap()
}

/// `base` with each `(from, to)` replaced once (each `from` must occur).
pub fn edit(base: &str, edits: &[(&str, &str)]) -> String {
    let mut s = base.to_string();
    for (from, to) in edits {
        assert!(s.contains(from), "`{from}` is not in the base description");
        s = s.replacen(from, to, 1);
    }
    s
}

pub fn messages(bytes: &[u8]) -> Vec<String> {
    match check_source("robot.yaml", bytes) {
        Ok(_) => vec![],
        Err(d) => d.iter().map(|d| d.to_string()).collect(),
    }
}

#[track_caller]
pub fn expect(bytes: impl AsRef<[u8]>, expected: &[&str]) {
    let got = messages(bytes.as_ref());
    if std::env::var_os("DUMP").is_some() {
        let loc = std::panic::Location::caller();
        println!("CASE {}\n{}\nEND", loc.line(), got.join("\n"));
        return;
    }
    if got != expected {
        panic!(
            "messages differ\n--- got:\n{}\n--- expected:\n{}",
            got.join("\n"),
            expected.join("\n")
        );
    }
}

pub fn planar(edits: &[(&str, &str)]) -> String {
    edit(&bundled("planar4.yaml"), edits)
}

pub fn spatial(edits: &[(&str, &str)]) -> String {
    edit(&bundled("hrpcable.yaml"), edits)
}
