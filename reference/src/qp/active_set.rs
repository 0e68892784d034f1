//! Primal active-set method for the box QP (the paper's appendix, eq. 12;
//! Nocedal & Wright, Algorithm 16.3), with proper add and drop rules.
//!
//! Every iterate U is feasible. The working set fixes some variables at a
//! bound; one iteration solves the equality-constrained subproblem (12)
//! for the free variables F with the others fixed:
//!
//! ```text
//! H_FF U*_F = −d_F − H_{F,A} U_A        (Cholesky H_FF = L Lᵀ, then L s = r, Lᵀ U*_F = s)
//! ```
//!
//! * **First iteration (warm start).** The working set is the previous
//!   solution's active set (or empty). U*_F is projected onto the box (the
//!   paper's eq. 13) and every variable the projection moves joins the
//!   working set at that bound: a feasible start.
//! * **Later iterations: add.** Move from U towards U* as far as the box
//!   allows, U ← U + α (U* − U), α = min(1, ratio test). If a bound blocks
//!   (α < 1), that variable joins the working set (the lowest index wins a tie).
//! * **Drop.** When U = U* (α = 1 with no block), the multipliers of the
//!   working set are λ_i = g_i (lower) and −g_i (upper), g = H U + d. If all are
//!   ≥ −tol, U is the exact optimum; otherwise the most negative leaves the
//!   working set.
//!
//! The objective strictly decreases between distinct working sets, so the
//! method terminates; the iteration cap (EQP solves) bounds the work of a
//! control period, and the iterate returned at the cap is still feasible.
//! The tolerance `tol = 1e-13 · scale` ([`BoxQp::scale`]) is relative, and
//! as small as rounding allows: g_i = Σ_j H_ij U_j + d_i is computed with an
//! error of at most about n ε Σ_j |H_ij U_j| ≤ n ε · scale (ε = 1.1e-16;
//! 2.7e-15 · scale for n = 24), so a multiplier below −tol is not rounding.
//! A looser tolerance keeps a bound whose multiplier is small against the
//! scale but real, and where H has little curvature along that variable
//! the optimum lies |λ|/h off it: with 1e-10, recorded QPs of a layout with
//! tensions up to 14 kN (H's eigenvalues 3.5e-5 to 0.99) ended 1.3e-3 N
//! from the optimum, at a cost 4e-10 above it.

use super::cholesky::{cholesky, cholesky_solve};
use super::{Bound, BoxQp, BoxQpSolver, QpSolution, QpStatus};
use nalgebra::{DMatrix, DVector};

/// Relative tolerance on the multipliers.
pub const MULTIPLIER_TOLERANCE: f64 = 1e-13;

/// The active-set solver, with its iteration cap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActiveSetSolver {
    /// Cap on EQP solves per QP.
    pub max_iterations: usize,
}

impl BoxQpSolver for ActiveSetSolver {
    /// Always an answer: a failed factorisation is a [`QpStatus`].
    type Error = core::convert::Infallible;

    fn solve_box_qp(
        &mut self,
        qp: &BoxQp,
        warm_start: Option<&[Bound]>,
    ) -> Result<QpSolution, Self::Error> {
        Ok(solve(qp, warm_start, self.max_iterations))
    }
}

/// Solve `qp` by the primal active-set method.
///
/// A warm start of the wrong length is ignored (cold start).
pub fn solve(qp: &BoxQp, warm_start: Option<&[Bound]>, max_iterations: usize) -> QpSolution {
    let n = qp.size();
    let mut working: Vec<Bound> = match warm_start {
        Some(w) if w.len() == n => w.to_vec(),
        _ => vec![Bound::Free; n],
    };
    let mut x = warm_start_point(qp, &working);
    let mut first = true;
    let mut iterations = 0;
    let status = loop {
        if iterations >= max_iterations {
            break QpStatus::IterationLimit;
        }
        iterations += 1;
        let free: Vec<usize> = (0..n).filter(|&i| working[i] == Bound::Free).collect();
        let target = match equality_subproblem(qp, &free, &x) {
            Ok(t) => t,
            Err(pivot) => {
                break QpStatus::NumericalFailure {
                    pivot: u32::try_from(pivot).unwrap_or(u32::MAX),
                }
            }
        };
        // The first subproblem's optimum is projected onto the box (every
        // violated bound joins at once); later ones are stepped towards, up
        // to the first bound in the way.
        let joined = if first {
            first = false;
            project_onto_box(qp, &free, &target, &mut x, &mut working)
        } else {
            step_until_blocked(qp, &free, &target, &mut x, &mut working)
        };
        if joined {
            continue;
        }
        // U is the subproblem's optimum: check the multipliers of the working set.
        match most_negative_multiplier(qp, &x, &working) {
            None => break QpStatus::Optimal,
            Some(i) => working[i] = Bound::Free,
        }
    };
    QpSolution {
        x,
        active_set: working,
        iterations,
        status,
    }
}

