//! How the generated controller's cost grows with the cable count m and the
//! horizons h_p, h_c: generation time, generated lines, release compile
//! time, machine code of `step` (its own symbol, and everything it calls),
//! and the median `step` time, each module built alone in release in a
//! scratch crate under `target/scaling/` (as a firmware crate would build it).
//!
//! `cargo run --release -p cdpr-bench --example scaling [-- --quick]`
//! prints a Markdown table (BENCHMARKS.md). `--quick` runs three configurations.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The description of `base` with other horizons (and, for m = 12, four more cables).
fn description(base: &str, hp: usize, hc: usize, kernels: &str) -> String {
    let file = if base == "hrpcable12" {
        "hrpcable.yaml"
    } else {
        base
    };
    let mut text = std::fs::read_to_string(root().join("robots").join(file)).unwrap();
    let set = |text: &mut String, key: &str, value: usize| {
        let start = text
            .find(&format!("  {key}:"))
            .unwrap_or_else(|| panic!("{key} in {base}"));
        let end = start + text[start..].find('\n').unwrap();
        text.replace_range(start..end, &format!("  {key}: {value}"));
    };
    set(&mut text, "prediction_horizon", hp);
    set(&mut text, "control_horizon", hc);
    text += &format!("\ngenerator:\n  kernels: {kernels}\n");
    if base == "hrpcable12" {
        let extra = "  - { frame: [0.0, -1.85, 3.02], platform: [0.0, 0.2021, 0.2] }\n  - { frame: [0.0, 1.85, 3.02], platform: [0.0, -0.2021, 0.2] }\n  - { frame: [-4.0, 0.0, 0.25], platform: [-0.25, 0.0, -0.25] }\n  - { frame: [4.0, 0.0, 0.25], platform: [0.25, 0.0, -0.25] }\n";
        let at = text.find("tension:").unwrap();
        text.insert_str(at, extra);
        text = text.replace("name: hrpcable", "name: hrpcable12");
    }
    text
}

struct Row {
    label: String,
    m: usize,
    hp: usize,
    hc: usize,
    generate_ms: f64,
    lines: usize,
    compile_s: f64,
    step_bytes: u64,
    text_bytes: u64,
    step_us: f64,
}

/// A main that times `step` at home under a hold reference after warming up.
const TIMING_MAIN: &str = r#"
mod controller { include!("controller.rs"); }
use controller::*;
fn main() {
    let mut c = Controller::new();
    let mut reference = [[0.0; STATE_DIM]; PREDICTION_HORIZON];
    for row in reference.iter_mut() { row[..DOF].copy_from_slice(&HOME); }
    let m = Measurements { motor_positions: Controller::motor_positions_at(&HOME), motor_velocities: [0.0; CABLES], tensions: HOLD_TENSIONS };
    for _ in 0..200 { core::hint::black_box(c.step(&m, &reference)); }
    let mut times = Vec::with_capacity(2000);
    for k in 0..2000 {
        let mut y = reference;
        y[0][0] += 1e-4 * ((k % 7) as f64 - 3.0);
        let start = std::time::Instant::now();
        core::hint::black_box(c.step(core::hint::black_box(&m), core::hint::black_box(&y)));
        times.push(start.elapsed().as_nanos() as u64);
    }
    times.sort_unstable();
    println!("{}", times[times.len() / 2]);
}
"#;

/// Code size of `exe`: `step` itself, and every symbol of the controller module.
fn code_size(exe: &std::path::Path) -> Result<(u64, u64), String> {
    let nm = Command::new("nm")
        .args(["--size-sort", "-S", "-C"])
        .arg(exe)
        .output()
        .map_err(|e| e.to_string())?;
    let (mut step_bytes, mut text_bytes) = (0u64, 0u64);
    for line in String::from_utf8_lossy(&nm.stdout).lines() {
        let parts: Vec<&str> = line.splitn(4, ' ').collect();
        if parts.len() < 4 || !matches!(parts[2], "t" | "T") {
            continue;
        }
        let size = u64::from_str_radix(parts[1], 16).unwrap_or(0);
        if parts[3].contains("controller::") {
            text_bytes += size;
            if parts[3].ends_with("Controller::step") {
                step_bytes = size;
            }
        }
    }
    Ok((step_bytes, text_bytes))
}

