//! `cdpr generate` and `cdpr regen`.

use crate::shown;
use cdpr_codegen::regen::{
    generated_files, out_of_date, same_file, stale_files, write_if_changed, GeneratedFile,
};
use std::path::Path;
use std::process::ExitCode;

/// Print or write one robot's module.
pub fn generate(robot: &Path, output: Option<&Path>) -> ExitCode {
    if let Some(path) = output.filter(|p| same_file(p, robot)) {
        errln!(
            "error: the output {} is the description itself; expected another file for the generated module",
            shown(path)
        );
        return ExitCode::FAILURE;
    }
    let code = match cdpr_codegen::generate_file(robot) {
        Ok(code) => code,
        Err(cdpr_codegen::BuildError::Invalid(diagnostics)) => {
            errln!("{diagnostics}");
            errln!(
                "error: {} has {} problem(s); nothing generated",
                shown(robot),
                diagnostics.len()
            );
            return ExitCode::FAILURE;
        }
        Err(other) => {
            errln!("{other}");
            return ExitCode::FAILURE;
        }
    };
    match output {
        None => {
            out!("{code}");
            ExitCode::SUCCESS
        }
        Some(path) => {
            let file = GeneratedFile {
                path: path.display().to_string(),
                contents: code,
            };
            match write_if_changed(Path::new(""), &[file]) {
                Ok(written) if written.is_empty() => {
                    errln!("{} is up to date", shown(path));
                    ExitCode::SUCCESS
                }
                Ok(_) => {
                    errln!("wrote {}", shown(path));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    errln!("error: cannot write {}: {e}", shown(path));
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
            errln!("{e}");
            errln!("error: generated/ not updated");
            return ExitCode::FAILURE;
        }
    };
    if check {
        let stale = out_of_date(root, &files);
        if stale.is_empty() {
            outln!("generated/ is up to date ({} files)", files.len());
            return ExitCode::SUCCESS;
        }
        for s in stale {
            errln!("{} is out of date: it {}", s.path, s.problem);
        }
        errln!("error: run `cdpr regen` (or `CDPR_BLESS=1 cargo test`) to update generated/");
        return ExitCode::FAILURE;
    }
    for path in stale_files(root, &files) {
        match std::fs::remove_file(root.join(&path)) {
            Ok(()) => outln!("removed {path}"),
            Err(e) => {
                errln!("error: cannot remove {path}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    match write_if_changed(root, &files) {
        Ok(written) => {
            for path in &written {
                outln!("wrote {path}");
            }
            outln!(
                "generated/ is up to date ({} files, {} rewritten)",
                files.len(),
                written.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            errln!("error: cannot write generated/: {e}");
            ExitCode::FAILURE
        }
    }
}
