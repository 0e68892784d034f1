//! Snapshot tests, one per emitter that depends on the robot: each emitter's
//! output for two small robots (`snapshots/planar.yaml`, `snapshots/spatial.yaml`:
//! h_p 2, h_c 1), formatted as the module is, against the checked-in
//! `snapshots/<emitter>_<robot>.rs`. The golden files show a whole module; a
//! snapshot shows what one emitter writes, in a file short enough to read
//! in review. The emitters that only splice a runtime file (`active_set`,
//! `forward_kinematics`, `tension_limits`) have none: those files are
//! unit-tested in `runtime::harness`.
//!
//! `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites them.

use super::{Ctx, SharedTypes};
use crate::KernelForm;
use proc_macro2::TokenStream;
use std::path::{Path, PathBuf};

/// One snapshot: its file stem, the emitter's module, the robot, the kernels
/// asked for, the emitter.
struct Snapshot {
    name: &'static str,
    emitter: &'static str,
    robot: &'static str,
    kernels: Option<KernelForm>,
    emit: fn(&Ctx) -> TokenStream,
}

const fn snapshot(
    name: &'static str,
    emitter: &'static str,
    robot: &'static str,
    emit: fn(&Ctx) -> TokenStream,
) -> Snapshot {
    Snapshot {
        name,
        emitter,
        robot,
        kernels: None,
        emit,
    }
}

/// Every emitter on the planar robot; those that write the spatial case
/// apart (R(ψ), the inertia, the angle-rate map) on the spatial one too; the
/// free block's factor in both its forms.
const SNAPSHOTS: &[Snapshot] = &[
    snapshot("items_planar", "items", "planar", super::items::emit),
    snapshot(
        "kinematics_planar",
        "kinematics",
        "planar",
        super::kinematics::emit,
    ),
    snapshot(
        "kinematics_spatial",
        "kinematics",
        "spatial",
        super::kinematics::emit,
    ),
    snapshot(
        "dynamics_planar",
        "dynamics",
        "planar",
        super::dynamics::emit,
    ),
    snapshot(
        "dynamics_spatial",
        "dynamics",
        "spatial",
        super::dynamics::emit,
    ),
    snapshot(
        "prediction_planar",
        "prediction",
        "planar",
        super::prediction::emit,
    ),
    snapshot(
        "prediction_spatial",
        "prediction",
        "spatial",
        super::prediction::emit,
    ),
    snapshot(
        "cholesky_unrolled_planar",
        "cholesky",
        "planar",
        super::cholesky::emit,
    ),
    Snapshot {
        name: "cholesky_loops_planar",
        emitter: "cholesky",
        robot: "planar",
        kernels: Some(KernelForm::Loops),
        emit: super::cholesky::emit,
    },
    snapshot(
        "least_squares_planar",
        "least_squares",
        "planar",
        super::least_squares::emit,
    ),
    snapshot(
        "least_squares_spatial",
        "least_squares",
        "spatial",
        super::least_squares::emit,
    ),
    snapshot(
        "controller_planar",
        "controller",
        "planar",
        super::controller::emit,
    ),
    snapshot("drives_planar", "drives", "planar", super::drives::emit),
    snapshot(
        "desired_trajectory_planar",
        "desired_trajectory",
        "planar",
        super::desired_trajectory::emit,
    ),
];

fn directory() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src/emit/snapshots")
}

/// What `snapshot`'s emitter writes, formatted as `emit::emit` formats the
/// module (prettyplease, comments restored, a blank line between items).
fn render(snapshot: &Snapshot) -> String {
    let file = format!("{}.yaml", snapshot.robot);
    let bytes = std::fs::read(directory().join(&file)).unwrap();
    let mut checked = cdpr_description::check_source(&file, &bytes)
        .unwrap_or_else(|e| panic!("snapshots/{file}: {e}"));
    if let Some(kernels) = snapshot.kernels {
        checked.generator.kernels = kernels;
    }
    let ctx = Ctx::new(&checked.robot, &checked.generator, SharedTypes::InModule);
    super::tokens::take_non_finite();
    let tokens = (snapshot.emit)(&ctx);
    assert_eq!(super::tokens::take_non_finite(), None, "{}", snapshot.name);
    assert_eq!(
        crate::runtime::take_splice_error(),
        None,
        "{}",
        snapshot.name
    );
    let parsed: syn::File = syn::parse2(tokens)
        .unwrap_or_else(|e| panic!("{}: the emitted code does not parse: {e}", snapshot.name));
    let body = super::tokens::space_items(
        &super::tokens::restore_comments(&prettyplease::unparse(&parsed)),
        0,
    );
    format!(
        "// Snapshot of what `{emitter}` emits for snapshots/{file}; \
         `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.\n\n{body}",
        emitter = snapshot.emitter,
    )
}

#[test]
fn every_emitter_writes_its_snapshot() {
    let bless = std::env::var_os("CDPR_BLESS").is_some_and(|v| v == "1");
    let mut problems = Vec::new();
    for snapshot in SNAPSHOTS {
        let text = render(snapshot);
        let path = directory().join(format!("{}.rs", snapshot.name));
        if bless {
            crate::regen::write_file_if_changed(&path, &text).unwrap();
            continue;
        }
        match std::fs::read_to_string(&path) {
            Ok(old) if old == text => {}
            Ok(old) => {
                let (line, diff) = crate::regen::unified_diff(&old, &text, 80);
                problems.push(format!(
                    "{}.rs differs from line {line}:\n{diff}",
                    snapshot.name
                ));
            }
            Err(e) => problems.push(format!("{}.rs: {e}", snapshot.name)),
        }
    }
    // No file of a snapshot that is no longer taken.
    for entry in std::fs::read_dir(directory()).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let stem = name.strip_suffix(".rs");
        if stem.is_some_and(|s| !SNAPSHOTS.iter().any(|n| n.name == s)) {
            problems.push(format!("{name} is no snapshot's"));
        }
    }
    assert!(
        problems.is_empty(),
        "codegen/src/emit/snapshots/ is out of date:\n{}\nrun `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` if the change is meant",
        problems.join("\n")
    );
}
