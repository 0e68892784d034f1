//! A tuning derived from the robot itself: what a description may leave out.
//!
//! A weight or a gain means something only against the robot's own scales:
//! a pose weight of 2e7 is stiff on a 23 kg platform and limp on a 500 kg
//! one. Every value below is therefore a dimensionless constant ([`Knobs`])
//! times a scale computed from the robot at home, so that the same constants
//! give the same closed-loop behaviour on a 5 kg and a 500 kg robot. The
//! weights' and gains' scales are per control move, and the constants
//! were measured with moves Δt = 10 ms long: a faster sampling blocks the
//! moves to that length and applies them there (see "sampling time" below).
//!
//! **Authority.** With G = M(home)⁻¹ W(home) (n × m, the acceleration one
//! newton of each cable gives each degree of freedom), a_i = ‖row i of G‖₂
//! is how many m/s² (rad/s²) a newton buys on DOF i. A tension change Δτ
//! moves DOF i by about a_i Δt² Δτ in one period and changes its velocity
//! by a_i Δt Δτ, so `e / (a_i Δt²)` and `ε / (a_i Δt)` are the tensions that
//! a pose error e and a velocity error ε are worth.
//!
//! **MPC weights** (eqs. 5-7). Dividing the cost by k_Δu,
//!
//! ```text
//! J / k_Δu = Σ β_p (e_i / (a_i Δt²))² + β_v (ε_i / (a_i Δt))² + γ τ² + Δτ²
//! ```
//!
//! every term is in N², so the β's compare like with like on any robot
//! (β_p = 2e-3, β_v = 0.4, γ = 3e-4):
//!
//! ```text
//! K_Y pose_i     = β_p k_Δu / (a_i Δt²)²
//! K_Y velocity_i = β_v k_Δu / (a_i Δt)²
//! K_U            = γ k_Δu
//! k_Δu           = 3e4 / (τ_max − τ_min)²     (the cost's scale only: 1/3 on HRPCable)
//! ```
//!
//! A rotation's weights are at least the (geometric) mean of the
//! translations': the acceptance budget (5 mm, 0.3° ≈ 5 mrad) is the same
//! number in m and rad, and a platform whose cables turn it easily (high
//! rotational authority) would otherwise trade its attitude for tension.
//! β_v is what damps the loop: the paper's velocity weights (~1e-3 against
//! 2e7) are zero in effect, which is tolerable on HRPCable only because its
//! tension rate term damps it; on a lighter or heavier robot it is not.
//!
//! **What the estimate can see.** The pose is estimated from the cable
//! lengths, and with elastic cables those lengths are stretched by the
//! measured tensions: a tension misread by one newton moves DOF i's
//! estimate by s_i = ‖row i of (∂l/∂x)⁺‖ · l_max / EA at home. A weight
//! that answers that with G_i = s_i / (a_i Δt²) newtons closes a loop
//! tension → stretch → pose estimate → command → tension, and a DOF the
//! cables barely see (a small singular value of ∂l/∂x = −Wᵀ S, whose
//! authority a_i is small for the same reason) has G_i growing as its
//! inverse square. Each DOF is therefore weighted as if its authority were
//! at least s_i / G_max per period², so that no DOF answers a misread
//! newton with more than G_max = [`ESTIMATE_GAIN_LIMIT`]:
//!
//! ```text
//! K_Y pose_i     = β_p k_Δu / (max(a_i Δt², s_i / G_max))²
//! K_Y velocity_i = β_v k_Δu / (max(a_i Δt², s_i / G_max) / Δt)²
//! ```
//!
//! applied after the rotations' floor above, so that it bounds what the
//! floor adds too (a rotation the cables cannot see is not weighted up to
//! the translations'). Like the weights, G is per control move (∝ 1/Δt_d²,
//! Δt_d the design period, see "sampling time"): the limit was measured
//! with 10 ms moves, which a faster sampling keeps by blocking its moves;
//! with one move per period at a shorter Δt it binds sooner (CoGiRo at
//! 491 kg has G_z = 50 at 10 ms, 1250 at 2 ms), which no run has checked. At 10 ms, on the bundled robots, the
//! seven published layouts and the twelve random ones of the property test
//! G_i ≤ 50 (CoGiRo at 491 kg, in z), and the published layouts' derived
//! weights are the same with the limit lifted. It was set on the one family
//! found to fail without it: eight cables from the corners of a 5 × 3.2 × 2.4 m box to the corners of
//! a 0.3 × 0.2 × 0.2 m platform with 0.5 kg m² of inertia (and, in
//! `tests/layouts/radial_box.yaml`, a ninth pulling sideways), which leave
//! it radially and see its yaw at 4 mm of cable per radian (G_yaw = 426,
//! the next 42). Its loop is stable with the yaw weights at 1-3 % of the
//! derived ones and unstable at 0.5 % (the yaw and the platform's pendulum
//! modes undamped) and at 9 % (a 16 Hz oscillation of the diagonal cables'
//! set-points); the limit puts it at (64 / 426)² = 2.3 %. That is one
//! family's window, not a law: a 50 kg platform hung in a 10 × 6 × 4 m box
//! the same way (G_roll = 981) is unstable with any roll weight tried, and
//! `cdpr check` says so and names the weak motion.
//!
//! **Cables.** Without a stiffness the controller assumes cables sized for
//! their load, EA = 250 τ_max (a synthetic rope stretching 0.4 % at its
//! working load; 1e5 N for HRPCable's 400 N), and a damping c = 2e-3 s · EA.
//!
//! **Tension loop** (section III-B). A cable of length l has an axial
//! stiffness k = EA/l; reeling it in at k_p e m/s changes its tension by
//! k k_p Δt e per period, so the stiffest cable at home, k_max = EA / l_min,
//! sets the proportional gain as a fraction α = 1/8 of a deadbeat step,
//! and the integral acts over T_i = 100 Δt:
//!
//! ```text
//! k_p = α / (k_max Δt),   k_i = k_p / (100 Δt),   integral limit = (τ_max − τ_min) / 4 · 1 s
//! ```
//!
//! Why these two, measured with the closed-loop analysis
//! (`cdpr_simulator::stability`) at every pose `cdpr check` holds, on the
//! six published layouts, CoGiRo at 200, 300, 400 and 491 kg and the twelve
//! random layouts of the property test (25 robots): with α = 1/4 and
//! T_i = 20 Δt, six of them were unstable somewhere in their workspace.
//! A heavy platform on its cables leaves the tension loop nearly its full
//! deadbeat fraction (the platform hardly moves in one period), and at
//! α = 1/4 the loop, its winch lag and the MPC's response to the stretch
//! rate it causes oscillate at 12-15 Hz (CoGiRo ≥ 200 kg at the top of its
//! workspace); halving α removes that. The integral at 20 Δt (corner
//! 0.8 Hz) then costs too much phase at the platform's slow elastic and
//! pendulum modes (2-3 Hz on a suspended robot hanging low): at 100 Δt
//! (0.16 Hz) it still removes a steady tension error within seconds and
//! every one of the 25 is stable at every pose (with β_p = 2e-3, below:
//! the least damping 0.027 for CoGiRo at 491 kg, 13.5 Hz, otherwise ≥ 0.037).
//!
//! **Disturbance estimate.** The gain L = 1 − exp(−Δt / T_d) with T_d = 0.1 s:
//! the same time constant whatever the sampling time.
//!
//! **How the constants were chosen.** On the bundled robots and the six
//! published layouts of `tests/layouts/`, each with its core fields only:
//! β_v = 0.1, α = 0.5, T_d = 0.2 s carried payloads to 8-14 mm; β_v = 0.4,
//! α = 0.25, T_d = 0.1 s to 0.4-7.3 mm and kept every pick-and-place under
//! 3.2 mm and 0.3° (the rotation floor took the Cable Robot Simulator's
//! orientation error from 1.1° to 0.05°). β_p = 1e-2 stiffens the light
//! robots but makes the 8-cable gantry oscillate (24 mm) and β_p = 1e-1
//! loses it: what suits one robot is for `cdpr tune` to find. With the
//! tension loop's α = 1/8 and T_i = 100 Δt (above), β_p = 2e-3 rather than
//! 1e-3 took the 491 kg CoGiRo's payload error from 11.5 to 9.7 mm and
//! every pick-and-place of the layouts under 2.3 mm, and all 25 robots of
//! that measurement stay stable at every pose.
//!
//! **Sampling and horizons.** Δt = 10 ms, h_p = 6, h_c = 3: the paper's
//! horizons at the rate its hardware class runs.
//!
//! **Sampling time.** The formulas above are per control move: K_Y pose ∝
//! 1/Δt_d⁴, K_Y velocity ∝ 1/Δt_d², k_p a fraction of a deadbeat step over
//! Δt_d, T_i = 100 Δt_d, where Δt_d = b Δt is the design period, one move's
//! length, and b the move blocking (`crate::prediction`: each of the first
//! h_c − 1 moves held b periods, the last to the end of the horizon). A
//! description sampled faster than 10 ms gets b = round(10 ms / Δt) and
//! h_p = 6 b (h_c = 3): the same horizons in seconds, the same moves, the
//! constants applied at the period they were measured at, and K_Y / b,
//! because the horizon then samples the same motion b times as often
//! (the cost of a predicted trajectory stays what it was). The tension
//! loop's feed-forward ẋ_MPC is the twist at the end of the first move
//! (b periods of τ_d; one period without blocking, as before). The QP keeps
//! its m·h_c variables; what grows is the prediction (h_p reference
//! samples, and E's rows). The disturbance estimate's T_d is in seconds at
//! any Δt. The loop is then the 10 ms loop re-planned every Δt, but for
//! the first move's tension-rate term: z of eq. 9 is the set-point of one
//! period ago (the last one commanded), so k_Δu weighs the first move's
//! change over one period and the later moves' over b; k_Δu is not
//! rescaled for that (measured as it is, below). Measured
//! with `cdpr check` from core fields, every layout of `tests/layouts/` and
//! `tests/held_out/` is stable at every analysed pose at 1, 2, 3 and 5 ms;
//! the least damping, kntu_planar's and radial_box's (0.051 and 0.010 at
//! 10 ms): 0.059 / 0.067 at 1 ms, 0.051 / 0.060 at 2 ms, 0.035 / 0.047 at
//! 3 ms and 0.037 / 0.043 at 5 ms (lightly damped, warned, at 3 and 5 ms),
//! the others 0.12-0.68; HRPCable from its core fields 0.191 at 2 ms and
//! 0.152 at 5 ms. Pick-and-place (`cdpr simulate F --scenario
//! pick-and-place --fidelity exact`, max TE) at 2 ms against 10 ms:
//! kntu_planar 0.40 / 1.45 mm, kntu_vertical 0.43 / 1.52, desk4 0.65 /
//! 2.32, ipanema 0.49 / 1.09, caroca 0.70 / 1.93, cogiro 0.43 / 1.51,
//! cogiro_loaded 0.23 / 0.57, light8 1.03 / 2.29, offset8 1.47 / 2.72,
//! cable_robot_simulator 1.53 / 2.28, radial_box 2.49 / 5.88. With the
//! twist one period ahead as the feed-forward instead, the blocked loop was
//! as stable (least damping 0.061-0.57 at 2 ms) but 3-5× behind the 10 ms
//! one (kntu_planar 4.98 mm, light8 12.5, radial_box 13.7): the feed-forward
//! then led the cables by 2 ms where the 10 ms loop's leads them by 10,
//! and k_p alone (5×) recovered kntu_planar (1.26 mm) but left
//! cogiro_loaded unstable at 40 Hz.
//!
//! One move per period (b = 1 given, or h_p given, which implies it) is
//! the derivation the constants were first applied with at another Δt,
//! and the loop it gives is faster in seconds the faster the sampling:
//! at 5 ms four of the eight layouts of `tests/layouts/` are unstable
//! (kntu_planar, cogiro_loaded, radial_box, and cogiro at ρ 1.00026), at
//! 2 ms seven (cable_robot_simulator alone stable); HRPCable stays well
//! damped (ζ 0.061 and 0.051). Tried before the moves were blocked, on the
//! same layouts and not kept, each keeping 10 ms as it is:
//!
//! - the tension loop constant in seconds (α ∝ Δt/10 ms, T_i = 1 s):
//!   kntu_planar, ipanema, cogiro_loaded, radial_box and HRPCable all
//!   unstable at 2 ms (with the moves blocked it is what the design period
//!   gives; with them blocked and the gains per period of 2 ms instead,
//!   cogiro_loaded is unstable and radial_box's step fails);
//! - with it, the state weights matched to the first move's gains in
//!   seconds on a double integrator (pose and velocity errors to tension
//!   rate, h_p = 6, h_c = 3: pose ×7.0e-4 and velocity ×1.95e-3 of the
//!   per-period formulas at 2 ms, ×2.5e-2 and ×3.0e-2 at 5 ms): slow
//!   modes unstable on all five at 2 ms (1.8-3.8 Hz) and on three at 5 ms
//!   (2.4-3.0 Hz), because the first move then forgets the last set-point
//!   more slowly (at 2 ms its lag is 31 ms instead of 14.5 ms);
//! - matching that lag too, which takes K_U ×107 at 2 ms: kntu_planar and
//!   ipanema well damped (ζ 0.45-0.58), HRPCable drifting (ρ 1.00056),
//!   cogiro_loaded lost, and a steady pose bias 6000× the 10 ms one on the
//!   double integrator: K_U is the tension's weight, not a lag's; the
//!   same three gains from a weight of the first move's Δτ of its own
//!   (K_D = k_Δu diag(κ I, I, …), κ = 0.0104 at 2 ms and 1.40 at 5 ms, no
//!   bias): the same verdicts at 2 ms, and at 5 ms ipanema,
//!   cogiro_loaded and radial_box unstable at 2.6-3.3 Hz. The first move's
//!   gains of one DOF are not the loop: the later moves, the couplings and
//!   the cables' elasticity are not matched; blocking keeps them all.
//!
//! `cdpr tune` searches these constants against the loop's margin at the
//! poses `cdpr check` holds and the robot's own runs, at any b: with one
//! move per period at 2 ms (24 evaluations each) it found a tuning that
//! meets every figure and is well damped at every pose for five of the
//! seven layouts unstable there (kntu_planar, kntu_vertical, ipanema,
//! caroca, cogiro: 0.09-1.23 mm on pick-and-place, least ζ 0.070-0.105),
//! not for cogiro_loaded and radial_box. A Δt slower than 10 ms keeps b = 1
//! (a move is at least a period): at 20 ms seven of the eight are stable
//! (radial_box unstable at one pose, and at another its step fails forward
//! kinematics every period).

