//! Forward kinematics from measured cable lengths (section II and the appendix).
//!
//! With m > n cables the length equations l(x) = l_meas are over-determined;
//! the pose is their least-squares solution, found by Gauss-Newton:
//!
//! ```text
//! r_k = l(x_k) − l_meas,    J_k = ∂l/∂x (x_k) = −Wᵀ S_x
//! Δ_k = argmin ‖J_k Δ + r_k‖          (QR: J = Q R, R Δ = −Qᵀ r)
//! x_{k+1} = x_k + α Δ_k               (α halved, at most 8 times, while ‖r‖ grows)
//! ```
//!
//! warm-started from the previous pose. The backtracking only runs for steps
//! with ‖Δ‖∞ > [`LINE_SEARCH_THRESHOLD`]: closer to the solution the
//! Gauss-Newton model is exact to round-off, the change in ‖r‖ is below its
//! own rounding, and comparing norms would shrink good steps at random (with
//! inconsistent lengths this stopped the iteration ~1e-8 away from the
//! least-squares pose). It has converged when the full step ‖Δ‖∞ is below
//! the tolerance, or when the error left after it, estimated from the
//! contraction of the last two whole steps, is:
//!
//! ```text
//! ρ = ‖Δ_k‖∞ / ‖Δ_{k−1}‖∞ ≤ CONTRACTION_LIMIT,   ‖x* − x_{k+1}‖∞ ≲ ρ/(1 − ρ) ‖Δ_k‖∞ ≤ tolerance
//! ```
//!
//! (the a-posteriori bound of a contraction: Gauss-Newton with a small
//! residual converges linearly at the rate ρ, and both steps taken whole
//! mean no line search bent the sequence). The pose is then about as close
//! as the tolerance asks (an estimate: a rate that differs between
//! directions is misjudged by the ratio of max norms; over noisy lengths on
//! the bundled robots the error stayed within 2.5× the tolerance, the test
//! in `tests/tests/reference.rs`), and the iteration that would only confirm
//! it is not run: warm-started a period away, the steps are ~1e-4, ~1e-8
//! and ~1e-12 m, and the third is the one saved (HRPCable's pick-and-place:
//! 2.35 iterations per period instead of 3.04).
//!
//! **Slow steps.** Near the least-squares pose x* Gauss-Newton is the
//! fixed-point map e_{k+1} = (I − α_k (JᵀJ)⁻¹ H) e_k, H = JᵀJ + Σ r_i ∇²l_i
//! the full Hessian and α_k the step's scale. Along a motion the cables
//! barely see (a small singular value of J: a platform whose cables leave
//! it radially turns about the vertical at a few millimetres of cable per
//! radian) the residual's curvature is not small against JᵀJ, and c =
//! H/JᵀJ there is far from 1: above 2 whole steps overshoot x* by more each
//! time (c = 2.25 on such a layout: steps of 1e-7 rad growing by 1.25 per
//! iteration until the cap), below 1 they creep to it (c = 0.38: each step
//! 0.62 of the last), and the backtracking's halves can leave a rate of
//! −0.8 (c = 3.6 at α = 1/2, 1.5 mm of residual from anchors 3 mm off).
//! Two successive steps measure it: the Gauss-Newton step Δ_k is −c e_k
//! along that direction, so
//!
//! ```text
//! ρ = Δ_k·Δ_{k−1} / ‖Δ_{k−1}‖² = 1 − c α_{k−1}
//! ```
//!
//! and when the step is slow (‖Δ_k‖∞ > CONTRACTION_LIMIT ‖Δ_{k−1}‖∞, and
//! ρ ≤ −SECANT_RATIO or SECANT_RATIO ≤ ρ ≤ SECANT_MAX_RATIO) it is scaled by
//! 1/c = α_{k−1}/(1 − ρ), which lands on x* along that direction (the
//! secant; Aitken's extrapolation), at most [`SECANT_MAX_SCALE`] = 10. The
//! backtracking above guards a scaled step whose Gauss-Newton step is longer
//! than [`LINE_SEARCH_THRESHOLD`]; below it ‖r‖ cannot tell, as for any step,
//! and the scale's bound is the guard. A scaled step is not whole, so the
//! error estimate waits for two whole steps again. A contraction is left
//! alone: warm-started a period away, a well-conditioned robot's second step
//! is ~1e-4 of its first and the bundled robots' recorded runs never take a
//! secant step (their instruction counts show the test not passed); cold
//! starts and inconsistent lengths can (gantry8 with cables 50 % softer than
//! described: lost without it, 945 mm, tracked with it, 21 mm). What it
//! leaves: two weakly seen directions creeping at different rates, which a
//! secant along one does not resolve (on radial_box with 0.1-0.5 mm of
//! inconsistent lengths, 5 of 200 cases reach the cap, against 24 without
//! it: `tests/tests/reference.rs`); a Newton step with the residual's
//! curvature would.
//!
//! The lengths are *inconsistent* (a broken sensor, a slack
//! cable, a wrong calibration) when the converged residual still exceeds the
//! residual limit. Both failures are reported, never a wrong pose.
//!
//! The twist follows from the length rates by the same Jacobian:
//! l̇ = −Wᵀ ẋ = ∂l/∂x ṗ with ẋ = S_x ṗ, the pose rates ṗ solved in the
//! least-squares sense by QR, then mapped by S_x.

