//! Emits `Controller`: the whole control period, in the reference's order
//! and with its fault reactions (`cdpr_reference::controller`). The optional
//! parts (the cables' stretch rate, the disturbance estimate, the drive
//! timing's compensation) are emitted only for a robot whose description
//! asks for them, each as a [`Feature`].

use super::tokens::u;
use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// One optional part of the controller's state and step.
#[derive(Default)]
struct Feature {
    /// Its fields in `Controller`.
    field: TokenStream,
    /// Their values in `Controller::new`.
    init: TokenStream,
    /// What it does in the step, where the reference does it.
    step: TokenStream,
    /// What the step keeps of it when it succeeds.
    commit: TokenStream,
    /// What a hold forgets of it.
    reset: TokenStream,
}

/// The delay compensation's parts (nothing without a declared drive timing).
struct Compensation {
    /// The history of corrections in the state.
    state: Feature,
    /// The tension loop in the step, and in the hold.
    loop_call: TokenStream,
    hold_call: TokenStream,
    /// `forget_commands_in_flight`'s body, and a hold without tensions'.
    forget: TokenStream,
    idle: TokenStream,
    /// The reference shifted over the delay, and the set-points acting over it.
    ahead: TokenStream,
    acting_arg: TokenStream,
}

/// Emit the controller.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let relaxation = relaxation(ctx);
    let mut stretch = stretch_rate(ctx);
    // The relaxation's fields, initial values and commit travel with the
    // stretch rate's (both are the cables' state); its step comes first.
    stretch.field.extend(relaxation.field.clone());
    stretch.init.extend(relaxation.init.clone());
    stretch.commit.extend(relaxation.commit.clone());
    let disturbance = disturbance_estimate(ctx);
    let compensation = compensation(ctx);
    let state = state(&stretch, &disturbance, &compensation);
    let accessors = accessors(&stretch, &disturbance, &compensation);
    let optimise = optimise(ctx, &relaxation, &stretch, &disturbance, &compensation);
    let hold = hold(&stretch, &disturbance, &compensation);
    quote! {
        #state

        impl Controller {
            #accessors
            #optimise
            #hold
        }
    }
}

/// The cables' relaxation (`drives.relaxation_fraction`, a standard linear
/// solid, `cdpr_reference::estimation`): σ by backward Euler, and the
/// stretch of the tensions less σ. Its `step` is `let stretching = …;`,
/// which the lengths and their rates are stretched by (the measured
/// tensions without a relaxation).
fn relaxation(ctx: &Ctx) -> Feature {
    if ctx.robot.drives.cable_relaxation.is_none() {
        return Feature {
            step: quote!(let stretching = &measurements.tensions;),
            ..Feature::default()
        };
    }
    Feature {
        field: quote!(relaxation: Option<([f64; CABLES], [f64; CABLES])>,),
        init: quote!(relaxation: None,),
        step: quote! {
            __cdpr_comment!("The cables' relaxation: σ_k = ((1 + f) σ_k−1 + f (τ_k − τ_k−1)) / (1 + f + Δt/T), zero at the first step; the cables stretch by (τ − σ)/EA.");
            let mut relaxation = [0.0; CABLES];
            if let Some((sigma, last)) = &self.relaxation {
                for (((s, &sl), &t), &lt) in relaxation.iter_mut().zip(sigma.iter()).zip(measurements.tensions.iter()).zip(last.iter()) {
                    *s = ((1.0 + RELAXATION_FRACTION) * sl + RELAXATION_FRACTION * (t - lt)) / RELAXATION_DENOMINATOR;
                }
            }
            if !all_finite(&relaxation) {
                relaxation = [0.0; CABLES];
            }
            let mut stretching = measurements.tensions;
            for (t, &s) in stretching.iter_mut().zip(relaxation.iter()) {
                *t -= s;
            }
            let stretching = &stretching;
        },
        commit: quote!(self.relaxation = Some((relaxation, measurements.tensions));),
        reset: quote!(),
    }
}