use crate::dynamics::model_accelerations;
use crate::kinematics::{cable_lengths, length_jacobian};
use crate::robot::Robot;
use nalgebra::DVector;

/// Sampling time when none is given, s.
pub const DEFAULT_DT: f64 = 0.01;
/// h_p when none is given.
pub const DEFAULT_PREDICTION_HORIZON: usize = 6;
/// h_c when none is given (at most h_p).
pub const DEFAULT_CONTROL_HORIZON: usize = 3;
/// EA / τ_max assumed when no stiffness is given.
pub const STIFFNESS_PER_MAX_TENSION: f64 = 250.0;
/// c / EA assumed when no damping is given, s.
pub const DAMPING_PER_STIFFNESS: f64 = 2e-3;

/// G_max: the most newtons of command a DOF's weights may answer one
/// newton of misread tension with, through the stretch in its estimate
/// (module docs).
pub const ESTIMATE_GAIN_LIMIT: f64 = 64.0;

/// The dimensionless constants of the derived tuning (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knobs {
    /// β_p: pose weight per unit of authority.
    pub pose: f64,
    /// β_v: velocity weight per unit of authority.
    pub velocity: f64,
    /// γ = K_U / k_Δu.
    pub tension: f64,
    /// α: the tension loop's proportional step as a fraction of deadbeat.
    pub loop_gain: f64,
    /// T_i / Δt_d of the tension loop's integral (Δt_d the design period, one control move).
    pub integral_periods: f64,
    /// T_d, s, of the disturbance estimate (0: off).
    pub disturbance_time: f64,
}

