//! The cable-tension loop of section III-B (`cdpr_reference::tension_loop`),
//! with the corrections in flight of `cdpr_reference::delay_compensation`
//! when the drives have a delay the load pins do not show yet.
//!
//! Per cable i: e = τ_d − τ̂ with τ̂ = τ − (EA/l) Δt Σ_a w_a c_a (the
//! corrections c of the last U periods, weighted by the part w_a of each the
//! load pins do not show yet; τ̂ = τ when U = 0 or without `stiffness`),
//! ∫e with anti-windup, l̇_cmd = −(Wᵀ ẋ_MPC)_i − k_p e − k_i ∫e, and
//! q̇_d = l̇_cmd · G / r within ±MAX_MOTOR_VELOCITY; the correction
//! c = l̇_cmd − l̇_ff commanded joins the history, newest first. A module
//! without that compensation calls it with U = 0 (no history at all).

use super::*;

/// The motor velocity commands q̇_d of one period, from the tension set-points
/// `setpoints` (τ_d), the load pins' `measured` tensions and the feed-forward
/// −Wᵀ `twist`; `stiffness` is EA/l per cable, for τ̂.
pub(crate) fn tension_loop<const U: usize>(
    integral: &mut [f64; CABLES],
    history: &mut [[f64; CABLES]; U],
    unseen_weights: &[f64; U],
    setpoints: &[f64; CABLES],
    measured: &[f64; CABLES],
    stiffness: Option<&[f64; CABLES]>,
    w: &[[f64; CABLES]; DOF],
    twist: &[f64; DOF],
) -> [f64; CABLES] {
    let mut predicted = *measured;
    if let Some(k) = stiffness {
        for (weight, past) in unseen_weights.iter().zip(history.iter()) {
            for ((p, &ki), &c) in predicted.iter_mut().zip(k.iter()).zip(past.iter()) {
                *p -= ki * DT * weight * c;
            }
        }
    }
    // Wᵀ ẋ, a row of W at a time (each entry summed from the first row down,
    // from its first term: the compiler may not drop a leading 0.0 + …, which
    // turns −0.0 into 0.0), so that the rows' products vectorise.
    let mut length_rates = [0.0; CABLES];
    let mut rows = w.iter().zip(twist.iter());
    if let Some((row, v)) = rows.next() {
        for (l, x) in length_rates.iter_mut().zip(row.iter()) {
            *l = x * v;
        }
    }
    for (row, v) in rows {
        for (l, x) in length_rates.iter_mut().zip(row.iter()) {
            *l += x * v;
        }
    }
    let mut commands = [0.0; CABLES];
    let mut correction = [0.0; CABLES];
    for i in 0..CABLES {
        let feed_forward = -length_rates[i];
        let error = setpoints[i] - predicted[i];
        integral[i] = clamp(
            integral[i] + error * DT,
            -TENSION_INTEGRAL_LIMIT,
            TENSION_INTEGRAL_LIMIT,
        );
        let rate = feed_forward - TENSION_KP * error - TENSION_KI * integral[i];
        commands[i] = clamp(
            rate * MOTOR_RADIANS_PER_LENGTH,
            -MAX_MOTOR_VELOCITY,
            MAX_MOTOR_VELOCITY,
        );
        correction[i] = commands[i] * LENGTH_PER_MOTOR_RADIAN - feed_forward;
    }
    // U is a constant: without a history there is nothing to rotate.
    if U > 0 {
        history.rotate_right(1);
        history[0] = correction;
    }
    commands
}