fn measure(
    label: &str,
    base: &str,
    m: usize,
    hp: usize,
    hc: usize,
    kernels: &str,
) -> Result<Row, String> {
    let text = description(base, hp, hc, kernels);
    let start = Instant::now();
    let source =
        cdpr_codegen::generate_source("scaled.yaml", text.as_bytes()).map_err(|d| d.to_string())?;
    let generate_ms = start.elapsed().as_secs_f64() * 1e3;
    let lines = source.lines().count();
    let scratch = root().join("target").join("scaling");
    let name = format!(
        "{}_m{m}_hp{hp}_hc{hc}_{kernels}",
        base.trim_end_matches(".yaml")
    );
    let dir = scratch.join(&name);
    std::fs::create_dir_all(dir.join("src")).map_err(|e| e.to_string())?;
    std::fs::write(
        dir.join("Cargo.toml"),
        format!("[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[dependencies]\nlibm = \"0.2\"\n\n[profile.release]\ncodegen-units = 1\n\n[workspace]\n"),
    )
    .map_err(|e| e.to_string())?;
    std::fs::write(dir.join("src/controller.rs"), &source).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("src/main.rs"), TIMING_MAIN).map_err(|e| e.to_string())?;
    let target = scratch.join("target");
    let build = |touch: bool| -> Result<f64, String> {
        if touch {
            std::fs::write(dir.join("src/controller.rs"), format!("{source}\n"))
                .map_err(|e| e.to_string())?;
        }
        let start = Instant::now();
        let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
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
            .env_remove("RUSTFLAGS")
            .output()
            .map_err(|e| e.to_string())?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).into_owned());
        }
        Ok(start.elapsed().as_secs_f64())
    };
    build(false)?;
    let compile_s = build(true)?;
    let exe = target.join("release").join(&name);
    let run = Command::new(&exe).output().map_err(|e| e.to_string())?;
    let step_ns: f64 = String::from_utf8_lossy(&run.stdout)
        .trim()
        .parse()
        .map_err(|e| format!("{e}"))?;
    let (step_bytes, text_bytes) = code_size(&exe)?;
    Ok(Row {
        label: label.into(),
        m,
        hp,
        hc,
        generate_ms,
        lines,
        compile_s,
        step_bytes,
        text_bytes,
        step_us: step_ns / 1e3,
    })
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let mut configs: Vec<(&str, &str, usize, usize, usize, &str)> = vec![
        ("HRPCable", "hrpcable.yaml", 8, 6, 3, "auto"),
        ("HRPCable", "hrpcable.yaml", 8, 6, 3, "unrolled"),
    ];
    if !quick {
        for hc in [1, 2, 5, 8] {
            configs.push(("h_c", "hrpcable.yaml", 8, 24, hc, "auto"));
        }
        for hp in [3, 12, 24] {
            configs.push(("h_p", "hrpcable.yaml", 8, hp, 3, "auto"));
        }
        configs.push(("m", "planar4.yaml", 4, 6, 3, "auto"));
        configs.push(("m", "spatial7.yaml", 7, 6, 3, "auto"));
        configs.push(("m", "hrpcable12", 12, 6, 3, "auto"));
        configs.push(("m, h_c", "hrpcable12", 12, 24, 8, "auto"));
        // The other form than auto's, for each size above: where the threshold lies.
        configs.push(("h_c", "planar4.yaml", 4, 6, 1, "auto"));
        configs.push(("forced", "planar4.yaml", 4, 6, 1, "loops"));
        configs.push(("forced", "hrpcable.yaml", 8, 24, 1, "unrolled"));
        configs.push(("forced", "planar4.yaml", 4, 6, 3, "unrolled"));
        configs.push(("forced", "hrpcable.yaml", 8, 24, 2, "unrolled"));
        configs.push(("forced", "hrpcable.yaml", 8, 24, 5, "unrolled"));
        configs.push(("forced", "hrpcable.yaml", 8, 24, 8, "unrolled"));
    } else {
        configs.push(("m", "planar4.yaml", 4, 6, 3, "auto"));
    }
    println!("| varied | m | h_p | h_c | QP variables | kernels | generation | lines | release compile | `step` symbol | whole module | median `step` |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (label, base, m, hp, hc, kernels) in configs {
        let form = match kernels {
            "auto" if m * hc > cdpr_codegen::KernelForm::AUTO_UNROLL_LIMIT => "auto: loops",
            "auto" => "auto: unrolled",
            k => k,
        };
        match measure(label, base, m, hp, hc, kernels) {
            Ok(r) => println!(
                "| {} | {} | {} | {} | {} | {form} | {:.0} ms | {} | {:.1} s | {:.1} KiB | {:.1} KiB | {:.2} µs |",
                r.label, r.m, r.hp, r.hc, r.m * r.hc, r.generate_ms, r.lines, r.compile_s,
                r.step_bytes as f64 / 1024.0, r.text_bytes as f64 / 1024.0, r.step_us
            ),
            Err(e) => println!("| {label} | {m} | {hp} | {hc} | {} | {form} | failed: {} |", m * hc, e.lines().next().unwrap_or("")),
        }
    }
}
