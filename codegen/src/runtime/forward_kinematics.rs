//! Forward kinematics: Gauss-Newton on the cable-length equations, each
//! step by the module's QR least squares, with the reference's
//! backtracking, tolerance, iteration cap and consistency check
//! (`cdpr_reference::forward_kinematics`). The robot enters through `pose_geometry`,
//! `length_jacobian`, `qr_factor` and `QrFactor::solve`, which are
//! generated.

use super::*;

/// A step at most this long (max |Δ|) is taken whole: below it, ‖r‖ is
/// rounding and cannot decide (`cdpr_reference::forward_kinematics::LINE_SEARCH_THRESHOLD`).
pub(crate) const LINE_SEARCH_THRESHOLD: f64 = 1e-6;

/// The largest ratio of two successive whole steps from which the error left
/// is estimated (`cdpr_reference::forward_kinematics::CONTRACTION_LIMIT`).
pub(crate) const CONTRACTION_LIMIT: f64 = 0.1;

/// Why forward kinematics gave no pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FkError {
    NonFinite,
    NotConverged,
    Singular,
    Inconsistent,
}

/// A pose with its cable lengths and geometry (`pose_geometry`; no geometry
/// when a cable there has no length), as forward kinematics evaluated it,
/// and the QR factorisation of ∂l/∂x there once the step has made it (for
/// the pose rates; the next step's first Gauss-Newton iteration reuses it).
/// The invariant every write keeps: `lengths` and `geometry` are those of
/// `pose`, and `jacobian_qr` is None or the QR of ∂l/∂x there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PoseEvaluation {
    pub(crate) pose: [f64; DOF],
    pub(crate) lengths: [f64; CABLES],
    pub(crate) geometry: Option<Geometry>,
    pub(crate) jacobian_qr: Option<QrFactor>,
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
    /// The evaluation of no pose: a NaN pose, which matches no pose forward
    /// kinematics starts from (it refuses a non-finite one before reading
    /// anything else).
    pub(crate) const NONE: PoseEvaluation =
        PoseEvaluation { pose: [f64::NAN; DOF], lengths: [0.0; CABLES], geometry: None, jacobian_qr: None };

    /// This becomes the evaluation of `pose`, in place (a kilobyte: built
    /// apart and moved in, it would be another kilobyte of the step's frame).
    #[inline(always)]
    pub(crate) fn move_to(&mut self, pose: &[f64; DOF]) {
        self.pose = *pose;
        self.jacobian_qr = None;
        pose_geometry(pose, &mut self.lengths, &mut self.geometry);
    }

    /// Whether this is the evaluation of `pose`, bit for bit (sin(−0.0) is
    /// −0.0, not sin(0.0)).
    #[inline(always)]
    pub(crate) fn is_at(&self, pose: &[f64; DOF]) -> bool {
        self.pose.iter().zip(pose.iter()).all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

/// Gauss-Newton on l(x) = `lengths` from the pose of `evaluation`: Δ =
/// argmin ‖∂l/∂x Δ + r‖, a step longer than 1e-6 halved (at most 8 times)
/// while ‖r‖ grows (shorter ones are below the rounding of ‖r‖ and taken
/// whole); converged when max |Δ| ≤ FK_TOLERANCE or when, after two whole
/// steps with ρ = max |Δ_k| / max |Δ_{k−1}| ≤ CONTRACTION_LIMIT, the error
/// left ρ/(1 − ρ) max |Δ_k| is (the iteration that would only confirm it is
/// not run); inconsistent when max |r| > FK_RESIDUAL_LIMIT. The iterates are
/// those of the reference's Gauss-Newton.
///
/// `evaluation` is the start on entry and the converged pose on return (on
/// an error, the last iterate's), in place: each pose is evaluated once, by
/// `pose_geometry` (its lengths for the residual, its W, R and S for the next
/// iteration's Jacobian), the step reads the converged pose's geometry from
/// it instead of evaluating it again, and the next step starts from it (the
/// controller keeps it with its last pose), with the factorisation of its
/// ∂l/∂x that the step made. Kept in place because a pose's evaluation is
/// a kilobyte: returned and stored by value, its copies cost more than the
/// factorisation it saves.
pub(crate) fn forward_kinematics(
    lengths: &[f64; CABLES],
    evaluation: &mut PoseEvaluation,
) -> Result<u32, FkError> {
    if !all_finite(lengths) || !all_finite(&evaluation.pose) {
        return Err(FkError::NonFinite);
    }
    let mut residual = difference(&evaluation.lengths, lengths);
    let mut iteration = 0u32;
    // max |Δ| of the last step when it was taken whole.
    let mut previous_whole_step: Option<f64> = None;
    while iteration < FK_MAX_ITERATIONS {
        iteration += 1;
        let here = evaluation.geometry.as_ref().ok_or(FkError::Singular)?;
        let mut rhs = residual;
        for r in rhs.iter_mut() {
            *r = -*r;
        }
        // The start's ∂l/∂x as the last step factorised it when it was the pose that step found; otherwise factorised here, into the evaluation's own (a factorisation on the stack is half a kilobyte more of the step's frame).
        if evaluation.jacobian_qr.is_none() {
            qr_factor(&length_jacobian(here), &mut evaluation.jacobian_qr);
        }
        let step = evaluation.jacobian_qr.as_ref().ok_or(FkError::Singular)?.solve(rhs);
        let full_step = max_abs(&step);
        // Each candidate is evaluated into `evaluation`: the last pose's geometry is not needed once its step is computed.
        let pose = evaluation.pose;
        let mut alpha = 1.0;
        evaluation.move_to(&add_scaled(&pose, 1.0, &step));
        let mut candidate_residual = difference(&evaluation.lengths, lengths);
        let current = squared_norm(&residual);
        for _ in 0..8 {
            if full_step <= LINE_SEARCH_THRESHOLD || squared_norm(&candidate_residual) <= current {
                break;
            }
            alpha *= 0.5;
            evaluation.move_to(&add_scaled(&pose, alpha, &step));
            candidate_residual = difference(&evaluation.lengths, lengths);
        }
        residual = candidate_residual;
        if !all_finite(&residual) {
            return Err(FkError::NonFinite);
        }
        let whole = alpha == 1.0;
        // A NaN ratio (or 0/0) compares false: no estimate then.
        let ratio = match previous_whole_step {
            Some(previous) if whole => full_step / previous,
            _ => f64::NAN,
        };
        let error_left = if ratio <= CONTRACTION_LIMIT {
            full_step * ratio / (1.0 - ratio)
        } else {
            f64::INFINITY
        };
        previous_whole_step = if whole { Some(full_step) } else { None };
        if full_step <= FK_TOLERANCE || error_left <= FK_TOLERANCE {
            if max_abs(&residual) > FK_RESIDUAL_LIMIT {
                return Err(FkError::Inconsistent);
            }
            return Ok(iteration);
        }
    }
    Err(FkError::NotConverged)
}
