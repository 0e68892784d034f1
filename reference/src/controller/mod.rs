//! The whole control period: measurements in, tension set-points and motor
//! velocity commands out (the block diagram of the paper's Fig. 2).
//!
//! One [`Controller::step`]:
//!
//! 1. cable lengths and length rates from motor angles, motor velocities and
//!    load pins, `l = (L(0) + (r/G) q)(1 + (τ − σ)/EA)` ([`crate::length_model`];
//!    σ = 0 unless the cables' relaxation is declared), plus the cables'
//!    stretch rate when a damping is given ([`crate::estimation`]);
//! 2. forward kinematics (warm-started from the last pose) and the twist
//!    from l̇ = −Wᵀ ẋ;
//! 3. the disturbance estimate d when enabled ([`crate::estimation`]), the
//!    discrete model (eq. 3, d in v), the condensed prediction (eq. 4) and the QP
//!    (eq. 11) with z = the previous set-point (or the measured tensions);
//! 4. the active-set solve, warm-started from the last active set;
//! 5. τ_d = the first m entries of U*, ẋ_MPC from y(t+Δt) = A y + B τ_d + v;
//! 6. the tension loop (section III-B) gives the motor velocity commands.
//!
//! **Faults and the safe reaction.** A non-finite measurement or reference,
//! a forward-kinematics failure, a singular model or a failed factorisation
//! makes the step *hold*: τ_d stays at the last set-point (at start-up: the
//! tension distribution at home), the feed-forward is zero, and the tension
//! loop keeps the cables at τ_d (or, when the measured tensions themselves
//! are not finite, the motors are commanded to stop). The status names the
//! fault. When the QP's iteration cap is reached the feasible iterate is
//! used (it is inside the limits) and the status says so. Every output is
//! finite and every τ_d lies in [τ_min, τ_max], or in the narrower limits
//! set at run time ([`Controller::set_tension_limits`]).

use crate::delay_compensation::prediction_periods;
use crate::discrete::{discrete_model_from, DiscreteModel};
use crate::dynamics::model_accelerations;
use crate::estimation::{cable_estimate, disturbance_update, CableEstimate};
use crate::forward_kinematics::{
    forward_kinematics, twist_from_length_rates, ForwardKinematicsSolution,
};
use crate::kinematics::wrench_matrix;
use crate::length_model::LengthModel;
use crate::prediction::{condensed_prediction, mpc_qp};
use crate::qp::active_set::solve;
use crate::qp::{Bound, BoxQp, QpSolution, QpStatus};
use crate::robot::{PreviousTension, Robot};
use crate::tension_limits::{check_tension_limits, TensionLimitsError};
use crate::tension_loop::TensionLoop;
use nalgebra::DVector;

mod estimation;
mod optimisation;

/// What the drives and load pins report.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurements {
    /// Motor angles q, rad (zero at the home calibration).
    pub motor_positions: DVector<f64>,
    /// Motor velocities q̇, rad/s.
    pub motor_velocities: DVector<f64>,
    /// Measured cable tensions τ, N.
    pub tensions: DVector<f64>,
}

// One definition for the reference, the simulator and the generated modules.
pub use cdpr_types::StepStatus;

/// Solver diagnostics of one step.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics {
    /// Overall status.
    pub status: StepStatus,
    /// The QP's status (`None` when no QP was solved).
    pub qp_status: Option<QpStatus>,
    /// Active-set iterations.
    pub qp_iterations: usize,
    /// Active set of U* (m·h_c entries).
    pub active_set: Vec<Bound>,
    /// Gauss-Newton iterations of forward kinematics.
    pub fk_iterations: usize,
}

/// What one step returns.
#[derive(Clone, Debug, PartialEq)]
pub struct StepOutput {
    /// τ_d, N, each in [τ_min, τ_max].
    pub tension_setpoints: DVector<f64>,
    /// q̇_d, rad/s.
    pub motor_velocity_commands: DVector<f64>,
    /// ẋ_MPC, the twist the MPC predicts for t + Δt.
    pub mpc_twist: DVector<f64>,
    /// The pose from forward kinematics (the last good one on a fault).
    pub pose: DVector<f64>,
    /// The twist estimated from the motor velocities (zero on a fault).
    pub twist: DVector<f64>,
    /// Solver diagnostics.
    pub diagnostics: Diagnostics,
}