use crate::kinematics::{cable_lengths, length_jacobian, pose_rate_map};
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// Why forward kinematics gave no pose.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ForwardKinematicsError {
    /// An input was NaN or infinite.
    #[error("a measured cable length is not finite")]
    NonFiniteInput,
    /// The iteration cap was reached.
    #[error("Gauss-Newton did not converge in {iterations} iterations")]
    NotConverged {
        /// Iterations run.
        iterations: usize,
    },
    /// The Jacobian lost rank (a singular pose).
    #[error("the length Jacobian is rank deficient")]
    Singular,
    /// No pose explains the lengths.
    #[error("the lengths are inconsistent: residual {residual:e} m exceeds {limit:e} m")]
    Inconsistent {
        /// Largest length residual at the fitted pose, m.
        residual: f64,
        /// The robot's residual limit, m.
        limit: f64,
    },
}

/// A fitted pose.
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardKinematicsSolution {
    /// The pose (n).
    pub pose: DVector<f64>,
    /// Gauss-Newton iterations.
    pub iterations: usize,
    /// Largest length residual at `pose`, m.
    pub residual: f64,
}

/// Steps shorter than this (m or rad, max norm of the Gauss-Newton step)
/// are not backtracked (taken whole, or at their secant scale).
pub const LINE_SEARCH_THRESHOLD: f64 = 1e-6;

/// A step that is not a contraction and that reverses the last one by at
/// least this fraction (Δ_k·Δ_{k−1} ≤ −0.3 ‖Δ_{k−1}‖²), or repeats at least
/// this fraction of it, is scaled by its secant (module docs).
pub const SECANT_RATIO: f64 = 0.3;

/// The largest ratio of a repeating step that is scaled by its secant
/// (1/(1 − ρ) ≤ 10): nearer 1 the measurement is no evidence of a rate.
pub const SECANT_MAX_RATIO: f64 = 0.9;

/// The largest scale of a secant step, whatever the last step's scale.
pub const SECANT_MAX_SCALE: f64 = 10.0;

/// The largest ratio of two successive whole steps from which the error
/// left is estimated (ρ/(1 − ρ) ≤ 1/9 of the step): a ratio nearer 1 is no
/// evidence of a contraction.
pub const CONTRACTION_LIMIT: f64 = 0.1;

/// The error left after a whole step of max norm `step` that followed a
/// whole step of max norm `previous` (None: none, or not whole), when the
/// two show a contraction: ρ/(1 − ρ)·`step`, ρ = `step`/`previous`.
pub fn contraction_error(step: f64, previous: Option<f64>) -> Option<f64> {
    let previous = previous?;
    let ratio = step / previous;
    // Also false for NaN (and for 0/0): no estimate then.
    if ratio <= CONTRACTION_LIMIT {
        Some(step * ratio / (1.0 - ratio))
    } else {
        None
    }
}

/// The step's scale after the Gauss-Newton step `previous` taken at the
/// scale `previous_scale`: α_{k−1}/(1 − ρ) when the step (of max norm
/// `full_step`) is slow (module docs, "slow steps"), else 1.
pub fn secant_scale(
    step: &DVector<f64>,
    full_step: f64,
    previous: &DVector<f64>,
    previous_scale: f64,
) -> f64 {
    // A contraction (or a NaN): taken whole.
    if !(full_step > CONTRACTION_LIMIT * previous.amax()) {
        return 1.0;
    }
    // Summed in order, as the generated code sums them.
    let along = step
        .iter()
        .zip(previous.iter())
        .fold(0.0, |acc, (a, b)| acc + a * b);
    let ratio = along / previous.iter().fold(0.0, |acc, v| acc + v * v);
    if ratio <= -SECANT_RATIO || (SECANT_RATIO..=SECANT_MAX_RATIO).contains(&ratio) {
        let scale = previous_scale / (1.0 - ratio);
        if scale > SECANT_MAX_SCALE {
            SECANT_MAX_SCALE
        } else {
            scale
        }
    } else {
        1.0
    }
}

