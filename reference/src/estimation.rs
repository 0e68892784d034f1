//! What the controller estimates beyond the paper: the cables' relaxation,
//! their stretch rate and an unmodelled acceleration. The relaxation is off
//! unless the description declares it (`drives.relaxation_fraction`); the
//! stretch rate needs a stiffness and a damping (`drives.cable_damping`,
//! derived when left out) and the disturbance a gain (`mpc.disturbance_gain`,
//! derived as 1 − exp(−Δt/0.1 s) when left out; 0 turns it off).
//!
//! **Relaxation (a standard linear solid).** A synthetic cable is stiffer
//! against a fast change than against a slow one (its creep and
//! hysteresis). With one Maxwell branch beside the spring EA, τ = EA ε + σ
//! and σ̇ = f EA ε̇ − σ/T; the load pin measures τ, so eliminating ε̇ gives
//! (1 + f) σ̇ = f τ̇ − σ/T, discretised by backward Euler over one period:
//!
//! ```text
//! σ_k = ((1 + f) σ_k−1 + f (τ_k − τ_k−1)) / (1 + f + Δt/T)     (σ = 0 at the first step)
//! ε_k = (τ_k − σ_k) / EA
//! ```
//!
//! and the length model stretches each cable by ε_k instead of τ_k/EA
//! (l = L (1 + (τ − σ)/EA), l̇ likewise). Why: the pose estimate adds the
//! stretch the measured tensions imply, and a tension that changes within
//! the loop's periods (the tension loop's own corrections, a payload taken
//! up) stretches a real cable only 1/(1 + f) as much as a static model says.
//! Taken at τ/EA, the estimate moves the pose by more than the platform
//! moved and feeds the tension back into the MPC with the wrong sign: on
//! HRPCable's realistic plant the pick-and-place estimate went from 1.5 mm
//! to 12-13 mm whenever the cables were 25 % stiffer than described
//! (FIDELITY.md). A slow change (a payload held) still stretches the cable
//! by τ/EA once σ has relaxed. The stretch rate below stays formed from the
//! measured τ (its filter's stiffness EA, not (1 + f) EA): formed from
//! τ − σ, which is what the pose's stretch integrates to, it measured worse
//! on HRPCable (payload on the exact plant 6.16 → 6.63 mm, pick-and-place on
//! the realistic one 0.175 → 0.222° and its set-points up to 392 N): the
//! larger stretch rate is damping the loop needs. σ is
//! frozen through a hold (a fault state, short: the tension loop holds the
//! set-point meanwhile) and the next step goes on from the tensions it last
//! saw, taking the hold's change as one fast change; a σ that would not be
//! finite (finite tensions whose difference overflows) restarts at zero.
//!
//! **Stretch rate (Kelvin-Voigt cables).** A cable of unstretched length L,
//! stiffness EA and damping c carries τ = τ_e + c s, with the elastic part
//! τ_e = EA (l − L)/L and s = l̇ − L̇(1 + τ_e/EA) its stretch rate. The
//! load pin measures τ, so τ_e follows τ through a first-order lag of time
//! constant T_c = L c / EA (from τ̇_e = (EA/L) s = (τ − τ_e)/T_c), discretised
//! by backward Euler over one period Δt:
//!
//! ```text
//! x   = Δt EA / (L c)
//! τ_e ← (τ_e + x τ) / (1 + x)                 (τ_e = τ at the first step)
//! l̇   = (r/G) q̇ (1 + τ/EA) + (τ − τ_e) / c    (what l̇ = −Wᵀẋ is solved with)
//! ```
//!
//! Why: the motor encoders see the winch, not the platform. Whenever the
//! tensions change the platform moves relative to the winches by the
//! cables' stretch, and a twist from the motor velocities alone misses that
//! motion exactly where the MPC needs it (a payload picked up, a fast change
//! of τ_d). In simulation (HRPCable, EA 1e5 N, c 200 N s/m) this halves the
//! payload experiment's error and removes a 3 Hz oscillation of the heavier
//! platform.
//!
//! **Disturbance acceleration (offset-free MPC).** The model of eq. (1)
//! predicts the acceleration a = M⁻¹(W τ + g − C ẋ) under the measured
//! tensions. What it misses (a payload, a mass or centre-of-mass error) is
//! the residual between the measured change of the twist and the model's
//! acceleration over the period (trapezoidal), filtered with gain L:
//!
//! ```text
//! r_k = (ẋ_k − ẋ_k−1)/Δt − ½ (a_k−1 + a_k)
//! d_k = clamp(d_k−1 + L (r_k − d_k−1),  ±τ_max Σ_i |(M⁻¹W)_ri|)
//! ```
//!
//! d enters eq. (3) as M⁻¹(g − C ẋ) + d, i.e. in v only: the QP's Hessian
//! and constraints do not change, so τ_d stays inside the limits whatever d
//! is. The clamp keeps d within what the cables could produce. After a
//! fault step the residual is not formed (its last twist would be stale) and
//! the stretch filter restarts from the measured tensions.

