//! The primal active-set solver of the box QP (eqs. 11-13), step for step
//! the method of `cdpr_reference::qp::active_set`: warm start from the last
//! active set with the projection of eq. 13, then add the blocking bound or
//! drop the most negative multiplier, until the KKT conditions hold or the
//! iteration cap is reached. Every iterate is feasible.
//!
//! The equality subproblem of each iteration is solved with `FreeFactor`,
//! which follows the working set by updates instead of refactoring. The
//! right-hand side only needs the fixed columns of H. The multipliers'
//! tolerance needs ‖H‖∞ (O(QP_SIZE²)); H is positive definite, so
//! ‖H‖∞ ≤ QP_SIZE · max H_ii, and a most negative multiplier (the one
//! that would leave) below the tolerance of that bound is below the exact
//! one: ‖H‖∞ is only summed for a multiplier between the two, the
//! decision is always the exact tolerance's. Spliced into every module.

use super::*;

/// What [`solve_box_qp`] returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxQpSolution {
    /// U*.
    pub x: [f64; QP_SIZE],
    /// Its active set.
    pub active_set: [Bound; QP_SIZE],
    /// Active-set iterations.
    pub iterations: u32,
    /// How the solve ended.
    pub status: QpStatus,
    /// For a solve the cap (or a numerical failure) stopped, an upper bound
    /// on how far U's cost is above the optimum's (see `optimality_gap`).
    /// 0 when optimal: solved to the multipliers' tolerance, what is left is
    /// rounding, and it is not computed.
    pub gap: f64,
}

/// The QP of eq. 11 alone, as the step solves it: min ½ Uᵀ H U + dᵀ U (H symmetric positive definite)
/// s.t. TENSION_MIN ≤ U ≤ TENSION_MAX, warm-started from `warm`, at most
/// QP_MAX_ITERATIONS iterations (for benchmarks and tests; `step` builds H and d itself).
/// A fresh [`QpWorkspace`] each call: to solve many, keep one.
pub fn solve_box_qp(
    hessian: &[[f64; QP_SIZE]; QP_SIZE],
    gradient: &[f64; QP_SIZE],
    warm: &[Bound; QP_SIZE],
) -> BoxQpSolution {
    QpWorkspace::new().solve_box_qp(hessian, gradient, warm)
}

/// The QP solver's scratch (the factor of the free block, 8·QP_SIZE² bytes),
/// kept between solves as the [`Controller`] keeps its own, so that no solve
/// zeroes it again. Nothing of one solve reaches the next: every solve gives
/// what [`solve_box_qp`] gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpWorkspace {
    scratch: QpScratch,
}

impl QpWorkspace {
    /// A workspace for this module's QP size.
    pub const fn new() -> Self {
        QpWorkspace {
            scratch: QpScratch::new(),
        }
    }

    /// [`solve_box_qp`] in this workspace.
    pub fn solve_box_qp(
        &mut self,
        hessian: &[[f64; QP_SIZE]; QP_SIZE],
        gradient: &[f64; QP_SIZE],
        warm: &[Bound; QP_SIZE],
    ) -> BoxQpSolution {
        let s = solve_qp(&mut self.scratch, hessian, gradient, warm, TENSION_MIN, TENSION_MAX);
        BoxQpSolution {
            x: s.x,
            active_set: s.active_set,
            iterations: s.iterations,
            status: s.status,
            gap: s.gap,
        }
    }
}

impl Default for QpWorkspace {
    fn default() -> Self {
        Self::new()
    }
}

/// A QP solution.
#[derive(Clone, Copy)]
pub(crate) struct QpSolution {
    pub(crate) x: [f64; QP_SIZE],
    pub(crate) active_set: [Bound; QP_SIZE],
    pub(crate) iterations: u32,
    pub(crate) status: QpStatus,
    pub(crate) gap: f64,
}