/// Least-squares solution of J Δ = b by Householder QR; None if J is rank deficient.
pub fn least_squares(j: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let n = j.ncols();
    let qr = j.clone().qr();
    let qtb = qr.q().transpose() * b;
    let r = qr.r();
    let scale = (0..n).map(|k| r[(k, k)].abs()).fold(0.0, f64::max);
    if (0..n).any(|k| !(r[(k, k)].abs() > 1e-12 * scale)) {
        return None;
    }
    r.solve_upper_triangular(&qtb.rows(0, n).into_owned())
}

/// The pose whose cable lengths best match `lengths`, starting from `initial`.
pub fn forward_kinematics(
    robot: &Robot,
    lengths: &DVector<f64>,
    initial: &DVector<f64>,
) -> Result<ForwardKinematicsSolution, ForwardKinematicsError> {
    if lengths.iter().chain(initial.iter()).any(|v| !v.is_finite()) {
        return Err(ForwardKinematicsError::NonFiniteInput);
    }
    let params = &robot.forward_kinematics;
    let mut pose = initial.clone();
    let mut residual = cable_lengths(robot, &pose) - lengths;
    // The last Gauss-Newton step and the scale it was taken at.
    let mut previous_step: Option<(DVector<f64>, f64)> = None;
    for iteration in 1..=params.max_iterations {
        let jacobian = length_jacobian(robot, &pose);
        let step =
            least_squares(&jacobian, &(-&residual)).ok_or(ForwardKinematicsError::Singular)?;
        let full_step = step.amax();
        let mut alpha = previous_step.as_ref().map_or(1.0, |(previous, scale)| {
            secant_scale(&step, full_step, previous, *scale)
        });
        let mut candidate = &pose + &step * alpha;
        let mut candidate_residual = cable_lengths(robot, &candidate) - lengths;
        for _ in 0..8 {
            if full_step <= LINE_SEARCH_THRESHOLD || candidate_residual.norm() <= residual.norm() {
                break;
            }
            alpha *= 0.5;
            candidate = &pose + &step * alpha;
            candidate_residual = cable_lengths(robot, &candidate) - lengths;
        }
        pose = candidate;
        residual = candidate_residual;
        if !residual.iter().all(|r| r.is_finite()) {
            return Err(ForwardKinematicsError::NonFiniteInput);
        }
        let whole = alpha == 1.0;
        let previous_whole = previous_step
            .as_ref()
            .filter(|(_, scale)| *scale == 1.0 && whole)
            .map(|(p, _)| p.amax());
        let error_left = contraction_error(full_step, previous_whole);
        previous_step = Some((step, alpha));
        if full_step <= params.tolerance || error_left.is_some_and(|e| e <= params.tolerance) {
            let worst = residual.amax();
            if worst > params.residual_limit {
                return Err(ForwardKinematicsError::Inconsistent {
                    residual: worst,
                    limit: params.residual_limit,
                });
            }
            return Ok(ForwardKinematicsSolution {
                pose,
                iterations: iteration,
                residual: worst,
            });
        }
    }
    Err(ForwardKinematicsError::NotConverged {
        iterations: params.max_iterations,
    })
}

/// The twist ẋ that best explains the length rates: l̇ = −Wᵀ ẋ.
///
/// Solved in pose rates, l̇ = ∂l/∂x ṗ with ∂l/∂x = −Wᵀ S_x, then ẋ = S_x ṗ:
/// away from pitch ±90° (where det S_x = cos ψ₂ vanishes) S_x is invertible
/// and this is the least-squares problem −Wᵀ ẋ ≈ l̇ itself, with the matrix
/// forward kinematics factorises, so that the generated step solves it with
/// the factorisation it keeps for the next step's first Gauss-Newton
/// iteration. None when ∂l/∂x is rank deficient: W is, or the pitch is at
/// ±90°, where forward kinematics (the same matrix) and the angle rates of
/// the prediction (S⁻¹) fail already.
pub fn twist_from_length_rates(
    robot: &Robot,
    pose: &DVector<f64>,
    length_rates: &DVector<f64>,
) -> Option<DVector<f64>> {
    let pose_rates = least_squares(&length_jacobian(robot, pose), length_rates)?;
    Some(pose_rate_map(robot, pose) * pose_rates)
}
