//! Constants (every number of the description as a literal) and the public types.

use super::tokens::{array, f, u};
use super::Ctx;
use cdpr_reference::kinematics::cable_lengths;
use cdpr_reference::length_model::LengthModel;
use cdpr_reference::robot::PreviousTension;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit the constants and types.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let r = ctx.robot;
    let (n, m, hp, hc, nq) = (u(ctx.n), u(ctx.m), u(ctx.hp), u(ctx.hc), u(ctx.nq));
    let s = u(2 * ctx.n);
    let dt = f(r.mpc.dt);
    let tmin = f(r.tension_min);
    let tmax = f(r.tension_max);
    let qp_iter = r.mpc.qp_max_iterations as u32;
    let fk_iter = r.forward_kinematics.max_iterations as u32;
    let fk_tol = f(r.forward_kinematics.tolerance);
    let fk_res = f(r.forward_kinematics.residual_limit);
    let home = array(r.home.as_slice());
    let home_lengths = array(cable_lengths(r, &r.home).as_slice());
    // The reference's calibration (`cdpr_reference::length_model`), as literals.
    let length_model = LengthModel::new(r);
    let hold = array(length_model.hold_tensions.as_slice());
    let unstretched = array(length_model.unstretched_home.as_slice());
    let compliance = f(r.drives.cable_stiffness.map_or(0.0, |ea| 1.0 / ea));
    let per_radian = r.drives.length_per_motor_radian();
    let per_radian_lit = f(per_radian);
    let radians_per_length = f(1.0 / per_radian);
    let vmax = f(r.drives.max_motor_velocity);
    let kp = f(r.tension_loop.kp);
    let ki = f(r.tension_loop.ki);
    let ilim = f(r.tension_loop.integral_limit);
    let measured = r.mpc.previous_tension == PreviousTension::Measured;
    let estimation_constants = {
        let stretch = match (r.drives.cable_stiffness, r.drives.cable_damping) {
            (Some(ea), Some(c)) => {
                let rate = f(r.mpc.dt * ea / c);
                let c = f(c);
                quote! {
                    /// Cable damping c, N s/m (Kelvin-Voigt: τ = τ_e + c · stretch rate).
                    pub const CABLE_DAMPING: f64 = #c;
                    /// Δt EA / c, m: Δt over the elastic-tension lag L c / EA is this over L.
                    const STRETCH_FILTER_RATE: f64 = #rate;
                }
            }
            _ => quote!(),
        };
        let disturbance = if r.mpc.disturbance_gain > 0.0 {
            let l = f(r.mpc.disturbance_gain);
            quote! {
                /// Gain L of the disturbance estimate.
                pub const DISTURBANCE_GAIN: f64 = #l;
            }
        } else {
            quote!()
        };
        quote!(#stretch #disturbance)
    };
    let name = &r.name;
    quote! {
        /// The robot's name in its description.
        pub const NAME: &str = #name;
        /// m, the number of cables.
        pub const CABLES: usize = #m;
        /// n, the degrees of freedom.
        pub const DOF: usize = #n;
        /// 2n, the size of one state y = [pose; twist].
        pub const STATE_DIM: usize = #s;
        /// h_p.
        pub const PREDICTION_HORIZON: usize = #hp;
        /// h_c.
        pub const CONTROL_HORIZON: usize = #hc;
        /// m·h_c, the number of QP variables.
        pub const QP_SIZE: usize = #nq;
        /// Δt, the MPC sampling time, s.
        pub const DT: f64 = #dt;
        /// τ_min, N.
        pub const TENSION_MIN: f64 = #tmin;
        /// τ_max, N.
        pub const TENSION_MAX: f64 = #tmax;
        /// Cap on active-set iterations (EQP solves) per control period.
        pub const QP_MAX_ITERATIONS: u32 = #qp_iter;
        /// Cap on Gauss-Newton iterations per control period.
        pub const FK_MAX_ITERATIONS: u32 = #fk_iter;
        /// Gauss-Newton converges when the largest step component is below this.
        pub const FK_TOLERANCE: f64 = #fk_tol;
        /// Length residual above which the measured lengths are inconsistent, m.
        pub const FK_RESIDUAL_LIMIT: f64 = #fk_res;
        /// The home pose.
        pub const HOME: [f64; DOF] = #home;
        /// Cable lengths at home (motor angle zero), m.
        pub const HOME_LENGTHS: [f64; CABLES] = #home_lengths;
        /// Tensions held on a fault before the first good step: the tension distribution at home, N.
        pub const HOLD_TENSIONS: [f64; CABLES] = #hold;
        /// Cable paid out at motor angle zero (unstretched under HOLD_TENSIONS), m.
        pub const UNSTRETCHED_HOME_LENGTHS: [f64; CABLES] = #unstretched;
        /// 1/EA of the cables, 1/N (0: inextensible): a cable under τ is (1 + τ/EA) times its paid-out length.
        pub const CABLE_COMPLIANCE: f64 = #compliance;
        /// Cable length per motor radian, drum_radius / gear_ratio, m/rad.
        pub const LENGTH_PER_MOTOR_RADIAN: f64 = #per_radian_lit;
        const MOTOR_RADIANS_PER_LENGTH: f64 = #radians_per_length;
        /// Largest motor velocity command, rad/s.
        pub const MAX_MOTOR_VELOCITY: f64 = #vmax;
        const TENSION_KP: f64 = #kp;
        const TENSION_KI: f64 = #ki;
        const TENSION_INTEGRAL_LIMIT: f64 = #ilim;
        /// z of eq. (9) from the measured tensions (true) or the last set-point (false).
        pub const PREVIOUS_TENSION_MEASURED: bool = #measured;
        #estimation_constants
        /// Shorter cables are treated as degenerate (the unit vector is undefined), m.
        const MIN_CABLE_LENGTH: f64 = 1e-9;

        /// Where a QP variable stands with respect to its bounds.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
        pub enum Bound {
            /// Strictly between its bounds.
            #[default]
            Free,
            /// Held at τ_min.
            Lower,
            /// Held at τ_max.
            Upper,
        }

        /// How the QP solve ended.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum QpStatus {
            /// The exact optimum.
            Optimal,
            /// The iteration cap was reached; the iterate is feasible.
            IterationLimit,
            /// The free block of H was not numerically positive definite at this pivot (0-based, of all QP variables).
            NumericalFailure {
                /// Index of the failing pivot.
                pivot: u32,
            },
        }

        /// How a control period went.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum StepStatus {
            /// The MPC optimum was applied.
            Ok,
            /// The QP hit its iteration cap; its feasible iterate was applied.
            QpIterationLimit,
            /// The QP could not be solved (factorisation failed, or non-finite data): hold.
            QpNumericalFailure,
            /// Forward kinematics failed (not converged, singular or inconsistent lengths): hold.
            ForwardKinematicsFailed,
            /// A measurement or the reference was NaN or infinite: hold.
            NonFiniteInput,
            /// The model could not be built (degenerate cable, pitch at ±90°): hold.
            ModelSingular,
            /// Finite inputs so large that the estimated or predicted twist overflowed: hold.
            InputOutOfRange,
        }

        impl StepStatus {
            /// True where the step held instead of applying the MPC.
            pub fn is_fault(self) -> bool {
                !matches!(self, StepStatus::Ok | StepStatus::QpIterationLimit)
            }
        }

        /// What the drives and load pins report.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Measurements {
            /// Motor angles q, rad (zero at the home calibration).
            pub motor_positions: [f64; CABLES],
            /// Motor velocities q̇, rad/s.
            pub motor_velocities: [f64; CABLES],
            /// Measured cable tensions τ, N.
            pub tensions: [f64; CABLES],
        }

        /// Solver diagnostics of one control period.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Diagnostics {
            /// Overall status.
            pub status: StepStatus,
            /// The QP's status (None when no QP was solved).
            pub qp_status: Option<QpStatus>,
            /// Active-set iterations.
            pub qp_iterations: u32,
            /// The active set of U*.
            pub active_set: [Bound; QP_SIZE],
            /// Gauss-Newton iterations.
            pub fk_iterations: u32,
        }

        /// What one control period returns.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct StepOutput {
            /// τ_d, N, each in [TENSION_MIN, TENSION_MAX].
            pub tension_setpoints: [f64; CABLES],
            /// q̇_d, rad/s, each in ±MAX_MOTOR_VELOCITY.
            pub motor_velocity_commands: [f64; CABLES],
            /// ẋ_MPC, the twist the MPC predicts for t + Δt.
            pub mpc_twist: [f64; DOF],
            /// The pose from forward kinematics (the last good one on a fault).
            pub pose: [f64; DOF],
            /// The twist estimated from the motor velocities (zero on a fault).
            pub twist: [f64; DOF],
            /// Solver diagnostics.
            pub diagnostics: Diagnostics,
        }
    }
}
