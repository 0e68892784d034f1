// Snapshot of what `controller` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// The MPC of Fig. 2 for this robot: forward kinematics, the QP of eq. 11 solved
/// by the active-set method, and the tension loop, once per control period.
///
/// Faults make the step hold (τ_d stays at the last set-point, or
/// HOLD_TENSIONS before the first; no feed-forward; the motors stop when the
/// load pins themselves are not finite), and the status names the fault.
/// Every output is finite and every τ_d lies in [TENSION_MIN, TENSION_MAX],
/// or in the narrower limits set at run time (`set_tension_limits`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    last_pose: [f64; DOF],
    last_evaluation: PoseEvaluation,
    last_setpoints: Option<[f64; CABLES]>,
    active_set: [Bound; QP_SIZE],
    qp_scratch: QpScratch,
    prediction: Prediction,
    integral: [f64; CABLES],
    tension_limits: (f64, f64),
    elastic_tensions: Option<[f64; CABLES]>,
    disturbance: [f64; DOF],
    last_motion: Option<([f64; DOF], [f64; DOF])>,
}

impl Default for Controller {
    fn default() -> Self {
        Self::new()
    }
}

impl Controller {
    /// A controller at rest at home.
    pub const fn new() -> Self {
        Controller {
            last_pose: HOME,
            last_evaluation: PoseEvaluation::NONE,
            last_setpoints: None,
            active_set: [Bound::Free; QP_SIZE],
            qp_scratch: QpScratch::new(),
            prediction: Prediction::ZERO,
            integral: [0.0; CABLES],
            tension_limits: (TENSION_MIN, TENSION_MAX),
            elastic_tensions: None,
            disturbance: [0.0; DOF],
            last_motion: None,
        }
    }

    /// d, the estimated unmodelled acceleration (zero when `mpc.disturbance_gain` is 0).
    pub fn disturbance(&self) -> [f64; DOF] {
        self.disturbance
    }

    /// Set the QP's warm start (for tests and replays).
    pub fn set_active_set(&mut self, active_set: [Bound; QP_SIZE]) {
        self.active_set = active_set;
    }

    /// Set the previous set-point z (for tests and replays).
    pub fn set_previous_setpoints(&mut self, setpoints: [f64; CABLES]) {
        self.last_setpoints = Some(setpoints);
    }

    /// The tension set-point in force (HOLD_TENSIONS before the first
    /// step), inside the limits in force, as a hold would apply it.
    pub fn last_setpoints(&self) -> [f64; CABLES] {
        let (tension_min, tension_max) = self.tension_limits;
        self.last_setpoints
            .unwrap_or(HOLD_TENSIONS)
            .map(|t| clamp(t, tension_min, tension_max))
    }

    /// The last pose from forward kinematics (HOME before the first step).
    pub fn last_pose(&self) -> [f64; DOF] {
        self.last_pose
    }

    /// Set the forward-kinematics warm start.
    pub fn set_last_pose(&mut self, pose: [f64; DOF]) {
        self.last_pose = pose;
    }

    /// The drives did not act on the last commands (they were stopped, or
    /// the controller was not stepped): the tension loop forgets its
    /// corrections in flight (nothing without a declared drive timing).
    pub fn forget_commands_in_flight(&mut self) {}

    /// Motor angles at which the cables have the lengths of `pose` under HOLD_TENSIONS.
    pub fn motor_positions_at(pose: &[f64; DOF]) -> [f64; CABLES] {
        Self::motor_positions_under(pose, &HOLD_TENSIONS)
    }

    /// Motor angles at which the cables have the lengths of `pose` under
    /// `tensions` (what a calibration at a known pose records from the
    /// measured tensions, whatever the pretension).
    pub fn motor_positions_under(
        pose: &[f64; DOF],
        tensions: &[f64; CABLES],
    ) -> [f64; CABLES] {
        let mut q = cable_lengths(pose);
        for ((v, &unstretched), &t) in q
            .iter_mut()
            .zip(UNSTRETCHED_HOME_LENGTHS.iter())
            .zip(tensions.iter())
        {
            *v = (*v / stretch(t) - unstretched) * MOTOR_RADIANS_PER_LENGTH;
        }
        q
    }

    /// One control period. `reference` is Y_d: the desired [pose; twist] at
    /// t+Δt … t+h_pΔt.
    pub fn step(
        &mut self,
        measurements: &Measurements,
        reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
    ) -> StepOutput {
        match self.optimise(measurements, reference) {
            Ok(output) => output,
            Err((status, fk_iterations)) => {
                self.hold(measurements, status, fk_iterations)
            }
        }
    }

