//! Reference trajectories: quintic polynomials between waypoints, with zero
//! velocity and acceleration at both ends of every segment,
//!
//! ```text
//! x(t) = x₀ + (x₁ − x₀) s(τ),   s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,   τ = t / T
//! ẋ(t) = (x₁ − x₀) s'(τ) / T,   s'(τ) = 30τ² − 60τ³ + 30τ⁴
//! ```
//!
//! and the desired state Y_d over the MPC's horizon; [`parse_trajectory`]
//! reads one from a trajectory file (`cdpr simulate --trajectory`). The
//! simulator runs these very types (`cdpr_simulator::trajectory` is this
//! module); a firmware's build does not compile them (the `trajectory`
//! feature, off by default).

mod file;

pub use file::{
    parse_trajectory, TrajectoryLimits, MAX_COORDINATE, MAX_PAYLOAD, MAX_SEGMENTS, MAX_TIME,
};
use nalgebra::DVector;

/// One motion: to `to` in `duration` s, then a hold of `dwell` s.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Target pose.
    pub to: DVector<f64>,
    /// Motion time, s (> 0).
    pub duration: f64,
    /// Hold at the target, s (>= 0).
    pub dwell: f64,
}

/// A payload event: `mass` kg added to the plant (negative removes) at `at` s.
#[derive(Clone, Debug, PartialEq)]
pub struct PayloadEvent {
    /// Time, s.
    pub at: f64,
    /// Mass added, kg.
    pub mass: f64,
    /// Over how long it comes on, s (0: at once).
    pub ramp: f64,
}

/// Waypoints joined by quintic segments.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Starting pose.
    pub start: DVector<f64>,
    /// The segments, in order.
    pub segments: Vec<Segment>,
    /// Plant-only mass changes.
    pub payload: Vec<PayloadEvent>,
}

impl Trajectory {
    /// Total time, s.
    pub fn duration(&self) -> f64 {
        self.segments.iter().map(|s| s.duration + s.dwell).sum()
    }

    /// Desired pose and twist (pose rates) at time t (held before 0 and after the end).
    pub fn sample(&self, t: f64) -> (DVector<f64>, DVector<f64>) {
        let n = self.start.len();
        let mut from = self.start.clone();
        let mut t0 = 0.0;
        for seg in &self.segments {
            if t < t0 + seg.duration {
                let tau = ((t - t0) / seg.duration).clamp(0.0, 1.0);
                let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
                let ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / seg.duration;
                let delta = &seg.to - &from;
                return (&from + &delta * s, delta * ds);
            }
            t0 += seg.duration + seg.dwell;
            if t < t0 {
                return (seg.to.clone(), DVector::zeros(n));
            }
            from = seg.to.clone();
        }
        (from, DVector::zeros(n))
    }

    /// Y_d at t+Δt … t+h_pΔt: [pose; pose rate] stacked (2n·h_p values).
    ///
    /// The state's velocity part is the twist (linear velocity, angular
    /// velocity); the angle rates of the trajectory are turned into ω by the
    /// caller's `angle_rates_to_twist` (identity for planar robots).
    pub fn horizon(
        &self,
        t: f64,
        dt: f64,
        steps: usize,
        angle_rates_to_twist: impl Fn(&DVector<f64>, &DVector<f64>) -> DVector<f64>,
    ) -> DVector<f64> {
        let n = self.start.len();
        let mut y = DVector::zeros(2 * n * steps);
        for k in 0..steps {
            let (pose, rate) = self.sample(t + (k + 1) as f64 * dt);
            let twist = angle_rates_to_twist(&pose, &rate);
            y.rows_mut(2 * n * k, n).copy_from(&pose);
            y.rows_mut(2 * n * k + n, n).copy_from(&twist);
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_segments_start_and_end_at_rest() {
        let traj = Trajectory {
            start: DVector::from_vec(vec![0.0, 0.0]),
            segments: vec![
                Segment {
                    to: DVector::from_vec(vec![1.0, -2.0]),
                    duration: 2.0,
                    dwell: 1.0,
                },
                Segment {
                    to: DVector::from_vec(vec![0.0, 0.0]),
                    duration: 1.0,
                    dwell: 0.0,
                },
            ],
            payload: vec![],
        };
        assert_eq!(traj.duration(), 4.0);
        let (p, v) = traj.sample(0.0);
        assert_eq!((p[0], v[0]), (0.0, 0.0));
        let (p, v) = traj.sample(1.0);
        assert!((p[0] - 0.5).abs() < 1e-12 && (v[0] - 1.875 / 2.0).abs() < 1e-12);
        let (p, v) = traj.sample(2.5);
        assert_eq!((p[1], v[1]), (-2.0, 0.0));
        // Velocity is the derivative of position.
        let h = 1e-6;
        for t in [0.3, 1.7, 3.2] {
            let fd = (traj.sample(t + h).0 - traj.sample(t - h).0) / (2.0 * h);
            assert!((fd - traj.sample(t).1).amax() < 1e-6);
        }
        assert_eq!(traj.sample(10.0).0, DVector::from_vec(vec![0.0, 0.0]));
    }
}
