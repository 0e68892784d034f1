//! OSQP on the recorded QPs (feature `osqp`; its build needs cmake).
//!
//! Set up once with the first QP (P dense upper triangle, A = I, l/u the
//! tension limits); each later QP updates P's values and q and warm-starts
//! from the previous solution, as an online user would. Settings: eps_abs =
//! eps_rel = 1e-7, polishing on (which, when it succeeds, returns the exact
//! active-set solution), adaptive ρ, max_iter 100000. The time is update +
//! solve; set-up is not counted.

use crate::{Contender, Timings};
use cdpr_reference::qp::{Bound, BoxQp};
use nalgebra::DVector;
use osqp::{CscMatrix, Problem, Settings};
use std::time::Instant;

fn upper(qp: &BoxQp) -> CscMatrix<'static> {
    let n = qp.size();
    let rows: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| qp.hessian[(i, j)]).collect())
        .collect();
    CscMatrix::from(&rows[..]).into_upper_tri()
}

/// Time OSQP on `qps`; accuracy against `exact`.
pub fn time(qps: &[(BoxQp, Vec<Bound>)], exact: &[DVector<f64>]) -> Result<Contender, String> {
    let Some((first, _)) = qps.first() else {
        return Err("no QP recorded".into());
    };
    let n = first.size();
    let identity: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    let settings = Settings::default()
        .eps_abs(1e-7)
        .eps_rel(1e-7)
        .polish(true)
        .max_iter(100_000)
        .verbose(false);
    let lower: Vec<f64> = first.lower.iter().copied().collect();
    let upper_bounds: Vec<f64> = first.upper.iter().copied().collect();
    let q0: Vec<f64> = first.gradient.iter().copied().collect();
    let mut problem = Problem::new(
        upper(first),
        &q0,
        CscMatrix::from(&identity[..]),
        &lower,
        &upper_bounds,
        &settings,
    )
    .map_err(|e| format!("OSQP setup: {e:?}"))?;
    let mut t = Timings::default();
    let (mut worst, mut iterations) = (0.0f64, 0usize);
    let mut failures = 0usize;
    for (k, (qp, _)) in qps.iter().enumerate() {
        let p = upper(qp);
        let q: Vec<f64> = qp.gradient.iter().copied().collect();
        let start = Instant::now();
        problem.update_P(p);
        problem.update_lin_cost(&q);
        let status = problem.solve();
        let elapsed = start.elapsed().as_nanos() as u64;
        t.ns.push(elapsed);
        match status.x() {
            Some(x) => {
                worst = worst.max(crate::max_deviation(x, &exact[k]));
                iterations = iterations.max(status.iter() as usize);
            }
            None => failures += 1,
        }
    }
    Ok(Contender {
        key: "osqp_qp",
        label: "OSQP",
        timings: t,
        accuracy_n: Some(worst),
        iterations_max: Some(iterations),
        paired_ratio: None,
        paired_min_ratio: None,
        note: format!(
            "ADMM, eps_abs = eps_rel = 1e-7, polish on, warm-started from the last solution, P and q updated in place{}",
            if failures > 0 { format!("; {failures} solves returned no solution") } else { String::new() }
        ),
    })
}
