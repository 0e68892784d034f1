//! The whole control period: measurements in, tension set-points and motor
//! velocity commands out (the block diagram of the paper's Fig. 2).
//!
//! One [`Controller::step`]:
//!
//! 1. cable lengths and length rates from motor angles, motor velocities and
//!    load pins, `l = (L(0) + (r/G) q)(1 + τ/EA)` ([`crate::length_model`]),
//!    plus the cables' stretch rate when a damping is given ([`crate::estimation`]);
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
use crate::estimation::{disturbance_update, stretch_rates};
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
use nalgebra::{DMatrix, DVector};

/// [`Controller::estimate`]'s result: the state the QP is formed at.
struct Estimate {
    lengths: DVector<f64>,
    fk: ForwardKinematicsSolution,
    twist: DVector<f64>,
    elastic: Option<DVector<f64>>,
    /// y = [pose; twist].
    state: DVector<f64>,
    /// M⁻¹W and M⁻¹(g − C ẋ).
    per_tension: DMatrix<f64>,
    free_accel: DVector<f64>,
    /// The model's acceleration under the measured tensions.
    accel: DVector<f64>,
    disturbance: DVector<f64>,
}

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

/// How a step went.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StepStatus {
    /// The exact MPC optimum was applied.
    Ok,
    /// The QP hit its iteration cap; its feasible iterate was applied.
    QpIterationLimit,
    /// The QP's factorisation failed: hold.
    QpNumericalFailure,
    /// Forward kinematics failed (not converged, singular or inconsistent lengths): hold.
    ForwardKinematicsFailed,
    /// A measurement or the reference was NaN or infinite: hold.
    NonFiniteInput,
    /// The model could not be built (singular mass matrix or angle-rate map): hold.
    ModelSingular,
    /// Finite inputs so large that the estimated or predicted twist overflowed: hold.
    InputOutOfRange,
}