impl Default for Knobs {
    fn default() -> Self {
        Knobs {
            pose: 2.0e-3,
            velocity: 0.4,
            tension: 3.0e-4,
            loop_gain: 0.125,
            integral_periods: 100.0,
            disturbance_time: 0.1,
        }
    }
}

/// a_i = ‖row i of M⁻¹W‖₂ at home (m/s² or rad/s² per N); None when M is singular.
pub fn authorities(robot: &Robot) -> Option<Vec<f64>> {
    let n = robot.dof();
    let (per_tension, _) = model_accelerations(robot, &robot.home, &DVector::zeros(n))?;
    let a: Vec<f64> = (0..n).map(|i| per_tension.row(i).norm()).collect();
    a.iter().all(|v| v.is_finite() && *v > 0.0).then_some(a)
}

/// k_Δu for tension limits [min, max].
pub fn tension_rate_weight(tension_min: f64, tension_max: f64) -> f64 {
    3.0e4 / (tension_max - tension_min).powi(2)
}

/// EA assumed for cables of this robot when none is given, N.
pub fn cable_stiffness(tension_max: f64) -> f64 {
    STIFFNESS_PER_MAX_TENSION * tension_max
}

/// c assumed for cables of stiffness `ea` when none is given, N s/m.
pub fn cable_damping(ea: f64) -> f64 {
    DAMPING_PER_STIFFNESS * ea
}