/// The starting point of a working set: its bounds where it holds one, the
/// projection of 0 onto the box elsewhere.
fn warm_start_point(qp: &BoxQp, working: &[Bound]) -> DVector<f64> {
    DVector::from_fn(qp.size(), |i, _| match working[i] {
        Bound::Lower => qp.lower[i],
        Bound::Upper => qp.upper[i],
        Bound::Free => qp.lower[i].max(0.0).min(qp.upper[i]),
    })
}

/// U_F := the projection of `target` onto the box; each variable it clamps
/// joins the working set. Whether any did.
fn project_onto_box(
    qp: &BoxQp,
    free: &[usize],
    target: &DVector<f64>,
    x: &mut DVector<f64>,
    working: &mut [Bound],
) -> bool {
    let mut clamped = false;
    for (k, &i) in free.iter().enumerate() {
        let t = target[k];
        if t < qp.lower[i] {
            x[i] = qp.lower[i];
            working[i] = Bound::Lower;
            clamped = true;
        } else if t > qp.upper[i] {
            x[i] = qp.upper[i];
            working[i] = Bound::Upper;
            clamped = true;
        } else {
            x[i] = t;
        }
    }
    clamped
}

/// U_F += α (target − U_F) with the largest α ≤ 1 that stays in the box; the
/// bound that stopped the step (if α < 1) joins the working set. Whether one did.
fn step_until_blocked(
    qp: &BoxQp,
    free: &[usize],
    target: &DVector<f64>,
    x: &mut DVector<f64>,
    working: &mut [Bound],
) -> bool {
    let mut alpha = 1.0;
    let mut blocking = None;
    for (k, &i) in free.iter().enumerate() {
        let p = target[k] - x[i];
        if p < 0.0 && target[k] < qp.lower[i] {
            let a = (qp.lower[i] - x[i]) / p;
            if a < alpha {
                alpha = a;
                blocking = Some((i, Bound::Lower));
            }
        } else if p > 0.0 && target[k] > qp.upper[i] {
            let a = (qp.upper[i] - x[i]) / p;
            if a < alpha {
                alpha = a;
                blocking = Some((i, Bound::Upper));
            }
        }
    }
    for (k, &i) in free.iter().enumerate() {
        x[i] += alpha * (target[k] - x[i]);
        x[i] = x[i].clamp(qp.lower[i], qp.upper[i]);
    }
    let Some((i, bound)) = blocking else {
        return false;
    };
    x[i] = if bound == Bound::Lower {
        qp.lower[i]
    } else {
        qp.upper[i]
    };
    working[i] = bound;
    true
}

/// The held variable whose multiplier (g_i at a lower bound, −g_i at an
/// upper one, g = H U + d) is the most negative below −tol, if any.
fn most_negative_multiplier(qp: &BoxQp, x: &DVector<f64>, working: &[Bound]) -> Option<usize> {
    let g = &qp.hessian * x + &qp.gradient;
    let tol = MULTIPLIER_TOLERANCE * qp.scale(x);
    let mut worst: Option<(usize, f64)> = None;
    for (i, bound) in working.iter().enumerate() {
        let lambda = match bound {
            Bound::Free => continue,
            Bound::Lower => g[i],
            Bound::Upper => -g[i],
        };
        if lambda < -tol && worst.is_none_or(|(_, w)| lambda < w) {
            worst = Some((i, lambda));
        }
    }
    worst.map(|(i, _)| i)
}

/// U*_F of eq. (12) for the free variables `free`, the others fixed at `x`.
/// Err(i) when H_FF is not numerically positive definite, i being the QP
/// variable whose pivot failed (not its position in the free block).
fn equality_subproblem(
    qp: &BoxQp,
    free: &[usize],
    x: &DVector<f64>,
) -> Result<DVector<f64>, usize> {
    let nf = free.len();
    if nf == 0 {
        return Ok(DVector::zeros(0));
    }
    let mut is_free = vec![false; qp.size()];
    for &i in free {
        is_free[i] = true;
    }
    let h_ff = DMatrix::from_fn(nf, nf, |a, b| qp.hessian[(free[a], free[b])]);
    let rhs = DVector::from_fn(nf, |a, _| {
        let i = free[a];
        let fixed: f64 = (0..qp.size())
            .filter(|&j| !is_free[j])
            .map(|j| qp.hessian[(i, j)] * x[j])
            .sum();
        -qp.gradient[i] - fixed
    });
    let l = cholesky(&h_ff).map_err(|e| free[e.pivot])?;
    Ok(cholesky_solve(&l, &rhs))
}