/// min ½ Uᵀ H U + dᵀ U s.t. τ_min ≤ U ≤ τ_max by the primal active-set method,
/// starting from `warm` (the last active set); τ_min, τ_max are `lower`, `upper`
/// (the limits in force, see `Controller::set_tension_limits`), with the
/// factor of the free block in `factor` (reset). Inlined into the one
/// `solve_qp` of its kernel form (`FreeFactor`'s module), which says where
/// the factor lives.
#[inline(always)]
pub(crate) fn solve_qp_in(
    factor: &mut FreeFactor,
    h: &[[f64; QP_SIZE]; QP_SIZE],
    d: &[f64; QP_SIZE],
    warm: &[Bound; QP_SIZE],
    lower: f64,
    upper: f64,
) -> QpSolution {
    let mut working = *warm;
    let mut x = warm_start_point(&working, lower, upper);
    let mut tolerance = MultiplierTolerance::new(d);
    let mut first = true;
    let mut iterations = 0u32;
    // The variable the last iteration dropped (still at the bound it was fixed at).
    let mut joined: Option<usize> = None;
    let status = loop {
        if iterations >= QP_MAX_ITERATIONS {
            break QpStatus::IterationLimit;
        }
        iterations += 1;
        let mut free = [false; QP_SIZE];
        for (f, w) in free.iter_mut().zip(working.iter()) {
            *f = *w == Bound::Free;
        }
        if let Err(pivot) = factor.sync(h, &free) {
            break QpStatus::NumericalFailure { pivot };
        }
        // The subproblem's optimum U*_F (eq. 12) in the free entries of `target`, the fixed ones at their bound. After a drop, from the last solve's forward substitution (`FreeFactor::solve_after_join`): only the dropped variable's row of the right-hand side is new.
        let mut target = x;
        let reused = joined
            .take()
            .is_some_and(|i| factor.solve_after_join(h, d, &x, i, &mut target));
        if !reused {
            target = subproblem_right_hand_side(h, d, &free, &x);
            factor.solve(&mut target);
        }
        let limits = (lower, upper);
        if first {
            // Warm start: project the subproblem's optimum onto the box (eq. 13).
            first = false;
            if project_onto_box(&mut x, &mut working, &target, &free, limits) {
                continue;
            }
        } else if step_until_blocked(&mut x, &mut working, &target, &free, limits) {
            continue;
        }
        // Drop the most negative multiplier, if it is below the tolerance.
        match most_negative_multiplier(h, d, &x, &working) {
            Some((i, lambda)) if tolerance.exceeded_by(h, &x, lambda) => {
                if let Some(wi) = working.get_mut(i) {
                    *wi = Bound::Free;
                    joined = Some(i);
                }
            }
            _ => break QpStatus::Optimal,
        }
    };
    // Optimal means the KKT conditions hold to the tolerance: the gap is zero there by definition, and the n² work is only spent on a solve the cap (or a failure) stopped.
    let gap = if status == QpStatus::Optimal {
        0.0
    } else {
        optimality_gap(h, d, &x, lower, upper)
    };
    QpSolution {
        x,
        active_set: working,
        iterations,
        status,
        gap,
    }
}

/// The first iterate: each variable at the bound the warm start fixes it
/// at, a free one at max(τ_min, 0) inside the box.
#[inline(always)]
fn warm_start_point(working: &[Bound; QP_SIZE], lower: f64, upper: f64) -> [f64; QP_SIZE] {
    let mut x = [0.0; QP_SIZE];
    for (xi, wi) in x.iter_mut().zip(working.iter()) {
        *xi = match wi {
            Bound::Lower => lower,
            Bound::Upper => upper,
            Bound::Free => lower.max(0.0).min(upper),
        };
    }
    x
}