impl StepStatus {
    /// True for the statuses that make the step hold instead of applying the MPC.
    pub fn is_fault(self) -> bool {
        !matches!(self, StepStatus::Ok | StepStatus::QpIterationLimit)
    }
}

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

    /// Steps 1-6; Err names the fault and the forward-kinematics iterations spent.
    fn optimise(
        &mut self,
        measurements: &Measurements,
        reference: &DVector<f64>,
    ) -> Result<StepOutput, (StepStatus, usize)> {
        let robot = &self.robot;
        let (n, m) = (robot.dof(), robot.cable_count());
        let (tension_min, tension_max) = self.tension_limits;
        let inputs_finite = [
            &measurements.motor_positions,
            &measurements.motor_velocities,
            &measurements.tensions,
            reference,
        ]
        .iter()
        .all(|v| v.iter().all(|x| x.is_finite()));
        let sizes_ok = measurements.motor_positions.len() == m
            && measurements.motor_velocities.len() == m
            && measurements.tensions.len() == m
            && reference.len() == 2 * n * robot.mpc.prediction_horizon;
        if !inputs_finite || !sizes_ok {
            return Err((StepStatus::NonFiniteInput, 0));
        }
        let Estimate {
            lengths,
            fk,
            twist,
            elastic,
            state,
            per_tension,
            free_accel,
            accel,
            disturbance,
        } = self.estimate(measurements)?;
        let Ok(model) =
            discrete_model_from(robot, &fk.pose, &per_tension, &(&free_accel + &disturbance))
        else {
            return Err((StepStatus::ModelSingular, fk.iterations));
        };
        let prediction = condensed_prediction(
            &model,
            robot.mpc.prediction_horizon,
            robot.mpc.control_horizon,
        );
        let previous = match (robot.mpc.previous_tension, &self.last_setpoints) {
            (PreviousTension::Commanded, Some(last)) => last.clone(),
            // Unconstrained (analysis): no clamp either, the law stays affine.
            _ if self.unconstrained => measurements.tensions.clone(),
            _ => measurements
                .tensions
                .map(|t| t.clamp(tension_min, tension_max)),
        };
        let (state, reference_ahead) =
            self.over_the_delay(&model, state, reference, &measurements.tensions);
        let qp = mpc_qp(robot, &prediction, &state, &reference_ahead, &previous);
        if self.record_qp {
            self.recorded_qp = Some((qp.clone(), self.active_set.clone()));
        }
        let (solution, status) = match self.solve_within_limits(qp) {
            Ok(solved) => solved,
            Err(status) => {
                self.last_pose = fk.pose;
                return Err((status, fk.iterations));
            }
        };
        let setpoints = DVector::from_fn(m, |i, _| {
            if self.unconstrained {
                solution.x[i]
            } else {
                solution.x[i].clamp(tension_min, tension_max)
            }
        });
        let next = model.step(&state, &setpoints);
        let mpc_twist = next.rows(n, n).into_owned();
        if !(twist.iter().chain(mpc_twist.iter()).all(|v| v.is_finite())) {
            self.last_pose = fk.pose;
            return Err((StepStatus::InputOutOfRange, fk.iterations));
        }
        let w = wrench_matrix(robot, &fk.pose);
        let commands = self.tension_loop.update(
            robot,
            &setpoints,
            &measurements.tensions,
            &w,
            &mpc_twist,
            robot.mpc.dt,
            robot
                .drives
                .cable_stiffness
                .map(|ea| lengths.map(|l| ea / l.max(1e-9)))
                .as_ref(),
        );

        self.active_set = solution.active_set.clone();
        self.last_setpoints = Some(setpoints.clone());
        self.last_pose = fk.pose.clone();
        self.elastic_tensions = elastic;
        self.disturbance = disturbance;
        self.last_motion = Some((twist.clone(), accel));
        Ok(StepOutput {
            tension_setpoints: setpoints,
            motor_velocity_commands: commands,
            mpc_twist,
            pose: fk.pose,
            twist,
            diagnostics: Diagnostics {
                status,
                qp_status: Some(solution.status),
                qp_iterations: solution.iterations,
                active_set: solution.active_set,
                fk_iterations: fk.iterations,
            },
        })
    }

    /// U* of eq. (11) inside the limits in force (none in the unconstrained
    /// analysis), warm-started from the last active set, and the step's
    /// status; a non-finite or failed solve is an error.
    fn solve_within_limits(&self, mut qp: BoxQp) -> Result<(QpSolution, StepStatus), StepStatus> {
        let (tension_min, tension_max) = self.tension_limits;
        if self.unconstrained {
            qp.lower.fill(f64::NEG_INFINITY);
            qp.upper.fill(f64::INFINITY);
        } else {
            qp.lower.fill(tension_min);
            qp.upper.fill(tension_max);
        }
        let solution = solve(
            &qp,
            Some(&self.active_set),
            self.robot.mpc.qp_max_iterations,
        );
        // Overflowing inputs can make H or d non-finite; never pass that on.
        let finite = solution.x.iter().all(|x| x.is_finite());
        let status = match solution.status {
            _ if !finite => return Err(StepStatus::QpNumericalFailure),
            QpStatus::Optimal => StepStatus::Ok,
            QpStatus::IterationLimit => StepStatus::QpIterationLimit,
            QpStatus::NumericalFailure { .. } | QpStatus::SolverFailure => {
                return Err(StepStatus::QpNumericalFailure)
            }
        };
        Ok((solution, status))
    }

    /// The delay (crate::delay_compensation): the state the QP's first
    /// set-point will act on, predicted with the set-points already given
    /// (the measured tensions before the first), and the reference as far
    /// ahead (its last sample repeated). Unchanged without a declared delay.
    fn over_the_delay<'r>(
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
    fn estimate(&self, measurements: &Measurements) -> Result<Estimate, (StepStatus, usize)> {
        let robot = &self.robot;
        let n = robot.dof();
        let (lengths, mut length_rates) = self.length_model.lengths_and_rates(
            robot,
            &measurements.motor_positions,
            &measurements.motor_velocities,
            &measurements.tensions,
        );
        let elastic = stretch_rates(
            robot,
            self.elastic_tensions.as_ref(),
            &measurements.tensions,
            &lengths,
        )
        .map(|(rates, elastic)| {
            length_rates += rates;
            elastic
        });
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

    /// The controller's dynamic state as one vector, for linearising the
    /// closed loop: the tension loop's integral and its corrections in
    /// flight (with a declared drive timing), the previous set-points
    /// (z of eq. 9), the stretch filter's τ_e, the disturbance estimate d,
    /// and the last twist and acceleration the residual of d is formed
    /// from (the parts not yet set are left out).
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
