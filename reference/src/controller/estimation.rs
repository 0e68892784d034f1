//! Steps 1-3 of [`super::Controller::step`]: the state the QP is formed at
//! (lengths, pose, twist, the model's accelerations and the disturbance
//! estimate) and, with a declared drive timing, that state carried over
//! the delay.

use super::*;
use nalgebra::DMatrix;

/// [`Controller::estimate`]'s result: the state the QP is formed at.
pub(super) struct Estimate {
    pub(super) lengths: DVector<f64>,
    pub(super) fk: ForwardKinematicsSolution,
    pub(super) twist: DVector<f64>,
    pub(super) elastic: Option<DVector<f64>>,
    /// y = [pose; twist].
    pub(super) state: DVector<f64>,
    /// M⁻¹W and M⁻¹(g − C ẋ).
    pub(super) per_tension: DMatrix<f64>,
    pub(super) free_accel: DVector<f64>,
    /// The model's acceleration under the measured tensions.
    pub(super) accel: DVector<f64>,
    pub(super) disturbance: DVector<f64>,
    /// The relaxation's σ this step (None: none declared).
    pub(super) relaxation: Option<DVector<f64>>,
}

impl Controller {
    /// The delay (crate::delay_compensation): the state the QP's first
    /// set-point will act on, predicted with the set-points already given
    /// (the measured tensions before the first), and the reference as far
    /// ahead (its last sample repeated). Unchanged without a declared delay.
    pub(super) fn over_the_delay<'r>(
        &self,
        model: &DiscreteModel,
        mut state: DVector<f64>,
        reference: &'r DVector<f64>,
        measured: &DVector<f64>,
    ) -> (DVector<f64>, std::borrow::Cow<'r, DVector<f64>>) {
        let robot = &self.robot;
        let ahead = prediction_periods(robot.mpc.dt, &robot.drives.timing);
        let mut reference_ahead = std::borrow::Cow::Borrowed(reference);
        if ahead > 0 {
            let acting = self.last_setpoints.as_ref().unwrap_or(measured);
            for _ in 0..ahead {
                state = model.step(&state, acting);
            }
            let (block, hp) = (2 * robot.dof(), robot.mpc.prediction_horizon);
            let shifted = reference_ahead.to_mut();
            for k in 0..hp {
                let from = (k + ahead).min(hp - 1);
                shifted
                    .rows_mut(k * block, block)
                    .copy_from(&reference.rows(from * block, block));
            }
        }
        (state, reference_ahead)
    }

    /// What the sensors say, as the model needs it: the cable lengths (with
    /// stretch), the pose by forward kinematics, the twist (with the
    /// stretch rate), the dynamics' two parts at that state, and the
    /// disturbance estimate updated.
    pub(super) fn estimate(
        &self,
        measurements: &Measurements,
    ) -> Result<Estimate, (StepStatus, usize)> {
        let robot = &self.robot;
        let n = robot.dof();
        // The stretch from τ − σ, the stretch rate from the measured τ (see
        // crate::estimation for why).
        let CableEstimate {
            lengths,
            rates: length_rates,
            relaxation,
            elastic,
        } = cable_estimate(
            robot,
            &self.length_model,
            self.relaxation.as_ref(),
            self.elastic_tensions.as_ref(),
            &measurements.motor_positions,
            &measurements.motor_velocities,
            &measurements.tensions,
        );
        let fk = match forward_kinematics(robot, &lengths, &self.last_pose) {
            Ok(fk) => fk,
            Err(_) => return Err((StepStatus::ForwardKinematicsFailed, 0)),
        };
        let Some(twist) = twist_from_length_rates(robot, &fk.pose, &length_rates) else {
            return Err((StepStatus::ForwardKinematicsFailed, fk.iterations));
        };
        let mut state = DVector::zeros(2 * n);
        state.rows_mut(0, n).copy_from(&fk.pose);
        state.rows_mut(n, n).copy_from(&twist);
        let Some((per_tension, free_accel)) = model_accelerations(robot, &fk.pose, &twist) else {
            return Err((StepStatus::ModelSingular, fk.iterations));
        };
        let accel = &per_tension * &measurements.tensions + &free_accel;
        let disturbance = disturbance_update(
            robot,
            &self.disturbance,
            self.last_motion.as_ref(),
            &twist,
            &accel,
            &per_tension,
        );
        Ok(Estimate {
            relaxation,
            lengths,
            fk,
            twist,
            elastic,
            state,
            per_tension,
            free_accel,
            accel,
            disturbance,
        })
    }
}