/// The reference controller.
#[derive(Clone, Debug)]
pub struct Controller {
    robot: Robot,
    length_model: LengthModel,
    last_pose: DVector<f64>,
    last_setpoints: Option<DVector<f64>>,
    active_set: Vec<Bound>,
    tension_loop: TensionLoop,
    /// τ_e of the stretch-rate filter (None: restart from the measured tensions).
    elastic_tensions: Option<DVector<f64>>,
    /// d, the estimated unmodelled acceleration (n).
    disturbance: DVector<f64>,
    /// The relaxation's σ and the tensions it was updated with, of the last
    /// step that applied the MPC (None: none declared, or no step yet).
    relaxation: Option<(DVector<f64>, DVector<f64>)>,
    /// ẋ and a = M⁻¹(W τ + g − C ẋ) under the measured tensions, of the last
    /// step that applied the MPC (None after a fault).
    last_motion: Option<(DVector<f64>, DVector<f64>)>,
    /// The last QP and its warm start, when recording (for benchmarks).
    recorded_qp: Option<(crate::qp::BoxQp, Vec<Bound>)>,
    record_qp: bool,
    /// Apply the MPC's law without its bounds (see [`Controller::unconstrained_law`]).
    unconstrained: bool,
    /// [τ_min', τ_max'] in force: the description's unless lowered at run time.
    tension_limits: (f64, f64),
}

impl Controller {
    /// A controller at rest at home.
    pub fn new(robot: Robot) -> Self {
        Controller {
            length_model: LengthModel::new(&robot),
            last_pose: robot.home.clone(),
            active_set: vec![Bound::Free; robot.qp_size()],
            tension_loop: TensionLoop::for_robot(&robot),
            last_setpoints: None,
            elastic_tensions: None,
            disturbance: DVector::zeros(robot.dof()),
            relaxation: None,
            last_motion: None,
            recorded_qp: None,
            record_qp: false,
            unconstrained: false,
            tension_limits: (robot.tension_min, robot.tension_max),
            robot,
        }
    }

    /// The robot this controller was built for.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Set the warm start of the QP (for tests and replays).
    pub fn set_active_set(&mut self, active_set: Vec<Bound>) {
        if active_set.len() == self.active_set.len() {
            self.active_set = active_set;
        }
    }

    /// Set the previous set-point z (for tests and replays).
    pub fn set_previous_setpoints(&mut self, setpoints: DVector<f64>) {
        self.last_setpoints = Some(setpoints);
    }

    /// Set the forward-kinematics warm start.
    pub fn set_last_pose(&mut self, pose: DVector<f64>) {
        self.last_pose = pose;
    }

    /// The drives did not act on the last commands (they were stopped, or
    /// the controller was not stepped): the tension loop forgets its
    /// corrections in flight ([`crate::delay_compensation`]).
    pub fn forget_commands_in_flight(&mut self) {
        self.tension_loop.forget();
    }

    /// The tension limits in force, (τ_min', τ_max') in N.
    pub fn tension_limits(&self) -> (f64, f64) {
        self.tension_limits
    }

    /// Bound the QP's tensions by [`lower`, `upper`] from the next step on,
    /// inside the description's limits and only if they hold the platform at
    /// the last pose ([`crate::tension_limits`]; a range containing the limits
    /// in force is never refused for that); otherwise the limits in force stay
    /// and the error says why.
    pub fn set_tension_limits(&mut self, lower: f64, upper: f64) -> Result<(), TensionLimitsError> {
        check_tension_limits(
            &self.robot,
            &self.last_pose,
            self.tension_limits,
            lower,
            upper,
        )?;
        self.tension_limits = (lower, upper);
        Ok(())
    }

    /// Motor angles at which the cables have the lengths of `pose` under the
    /// holding tensions of home (inverse of step 1).
    pub fn motor_positions_at(&self, pose: &DVector<f64>) -> DVector<f64> {
        self.length_model.motor_positions_at(&self.robot, pose)
    }

    /// One control period. `reference` is Y_d: the desired [pose; twist] at
    /// t+Δt … t+h_pΔt (2n·h_p values).
    pub fn step(&mut self, measurements: &Measurements, reference: &DVector<f64>) -> StepOutput {
        match self.optimise(measurements, reference) {
            Ok(output) => output,
            Err((status, fk_iterations)) => self.hold(measurements, status, fk_iterations),
        }
    }

