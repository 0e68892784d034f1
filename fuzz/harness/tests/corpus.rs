//! The deterministic slice of the fuzzing campaign that CI runs: every
//! hand-written seed (`fuzz/seeds/<target>/`: the bundled robots, the
//! invalid-description corpus, plant files and trajectories) and seeded
//! mutations of each, then every input the coverage-guided runs kept
//! (`fuzz/corpus/<target>/`, grown by `fuzz/run`), through the same target
//! bodies as `cargo fuzz`. A failure names the input and the mutation seed.

use cdpr_fuzz_harness::{Mutator, TARGETS};
use std::path::PathBuf;

/// Mutations per seed (CI's budget: about a minute for all three targets).
const MUTATIONS: u64 = 24;

fn files(kind: &str, target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(kind)
        .join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != ".keep"))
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
    for (name, bytes) in files("corpus", target) {
        let outcome = std::panic::catch_unwind(|| body(&bytes));
        assert!(
            outcome.is_ok(),
            "{target}: fuzz/corpus/{target}/{name} failed"
        );
    }
    let seeds = files("seeds", target);
    assert!(
        seeds.len() >= 3,
        "fuzz/seeds/{target} holds {} files",
        seeds.len()
    );
    for (name, bytes) in &seeds {
        let outcome = std::panic::catch_unwind(|| body(bytes));
        assert!(
            outcome.is_ok(),
            "{target}: fuzz/seeds/{target}/{name} failed"
        );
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
