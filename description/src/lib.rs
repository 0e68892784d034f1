//! # cdpr-description
//!
//! The front end shared by every tool of cdpr-mpc: a robot description (and
//! the simulator's plant files and trajectories) read, checked and turned
//! into the model the rest works from, **parse → validate → model**.
//!
//! * parse: [`yaml`] reads the bytes into a tree that keeps positions;
//! * validate: [`decode`] decodes the fields, [`validate`] applies the
//!   rules; every problem is collected as a [`Diagnostic`]
//!   (`FILE:LINE:COL: error: <what is wrong>; <what is allowed>`) and the
//!   pipeline stops before the model if there is any;
//! * model: a validated [`cdpr_reference::robot::Robot`] in a [`Checked`],
//!   with what [`derive`](mod@derive) filled in and the `plant:` section.
//!
//! Emitting the controller is `cdpr-codegen`'s job; this crate knows nothing
//! of code. It is its own crate so that the CLI, the simulator's files and
//! the tests read descriptions exactly as a firmware's `build.rs` does,
//! without depending on the emitter.
//!
//! ```
//! let src = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/hrpcable.yaml")).unwrap();
//! let checked = cdpr_description::check_source("robots/hrpcable.yaml", &src).unwrap();
//! assert_eq!(checked.robot.cable_count(), 8);
//!
//! let err = cdpr_description::check_source("bad.yaml", b"name: 3d\n").unwrap_err();
//! assert!(err.to_string().contains("bad.yaml:1:7: error: `name` is `3d`"));
//! ```

// `!(x > floor)` is how this crate rejects NaN along with small values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod decode;
pub mod derive;
pub mod diagnostics;
pub mod generator;
pub mod limits;
pub mod plant_section;
pub mod schema;
#[cfg(feature = "trajectory")]
pub mod trajectory;
pub mod validate;
pub mod yaml;

pub use diagnostics::{Diagnostic, Diagnostics};

use cdpr_reference::robot::Robot;
use diagnostics::Reporter;
use std::path::Path;
use yaml::Mark;

/// A robot that passed every rule.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The validated robot.
    pub robot: Robot,
    /// The values the description left out and that were derived from the
    /// robot ([`derive`](mod@derive)), in the order they were derived.
    pub derived: Vec<derive::Derived>,
    /// How far inside the tension limits the home pose can be held, N.
    pub home_margin: f64,
    /// The simulated plant's parameters (`plant:`), for the simulator.
    pub plant: validate::PlantSection,
    /// How the controller's code is to be written (`generator:`).
    pub generator: generator::GeneratorOptions,
}

/// The YAML tree of `bytes` ([`yaml::read_document`]), or None with the
/// problems reported: `what` names the kind of file in an encoding error,
/// `expected` is the help of an empty one. Descriptions, plant files and
/// trajectories are all read through here.
pub(crate) fn read_tree(
    report: &mut Reporter,
    bytes: &[u8],
    what: &str,
    expected: &str,
) -> Option<yaml::Node> {
    match yaml::read_document(bytes, what) {
        Ok(Some(root)) => Some(root),
        Ok(None) => {
            report.error(
                Mark::at(1, 1),
                "the file is empty (no YAML document)",
                format!("expected {expected}"),
            );
            None
        }
        Err(errors) => {
            for e in errors {
                report.error(e.mark, e.message, e.help);
            }
            None
        }
    }
}

/// The YAML tree of a description, or None with the problems reported.
fn parse_tree(report: &mut Reporter, bytes: &[u8]) -> Option<yaml::Node> {
    read_tree(report, bytes, "a YAML robot description", decode::help(""))
}

/// Decode, validate and model a parsed description.
fn check_tree(report: Reporter, root: &yaml::Node) -> Result<Checked, Diagnostics> {
    check_tree_with(report, root, &Tuning::default())
}

/// How the values a description leaves out are derived ([`derive`](mod@derive)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tuning {
    /// The dimensionless constants of the derivation.
    pub knobs: cdpr_reference::tuning::Knobs,
    /// Derive the MPC weights, the tension-loop gains and the disturbance
    /// gain even where the description gives them (what `cdpr tune` searches).
    pub rederive: bool,
}

fn check_tree_with(
    mut report: Reporter,
    root: &yaml::Node,
    tuning: &Tuning,
) -> Result<Checked, Diagnostics> {
    let mut raw = decode::decode(root, &mut report);
    if tuning.rederive {
        raw.state_weights = None;
        raw.tension_weight = None;
        raw.tension_rate_weight = None;
        raw.kp = None;
        raw.ki = None;
        raw.disturbance_gain = None;
    }
    let built = validate::build(&raw, &mut report, &tuning.knobs);
    let margin = built
        .as_ref()
        .and_then(|(r, _)| validate::check_model(r, &raw, &mut report));
    match (built, margin) {
        (Some((robot, derived)), Some(home_margin)) if report.count() == 0 => Ok(Checked {
            robot,
            derived,
            home_margin,
            plant: validate::plant_section(&raw),
            generator: generator::GeneratorOptions {
                kernels: raw
                    .kernels
                    .as_ref()
                    .map_or_else(Default::default, |k| k.value),
            },
        }),
        _ => Err(report.finish()),
    }
}

