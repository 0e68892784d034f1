//! Steps 4-6 of [`super::Controller::step`]: the QP of eq. (11) formed and
//! solved inside the limits in force, τ_d and ẋ_MPC from its solution, and
//! the tension loop's motor commands.

use super::estimation::Estimate;
use super::*;

impl Controller {
    /// Whether every input is finite and of the robot's size (m motor
    /// positions, velocities and tensions; 2n·h_p reference values).
    pub(super) fn inputs_usable(
        &self,
        measurements: &Measurements,
        reference: &DVector<f64>,
    ) -> bool {
        let robot = &self.robot;
        let (n, m) = (robot.dof(), robot.cable_count());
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
        inputs_finite && sizes_ok
    }

    /// z of eq. (9): the last set-points or the measured tensions (clamped
    /// into the limits in force), as the description says.
    pub(super) fn previous_tensions(&self, measurements: &Measurements) -> DVector<f64> {
        let (tension_min, tension_max) = self.tension_limits;
        match (self.robot.mpc.previous_tension, &self.last_setpoints) {
            (PreviousTension::Commanded, Some(last)) => last.clone(),
            // Unconstrained (analysis): no clamp either, the law stays affine.
            _ if self.unconstrained => measurements.tensions.clone(),
            _ => measurements
                .tensions
                .map(|t| t.clamp(tension_min, tension_max)),
        }
    }

    /// τ_d: the first m entries of U*, inside the limits in force (as
    /// they are, in the unconstrained analysis).
    pub(super) fn setpoints_of(&self, solution: &DVector<f64>) -> DVector<f64> {
        let (tension_min, tension_max) = self.tension_limits;
        DVector::from_fn(self.robot.cable_count(), |i, _| {
            if self.unconstrained {
                solution[i]
            } else {
                solution[i].clamp(tension_min, tension_max)
            }
        })
    }

    /// The motor velocity commands of the tension loop for `setpoints`,
    /// with the cables' stiffness at the measured lengths: EA/l, or
    /// (1 + f) EA/l with a declared relaxation (the corrections in flight
    /// arrive within the loop's periods, against the fast stiffness).
    pub(super) fn tension_loop_commands(
        &mut self,
        setpoints: &DVector<f64>,
        measurements: &Measurements,
        lengths: &DVector<f64>,
        pose: &DVector<f64>,
        mpc_twist: &DVector<f64>,
    ) -> DVector<f64> {
        let robot = &self.robot;
        let w = wrench_matrix(robot, pose);
        self.tension_loop.update(
            robot,
            setpoints,
            &measurements.tensions,
            &w,
            mpc_twist,
            robot.mpc.dt,
            robot
                .drives
                .fast_stiffness()
                .map(|ea| lengths.map(|l| ea / l.max(1e-9)))
                .as_ref(),
        )
    }

    /// Steps 1-6; Err names the fault and the forward-kinematics iterations spent.
    pub(super) fn optimise(
        &mut self,
        measurements: &Measurements,
        reference: &DVector<f64>,
    ) -> Result<StepOutput, (StepStatus, usize)> {
        if !self.inputs_usable(measurements, reference) {
            return Err((StepStatus::NonFiniteInput, 0));
        }
        let robot = &self.robot;
        let n = robot.dof();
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
            relaxation,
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
            robot.mpc.move_blocking,
        );
        let previous = self.previous_tensions(measurements);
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
        let setpoints = self.setpoints_of(&solution.x);
        // ẋ_MPC, the tension loop's feed-forward: the twist at the end of the
        // first move, b periods of τ_d (one period without blocking). The
        // twist one period ahead instead left the moves-blocked loop 3-5×
        // behind the 10 ms one on pick-and-place (tuning, "sampling time").
        let mut next = model.step(&state, &setpoints);
        for _ in 1..robot.mpc.move_blocking {
            next = model.step(&next, &setpoints);
        }
        let mpc_twist = next.rows(n, n).into_owned();
        if !(twist.iter().chain(mpc_twist.iter()).all(|v| v.is_finite())) {
            self.last_pose = fk.pose;
            return Err((StepStatus::InputOutOfRange, fk.iterations));
        }
        let commands =
            self.tension_loop_commands(&setpoints, measurements, &lengths, &fk.pose, &mpc_twist);

        self.active_set = solution.active_set.clone();
        self.last_setpoints = Some(setpoints.clone());
        self.last_pose = fk.pose.clone();
        self.elastic_tensions = elastic;
        self.disturbance = disturbance;
        self.relaxation = relaxation.map(|sigma| (sigma, measurements.tensions.clone()));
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
    pub(super) fn solve_within_limits(
        &self,
        mut qp: BoxQp,
    ) -> Result<(QpSolution, StepStatus), StepStatus> {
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
            QpStatus::NumericalFailure { .. } => return Err(StepStatus::QpNumericalFailure),
        };
        Ok((solution, status))
    }
}
