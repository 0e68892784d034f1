//! Forward kinematics: Gauss-Newton on the cable-length equations, each
//! step by the module's QR least squares, with the reference's
//! backtracking, secant for slow steps, tolerance, iteration cap and
//! consistency check (`cdpr_reference::forward_kinematics`). The robot enters through `pose_geometry`,
//! `length_jacobian`, `qr_factor` and `QrFactor::solve`, which are
//! generated.

use super::*;

/// A Gauss-Newton step at most this long (max |Δ|) is not backtracked (taken
/// whole, or at its secant scale): below it, ‖r‖ is rounding and cannot
/// decide (`cdpr_reference::forward_kinematics::LINE_SEARCH_THRESHOLD`).
pub(crate) const LINE_SEARCH_THRESHOLD: f64 = 1e-6;

/// The largest ratio of two successive whole steps from which the error left
/// is estimated, and below which a step is not tested for its secant
/// (`cdpr_reference::forward_kinematics::CONTRACTION_LIMIT`).
pub(crate) const CONTRACTION_LIMIT: f64 = 0.1;

/// A step that is not a contraction and reverses the last one by this
/// fraction of it, or repeats this fraction of it, is scaled by its secant
/// (`cdpr_reference::forward_kinematics::SECANT_RATIO`).
pub(crate) const SECANT_RATIO: f64 = 0.3;

/// The largest ratio of a repeating step that is scaled by its secant
/// (`cdpr_reference::forward_kinematics::SECANT_MAX_RATIO`).
pub(crate) const SECANT_MAX_RATIO: f64 = 0.9;

/// The largest scale of a secant step
/// (`cdpr_reference::forward_kinematics::SECANT_MAX_SCALE`).
pub(crate) const SECANT_MAX_SCALE: f64 = 10.0;

/// α_prev/(1 − ρ), ρ = Δ·Δ_prev / ‖Δ_prev‖² = 1 − c α_prev, when
/// ρ ≤ −SECANT_RATIO or SECANT_RATIO ≤ ρ ≤ SECANT_MAX_RATIO (along a motion
/// the cables barely see Gauss-Newton's step is −c times the error: 1/c
/// lands on the fixed point along it), else 1
/// (`cdpr_reference::forward_kinematics::secant_scale`).
#[inline(never)]
fn secant_scale(step: &[f64; DOF], previous: &[f64; DOF], previous_scale: f64) -> f64 {
    // Summed in order, as the reference sums them (`dot` pairs the terms).
    let along = step.iter().zip(previous.iter()).fold(0.0, |acc, (a, b)| acc + a * b);
    let ratio = along / squared_norm(previous);
    if ratio <= -SECANT_RATIO || (SECANT_RATIO..=SECANT_MAX_RATIO).contains(&ratio) {
        let scale = previous_scale / (1.0 - ratio);
        if scale > SECANT_MAX_SCALE { SECANT_MAX_SCALE } else { scale }
    } else {
        1.0
    }
}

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
/// argmin ‖∂l/∂x Δ + r‖; a step that does not contract the last, with
/// ρ = Δ·Δ_prev / ‖Δ_prev‖² ≤ −SECANT_RATIO or in [SECANT_RATIO,
/// SECANT_MAX_RATIO], first scaled by its secant α_prev/(1 − ρ) (at most
/// SECANT_MAX_SCALE); a step longer than 1e-6 then halved (at most 8 times)
/// while ‖r‖ grows (shorter ones are below the rounding of ‖r‖); converged
/// when max |Δ| ≤ FK_TOLERANCE or when, after two whole steps with
/// ρ = max |Δ_k| / max |Δ_{k−1}| ≤ CONTRACTION_LIMIT, the error left
/// ρ/(1 − ρ) max |Δ_k| is (the iteration that would only confirm it is not
/// run); inconsistent when max |r| > FK_RESIDUAL_LIMIT. The iterates are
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
    // The last Gauss-Newton step, its max |Δ| (NaN before the first: a NaN compares false, so no test and no estimate) and the scale it was taken at.
    let mut previous_step = [0.0; DOF];
    let mut previous_max = f64::NAN;
    let mut previous_scale = 1.0;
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
        // Only a step that does not contract the last is measured against it: a well-conditioned robot's second step is ~1e-4 of its first and never pays for the test.
        let mut alpha =
            if full_step > CONTRACTION_LIMIT * previous_max { secant_scale(&step, &previous_step, previous_scale) } else { 1.0 };
        evaluation.move_to(&add_scaled(&pose, alpha, &step));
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
        let ratio = if whole && previous_scale == 1.0 { full_step / previous_max } else { f64::NAN };
        let error_left = if ratio <= CONTRACTION_LIMIT {
            full_step * ratio / (1.0 - ratio)
        } else {
            f64::INFINITY
        };
        previous_step = step;
        previous_max = full_step;
        previous_scale = alpha;
        if full_step <= FK_TOLERANCE || error_left <= FK_TOLERANCE {
            if max_abs(&residual) > FK_RESIDUAL_LIMIT {
                return Err(FkError::Inconsistent);
            }
            return Ok(iteration);
        }
    }
    Err(FkError::NotConverged)
}
