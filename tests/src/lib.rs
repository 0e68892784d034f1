//! Shared helpers for the workspace tests: the bundled robots and random
//! states across their workspaces.

pub mod adapter;

/// gantry8 generated with its QP kernels forced unrolled (`build.rs`): the
/// bundled robots all take loops, and this keeps the unrolled form under the
/// same equivalence tests as the golden modules.
pub mod gantry8_unrolled {
    include!(concat!(env!("OUT_DIR"), "/gantry8_unrolled.rs"));
}

use cdpr_reference::robot::{Motion, Robot};
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A random active set of `size` variables (free, lower, upper).
pub fn random_bounds(size: usize, rng: &mut StdRng) -> Vec<cdpr_reference::qp::Bound> {
    use cdpr_reference::qp::Bound;
    (0..size)
        .map(|_| [Bound::Free, Bound::Lower, Bound::Upper][rng.random_range(0..3)])
        .collect()
}

/// The robot of the description at `file` (relative to the repository root).
pub fn load(file: &str) -> Robot {
    cdpr_codegen::check_file(root().join(file))
        .unwrap_or_else(|e| panic!("{e}"))
        .robot
}

/// Every description in `robots/`, sorted, with its file name.
pub fn bundled_robots() -> Vec<(String, Robot)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("robots"))
        .expect("robots/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    paths.sort();
    assert!(
        paths.len() >= 3,
        "robots/ should hold at least three descriptions"
    );
    paths
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let checked = cdpr_codegen::check_file(&p).unwrap_or_else(|e| panic!("{e}"));
            (name, checked.robot)
        })
        .collect()
}

/// A seeded generator, so that failures reproduce.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Uniform in [-1, 1].
pub fn sym(rng: &mut StdRng) -> f64 {
    rng.random_range(-1.0..=1.0)
}

/// A pose near home, within the bounds of a typical workspace: up to
/// `spread` times (0.6 m across, 0.25 m in the other directions, 0.15 rad).
pub fn random_pose(robot: &Robot, rng: &mut StdRng, spread: f64) -> DVector<f64> {
    let reach: &[f64] = match robot.motion {
        Motion::Planar => &[0.6, 0.4, 0.15],
        Motion::Spatial => &[0.6, 0.25, 0.25, 0.15, 0.15, 0.15],
    };
    DVector::from_fn(robot.dof(), |i, _| {
        robot.home[i] + spread * reach[i] * sym(rng)
    })
}

/// A twist of up to `speed` m/s and rad/s per axis.
pub fn random_twist(robot: &Robot, rng: &mut StdRng, speed: f64) -> DVector<f64> {
    DVector::from_fn(robot.dof(), |_, _| speed * sym(rng))
}

/// Tensions uniform inside the limits.
pub fn random_tensions(robot: &Robot, rng: &mut StdRng) -> DVector<f64> {
    DVector::from_fn(robot.cable_count(), |_, _| {
        rng.random_range(robot.tension_min..=robot.tension_max)
    })
}

/// [pose; twist].
pub fn state(pose: &DVector<f64>, twist: &DVector<f64>) -> DVector<f64> {
    let n = pose.len();
    let mut y = DVector::zeros(2 * n);
    y.rows_mut(0, n).copy_from(pose);
    y.rows_mut(n, n).copy_from(twist);
    y
}

/// The cargo running the tests, for tests that build a crate of their own;
/// the outer build's RUSTFLAGS are not passed on.
pub fn cargo() -> std::process::Command {
    let mut command =
        std::process::Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    command
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    command
}
