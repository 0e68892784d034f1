//! # cdpr-codegen
//!
//! The controller generator behind every front end (the `cdpr` CLI, the
//! `build.rs` API and the proc-macro). A description is read and checked by
//! `cdpr-description` (**parse → validate → model**, re-exported here as
//! [`check_file`] and [`check_source`]); this crate does the last step,
//! **emit**: the robot's straight-line, fixed-size `no_std` controller
//! module, formatted with prettyplease, re-parsed with syn, deterministic.
//!
//! The front ends only render what the pipeline returns: [`compile`] and
//! [`Builder`] for `build.rs`, [`regen`] and [`generate_source`] for the CLI,
//! and the same [`generate_source`] for the `cdpr-macros` proc-macro;
//! [`generate`] emits a robot already checked.
//!
//! ```
//! let src = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar4.yaml")).unwrap();
//! let checked = cdpr_codegen::check_source("robots/planar4.yaml", &src).unwrap();
//! let module = cdpr_codegen::generate(&checked, "robots/planar4.yaml").unwrap();
//! assert!(module.starts_with("// @generated"));
//!
//! let err = cdpr_codegen::check_source("bad.yaml", b"name: 3d\n").unwrap_err();
//! assert!(err.to_string().contains("bad.yaml:1:7: error: `name` is `3d`"));
//! ```

// `!(x > floor)` is how the runtime rejects NaN along with small values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod builder;
mod emit;
pub mod regen;
mod runtime;

pub use builder::{compile, BuildError, Builder};
pub use cdpr_description::generator::{GeneratorOptions, KernelForm};
pub use cdpr_description::{
    check_file, check_source, read_description, Checked, Diagnostic, Diagnostics,
};
pub use emit::{EmitError, SharedTypes};

use std::path::Path;

/// The controller module of a checked robot (`file` names its description
/// in the `@generated` line). An error here is a bug of the emitter, never a
/// problem of the description: every value was checked before.
/// Its size-free types are defined in the module ([`SharedTypes::InModule`]).
pub fn generate(checked: &Checked, file: &str) -> Result<String, EmitError> {
    generate_with(checked, file, SharedTypes::InModule)
}

/// [`generate`], with the size-free types where `shared_types` says.
pub(crate) fn generate_with(
    checked: &Checked,
    file: &str,
    shared_types: SharedTypes,
) -> Result<String, EmitError> {
    emit::emit(&checked.robot, &checked.generator, shared_types, file)
}

/// The generated controller module of the description in `bytes` (`file` names it
/// in messages and in the `@generated` line): [`BuildError::Invalid`] with
/// every problem of the description, or [`BuildError::Emitter`] for a bug of
/// the emitter on a description that passed every check.
pub fn generate_source(file: &str, bytes: &[u8]) -> Result<String, BuildError> {
    let checked = check_source(file, bytes).map_err(BuildError::Invalid)?;
    generate(&checked, file).map_err(BuildError::Emitter)
}

/// [`generate_source`] on the file at `path`.
pub fn generate_file(path: impl AsRef<Path>) -> Result<String, BuildError> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    let bytes = read_description(path, &shown).map_err(BuildError::Invalid)?;
    generate_source(&shown, &bytes)
}
