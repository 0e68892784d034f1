//! Forward kinematics: Gauss-Newton on the cable-length equations, each
//! step by the module's QR least squares, with the reference's
//! backtracking, tolerance, iteration cap and consistency check
//! (`cdpr_reference::forward_kinematics`). The robot enters through `cable_lengths`,
//! `cable_geometry`, `length_jacobian` and `least_squares`, which are
//! generated.

use super::*;

/// A step at most this long (max |Δ|) is taken whole: below it, ‖r‖ is
/// rounding and cannot decide (`cdpr_reference::forward_kinematics::LINE_SEARCH_THRESHOLD`).
pub(crate) const LINE_SEARCH_THRESHOLD: f64 = 1e-6;

/// Why forward kinematics gave no pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FkError {
    NonFinite,
    NotConverged,
    Singular,
    Inconsistent,
}

/// Gauss-Newton on l(x) = `lengths` from `initial`: Δ = argmin ‖∂l/∂x Δ + r‖,
/// a step longer than 1e-6 halved (at most 8 times) while ‖r‖ grows
/// (shorter ones are below the rounding of ‖r‖ and taken whole); converged
/// when max |Δ| ≤ FK_TOLERANCE, inconsistent when max |r| > FK_RESIDUAL_LIMIT.
pub(crate) fn forward_kinematics(
    lengths: &[f64; CABLES],
    initial: &[f64; DOF],
) -> Result<([f64; DOF], u32), FkError> {
    if !all_finite(lengths) || !all_finite(initial) {
        return Err(FkError::NonFinite);
    }
    let mut pose = *initial;
    let mut residual = difference(&cable_lengths(&pose), lengths);
    let mut iteration = 0u32;
    while iteration < FK_MAX_ITERATIONS {
        iteration += 1;
        let geometry = cable_geometry(&pose).ok_or(FkError::Singular)?;
        let jacobian = length_jacobian(&pose, &geometry.wrench);
        let mut rhs = residual;
        for r in rhs.iter_mut() {
            *r = -*r;
        }
        let step = least_squares(jacobian, rhs).ok_or(FkError::Singular)?;
        let full_step = max_abs(&step);
        let mut alpha = 1.0;
        let mut candidate = add_scaled(&pose, 1.0, &step);
        let mut candidate_residual = difference(&cable_lengths(&candidate), lengths);
        let current = squared_norm(&residual);
        for _ in 0..8 {
            if full_step <= LINE_SEARCH_THRESHOLD || squared_norm(&candidate_residual) <= current {
                break;
            }
            alpha *= 0.5;
            candidate = add_scaled(&pose, alpha, &step);
            candidate_residual = difference(&cable_lengths(&candidate), lengths);
        }
        pose = candidate;
        residual = candidate_residual;
        if !all_finite(&residual) {
            return Err(FkError::NonFinite);
        }
        if full_step <= FK_TOLERANCE {
            if max_abs(&residual) > FK_RESIDUAL_LIMIT {
                return Err(FkError::Inconsistent);
            }
            return Ok((pose, iteration));
        }
    }
    Err(FkError::NotConverged)
}