/// Run parse and validate on the bytes of a description; `file` names it in messages.
pub fn check_source(file: &str, bytes: &[u8]) -> Result<Checked, Diagnostics> {
    check_source_tuned(file, bytes, &Tuning::default())
}

/// [`check_source`] with the derived values computed as `tuning` says.
pub fn check_source_tuned(
    file: &str,
    bytes: &[u8],
    tuning: &Tuning,
) -> Result<Checked, Diagnostics> {
    let mut report = Reporter::new(file);
    match parse_tree(&mut report, bytes) {
        Some(root) => check_tree_with(report, &root, tuning),
        None => Err(report.finish()),
    }
}

/// `node` with every mark pointing into the base file (origin 1).
fn from_base(mut node: yaml::Node) -> yaml::Node {
    node.mark.origin = 1;
    node.kind = match node.kind {
        yaml::NodeKind::Sequence(items) => {
            yaml::NodeKind::Sequence(items.into_iter().map(from_base).collect())
        }
        yaml::NodeKind::Mapping(pairs) => yaml::NodeKind::Mapping(
            pairs
                .into_iter()
                .map(|(k, v)| (from_base(k), from_base(v)))
                .collect(),
        ),
        scalar => scalar,
    };
    node
}

/// `over` laid on `base`: mappings merge key by key (recursively), anything
/// else in `over` replaces what `base` has.
fn overlay(base: &yaml::Node, over: &yaml::Node) -> yaml::Node {
    use yaml::NodeKind::{Mapping, Scalar};
    let key_text = |k: &yaml::Node| match &k.kind {
        Scalar { text, .. } => Some(text.clone()),
        _ => None,
    };
    match (&base.kind, &over.kind) {
        (Mapping(base_pairs), Mapping(over_pairs)) => {
            let mut pairs: Vec<(yaml::Node, yaml::Node)> = base_pairs
                .iter()
                .map(|(k, v)| {
                    let replaced = over_pairs
                        .iter()
                        .find(|(ok, _)| key_text(ok).is_some() && key_text(ok) == key_text(k));
                    match replaced {
                        Some((ok, ov)) => (ok.clone(), overlay(v, ov)),
                        None => (k.clone(), v.clone()),
                    }
                })
                .collect();
            for (ok, ov) in over_pairs {
                let known = base_pairs
                    .iter()
                    .any(|(k, _)| key_text(ok).is_some() && key_text(k) == key_text(ok));
                if !known {
                    pairs.push((ok.clone(), ov.clone()));
                }
            }
            yaml::Node {
                kind: Mapping(pairs),
                mark: over.mark,
            }
        }
        _ => over.clone(),
    }
}

/// A plant description for the simulator (`cdpr simulate --plant`): the
/// controller's description `base` with the plant file `bytes` laid over it
/// key by key, so the plant file holds only what differs (say
/// `platform: { mass: 34.5 }` or other `cables`; sequences are replaced
/// whole). The result passes every rule of a description; messages name
/// `file`, or `base_file` for a problem in the base itself.
pub fn check_plant_source(
    file: &str,
    bytes: &[u8],
    base_file: &str,
    base_bytes: &[u8],
) -> Result<Checked, Diagnostics> {
    let mut base_report = Reporter::new(base_file);
    let Some(base) = parse_tree(&mut base_report, base_bytes) else {
        return Err(base_report.finish());
    };
    let mut report = Reporter::with_base(file, base_file);
    let Some(over) = parse_tree(&mut report, bytes) else {
        return Err(report.finish());
    };
    // What the plant file does not replace is reported where it stands, in the base.
    check_tree(report, &overlay(&from_base(base), &over))
}

/// The bytes of the file at `path`, read only if it is a regular file and at
/// most [`yaml::MAX_FILE_BYTES`] long: a FIFO, a device (`/dev/zero`) or a
/// directory is refused before it is opened for reading, so a read neither
/// blocks nor grows without bound.
pub fn read_bounded(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            if meta.is_dir() {
                "it is a directory, not a file"
            } else {
                "it is not a regular file (a pipe, socket or device)"
            },
        ));
    }
    let limit = yaml::MAX_FILE_BYTES as u64;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(Error::new(
            ErrorKind::InvalidData,
            format!(
                "it is longer than {} bytes (1 MiB), the most a description or trajectory may be",
                yaml::MAX_FILE_BYTES
            ),
        ));
    }
    Ok(bytes)
}

/// The bytes of the description at `path`, or the diagnostic of why it cannot
/// be read (named `shown` in messages).
pub fn read_description(path: &Path, shown: &str) -> Result<Vec<u8>, Diagnostics> {
    read_bounded(path).map_err(|e| {
        let mut report = Reporter::new(shown);
        report.error(
            Mark::at(1, 1),
            format!("cannot read the file: {e}"),
            "expected a readable YAML file of at most 1 MiB",
        );
        report.finish()
    })
}

/// Read and check the description at `path` (named in messages as given).
pub fn check_file(path: impl AsRef<Path>) -> Result<Checked, Diagnostics> {
    let path = path.as_ref();
    let shown = path.display().to_string();
    check_source(&shown, &read_description(path, &shown)?)
}
