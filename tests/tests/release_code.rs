//! The optimised machine code of every generated controller, built on its
//! own as a `no_std` crate exactly as a firmware crate would build it:
//!
//! - it references no panic machinery, no allocator and no unwinding, which
//!   proves that `step` has no panicking path (no failing index, no unwrap,
//!   no overflow check) rather than only claiming it;
//! - it prints, per robot, the generated lines, the release compile time and
//!   the machine-code size of `step` and of everything it calls.
//!
//! Each module is compiled in a scratch crate under
//! `target/generated-release/` with its own target directory, so that this
//! does not contend with the workspace's own build.

use cdpr_codegen::regen::descriptions;
use cdpr_tests::{cargo, root};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// Symbols whose presence would mean a way to panic, allocate or unwind.
const FORBIDDEN: &[&str] = &[
    "panic",
    "__rust_alloc",
    "_Unwind",
    "unwrap_failed",
    "expect_failed",
];

struct Report {
    lines: usize,
    compile_seconds: f64,
    step_bytes: u64,
    text_bytes: u64,
}

fn build_release(name: &str, source: &str, scratch: &Path) -> Report {
    let dir = scratch.join(name);
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let manifest = format!(
        "[package]\nname = \"release_{name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
         [dependencies]\nlibm = \"=0.2.16\"\n\n[profile.release]\ncodegen-units = 1\n\n[workspace]\n"
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    std::fs::write(dir.join("src/lib.rs"), format!("#![no_std]\n{source}")).unwrap();
    let target = scratch.join("target");
    let run = |touch: bool| {
        if touch {
            // Rewrite the source so that the timed build compiles it (and only it).
            std::fs::write(dir.join("src/lib.rs"), format!("#![no_std]\n{source}\n")).unwrap();
        }
        let start = Instant::now();
        let out = cargo()
            .args([
                "build",
                "--release",
                "--offline",
                "--quiet",
                "--manifest-path",
            ])
            .arg(dir.join("Cargo.toml"))
            .arg("--target-dir")
            .arg(&target)
            .output()
            .expect("cargo runs");
        assert!(
            out.status.success(),
            "{name}: release build failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        start.elapsed().as_secs_f64()
    };
    run(false); // dependencies
    let compile_seconds = run(true);
    let rlib = target.join(format!("release/librelease_{name}.rlib"));
    let undefined = Command::new("nm")
        .arg("-u")
        .arg(&rlib)
        .output()
        .expect("nm runs (binutils)");
    assert!(
        undefined.status.success(),
        "nm -u failed on {}",
        rlib.display()
    );
    let undefined = String::from_utf8_lossy(&undefined.stdout).into_owned();
    let bad: Vec<&str> = undefined
        .lines()
        .filter(|l| FORBIDDEN.iter().any(|f| l.contains(f)))
        .collect();
    assert!(
        bad.is_empty(),
        "{name}: the optimised controller can panic, allocate or unwind; it references:\n  {}",
        bad.join("\n  ")
    );
    let sizes = Command::new("nm")
        .args(["-S", "-C"])
        .arg(&rlib)
        .output()
        .expect("nm runs");
    let sizes = String::from_utf8_lossy(&sizes.stdout).into_owned();
    let mut step_bytes = 0;
    let mut text_bytes = 0;
    for line in sizes.lines() {
        let fields: Vec<&str> = line.splitn(4, ' ').collect();
        let [_, size, kind, symbol] = fields[..] else {
            continue;
        };
        if !kind.eq_ignore_ascii_case("t") {
            continue;
        }
        let size = u64::from_str_radix(size, 16).unwrap_or(0);
        text_bytes += size;
        if symbol.ends_with("Controller::step") {
            step_bytes = size;
        }
    }
    assert!(
        step_bytes > 0,
        "{name}: no Controller::step symbol in\n{sizes}"
    );
    Report {
        lines: source.lines().count(),
        compile_seconds,
        step_bytes,
        text_bytes,
    }
}

#[test]
fn optimised_controllers_cannot_panic_or_allocate() {
    let root = root();
    let scratch = root.join("target/generated-release");
    // The self-contained form a firmware builds by default (`generated/` holds
    // the shared-types form, which differs in its size-free types only).
    let paths = descriptions(&root).unwrap_or_else(|e| panic!("{e}"));
    let mut table = String::from("robot        lines  release compile  step (own)  whole module\n");
    let mut modules: Vec<(String, String)> = paths
        .iter()
        .map(|path| {
            let contents = cdpr_codegen::generate_file(path).unwrap_or_else(|e| panic!("{e}"));
            (
                path.file_stem().unwrap().to_string_lossy().into_owned(),
                contents,
            )
        })
        .collect();
    // The unrolled kernels, which no bundled robot takes (what `generator.kernels: auto` gives up to 4 QP variables).
    let unrolled = cdpr_codegen::Builder::new()
        .out_dir(scratch.join("unrolled-source"))
        .module_name("gantry8_unrolled")
        .kernels(cdpr_codegen::KernelForm::Unrolled)
        .skip_rerun_if_changed()
        .compile(root.join("robots/gantry8.yaml"))
        .unwrap_or_else(|e| panic!("{e:?}"));
    let contents = std::fs::read_to_string(unrolled).unwrap();
    assert!(
        contents.contains("fn factor_free_block("),
        "gantry8_unrolled is not the unrolled form"
    );
    modules.push(("gantry8_unrolled".into(), contents));
    for (name, contents) in &modules {
        let r = build_release(name, contents, &scratch);
        table.push_str(&format!(
            "{name:<12} {:>5}  {:>13.1} s  {:>8.1} KiB  {:>11.1} KiB\n",
            r.lines,
            r.compile_seconds,
            r.step_bytes as f64 / 1024.0,
            r.text_bytes as f64 / 1024.0
        ));
    }
    eprintln!("{table}");
}
