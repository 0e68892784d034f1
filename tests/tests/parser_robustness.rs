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
            // Inside the file, its lines counted as the readers count them (LF, CR LF, CR).
            cdpr_fuzz_harness::assert_located(&diagnostics, &[("fuzz.yaml", bytes)]);
            for d in diagnostics.iter() {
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

/// A structurally valid description: every field present with the right
/// type and shape, the values random (some outside what the rules allow,
/// most inside). The text of a YAML file, and whether it is planar.
fn random_description(planar: bool, cables: usize, hp: usize, hc: usize, values: &[f64]) -> String {
    let v = |i: usize| values[i % values.len()];
    let point = |i: usize, scale: f64| {
        if planar {
            format!("[{}, {}]", scale * v(i), scale * v(i + 1))
        } else {
            format!(
                "[{}, {}, {}]",
                scale * v(i),
                scale * v(i + 1),
                scale * v(i + 2)
            )
        }
    };
    let n = if planar { 3 } else { 6 };
    let mut text = format!(
        "name: fuzzed\nmotion: {}\ngravity: {}\nplatform:\n  mass: {}\n  inertia: {}\ncables:\n",
        if planar { "planar" } else { "spatial" },
        if planar {
            "[0, -9.81]".to_string()
        } else {
            "[0, 0, -9.81]".to_string()
        },
        5.0 + 20.0 * v(0).abs(),
        if planar {
            format!("{}", 0.5 + v(1).abs())
        } else {
            format!(
                "[{}, {}, {}]",
                0.5 + v(1).abs(),
                0.5 + v(2).abs(),
                0.5 + v(3).abs()
            )
        },
    );
    for i in 0..cables {
        // Drawing points on a box around the origin, attachment points on the platform.
        let angle = 2.0 * std::f64::consts::PI * (i as f64 + 0.3 * v(10 + i)) / cables as f64;
        let (c, s) = (angle.cos(), angle.sin());
        let frame = if planar {
            format!("[{:.4}, {:.4}]", 2.0 * c, 2.0 * s)
        } else {
            format!(
                "[{:.4}, {:.4}, {:.4}]",
                2.0 * c,
                2.0 * s,
                if i % 2 == 0 { 2.0 } else { -0.5 }
            )
        };
        let platform = point(20 + 3 * i, 0.2);
        text += &format!("  - {{ frame: {frame}, platform: {platform} }}\n");
    }
    let weights: Vec<String> = (0..2 * n)
        .map(|i| {
            format!(
                "{}",
                if i < n { 1e4 } else { 1e-2 } * (0.5 + v(40 + i).abs())
            )
        })
        .collect();
    text += &format!(
        "tension: {{ min: {}, max: {} }}\nhome: [{}]\nmpc:\n  dt: {}\n  prediction_horizon: {hp}\n  control_horizon: {hc}\n  weights: {{ state: [{}], tension: {}, tension_rate: {} }}\n",
        10.0 * v(50).abs(),
        300.0 + 500.0 * v(51).abs(),
        vec!["0"; n].join(", "),
        0.005 + 0.02 * v(52).abs(),
        weights.join(", "),
        1e-3 * v(53).abs(),
        0.1 * v(54).abs(),
    );
    text
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x0dd_ba11),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    /// Structurally valid descriptions through the whole pipeline: checking
    /// and generating never panic, and what is accepted generates code that
    /// parses with syn.
    #[test]
    fn valid_shapes_generate_code_that_parses(
        planar in any::<bool>(),
        extra in 1usize..4,
        hp in 1usize..5,
        hc_less in 0usize..3,
        values in proptest::collection::vec(-1.0f64..1.0, 64),
    ) {
        let n = if planar { 3 } else { 6 };
        let cables = n + extra;
        let hc = hp.saturating_sub(hc_less).max(1);
        let text = random_description(planar, cables, hp, hc, &values);
        check_anything(text.as_bytes());
        if let Ok(source) = cdpr_codegen::generate_source("fuzz.yaml", text.as_bytes()) {
            prop_assert!(source.starts_with("// @generated"), "{}", &source[..80.min(source.len())]);
            prop_assert!(syn::parse_file(&source).is_ok(), "generated code does not parse for\n{text}");
        }
    }
}

/// The shapes above are mostly accepted: otherwise the property would test
/// only the rejection path.
#[test]
fn most_random_shapes_are_accepted() {
    let mut accepted = 0;
    let mut rng = cdpr_tests::rng(7);
    for k in 0..40 {
        use rand::Rng;
        let planar = k % 2 == 0;
        let values: Vec<f64> = (0..64).map(|_| rng.random_range(-1.0..1.0)).collect();
        let n = if planar { 3 } else { 6 };
        let text = random_description(planar, n + 2, 3, 2, &values);
        accepted += usize::from(check_source("fuzz.yaml", text.as_bytes()).is_ok());
    }
    assert!(accepted >= 20, "only {accepted} of 40 accepted");
}
