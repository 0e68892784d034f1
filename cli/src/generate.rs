//! `cdpr generate` and `cdpr regen`.

use cdpr_codegen::regen::{
    generated_files, out_of_date, stale_files, write_if_changed, GeneratedFile,
};
use std::path::Path;
use std::process::ExitCode;

/// Print or write one robot's module.
pub fn generate(robot: &Path, output: Option<&Path>) -> ExitCode {
    let code = match cdpr_codegen::generate_file(robot) {
        Ok(code) => code,
        Err(diagnostics) => {
            eprintln!("{diagnostics}");
            eprintln!(
                "error: {} has {} problem(s); nothing generated",
                robot.display(),
                diagnostics.len()
            );
            return ExitCode::FAILURE;
        }
    };
    match output {
        None => {
            print!("{code}");
            ExitCode::SUCCESS
        }
        Some(path) => {
            let file = GeneratedFile {
                path: path.display().to_string(),
                contents: code,
            };
            match write_if_changed(Path::new(""), &[file]) {
                Ok(written) if written.is_empty() => {
                    eprintln!("{} is up to date", path.display());
                    ExitCode::SUCCESS
                }
                Ok(_) => {
                    eprintln!("wrote {}", path.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: cannot write {}: {e}", path.display());
                    ExitCode::FAILURE
                }
            }
        }
    }
}

/// Rewrite (or with `check`, compare) generated/.
pub fn regen(root: &Path, check: bool) -> ExitCode {
    let files = match generated_files(root) {
        Ok(files) => files,
        Err(e) => {
            eprintln!("{e}");
            eprintln!("error: generated/ not updated");
            return ExitCode::FAILURE;
        }
    };
    if check {
        let stale: Vec<String> = out_of_date(root, &files)
            .into_iter()
            .map(|s| s.path)
            .collect();
        if stale.is_empty() {
            println!("generated/ is up to date ({} files)", files.len());
            return ExitCode::SUCCESS;
        }
        for path in stale {
            eprintln!("{path} is out of date");
        }
        eprintln!("error: run `cdpr regen` (or `CDPR_BLESS=1 cargo test`) to update generated/");
        return ExitCode::FAILURE;
    }
    for path in stale_files(root, &files) {
        match std::fs::remove_file(root.join(&path)) {
            Ok(()) => println!("removed {path}"),
            Err(e) => {
                eprintln!("error: cannot remove {path}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    match write_if_changed(root, &files) {
        Ok(written) => {
            for path in &written {
                println!("wrote {path}");
            }
            println!(
                "generated/ is up to date ({} files, {} rewritten)",
                files.len(),
                written.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write generated/: {e}");
            ExitCode::FAILURE
        }
    }
}
