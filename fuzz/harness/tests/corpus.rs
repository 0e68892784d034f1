//! The deterministic slice of the fuzzing campaign that CI runs: every file
//! of the checked-in corpus (`fuzz/corpus/<target>/`, seeded from the
//! bundled robots and the invalid-description corpus, grown by `fuzz/run`),
//! then seeded mutations of each, through the same target bodies as
//! `cargo fuzz`. A failure prints the input's file and mutation seed.

use cdpr_fuzz_harness::{Mutator, TARGETS};
use std::path::PathBuf;

/// Mutations per corpus file and target (CI's budget: about a minute).
const MUTATIONS: u64 = 24;

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../corpus")
        .join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

fn run(target: &str, body: fn(&[u8])) {
    let files = corpus(target);
    assert!(
        files.len() >= 3,
        "fuzz/corpus/{target} holds {} files",
        files.len()
    );
    for (name, bytes) in &files {
        let outcome = std::panic::catch_unwind(|| body(bytes));
        assert!(outcome.is_ok(), "{target}: corpus file {name} failed");
        for seed in 0..MUTATIONS {
            let mutated = Mutator::new(seed ^ (name.len() as u64) << 32).mutate(bytes);
            let outcome = std::panic::catch_unwind(|| body(&mutated));
            assert!(
                outcome.is_ok(),
                "{target}: mutation {seed} of {name} failed; its bytes:\n{:?}",
                String::from_utf8_lossy(&mutated)
            );
        }
    }
}

#[test]
fn description_corpus_and_mutations() {
    run("description", TARGETS[0].1);
}

#[test]
fn plant_corpus_and_mutations() {
    run("plant", TARGETS[1].1);
}

#[test]
fn trajectory_corpus_and_mutations() {
    run("trajectory", TARGETS[2].1);
}