    fn optimise(
        &mut self,
        measurements: &Measurements,
        reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
    ) -> Result<StepOutput, (StepStatus, u32)> {
        let (tension_min, tension_max) = self.tension_limits;
        // Faults first: a NaN or infinity anywhere makes the step hold.
        let finite = all_finite(&measurements.motor_positions)
            && all_finite(&measurements.motor_velocities)
            && all_finite(&measurements.tensions)
            && all_finite(reference.as_flattened());
        if !finite {
            return Err((StepStatus::NonFiniteInput, 0));
        }
        // Cable lengths l = l_home + (r/G) q, then forward kinematics (appendix).
        let unstretched = add_scaled(
            &UNSTRETCHED_HOME_LENGTHS,
            LENGTH_PER_MOTOR_RADIAN,
            &measurements.motor_positions,
        );
        let stretching = &measurements.tensions;
        let mut lengths = unstretched;
        for (l, &t) in lengths.iter_mut().zip(stretching.iter()) {
            *l *= stretch(t);
        }
        // From the last pose, as the last step evaluated it, unless the pose was set since or that step failed before taking its pose; forward kinematics moves the evaluation to the pose it finds.
        let evaluation = &mut self.last_evaluation;
        if !evaluation.is_at(&self.last_pose) {
            evaluation.move_to(&self.last_pose);
        }
        let fk_iterations = forward_kinematics(&lengths, evaluation)
            .map_err(|_| (StepStatus::ForwardKinematicsFailed, 0))?;
        let pose = evaluation.pose;
        // Twist from the length rates, l̇ = (r/G) q̇ = −Wᵀ ẋ = ∂l/∂x ṗ: the pose rates ṗ by least squares, then ẋ = S_x ṗ.
        let mut length_rates = measurements.motor_velocities;
        for (v, &t) in length_rates.iter_mut().zip(stretching.iter()) {
            *v = *v * LENGTH_PER_MOTOR_RADIAN * stretch(t);
        }
        // Kelvin-Voigt cables: τ_e lags τ by T_c = L c/EA (backward Euler), and the stretch rate (τ − τ_e)/c adds to l̇.
        let mut elastic = measurements.tensions;
        if let Some(last) = self.elastic_tensions {
            for (((e, &last_e), &t), &l) in elastic
                .iter_mut()
                .zip(last.iter())
                .zip(measurements.tensions.iter())
                .zip(unstretched.iter())
            {
                let x = STRETCH_FILTER_RATE / l;
                if x.is_finite() && x > 0.0 {
                    *e = (last_e + x * t) / (1.0 + x);
                }
            }
        }
        for ((v, &t), &e) in length_rates
            .iter_mut()
            .zip(measurements.tensions.iter())
            .zip(elastic.iter())
        {
            *v += (t - e) / CABLE_DAMPING;
        }
        // W, R and S at the pose, as forward kinematics evaluated them; ∂l/∂x factorised there is kept for the next step's first iteration.
        let geometry = evaluation
            .geometry
            .as_ref()
            .ok_or((StepStatus::ForwardKinematicsFailed, fk_iterations))?;
        qr_factor(&length_jacobian(geometry), &mut evaluation.jacobian_qr);
        let jacobian_qr = evaluation
            .jacobian_qr
            .as_ref()
            .ok_or((StepStatus::ForwardKinematicsFailed, fk_iterations))?;
        let twist = twist_at(geometry, &jacobian_qr.solve(length_rates));
        let w = &geometry.wrench;
        // Dynamics (eqs. 1-2): ẍ = M⁻¹W τ + M⁻¹(g − C ẋ).
        let (per_tension, free_accel) = accelerations(geometry, &twist)
            .ok_or((StepStatus::ModelSingular, fk_iterations))?;
        // Disturbance d: the residual of the twist's change against M⁻¹(W τ + g − C ẋ), filtered, within what the cables could produce.
        let mut accel = free_accel;
        for (a, row) in accel.iter_mut().zip(per_tension.iter()) {
            for (&p, &t) in row.iter().zip(measurements.tensions.iter()) {
                *a += p * t;
            }
        }
        let mut disturbance = self.disturbance;
        if let Some((last_twist, last_accel)) = self.last_motion {
            for (r, d) in disturbance.iter_mut().enumerate() {
                let (Some(&v), Some(&lv), Some(&a), Some(&la), Some(row)) = (
                    twist.get(r),
                    last_twist.get(r),
                    accel.get(r),
                    last_accel.get(r),
                    per_tension.get(r),
                ) else {
                    continue;
                };
                let residual = (v - lv) / DT - 0.5 * (la + a);
                let bound = TENSION_MAX
                    * row.iter().fold(0.0, |s, p| s + libm::fabs(*p));
                *d = (*d + DISTURBANCE_GAIN * (residual - *d)).max(-bound).min(bound);
            }
        }
        let mut free_accel = free_accel;
        for (a, &d) in free_accel.iter_mut().zip(disturbance.iter()) {
            *a += d;
        }
        // z of eq. (9): the last set-point, or the measured tensions.
        let previous = match self.last_setpoints {
            Some(last) if !PREVIOUS_TENSION_MEASURED => last,
            _ => measurements.tensions.map(|t| clamp(t, tension_min, tension_max)),
        };
        // Into the controller's own prediction: mpc_qp writes every entry of it (the emitter's test), so nothing of the last step is read and the kilobytes are not zeroed again.
        let prediction = &mut self.prediction;
        mpc_qp(
                &pose,
                &twist,
                &per_tension,
                &free_accel,
                reference,
                &previous,
                prediction,
            )
            .ok_or((StepStatus::ModelSingular, fk_iterations))?;
        // U* of eq. (11) by the active-set method, warm-started from the last active set.
        let solution = solve_qp(
            &mut self.qp_scratch,
            &prediction.hessian,
            &prediction.gradient,
            &self.active_set,
            tension_min,
            tension_max,
        );
        let status = match solution.status {
            _ if !all_finite(&solution.x) => {
                self.last_pose = pose;
                return Err((StepStatus::QpNumericalFailure, fk_iterations));
            }
            QpStatus::Optimal => StepStatus::Ok,
            QpStatus::IterationLimit => StepStatus::QpIterationLimit,
            QpStatus::NumericalFailure { .. } => {
                self.last_pose = pose;
                return Err((StepStatus::QpNumericalFailure, fk_iterations));
            }
        };
        // τ_d: the first m entries of U* (inside the limits up to rounding, clamped for that).
        let setpoints = [
            clamp(solution.x[0], tension_min, tension_max),
            clamp(solution.x[1], tension_min, tension_max),
            clamp(solution.x[2], tension_min, tension_max),
            clamp(solution.x[3], tension_min, tension_max),
        ];
        // ẋ_MPC, the tension loop's feed-forward: the velocity rows of y at the end of the first control move, MOVE_BLOCKING periods of τ_d (eq. 3; with one move per period y(t + Δt) = A y + B τ_d + v).
        let mpc_twist = [
            prediction.free_velocity[0] + prediction.b_v[0][0] * setpoints[0]
                + prediction.b_v[0][1] * setpoints[1]
                + prediction.b_v[0][2] * setpoints[2]
                + prediction.b_v[0][3] * setpoints[3],
            prediction.free_velocity[1] + prediction.b_v[1][0] * setpoints[0]
                + prediction.b_v[1][1] * setpoints[1]
                + prediction.b_v[1][2] * setpoints[2]
                + prediction.b_v[1][3] * setpoints[3],
            prediction.free_velocity[2] + prediction.b_v[2][0] * setpoints[0]
                + prediction.b_v[2][1] * setpoints[1]
                + prediction.b_v[2][2] * setpoints[2]
                + prediction.b_v[2][3] * setpoints[3],
        ];
        if !(all_finite(&twist) && all_finite(&mpc_twist)) {
            self.last_pose = pose;
            return Err((StepStatus::InputOutOfRange, fk_iterations));
        }
        // Tension loop (section III-B): motor velocities from ẋ_MPC and the tension error.
        let commands = tension_loop(
            &mut self.integral,
            &mut [],
            &[],
            &setpoints,
            &measurements.tensions,
            None,
            w,
            &mpc_twist,
        );
        self.active_set = solution.active_set;
        self.last_setpoints = Some(setpoints);
        self.last_pose = pose;
        self.elastic_tensions = Some(elastic);
        self.disturbance = disturbance;
        self.last_motion = Some((twist, accel));
        Ok(StepOutput {
            tension_setpoints: setpoints,
            motor_velocity_commands: commands,
            mpc_twist,
            pose,
            twist,
            diagnostics: Diagnostics {
                status,
                qp_status: Some(solution.status),
                qp_iterations: solution.iterations,
                qp_gap: solution.gap,
                active_set: solution.active_set,
                fk_iterations,
            },
        })
    }

