//! The `build.rs` front end, in the style of prost-build: a one-call
//! [`compile`] and a [`Builder`] for the options.
//!
//! ```no_run
//! // build.rs of a firmware crate
//! fn main() -> Result<(), cdpr_codegen::BuildError> {
//!     cdpr_codegen::compile("robots/my_robot.yaml")?;
//!     Ok(())
//! }
//! ```
//!
//! and in the firmware:
//!
//! ```text
//! mod robot {
//!     include!(concat!(env!("OUT_DIR"), "/my_robot.rs"));
//! }
//! ```
//!
//! The description's path is taken relative to the current directory, which
//! for a build script is the crate's manifest directory. The module is
//! written only when its bytes change (so an unchanged description does not
//! recompile the firmware), the module the same description was generated
//! into under an earlier name is removed (so renaming `name:` cannot leave an
//! `include!` compiling the old robot: it fails to find the file instead),
//! `cargo:rerun-if-changed` is printed for the
//! description (also when it is invalid, so that fixing it reruns the
//! script), and a bad description fails with every `PATH:LINE:COL` problem:
//! [`BuildError`]'s `Debug` is its `Display`, so returning it from `main`
//! prints the messages, not a struct dump, and exits non-zero without a
//! panic or backtrace.

use crate::Diagnostics;
use std::fmt;
use std::path::{Path, PathBuf};

/// Why a build-time generation failed.
#[non_exhaustive]
pub enum BuildError {
    /// The description has problems (each one a `PATH:LINE:COL: error: …` line).
    Invalid(Diagnostics),
    /// No output directory: neither `Builder::out_dir` nor `OUT_DIR` is set.
    NoOutDir,
    /// A module name that is not a plain file stem.
    BadModuleName(String),
    /// The emitter failed on a checked description: a bug of cdpr-codegen,
    /// not of the description.
    Emitter(crate::EmitError),
    /// Writing the module failed.
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Invalid(d) => write!(f, "{d}"),
            BuildError::NoOutDir => write!(
                f,
                "error: no output directory: OUT_DIR is not set (call from build.rs, or use Builder::out_dir)"
            ),
            BuildError::BadModuleName(name) => write!(
                f,
                "error: module name `{name}` is not usable as a file name; expected ASCII letters, digits and _"
            ),
            BuildError::Emitter(e) => write!(
                f,
                "error: {e} (a bug in cdpr-codegen: the description passed every check)"
            ),
            BuildError::Write { path, source } => {
                write!(f, "error: cannot write {}: {source}", path.display())
            }
        }
    }
}

/// The messages, as `Display` gives them: `main` returning `Err` prints `Debug`.
impl fmt::Debug for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f)?;
        fmt::Display::fmt(self, f)
    }
}

impl std::error::Error for BuildError {}

/// Options of a build-time generation.
#[derive(Clone, Debug, Default)]
pub struct Builder {
    out_dir: Option<PathBuf>,
    module_name: Option<String>,
    skip_rerun: bool,
    kernels: Option<crate::KernelForm>,
    shared_types: crate::SharedTypes,
}

impl Builder {
    /// Defaults: output in `OUT_DIR`, the file named after the robot, rerun lines printed.
    pub fn new() -> Self {
        Builder::default()
    }

    /// Write into `dir` instead of `OUT_DIR`.
    pub fn out_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// Name the file `<name>.rs` instead of after the robot's `name`.
    pub fn module_name(mut self, name: impl Into<String>) -> Self {
        self.module_name = Some(name.into());
        self
    }

    /// Write the QP's kernels this way whatever the description's
    /// `generator.kernels` says (a firmware that trades code size for speed
    /// for every robot it builds).
    pub fn kernels(mut self, kernels: crate::KernelForm) -> Self {
        self.kernels = Some(kernels);
        self
    }

    /// Where the module's size-free types (`Bound`, `QpStatus`, `StepStatus`,
    /// `TensionLimitsError`) are defined: in the module (the default, which
    /// keeps it self-contained), or `cdpr-types`' re-exported
    /// ([`SharedTypes::CdprTypes`](crate::SharedTypes::CdprTypes): the firmware then
    /// depends on `cdpr-types`, and its robots share one `StepStatus`).
    pub fn shared_types(mut self, shared_types: crate::SharedTypes) -> Self {
        self.shared_types = shared_types;
        self
    }

    /// Do not print `cargo:rerun-if-changed` (when not called from a build script).
    pub fn skip_rerun_if_changed(mut self) -> Self {
        self.skip_rerun = true;
        self
    }

