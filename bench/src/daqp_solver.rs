//! DAQP on the recorded QPs (feature `daqp`, compiled from `DAQP_SRC`, see
//! `bench/build.rs`): the strongest public peer for small dense MPC QPs.
//!
//! One workspace is set up with the first QP; each QP then overwrites H, f
//! and the working set in place and calls DAQP's update (H's Cholesky
//! factor and inverse, the dual problem) and solve, so the time is the
//! whole per-QP cost an online user pays. Two ways to start: from the
//! recorded warm start (the active set the generated solver started from)
//! and cold (nothing active, which lets DAQP return at once when the
//! unconstrained optimum is inside the box). Default settings
//! (primal_tol 1e-6) and a tight primal_tol of 1e-10: the accuracy column
//! shows what each costs.
//!
//! Each DAQP solve is paired with the generated solver on the same QP,
//! both inputs copied into their solver's buffers before either clock
//! starts (DAQP's workspace, the generated solver's `Replay::stage`: each
//! starts with its input in cache, as a control step's QP does), timed
//! back to back in alternating order, so the ratio of the two
//! (`Contender::paired_ratio`, the median over QPs) sees the same machine
//! load: on a shared machine it moves much less than the ratio of medians
//! taken minutes apart. With several passes, `Contender::paired_min_ratio`
//! also pairs each QP's fastest solve of either contender (on a virtual
//! machine whose time is stolen in bursts, the steadiest figure).

use crate::{Contender, Replay, Timings, DAQP_KEYS};
use cdpr_reference::qp::{Bound, BoxQp};
use nalgebra::DVector;
use std::time::Instant;

extern "C" {
    fn cdpr_daqp_setup(
        n: i32,
        hessian: *mut f64,
        linear: *mut f64,
        lower: *mut f64,
        upper: *mut f64,
        sense: *mut i32,
        primal_tol: f64,
    ) -> i32;
    fn cdpr_daqp_solve(x: *mut f64, iterations: *mut i32) -> i32;
}

/// DAQP's `sense` flags (constants.h).
const ACTIVE: i32 = 1;
const LOWER: i32 = 2;

/// How DAQP is started.
#[derive(Clone, Copy)]
pub enum Start {
    /// From the recorded warm start.
    Warm,
    /// Nothing active.
    Cold,
}