/// s_i: how far one newton of misread tension moves DOF i's estimate at
/// home, through the stretch it adds to a cable's length (m or rad per N;
/// module docs). None when a value is not finite; a DOF ∂l/∂x does not see
/// at all (singular values below 1e-12 are dropped) gets s_i = 0 and no
/// limit, but it has no authority either, and [`state_weights`] gives up on
/// it at [`authorities`] first.
pub fn estimate_sensitivities(robot: &Robot) -> Option<Vec<f64>> {
    let ea = robot
        .drives
        .cable_stiffness
        .unwrap_or_else(|| cable_stiffness(robot.tension_max));
    let longest = cable_lengths(robot, &robot.home).amax();
    let pseudo_inverse = length_jacobian(robot, &robot.home)
        .pseudo_inverse(1e-12)
        .ok()?;
    let s: Vec<f64> = (0..robot.dof())
        .map(|i| pseudo_inverse.row(i).norm() * longest / ea)
        .collect();
    s.iter().all(|v| v.is_finite()).then_some(s)
}

/// The period the derived constants apply at: Δt_d = b Δt, one control
/// move's length (b the move blocking), so that a description sampled
/// faster with its moves blocked to the same length gets the loop the
/// constants were measured on (module docs, "sampling time").
pub fn design_period(robot: &Robot) -> f64 {
    robot.mpc.dt * robot.mpc.move_blocking.max(1) as f64
}

