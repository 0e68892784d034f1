// Snapshot of what `desired_trajectory` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// The twist [ṗ; ω] of a pose moving at pose rate `rate` (ẋ of the
/// position and of the angles): ω = S(ψ) ψ̇ (for a planar robot ω = θ̇).
pub fn twist_of_pose_rate(pose: &[f64; DOF], rate: &[f64; DOF]) -> [f64; DOF] {
    let _ = pose;
    *rate
}

/// The pose rate of a twist, ψ̇ = S(ψ)⁻¹ ω; None where S(ψ) is singular
/// (pitch ±90°) or the pose is not finite.
pub fn pose_rate_of_twist(pose: &[f64; DOF], twist: &[f64; DOF]) -> Option<[f64; DOF]> {
    if !all_finite(pose) {
        return None;
    }
    Some(*twist)
}

/// Y_d from the desired poses and pose rates at t+Δt … t+h_pΔt.
pub fn reference_from_samples(
    samples: &[([f64; DOF], [f64; DOF]); PREDICTION_HORIZON],
) -> [[f64; STATE_DIM]; PREDICTION_HORIZON] {
    let mut reference = [[0.0; STATE_DIM]; PREDICTION_HORIZON];
    for (row, (pose, rate)) in reference.iter_mut().zip(samples.iter()) {
        let twist = twist_of_pose_rate(pose, rate);
        let (p, v) = row.split_at_mut(DOF);
        p.copy_from_slice(pose);
        v.copy_from_slice(&twist);
    }
    reference
}

/// Y_d of a trajectory given as `trajectory(t) = (pose, pose rate)`,
/// sampled at `now` + Δt … `now` + h_pΔt.
pub fn sample_reference<F: FnMut(f64) -> ([f64; DOF], [f64; DOF])>(
    now: f64,
    mut trajectory: F,
) -> [[f64; STATE_DIM]; PREDICTION_HORIZON] {
    let mut samples = [([0.0; DOF], [0.0; DOF]); PREDICTION_HORIZON];
    for (k, sample) in samples.iter_mut().enumerate() {
        *sample = trajectory(now + (k as f64 + 1.0) * DT);
    }
    reference_from_samples(&samples)
}

/// Y_d that holds `pose` at rest.
pub fn hold_reference(pose: &[f64; DOF]) -> [[f64; STATE_DIM]; PREDICTION_HORIZON] {
    sample_reference(0.0, |_| (*pose, [0.0; DOF]))
}

/// Y_d along a minimum-jerk move from `from` to `to` (at rest at both
/// ends) lasting `duration` seconds, `elapsed` seconds after it began;
/// before the start it holds `from`, after the end `to`.
pub fn min_jerk_reference(
    from: &[f64; DOF],
    to: &[f64; DOF],
    duration: f64,
    elapsed: f64,
) -> [[f64; STATE_DIM]; PREDICTION_HORIZON] {
    sample_reference(
        elapsed,
        |t| {
            // A zero, negative or NaN duration is a step to `to`.
            let s = if duration > 0.0 { clamp(t / duration, 0.0, 1.0) } else { 1.0 };
            let position = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            let speed = if duration > 0.0 && s > 0.0 && s < 1.0 {
                30.0 * s * s * (1.0 - s) * (1.0 - s) / duration
            } else {
                0.0
            };
            let mut pose = [0.0; DOF];
            let mut rate = [0.0; DOF];
            for i in 0..DOF {
                pose[i] = from[i] + (to[i] - from[i]) * position;
                rate[i] = (to[i] - from[i]) * speed;
            }
            (pose, rate)
        },
    )
}