    /// The safe reaction to a fault.
    fn hold(
        &mut self,
        measurements: &Measurements,
        status: StepStatus,
        fk_iterations: u32,
    ) -> StepOutput {
        // Limits lowered since the last set-point apply to the hold as well.
        let (tension_min, tension_max) = self.tension_limits;
        let setpoints = self
            .last_setpoints
            .unwrap_or(HOLD_TENSIONS)
            .map(|t| clamp(t, tension_min, tension_max));
        let commands = match cable_geometry(&self.last_pose) {
            Some(geometry) if all_finite(&measurements.tensions) => {
                tension_loop(
                    &mut self.integral,
                    &mut [],
                    &[],
                    &setpoints,
                    &measurements.tensions,
                    None,
                    &geometry.wrench,
                    &[0.0; DOF],
                )
            }
            _ => [0.0; CABLES],
        };
        self.last_setpoints = Some(setpoints);
        self.elastic_tensions = None;
        self.last_motion = None;
        StepOutput {
            tension_setpoints: setpoints,
            motor_velocity_commands: commands,
            mpc_twist: [0.0; DOF],
            pose: self.last_pose,
            twist: [0.0; DOF],
            diagnostics: Diagnostics {
                status,
                qp_status: None,
                qp_iterations: 0,
                qp_gap: 0.0,
                active_set: self.active_set,
                fk_iterations,
            },
        }
    }
}