/// Kelvin-Voigt cables (`drives.cable_damping` with a stiffness): the
/// stretch rate joins the length rates.
fn stretch_rate(ctx: &Ctx) -> Feature {
    let r = ctx.robot;
    if !(r.drives.cable_stiffness.is_some() && r.drives.cable_damping.is_some()) {
        return Feature::default();
    }
    Feature {
        field: quote!(elastic_tensions: Option<[f64; CABLES]>,),
        init: quote!(elastic_tensions: None,),
        step: quote! {
            __cdpr_comment!("Kelvin-Voigt cables: τ_e lags τ by T_c = L c/EA (backward Euler), and the stretch rate (τ − τ_e)/c adds to l̇.");
            let mut elastic = measurements.tensions;
            if let Some(last) = self.elastic_tensions {
                for (((e, &last_e), &t), &l) in elastic.iter_mut().zip(last.iter()).zip(measurements.tensions.iter()).zip(unstretched.iter()) {
                    let x = STRETCH_FILTER_RATE / l;
                    if x.is_finite() && x > 0.0 {
                        *e = (last_e + x * t) / (1.0 + x);
                    }
                }
            }
            for ((v, &t), &e) in length_rates.iter_mut().zip(measurements.tensions.iter()).zip(elastic.iter()) {
                *v += (t - e) / CABLE_DAMPING;
            }
        },
        commit: quote!(self.elastic_tensions = Some(elastic);),
        reset: quote!(self.elastic_tensions = None;),
    }
}

/// The disturbance estimate (`mpc.disturbance_gain` > 0), and what
/// `Controller::disturbance` returns.
fn disturbance_estimate(ctx: &Ctx) -> (Feature, TokenStream) {
    if ctx.robot.mpc.disturbance_gain <= 0.0 {
        return (Feature::default(), quote!([0.0; DOF]));
    }
    let feature = Feature {
        field: quote! {
            disturbance: [f64; DOF],
            last_motion: Option<([f64; DOF], [f64; DOF])>,
        },
        init: quote! {
            disturbance: [0.0; DOF],
            last_motion: None,
        },
        step: quote! {
            __cdpr_comment!("Disturbance d: the residual of the twist's change against M⁻¹(W τ + g − C ẋ), filtered, within what the cables could produce.");
            let mut accel = free_accel;
            for (a, row) in accel.iter_mut().zip(per_tension.iter()) {
                for (&p, &t) in row.iter().zip(measurements.tensions.iter()) {
                    *a += p * t;
                }
            }
            let mut disturbance = self.disturbance;
            if let Some((last_twist, last_accel)) = self.last_motion {
                for (r, d) in disturbance.iter_mut().enumerate() {
                    let (Some(&v), Some(&lv), Some(&a), Some(&la), Some(row)) = (twist.get(r), last_twist.get(r), accel.get(r), last_accel.get(r), per_tension.get(r)) else {
                        continue;
                    };
                    let residual = (v - lv) / DT - 0.5 * (la + a);
                    let bound = TENSION_MAX * row.iter().fold(0.0, |s, p| s + libm::fabs(*p));
                    *d = (*d + DISTURBANCE_GAIN * (residual - *d)).max(-bound).min(bound);
                }
            }
            let mut free_accel = free_accel;
            for (a, &d) in free_accel.iter_mut().zip(disturbance.iter()) {
                *a += d;
            }
        },
        commit: quote! {
            self.disturbance = disturbance;
            self.last_motion = Some((twist, accel));
        },
        reset: quote!(self.last_motion = None;),
    };
    (feature, quote!(self.disturbance))
}