    /// The controller's dynamic state as one vector, for linearising the
    /// closed loop: the tension loop's integral and its corrections in
    /// flight (with a declared drive timing), the previous set-points
    /// (z of eq. 9), the stretch filter's τ_e, the disturbance estimate d,
    /// the last twist and acceleration the residual of d is formed from,
    /// and the relaxation's σ and last tensions (the parts not yet set are
    /// left out).
    pub fn state_vector(&self) -> DVector<f64> {
        let mut v: Vec<f64> = self.tension_loop.integral.iter().copied().collect();
        v.extend(
            self.tension_loop
                .history
                .iter()
                .flat_map(|c| c.iter().copied()),
        );
        let parts = [self.last_setpoints.as_ref(), self.elastic_tensions.as_ref()];
        v.extend(parts.into_iter().flatten().flat_map(|p| p.iter().copied()));
        v.extend(self.disturbance.iter());
        if let Some((twist, accel)) = &self.last_motion {
            v.extend(twist.iter().chain(accel.iter()));
        }
        if let Some((sigma, tensions)) = &self.relaxation {
            v.extend(sigma.iter().chain(tensions.iter()));
        }
        DVector::from_vec(v)
    }

    /// Set the state [`Controller::state_vector`] returned, in the same
    /// layout (a vector of another length is ignored).
    pub fn set_state_vector(&mut self, v: &DVector<f64>) {
        if v.len() != self.state_vector().len() {
            return;
        }
        let mut at = 0;
        let mut take = |dst: &mut DVector<f64>| {
            let len = dst.len();
            dst.copy_from(&v.rows(at, len));
            at += len;
        };
        take(&mut self.tension_loop.integral);
        for c in self.tension_loop.history.iter_mut() {
            take(c);
        }
        if let Some(p) = self.last_setpoints.as_mut() {
            take(p);
        }
        if let Some(p) = self.elastic_tensions.as_mut() {
            take(p);
        }
        take(&mut self.disturbance);
        if let Some((twist, accel)) = self.last_motion.as_mut() {
            take(twist);
            take(accel);
        }
        if let Some((sigma, tensions)) = self.relaxation.as_mut() {
            take(sigma);
            take(tensions);
        }
    }

    /// Drop the QP's bounds: the step then applies the MPC's unconstrained
    /// law, affine in the measurements, which is what linearising the
    /// closed loop needs. For analysis only: the set-points may then leave
    /// [τ_min, τ_max], which a controller on a robot never does.
    pub fn unconstrained_law(&mut self, on: bool) {
        self.unconstrained = on;
        if on {
            self.active_set.fill(Bound::Free);
        }
    }

    /// Keep a copy of every QP solved (see [`Controller::take_recorded_qp`]).
    pub fn record_qps(&mut self, on: bool) {
        self.record_qp = on;
    }

    /// The QP of the last step and the active set it was warm-started from,
    /// when recording and a QP was solved.
    pub fn take_recorded_qp(&mut self) -> Option<(crate::qp::BoxQp, Vec<Bound>)> {
        self.recorded_qp.take()
    }

    /// d, the estimated unmodelled acceleration ([`crate::estimation`]).
    pub fn disturbance(&self) -> &DVector<f64> {
        &self.disturbance
    }

    /// The safe reaction to a fault (see the module docs).
    fn hold(
        &mut self,
        measurements: &Measurements,
        status: StepStatus,
        fk_iterations: usize,
    ) -> StepOutput {
        let robot = &self.robot;
        let (n, m) = (robot.dof(), robot.cable_count());
        // Limits lowered since the last set-point apply to the hold as well.
        let (tension_min, tension_max) = self.tension_limits;
        let setpoints = self
            .last_setpoints
            .clone()
            .unwrap_or_else(|| self.length_model.hold_tensions.clone())
            .map(|t| t.clamp(tension_min, tension_max));
        let tensions_usable =
            measurements.tensions.len() == m && measurements.tensions.iter().all(|t| t.is_finite());
        let commands = if tensions_usable {
            let w = wrench_matrix(robot, &self.last_pose);
            self.tension_loop.update(
                robot,
                &setpoints,
                &measurements.tensions,
                &w,
                &DVector::zeros(n),
                robot.mpc.dt,
                None,
            )
        } else {
            self.tension_loop.idle();
            DVector::zeros(m)
        };
        self.last_setpoints = Some(setpoints.clone());
        self.elastic_tensions = None;
        self.last_motion = None;
        StepOutput {
            tension_setpoints: setpoints,
            motor_velocity_commands: commands,
            mpc_twist: DVector::zeros(n),
            pose: self.last_pose.clone(),
            twist: DVector::zeros(n),
            diagnostics: Diagnostics {
                status,
                qp_status: None,
                qp_iterations: 0,
                active_set: self.active_set.clone(),
                fk_iterations,
            },
        }
    }
}