use crate::length_model::LengthModel;
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// What the drives and load pins say about the cables, before the pose:
/// their lengths and length rates, and the filters' next states (returned,
/// not kept: the caller keeps them when it wants, the MPC once its step
/// succeeds, the baseline τ_e at once and σ once its pose is found).
#[derive(Clone, Debug, PartialEq)]
pub struct CableEstimate {
    /// l = L · stretch(τ − σ) (`DriveParams::stretch`: 1 + max(τ − σ, 0)/EA, 1 without EA), m.
    pub lengths: DVector<f64>,
    /// l̇, with the stretch rate when both EA and c are known, m/s.
    pub rates: DVector<f64>,
    /// σ_k (None: no relaxation declared).
    pub relaxation: Option<DVector<f64>>,
    /// τ_e of the stretch-rate filter (None unless both EA and c are known).
    pub elastic: Option<DVector<f64>>,
}

/// The cables' lengths and rates from the motor angles and velocities and
/// the measured tensions, with σ_k−1 and τ_k−1 (`relaxation`) and τ_e
/// (`elastic`) of the last step kept: the length model stretched by τ − σ
/// ([`relaxation_update`]), the stretch rate from τ itself ([`stretch_rates`]).
/// One function for the MPC and the baseline, so that both see the same cables.
pub fn cable_estimate(
    robot: &Robot,
    length_model: &LengthModel,
    relaxation: Option<&(DVector<f64>, DVector<f64>)>,
    elastic: Option<&DVector<f64>>,
    motor_positions: &DVector<f64>,
    motor_velocities: &DVector<f64>,
    tensions: &DVector<f64>,
) -> CableEstimate {
    let relaxation = relaxation_update(robot, relaxation, tensions);
    let stretching = match &relaxation {
        Some(sigma) => tensions - sigma,
        None => tensions.clone(),
    };
    let unstretched = length_model.unstretched(robot, motor_positions);
    let (lengths, mut rates) =
        LengthModel::lengths_and_rates(robot, &unstretched, motor_velocities, &stretching);
    let elastic =
        stretch_rates(robot, elastic, tensions, &unstretched).map(|(stretch, elastic)| {
            rates += stretch;
            elastic
        });
    CableEstimate {
        lengths,
        rates,
        relaxation,
        elastic,
    }
}

/// The relaxation's σ_k from σ_k−1 and τ_k−1 (`last`; None: the first
/// step, σ = 0) and the measured `tensions`; None when the description
/// declares no relaxation.
pub fn relaxation_update(
    robot: &Robot,
    last: Option<&(DVector<f64>, DVector<f64>)>,
    tensions: &DVector<f64>,
) -> Option<DVector<f64>> {
    let relaxation = robot.drives.cable_relaxation?;
    let f = relaxation.fraction;
    let denominator = 1.0 + f + robot.mpc.dt / relaxation.time_constant;
    let sigma = match last {
        Some((sigma, last_tensions)) => DVector::from_fn(tensions.len(), |i, _| {
            ((1.0 + f) * sigma[i] + f * (tensions[i] - last_tensions[i])) / denominator
        }),
        None => DVector::zeros(tensions.len()),
    };
    // Finite tensions whose difference overflows: restart rather than keep a NaN.
    Some(if sigma.iter().all(|s| s.is_finite()) {
        sigma
    } else {
        DVector::zeros(tensions.len())
    })
}

