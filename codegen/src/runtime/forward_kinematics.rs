//! Forward kinematics: Gauss-Newton on the cable-length equations, each
//! step by the module's QR least squares, with the reference's
//! backtracking, tolerance, iteration cap and consistency check
//! (`cdpr_reference::forward_kinematics`). The robot enters through `pose_geometry`,
//! `length_jacobian` and `least_squares`, which are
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

/// A pose with its cable lengths and geometry (`pose_geometry`; no geometry
/// when a cable there has no length), as forward kinematics evaluated it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PoseEvaluation {
    pub(crate) pose: [f64; DOF],
    pub(crate) lengths: [f64; CABLES],
    pub(crate) geometry: Option<Geometry>,
}

/// What a pose determines, so not part of a controller's state: two
/// controllers at the same last pose are equal whether or not either holds
/// its evaluation.
impl PartialEq for PoseEvaluation {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl PoseEvaluation {
    /// `pose` evaluated.
    #[inline(always)]
    pub(crate) fn at(pose: &[f64; DOF]) -> Self {
        let (lengths, geometry) = pose_geometry(pose);
        PoseEvaluation { pose: *pose, lengths, geometry }
    }

    /// Whether this is the evaluation of `pose`, bit for bit (sin(−0.0) is
    /// −0.0, not sin(0.0)).
    #[inline(always)]
    pub(crate) fn is_at(&self, pose: &[f64; DOF]) -> bool {
        self.pose.iter().zip(pose.iter()).all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

/// Gauss-Newton on l(x) = `lengths` from `start`'s pose: Δ = argmin
/// ‖∂l/∂x Δ + r‖, a step longer than 1e-6 halved (at most 8 times) while ‖r‖
/// grows (shorter ones are below the rounding of ‖r‖ and taken whole);
/// converged when max |Δ| ≤ FK_TOLERANCE, inconsistent when max |r| >
/// FK_RESIDUAL_LIMIT.
///
/// Each pose is evaluated once, by `pose_geometry` (its lengths for the
/// residual, its W, R and S for the next iteration's Jacobian), and the
/// converged pose's evaluation is returned, so that the step does not
/// evaluate it again and the next step starts from it (the controller keeps
/// it with its last pose): the trigonometry and the cable vectors of a pose
/// are computed once.
pub(crate) fn forward_kinematics(
    lengths: &[f64; CABLES],
    start: &PoseEvaluation,
) -> Result<(PoseEvaluation, u32), FkError> {
    if !all_finite(lengths) || !all_finite(&start.pose) {
        return Err(FkError::NonFinite);
    }
    let mut pose = start.pose;
    let mut pose_lengths = start.lengths;
    let mut geometry = start.geometry;
    let mut residual = difference(&pose_lengths, lengths);
    let mut iteration = 0u32;
    while iteration < FK_MAX_ITERATIONS {
        iteration += 1;
        let jacobian = length_jacobian(geometry.as_ref().ok_or(FkError::Singular)?);
        let mut rhs = residual;
        for r in rhs.iter_mut() {
            *r = -*r;
        }
        let step = least_squares(jacobian, rhs).ok_or(FkError::Singular)?;
        let full_step = max_abs(&step);
        let mut alpha = 1.0;
        let mut candidate = add_scaled(&pose, 1.0, &step);
        let (mut candidate_lengths, mut candidate_geometry) = pose_geometry(&candidate);
        let mut candidate_residual = difference(&candidate_lengths, lengths);
        let current = squared_norm(&residual);
        for _ in 0..8 {
            if full_step <= LINE_SEARCH_THRESHOLD || squared_norm(&candidate_residual) <= current {
                break;
            }
            alpha *= 0.5;
            candidate = add_scaled(&pose, alpha, &step);
            (candidate_lengths, candidate_geometry) = pose_geometry(&candidate);
            candidate_residual = difference(&candidate_lengths, lengths);
        }
        pose = candidate;
        pose_lengths = candidate_lengths;
        residual = candidate_residual;
        geometry = candidate_geometry;
        if !all_finite(&residual) {
            return Err(FkError::NonFinite);
        }
        if full_step <= FK_TOLERANCE {
            if max_abs(&residual) > FK_RESIDUAL_LIMIT {
                return Err(FkError::Inconsistent);
            }
            return Ok((PoseEvaluation { pose, lengths: pose_lengths, geometry }, iteration));
        }
    }
    Err(FkError::NotConverged)
}