/// The drive timing's compensation (`crate::delay_compensation`): a history
/// of corrections for the Smith predictor, the state predicted over the delay.
fn compensation(ctx: &Ctx) -> Compensation {
    let r = ctx.robot;
    let compensated = super::tension_loop::unseen_periods(ctx) > 0;
    let ahead =
        cdpr_reference::delay_compensation::prediction_periods(r.mpc.dt, &r.drives.timing) > 0;
    let (field, init, loop_call, hold_call) = if compensated {
        (
            quote!(history: [[f64; CABLES]; UNSEEN_PERIODS],),
            quote!(history: [[0.0; CABLES]; UNSEEN_PERIODS],),
            quote! {
                let mut stiffness = [0.0; CABLES];
                for (k, &l) in stiffness.iter_mut().zip(lengths.iter()) {
                    *k = IN_FLIGHT_STIFFNESS / l.max(MIN_CABLE_LENGTH);
                }
                let commands = tension_loop(&mut self.integral, &mut self.history, &UNSEEN_WEIGHTS, &setpoints, &measurements.tensions, Some(&stiffness), w, &mpc_twist);
            },
            quote! {
                tension_loop(&mut self.integral, &mut self.history, &UNSEEN_WEIGHTS, &setpoints, &measurements.tensions, None, &geometry.wrench, &[0.0; DOF])
            },
        )
    } else {
        (
            quote!(),
            quote!(),
            quote! {
                let commands = tension_loop(&mut self.integral, &mut [], &[], &setpoints, &measurements.tensions, None, w, &mpc_twist);
            },
            quote! {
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
            },
        )
    };
    let (forget, idle) = if compensated {
        (
            quote!(self.history = [[0.0; CABLES]; UNSEEN_PERIODS];),
            quote! {
                __cdpr_comment!("No command: no correction joins the history, the older ones age.");
                self.history.rotate_right(1);
                if let Some(first) = self.history.first_mut() {
                    *first = [0.0; CABLES];
                }
            },
        )
    } else {
        (quote!(), quote!())
    };
    let (ahead, acting_arg) = if ahead {
        (
            quote! {
                __cdpr_comment!("The delay (delay_compensation): the reference PREDICTION_PERIODS ahead, its last sample repeated.");
                let mut reference_ahead = *reference;
                for (k, slot) in reference_ahead.iter_mut().enumerate() {
                    if let Some(r) = reference.get((k + PREDICTION_PERIODS).min(PREDICTION_HORIZON - 1)) {
                        *slot = *r;
                    }
                }
                let reference = &reference_ahead;
                let acting = self.last_setpoints.unwrap_or(measurements.tensions);
            },
            quote!(&acting,),
        )
    } else {
        Default::default()
    };
    Compensation {
        state: Feature {
            field,
            init,
            ..Feature::default()
        },
        loop_call,
        hold_call,
        forget,
        idle,
        ahead,
        acting_arg,
    }
}

/// `Controller` and its `Default`.
fn state(
    stretch: &Feature,
    disturbance: &(Feature, TokenStream),
    compensation: &Compensation,
) -> TokenStream {
    let stretch_field = &stretch.field;
    let dist_field = &disturbance.0.field;
    let history_field = &compensation.state.field;
    quote! {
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
            #history_field
            tension_limits: (f64, f64),
            #stretch_field
            #dist_field
        }

        impl Default for Controller {
            fn default() -> Self {
                Self::new()
            }
        }

    }
}

/// `new`, the accessors and `step`.
fn accessors(
    stretch: &Feature,
    disturbance: &(Feature, TokenStream),
    compensation: &Compensation,
) -> TokenStream {
    let stretch_init = &stretch.init;
    let (dist_init, dist_get) = (&disturbance.0.init, &disturbance.1);
    let history_init = &compensation.state.init;
    let forget_body = &compensation.forget;
    quote! {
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
                #history_init
                tension_limits: (TENSION_MIN, TENSION_MAX),
                #stretch_init
                #dist_init
            }
        }

        /// d, the estimated unmodelled acceleration (zero when `mpc.disturbance_gain` is 0).
        pub fn disturbance(&self) -> [f64; DOF] {
            #dist_get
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
            self.last_setpoints.unwrap_or(HOLD_TENSIONS).map(|t| clamp(t, tension_min, tension_max))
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
        pub fn forget_commands_in_flight(&mut self) {
            #forget_body
        }

        /// Motor angles at which the cables have the lengths of `pose` under HOLD_TENSIONS.
        pub fn motor_positions_at(pose: &[f64; DOF]) -> [f64; CABLES] {
            Self::motor_positions_under(pose, &HOLD_TENSIONS)
        }

        /// Motor angles at which the cables have the lengths of `pose` under
        /// `tensions` (what a calibration at a known pose records from the
        /// measured tensions, whatever the pretension).
        pub fn motor_positions_under(pose: &[f64; DOF], tensions: &[f64; CABLES]) -> [f64; CABLES] {
            let mut q = cable_lengths(pose);
            for ((v, &unstretched), &t) in q.iter_mut().zip(UNSTRETCHED_HOME_LENGTHS.iter()).zip(tensions.iter()) {
                *v = (*v / stretch(t) - unstretched) * MOTOR_RADIANS_PER_LENGTH;
            }
            q
        }

        /// One control period. `reference` is Y_d: the desired [pose; twist] at
        /// t+Δt … t+h_pΔt.
        pub fn step(&mut self, measurements: &Measurements, reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON]) -> StepOutput {
            match self.optimise(measurements, reference) {
                Ok(output) => output,
                Err((status, fk_iterations)) => self.hold(measurements, status, fk_iterations),
            }
        }
    }
}