    /// Generate the controller of `description`; returns the path of the module.
    pub fn compile(&self, description: impl AsRef<Path>) -> Result<PathBuf, BuildError> {
        let description = description.as_ref();
        if !self.skip_rerun {
            println!("cargo:rerun-if-changed={}", description.display());
        }
        let shown = description.display().to_string().replace('\\', "/");
        let bytes = crate::read_description(description, &shown).map_err(BuildError::Invalid)?;
        let checked = crate::check_source(&shown, &bytes).map_err(BuildError::Invalid)?;
        let name = self
            .module_name
            .clone()
            .unwrap_or_else(|| checked.robot.name.clone());
        if !valid_module_name(&name) {
            return Err(BuildError::BadModuleName(name));
        }
        let out_dir = match &self.out_dir {
            Some(dir) => dir.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let mut checked = checked;
        if let Some(kernels) = self.kernels {
            checked.generator.kernels = kernels;
        }
        let contents = crate::generate_with(&checked, &shown, self.shared_types)
            .map_err(BuildError::Emitter)?;
        let path = out_dir.join(format!("{name}.rs"));
        if crate::regen::same_file(&path, description) {
            return Err(BuildError::Write {
                path,
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "it is the description itself",
                ),
            });
        }
        std::fs::create_dir_all(&out_dir)
            .and_then(|()| crate::regen::write_file_if_changed(&path, &contents))
            .map_err(|source| BuildError::Write {
                path: path.clone(),
                source,
            })?;
        forget_previous_output(&out_dir, description, &name).map_err(|source| {
            BuildError::Write {
                path: out_dir.join(OUTPUTS_FILE),
                source,
            }
        })?;
        Ok(path)
    }
}

/// A plain file stem: ASCII letters, digits and `_`.
fn valid_module_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Which module each description was last generated into, one
/// `absolute description path<TAB>module` line per description, in the output directory.
const OUTPUTS_FILE: &str = ".cdpr-outputs";

/// Removes the module `description` was generated into before, when that was
/// another name (its `name:` or the builder's `module_name` changed), and
/// records the new one: an `include!` of the old file then fails to build
/// instead of compiling the old robot.
fn forget_previous_output(out_dir: &Path, description: &Path, module: &str) -> std::io::Result<()> {
    // Keyed by the absolute path, so that two crates sharing an output
    // directory, each with its own `robot.yaml`, are two descriptions; a path
    // that cannot be a record line is not recorded (nothing is removed for it).
    let key = std::fs::canonicalize(description)?;
    let Some(key) = key.to_str().filter(|k| !k.contains(['\t', '\n', '\r'])) else {
        return Ok(());
    };
    let record = out_dir.join(OUTPUTS_FILE);
    let previous = match std::fs::read_to_string(&record) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e),
    };
    let mut outputs: std::collections::BTreeMap<String, String> = previous
        .lines()
        .filter_map(|line| line.split_once('\t'))
        // Only module names the builder itself accepts: never a path.
        .filter(|(_, m)| valid_module_name(m))
        .map(|(d, m)| (d.to_owned(), m.to_owned()))
        .collect();
    if let Some(old) = outputs.insert(key.to_owned(), module.to_owned()) {
        // Another description may have taken the old name since: keep its module.
        let still_used = outputs.values().any(|m| *m == old);
        if old != module && !still_used {
            match std::fs::remove_file(out_dir.join(format!("{old}.rs"))) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
                _ => {}
            }
        }
    }
    // Descriptions that now write the same module: only the latest owns it.
    outputs.retain(|d, m| d == key || m != module);
    let text: String = outputs.iter().map(|(d, m)| format!("{d}\t{m}\n")).collect();
    crate::regen::write_file_if_changed(&record, &text).map(|_| ())
}