/// The move blocking b derived for sampling time `dt`: a control move as
/// long as [`DEFAULT_DT`], the period the constants were measured at (1 at
/// `DEFAULT_DT` and slower, 5 at 2 ms, 2 at 5 ms).
pub fn move_blocking(dt: f64) -> usize {
    if dt > 0.0 && dt < DEFAULT_DT {
        ((DEFAULT_DT / dt).round() as usize).clamp(1, MAX_MOVE_BLOCKING)
    } else {
        1
    }
}

/// The largest move blocking a description may give or derive: the
/// default six moves of it stay within the 100 periods a prediction
/// horizon may have (a 0.6 ms sampling and faster keep 16, moves shorter
/// than 10 ms).
pub const MAX_MOVE_BLOCKING: usize = 16;

/// G_i = s_i / (a_i Δt_d²): the newtons of command a weight of the derived
/// form answers one newton of misread tension with on DOF i (module docs).
pub fn estimate_gains(robot: &Robot) -> Option<Vec<f64>> {
    let a = authorities(robot)?;
    let seen = estimate_sensitivities(robot)?;
    let dt2 = design_period(robot).powi(2);
    Some(seen.iter().zip(&a).map(|(s, a)| s / (a * dt2)).collect())
}

/// The K_Y diagonal (2n values) for `robot`'s design period Δt_d and k_Δu,
/// divided by the move blocking b: with moves b periods long the horizon
/// samples the same motion b times as often, and K_Y / b keeps its cost.
pub fn state_weights(robot: &Robot, knobs: &Knobs) -> Option<Vec<f64>> {
    let a = authorities(robot)?;
    let seen = estimate_sensitivities(robot)?;
    let dt = design_period(robot);
    let per_sample = 1.0 / robot.mpc.move_blocking.max(1) as f64;
    let k_d = robot.mpc.tension_rate_weight;
    // The weights of a DOF that moves `per_period` per newton in one period².
    let pose_weight = |per_period: f64| knobs.pose * k_d / per_period.powi(2);
    let velocity_weight = |per_period: f64| knobs.velocity * k_d / (per_period / dt).powi(2);
    let mut pose: Vec<f64> = a.iter().map(|a| pose_weight(a * dt * dt)).collect();
    let mut velocity: Vec<f64> = a.iter().map(|a| velocity_weight(a * dt * dt)).collect();
    // A rotation is weighted at least as a translation: the budgets are
    // alike in SI (5 mm, 0.3° ≈ 5 mrad), and a platform whose cables turn
    // it easily would otherwise let its attitude go to save tension.
    let translations = robot.motion.point_dim();
    let mean = |w: &[f64]| (w.iter().map(|v| v.ln()).sum::<f64>() / w.len() as f64).exp();
    let (pose_floor, velocity_floor) =
        (mean(&pose[..translations]), mean(&velocity[..translations]));
    for i in translations..a.len() {
        pose[i] = pose[i].max(pose_floor);
        velocity[i] = velocity[i].max(velocity_floor);
    }
    // No DOF answers a misread newton with more than G_max newtons, the
    // rotations' floor included (module docs).
    for (i, s) in seen.iter().enumerate() {
        let seen_per_period = s / ESTIMATE_GAIN_LIMIT;
        pose[i] = pose[i].min(pose_weight(seen_per_period));
        velocity[i] = velocity[i].min(velocity_weight(seen_per_period));
    }
    let w: Vec<f64> = pose
        .into_iter()
        .chain(velocity)
        .map(|v| v * per_sample)
        .collect();
    w.iter().all(|v| v.is_finite()).then_some(w)
}