/// `optimise`: the step without a fault, in the reference's order.
fn optimise(
    ctx: &Ctx,
    relaxation: &Feature,
    stretch: &Feature,
    disturbance: &(Feature, TokenStream),
    compensation: &Compensation,
) -> TokenStream {
    let (n, m) = (ctx.n, ctx.m);
    let blocking = ctx.robot.mpc.move_blocking;
    // With the moves blocked, ẋ_MPC is the twist at the end of the first move: ν + b (v_v + B_v τ_d).
    let mpc_twist = (0..n).map(|r| {
        let rl = u(r);
        let terms = (0..m).map(|i| {
            let il = u(i);
            quote!(prediction.b_v[#rl][#il] * setpoints[#il])
        });
        if blocking > 1 {
            let sum = super::prediction::scaled_by_blocking(blocking, quote!((0.0 #(+ #terms)*)));
            quote!(prediction.free_velocity[#rl] + #sum)
        } else {
            quote!(prediction.free_velocity[#rl] #(+ #terms)*)
        }
    });
    let setpoints = (0..m).map(|i| {
        let il = u(i);
        quote!(clamp(solution.x[#il], tension_min, tension_max))
    });
    let estimation = estimation(relaxation, stretch, disturbance);
    let (stretch_commit, dist_commit) = (&stretch.commit, &disturbance.0.commit);
    let (ahead_block, acting_arg, loop_call) = (
        &compensation.ahead,
        &compensation.acting_arg,
        &compensation.loop_call,
    );
    // T⁻¹ of the prediction from the pose's Geometry (spatial robots).
    let geometry_arg = if ctx.spatial() {
        quote!(geometry,)
    } else {
        quote!()
    };
    quote! {
        fn optimise(
            &mut self,
            measurements: &Measurements,
            reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
        ) -> Result<StepOutput, (StepStatus, u32)> {
            #estimation
            __cdpr_comment!("z of eq. (9): the last set-point, or the measured tensions.");
            let previous = match self.last_setpoints {
                Some(last) if !PREVIOUS_TENSION_MEASURED => last,
                _ => measurements.tensions.map(|t| clamp(t, tension_min, tension_max)),
            };
            #ahead_block
            __cdpr_comment!("Into the controller's own prediction: mpc_qp writes every entry of it (the emitter's test), so nothing of the last step is read and the kilobytes are not zeroed again.");
            let prediction = &mut self.prediction;
            mpc_qp(&pose, #geometry_arg &twist, &per_tension, &free_accel, #acting_arg reference, &previous, prediction)
                .ok_or((StepStatus::ModelSingular, fk_iterations))?;
            __cdpr_comment!("U* of eq. (11) by the active-set method, warm-started from the last active set.");
            let solution = solve_qp(&mut self.qp_scratch, &prediction.hessian, &prediction.gradient, &self.active_set, tension_min, tension_max);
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
            __cdpr_comment!("τ_d: the first m entries of U* (inside the limits up to rounding, clamped for that).");
            let setpoints = [#(#setpoints),*];
            __cdpr_comment!("ẋ_MPC, the tension loop's feed-forward: the velocity rows of y at the end of the first control move, MOVE_BLOCKING periods of τ_d (eq. 3; with one move per period y(t + Δt) = A y + B τ_d + v).");
            let mpc_twist = [#(#mpc_twist),*];
            if !(all_finite(&twist) && all_finite(&mpc_twist)) {
                self.last_pose = pose;
                return Err((StepStatus::InputOutOfRange, fk_iterations));
            }
            __cdpr_comment!("Tension loop (section III-B): motor velocities from ẋ_MPC and the tension error.");
            #loop_call
            self.active_set = solution.active_set;
            self.last_setpoints = Some(setpoints);
            self.last_pose = pose;
            #stretch_commit
            #dist_commit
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
    }
}

/// The start of `optimise`: faults, lengths, forward kinematics, the twist,
/// the dynamics and the disturbance, as the reference estimates them.
fn estimation(
    relaxation: &Feature,
    stretch: &Feature,
    disturbance: &(Feature, TokenStream),
) -> TokenStream {
    let (stretch_block, dist_block) = (&stretch.step, &disturbance.0.step);
    let relaxation_block = &relaxation.step;
    quote! {
        let (tension_min, tension_max) = self.tension_limits;
        __cdpr_comment!("Faults first: a NaN or infinity anywhere makes the step hold.");
        let finite = all_finite(&measurements.motor_positions)
            && all_finite(&measurements.motor_velocities)
            && all_finite(&measurements.tensions)
            && all_finite(reference.as_flattened());
        if !finite {
            return Err((StepStatus::NonFiniteInput, 0));
        }
        __cdpr_comment!("Cable lengths l = l_home + (r/G) q, then forward kinematics (appendix).");
        let unstretched = add_scaled(&UNSTRETCHED_HOME_LENGTHS, LENGTH_PER_MOTOR_RADIAN, &measurements.motor_positions);
        #relaxation_block
        let mut lengths = unstretched;
        for (l, &t) in lengths.iter_mut().zip(stretching.iter()) {
            *l *= stretch(t);
        }
        __cdpr_comment!("From the last pose, as the last step evaluated it, unless the pose was set since or that step failed before taking its pose; forward kinematics moves the evaluation to the pose it finds.");
        let evaluation = &mut self.last_evaluation;
        if !evaluation.is_at(&self.last_pose) {
            evaluation.move_to(&self.last_pose);
        }
        let fk_iterations = forward_kinematics(&lengths, evaluation)
            .map_err(|_| (StepStatus::ForwardKinematicsFailed, 0))?;
        let pose = evaluation.pose;
        __cdpr_comment!("Twist from the length rates, l̇ = (r/G) q̇ = −Wᵀ ẋ = ∂l/∂x ṗ: the pose rates ṗ by least squares, then ẋ = S_x ṗ.");
        let mut length_rates = measurements.motor_velocities;
        for (v, &t) in length_rates.iter_mut().zip(stretching.iter()) {
            *v = *v * LENGTH_PER_MOTOR_RADIAN * stretch(t);
        }
        #stretch_block
        __cdpr_comment!("W, R and S at the pose, as forward kinematics evaluated them; ∂l/∂x factorised there is kept for the next step's first iteration.");
        let geometry = evaluation.geometry.as_ref().ok_or((StepStatus::ForwardKinematicsFailed, fk_iterations))?;
        qr_factor(&length_jacobian(geometry), &mut evaluation.jacobian_qr);
        let jacobian_qr = evaluation.jacobian_qr.as_ref().ok_or((StepStatus::ForwardKinematicsFailed, fk_iterations))?;
        let twist = twist_at(geometry, &jacobian_qr.solve(length_rates));
        let w = &geometry.wrench;
        __cdpr_comment!("Dynamics (eqs. 1-2): ẍ = M⁻¹W τ + M⁻¹(g − C ẋ).");
        let (per_tension, free_accel) =
            accelerations(geometry, &twist).ok_or((StepStatus::ModelSingular, fk_iterations))?;
        #dist_block
    }
}

/// `hold`: the safe reaction to a fault.
fn hold(
    stretch: &Feature,
    disturbance: &(Feature, TokenStream),
    compensation: &Compensation,
) -> TokenStream {
    let (stretch_reset, dist_reset) = (&stretch.reset, &disturbance.0.reset);
    let (hold_call, idle_body) = (&compensation.hold_call, &compensation.idle);
    quote! {
        /// The safe reaction to a fault.
        fn hold(&mut self, measurements: &Measurements, status: StepStatus, fk_iterations: u32) -> StepOutput {
            __cdpr_comment!("Limits lowered since the last set-point apply to the hold as well.");
            let (tension_min, tension_max) = self.tension_limits;
            let setpoints = self.last_setpoints.unwrap_or(HOLD_TENSIONS).map(|t| clamp(t, tension_min, tension_max));
            let commands = match cable_geometry(&self.last_pose) {
                Some(geometry) if all_finite(&measurements.tensions) => #hold_call,
                _ => {
                    #idle_body
                    [0.0; CABLES]
                }
            };
            self.last_setpoints = Some(setpoints);
            #stretch_reset
            #dist_reset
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
}
