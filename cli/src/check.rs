//! `cdpr check`: validate descriptions and summarise the valid ones.

use cdpr_codegen::Checked;
use std::path::PathBuf;
use std::process::ExitCode;

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", items.join(", "))
}

fn summary(path: &std::path::Path, checked: &Checked) -> String {
    let r = &checked.robot;
    let (n, m) = (r.dof(), r.cable_count());
    format!(
        "{}: ok\n  robot     {} ({}, n = {n} DOF, m = {m} cables, redundancy {})\n  horizons  h_p = {}, h_c = {}, dt = {} s\n  qp        {} variables (m·h_c), {} bounds, tensions in [{}, {}] N, at most {} iterations\n  home      {}, tension margin {:.3} N",
        crate::shown(path),
        r.name,
        r.motion.name(),
        m - n,
        r.mpc.prediction_horizon,
        r.mpc.control_horizon,
        r.mpc.dt,
        r.qp_size(),
        2 * r.qp_size(),
        r.tension_min,
        r.tension_max,
        r.mpc.qp_max_iterations,
        list(r.home.as_slice()),
        checked.home_margin,
    )
}

/// Check every file; exit non-zero if any has a problem.
pub fn run(robots: &[PathBuf]) -> ExitCode {
    let mut failed = false;
    for path in robots {
        match crate::load(path) {
            Some(checked) => outln!("{}", summary(path, &checked)),
            None => failed = true,
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
