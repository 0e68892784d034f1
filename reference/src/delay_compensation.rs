//! What the controller does about the time between its measurement and its
//! command acting ([`DriveTiming`]): without it, one control period of bus
//! delay makes HRPCable's tension loop and the MPC around it oscillate
//! (FIDELITY.md measures it at 100 mm on pick-and-place).
//!
//! **The tension loop (a Smith predictor).** A correction c (m/s of cable,
//! the PI part of the tension loop's command) issued at t_j acts over
//! [t_j + D, t_{j+1} + D] through the drive's velocity lag τ_v, and the load
//! pins see the tension it makes through their filter τ_f. With s(t) the
//! unit-step response of the two lags in series and S(t) = ∫₀ᵗ s, the part
//! of that correction a measurement a periods later does not show yet is
//!
//! ```text
//! w_a = 1 − [S(a Δt − D) − S(a Δt − D − Δt)] / Δt,        a = 1, 2, …
//! S(t) = t − (τ_v² (1 − e^{−t/τ_v}) − τ_f² (1 − e^{−t/τ_f})) / (τ_v − τ_f)   (t > 0)
//! ```
//!
//! (with the equal-lag and single-lag limits), and the loop acts on the
//! tension the cable will have once the corrections in flight have arrived:
//!
//! ```text
//! τ̂_i = τ_i − (EA / l_i) Δt Σ_a w_a c_{i, j−a}
//! ```
//!
//! (a correction that pays cable out, c > 0, lowers the tension by EA/l per
//! metre; with a declared relaxation by (1 + f) EA/l, the cable's stiffness
//! against a change within a few periods: with EA alone, HRPCable's
//! `stiffness+50%` fault case, whose cables are then 1.875 EA stiff against
//! fast changes, let a cable go slack). The weights are kept while w_a > [`UNSEEN_TOLERANCE`], at most
//! [`MAX_UNSEEN_PERIODS`] of them.
//!
//! **The MPC (the state over the delay).** The QP's first set-point acts
//! round(D/Δt) periods after the measurement; over them the set-points
//! already given act. So the state the QP starts from is predicted with the
//! discrete model, y ← A y + B τ_d,prev + v, that many times, and the
//! reference is taken as many periods ahead (its last sample repeated).

use crate::robot::{DriveTiming, Robot};

/// Below this the unseen fraction of a correction is taken as zero.
pub const UNSEEN_TOLERANCE: f64 = 1e-6;

/// Most periods a correction is remembered (the history's length): the
/// validated timing (each of the delay and the two lags at most 10
/// periods) leaves less than [`UNSEEN_TOLERANCE`] unseen after 256.
pub const MAX_UNSEEN_PERIODS: usize = 256;

/// Most periods the MPC's state is predicted ahead.
pub const MAX_PREDICTION_PERIODS: usize = 10;

/// S(t) = ∫₀ᵗ s(u) du, s the unit-step response of first-order lags of time
/// constants `a` and `b` in series (0: no lag).
pub fn step_response_integral(t: f64, a: f64, b: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    // ∫₀ᵗ e^{−u/τ} du.
    let decay = |tau: f64| tau * (1.0 - (-t / tau).exp());
    match (a > 0.0, b > 0.0) {
        (false, false) => t,
        (true, false) => t - decay(a),
        (false, true) => t - decay(b),
        // Nearly equal lags: the general form cancels; the equal-lag form is
        // within the lags' relative difference (< 1e-6) of it.
        _ if (a - b).abs() <= 1e-6 * a.max(b) => {
            let e = (-t / a).exp();
            t - (2.0 * a * (1.0 - e) - t * e)
        }
        _ => t - (a * decay(a) - b * decay(b)) / (a - b),
    }
}

/// The weights w_1, w_2, … of the corrections in flight (empty when the
/// timing is all zero: no compensation).
pub fn unseen_weights(dt: f64, timing: &DriveTiming) -> Vec<f64> {
    let (d, a, b) = (
        timing.actuation_delay,
        timing.velocity_time_constant,
        timing.load_pin_filter,
    );
    if !(d > 0.0 || a > 0.0 || b > 0.0) || !(dt > 0.0) {
        return Vec::new();
    }
    let mut weights = Vec::new();
    for age in 1..=MAX_UNSEEN_PERIODS {
        let t = age as f64 * dt;
        let seen =
            (step_response_integral(t - d, a, b) - step_response_integral(t - d - dt, a, b)) / dt;
        let unseen = (1.0 - seen).clamp(0.0, 1.0);
        if unseen <= UNSEEN_TOLERANCE {
            break;
        }
        weights.push(unseen);
    }
    weights
}