/// Time DAQP on `qps`, started as `start`, with `primal_tol` (≤ 0: DAQP's
/// default), each solve paired with `generated`'s on the same QP; accuracy
/// against `exact`.
pub fn time(
    qps: &[(BoxQp, Vec<Bound>)],
    exact: &[DVector<f64>],
    passes: usize,
    start: Start,
    primal_tol: f64,
    generated: &dyn Replay,
) -> Result<Contender, String> {
    let Some((first, _)) = qps.first() else {
        return Err("no QP recorded".into());
    };
    let n = first.size();
    // DAQP keeps pointers into these: they live until the end of this function, and the workspace is set up again by the next call.
    let mut hessian = vec![0.0; n * n];
    let mut linear = vec![0.0; n];
    let mut lower: Vec<f64> = first.lower.iter().copied().collect();
    let mut upper: Vec<f64> = first.upper.iter().copied().collect();
    let mut sense = vec![0i32; n];
    let mut x = vec![0.0; n];
    load(first, &[], &mut hessian, &mut linear, &mut sense);
    // SAFETY: every buffer has the length DAQP is told (n, n×n) and outlives every solve below.
    let flag = unsafe {
        cdpr_daqp_setup(
            n as i32,
            hessian.as_mut_ptr(),
            linear.as_mut_ptr(),
            lower.as_mut_ptr(),
            upper.as_mut_ptr(),
            sense.as_mut_ptr(),
            primal_tol,
        )
    };
    if flag < 0 {
        return Err(format!("DAQP setup failed with exit flag {flag}"));
    }
    let mut t = Timings::default();
    let mut ratios: Vec<f64> = Vec::with_capacity(qps.len() * passes.max(1));
    let mut fastest = vec![(u64::MAX, u64::MAX); qps.len()];
    let (mut worst, mut iterations, mut failures) = (0.0f64, 0usize, 0usize);
    for pass in 0..passes.max(1) {
        for (k, (qp, warm)) in qps.iter().enumerate() {
            let warm: &[Bound] = match start {
                Start::Warm => warm,
                Start::Cold => &[],
            };
            load(qp, warm, &mut hessian, &mut linear, &mut sense);
            generated.stage(k);
            for (b, (l, u)) in lower.iter_mut().zip(upper.iter_mut()).enumerate() {
                *l = qp.lower[b];
                *u = qp.upper[b];
            }
            let mut it = 0i32;
            let generated_first = (k + pass) % 2 == 0;
            let mut generated_ns = 0;
            if generated_first {
                generated_ns = time_generated(generated);
            }
            let begin = Instant::now();
            // SAFETY: as for the setup; x has n entries.
            let flag = unsafe { cdpr_daqp_solve(x.as_mut_ptr(), &mut it) };
            let daqp_ns = begin.elapsed().as_nanos() as u64;
            if !generated_first {
                generated_ns = time_generated(generated);
            }
            t.ns.push(daqp_ns);
            ratios.push(daqp_ns as f64 / generated_ns.max(1) as f64);
            if let Some((d, g)) = fastest.get_mut(k) {
                *d = (*d).min(daqp_ns);
                *g = (*g).min(generated_ns);
            }
            if pass > 0 {
                continue;
            }
            if flag < 1 {
                failures += 1;
                continue;
            }
            worst = worst.max(crate::max_deviation(&x, &exact[k]));
            iterations = iterations.max(it.max(0) as usize);
        }
    }
    let (key, label, note) = describe(start, primal_tol, failures);
    Ok(Contender {
        key,
        label,
        timings: t,
        accuracy_n: Some(worst),
        iterations_max: Some(iterations),
        paired_ratio: Some(median(&mut ratios)),
        paired_min_ratio: Some(median(
            &mut fastest
                .iter()
                .map(|&(d, g)| d as f64 / g.max(1) as f64)
                .collect::<Vec<_>>(),
        )),
        note,
    })
}

/// The contender's key, label and note for a start and tolerance.
fn describe(
    start: Start,
    primal_tol: f64,
    failures: usize,
) -> (&'static str, &'static str, String) {
    let (key, label, how) = match (start, primal_tol > 0.0) {
        (Start::Warm, false) => (DAQP_KEYS[0], "DAQP warm", "from the recorded warm start"),
        (Start::Cold, false) => (DAQP_KEYS[1], "DAQP cold", "from nothing active"),
        (Start::Warm, true) => (
            DAQP_KEYS[2],
            "DAQP warm, tight",
            "from the recorded warm start",
        ),
        (Start::Cold, true) => (DAQP_KEYS[3], "DAQP cold, tight", "from nothing active"),
    };
    let tol = if primal_tol > 0.0 {
        format!("primal_tol {primal_tol:e}")
    } else {
        "default settings (primal_tol 1e-6)".into()
    };
    let note = format!(
        "dual active set (C, -O3), {how}, {tol}, H's factor and inverse per QP{}",
        if failures > 0 {
            format!("; {failures} solves not optimal")
        } else {
            String::new()
        }
    );
    (key, label, note)
}

/// The generated solver on recorded QP `k`, ns.
fn time_generated(generated: &dyn Replay) -> u64 {
    let begin = Instant::now();
    generated.solve_staged();
    begin.elapsed().as_nanos() as u64
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Copy `qp`'s H (row-major) and d, and `warm` as DAQP's working set, into the set-up buffers.
fn load(qp: &BoxQp, warm: &[Bound], hessian: &mut [f64], linear: &mut [f64], sense: &mut [i32]) {
    let n = qp.size();
    for i in 0..n {
        for j in 0..n {
            hessian[i * n + j] = qp.hessian[(i, j)];
        }
        linear[i] = qp.gradient[i];
        sense[i] = match warm.get(i) {
            Some(Bound::Lower) => ACTIVE | LOWER,
            Some(Bound::Upper) => ACTIVE,
            _ => 0,
        };
    }
}
