//! Static tension distribution and wrench feasibility.
//!
//! At rest, eq. (1) reduces to W(x) τ = −g(x). The tensions that hold a pose
//! are the solutions inside the box τ_min ≤ τ ≤ τ_max; among them the
//! *tension distribution* is the one of least Σ τ_i²:
//!
//! ```text
//! min ½ τᵀ τ   s.t.   W τ = w,   τ_min ≤ τ ≤ τ_max                (w = −g at rest)
//! ```
//!
//! The *tension margin* says how far inside the limits the pose can be held:
//!
//! ```text
//! margin = max s   s.t.   W τ = w,   τ_min + s ≤ τ_i ≤ τ_max − s
//! ```
//!
//! A negative margin means no tension vector inside the limits produces w:
//! every solution of W τ = w leaves the box by at least |margin| newtons.

use crate::dynamics::platform_dynamics;
use crate::kinematics::wrench_matrix;
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// The wrench the cables must produce to hold `pose` at rest: −g(x).
pub fn holding_wrench(robot: &Robot, pose: &DVector<f64>) -> DVector<f64> {
    let n = robot.dof();
    -platform_dynamics(robot, pose, &DVector::zeros(n)).gravity
}

/// Least-Σ τ² tensions inside `[lower, upper]` with W τ = `wrench`, or None when none exists.
///
/// A primal active-set method on the bounds (Nocedal and Wright,
/// algorithm 16.3) started from the feasible point of [`tension_margin`]'s
/// linear program, which is strictly inside the box whenever the margin is
/// positive. On the free cables F with the others fixed at their bounds B,
/// the step goes to the least-norm solution τ_F = W_F⁺ (w − W_B τ_B); a bound
/// leaves B when its multiplier, τ_i + (Wᵀν)_i with ν = −(W_Fᵀ)⁺ τ_F, has the
/// wrong sign (the KKT conditions of `min ½‖τ‖²` with the equality's
/// multipliers ν). Pseudo-inverses, not normal equations, so a W_F that
/// loses rank on the way does not stop it; a bound released there that blocks
/// the next step at once is kept fixed (no cycling). It ends at the KKT point
/// or after 10m + 10 iterations with its last feasible iterate (not seen in
/// the tests, which compare it with Clarabel to 1e-5 of the range).
pub fn tension_distribution(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> Option<DVector<f64>> {
    let (margin, start) = margin_program(w, wrench, lower, upper)?;
    let width = upper - lower;
    if margin < -BORDERLINE * width {
        return None;
    }
    let m = w.ncols();
    let near = BORDERLINE * width;
    let mut tau = start.map(|t| t.clamp(lower, upper));
    // At a bound: Some(true) upper, Some(false) lower.
    let mut fixed: Vec<Option<bool>> = tau
        .iter()
        .map(|&t| {
            if t <= lower + near {
                Some(false)
            } else if t >= upper - near {
                Some(true)
            } else {
                None
            }
        })
        .collect();
    // A bound released and then blocking the very next step at α = 0 (W_F
    // lost rank, so its multiplier was not unique) stays fixed from then on:
    // without that the method could cycle between the two.
    let mut released: Option<usize> = None;
    let mut pinned = vec![false; m];
    for _ in 0..(10 * m + 10) {
        let free: Vec<usize> = (0..m).filter(|&i| fixed[i].is_none()).collect();
        let w_free = w.select_columns(&free);
        let mut rest = wrench.clone();
        for i in (0..m).filter(|&i| fixed[i].is_some()) {
            rest -= w.column(i) * tau[i];
        }
        // One pseudo-inverse per iteration: (W_Fᵀ)⁺ = (W_F⁺)ᵀ serves the multipliers.
        let w_free_pinv = if free.is_empty() {
            DMatrix::zeros(0, w.nrows())
        } else {
            pseudo_inverse(&w_free)
        };
        let target = &w_free_pinv * &rest;
        let step: DVector<f64> = DVector::from_iterator(
            free.len(),
            free.iter().zip(target.iter()).map(|(&i, &t)| t - tau[i]),
        );
        if step.amax() <= 1e-12 * upper.abs().max(1.0) {
            // Multipliers of the fixed bounds; release the worst wrong-signed one.
            let nu = if free.is_empty() {
                DVector::zeros(w.nrows())
            } else {
                -(w_free_pinv.transpose() * &target)
            };
            let gradient = &tau + w.transpose() * nu;
            match worst_wrong_signed_bound(&gradient, &fixed, &pinned, upper) {
                Some(i) => {
                    fixed[i] = None;
                    released = Some(i);
                }
                None => break,
            }
            continue;
        }
        let (alpha, blocking) = longest_step_in_box(&free, &step, &tau, lower, upper);
        for (k, &i) in free.iter().enumerate() {
            tau[i] = (tau[i] + alpha * step[k]).clamp(lower, upper);
        }
        if let Some((i, at_upper)) = blocking {
            tau[i] = if at_upper { upper } else { lower };
            fixed[i] = Some(at_upper);
            if alpha <= 0.0 && released == Some(i) {
                pinned[i] = true;
            }
        }
        released = None;
    }
    // The balance is what matters to a caller: check it.
    let residual = (w * &tau - wrench).amax();
    (residual <= 1e-6 * upper.max(1.0)).then_some(tau)
}

/// The fixed bound (not pinned) whose multiplier μ (the gradient at a lower
/// bound, minus it at an upper one) is the most negative below −1e-9·|τ_max|, if any.
fn worst_wrong_signed_bound(
    gradient: &DVector<f64>,
    fixed: &[Option<bool>],
    pinned: &[bool],
    upper: f64,
) -> Option<usize> {
    fixed
        .iter()
        .enumerate()
        .filter_map(|(i, f)| match f {
            Some(false) => Some((gradient[i], i)),
            Some(true) => Some((-gradient[i], i)),
            None => None,
        })
        .filter(|&(mu, i)| mu < -1e-9 * upper.abs().max(1.0) && !pinned[i])
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, i)| i)
}