/// The weights of `robot`'s tension loop: [`unseen_weights`] of its timing,
/// none without a cable stiffness (a length in flight is no tension then).
pub fn tension_loop_weights(robot: &Robot) -> Vec<f64> {
    match robot.drives.cable_stiffness {
        Some(_) => unseen_weights(robot.mpc.dt, &robot.drives.timing),
        None => Vec::new(),
    }
}

/// round(D / Δt), at most [`MAX_PREDICTION_PERIODS`]: how many periods the
/// MPC's state is predicted ahead.
pub fn prediction_periods(dt: f64, timing: &DriveTiming) -> usize {
    let k = (timing.actuation_delay / dt).round();
    if k.is_finite() && k > 0.0 {
        (k as usize).min(MAX_PREDICTION_PERIODS)
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(d: f64, a: f64, b: f64) -> DriveTiming {
        DriveTiming {
            actuation_delay: d,
            velocity_time_constant: a,
            load_pin_filter: b,
        }
    }

    /// The weights against a direct simulation of one correction through
    /// the delay and the two lags.
    #[test]
    fn the_weights_are_what_a_pulse_through_the_delay_and_lags_leaves_unseen() {
        let dt = 0.01;
        for (d, a, b) in [
            (0.012, 0.01, 0.0106),
            (0.012, 0.0, 0.0),
            (0.0, 0.01, 0.0),
            (0.02, 0.005, 0.005),
            (0.0, 0.0, 0.003),
        ] {
            let w = unseen_weights(dt, &timing(d, a, b));
            // Euler through u → lag a → lag b, the seen length ∫ y.
            let h = 1e-6;
            let (mut x, mut y, mut seen) = (0.0f64, 0.0f64, 0.0f64);
            let mut t = 0.0;
            for (age, wa) in w.iter().enumerate() {
                let until = (age + 1) as f64 * dt;
                while t < until - 0.5 * h {
                    let u = if t >= d && t < d + dt { 1.0 } else { 0.0 };
                    let xa = if a > 0.0 { x } else { u };
                    let yb = if b > 0.0 { y } else { xa };
                    seen += yb * h;
                    if a > 0.0 {
                        x += (u - x) / a * h;
                    }
                    if b > 0.0 {
                        y += (xa - y) / b * h;
                    }
                    t += h;
                }
                let simulated = 1.0 - seen / dt;
                assert!(
                    (wa - simulated).abs() < 2e-3,
                    "{d} {a} {b} age {}: {wa} vs {simulated}",
                    age + 1
                );
            }
            assert!(w.iter().all(|v| (0.0..=1.0).contains(v)));
            assert!(w.windows(2).all(|p| p[1] <= p[0] + 1e-12), "{w:?}");
        }
        // A pure delay of 1.2 periods: the last correction unseen, the one
        // before a fifth unseen.
        let w = unseen_weights(dt, &timing(0.012, 0.0, 0.0));
        assert_eq!(w.len(), 2);
        assert!(
            (w[0] - 1.0).abs() < 1e-12 && (w[1] - 0.2).abs() < 1e-9,
            "{w:?}"
        );
        assert!(unseen_weights(dt, &DriveTiming::default()).is_empty());
    }

    #[test]
    fn the_equal_lag_limit_is_continuous() {
        for t in [0.001, 0.01, 0.05] {
            let equal = step_response_integral(t, 0.01, 0.01);
            // Either side of the switch between the two forms, and a lag
            // 1e-8 s longer moves S by about that much: no jump beyond it.
            for rel in [0.9e-6, 1.1e-6, 1e-4] {
                let near = step_response_integral(t, 0.01, 0.01 * (1.0 + rel));
                assert!(
                    (equal - near).abs() < 2.0 * 0.01 * rel,
                    "{rel}: {equal} {near}"
                );
            }
        }
        assert_eq!(prediction_periods(0.01, &timing(0.012, 0.0, 0.0)), 1);
        assert_eq!(prediction_periods(0.01, &timing(0.004, 0.0, 0.0)), 0);
        assert_eq!(
            prediction_periods(0.01, &timing(1.0, 0.0, 0.0)),
            MAX_PREDICTION_PERIODS
        );
    }
}