/// `Builder::new().compile(description)`.
pub fn compile(description: impl AsRef<Path>) -> Result<PathBuf, BuildError> {
    Builder::new().compile(description)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../robots")
            .join(name)
    }

    #[test]
    fn writes_once_and_only_when_changed() {
        let dir = std::env::temp_dir().join(format!("cdpr-builder-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let builder = Builder::new().out_dir(&dir).skip_rerun_if_changed();
        let path = builder.compile(robot("planar4.yaml")).unwrap();
        assert_eq!(path, dir.join("planar4.rs"));
        let first = std::fs::metadata(&path).unwrap().modified().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        builder.compile(robot("planar4.yaml")).unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().modified().unwrap(), first);
        let renamed = builder
            .clone()
            .module_name("arm")
            .compile(robot("planar4.yaml"))
            .unwrap();
        assert_eq!(renamed, dir.join("arm.rs"));
        assert!(matches!(
            builder
                .clone()
                .module_name("../x")
                .compile(robot("planar4.yaml")),
            Err(BuildError::BadModuleName(_))
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Renaming the robot removes the module of its old name, so that a
    /// firmware still including it fails to build instead of building the old robot.
    #[test]
    fn a_renamed_robot_leaves_no_stale_module() {
        let dir = std::env::temp_dir().join(format!("cdpr-builder-rename-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let source = std::fs::read_to_string(robot("planar4.yaml")).unwrap();
        let description = dir.join("robot.yaml");
        std::fs::write(&description, &source).unwrap();
        let builder = Builder::new()
            .out_dir(dir.join("out"))
            .skip_rerun_if_changed();
        let first = builder.compile(&description).unwrap();
        assert_eq!(first, dir.join("out/planar4.rs"));
        // Another description's module, which must survive.
        let other = builder
            .clone()
            .module_name("other")
            .compile(robot("planar4.yaml"))
            .unwrap();
        // Another crate's `robot.yaml` (same relative name, another robot) in the same output directory.
        std::fs::create_dir_all(dir.join("elsewhere")).unwrap();
        let neighbour = dir.join("elsewhere/robot.yaml");
        std::fs::write(
            &neighbour,
            source.replace("name: planar4", "name: neighbour"),
        )
        .unwrap();
        let neighbours = builder.compile(&neighbour).unwrap();
        std::fs::write(
            &description,
            source.replace("name: planar4", "name: renamed"),
        )
        .unwrap();
        let second = builder.compile(&description).unwrap();
        assert!(neighbours.exists(), "another crate's module went");
        assert_eq!(second, dir.join("out/renamed.rs"));
        assert!(!first.exists(), "the old module is still there");
        assert!(other.exists(), "another description's module went");
        // A module name chosen by the builder counts as a rename too.
        let third = builder
            .clone()
            .module_name("robot")
            .compile(&description)
            .unwrap();
        assert!(!second.exists() && third.exists() && other.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_bad_description_reports_every_problem() {
        let dir = std::env::temp_dir().join(format!("cdpr-builder-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("bad.yaml");
        std::fs::write(&file, "name: 3d\nmotion: sideways\n").unwrap();
        let err = Builder::new()
            .out_dir(&dir)
            .skip_rerun_if_changed()
            .compile(&file)
            .unwrap_err();
        let text = format!("{err:?}");
        assert!(
            text.contains("bad.yaml:1:7: error: `name` is `3d`"),
            "{text}"
        );
        assert!(text.contains("bad.yaml:2:9: error:"), "{text}");
        assert!(!dir.join("3d.rs").exists());
        let missing = Builder::new()
            .out_dir(&dir)
            .skip_rerun_if_changed()
            .compile(dir.join("none.yaml"));
        assert!(format!("{:?}", missing.unwrap_err())
            .contains("none.yaml:1:1: error: cannot read the file"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// `Builder::kernels` overrides the description's `generator.kernels`
    /// (gantry8 leaves it at auto: loops at 16 QP variables) and only that:
    /// the robot is the same.
    #[test]
    fn the_kernels_option_overrides_the_description() {
        let dir = std::env::temp_dir().join(format!("cdpr-builder-kernels-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let builder = Builder::new().out_dir(&dir).skip_rerun_if_changed();
        let read = |path: PathBuf| std::fs::read_to_string(path).unwrap();
        let described = read(builder.compile(robot("gantry8.yaml")).unwrap());
        let unrolled = read(
            builder
                .clone()
                .module_name("gantry8_unrolled")
                .kernels(crate::KernelForm::Unrolled)
                .compile(robot("gantry8.yaml"))
                .unwrap(),
        );
        // The unrolled form's factorisation is a function of its own.
        assert!(unrolled.contains("fn factor_free_block("));
        assert!(!described.contains("fn factor_free_block("));
        for module in [&described, &unrolled] {
            assert!(module.contains("pub const QP_SIZE: usize = 16;"));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// `Builder::shared_types` writes the module that re-exports cdpr-types'
    /// types; the default keeps them in the module.
    #[test]
    fn the_shared_types_option_reexports_cdpr_types() {
        let dir = std::env::temp_dir().join(format!("cdpr-builder-types-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let builder = Builder::new().out_dir(&dir).skip_rerun_if_changed();
        let read = |path: PathBuf| std::fs::read_to_string(path).unwrap();
        let own = read(builder.compile(robot("planar4.yaml")).unwrap());
        let shared = read(
            builder
                .clone()
                .module_name("planar4_shared")
                .shared_types(crate::SharedTypes::CdprTypes)
                .compile(robot("planar4.yaml"))
                .unwrap(),
        );
        let reexport = "pub use ::cdpr_types::{Bound, QpStatus, StepStatus, TensionLimitsError};";
        assert!(own.contains("pub enum StepStatus") && !own.contains(reexport));
        assert!(shared.contains(reexport) && !shared.contains("pub enum StepStatus"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