/// The longest step α ≤ 1 along `step` (over the free tensions) that stays
/// inside [lower, upper], and the bound that stops it (its index, whether
/// upper), which joins B.
fn longest_step_in_box(
    free: &[usize],
    step: &DVector<f64>,
    tau: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> (f64, Option<(usize, bool)>) {
    let mut alpha = 1.0;
    let mut blocking = None;
    for (k, &i) in free.iter().enumerate() {
        let (p, t) = (step[k], tau[i]);
        let limit = if p < 0.0 {
            (lower - t) / p
        } else if p > 0.0 {
            (upper - t) / p
        } else {
            f64::INFINITY
        };
        if limit < alpha {
            alpha = limit.max(0.0);
            blocking = Some((i, p > 0.0));
        }
    }
    (alpha, blocking)
}

/// A margin within this fraction of the tension range from zero counts as
/// holding (the linear program's vertex is exact to rounding, not further).
const BORDERLINE: f64 = 1e-9;

fn pseudo_inverse(a: &DMatrix<f64>) -> DMatrix<f64> {
    let svd = a.clone().svd(true, true);
    let eps = 1e-12 * svd.singular_values.max().max(f64::MIN_POSITIVE);
    svd.pseudo_inverse(eps)
        .unwrap_or_else(|_| DMatrix::zeros(a.ncols(), a.nrows()))
}

/// The tension margin (N) of `wrench`; None when W τ = wrench has no solution
/// at all (or, not expected for this bounded program, the simplex reports
/// it unbounded or out of pivots).
///
/// The linear program of the module docs, in the standard form of
/// [`crate::linear_program`]: with the range normalised, t = (τ − τ_min)/(τ_max − τ_min)
/// and σ the margin over the range, write t_i = a_i + σ and 1 − t_i = b_i + σ
/// (a, b ≥ 0; σ = σ⁺ − σ⁻ free), so that
///
/// ```text
/// max σ   s.t.   W a + (W 1) σ = (w − τ_min W 1)/(τ_max − τ_min),   a_i + b_i + 2σ = 1
/// ```
///
/// (each row of W scaled to unit ∞-norm, since the simplex's tolerances are absolute).
pub fn tension_margin(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> Option<f64> {
    margin_program(w, wrench, lower, upper).map(|(margin, _)| margin)
}

/// The margin and the tensions at the linear program's optimum.
fn margin_program(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> Option<(f64, DVector<f64>)> {
    let (n, m) = w.shape();
    let width = upper - lower;
    if !(width > 0.0) || wrench.len() != n {
        return None;
    }
    // variables [a (m) | b (m) | σ⁺ | σ⁻]
    let vars = 2 * m + 2;
    let mut a = DMatrix::zeros(n + m, vars);
    let mut b = DVector::zeros(n + m);
    for r in 0..n {
        let row_sum: f64 = w.row(r).iter().sum();
        let scale = w.row(r).amax();
        let scale = if scale > 0.0 { 1.0 / scale } else { 1.0 };
        for i in 0..m {
            a[(r, i)] = scale * w[(r, i)];
        }
        a[(r, 2 * m)] = scale * row_sum;
        a[(r, 2 * m + 1)] = -scale * row_sum;
        b[r] = scale * (wrench[r] - lower * row_sum) / width;
    }
    for i in 0..m {
        a[(n + i, i)] = 1.0;
        a[(n + i, m + i)] = 1.0;
        a[(n + i, 2 * m)] = 2.0;
        a[(n + i, 2 * m + 1)] = -2.0;
        b[n + i] = 1.0;
    }
    let mut c = DVector::zeros(vars);
    c[2 * m] = -1.0;
    c[2 * m + 1] = 1.0;
    let x = crate::linear_program::solve(&a, &b, &c).ok()?;
    let sigma = x[2 * m] - x[2 * m + 1];
    let tau = DVector::from_fn(m, |i, _| lower + width * (x[i] + sigma));
    Some((sigma * width, tau))
}

/// Tension distribution holding `pose` at rest within the robot's limits.
pub fn holding_tensions(robot: &Robot, pose: &DVector<f64>) -> Option<DVector<f64>> {
    tension_distribution(
        &wrench_matrix(robot, pose),
        &holding_wrench(robot, pose),
        robot.tension_min,
        robot.tension_max,
    )
}

/// Tension margin of holding `pose` at rest within the robot's limits.
pub fn holding_margin(robot: &Robot, pose: &DVector<f64>) -> Option<f64> {
    tension_margin(
        &wrench_matrix(robot, pose),
        &holding_wrench(robot, pose),
        robot.tension_min,
        robot.tension_max,
    )
}

/// The tensions inside `[lower, upper]` whose wrench is nearest to `wrench`
/// (least squares, ties broken towards small tensions): min ½‖Wτ − w‖² + ½ε‖τ‖².
/// Equals [`tension_distribution`]'s answer only approximately; use it when that has none.
pub fn nearest_tensions(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lower: f64,
    upper: f64,
) -> DVector<f64> {
    let m = w.ncols();
    let epsilon = 1e-9 * (w.transpose() * w).diagonal().amax().max(1e-12);
    let qp = crate::qp::BoxQp {
        hessian: w.transpose() * w + DMatrix::identity(m, m) * epsilon,
        gradient: -(w.transpose() * wrench),
        lower: DVector::from_element(m, lower),
        upper: DVector::from_element(m, upper),
    };
    crate::qp::active_set::solve(&qp, None, 10 * m + 10).x
}

/// The tensions that hold `pose` nearest to the limits' midpoint (least
/// Σ (τ_i − τ_mid)², inside the limits): a common pretension, and not the
/// least-tension distribution an MPC with K_U > 0 moves to. None when the
/// pose cannot be held.
pub fn centred_tensions(robot: &Robot, pose: &DVector<f64>) -> Option<DVector<f64>> {
    let w = wrench_matrix(robot, pose);
    let mid = 0.5 * (robot.tension_min + robot.tension_max);
    let centre = DVector::from_element(robot.cable_count(), mid);
    let wrench = holding_wrench(robot, pose) - &w * &centre;
    let delta = tension_distribution(
        &w,
        &wrench,
        robot.tension_min - mid,
        robot.tension_max - mid,
    )?;
    Some(delta + centre)
}