/// K_U for `robot`'s k_Δu.
pub fn tension_weight(robot: &Robot, knobs: &Knobs) -> f64 {
    knobs.tension * robot.mpc.tension_rate_weight
}

/// k_p, (m/s)/N, for cables of stiffness `ea` at `robot`'s home, at the design period Δt_d (a fraction of a deadbeat step over one control move).
pub fn tension_loop_kp(robot: &Robot, ea: f64, knobs: &Knobs) -> f64 {
    let shortest = cable_lengths(robot, &robot.home)
        .iter()
        .fold(f64::INFINITY, |a, &l| a.min(l));
    knobs.loop_gain * shortest / (ea * design_period(robot))
}

/// k_i, (m/s)/(N s), for proportional gain `kp`: T_i = `integral_periods` Δt_d.
pub fn tension_loop_ki(robot: &Robot, kp: f64, knobs: &Knobs) -> f64 {
    kp / (knobs.integral_periods * design_period(robot))
}

/// The tension loop's integral bound, N s.
pub fn integral_limit(robot: &Robot) -> f64 {
    0.25 * (robot.tension_max - robot.tension_min)
}

/// L of the disturbance estimate for `robot`'s dt.
pub fn disturbance_gain(robot: &Robot, knobs: &Knobs) -> f64 {
    if knobs.disturbance_time > 0.0 {
        1.0 - (-robot.mpc.dt / knobs.disturbance_time).exp()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::planar_robot;

    /// Scaling the platform's mass and inertia by s scales every authority
    /// by 1/s and every state weight by s²: the cost, divided by k_Δu, is the same
    /// function of the tensions it takes to correct an error.
    #[test]
    fn weights_scale_with_the_robot() {
        let robot = planar_robot();
        let knobs = Knobs::default();
        let w1 = state_weights(&robot, &knobs).unwrap();
        let mut heavy = robot.clone();
        heavy.mass *= 10.0;
        heavy.inertia *= 10.0;
        let w10 = state_weights(&heavy, &knobs).unwrap();
        for (a, b) in w1.iter().zip(&w10) {
            assert!((b / a - 100.0).abs() < 1e-9, "{a} {b}");
        }
        let mut fast = robot.clone();
        fast.mpc.dt /= 2.0;
        let wf = state_weights(&fast, &knobs).unwrap();
        let n = robot.dof();
        assert!((wf[0] / w1[0] - 16.0).abs() < 1e-9);
        assert!((wf[n] / w1[n] - 4.0).abs() < 1e-9);
        // T_d in seconds: the same time constant at any dt.
        let l = disturbance_gain(&robot, &knobs);
        assert!((l - (1.0 - (-robot.mpc.dt / knobs.disturbance_time).exp())).abs() < 1e-12);
        let lf = disturbance_gain(&fast, &knobs);
        assert!(((1.0 - lf).powi(2) - (1.0 - l)).abs() < 1e-12);
    }

    /// Sampled b times faster with its moves b periods long, a robot gets
    /// the state weights of its 10 ms self divided by b and the same
    /// tension-loop gains (the design period is 10 ms either way), and the
    /// disturbance estimate's gain of the faster period (T_d in seconds).
    #[test]
    fn blocked_moves_keep_the_design_period() {
        let robot = planar_robot();
        let knobs = Knobs::default();
        let ea = 1e5;
        for b in [2usize, 5] {
            let mut fast = robot.clone();
            fast.mpc.dt = robot.mpc.dt / b as f64;
            fast.mpc.move_blocking = b;
            assert!((design_period(&fast) - robot.mpc.dt).abs() < 1e-15);
            assert_eq!(move_blocking(fast.mpc.dt), b);
            let (w, wf) = (
                state_weights(&robot, &knobs).unwrap(),
                state_weights(&fast, &knobs).unwrap(),
            );
            for (a, f) in w.iter().zip(&wf) {
                assert!((f * b as f64 / a - 1.0).abs() < 1e-12, "b = {b}: {a} {f}");
            }
            let (kp, kpf) = (
                tension_loop_kp(&robot, ea, &knobs),
                tension_loop_kp(&fast, ea, &knobs),
            );
            assert!((kpf / kp - 1.0).abs() < 1e-12);
            let (ki, kif) = (
                tension_loop_ki(&robot, kp, &knobs),
                tension_loop_ki(&fast, kpf, &knobs),
            );
            assert!((kif / ki - 1.0).abs() < 1e-12);
            let (l, lf) = (
                disturbance_gain(&robot, &knobs),
                disturbance_gain(&fast, &knobs),
            );
            assert!(((1.0 - lf).powi(b as i32) - (1.0 - l)).abs() < 1e-12);
        }
        assert_eq!(move_blocking(0.01), 1);
        assert_eq!(move_blocking(0.02), 1);
        assert_eq!(move_blocking(0.0005), MAX_MOVE_BLOCKING);
    }

    /// Cables soft enough that a misread newton moves the worst DOF's
    /// estimate 4 × G_max newtons' worth: that DOF's weights (pose and
    /// velocity) are the authority's times (G_max / G_i)², the others' as
    /// they were; EA enters the weights only through that limit.
    #[test]
    fn the_estimate_limits_the_weights_of_a_weakly_seen_dof() {
        let mut robot = planar_robot();
        let knobs = Knobs::default();
        let n = robot.dof();
        let free = state_weights(&robot, &knobs).unwrap();
        let gains = estimate_gains(&robot).unwrap();
        assert!(gains.iter().all(|g| *g < ESTIMATE_GAIN_LIMIT), "{gains:?}");
        let worst = gains.iter().copied().fold(0.0, f64::max);
        let ea = robot
            .drives
            .cable_stiffness
            .unwrap_or_else(|| cable_stiffness(robot.tension_max));
        robot.drives.cable_stiffness = Some(ea * worst / (4.0 * ESTIMATE_GAIN_LIMIT));
        let soft = estimate_gains(&robot).unwrap();
        let limited = state_weights(&robot, &knobs).unwrap();
        let a = authorities(&robot).unwrap();
        let dt = robot.mpc.dt;
        let k_d = robot.mpc.tension_rate_weight;
        let mut binding = 0;
        for i in 0..n {
            // The authority's weights times (G_max / G_i)², or the weights
            // as they were (the rotation's floor included) if less.
            let share = (ESTIMATE_GAIN_LIMIT / soft[i]).powi(2);
            let pose = (knobs.pose * k_d / (a[i] * dt * dt).powi(2) * share).min(free[i]);
            let velocity = (knobs.velocity * k_d / (a[i] * dt).powi(2) * share).min(free[n + i]);
            binding += usize::from(pose < free[i]);
            assert!(
                (limited[i] / pose - 1.0).abs() < 1e-9,
                "pose {i}: {limited:?}"
            );
            assert!(
                (limited[n + i] / velocity - 1.0).abs() < 1e-9,
                "velocity {i}"
            );
        }
        assert!(binding >= 1);
        assert!(
            (soft.iter().copied().fold(0.0, f64::max) / (4.0 * ESTIMATE_GAIN_LIMIT) - 1.0).abs()
                < 1e-9
        );
    }
}