/// The stretch rates (τ − τ_e)/c and the updated τ_e, for cables of
/// `unstretched` length L under the measured `tensions`; `None` without a
/// stiffness and a damping.
pub fn stretch_rates(
    robot: &Robot,
    elastic: Option<&DVector<f64>>,
    tensions: &DVector<f64>,
    unstretched: &DVector<f64>,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let (ea, c) = (robot.drives.cable_stiffness?, robot.drives.cable_damping?);
    let dt = robot.mpc.dt;
    let updated = DVector::from_fn(tensions.len(), |i, _| match elastic {
        Some(e) => {
            // A non-positive length (nonsense input) restarts the filter.
            let x = dt * ea / (unstretched[i] * c);
            if x.is_finite() && x > 0.0 {
                (e[i] + x * tensions[i]) / (1.0 + x)
            } else {
                tensions[i]
            }
        }
        None => tensions[i],
    });
    let rates = DVector::from_fn(tensions.len(), |i, _| (tensions[i] - updated[i]) / c);
    Some((rates, updated))
}

/// d_k from d_k−1, the last step's twist and acceleration (None: no
/// residual this step), this step's twist and measured acceleration.
pub fn disturbance_update(
    robot: &Robot,
    disturbance: &DVector<f64>,
    last: Option<&(DVector<f64>, DVector<f64>)>,
    twist: &DVector<f64>,
    accel: &DVector<f64>,
    per_tension: &DMatrix<f64>,
) -> DVector<f64> {
    let gain = robot.mpc.disturbance_gain;
    let Some((last_twist, last_accel)) = last.filter(|_| gain > 0.0) else {
        return disturbance.clone();
    };
    let dt = robot.mpc.dt;
    DVector::from_fn(disturbance.len(), |r, _| {
        let residual = (twist[r] - last_twist[r]) / dt - 0.5 * (last_accel[r] + accel[r]);
        let bound = robot.tension_max * per_tension.row(r).iter().map(|v| v.abs()).sum::<f64>();
        // max/min rather than clamp: NaN goes to the bound, never panics.
        (disturbance[r] + gain * (residual - disturbance[r]))
            .max(-bound)
            .min(bound)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::model_accelerations;
    use crate::examples::planar_robot;

    /// A cable stretching at a constant rate s: τ = τ_e + c s with
    /// τ̇_e = (EA/L) s. Backward Euler's lag of a ramp is exactly T_c times
    /// its slope, so the estimate converges to s itself.
    #[test]
    fn stretch_rate_of_a_kelvin_voigt_cable() {
        let mut robot = planar_robot();
        robot.drives.cable_stiffness = Some(1e5);
        robot.drives.cable_damping = Some(200.0);
        let m = robot.cable_count();
        let (l, s) = (2.5, 0.03);
        let mut elastic = None;
        let mut rates = DVector::zeros(m);
        for k in 0..200 {
            let tau_e = 150.0 + 1e5 / l * s * k as f64 * robot.mpc.dt;
            let tensions = DVector::from_element(m, tau_e + 200.0 * s);
            let unstretched = DVector::from_element(m, l);
            let (r, e) = stretch_rates(&robot, elastic.as_ref(), &tensions, &unstretched).unwrap();
            rates = r;
            elastic = Some(e);
        }
        assert!((rates[0] - s).abs() < 1e-9 * s.max(1.0), "{rates}");
        robot.drives.cable_damping = None;
        assert!(stretch_rates(&robot, None, &rates, &rates).is_none());
    }

    /// A step of tension: the stretch takes 1/(1 + f) of it at once and the
    /// rest with the retardation time T (1 + f), as the standard linear
    /// solid under a constant stress does; nothing declared, nothing done.
    #[test]
    fn relaxation_of_a_standard_linear_solid() {
        use crate::robot::CableRelaxation;
        let mut robot = planar_robot();
        assert!(relaxation_update(&robot, None, &DVector::zeros(4)).is_none());
        let (f, t) = (0.25, 1.6);
        robot.drives.cable_relaxation = Some(CableRelaxation {
            fraction: f,
            time_constant: t,
        });
        let dt = robot.mpc.dt;
        let before = DVector::from_element(4, 150.0);
        let after = DVector::from_element(4, 250.0);
        let mut state = (relaxation_update(&robot, None, &before).unwrap(), before);
        assert_eq!(state.0, DVector::zeros(4));
        let mut elastic = Vec::new();
        for _ in 0..2000 {
            let sigma = relaxation_update(&robot, Some(&state), &after).unwrap();
            elastic.push(after[0] - sigma[0]);
            state = (sigma, after.clone());
        }
        // The first step: the fast stiffness, (1 + f) EA, less one period's relaxation.
        let first = 150.0 + 100.0 / (1.0 + f);
        assert!(
            (elastic[0] - first).abs() < 100.0 * dt / t,
            "{}",
            elastic[0]
        );
        // After one retardation time, e⁻¹ of the slow part is left (backward Euler: within 1 %).
        let k = ((t * (1.0 + f)) / dt).round() as usize;
        let left = (250.0 - elastic[k - 1]) / (250.0 - first);
        assert!((left - (-1.0f64).exp()).abs() < 0.01, "{left}");
        // And in the end the static stiffness: all of the step.
        assert!((elastic[1999] - 250.0).abs() < 1e-3, "{}", elastic[1999]);
        // Finite tensions whose difference overflows: σ restarts at zero, never NaN.
        let huge = DVector::from_element(4, f64::MAX);
        let state = (DVector::zeros(4), -&huge);
        assert_eq!(
            relaxation_update(&robot, Some(&state), &huge),
            Some(DVector::zeros(4))
        );
    }

    /// A constant unmodelled acceleration: the residual is that acceleration
    /// every step and the estimate approaches it as (1 − L)^k.
    #[test]
    fn disturbance_converges_and_stays_bounded() {
        let mut robot = planar_robot();
        robot.mpc.disturbance_gain = 0.05;
        let pose = robot.home.clone();
        let n = robot.dof();
        let (per_tension, _) = model_accelerations(&robot, &pose, &DVector::zeros(n)).unwrap();
        let offset = DVector::from_vec(vec![0.0, -3.0, 0.2]);
        // The model's own acceleration (zero here) is exact; only `offset` is missed.
        let accel = DVector::zeros(n);
        let mut d = DVector::zeros(n);
        let mut twist = DVector::zeros(n);
        let mut last: Option<(DVector<f64>, DVector<f64>)> = None;
        for _ in 0..400 {
            d = disturbance_update(&robot, &d, last.as_ref(), &twist, &accel, &per_tension);
            last = Some((twist.clone(), accel.clone()));
            twist += (&accel + &offset) * robot.mpc.dt;
        }
        assert!((&d - &offset).amax() < 1e-6, "{d} vs {offset}");
        // A wild twist: the estimate stays within what the cables can produce.
        let wild = DVector::from_element(n, f64::NAN);
        let d2 = disturbance_update(&robot, &d, last.as_ref(), &wild, &accel, &per_tension);
        assert!(d2.iter().all(|v| v.is_finite()), "{d2}");
        let huge = DVector::from_element(n, 1e12);
        let d3 = disturbance_update(&robot, &d, last.as_ref(), &huge, &accel, &per_tension);
        for r in 0..n {
            let bound = robot.tension_max * per_tension.row(r).iter().map(|v| v.abs()).sum::<f64>();
            assert!(d3[r].abs() <= bound, "{d3}");
        }
        // Off: unchanged.
        robot.mpc.disturbance_gain = 0.0;
        assert_eq!(
            disturbance_update(&robot, &d, last.as_ref(), &huge, &accel, &per_tension),
            d
        );
    }
}
