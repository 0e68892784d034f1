//! What the controller estimates beyond the paper: the cables' stretch rate
//! and an unmodelled acceleration. Both are off unless the description asks
//! for them (`drives.cable_damping`, `mpc.disturbance_gain`).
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

use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// The stretch rates (τ − τ_e)/c and the updated τ_e, for the cable
/// `lengths` of [`crate::length_model::LengthModel::lengths_and_rates`]
/// (their unstretched part is L = l / (1 + τ/EA)); `None` without a stiffness
/// and a damping.
pub fn stretch_rates(
    robot: &Robot,
    elastic: Option<&DVector<f64>>,
    tensions: &DVector<f64>,
    lengths: &DVector<f64>,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let (ea, c) = (robot.drives.cable_stiffness?, robot.drives.cable_damping?);
    let dt = robot.mpc.dt;
    let unstretched = DVector::from_fn(lengths.len(), |i, _| {
        lengths[i] / robot.drives.stretch(tensions[i])
    });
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
            let lengths = tensions.map(|t| l * robot.drives.stretch(t));
            let (r, e) = stretch_rates(&robot, elastic.as_ref(), &tensions, &lengths).unwrap();
            rates = r;
            elastic = Some(e);
        }
        assert!((rates[0] - s).abs() < 1e-9 * s.max(1.0), "{rates}");
        robot.drives.cable_damping = None;
        assert!(stretch_rates(&robot, None, &rates, &rates).is_none());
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
