//! Whatever the bytes, checking a description never panics or hangs, and
//! every problem it reports points inside the file.

use cdpr_codegen::check_source;
use cdpr_tests::root;
use proptest::prelude::*;

fn bundled() -> Vec<Vec<u8>> {
    ["planar4.yaml", "hrpcable.yaml", "spatial7.yaml"]
        .iter()
        .map(|n| std::fs::read(root().join("robots").join(n)).unwrap())
        .collect()
}

/// Check and assert what any answer must satisfy.
fn check_anything(bytes: &[u8]) {
    match check_source("fuzz.yaml", bytes) {
        Ok(checked) => {
            let r = &checked.robot;
            assert!(r.cable_count() > r.dof());
            assert!(r.tension_min < r.tension_max);
            assert!(checked.home_margin >= 0.0);
        }
        Err(diagnostics) => {
            assert!(!diagnostics.is_empty());
            let lines = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
            for d in diagnostics.iter() {
                assert!(d.mark.line >= 1 && d.mark.line <= lines, "{d}");
                assert!(d.mark.col >= 1, "{d}");
                assert!(d.to_string().starts_with("fuzz.yaml:"));
                assert!(d.to_string().contains(": error: "));
            }
        }
    }
}

/// A few characters that YAML gives meaning to, to make edits bite.
const YAML_BYTES: &[u8] = b" \n\t:-[]{},#&*!|>'\"%@`0123456789.eE+-naNinf~";

proptest! {
    // A fixed seed: CI sees the same cases on every run (PROPTEST_RNG_SEED and
    // PROPTEST_CASES explore others); `regression_cases` keeps what they found.
    #![proptest_config(ProptestConfig {
        cases: 2000,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x00c0_ffee),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check_anything(&bytes);
    }

    #[test]
    fn edited_descriptions(
        which in 0usize..3,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..3, any::<prop::sample::Index>()), 1..6),
    ) {
        let mut bytes = bundled()[which].clone();
        for (at, kind, pick) in edits {
            let i = at.index(bytes.len().max(1)).min(bytes.len());
            let b = YAML_BYTES[pick.index(YAML_BYTES.len())];
            match kind {
                0 if i < bytes.len() => { bytes.remove(i); }
                1 => bytes.insert(i, b),
                _ if i < bytes.len() => bytes[i] = b,
                _ => bytes.push(b),
            }
        }
        check_anything(&bytes);
    }
}

/// Inputs the property tests once found wrong.
#[test]
fn regression_cases() {
    // A bare tag: its null value was placed on a line after the last one.
    check_anything(b"!");
}