/// The right-hand side −d_F − H_{F,A} U_A of the subproblem (eq. 12), column
/// by fixed column (H is symmetric, so column j is row j, contiguous); the
/// fixed rows hold their bound.
#[inline(always)]
fn subproblem_right_hand_side(
    h: &[[f64; QP_SIZE]; QP_SIZE],
    d: &[f64; QP_SIZE],
    free: &[bool; QP_SIZE],
    x: &[f64; QP_SIZE],
) -> [f64; QP_SIZE] {
    let mut target = d.map(|di| -di);
    for ((h_j, &fj), &xj) in h.iter().zip(free.iter()).zip(x.iter()) {
        if fj {
            continue;
        }
        for (r, &h_ij) in target.iter_mut().zip(h_j.iter()) {
            *r -= h_ij * xj;
        }
    }
    for ((r, &fi), &xi) in target.iter_mut().zip(free.iter()).zip(x.iter()) {
        if !fi {
            *r = xi;
        }
    }
    target
}

/// The warm start's projection (eq. 13): each free variable at its entry of
/// `target` clamped into the box, a clamped one fixed at that bound.
/// Whether any was clamped.
#[inline(always)]
fn project_onto_box(
    x: &mut [f64; QP_SIZE],
    working: &mut [Bound; QP_SIZE],
    target: &[f64; QP_SIZE],
    free: &[bool; QP_SIZE],
    (lower, upper): (f64, f64),
) -> bool {
    let mut clamped = false;
    for (((xi, wi), &ti), &fi) in x
        .iter_mut()
        .zip(working.iter_mut())
        .zip(target.iter())
        .zip(free.iter())
    {
        if !fi {
            continue;
        }
        if ti < lower {
            *xi = lower;
            *wi = Bound::Lower;
            clamped = true;
        } else if ti > upper {
            *xi = upper;
            *wi = Bound::Upper;
            clamped = true;
        } else {
            *xi = ti;
        }
    }
    clamped
}

/// Add: a step from U towards `target` until the first bound blocks it (a
/// full step when none does); the blocking variable is fixed at its bound.
/// Whether one blocked.
#[inline(always)]
fn step_until_blocked(
    x: &mut [f64; QP_SIZE],
    working: &mut [Bound; QP_SIZE],
    target: &[f64; QP_SIZE],
    free: &[bool; QP_SIZE],
    (lower, upper): (f64, f64),
) -> bool {
    let mut alpha = 1.0;
    let mut blocking: Option<(usize, Bound)> = None;
    for (i, ((&xi, &ti), &fi)) in x.iter().zip(target.iter()).zip(free.iter()).enumerate() {
        if !fi {
            continue;
        }
        let p = ti - xi;
        if p < 0.0 && ti < lower {
            let a = (lower - xi) / p;
            if a < alpha {
                alpha = a;
                blocking = Some((i, Bound::Lower));
            }
        } else if p > 0.0 && ti > upper {
            let a = (upper - xi) / p;
            if a < alpha {
                alpha = a;
                blocking = Some((i, Bound::Upper));
            }
        }
    }
    for ((xi, &ti), &fi) in x.iter_mut().zip(target.iter()).zip(free.iter()) {
        if fi {
            *xi = clamp(*xi + alpha * (ti - *xi), lower, upper);
        }
    }
    match blocking {
        Some((i, bound)) => {
            if let (Some(xi), Some(wi)) = (x.get_mut(i), working.get_mut(i)) {
                *xi = if bound == Bound::Lower { lower } else { upper };
                *wi = bound;
            }
            true
        }
        None => false,
    }
}

/// The most negative multiplier of the working set, λ = ±(H U + d), and its
/// variable; None when none is negative.
#[inline(always)]
fn most_negative_multiplier(
    h: &[[f64; QP_SIZE]; QP_SIZE],
    d: &[f64; QP_SIZE],
    x: &[f64; QP_SIZE],
    working: &[Bound; QP_SIZE],
) -> Option<(usize, f64)> {
    let mut worst: Option<(usize, f64)> = None;
    for (i, ((h_i, &di), &wi)) in h.iter().zip(d.iter()).zip(working.iter()).enumerate() {
        if wi == Bound::Free {
            continue;
        }
        let g = dot(h_i, x) + di;
        let lambda = if wi == Bound::Lower { g } else { -g };
        if lambda < 0.0 && worst.is_none_or(|(_, w)| lambda < w) {
            worst = Some((i, lambda));
        }
    }
    worst
}

/// Relative tolerance on the multipliers, the reference's
/// `MULTIPLIER_TOLERANCE` (whose docs say why it is this small: a few tens
/// of the rounding of g = H U + d, no more).
const MULTIPLIER_TOLERANCE: f64 = 1e-13;

/// tol = MULTIPLIER_TOLERANCE · max(‖d‖∞, ‖H‖∞ ‖U‖∞, 1), below which a multiplier makes
/// its variable leave; max H_ii and ‖H‖∞ are computed once, when first needed.
struct MultiplierTolerance {
    d_norm: f64,
    diag_max: Option<f64>,
    h_norm: Option<f64>,
}

impl MultiplierTolerance {
    #[inline(always)]
    fn new(d: &[f64; QP_SIZE]) -> Self {
        MultiplierTolerance {
            d_norm: max_abs(d),
            diag_max: None,
            h_norm: None,
        }
    }

    /// Whether λ < −tol at U. H is positive definite, so |H_ij| ≤ √(H_ii H_jj)
    /// and ‖H‖∞ ≤ QP_SIZE · max H_ii: a multiplier below the tolerance of that
    /// bound is below tol, and the n² sum for ‖H‖∞ is only needed for one
    /// between the two.
    #[inline(always)]
    fn exceeded_by(&mut self, h: &[[f64; QP_SIZE]; QP_SIZE], x: &[f64; QP_SIZE], lambda: f64) -> bool {
        let x_norm = max_abs(x);
        let diag_max = *self.diag_max.get_or_insert_with(|| {
            h.iter()
                .enumerate()
                .fold(0.0, |acc, (i, row)| larger(acc, row.get(i).copied().unwrap_or(0.0)))
        });
        let tol_bound = MULTIPLIER_TOLERANCE * self.d_norm.max(QP_SIZE as f64 * diag_max * x_norm).max(1.0);
        if lambda < -tol_bound {
            return true;
        }
        let h_norm = *self.h_norm.get_or_insert_with(|| {
            h.iter()
                .map(|row| row.iter().fold(0.0, |acc, v| acc + libm::fabs(*v)))
                .fold(0.0, larger)
        });
        let tol = MULTIPLIER_TOLERANCE * self.d_norm.max(h_norm * x_norm).max(1.0);
        lambda < -tol
    }
}

/// The worst case of a capped solve, stated: for U in the box,
/// f(U) − f(U*) ≤ max_{V in the box} ∇f(U)ᵀ(U − V) = Σ_i g_i (U_i − V_i),
/// g = H U + d, V_i the lower bound where g_i > 0 and the upper one where
/// g_i < 0, because f(U) = ½ Uᵀ H U + dᵀ U is convex, so that
/// f(U*) ≥ f(U) + gᵀ(U* − U) ≥ f(U) − Σ_i g_i (U_i − V_i) (the
/// Frank-Wolfe gap). It is zero exactly at the optimum and, H being
/// positive definite with smallest eigenvalue μ, it bounds the distance
/// too: ‖U − U*‖² ≤ 2 gap / μ. Infinite when U is not finite.
pub(crate) fn optimality_gap(
    h: &[[f64; QP_SIZE]; QP_SIZE],
    d: &[f64; QP_SIZE],
    x: &[f64; QP_SIZE],
    lower: f64,
    upper: f64,
) -> f64 {
    let mut gap = 0.0;
    for ((h_i, &d_i), &x_i) in h.iter().zip(d.iter()).zip(x.iter()) {
        let g = d_i + dot(h_i, x);
        gap += if g > 0.0 { g * (x_i - lower) } else { g * (x_i - upper) };
    }
    // Each term is ≥ 0 for U in the box; rounding can leave a sum a little below.
    if gap.is_nan() {
        f64::INFINITY
    } else {
        gap.max(0.0)
    }
}
